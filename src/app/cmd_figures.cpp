// crackle figures DIR -o FIGDIR: every figure of the paper's results from the analysis of a
// sweep. The matplotlib scripts (src/figures/fig_*.py) only read DIR/analysis/*.csv|json and draw;
// if the analysis is missing (or --reanalyze) it is computed first, so one command turns a sweep
// into the figures (and, with --validation, the validation table). Rendered frames found under
// DIR (**/frames/*.png, from `crackle run` with [render]) give snapshot_<limit>.png. All of it is
// figures::draw_sweep_figures (src/figures/sweep_figures.cpp); this file parses the options and
// prints the outcome.
#include <cstdio>
#include <memory>

#include "app/commands.hpp"
#include "figures/sweep_figures.hpp"

namespace crackle::app {
namespace {

int cmd_figures(const figures::FiguresOptions& opt) {
  const figures::FiguresResult r = figures::draw_sweep_figures(opt);
  if (!r.failures.empty()) {
    for (const auto& f : r.failures) std::fprintf(stderr, "crackle figures: error: %s\n", f.c_str());
    std::fprintf(stderr, "crackle figures: error: %zu of %zu scripts failed\n", r.failures.size(), r.scripts);
    return 1;
  }
  if (!opt.pipe.quiet)
    std::printf("crackle figures: %zu files from %zu scripts in %s (analysis %s)\n", r.produced.size(), r.scripts,
                r.figdir.c_str(), r.analysis.c_str());
  return 0;
}

const RegisterCommand reg_figures{
    {"figures", "draw every figure of the paper from the analysis of a sweep (PDF and PNG)", 50, [](CLI::App& sub) {
       auto opt = std::make_shared<figures::FiguresOptions>();
       sub.add_option("dir", opt->dir, "sweep folder (analysed into DIR/analysis if not yet), or an analysis folder")
           ->required();
       sub.add_option("-o,--out", opt->out, "figure folder (default DIR/figures)");
       sub.add_option("--analysis", opt->analysis, "analysis folder (default DIR/analysis)");
       sub.add_option("--python", opt->python, "Python with matplotlib (default $CRACKLE_PYTHON or /usr/bin/python3)");
       sub.add_option("--scripts", opt->scripts, "folder of the fig_*.py scripts (default: found automatically)");
       sub.add_option("--validation", opt->validation, "also write the validation table (Markdown) here");
       sub.add_option("--frames", opt->frames, "where to look for rendered frames (**/frames/*.png; default DIR)");
       sub.add_flag("--reanalyze", opt->reanalyze, "run the analysis again even if DIR/analysis exists");
       sub.add_option("-B,--bootstrap", opt->pipe.bootstrap, "bootstrap replicates when analysing")->capture_default_str();
       sub.add_option("--t-corr", opt->pipe.t_corr, "burst correlation time [tau] for every run when analysing (0 = the runs' own)")
           ->capture_default_str()
           ->check(CLI::Range(0.0, 1e9));
       sub.add_option("--peak-drop", opt->pipe.peak_drop,
                      "force-peak drop rule for every run when analysing (0 = the runs' own analysis.peak_drop)")
           ->check(CLI::Range(0.0, 1.0));
       sub.add_option("--peak-avalanche", opt->pipe.peak_avalanche,
                      "force-peak avalanche rule for every run when analysing (-1 = the runs' own analysis.peak_avalanche)")
           ->check(CLI::Range(-1.0, 1.0));
       sub.add_flag("-q,--quiet", opt->pipe.quiet, "less output");
       return std::function<int()>([opt] { return cmd_figures(*opt); });
     }}};

}  // namespace
}  // namespace crackle::app
