// SLURM job arrays for ensembles (issue 18): a script whose task K runs the chunk K of the
// ensemble through the command's own entry point (`... --array-task K --array-tasks N`).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace crackle::ensemble {

struct SlurmArray {
  unsigned tasks = 0;   ///< array tasks (0: one per run to do, at most 1000)
  unsigned cpus = 1;    ///< cores per task
  std::string time = "24:00:00";
  std::vector<std::string> options;  ///< extra #SBATCH lines
};

/// A word for a POSIX shell, in single quotes.
std::string shell_quote(const std::string& w);

/// Writes ROOT/slurm/array.sh: `exec THIS_EXECUTABLE ARGS... -j 1 -q --array-task
/// "$SLURM_ARRAY_TASK_ID" --array-tasks N`, N = job.tasks or the runs to do (1 to 1000). SLURM
/// sends the batch shell (crackle, by exec) SIGTERM 120 s before the time limit, so that the runs
/// write their checkpoints and stop; OpenMP waits passively (the runs share their cores).
std::filesystem::path write_slurm_array(const std::filesystem::path& root, const std::vector<std::string>& args,
                                        const SlurmArray& job, std::size_t pending);

}  // namespace crackle::ensemble
