// crackle fit FILE: the crackling-noise statistics of any data set (issue 22): x_min by Clauset's
// KS method, five laws by maximum likelihood, bootstrap errors, goodness-of-fit p-values and
// likelihood ratios. This file parses the options, calls analysis::fit::fit_dataset and prints;
// the statistics are in src/analysis/fit/, the plot is drawn by src/figures/fit_plot.py.
#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "analysis/fit/dataset.hpp"
#include "app/commands.hpp"
#include "app/figure_scripts.hpp"

extern char** environ;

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

std::string num(double v, int prec = 6) {
  if (!std::isfinite(v)) return "-";
  return fmt::format("{:.{}g}", v, prec);
}

std::string pm(const af::Estimate& e, int prec = 6) {
  return std::isfinite(e.sd) ? fmt::format("{} +- {}", num(e.value, prec), num(e.sd, 2))
                             : num(e.value, prec);
}

void print_table(const af::FitResult& r) {
  std::printf(
      "crackle fit %s%s: %zu values%s, %s%s\n", r.source.c_str(),
      r.column.empty() ? "" : fmt::format(" [column {}]", r.column).c_str(), r.n,
      r.n_above_xmax ? fmt::format(" ({} above x_max dropped)", r.n_above_xmax).c_str() : "",
      r.discrete ? "discrete" : "continuous",
      r.discrete_auto
          ? (r.discrete ? " (detected: every value is an integer; --continuous to override)"
                        : " (detected: not every value is an integer)")
          : " (as asked)");
  if (r.scale != 1.0) std::printf("values scaled by %s\n", num(r.scale).c_str());
  std::printf("x_min = %s (%s), n_tail = %s, largest value %s%s\n", pm(r.xmin).c_str(),
              r.xmin_auto ? "Clauset's KS scan" : "fixed", pm(r.n_tail).c_str(),
              num(r.tail_max).c_str(),
              std::isfinite(r.xmax) ? fmt::format(", x_max = {}", num(r.xmax)).c_str() : "");
  std::printf(
      "errors: bootstrap over the data, B = %zu%s; p: semi-parametric bootstrap, %zu replicates "
      "per law "
      "(p <= 0.1 rules the law out)\n\n",
      r.bootstrap, r.boot_failed ? fmt::format(" ({} failed)", r.boot_failed).c_str() : "", r.gof);
  std::printf("%-22s %14s %10s %6s  %s\n", "model", "log L", "KS D", "p",
              "parameters (+- bootstrap sd)");
  for (const auto& m : r.models) {
    if (!m.ok) {
      std::printf("%-22s %s\n", af::family_label(m.family), ("not fitted: " + m.error).c_str());
      continue;
    }
    std::string ps;
    for (const auto& e : m.params) ps += (ps.empty() ? "" : ", ") + e.name + " = " + pm(e);
    std::printf("%-22s %14.3f %10.5f %6s  %s%s\n", af::family_label(m.family), m.log_likelihood,
                m.ks, std::isfinite(m.p) ? fmt::format("{:.3f}", m.p).c_str() : "-", ps.c_str(),
                m.note.empty() ? "" : ("  [" + m.note + "]").c_str());
  }
  if (!r.comparisons.empty()) {
    std::printf(
        "\nlikelihood ratios on the tail (R > 0 favours the first law; p small: the sign of R is "
        "significant)\n");
    std::printf("%-46s %12s %10s %8s  %s\n", "", "R", "R/(√n σ)", "p", "test");
    for (const auto& c : r.comparisons)
      std::printf("%-46s %12.4f %10.4f %8.4f  %s\n",
                  fmt::format("{} vs {}", af::family_label(c.a), af::family_label(c.b)).c_str(),
                  c.R, c.normalized, c.p,
                  c.nested ? fmt::format("nested, chi2_{}", c.dof).c_str() : "Vuong");
  }
}

int draw_plot(const FitCmdOptions& opt, const af::Sample& s, const af::FitResult& r) {
  const fs::path out(opt.plot);
  const fs::path dir = fs::temp_directory_path() / fmt::format("crackle_fit_{}", ::getpid());
  fs::create_directories(dir);
  const fs::path data = dir / "plot.json";
  std::ofstream(data) << af::plot_json(s, r).dump() << "\n";
  const fs::path scripts = find_figure_scripts("fit_plot.py", opt.scripts);
  std::string python = opt.python;
  if (python.empty()) {
    const char* e = std::getenv("CRACKLE_PYTHON");
    python = (e && *e) ? e : "/usr/bin/python3";
  }
  std::vector<std::string> args{python, (scripts / "fit_plot.py").string(), data.string(),
                                out.string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string err = (dir / "plot.err").string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  int status = 0;
  if (rc == 0)
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
  std::stringstream msg;
  msg << std::ifstream(err).rdbuf();
  fs::remove_all(dir);
  if (rc != 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr,
                 "crackle fit: error: --plot %s: %s failed (it needs matplotlib and numpy; "
                 "--python to choose another):\n%s\n",
                 opt.plot.c_str(), python.c_str(),
                 rc != 0 ? "could not start it" : msg.str().c_str());
    return 1;
  }
  if (!opt.quiet) std::fprintf(stderr, "crackle fit: plot written to %s\n", opt.plot.c_str());
  return 0;
}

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
      print_table(r);
    }
    if (!opt.plot.empty()) return draw_plot(opt, s, r);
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
