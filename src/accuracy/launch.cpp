#include "accuracy/launch.hpp"

#include <fmt/format.h>
#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "ensemble/distributor.hpp"
#include "ensemble/executor.hpp"
#include "ensemble/process_pool.hpp"
#include "figures/scripts.hpp"
#include "io/output_dir.hpp"

namespace crackle::accuracy {
namespace fs = std::filesystem;
using scene::SceneError;

namespace {

/// Draws DIR/accuracy.png and .pdf with src/figures/accuracy.py; false when it fails (exit code
/// nonzero, or no accuracy.png), with the script's exit code and log in `o`.
bool draw_figure(const std::string& python_given, const fs::path& root, StudyOutcome& o) {
  const fs::path script = figures::find_figure_scripts("accuracy.py") / "accuracy.py";
  const std::string python = figures::python_interpreter(python_given);
  const fs::path log = root / "accuracy_figure.log";
  o.figure_exit = ensemble::wait_exit(ensemble::spawn(
      python, {python, script.string(), (root / "accuracy.csv").string(), (root / "accuracy").string()}, log));
  if (o.figure_exit != 0 || !fs::exists(root / "accuracy.png")) {
    o.figure_failed = true;
    o.figure_log = read_text(log);
    return false;
  }
  std::error_code ec;
  fs::remove(log, ec);
  return true;
}

}  // namespace

PreparedStudy prepare_study(const StudyOptions& opt, unsigned ranks_on_node) {
  PreparedStudy p;
  Invocation& call = p.call;
  call.started = now_iso();
  call.load_start = loadavg();
  p.preset = parse_preset(opt.preset);
  // Under mpirun the ranks of a node share its cores: -j runs per rank (default: its share),
  // threads per run the cores over all.
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const unsigned ranks = std::max(1u, ranks_on_node);
  call.jobs = opt.jobs > 0 ? opt.jobs : std::max(1u, cores / ranks);
  call.threads = std::max<std::int64_t>(1, static_cast<std::int64_t>(cores / (call.jobs * ranks)));

  // The base scene: the built-in small bar, or a given scene; --set on top of either.
  std::vector<std::string> base_ov;
  if (opt.scene.empty()) base_ov = base_overrides();
  base_ov.insert(base_ov.end(), opt.set.begin(), opt.set.end());
  p.base = opt.scene.empty() ? scene::parse_scene("", "accuracy base scene", base_ov)
                             : scene::load_scene(opt.scene, base_ov);
  for (std::size_t a = 0; a < opt.seeds.size(); ++a)
    for (std::size_t b = a + 1; b < opt.seeds.size(); ++b)
      if (opt.seeds[a] == opt.seeds[b]) throw SceneError(fmt::format("--seeds: seed {} given twice", opt.seeds[a]));
  p.plan = make_plan(p.preset, p.base, opt.seeds);
  p.plan.base = base_ov;
  p.plan.energy_tolerance = opt.energy_tolerance;

  const fs::path root(opt.out);
  const fs::path base_toml = root / "base.toml";
  p.base_text = scene::to_toml(p.base);
  if (fs::exists(base_toml) && read_text(base_toml) != p.base_text)
    throw SceneError(fmt::format("{}: holds the study of another base scene; resuming would mix them (use another "
                                 "-o, or remove the folder)",
                                 base_toml.string()));
  // Every run's scene is checked before anything starts.
  p.todo = pending_runs(p.plan, p.base, p.base_text, root, call.threads, call.runs_skipped);
  p.n_total = p.plan.settings.size() * p.plan.seeds.size();
  return p;
}

StudyOutcome run_study(const StudyOptions& opt) {
  ensemble::Distributor dist;
  StudyOutcome o;
  o.study = prepare_study(opt, dist.local_size());
  const PreparedStudy& st = o.study;
  Invocation call = st.call;
  const fs::path root(opt.out);
  const fs::path base_toml = root / "base.toml";
  if (!dist.root()) {
    o.status = StudyOutcome::Status::other_rank;
    if (opt.dry_run || !dist.agree(false)) return o;
  } else if (!opt.quiet || opt.dry_run)
    std::fprintf(stderr, "crackle accuracy: preset %s, %zu settings × %zu seeds = %zu runs (%zu complete, %zu to run), "
                 "%u at once, %lld thread(s) each\n",
                 preset_name(st.preset), st.plan.settings.size(), st.plan.seeds.size(), st.n_total, call.runs_skipped,
                 st.todo.size(), call.jobs, static_cast<long long>(call.threads));
  if (opt.dry_run) {
    o.status = StudyOutcome::Status::dry_run;
    return o;
  }
  if (dist.root()) {
    try {
      fs::create_directories(root);
      io::write_text_atomic(base_toml, st.base_text);
    } catch (...) {
      dist.agree(false);
      throw;
    }
    dist.agree(true);  // the other ranks start their runs once base.toml is written
  }

  std::vector<ensemble::Run> runs;
  for (const auto& j : st.todo)
    runs.push_back({j.rel, fs::absolute(base_toml).string(),
                    run_overrides(st.plan.settings[j.setting], st.plan.seeds[j.seed], call.threads), {}, 0});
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
  if (!dist.root()) {
    o.exit_code = dist.exit_code(0);
    return o;
  }
  if (executed.interrupted) {
    o.status = StudyOutcome::Status::interrupted;
    o.exit_code = dist.exit_code(130);
    return o;
  }
  call.runs_started = st.todo.size();
  call.runs_wall_s = executed.wall_s;
  call.mpi_ranks = dist.size();
  for (const auto& r : runs) {
    if (r.status == ensemble::Run::Status::failed) call.failed.push_back(r.rel);
    if (dist.mpi()) call.ran_on[r.rel] = r.rank;
  }
  o.study.call = call;
  // Rank 0 reads the runs back and reports; the other ranks wait for its exit code.
  int rc = 2;
  try {
    const Report rep = write_report(st.preset, st.plan, st.base, root, call,
                                    opt.scene.empty() ? std::string("built-in defaults + base_overrides") : opt.scene);
    o.result = rep.result;
    rc = call.failed.empty() && rep.result.failed_runs.empty() ? 0 : 1;
    if (!opt.no_figure && !draw_figure(opt.python, root, o)) rc = 1;
  } catch (...) {
    dist.exit_code(2);
    throw;
  }
  o.status = StudyOutcome::Status::done;
  o.exit_code = dist.exit_code(rc);
  return o;
}

}  // namespace crackle::accuracy
