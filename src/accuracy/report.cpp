#include "accuracy/report.hpp"

#include <fmt/format.h>
#include <sys/utsname.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "analysis/events_io.hpp"
#include "ensemble/executor.hpp"
#include "io/output_dir.hpp"
#include "physics/integrator.hpp"

namespace crackle::accuracy {
namespace fs = std::filesystem;

namespace {

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\t')) s.pop_back();
  const auto b = s.find_first_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b);
}

nlohmann::json machine_info() {
  nlohmann::json m;
  std::string model;
  std::istringstream cpu(read_text("/proc/cpuinfo"));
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

}  // namespace

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string now_iso() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S %z", &tm);
  return buf;
}

std::string loadavg() { return trim(read_text("/proc/loadavg")); }

std::vector<PendingRun> pending_runs(const Plan& plan, const scene::SceneDef& base, const std::string& base_text,
                                     const fs::path& root, std::int64_t threads, std::size_t& skipped) {
  std::vector<PendingRun> todo;
  skipped = 0;
  const fs::path base_toml = root / "base.toml";
  const double h_base = physics::stability_limit_h(base.integrator.scheme, base.integrator.gear_c0);
  for (std::size_t s = 0; s < plan.settings.size(); ++s)
    for (std::size_t k = 0; k < plan.seeds.size(); ++k) {
      const auto& st = plan.settings[s];
      const auto ov = run_overrides(st, plan.seeds[k], threads);
      const scene::SceneDef d = scene::parse_scene(base_text, base_toml.string(), ov);
      const std::string rel = run_folder(st, plan.seeds[k]);
      if (fs::exists(root / rel / "summary.json")) {
        ++skipped;
        continue;
      }
      const double h = d.integrator.dt_fraction * physics::stability_limit_h(d.integrator.scheme, d.integrator.gear_c0);
      const double a = d.specimen.cell_size / base.specimen.cell_size;
      const double cost = (base.integrator.dt_fraction * h_base / h) * (base.plates.speed / d.plates.speed) / (a * a * a);
      todo.push_back({s, k, cost, rel});
    }
  std::stable_sort(todo.begin(), todo.end(), [](const PendingRun& x, const PendingRun& y) { return x.cost > y.cost; });
  return todo;
}

Report write_report(Preset preset, const Plan& plan, const scene::SceneDef& base, const fs::path& root,
                    const Invocation& call, const std::string& base_scene) {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());

  // Read back. The burst window is the same in τ for every setting of a seed: t_corr_steps × the
  // Δt of the base run of that seed (a window of t_corr_steps × each run's own Δt would make the
  // number of bursts depend on Δt through the definition alone).
  std::vector<double> t_corr(plan.seeds.size(), 0.0);
  for (std::size_t k = 0; k < plan.seeds.size(); ++k) {
    const fs::path p = root / run_folder(plan.settings[0], plan.seeds[k]) / "summary.json";
    if (!fs::exists(p)) continue;
    const auto j = nlohmann::json::parse(read_text(p));
    if (j.contains("dt") && j["dt"].is_number()) t_corr[k] = base.analysis.t_corr_steps * j["dt"].get<double>();
  }
  std::vector<std::vector<RunObs>> obs(plan.settings.size(), std::vector<RunObs>(plan.seeds.size()));
  for (std::size_t s = 0; s < plan.settings.size(); ++s)
    for (std::size_t k = 0; k < plan.seeds.size(); ++k) {
      const fs::path dir = root / run_folder(plan.settings[s], plan.seeds[k]);
      if (!fs::exists(dir / "summary.json") || !(t_corr[k] > 0)) continue;
      const auto j = nlohmann::json::parse(read_text(dir / "summary.json"));
      const auto events = analysis::read_events_csv((dir / "events.csv").string());
      obs[s][k] = observe_run(j, events, t_corr[k], base.analysis.coherence * plan.settings[s].length_scale,
                              plan.settings[s].speed_ratio);
      const fs::path cost = root / (run_folder(plan.settings[s], plan.seeds[k]) + ".rusage.json");
      if (fs::exists(cost)) {
        const auto c = nlohmann::json::parse(read_text(cost));
        if (c.contains("cpu_s") && c["cpu_s"].is_number()) obs[s][k].cpu_s = c["cpu_s"].get<double>();
      }
    }
  Report rep;
  rep.result = analyse(plan, obs);
  rep.result.t_corr = t_corr;

  nlohmann::json j = to_json(plan, rep.result, obs);
  j["base_scene"] = base_scene;
  j["machine"] = machine_info();
  j["started"] = call.started;
  j["finished"] = now_iso();
  j["loadavg_start"] = call.load_start;
  j["loadavg_end"] = loadavg();
  j["jobs"] = call.jobs;
  j["threads_per_run"] = call.threads;
  if (call.mpi_ranks > 1) {
    j["mpi_ranks"] = call.mpi_ranks;
    j["mpi_rank_of_run"] = call.ran_on;
  }
  j["runs_started"] = call.runs_started;
  j["runs_skipped"] = call.runs_skipped;
  j["study_wall_s"] = call.runs_wall_s;
  for (const auto& row : obs)
    for (const auto& r : row)
      if (r.ok) {
        if (std::isfinite(r.wall_s)) rep.sum_run_wall_s += r.wall_s;
        if (std::isfinite(r.cpu_s)) rep.sum_run_cpu_s += r.cpu_s;
      }
  j["sum_run_wall_s"] = rep.sum_run_wall_s;
  j["sum_run_cpu_s"] = rep.sum_run_cpu_s;
  // Every invocation on this folder, so that a resumed study still says what the runs cost.
  const fs::path inv_path = root / "invocations.json";
  nlohmann::json inv = nlohmann::json::array();
  if (fs::exists(inv_path)) {
    try {
      inv = nlohmann::json::parse(read_text(inv_path));
    } catch (const std::exception&) {
      inv = nlohmann::json::array();
    }
    if (!inv.is_array()) inv = nlohmann::json::array();
  }
  inv.push_back({{"started", call.started}, {"finished", now_iso()}, {"preset", preset_name(preset)},
                 {"runs_started", call.runs_started}, {"runs_skipped", call.runs_skipped}, {"jobs", call.jobs},
                 {"mpi_ranks", call.mpi_ranks}, {"runs_wall_s", call.runs_wall_s}, {"loadavg_start", call.load_start},
                 {"loadavg_end", loadavg()}});
  io::write_text_atomic(inv_path, inv.dump(2) + "\n");
  j["invocations"] = inv;
  io::write_text_atomic(root / "accuracy.csv", to_csv(plan, rep.result));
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
                                    preset_name(preset), j["machine"]["cpu"].get<std::string>(), cores,
                                    rep.sum_run_wall_s, rep.sum_run_cpu_s, call.threads, history) +
                            to_markdown(plan, rep.result));
  return rep;
}

}  // namespace crackle::accuracy
