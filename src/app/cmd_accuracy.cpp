// crackle accuracy [--preset ci|full] [-j JOBS] -o DIR: the accuracy-versus-cost study of
// issue 6 (docs/accuracy.md). Each run is a child process `/proc/self/exe run DIR/base.toml
// --set ...` writing DIR/<setting>/seed=<k>; several run at once; a complete folder (holding
// summary.json) is skipped, so an interrupted study resumes. The statistics are in
// src/accuracy/study.cpp, the runs still to do and the report (DIR/accuracy.csv, .json, .md) in
// src/accuracy/report.cpp; this file launches the runs, draws the figure (src/figures/accuracy.py:
// DIR/accuracy.png and .pdf) and prints the outcome.
#include <fmt/format.h>
#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "accuracy/report.hpp"
#include "app/commands.hpp"
#include "ensemble/distributor.hpp"
#include "ensemble/executor.hpp"
#include "ensemble/process_pool.hpp"
#include "figures/scripts.hpp"
#include "io/output_dir.hpp"
#include "scene/scene.hpp"

namespace crackle::app {
namespace {
namespace fs = std::filesystem;
namespace acc = crackle::accuracy;
using scene::SceneError;

struct AccuracyOptions {
  std::string preset = "full";
  std::string out;
  std::string scene;              ///< base scene file; empty = the built-in small bar
  std::vector<std::string> set;   ///< extra overrides on the base scene
  std::vector<std::int64_t> seeds;
  unsigned jobs = 0;
  double energy_tolerance = 1e-2;
  std::string python;
  bool no_figure = false;
  bool dry_run = false;
  bool quiet = false;
};

/// Draws DIR/accuracy.png and .pdf with src/figures/accuracy.py; false (and the script's log on
/// stderr) when it fails.
bool draw_figure(const AccuracyOptions& opt, const fs::path& root) {
  const fs::path script = figures::find_figure_scripts("accuracy.py") / "accuracy.py";
  const std::string python = figures::python_interpreter(opt.python);
  const fs::path log = root / "accuracy_figure.log";
  const int code = ensemble::wait_exit(ensemble::spawn(
      python, {python, script.string(), (root / "accuracy.csv").string(), (root / "accuracy").string()}, log));
  if (code != 0 || !fs::exists(root / "accuracy.png")) {
    std::fprintf(stderr, "crackle accuracy: the figure script failed (exit %d):\n%s\n", code, acc::read_text(log).c_str());
    return false;
  }
  std::error_code ec;
  fs::remove(log, ec);
  return true;
}

/// Prints what the study found (families, effects that can be left out, incomplete runs).
void print_report(const AccuracyOptions& opt, const acc::Invocation& call, std::size_t n_total, const fs::path& root,
                  const acc::StudyResult& result) {
  if (!opt.quiet) {
    std::printf("crackle accuracy: %zu runs (%zu run now, %zu skipped) in %s; outputs in %s/ (accuracy.csv, "
                "accuracy.json, accuracy.md%s)\n",
                n_total, call.runs_started, call.runs_skipped, ensemble::format_duration(call.runs_wall_s).c_str(),
                root.c_str(), opt.no_figure ? "" : ", accuracy.png, accuracy.pdf");
    for (const auto& f : result.families) {
      if (f.knob == "effects") continue;
      std::printf("  %s: %s\n", f.knob.c_str(),
                  f.recommended ? fmt::format("{} ({:.1f} s/run; reference {}: {:.1f} s/run)",
                                              f.members[*f.recommended].value, f.members[*f.recommended].wall_s,
                                              f.members[f.reference].value, f.members[f.reference].wall_s)
                                      .c_str()
                                : "no setting below the scatter");
    }
    std::string drop;
    for (const auto& e : result.droppable_effects) drop += " " + e;
    std::printf("  effects that can be left out:%s\n", drop.empty() ? " none" : drop.c_str());
  }
  if (!result.failed_runs.empty()) {
    std::string list;
    for (const auto& f : result.failed_runs) list += "\n  " + (root / f).string();
    std::fprintf(stderr, "crackle accuracy: error: %zu run(s) incomplete (their observables are missing):%s\n",
                 result.failed_runs.size(), list.c_str());
  }
}

int cmd_accuracy(const AccuracyOptions& opt) {
  acc::Invocation call;
  call.started = acc::now_iso();
  call.load_start = acc::loadavg();
  const acc::Preset preset = acc::parse_preset(opt.preset);
  // Under mpirun the runs spread over the ranks (ensemble::Distributor), and the ranks of a node
  // share its cores: -j runs per rank (default: its share), threads per run the cores over all.
  ensemble::Distributor dist;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  call.jobs = opt.jobs > 0 ? opt.jobs : std::max(1u, cores / dist.local_size());
  call.threads = std::max<std::int64_t>(1, static_cast<std::int64_t>(cores / (call.jobs * dist.local_size())));

  // The base scene: the built-in small bar, or a given scene; --set on top of either.
  std::vector<std::string> base_ov;
  if (opt.scene.empty()) base_ov = acc::base_overrides();
  base_ov.insert(base_ov.end(), opt.set.begin(), opt.set.end());
  const scene::SceneDef base = opt.scene.empty() ? scene::parse_scene("", "accuracy base scene", base_ov)
                                                 : scene::load_scene(opt.scene, base_ov);
  for (std::size_t a = 0; a < opt.seeds.size(); ++a)
    for (std::size_t b = a + 1; b < opt.seeds.size(); ++b)
      if (opt.seeds[a] == opt.seeds[b]) throw SceneError(fmt::format("--seeds: seed {} given twice", opt.seeds[a]));
  acc::Plan plan = acc::make_plan(preset, base, opt.seeds);
  plan.base = base_ov;
  plan.energy_tolerance = opt.energy_tolerance;

  const fs::path root(opt.out);
  const fs::path base_toml = root / "base.toml";
  const std::string base_text = scene::to_toml(base);
  if (fs::exists(base_toml) && acc::read_text(base_toml) != base_text)
    throw SceneError(fmt::format("{}: holds the study of another base scene; resuming would mix them (use another "
                                 "-o, or remove the folder)",
                                 base_toml.string()));

  // Every run's scene is checked before anything starts.
  const std::vector<acc::PendingRun> todo = acc::pending_runs(plan, base, base_text, root, call.threads, call.runs_skipped);
  const std::size_t n_total = plan.settings.size() * plan.seeds.size();
  if (!dist.root()) {
    if (opt.dry_run || !dist.agree(false)) return 0;
  } else if (!opt.quiet || opt.dry_run)
    std::fprintf(stderr, "crackle accuracy: preset %s, %zu settings × %zu seeds = %zu runs (%zu complete, %zu to run), "
                 "%u at once, %lld thread(s) each\n",
                 acc::preset_name(preset), plan.settings.size(), plan.seeds.size(), n_total, call.runs_skipped,
                 todo.size(), call.jobs, static_cast<long long>(call.threads));
  if (opt.dry_run) {
    for (const auto& j : todo) {
      std::string ov;
      for (const auto& o : plan.settings[j.setting].overrides) ov += " " + o;
      std::printf("run %s (cost %.2g)%s\n", j.rel.c_str(), j.cost, ov.c_str());
    }
    return 0;
  }
  if (dist.root()) {
    try {
      fs::create_directories(root);
      io::write_text_atomic(base_toml, base_text);
    } catch (...) {
      dist.agree(false);
      throw;
    }
    dist.agree(true);  // the other ranks start their runs once base.toml is written
  }

  std::vector<ensemble::Run> runs;
  for (const auto& j : todo)
    runs.push_back({j.rel, fs::absolute(base_toml).string(),
                    acc::run_overrides(plan.settings[j.setting], plan.seeds[j.seed], call.threads), {}, 0});
  ensemble::ExecuteOptions ex;
  ex.jobs = call.jobs;
  ex.quiet = opt.quiet;
  ex.who = "crackle accuracy";
  ex.on_complete = [&root](const ensemble::Run& r, const ensemble::ProcessPool::Ended& ended) {
    // The CPU time of the child (its own work, whatever else the machine runs), next to it.
    const auto secs = [](const timeval& tv) { return static_cast<double>(tv.tv_sec) + 1e-6 * static_cast<double>(tv.tv_usec); };
    const rusage& ru = ended.usage;
    const nlohmann::json cost{{"cpu_s", secs(ru.ru_utime) + secs(ru.ru_stime)}, {"user_s", secs(ru.ru_utime)},
                              {"system_s", secs(ru.ru_stime)}, {"process_wall_s", ended.wall_s}, {"max_rss_kib", ru.ru_maxrss}};
    io::write_text_atomic(root / (r.rel + ".rusage.json"), cost.dump(2) + "\n");
  };
  const auto executed = ensemble::execute(runs, root, dist, ex, 0);
  if (!dist.root()) return dist.exit_code(0);
  if (executed.interrupted) {
    std::fprintf(stderr, "crackle accuracy: interrupted; run the same command again to resume.\n");
    return dist.exit_code(130);
  }
  call.runs_started = todo.size();
  call.runs_wall_s = executed.wall_s;
  call.mpi_ranks = dist.size();
  for (const auto& r : runs) {
    if (r.status == ensemble::Run::Status::failed) call.failed.push_back(r.rel);
    if (dist.mpi()) call.ran_on[r.rel] = r.rank;
  }
  // Rank 0 reads the runs back and reports; the other ranks wait for its exit code.
  int rc = 2;
  try {
    const acc::Report rep = acc::write_report(
        preset, plan, base, root, call, opt.scene.empty() ? std::string("built-in defaults + base_overrides") : opt.scene);
    rc = call.failed.empty() && rep.result.failed_runs.empty() ? 0 : 1;
    if (!opt.no_figure && !draw_figure(opt, root)) rc = 1;
    print_report(opt, call, n_total, root, rep.result);
  } catch (...) {
    dist.exit_code(2);
    throw;
  }
  return dist.exit_code(rc);
}
const RegisterCommand reg_accuracy{
    {"accuracy", "accuracy against cost: Δt, integrator, v0, resolution and each effect vs a reference (issue 6)", 70,
     [](CLI::App& sub) {
       auto opt = std::make_shared<AccuracyOptions>();
       sub.add_option("-o,--out", opt->out, "study folder: DIR/<setting>/seed=<k>, accuracy.{csv,json,md,png,pdf}")
           ->required();
       sub.add_option("--preset", opt->preset, "ci (reduced, ≈ 5 min on 2 cores) or full")
           ->check(CLI::IsMember({"ci", "full"}))
           ->capture_default_str();
       sub.add_option("-j,--jobs", opt->jobs, "runs at once (0 = number of cores)")->capture_default_str();
       sub.add_option("--seeds", opt->seeds, "seeds (specimen.seed = breaking.seed = k; default: the preset's)");
       sub.add_option("--scene", opt->scene, "base scene (default: the built-in 30 × 12 l_p bar of docs/accuracy.md)");
       sub.add_option("--set", opt->set, "override keys of the base scene: --set section.key=value ...")->take_all();
       sub.add_option("--energy-tolerance", opt->energy_tolerance,
                      "accepted |energy residual| / plate work of a setting (the residual's own criterion)")
           ->check(CLI::PositiveNumber)
           ->capture_default_str();
       sub.add_option("--python", opt->python, "Python with matplotlib (default $CRACKLE_PYTHON or /usr/bin/python3)");
       sub.add_flag("--no-figure", opt->no_figure, "do not draw accuracy.png/.pdf");
       sub.add_flag("-n,--dry-run", opt->dry_run, "print the runs still to do; start nothing");
       sub.add_flag("-q,--quiet", opt->quiet, "no progress lines");
       return std::function<int()>([opt] { return cmd_accuracy(*opt); });
     }}};

}  // namespace
}  // namespace crackle::app
