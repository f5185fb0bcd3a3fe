// Subcommands of the crackle program. Each returns the process exit code:
// 0 success, 1 runtime failure, 2 bad input (scene, file, value out of range).
#pragma once

#include <string>
#include <vector>

namespace crackle::app {

struct CommonOptions {
  std::string scene;
  std::string out;
  std::vector<std::string> set;  ///< --set section.key=value overrides
  bool quiet = false;
};

int cmd_specimen(const CommonOptions& opt);
int cmd_run(const CommonOptions& opt);
int cmd_scene(const CommonOptions& opt, bool keys_markdown);

}  // namespace crackle::app
