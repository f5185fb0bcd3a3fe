// Subcommands of the crackle program. Each command file registers itself with a static
// RegisterCommand object, so adding a command never touches main.cpp:
//
//   static const RegisterCommand reg{{"run", "simulate ...", 20, [](CLI::App& sub) {
//     auto opt = std::make_shared<CommonOptions>();
//     add_scene_options(sub, *opt);
//     return std::function<int()>([opt] { return cmd_run(*opt); });
//   }}};
//
// A command returns the process exit code: 0 success, 1 runtime failure, 2 bad input
// (scene, file, value out of range). main() maps SceneError to 2 and other exceptions to 1.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace crackle::app {

struct Command {
  const char* name;
  const char* help;
  int order;  ///< position in --help
  /// Adds the options to `sub` and returns the action to run when `sub` was chosen.
  std::function<std::function<int()>(CLI::App& sub)> setup;
};

std::vector<Command>& command_registry();

/// A command as main() holds it after setup: its subcommand and the action its setup returned,
/// run when CLI11 has parsed that subcommand.
struct Action {
  CLI::App* sub = nullptr;
  std::function<int()> run;
};

struct RegisterCommand {
  explicit RegisterCommand(Command c) { command_registry().push_back(std::move(c)); }
};

/// Options shared by the commands that read a scene.
struct CommonOptions {
  std::string scene;
  std::string out = "out";
  std::vector<std::string> set;  ///< --set section.key=value overrides
  bool quiet = false;
};

/// Adds SCENE, -o/--out, --set and -q/--quiet to `sub`.
void add_scene_options(CLI::App& sub, CommonOptions& opt);

int cmd_specimen(const CommonOptions& opt);
/// resume: the DIR.partial (or DIR) of an interrupted run to continue from its checkpoint.
int cmd_run(const CommonOptions& opt, const std::string& resume = {});

}  // namespace crackle::app
