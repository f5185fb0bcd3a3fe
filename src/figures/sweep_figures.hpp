// Every figure of the paper's results from the analysis of a sweep: what `crackle figures` does
// (issue 19: moved from src/app/cmd_figures.cpp). The matplotlib scripts (fig_*.py beside this
// file) only read DIR/analysis/*.csv|json and draw; if the analysis is missing (or reanalyze) it
// is computed first (src/analysis/pipeline), so one call turns a sweep into the figures (and the
// validation table). Rendered frames found under DIR (**/frames/*.png) give snapshot_<limit>.png.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "analysis/pipeline/pipeline.hpp"

namespace crackle::figures {

struct FiguresOptions {
  std::string dir;         ///< sweep folder, or an analysis folder (holding analysis.json)
  std::string out;         ///< figure folder (empty: DIR/figures)
  std::string analysis;    ///< analysis folder (empty: DIR if it holds analysis.json, else DIR/analysis)
  std::string python;      ///< empty: python_interpreter's default
  std::string scripts;     ///< folder of the fig_*.py (empty: find_figure_scripts)
  std::string validation;  ///< also write the validation table (Markdown) here
  std::string frames;      ///< where to look for rendered frames (empty: DIR)
  bool reanalyze = false;  ///< run the analysis even if it exists
  pipeline::PipelineOptions pipe;  ///< the analysis's options; pipe.quiet: no progress on stderr
};

struct FiguresResult {
  std::filesystem::path figdir, analysis;
  std::size_t scripts = 0;            ///< fig_*.py run
  std::vector<std::string> produced;  ///< the files written, by name
  std::vector<std::string> failures;  ///< per failed script: "NAME.py (exit N):\n" and its stderr
};

/// Runs every fig_*.py (in name order) on the analysis, each with MPLBACKEND=Agg, copies the
/// latest rendered frame per limit and writes the validation table. Progress on stderr unless
/// opt.pipe.quiet. Throws std::runtime_error when DIR is no folder, there is nothing to analyse,
/// the Python cannot import matplotlib/numpy or there are no scripts; a script that fails is
/// listed in `failures`, the others still run.
FiguresResult draw_sweep_figures(const FiguresOptions& opt);

/// The latest rendered frame per limit: ROOT/**/frames/*.png, the limit from the run's scene.toml.
std::map<std::string, std::filesystem::path> latest_frames(const std::filesystem::path& root);

}  // namespace crackle::figures
