// crackle sweep SCENE --set breaking.m=1,2,4 --seeds 1..K -o DIR: an ensemble of runs.
//
// A comma list in a --set value is a sweep axis; the runs are the product of all axes and the
// seeds (ensemble::make_sweep_plan). Each run is a child process of this executable
// (`/proc/self/exe run ...`) writing its own folder DIR/<axis>=<value>/.../seed=<k>; several run
// at once, over MPI ranks under mpirun, or a SLURM array task's chunk (ensemble::execute). A run
// folder that is complete (holds summary.json: `crackle run` renames DIR.partial only when it
// finished) is skipped, so an interrupted sweep resumes where it stopped. DIR/sweep.json lists
// every run with its overrides and status. See docs/analysis.md.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "app/commands.hpp"
#include "ensemble/distributor.hpp"
#include "ensemble/executor.hpp"
#include "ensemble/plan.hpp"
#include "ensemble/slurm.hpp"
#include "io/output_dir.hpp"
#include "scene/scene.hpp"

namespace crackle::app {
namespace {
namespace fs = std::filesystem;
using ensemble::Run;
using scene::SceneError;

struct SweepOptions {
  std::string scene;
  std::string out;
  std::vector<std::string> set;
  std::string seeds = "1";
  bool reuse = false, redraw = false;
  unsigned jobs = 0;
  bool quiet = false;
  bool dry_run = false;
  bool force = false;
  // SLURM (docs/analysis.md, "On a cluster")
  bool slurm = false;             ///< write DIR/slurm/array.sh and the manifest; run nothing
  ensemble::SlurmArray array;     ///< --slurm-tasks, --slurm-cpus, --slurm-time, --slurm-option
  int array_task = -1;            ///< the chunk entry point: this task's runs are those with index % tasks == task
  unsigned array_tasks = 0;
};

/// The words after the executable that run this sweep again (the SLURM array's entry point).
std::vector<std::string> sweep_args(const SweepOptions& opt, const std::string& scene_abs, const fs::path& root) {
  std::vector<std::string> a{"sweep", scene_abs, "-o", fs::absolute(root).lexically_normal().string()};
  if (!opt.set.empty()) {
    a.emplace_back("--set");
    a.insert(a.end(), opt.set.begin(), opt.set.end());
  }
  a.insert(a.end(), {"--seeds", opt.seeds});
  if (opt.redraw) a.emplace_back("--redraw-structure");
  if (opt.force) a.emplace_back("--force");
  return a;
}

int cmd_sweep(const SweepOptions& opt_in) {
  SweepOptions opt = opt_in;
  const bool task_mode = opt.array_task >= 0;
  if (task_mode && (opt.array_tasks == 0 || static_cast<unsigned>(opt.array_task) >= opt.array_tasks))
    throw SceneError(fmt::format("--array-task {}: expected 0 ≤ task < --array-tasks ({})", opt.array_task, opt.array_tasks));
  // A SLURM array's runs use the cores of their task: run.threads = --slurm-cpus unless set.
  if (opt.slurm && std::none_of(opt.set.begin(), opt.set.end(), [](const std::string& k) { return k.rfind("run.threads=", 0) == 0; }))
    opt.set.push_back(fmt::format("run.threads={}", opt.array.cpus));
  ensemble::Distributor dist;
  if (task_mode) dist.chunk(static_cast<unsigned>(opt.array_task), opt.array_tasks);
  // Under MPI the ranks of a node share its cores: -j runs per rank (default: its share of the
  // cores), and threads per run the cores over all runs at once on the node.
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const unsigned jobs = opt.jobs > 0 ? opt.jobs : std::max(1u, cores / dist.local_size());
  if (!fs::exists(opt.scene)) throw SceneError(fmt::format("{}: no such scene file", opt.scene));
  ensemble::SweepRequest req;
  req.scene = fs::absolute(opt.scene).lexically_normal().string();
  req.set = opt.set;
  req.seeds = opt.seeds;
  req.reuse = opt.reuse;
  req.redraw = opt.redraw;
  req.jobs = jobs;
  req.concurrent = jobs * dist.local_size();
  ensemble::SweepPlan plan = ensemble::make_sweep_plan(req);
  // Every run's scene is checked before anything starts: a typo fails the sweep, not run 17.
  for (const auto& r : plan.runs) (void)scene::load_scene(req.scene, r.overrides);

  const fs::path root(opt.out);
  const std::size_t n_total = plan.runs.size();
  const std::size_t n_skip = ensemble::mark_complete(plan.runs, root);

  if (opt.dry_run && !dist.root()) return 0;
  if (opt.dry_run) {
    for (const auto& r : plan.runs) {
      std::string ov;
      for (const auto& o : r.overrides) ov += " " + o;
      std::printf("%s %s%s\n", r.status == Run::Status::complete ? "skip" : "run", r.rel.c_str(), ov.c_str());
    }
    std::printf("crackle sweep: %zu runs, %zu complete, %zu to run (dry run: nothing started)\n", n_total, n_skip,
                n_total - n_skip);
    return 0;
  }

  const fs::path sj = root / "sweep.json";
  auto sweep_doc = [&] {
    auto j = ensemble::sweep_manifest(req, plan);
    if (dist.mpi()) j["mpi_ranks"] = dist.size();
    return j;
  };
  // The manifest: an existing one must be of this sweep; a new one is written (array tasks only
  // read it: they write slurm/task-K.json). Rank 0 checks it; the other ranks start only on its word.
  auto check_manifest = [&] {
    fs::create_directories(root);
    if (task_mode && !fs::exists(sj))
      throw SceneError(fmt::format("{}: no sweep manifest: an array task runs a sweep that crackle sweep --slurm wrote", sj.string()));
    if (!opt.force) ensemble::check_manifest(sj, ensemble::sweep_manifest(req, plan));
    if (!task_mode) io::write_text_atomic(sj, sweep_doc().dump(2) + "\n");
  };
  if (dist.root()) {
    try {
      check_manifest();
    } catch (...) {
      dist.agree(false);
      throw;
    }
    dist.agree(true);
  } else if (!dist.agree(false)) {
    return 2;  // rank 0 found the sweep.json of another sweep
  }
  if (opt.slurm) {
    const fs::path script = ensemble::write_slurm_array(root, sweep_args(opt, req.scene, root), opt.array, n_total - n_skip);
    std::printf("crackle sweep: %zu runs, %zu complete; SLURM job array written: %s\n  submit: sbatch %s\n", n_total,
                n_skip, script.c_str(), script.c_str());
    return 0;
  }

  ensemble::ExecuteOptions ex;
  ex.jobs = jobs;
  ex.quiet = opt.quiet;
  const auto res = ensemble::execute(plan.runs, root, dist, ex, n_skip);
  if (!dist.root()) return dist.exit_code(0);
  if (task_mode) {
    // This task's runs only; sweep.json stays the manifest (tasks run at once and never write it).
    auto j = sweep_doc();
    nlohmann::json mine_j = nlohmann::json::array();
    for (std::size_t k = 0; k < plan.runs.size(); ++k)
      if (dist.in_chunk(k)) mine_j.push_back(j["runs"][k]);
    j["runs"] = mine_j;
    j["array_task"] = opt.array_task;
    j["array_tasks"] = opt.array_tasks;
    fs::create_directories(root / "slurm");
    io::write_text_atomic(root / "slurm" / fmt::format("task-{}.json", opt.array_task), j.dump(2) + "\n");
  } else {
    io::write_text_atomic(sj, sweep_doc().dump(2) + "\n");
  }

  std::vector<std::string> failed_runs;
  for (const auto& r : plan.runs)
    if (r.status == Run::Status::failed) failed_runs.push_back(r.rel);
  if (res.interrupted) {
    std::fprintf(stderr, "crackle sweep: interrupted; %zu/%zu runs complete. Run the same command again to resume.\n",
                 n_skip + res.ended - res.failed, n_total);
    return dist.exit_code(130);
  }
  if (!opt.quiet)
    std::printf("crackle sweep: %zu runs in %s: %zu done, %zu skipped (complete), %zu failed; %s\n", n_total,
                ensemble::format_duration(res.wall_s).c_str(), res.ended - res.failed, n_skip, res.failed, sj.c_str());
  if (!failed_runs.empty()) {
    std::string list;
    for (const auto& f : failed_runs) list += "\n  " + (root / f).string() + "  (log: " + (root / f).string() + ".log)";
    std::fprintf(stderr, "crackle sweep: error: %zu run(s) failed:%s\n", failed_runs.size(), list.c_str());
    return dist.exit_code(1);
  }
  return dist.exit_code(0);
}

const RegisterCommand reg_sweep{
    {"sweep", "run an ensemble: the product of --set lists (a,b,c) and --seeds, several runs at once", 30,
     [](CLI::App& sub) {
       auto opt = std::make_shared<SweepOptions>();
       sub.add_option("scene", opt->scene, "scene file (TOML), see docs/scenes.md")->required();
       sub.add_option("-o,--out", opt->out, "sweep folder: one run folder per point and seed")->required();
       sub.add_option("--set", opt->set,
                      "override scene keys: --set section.key=value ...; a comma list "
                      "(breaking.m=1,2,4) is a sweep axis")
           ->take_all();
       sub.add_option("--seeds", opt->seeds,
                      "seeds, e.g. 1..10 or 1,2,5: each sets breaking.seed (and specimen.seed with "
                      "--redraw-structure)")
           ->capture_default_str();
       auto* reuse = sub.add_flag("--reuse-structure", opt->reuse,
                                  "keep the scene's specimen.seed for every run: one tessellation across m and "
                                  "seeds, only the thresholds change (default; the paper's setting)");
       auto* redraw = sub.add_flag("--redraw-structure", opt->redraw,
                                   "set specimen.seed = seed too: each seed draws its own tessellation (shared "
                                   "by the runs of that seed across the axes)");
       reuse->excludes(redraw);
       sub.add_option("-j,--jobs", opt->jobs, "runs at once (0 = number of cores)")->capture_default_str();
       sub.add_flag("-q,--quiet", opt->quiet, "no progress line");
       sub.add_flag("-n,--dry-run", opt->dry_run, "print the runs and which are complete; start nothing");
       sub.add_flag("--force", opt->force, "resume even if DIR/sweep.json records another scene or settings");
       sub.add_flag("--slurm", opt->slurm,
                    "write DIR/sweep.json and a SLURM job array DIR/slurm/array.sh (submit it with sbatch) instead of running");
       sub.add_option("--slurm-tasks", opt->array.tasks, "array tasks (0: one per run to do, at most 1000)")->capture_default_str();
       sub.add_option("--slurm-cpus", opt->array.cpus, "cores per array task, the runs' run.threads")->capture_default_str();
       sub.add_option("--slurm-time", opt->array.time, "time limit per task (#SBATCH --time)")->capture_default_str();
       sub.add_option("--slurm-option", opt->array.options, "an extra #SBATCH line, e.g. --slurm-option '--partition=short'")
           ->take_all();
       sub.add_option("--array-task", opt->array_task,
                      "run only the chunk of this SLURM array task (the runs of index % --array-tasks == K); the entry "
                      "point of DIR/slurm/array.sh");
       sub.add_option("--array-tasks", opt->array_tasks, "the number of array tasks the sweep is split into");
       return std::function<int()>([opt] { return cmd_sweep(*opt); });
     }}};

}  // namespace
}  // namespace crackle::app
