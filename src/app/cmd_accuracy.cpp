// crackle accuracy [--preset ci|full] [-j JOBS] -o DIR: the accuracy-versus-cost study of
// issue 6 (docs/accuracy.md). Each run is a child process `/proc/self/exe run DIR/base.toml
// --set ...` writing DIR/<setting>/seed=<k>; several run at once; a complete folder (holding
// summary.json) is skipped, so an interrupted study resumes. The statistics are in
// src/accuracy/study.cpp; this file launches the runs, reads them back and writes DIR/accuracy.csv,
// DIR/accuracy.json, DIR/accuracy.md and (src/figures/accuracy.py) DIR/accuracy.png and .pdf.
#include <fmt/format.h>
#include <sys/resource.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "analysis/events_io.hpp"
#include "accuracy/study.hpp"
#include "app/commands.hpp"
#include "app/figure_scripts.hpp"
#include "ensemble/distributor.hpp"
#include "ensemble/executor.hpp"
#include "ensemble/process_pool.hpp"
#include "io/output_dir.hpp"
#include "physics/integrator.hpp"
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

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\t')) s.pop_back();
  const auto b = s.find_first_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b);
}

std::string now_iso() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S %z", &tm);
  return buf;
}

std::string loadavg() { return trim(slurp("/proc/loadavg")); }

nlohmann::json machine_info() {
  nlohmann::json m;
  std::string model;
  std::istringstream cpu(slurp("/proc/cpuinfo"));
  for (std::string line; std::getline(cpu, line);)
    if (line.rfind("model name", 0) == 0) {
      model = trim(line.substr(line.find(':') + 1));
      break;
    }
  m["cpu"] = model;
  m["cores"] = std::thread::hardware_concurrency();
  utsname u{};
  if (uname(&u) == 0) m["system"] = fmt::format("{} {} {}", u.sysname, u.release, u.machine);
  return m;
}

struct Job {
  std::size_t setting = 0, seed = 0;
  double cost = 0.0;  ///< relative estimate, to start the longest first
  std::string rel;
};

/// What this invocation of the study did (accuracy.json, invocations.json).
struct Invocation {
  std::string started, load_start;  ///< when, and the load average then
  std::size_t n_started = 0, skipped = 0;
  unsigned jobs = 0;
  std::int64_t threads = 0;
  double runs_wall = 0.0;
  std::vector<std::string> failed;  ///< runs that ended without a complete folder
  int mpi_ranks = 1;                ///< under mpirun: the ranks, and which one ran each run (by folder)
  std::map<std::string, int> ran_on;
};
int report(const AccuracyOptions& opt, acc::Preset preset, const acc::Plan& plan, const scene::SceneDef& base,
           const fs::path& root, const Invocation& inv);

