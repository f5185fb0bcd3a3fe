// crackle: 2D polygon–beam DEM of crackling noise in three-point bending.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <exception>

#include "app/commands.hpp"
#include "scene/scene.hpp"

int main(int argc, char** argv) {
  using namespace crackle::app;
  CLI::App app{"crackle: crackling noise in three-point bending of heterogeneous materials "
               "(2D polygon-beam discrete element model)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "crackle 0.1.0");

  CommonOptions opt;
  auto add_scene = [&](CLI::App* sub, bool need_out) {
    sub->add_option("scene", opt.scene, "scene file (TOML), see docs/scenes.md")->required();
    auto* o = sub->add_option("-o,--out", opt.out, "output folder");
    if (need_out) o->default_str("out");
    sub->add_option("--set", opt.set, "override a scene key: --set section.key=value")
        ->take_all();
    sub->add_flag("-q,--quiet", opt.quiet, "no progress output");
  };

  auto* specimen = app.add_subcommand("specimen", "build the specimen and write it for ParaView");
  add_scene(specimen, true);

  auto* run = app.add_subcommand("run", "simulate the fracture and write statistics, VTU, frames, movie");
  add_scene(run, true);

  bool keys_md = false;
  auto* scene = app.add_subcommand("scene", "print the resolved scene (defaults filled in)");
  scene->add_option("scene", opt.scene, "scene file (TOML)");
  scene->add_option("--set", opt.set, "override a scene key")->take_all();
  scene->add_flag("--keys-markdown", keys_md, "print the reference table of every scene key");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (opt.out.empty()) opt.out = "out";
  try {
    if (*specimen) return cmd_specimen(opt);
    if (*run) return cmd_run(opt);
    if (*scene) return cmd_scene(opt, keys_md);
  } catch (const crackle::scene::SceneError& e) {
    std::fprintf(stderr, "crackle: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "crackle: error: %s\n", e.what());
    return 1;
  }
  return 1;
}
