// crackle sweep SCENE --set breaking.m=1,2,4 --seeds 1..K -o DIR: an ensemble of runs.
//
// A comma list in a --set value is a sweep axis; the runs are the product of all axes and the
// seeds (ensemble::make_sweep_plan). Each run is a child process of this executable
// (`/proc/self/exe run ...`) writing its own folder DIR/<axis>=<value>/.../seed=<k>; several run
// at once, over MPI ranks under mpirun, or a SLURM array task's chunk (ensemble::execute). A run
// folder that is complete (holds summary.json: `crackle run` renames DIR.partial only when it
// finished) is skipped, so an interrupted sweep resumes where it stopped. DIR/sweep.json lists
// every run with its overrides and status. See docs/analysis.md. The sweep is
// ensemble::run_sweep (src/ensemble/sweep.cpp); this file parses the options and prints the outcome.
#include <cstdio>
#include <memory>

#include "app/commands.hpp"
#include "ensemble/sweep.hpp"

namespace crackle::app {
namespace {
using ensemble::SweepOutcome;

int cmd_sweep(const ensemble::SweepOptions& opt) {
  const SweepOutcome o = ensemble::run_sweep(opt);
  const ensemble::PreparedSweep& sw = o.sweep;
  const std::size_t n_total = sw.plan.runs.size(), n_skip = sw.skipped;
  const ensemble::ExecuteResult& res = o.executed;
  switch (o.status) {
    case SweepOutcome::Status::other_rank:
      break;
    case SweepOutcome::Status::dry_run:
      for (const auto& r : sw.plan.runs) {
        std::string ov;
        for (const auto& x : r.overrides) ov += " " + x;
        std::printf("%s %s%s\n", r.status == ensemble::Run::Status::complete ? "skip" : "run", r.rel.c_str(), ov.c_str());
      }
      std::printf("crackle sweep: %zu runs, %zu complete, %zu to run (dry run: nothing started)\n", n_total, n_skip,
                  n_total - n_skip);
      break;
    case SweepOutcome::Status::slurm:
      std::printf("crackle sweep: %zu runs, %zu complete; SLURM job array written: %s\n  submit: sbatch %s\n", n_total,
                  n_skip, o.slurm_script.c_str(), o.slurm_script.c_str());
      break;
    case SweepOutcome::Status::interrupted:
      std::fprintf(stderr, "crackle sweep: interrupted; %zu/%zu runs complete. Run the same command again to resume.\n",
                   n_skip + res.ended - res.failed, n_total);
      break;
    case SweepOutcome::Status::done:
      if (!opt.quiet)
        std::printf("crackle sweep: %zu runs in %s: %zu done, %zu skipped (complete), %zu failed; %s\n", n_total,
                    ensemble::format_duration(res.wall_s).c_str(), res.ended - res.failed, n_skip, res.failed,
                    sw.manifest.c_str());
      if (!o.failed.empty()) {
        std::string list;
        for (const auto& f : o.failed)
          list += "\n  " + (sw.root / f).string() + "  (log: " + (sw.root / f).string() + ".log)";
        std::fprintf(stderr, "crackle sweep: error: %zu run(s) failed:%s\n", o.failed.size(), list.c_str());
      }
      break;
  }
  return o.exit_code;
}

const RegisterCommand reg_sweep{
    {"sweep", "run an ensemble: the product of --set lists (a,b,c) and --seeds, several runs at once", 30,
     [](CLI::App& sub) {
       auto opt = std::make_shared<ensemble::SweepOptions>();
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
