#include <fmt/format.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "run/summary.hpp"
#include "io/output_dir.hpp"
#include "io/vtk_specimen.hpp"
#include "model/build.hpp"
#include "scene/scene.hpp"

namespace crackle::app {

namespace {

struct SceneOptions {
  std::string scene;
  std::vector<std::string> set;
  bool keys_markdown = false;
};

int cmd_scene(const SceneOptions& opt) {
  if (opt.keys_markdown) {
    std::fputs(scene::keys_markdown().c_str(), stdout);
    return 0;
  }
  if (opt.scene.empty()) throw scene::SceneError("scene: a scene file is required");
  std::fputs(scene::to_toml(scene::load_scene(opt.scene, opt.set)).c_str(), stdout);
  return 0;
}

const RegisterCommand reg_specimen{{"specimen", "build the specimen and write it for ParaView", 10,
                                    [](CLI::App& sub) {
                                      auto opt = std::make_shared<CommonOptions>();
                                      add_scene_options(sub, *opt);
                                      return std::function<int()>([opt] { return cmd_specimen(*opt); });
                                    }}};

const RegisterCommand reg_scene{{"scene", "print the resolved scene (defaults filled in) or the key reference", 90,
                                 [](CLI::App& sub) {
                                   auto opt = std::make_shared<SceneOptions>();
                                   sub.add_option("scene", opt->scene, "scene file (TOML)");
                                   sub.add_option("--set", opt->set, "override scene keys")->take_all();
                                   sub.add_flag("--keys-markdown", opt->keys_markdown,
                                                "print the reference table of every scene key");
                                   return std::function<int()>([opt] { return cmd_scene(*opt); });
                                 }}};

}  // namespace

int cmd_specimen(const CommonOptions& opt) {
  const scene::SceneDef def = scene::load_scene(opt.scene, opt.set);  // bad input: before any output
  const model::Specimen sp = model::build_specimen(def);
  io::OutputDir out(opt.out);
  io::write_text_atomic(out.path() / "scene.toml", scene::to_toml(def));
  io::write_specimen_vtu(sp, out.path(),
                         io::vtu_options(def.output.vtu_layout, def.output.vtu_compression));
  nlohmann::json j = run::specimen_summary(sp);
  j["scene"] = def.run.name;
  io::write_text_atomic(out.path() / "summary.json", j.dump(2) + "\n");
  out.commit();
  if (!opt.quiet)
    std::printf("crackle specimen: %zu grains, %zu beams, N = %zu breakable beams on the weak line\n"
                "  outputs in %s/ (scene.toml, summary.json, grains.vtu, beams.vtu, plates.vtu)\n",
                sp.grains.size(), sp.beams.size(), sp.breakable.size(), out.final_path().c_str());
  return 0;
}

}  // namespace crackle::app
