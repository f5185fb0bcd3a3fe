// crackle fit FILE: the crackling-noise statistics of any data set (issue 22): x_min by Clauset's
// KS method, five laws by maximum likelihood, bootstrap errors, goodness-of-fit p-values and
// likelihood ratios. This file parses the options, calls analysis::fit::fit_dataset and prints
// its table (analysis::fit::to_table) or JSON; the statistics are in src/analysis/fit/, the plot
// is drawn by src/figures (figures::draw_fit_plot, fit_plot.py).
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <optional>

#include "analysis/fit/dataset.hpp"
#include "app/commands.hpp"
#include "figures/fit_plot.hpp"

namespace crackle::app {
namespace {
namespace fs = std::filesystem;
namespace af = crackle::analysis::fit;

struct FitCmdOptions {
  std::string file, column, xmin = "auto", plot, python, scripts;
  std::optional<double> xmax;
  double scale = 1.0;
  bool discrete = false, continuous = false, json = false, quiet = false;
  long bootstrap = 100, gof = -1;
  std::uint64_t seed = 1;
  unsigned threads = 0;
};

int cmd_fit(const FitCmdOptions& opt) {
  af::FitOptions fo;
  fo.scale = opt.scale;
  fo.xmax = opt.xmax;
  fo.seed = opt.seed;
  fo.threads = opt.threads;
  try {
    if (opt.discrete) fo.discrete = true;
    if (opt.continuous) fo.discrete = false;
    if (opt.xmin != "auto") {
      double v = 0.0;
      if (!af::parse_number(opt.xmin, v) || !(v > 0.0))
        throw af::InputError("--xmin " + opt.xmin + ": expected 'auto' or a positive number");
      fo.xmin = v;
    }
    if (opt.xmax && !(*opt.xmax > 0.0))
      throw af::InputError(fmt::format("--xmax {}: expected a positive number", *opt.xmax));
    if (opt.bootstrap < 0)
      throw af::InputError(fmt::format("-B {}: expected 0 or more replicates", opt.bootstrap));
    fo.bootstrap = static_cast<std::size_t>(opt.bootstrap);
    fo.gof = opt.gof < 0 ? fo.bootstrap : static_cast<std::size_t>(opt.gof);
    if (!opt.plot.empty()) {
      const std::string ext = fs::path(opt.plot).extension().string();
      if (ext != ".png" && ext != ".pdf")
        throw af::InputError("--plot " + opt.plot +
                             ": expected a file name ending in .png or .pdf");
    }
    const af::Sample s = af::read_sample(opt.file, opt.column);
    if (!opt.quiet && !opt.json)
      std::fprintf(stderr,
                   "crackle fit: %zu values read from %s; fitting with B = %zu, %zu p-value "
                   "replicates per law ...\n",
                   s.x.size(), opt.file.c_str(), fo.bootstrap, fo.gof);
    const af::FitResult r = af::fit_dataset(s, fo);
    if (opt.json) {
      std::printf("%s\n", af::to_json(r).dump(2).c_str());
    } else {
      std::fputs(af::to_table(r).c_str(), stdout);
    }
    if (opt.plot.empty()) return 0;
    const figures::FitPlot p = figures::draw_fit_plot(s, r, opt.plot, opt.python, opt.scripts);
    if (!p.ok) {
      std::fprintf(stderr,
                   "crackle fit: error: --plot %s: %s failed (it needs matplotlib and numpy; "
                   "--python to choose another):\n%s\n",
                   opt.plot.c_str(), p.python.c_str(), p.log.c_str());
      return 1;
    }
    if (!opt.quiet) std::fprintf(stderr, "crackle fit: plot written to %s\n", opt.plot.c_str());
    return 0;
  } catch (const af::InputError& e) {
    std::fprintf(stderr, "crackle fit: error: %s\n", e.what());
    return 2;
  }
}

const RegisterCommand reg_fit{
    {"fit",
     "fit power law, cutoffs, lognormal and exponential to any data set (Clauset's method, "
     "bootstrap, LR tests)",
     45, [](CLI::App& sub) {
       auto opt = std::make_shared<FitCmdOptions>();
       sub.add_option("file", opt->file, "data: one number per line, or a CSV/table with --column")
           ->required();
       sub.add_option("--column", opt->column,
                      "the column to fit: its header name or its number K (1 = first)");
       auto* d = sub.add_flag("--discrete", opt->discrete,
                              "integer data: exact discrete likelihoods (default: detected)");
       auto* c = sub.add_flag("--continuous", opt->continuous,
                              "continuous data, even if every value is an integer");
       d->excludes(c);
       sub.add_option("--scale", opt->scale, "multiply every value by this first")
           ->capture_default_str();
       sub.add_option("--xmin", opt->xmin,
                      "lower bound of the fitted tail: 'auto' (Clauset's KS method) or a number")
           ->capture_default_str();
       sub.add_option("--xmax", opt->xmax,
                      "upper bound of the support (values above it are dropped; default none)");
       sub.add_option("-B,--bootstrap", opt->bootstrap,
                      "bootstrap replicates for the errors (0 = none)")
           ->capture_default_str();
       sub.add_option("--gof", opt->gof,
                      "replicates for each goodness-of-fit p-value (default: as -B; 0 = none)");
       sub.add_option("--seed", opt->seed,
                      "seed of the bootstraps (the result does not depend on --threads)")
           ->capture_default_str();
       sub.add_option("-j,--threads", opt->threads, "threads (0 = all cores)")
           ->capture_default_str();
       sub.add_flag("--json", opt->json, "print the result as JSON instead of the table");
       sub.add_option(
           "--plot", opt->plot,
           "draw the CCDF and the log-binned density with every fitted law (FILE.png|pdf)");
       sub.add_option(
           "--python", opt->python,
           "Python with matplotlib for --plot (default $CRACKLE_PYTHON or /usr/bin/python3)");
       sub.add_option("--scripts", opt->scripts,
                      "folder of the figure scripts (default: found automatically)");
       sub.add_flag("-q,--quiet", opt->quiet, "no progress output");
       return std::function<int()>([opt] { return cmd_fit(*opt); });
     }}};

}  // namespace
}  // namespace crackle::app
