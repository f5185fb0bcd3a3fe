// crackle analyze DIR [-o OUT]: every complete run under DIR, pooled per (limit, m), reduced to
// tidy CSV/JSON (densities, fits with bootstrap-over-runs errors, collapse, D(m)) and, with
// --validation, the table of our numbers beside the paper's. Statistics: src/analysis/pipeline/.
#include <fmt/format.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "analysis/pipeline/pipeline.hpp"
#include "app/commands.hpp"
#include "io/output_dir.hpp"

namespace crackle::app {
namespace {
namespace fs = std::filesystem;

struct AnalyzeOptions {
  std::string dir;
  std::string out;
  std::string validation;
  pipeline::PipelineOptions pipe;
  bool skip_bad = false;
  bool t_min_at_tcorr = false;
};

int cmd_analyze(AnalyzeOptions opt) {
  opt.pipe.t_min_at_mode = !opt.t_min_at_tcorr;
  const fs::path root(opt.dir);
  if (!fs::is_directory(root)) throw std::runtime_error(fmt::format("{}: not a folder", opt.dir));
  const fs::path out = opt.out.empty() ? root / "analysis" : fs::path(opt.out);
  const auto dirs = pipeline::find_run_dirs(root, out);
  if (dirs.empty())
    throw std::runtime_error(fmt::format("{}: no complete run folders (with summary.json, scene.toml, events.csv, "
                                         "force.csv) below it",
                                         opt.dir));
  if (!opt.pipe.quiet) std::fprintf(stderr, "crackle analyze: %zu complete runs under %s\n", dirs.size(), opt.dir.c_str());

  // Loading parses the logs; it runs in threads, and the order of the result is the sorted order.
  std::vector<pipeline::RunData> runs(dirs.size());
  std::vector<std::string> errors(dirs.size());
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i = next++; i < dirs.size(); i = next++) {
      try {
        runs[i] = pipeline::load_run(dirs[i], root, opt.pipe.curve_points, opt.pipe.t_corr, opt.pipe.peak_drop,
                                     opt.pipe.peak_avalanche);
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    }
  };
  const unsigned nt = std::max(1u, opt.pipe.threads ? opt.pipe.threads : std::thread::hardware_concurrency());
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < std::min<unsigned>(nt, static_cast<unsigned>(dirs.size())); ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  std::vector<pipeline::RunData> good;
  std::size_t bad = 0;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    if (errors[i].empty()) {
      good.push_back(std::move(runs[i]));
      continue;
    }
    ++bad;
    std::fprintf(stderr, "crackle analyze: %s: %s: %s\n", opt.skip_bad ? "warning" : "error", dirs[i].c_str(),
                 errors[i].c_str());
  }
  if (bad && !opt.skip_bad) {
    std::fprintf(stderr, "crackle analyze: error: %zu run folder(s) could not be read (--skip-bad to leave them out)\n", bad);
    return 1;
  }

  const auto j = pipeline::run_pipeline(good, opt.pipe, out);
  if (!opt.validation.empty()) {
    const fs::path v(opt.validation);
    if (v.has_parent_path()) fs::create_directories(v.parent_path());
    io::write_text_atomic(v, pipeline::validation_markdown(j));
  }
  for (const auto& w : j["warnings"]) std::fprintf(stderr, "crackle analyze: warning: %s\n", w.get<std::string>().c_str());
  if (!opt.pipe.quiet) {
    std::printf("crackle analyze: %zu runs in %zu groups (limit, m) -> %s/ (analysis.json, fits.csv, ...)\n", good.size(),
                j["groups"].size(), out.c_str());
    if (!opt.validation.empty()) std::printf("  validation table: %s\n", opt.validation.c_str());
  }
  return 0;
}

const RegisterCommand reg_analyze{
    {"analyze", "pool the runs of a sweep per (limit, m): densities, fits, collapse, D(m), validation table", 40,
     [](CLI::App& sub) {
       auto opt = std::make_shared<AnalyzeOptions>();
       sub.add_option("dir", opt->dir, "folder with complete run folders (a sweep), searched recursively")->required();
       sub.add_option("-o,--out", opt->out, "output folder (default DIR/analysis)");
       sub.add_option("--validation", opt->validation, "also write the validation table (Markdown) here");
       sub.add_option("-B,--bootstrap", opt->pipe.bootstrap, "bootstrap replicates over runs for the errors (0 = none)")
           ->capture_default_str();
       sub.add_option("--seed", opt->pipe.seed, "bootstrap seed")->capture_default_str();
       sub.add_option("--bins-per-decade", opt->pipe.bins_per_decade, "log bins per decade of the densities")
           ->capture_default_str()
           ->check(CLI::Range(1, 50));
       sub.add_option("--high-disorder-m", opt->pipe.high_disorder_m,
                      "m up to this value form the high-disorder pool, larger m the low-disorder pool")
           ->capture_default_str();
       sub.add_option("--t-min-factor", opt->pipe.t_min_factor,
                      "waiting-time fits use T >= factor * t_corr (T >= t_corr by construction)")
           ->capture_default_str()
           ->check(CLI::Range(1.0, 1e6));
       sub.add_option("--t-corr", opt->pipe.t_corr,
                      "burst correlation time [tau] for every run (0 = each run's analysis.t_corr or t_corr_steps x dt)")
           ->capture_default_str()
           ->check(CLI::Range(0.0, 1e9));
       sub.add_option("--peak-drop", opt->pipe.peak_drop,
                      "force peak of every run: the largest force before it first falls below (1 - X) x its maximum so far; "
                      "1 = the largest force of the run (0 = each run's analysis.peak_drop; docs/model.md #32)")
           ->capture_default_str()
           ->check(CLI::Range(0.0, 1.0));
       sub.add_option("--peak-avalanche", opt->pipe.peak_avalanche,
                      "quasi-static runs: the force peak is also before the first avalanche that breaks at least X of the "
                      "weak line; 0 = no such end (-1 = each run's analysis.peak_avalanche; docs/model.md #33)")
           ->capture_default_str()
           ->check(CLI::Range(-1.0, 1.0));
       sub.add_flag("--t-min-at-tcorr", opt->t_min_at_tcorr,
                    "fit waiting times from factor * t_corr, not from the mode of P(T) (default: the larger)");
       sub.add_option("-j,--threads", opt->pipe.threads, "threads (0 = all cores)")->capture_default_str();
       sub.add_flag("--skip-bad", opt->skip_bad, "leave out run folders that cannot be read (default: error)");
       sub.add_flag("-q,--quiet", opt->pipe.quiet, "no progress output");
       return std::function<int()>([opt] { return cmd_analyze(*opt); });
     }}};

}  // namespace
}  // namespace crackle::app