int cmd_accuracy(const AccuracyOptions& opt) {
  const std::string started = now_iso(), load_start = loadavg();
  const acc::Preset preset = acc::parse_preset(opt.preset);
  // Under mpirun the runs spread over the ranks (ensemble::Distributor), and the ranks of a node
  // share its cores: -j runs per rank (default: its share), threads per run the cores over all.
  ensemble::Distributor dist;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const unsigned jobs = opt.jobs > 0 ? opt.jobs : std::max(1u, cores / dist.local_size());
  const std::int64_t threads = std::max<std::int64_t>(1, static_cast<std::int64_t>(cores / (jobs * dist.local_size())));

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
  if (fs::exists(base_toml) && slurp(base_toml) != base_text)
    throw SceneError(fmt::format("{}: holds the study of another base scene; resuming would mix them (use another "
                                 "-o, or remove the folder)",
                                 base_toml.string()));

  // Every run's scene is checked before anything starts.
  std::vector<Job> todo;
  std::size_t skipped = 0;
  const double h_base = physics::stability_limit_h(base.integrator.scheme, base.integrator.gear_c0);
  for (std::size_t s = 0; s < plan.settings.size(); ++s)
    for (std::size_t k = 0; k < plan.seeds.size(); ++k) {
      const auto& st = plan.settings[s];
      const auto ov = acc::run_overrides(st, plan.seeds[k], threads);
      const scene::SceneDef d = scene::parse_scene(base_text, base_toml.string(), ov);
      const std::string rel = acc::run_folder(st, plan.seeds[k]);
      if (fs::exists(root / rel / "summary.json")) {
        ++skipped;
        continue;
      }
      const double h = d.integrator.dt_fraction * physics::stability_limit_h(d.integrator.scheme, d.integrator.gear_c0);
      const double a = d.specimen.cell_size / base.specimen.cell_size;
      const double cost = (base.integrator.dt_fraction * h_base / h) * (base.plates.speed / d.plates.speed) / (a * a * a);
      todo.push_back({s, k, cost, rel});
    }
  std::stable_sort(todo.begin(), todo.end(), [](const Job& x, const Job& y) { return x.cost > y.cost; });
  const std::size_t n_total = plan.settings.size() * plan.seeds.size();
  if (!dist.root()) {
    if (opt.dry_run || !dist.agree(false)) return 0;
  } else if (!opt.quiet || opt.dry_run)
    std::fprintf(stderr, "crackle accuracy: preset %s, %zu settings × %zu seeds = %zu runs (%zu complete, %zu to run), "
                 "%u at once, %lld thread(s) each\n",
                 acc::preset_name(preset), plan.settings.size(), plan.seeds.size(), n_total, skipped, todo.size(), jobs,
                 static_cast<long long>(threads));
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
                    acc::run_overrides(plan.settings[j.setting], plan.seeds[j.seed], threads), {}, 0});
  ensemble::ExecuteOptions ex;
  ex.jobs = jobs;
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
  Invocation call{started, load_start, todo.size(), skipped, jobs, threads, executed.wall_s, {}, dist.size(), {}};
  for (const auto& r : runs) {
    if (r.status == ensemble::Run::Status::failed) call.failed.push_back(r.rel);
    if (dist.mpi()) call.ran_on[r.rel] = r.rank;
  }
  // Rank 0 reads the runs back and reports; the other ranks wait for its exit code.
  int rc = 2;
  try {
    rc = report(opt, preset, plan, base, root, call);
  } catch (...) {
    dist.exit_code(2);
    throw;
  }
  return dist.exit_code(rc);
}

