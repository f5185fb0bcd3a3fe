#include "ensemble/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <thread>

#include "ensemble/distributor.hpp"
#include "io/output_dir.hpp"
#include "scene/scene.hpp"

namespace crackle::ensemble {
namespace fs = std::filesystem;
using scene::SceneError;

namespace {
void check_array_task(const SweepOptions& opt) {
  if (opt.array_task >= 0 && (opt.array_tasks == 0 || static_cast<unsigned>(opt.array_task) >= opt.array_tasks))
    throw SceneError(fmt::format("--array-task {}: expected 0 ≤ task < --array-tasks ({})", opt.array_task, opt.array_tasks));
}
}  // namespace

PreparedSweep prepare_sweep(const SweepOptions& opt, unsigned ranks_on_node) {
  check_array_task(opt);
  PreparedSweep p;
  SweepRequest& req = p.req;
  req.set = opt.set;
  // A SLURM array's runs use the cores of their task: run.threads = --slurm-cpus unless set.
  if (opt.slurm && std::none_of(req.set.begin(), req.set.end(), [](const std::string& k) { return k.rfind("run.threads=", 0) == 0; }))
    req.set.push_back(fmt::format("run.threads={}", opt.array.cpus));
  // Under MPI the ranks of a node share its cores: -j runs per rank (default: its share of the
  // cores), and threads per run the cores over all runs at once on the node.
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const unsigned ranks = std::max(1u, ranks_on_node);
  const unsigned jobs = opt.jobs > 0 ? opt.jobs : std::max(1u, cores / ranks);
  if (!fs::exists(opt.scene)) throw SceneError(fmt::format("{}: no such scene file", opt.scene));
  req.scene = fs::absolute(opt.scene).lexically_normal().string();
  req.seeds = opt.seeds;
  req.reuse = opt.reuse;
  req.redraw = opt.redraw;
  req.jobs = jobs;
  req.concurrent = jobs * ranks;
  p.plan = make_sweep_plan(req);
  // Every run's scene is checked before anything starts: a typo fails the sweep, not run 17.
  for (const auto& r : p.plan.runs) (void)scene::load_scene(req.scene, r.overrides);
  p.root = opt.out;
  p.manifest = p.root / "sweep.json";
  p.skipped = mark_complete(p.plan.runs, p.root);
  return p;
}

std::vector<std::string> sweep_args(const SweepOptions& opt, const PreparedSweep& sweep) {
  std::vector<std::string> a{"sweep", sweep.req.scene, "-o", fs::absolute(sweep.root).lexically_normal().string()};
  if (!sweep.req.set.empty()) {
    a.emplace_back("--set");
    a.insert(a.end(), sweep.req.set.begin(), sweep.req.set.end());
  }
  a.insert(a.end(), {"--seeds", opt.seeds});
  if (opt.redraw) a.emplace_back("--redraw-structure");
  if (opt.force) a.emplace_back("--force");
  return a;
}

SweepOutcome run_sweep(const SweepOptions& opt) {
  const bool task_mode = opt.array_task >= 0;
  check_array_task(opt);  // before MPI starts
  Distributor dist;
  if (task_mode) dist.chunk(static_cast<unsigned>(opt.array_task), opt.array_tasks);
  SweepOutcome o;
  o.sweep = prepare_sweep(opt, dist.local_size());
  PreparedSweep& sw = o.sweep;
  const fs::path& root = sw.root;
  const fs::path& sj = sw.manifest;
  if (opt.dry_run) {
    o.status = dist.root() ? SweepOutcome::Status::dry_run : SweepOutcome::Status::other_rank;
    return o;
  }

  auto sweep_doc = [&] {
    auto j = sweep_manifest(sw.req, sw.plan);
    if (dist.mpi()) j["mpi_ranks"] = dist.size();
    return j;
  };
  // The manifest: an existing one must be of this sweep; a new one is written (array tasks only
  // read it: they write slurm/task-K.json). Rank 0 checks it; the other ranks start only on its word.
  auto check = [&] {
    fs::create_directories(root);
    if (task_mode && !fs::exists(sj))
      throw SceneError(fmt::format("{}: no sweep manifest: an array task runs a sweep that crackle sweep --slurm wrote", sj.string()));
    if (!opt.force) check_manifest(sj, sweep_manifest(sw.req, sw.plan));
    if (!task_mode) io::write_text_atomic(sj, sweep_doc().dump(2) + "\n");
  };
  if (dist.root()) {
    try {
      check();
    } catch (...) {
      dist.agree(false);
      throw;
    }
    dist.agree(true);
  } else if (!dist.agree(false)) {
    o.status = SweepOutcome::Status::other_rank;
    o.exit_code = 2;  // rank 0 found the sweep.json of another sweep
    return o;
  }
  if (opt.slurm) {
    o.status = SweepOutcome::Status::slurm;
    o.slurm_script = write_slurm_array(root, sweep_args(opt, sw), opt.array, sw.plan.runs.size() - sw.skipped);
    return o;
  }

  ExecuteOptions ex;
  ex.jobs = sw.req.jobs;
  ex.quiet = opt.quiet;
  o.executed = execute(sw.plan.runs, root, dist, ex, sw.skipped);
  if (!dist.root()) {
    o.status = SweepOutcome::Status::other_rank;
    o.exit_code = dist.exit_code(0);
    return o;
  }
  if (task_mode) {
    // This task's runs only; sweep.json stays the manifest (tasks run at once and never write it).
    auto j = sweep_doc();
    nlohmann::json mine_j = nlohmann::json::array();
    for (std::size_t k = 0; k < sw.plan.runs.size(); ++k)
      if (dist.in_chunk(k)) mine_j.push_back(j["runs"][k]);
    j["runs"] = mine_j;
    j["array_task"] = opt.array_task;
    j["array_tasks"] = opt.array_tasks;
    fs::create_directories(root / "slurm");
    io::write_text_atomic(root / "slurm" / fmt::format("task-{}.json", opt.array_task), j.dump(2) + "\n");
  } else {
    io::write_text_atomic(sj, sweep_doc().dump(2) + "\n");
  }

  for (const auto& r : sw.plan.runs)
    if (r.status == Run::Status::failed) o.failed.push_back(r.rel);
  if (o.executed.interrupted) {
    o.status = SweepOutcome::Status::interrupted;
    o.exit_code = dist.exit_code(130);
    return o;
  }
  o.status = SweepOutcome::Status::done;
  o.exit_code = dist.exit_code(o.failed.empty() ? 0 : 1);
  return o;
}

}  // namespace crackle::ensemble
