// The plot of `crackle fit --plot FILE.png|pdf` (issue 19: moved from src/app/cmd_fit.cpp): the
// numbers to draw come from analysis::fit::plot_json, fit_plot.py beside this file only draws them.
#pragma once

#include <filesystem>
#include <string>

#include "analysis/fit/dataset.hpp"

namespace crackle::figures {

struct FitPlot {
  bool ok = false;     ///< the script ran and exited 0
  std::string python;  ///< the Python that ran it
  std::string log;     ///< when not ok: the script's output, or "could not start it"
};

/// Draws `out` with fit_plot.py (found by find_figure_scripts(…, scripts)) under `python`
/// (python_interpreter). Throws std::runtime_error when the script is nowhere to be found.
FitPlot draw_fit_plot(const analysis::fit::Sample& sample, const analysis::fit::FitResult& r,
                      const std::filesystem::path& out, const std::string& python, const std::string& scripts);

}  // namespace crackle::figures
