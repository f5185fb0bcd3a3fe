// Running the accuracy study of `crackle accuracy` (issue 19: moved from src/app/cmd_accuracy.cpp):
// the base scene, the plan and the runs still to do (prepare_study, which starts nothing), then
// the runs, each a `crackle run` child process through src/ensemble (over the ranks under
// mpirun), the report (report.hpp) and the figure, src/figures/accuracy.py (run_study).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "accuracy/report.hpp"
#include "accuracy/study.hpp"
#include "scene/scene.hpp"

namespace crackle::accuracy {

struct StudyOptions {
  std::string preset = "full";     ///< "ci" or "full"
  std::string out;                 ///< the study folder
  std::string scene;               ///< base scene file; empty = the built-in small bar
  std::vector<std::string> set;    ///< extra overrides on the base scene
  std::vector<std::int64_t> seeds; ///< empty: the preset's
  unsigned jobs = 0;               ///< runs at once (per rank); 0: the cores of this rank
  double energy_tolerance = 1e-2;
  std::string python;              ///< for the figure (figures::python_interpreter)
  bool no_figure = false;
  bool dry_run = false;            ///< run_study: list what is to do, start nothing
  bool quiet = false;
};

/// The study before anything runs.
struct PreparedStudy {
  Preset preset = Preset::ci;
  scene::SceneDef base;
  std::string base_text;          ///< what OUT/base.toml holds (or will)
  Plan plan;
  std::vector<PendingRun> todo;   ///< the runs still to do, longest first
  std::size_t n_total = 0;        ///< settings × seeds
  Invocation call;                ///< started, load average, jobs, threads per run, runs skipped
};

/// Resolves the base scene and the plan and finds the runs still to do in opt.out; `ranks_on_node`
/// processes share this node's cores (jobs and threads per run follow). Throws scene::SceneError
/// for a seed given twice, a bad scene or override (every run's scene is parsed), or an
/// OUT/base.toml of another base scene. Writes nothing and starts nothing.
PreparedStudy prepare_study(const StudyOptions& opt, unsigned ranks_on_node = 1);

struct StudyOutcome {
  enum class Status {
    other_rank,   ///< an MPI rank other than 0: its runs are done, rank 0 reports
    dry_run,      ///< nothing started (study.todo: what would run)
    interrupted,  ///< SIGINT/SIGTERM: the same call again resumes
    done,         ///< the runs ended and the report is written
  } status = Status::done;
  PreparedStudy study;
  StudyResult result;           ///< done: what the report found
  bool figure_failed = false;   ///< the figure script failed or wrote no accuracy.png
  int figure_exit = 0;          ///< the script's exit code
  std::string figure_log;       ///< its output, when it failed
  int exit_code = 0;            ///< the process's exit code, the same on every rank
};

/// The whole study (prepare_study, then OUT/base.toml, the runs, OUT/<run>.rusage.json beside each
/// complete run, the report and the figure). Prints on stderr, on rank 0, the size of the study
/// (unless quiet; always in a dry run) and the runs' progress (ensemble::execute). Exit code: 0,
/// 1 when a run or the figure failed, 130 when interrupted. Call it from the crackle executable
/// only: each run is `/proc/self/exe run ...`.
StudyOutcome run_study(const StudyOptions& opt);

}  // namespace crackle::accuracy
