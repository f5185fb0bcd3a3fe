// `crackle sweep` as a library (issue 19: moved from src/app/cmd_sweep.cpp): the run list of a
// sweep (the product of its --set axes and seeds, make_sweep_plan), its manifest DIR/sweep.json,
// and its runs through execute() here, over MPI ranks, or written as a SLURM job array whose tasks
// come back here with array_task set. A complete run folder is skipped, so a sweep resumes.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "ensemble/executor.hpp"
#include "ensemble/plan.hpp"
#include "ensemble/slurm.hpp"

namespace crackle::ensemble {

struct SweepOptions {
  std::string scene;              ///< the scene file
  std::string out;                ///< the sweep folder
  std::vector<std::string> set;   ///< --set items; a comma list is an axis
  std::string seeds = "1";        ///< --seeds
  bool reuse = false, redraw = false;
  unsigned jobs = 0;              ///< runs at once per process (0: its share of the cores)
  bool quiet = false;
  bool dry_run = false;           ///< list the runs and which are complete; start nothing
  bool force = false;             ///< resume over a manifest of another sweep
  bool slurm = false;             ///< write DIR/sweep.json and DIR/slurm/array.sh; run nothing
  SlurmArray array;               ///< the array's tasks, cores, time limit and #SBATCH lines
  int array_task = -1;            ///< ≥ 0: run only this array task's chunk (index % array_tasks)
  unsigned array_tasks = 0;
};

/// The sweep before anything runs.
struct PreparedSweep {
  SweepRequest req;        ///< the scene (absolute), the --set items in effect, jobs
  SweepPlan plan;          ///< its runs, those complete already marked so
  std::size_t skipped = 0; ///< complete runs
  std::filesystem::path root, manifest;  ///< the sweep folder and its sweep.json
};

/// The plan of a sweep: options checked (array task, scene file), every run's scene parsed,
/// complete runs marked; `ranks_on_node` processes share this node's cores. Throws
/// scene::SceneError for bad input. Writes nothing and starts nothing.
PreparedSweep prepare_sweep(const SweepOptions& opt, unsigned ranks_on_node = 1);

/// The words after the executable that run this sweep again (the SLURM array's entry point).
std::vector<std::string> sweep_args(const SweepOptions& opt, const PreparedSweep& sweep);

struct SweepOutcome {
  enum class Status {
    other_rank,   ///< an MPI rank other than 0 (or one told not to start): rank 0 reports
    dry_run,      ///< nothing started
    slurm,        ///< the job array was written (slurm_script)
    interrupted,  ///< SIGINT/SIGTERM: the same call again resumes
    done,         ///< every run ended (failed: those that failed)
  } status = Status::done;
  PreparedSweep sweep;
  ExecuteResult executed;
  std::filesystem::path slurm_script;
  std::vector<std::string> failed;  ///< folders (relative) of the runs that failed
  int exit_code = 0;                ///< the process's exit code, the same on every rank
};

/// The whole sweep: prepare_sweep, the manifest checked and written (rank 0 first; under
/// mpirun the other ranks start on its word), then the runs (execute) or the SLURM array.
/// Exit code: 0, 1 when a run failed, 130 when interrupted, 2 on a rank told that rank 0 refused
/// the manifest. Call it from the crackle executable only: each run is `/proc/self/exe run ...`.
SweepOutcome run_sweep(const SweepOptions& opt);

}  // namespace crackle::ensemble
