#include "ensemble/slurm.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "io/output_dir.hpp"

namespace crackle::ensemble {
namespace fs = std::filesystem;

std::string shell_quote(const std::string& w) {
  std::string q = "'";
  for (const char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

fs::path write_slurm_array(const fs::path& root, const std::vector<std::string>& args, const SlurmArray& job,
                           std::size_t pending) {
  const unsigned tasks = job.tasks > 0 ? job.tasks : static_cast<unsigned>(std::clamp<std::size_t>(pending, 1, 1000));
  std::string cmd = shell_quote(fs::read_symlink("/proc/self/exe").string());
  for (const auto& a : args) {
    cmd += ' ';
    cmd += shell_quote(a);
  }
  cmd += " -j 1 -q --array-task \"$SLURM_ARRAY_TASK_ID\" --array-tasks " + std::to_string(tasks);
  const fs::path dir = fs::absolute(root).lexically_normal() / "slurm";
  const std::string command = args.empty() ? std::string("ensemble") : args.front();
  std::string text = fmt::format(
      "#!/bin/bash\n# Written by crackle {0} --slurm; submit with: sbatch {1}\n# Task K runs the runs of index % {2} == K "
      "(round robin over the run list). Submit it again to go on after a time limit:\n# complete runs are skipped, "
      "interrupted ones resume from their checkpoints (docs/analysis.md).\n",
      command, (dir / "array.sh").string(), tasks);
  text += fmt::format("#SBATCH --job-name=crackle-{}\n", command);
  text += fmt::format("#SBATCH --array=0-{}\n", tasks - 1);
  text += fmt::format("#SBATCH --ntasks=1\n#SBATCH --cpus-per-task={}\n", job.cpus);
  text += "#SBATCH --time=" + job.time + "\n";
  text += "#SBATCH --output=" + (dir / "task-%a.log").string() + "\n";
  text += "#SBATCH --signal=B:TERM@120\n";
  for (const auto& o : job.options) text += "#SBATCH " + o + "\n";
  text += "export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}\n";
  text += "exec " + cmd + "\n";
  fs::create_directories(dir);
  const fs::path path = dir / "array.sh";
  io::write_text_atomic(path, text);
  fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec, fs::perm_options::add);
  return path;
}

}  // namespace crackle::ensemble
