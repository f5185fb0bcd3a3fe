// The launcher of ensembles (issue 18): child processes of crackle runs (or of any program), a
// few at once, with one signal policy. `crackle sweep` and `crackle accuracy` both use it: each
// run is its own process and folder, so an ensemble spreads over cores, MPI ranks and batch
// tasks without changing a byte of any run.
#pragma once

#include <signal.h>
#include <sys/resource.h>
#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace crackle::ensemble {

/// How spawn() starts a child beyond its arguments and log.
struct SpawnOptions {
  std::filesystem::path err;     ///< stderr to this file (truncated); empty: to the log with stdout
  std::vector<std::string> env;  ///< NAME=value entries that replace or extend this process's environment
  bool search_path = true;       ///< look `exe` up on PATH; false: `exe` is a file name as given
};

/// Starts `exe args...` (args[0] is the name the child sees) with stdout and stderr to `log`
/// (truncated) and stdin from /dev/null; `exe` is looked up on PATH. "/proc/self/exe" starts this
/// executable. Throws std::runtime_error ("cannot start EXE: why") when the child cannot be
/// started. The one process spawn of crackle: ensemble runs and the figure scripts both use it.
pid_t spawn(const std::string& exe, std::vector<std::string> args, const std::filesystem::path& log,
            const SpawnOptions& how = {});

/// A child's exit code from its wait status: the code, or 128 + the signal that ended it.
int exit_code(int status);
/// Waits for child `pid` to end (through EINTR) and returns its exit_code.
int wait_exit(pid_t pid);

/// True when a run folder is complete: `crackle run` renames DIR.partial to DIR, with its
/// summary.json, only when the run has finished.
bool run_complete(const std::filesystem::path& dir);
/// The arguments that continue an interrupted run of `dir` from its checkpoint
/// ("--resume DIR.partial"), or none when it has no checkpoint or one written by another build
/// (it starts again).
std::vector<std::string> resume_args(const std::filesystem::path& dir);

/// Starts the `crackle run` of one ensemble run in `dir` (this executable, quiet, stdout and
/// stderr to `log`): `crackle run SCENE -o DIR --quiet [--resume DIR.partial] --set OVERRIDES...`.
/// An interrupted run with a checkpoint of this build continues from it (resume_args); its scene
/// and overrides are the ones it was started with, which crackle run checks against the checkpoint.
pid_t launch_run(const std::string& scene, const std::filesystem::path& dir, const std::vector<std::string>& overrides,
                 const std::filesystem::path& log);

/// SIGINT and SIGTERM, while an instance lives, only set a flag (stop()): the pool's owner stops
/// its children and leaves a resumable ensemble. The previous handlers come back at the end.
class StopOnSignal {
 public:
  StopOnSignal();
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;
  /// The signal received (0: none).
  [[nodiscard]] static int stop();

 private:
  struct sigaction old_[2] = {};
};

/// Child processes that run at once, each tagged with the caller's job index.
class ProcessPool {
 public:
  struct Ended {
    std::size_t job = 0;
    int code = 0;        ///< exit_code of the child
    double wall_s = 0.0; ///< from start() to its end
    rusage usage{};      ///< its CPU time and peak memory (wait4)
  };
  explicit ProcessPool(unsigned slots) : slots_(slots > 0 ? slots : 1) {}

  void start(std::size_t job, pid_t pid);
  [[nodiscard]] bool full() const { return running_.size() >= slots_; }
  [[nodiscard]] bool empty() const { return running_.empty(); }
  [[nodiscard]] std::size_t running() const { return running_.size(); }
  /// The next child to have ended, waiting at most `poll` for one; none when none ended by then.
  std::optional<Ended> wait_for(std::chrono::milliseconds poll);
  /// SIGTERM to every child (a crackle run then writes its checkpoint and stops), waits for them
  /// all, and returns their jobs.
  std::vector<std::size_t> stop_all();

 private:
  using Clock = std::chrono::steady_clock;
  unsigned slots_;
  std::map<pid_t, std::pair<std::size_t, Clock::time_point>> running_;
};

}  // namespace crackle::ensemble
