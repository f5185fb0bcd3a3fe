// Runs the crackle executable of the build (CRACKLE_EXE, defined by the test's CMakeLists) through
// the shell, for the tests of the program end to end.
#pragma once
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace crackle::test {

struct CommandResult {
  int code;            ///< exit code
  std::string output;  ///< stdout and stderr together
};

/// `CMD 2>&1` through the shell; the exit code is −1 when the command did not exit normally.
inline CommandResult run_shell(const std::string& cmd) {
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return {-1, "popen failed: " + cmd};
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), p) != nullptr) out += buf.data();
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

/// `crackle ARGS 2>&1`; ARGS is passed to the shell as it is (quote paths yourself).
inline CommandResult run_crackle(const std::string& args) { return run_shell(std::string(CRACKLE_EXE) + " " + args); }

}  // namespace crackle::test
