#include "figures/fit_plot.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "ensemble/process_pool.hpp"
#include "figures/scripts.hpp"

namespace crackle::figures {
namespace fs = std::filesystem;

FitPlot draw_fit_plot(const analysis::fit::Sample& sample, const analysis::fit::FitResult& r, const fs::path& out,
                      const std::string& python, const std::string& scripts) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("crackle_fit_{}", ::getpid());
  fs::create_directories(dir);
  const fs::path data = dir / "plot.json";
  std::ofstream(data) << analysis::fit::plot_json(sample, r).dump() << "\n";
  const fs::path script = find_figure_scripts("fit_plot.py", scripts) / "fit_plot.py";
  FitPlot p;
  p.python = python_interpreter(python);
  const fs::path log = dir / "plot.err";
  bool started = true;
  int code = 0;
  try {
    code = ensemble::wait_exit(
        ensemble::spawn(p.python, {p.python, script.string(), data.string(), out.string()}, log, {{}, {}, false}));
  } catch (const std::runtime_error&) {
    started = false;
  }
  std::stringstream msg;
  msg << std::ifstream(log).rdbuf();
  fs::remove_all(dir);
  p.ok = started && code == 0;
  if (!p.ok) p.log = started ? msg.str() : "could not start it";
  return p;
}

}  // namespace crackle::figures