/// Reads the runs back and writes accuracy.{csv,json,md} (and the figure); the exit code.
int report(const AccuracyOptions& opt, acc::Preset preset, const acc::Plan& plan, const scene::SceneDef& base,
           const fs::path& root, const Invocation& call) {
  const auto& [started, load_start, n_started, skipped, jobs, threads, runs_wall, failed, mpi_ranks, ran_on] = call;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t n_total = plan.settings.size() * plan.seeds.size();


  // Read back. The burst window is the same in τ for every setting of a seed: t_corr_steps × the
  // Δt of the base run of that seed (a window of t_corr_steps × each run's own Δt would make the
  // number of bursts depend on Δt through the definition alone).
  std::vector<double> t_corr(plan.seeds.size(), 0.0);
  for (std::size_t k = 0; k < plan.seeds.size(); ++k) {
    const fs::path p = root / acc::run_folder(plan.settings[0], plan.seeds[k]) / "summary.json";
    if (!fs::exists(p)) continue;
    const auto j = nlohmann::json::parse(slurp(p));
    if (j.contains("dt") && j["dt"].is_number()) t_corr[k] = base.analysis.t_corr_steps * j["dt"].get<double>();
  }
  std::vector<std::vector<acc::RunObs>> obs(plan.settings.size(), std::vector<acc::RunObs>(plan.seeds.size()));
  for (std::size_t s = 0; s < plan.settings.size(); ++s)
    for (std::size_t k = 0; k < plan.seeds.size(); ++k) {
      const fs::path dir = root / acc::run_folder(plan.settings[s], plan.seeds[k]);
      if (!fs::exists(dir / "summary.json") || !(t_corr[k] > 0)) continue;
      const auto j = nlohmann::json::parse(slurp(dir / "summary.json"));
      const auto events = analysis::read_events_csv((dir / "events.csv").string());
      obs[s][k] = acc::observe_run(j, events, t_corr[k], base.analysis.coherence * plan.settings[s].length_scale,
                                   plan.settings[s].speed_ratio);
      const fs::path cost = root / (acc::run_folder(plan.settings[s], plan.seeds[k]) + ".rusage.json");
      if (fs::exists(cost)) {
        const auto c = nlohmann::json::parse(slurp(cost));
        if (c.contains("cpu_s") && c["cpu_s"].is_number()) obs[s][k].cpu_s = c["cpu_s"].get<double>();
      }
    }
  acc::StudyResult result = acc::analyse(plan, obs);
  result.t_corr = t_corr;

  nlohmann::json j = acc::to_json(plan, result, obs);
  j["base_scene"] = opt.scene.empty() ? std::string("built-in defaults + base_overrides") : opt.scene;
  j["machine"] = machine_info();
  j["started"] = started;
  j["finished"] = now_iso();
  j["loadavg_start"] = load_start;
  j["loadavg_end"] = loadavg();
  j["jobs"] = jobs;
  j["threads_per_run"] = threads;
  if (mpi_ranks > 1) {
    j["mpi_ranks"] = mpi_ranks;
    j["mpi_rank_of_run"] = ran_on;
  }
  j["runs_started"] = n_started;
  j["runs_skipped"] = skipped;
  j["study_wall_s"] = runs_wall;
  double sum_wall = 0.0, sum_cpu = 0.0;
  for (const auto& row : obs)
    for (const auto& r : row)
      if (r.ok) {
        if (std::isfinite(r.wall_s)) sum_wall += r.wall_s;
        if (std::isfinite(r.cpu_s)) sum_cpu += r.cpu_s;
      }
  j["sum_run_wall_s"] = sum_wall;
  j["sum_run_cpu_s"] = sum_cpu;
  // Every invocation on this folder, so that a resumed study still says what the runs cost.
  const fs::path inv_path = root / "invocations.json";
  nlohmann::json inv = nlohmann::json::array();
  if (fs::exists(inv_path)) {
    try {
      inv = nlohmann::json::parse(slurp(inv_path));
    } catch (const std::exception&) {
      inv = nlohmann::json::array();
    }
    if (!inv.is_array()) inv = nlohmann::json::array();
  }
  inv.push_back({{"started", started}, {"finished", now_iso()}, {"preset", acc::preset_name(preset)},
                 {"runs_started", n_started}, {"runs_skipped", skipped}, {"jobs", jobs}, {"mpi_ranks", mpi_ranks},
                 {"runs_wall_s", runs_wall}, {"loadavg_start", load_start}, {"loadavg_end", loadavg()}});
  io::write_text_atomic(inv_path, inv.dump(2) + "\n");
  j["invocations"] = inv;
  io::write_text_atomic(root / "accuracy.csv", acc::to_csv(plan, result));
  io::write_text_atomic(root / "accuracy.json", j.dump(2) + "\n");
  std::string history;
  for (const auto& i : inv)
    history += fmt::format("\n- {}: {} runs started, {} skipped, {} at once, {} (load average {} → {})",
                           i.value("started", std::string()), i.value("runs_started", 0), i.value("runs_skipped", 0),
                           i.value("jobs", 0), ensemble::format_duration(i.value("runs_wall_s", 0.0)),
                           i.value("loadavg_start", std::string()), i.value("loadavg_end", std::string()));
  io::write_text_atomic(root / "accuracy.md",
                        fmt::format("# Accuracy study ({} preset)\n\nMachine: {} ({} cores). The runs took {:.0f} s of "
                                    "wall time and {:.0f} s of CPU time in all (each on {} thread(s)). Invocations:{}\n",
                                    acc::preset_name(preset), j["machine"]["cpu"].get<std::string>(), cores, sum_wall,
                                    sum_cpu, threads, history) +
                            acc::to_markdown(plan, result));

  int rc = failed.empty() && result.failed_runs.empty() ? 0 : 1;
  if (!opt.no_figure) {
    const fs::path script = find_figure_scripts("accuracy.py") / "accuracy.py";
    std::string python = opt.python;
    if (python.empty()) {
      const char* e = std::getenv("CRACKLE_PYTHON");
      python = (e && *e) ? e : "/usr/bin/python3";
    }
    const fs::path log = root / "accuracy_figure.log";
    const int code = ensemble::wait_exit(ensemble::spawn(
        python, {python, script.string(), (root / "accuracy.csv").string(), (root / "accuracy").string()}, log));
    if (code != 0 || !fs::exists(root / "accuracy.png")) {
      std::fprintf(stderr, "crackle accuracy: the figure script failed (exit %d):\n%s\n", code, slurp(log).c_str());
      rc = 1;
    } else {
      std::error_code ec;
      fs::remove(log, ec);
    }
  }

  if (!opt.quiet) {
    std::printf("crackle accuracy: %zu runs (%zu run now, %zu skipped) in %s; outputs in %s/ (accuracy.csv, "
                "accuracy.json, accuracy.md%s)\n",
                n_total, n_started, skipped, ensemble::format_duration(runs_wall).c_str(), root.c_str(),
                opt.no_figure ? "" : ", accuracy.png, accuracy.pdf");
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
  return rc;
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
