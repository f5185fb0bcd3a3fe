#include "figures/scripts.hpp"

#include <cstdlib>
#include <stdexcept>
#include <system_error>
#include <vector>

namespace crackle::figures {
namespace fs = std::filesystem;

fs::path find_figure_scripts(const std::string& script, const std::string& given) {
  std::vector<fs::path> cands;
  if (!given.empty()) cands.emplace_back(given);
  if (const char* e = std::getenv("CRACKLE_FIGURES_DIR"); e && *e) cands.emplace_back(e);
  if (const char* e = std::getenv("CRACKLE_SOURCE_DIR"); e && *e) cands.push_back(fs::path(e) / "src" / "figures");
#ifdef CRACKLE_SOURCE_DIR
  cands.push_back(fs::path(CRACKLE_SOURCE_DIR) / "src" / "figures");
#endif
  cands.push_back(fs::path(__FILE__).parent_path());  // this file sits beside the scripts
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    cands.push_back(exe.parent_path() / "figures");
    cands.push_back(exe.parent_path().parent_path() / "share" / "crackle" / "figures");
    cands.push_back(exe.parent_path() / ".." / ".." / ".." / "src" / "figures");
    cands.push_back(exe.parent_path() / ".." / ".." / ".." / ".." / "src" / "figures");
  }
  for (const auto& c : cands)
    if (fs::exists(c / script)) return c.lexically_normal();
  std::string tried;
  for (const auto& c : cands) tried += "\n  " + c.lexically_normal().string();
  throw std::runtime_error("the figure script " + script + " is not in any of:" + tried +
                           "\n(--scripts DIR, CRACKLE_FIGURES_DIR or CRACKLE_SOURCE_DIR to point at the source tree's src/figures)");
}

std::string python_interpreter(const std::string& given) {
  if (!given.empty()) return given;
  const char* e = std::getenv("CRACKLE_PYTHON");
  return (e && *e) ? e : "/usr/bin/python3";
}

}  // namespace crackle::figures
