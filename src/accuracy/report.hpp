// The study folder of `crackle accuracy` (issue 19: moved from cmd_accuracy.cpp): which runs are
// still to do, and the report: the runs read back, analysed (study.hpp) and written as
// DIR/accuracy.csv, DIR/accuracy.json, DIR/accuracy.md, with every invocation on the folder in
// DIR/invocations.json. The runs themselves go through src/ensemble (launch.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "accuracy/study.hpp"
#include "scene/scene.hpp"

namespace crackle::accuracy {

/// The bytes of a text file ("" when it cannot be read).
std::string read_text(const std::filesystem::path& p);
/// The local time now, "YYYY-MM-DD HH:MM:SS +zzzz".
std::string now_iso();
/// /proc/loadavg, trimmed.
std::string loadavg();

/// A run of the plan still to do: no summary.json in ROOT/rel yet.
struct PendingRun {
  std::size_t setting = 0, seed = 0;  ///< indices into plan.settings and plan.seeds
  double cost = 0.0;                  ///< relative estimate, to start the longest first
  std::string rel;                    ///< its folder under the study folder
};

/// The runs still to do in `root`, longest first (every run's scene, base_text with the run's
/// overrides, is parsed first, so a bad one throws scene::SceneError before anything starts);
/// `skipped` gets the number of complete ones.
std::vector<PendingRun> pending_runs(const Plan& plan, const scene::SceneDef& base, const std::string& base_text,
                                     const std::filesystem::path& root, std::int64_t threads, std::size_t& skipped);

/// What one invocation of the study did (accuracy.json, invocations.json).
struct Invocation {
  std::string started, load_start;  ///< when, and the load average then
  std::size_t runs_started = 0, runs_skipped = 0;
  unsigned jobs = 0;
  std::int64_t threads = 0;                 ///< per run
  double runs_wall_s = 0.0;                 ///< wall time of this invocation's runs
  std::vector<std::string> failed;          ///< runs that ended without a complete folder
  int mpi_ranks = 1;                        ///< under mpirun: the ranks, and which one ran each run (by folder)
  std::map<std::string, int> ran_on;
};

struct Report {
  StudyResult result;
  double sum_run_wall_s = 0.0, sum_run_cpu_s = 0.0;  ///< over the complete runs
};

/// Reads the runs of `plan` back from `root` (summary.json, events.csv and the <run>.rusage.json
/// beside each), analyses them, appends `call` to root/invocations.json and writes
/// root/accuracy.csv, accuracy.json and accuracy.md. `base_scene` is how accuracy.json names the
/// base scene.
Report write_report(Preset preset, const Plan& plan, const scene::SceneDef& base, const std::filesystem::path& root,
                    const Invocation& call, const std::string& base_scene);

}  // namespace crackle::accuracy
