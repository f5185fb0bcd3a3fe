// Runs an ensemble's run list (issues 18 and 19): `crackle sweep` (run_sweep, sweep.hpp) and
// `crackle accuracy` (accuracy::run_study) both call execute(). Each run is a `crackle run` child process in its own folder (launch_run: an
// interrupted run resumes from its checkpoint), a few at once; the Distributor spreads them over
// MPI ranks or keeps a SLURM array task's chunk. SIGINT/SIGTERM stop the children (they write
// their checkpoints) and leave a resumable ensemble.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "ensemble/distributor.hpp"
#include "ensemble/plan.hpp"
#include "ensemble/process_pool.hpp"

namespace crackle::ensemble {

struct ExecuteOptions {
  unsigned jobs = 1;                 ///< runs at once in this process
  bool quiet = false;                ///< no progress line
  std::string who = "crackle sweep"; ///< the prefix of its messages
  /// Called, in the process that ran it, for every run that ended complete (before the outcome
  /// is sent to rank 0): e.g. to write what the run cost beside it.
  std::function<void(const Run&, const ProcessPool::Ended&)> on_complete;
};

struct ExecuteResult {
  std::size_t ended = 0;    ///< runs that ended (done or failed), over all ranks
  std::size_t failed = 0;   ///< of them, the ones that failed
  bool interrupted = false; ///< stopped by SIGINT/SIGTERM
  double wall_s = 0.0;
};

/// Runs the runs of `runs` (under `root`) whose status is pending, each as `/proc/self/exe run
/// ...`: call it from the crackle executable only (from a test binary, its children would be
/// the test binary again, each running the same test). and sets each one's outcome
/// (done, failed, interrupted; on rank 0 also the other ranks' runs, with the rank that ran
/// them). Runs taken but never started stay pending. A failed run's output goes to
/// ROOT/REL.log, named in a message; an empty log of a complete run is removed. Progress (runs
/// done, the rate and the time left) on stderr unless quiet; `skipped` counts the runs complete
/// before it started.
ExecuteResult execute(std::vector<Run>& runs, const std::filesystem::path& root, Distributor& dist,
                      const ExecuteOptions& opt, std::size_t skipped);

/// "1h02m", "3m07s", "12s" ("?" when not a sensible duration).
std::string format_duration(double seconds);

}  // namespace crackle::ensemble
