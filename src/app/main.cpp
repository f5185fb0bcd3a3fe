// crackle: 2D polygon–beam DEM of crackling noise in three-point bending.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <exception>

#include "app/commands.hpp"
#include "io/checkpoint.hpp"
#include "scene/scene.hpp"

namespace crackle::app {

std::vector<Command>& command_registry() {
  static std::vector<Command> registry;
  return registry;
}

void add_scene_options(CLI::App& sub, CommonOptions& opt) {
  sub.add_option("scene", opt.scene, "scene file (TOML), see docs/scenes.md")->required();
  sub.add_option("-o,--out", opt.out, "output folder")->capture_default_str();
  sub.add_option("--set", opt.set, "override scene keys: --set section.key=value ...")->take_all();
  sub.add_flag("-q,--quiet", opt.quiet, "no progress output");
}

}  // namespace crackle::app

int main(int argc, char** argv) {
  using namespace crackle::app;
  CLI::App app{"crackle: crackling noise in three-point bending of heterogeneous materials "
               "(2D polygon-beam discrete element model)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "crackle 0.1.0");

  auto commands = command_registry();
  std::sort(commands.begin(), commands.end(), [](const Command& a, const Command& b) { return a.order < b.order; });
  std::vector<Action> actions;
  for (const auto& c : commands) {
    CLI::App* sub = app.add_subcommand(c.name, c.help);
    actions.push_back(Action{sub, c.setup(*sub)});
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    for (const Action& a : actions)
      if (a.sub->parsed()) return a.run();
  } catch (const crackle::scene::SceneError& e) {
    std::fprintf(stderr, "crackle: error: %s\n", e.what());
    return 2;
  } catch (const crackle::io::CheckpointError& e) {  // crackle run --resume: a checkpoint it cannot use
    std::fprintf(stderr, "crackle: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "crackle: error: %s\n", e.what());
    return 1;
  }
  return 1;
}
