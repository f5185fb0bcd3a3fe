// Issue 18, "ensembles on MPI": `mpirun -n 3 --oversubscribe crackle sweep ...` spreads the runs
// over the ranks (rank 0 hands them out as ranks ask) and gives the same per-run outputs as
// `crackle sweep -j 1`: events.csv, force.csv, energy.csv and the final state (state_hash) byte
// for byte. Its sweep.json lists every run as done with the rank that ran it; the same command
// again skips every run.
#include <gtest/gtest.h>

#include "test_files.hpp"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "run_crackle.hpp"

namespace fs = std::filesystem;

namespace {

using crackle::test::slurp;

// Open MPI refuses to run as root (CI containers) without these; passive OpenMP waiting keeps
// oversubscribed ranks from spinning (see test_resume.cpp).
const std::string kEnv = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_WAIT_POLICY=passive ";

}  // namespace

TEST(MpiSweep, ThreeRanksGiveTheRunsOfOneProcessByteForByte) {
  ASSERT_EQ(crackle::test::run_shell("command -v mpirun").code, 0)
      << "mpirun is missing: install openmpi-bin (.ci/install-deps.sh)";
  const fs::path dir = fs::temp_directory_path() / "crackle_mpi_sweep";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string args = std::string(CRACKLE_SOURCE_DIR) +
                           "/scenes/ci/stretching.toml --set breaking.m=2,4 output.force_every=200 --seeds 1..3 -q -j 1";
  auto r = crackle::test::run_shell(kEnv + CRACKLE_EXE + " sweep " + args + " -o " + (dir / "one").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string mpi = kEnv + "mpirun -n 3 --oversubscribe " + CRACKLE_EXE + " sweep " + args + " -o " + (dir / "mpi").string();
  r = crackle::test::run_shell(mpi);
  ASSERT_EQ(r.code, 0) << r.output;

  const auto j = nlohmann::json::parse(slurp(dir / "mpi" / "sweep.json"));
  EXPECT_EQ(j["mpi_ranks"], 3);
  ASSERT_EQ(j["runs"].size(), 6U);
  std::set<int> ranks;
  for (const auto& run : j["runs"]) {
    EXPECT_EQ(run["status"], "done") << run.dump();
    ranks.insert(run.value("mpi_rank", 0));
    const fs::path a = dir / "one" / run["dir"].get<std::string>(), b = dir / "mpi" / run["dir"].get<std::string>();
    for (const char* f : {"events.csv", "force.csv", "energy.csv"})  // scene.toml differs in run.threads
      EXPECT_TRUE(slurp(a / f) == slurp(b / f)) << run["dir"] << ": " << f << " differs";
    EXPECT_EQ(nlohmann::json::parse(slurp(a / "summary.json"))["state_hash"],
              nlohmann::json::parse(slurp(b / "summary.json"))["state_hash"]);
  }
  EXPECT_GE(ranks.size(), 2U) << "the runs were spread over the ranks";

  // Again: everything is complete, nothing runs.
  r = crackle::test::run_shell(mpi);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto again = nlohmann::json::parse(slurp(dir / "mpi" / "sweep.json"));
  for (const auto& run : again["runs"]) EXPECT_EQ(run["status"], "skipped (complete)");
}

// Issue 18, "SLURM": `crackle sweep --slurm` writes the manifest (sweep.json) and a job array
// DIR/slurm/array.sh. Its tasks, run here as SLURM would (bash with SLURM_ARRAY_TASK_ID set, two at
// once), go through the same entry point (--array-task K --array-tasks N) and give the per-run
// outputs of `crackle sweep -j 1`. A task killed mid-run and submitted again resumes that run from
// its checkpoint, to the same bytes.
TEST(SlurmSweep, ArrayTasksRunTheirChunksAndResumeFromCheckpoints) {
  const fs::path dir = fs::temp_directory_path() / "crackle_slurm_sweep";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string args = std::string(CRACKLE_SOURCE_DIR) +
                           "/scenes/ci/stretching.toml --set breaking.m=2,4 output.force_every=200 "
                           "output.checkpoint_every=20 --seeds 1..2 -q";
  auto r = crackle::test::run_shell(kEnv + CRACKLE_EXE + " sweep " + args + " -j 1 -o " + (dir / "one").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const fs::path out = dir / "array";
  r = crackle::test::run_shell(kEnv + CRACKLE_EXE + " sweep " + args + " --slurm --slurm-tasks 2 -o " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const fs::path script = out / "slurm" / "array.sh";
  ASSERT_TRUE(fs::exists(script)) << r.output;
  EXPECT_NE(r.output.find("sbatch"), std::string::npos) << r.output;
  const std::string text = slurp(script);
  for (const char* line : {"#SBATCH --array=0-1", "#SBATCH --cpus-per-task=1", "#SBATCH --signal=B:TERM@120",
                           "--array-task \"$SLURM_ARRAY_TASK_ID\" --array-tasks 2"})
    EXPECT_NE(text.find(line), std::string::npos) << line << "\n" << text;
  EXPECT_TRUE(fs::exists(out / "sweep.json")) << "the manifest";
  EXPECT_FALSE(fs::exists(out / "m=2")) << "--slurm runs nothing";

  // Task 1 is killed inside its first run's avalanche (the hook reaches the child run); task 0 runs.
  r = crackle::test::run_shell("(SLURM_ARRAY_TASK_ID=0 bash " + script.string() + " & CRACKLE_TEST_KILL_AT_BREAK=12 " +
                               "SLURM_ARRAY_TASK_ID=1 bash " + script.string() + "; echo task1=$?; wait)");
  EXPECT_NE(r.output.find("task1=1"), std::string::npos) << "task 1 reports its killed run: " << r.output;
  const auto t1 = nlohmann::json::parse(slurp(out / "slurm" / "task-1.json"));
  ASSERT_GE(t1["runs"].size(), 1U);
  const std::string killed = t1["runs"][0]["dir"];
  EXPECT_EQ(t1["runs"][0]["status"], "failed");
  EXPECT_TRUE(fs::exists(out / (killed + ".partial") / "checkpoint.bin")) << killed;
  // Submitted again: the killed run resumes from its checkpoint.
  r = crackle::test::run_shell("SLURM_ARRAY_TASK_ID=1 bash " + script.string());
  ASSERT_EQ(r.code, 0) << r.output;

  std::size_t ran = 0;
  for (int task = 0; task < 2; ++task) {
    const auto t = nlohmann::json::parse(slurp(out / "slurm" / ("task-" + std::to_string(task) + ".json")));
    EXPECT_EQ(t["array_task"], task);
    for (const auto& run : t["runs"]) {
      EXPECT_TRUE(run["status"] == "done" || run["status"] == "skipped (complete)") << run.dump();
      ++ran;
    }
  }
  EXPECT_EQ(ran, 4U) << "the two chunks cover the sweep";
  const auto resumed = nlohmann::json::parse(slurp(out / killed / "summary.json"));
  EXPECT_EQ(resumed["checkpoints"]["resumes"], 1) << killed << " was resumed, not started again";
  for (const char* m : {"m=2", "m=4"})
    for (const char* seed : {"seed=1", "seed=2"}) {
      const fs::path a = dir / "one" / m / seed, b = out / m / seed;
      for (const char* f : {"events.csv", "force.csv", "energy.csv"})
        EXPECT_TRUE(slurp(a / f) == slurp(b / f)) << m << "/" << seed << ": " << f << " differs";
    }
}

// Issue 18/19: `crackle accuracy` runs its study through the same ensemble library, so under
// mpirun its runs spread over the ranks too, and every run gives the bytes of the study run in
// one process. Rank 0 alone reads them back and writes accuracy.json (with the rank of each run).
TEST(MpiAccuracy, TwoRanksShareTheStudyAndGiveTheSameRuns) {
  const fs::path dir = fs::temp_directory_path() / "crackle_mpi_accuracy";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Short runs (20 τ of each setting of the CI preset, one seed): the distribution is tested, not the study.
  const std::string args = " accuracy --preset ci --seeds 1 --set run.t_max=20 --no-figure -j 1 -q -o ";
  auto r = crackle::test::run_shell(kEnv + CRACKLE_EXE + args + (dir / "one").string());
  ASSERT_EQ(r.code, 0) << r.output;
  r = crackle::test::run_shell(kEnv + "mpirun -n 2 --oversubscribe " + CRACKLE_EXE + args + (dir / "mpi").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto one = nlohmann::json::parse(slurp(dir / "one" / "accuracy.json"));
  const auto mpi = nlohmann::json::parse(slurp(dir / "mpi" / "accuracy.json"));
  EXPECT_FALSE(one.contains("mpi_ranks"));
  ASSERT_EQ(mpi.value("mpi_ranks", 0), 2);
  ASSERT_TRUE(mpi.contains("mpi_rank_of_run"));
  std::set<int> ranks;
  std::size_t runs = 0;
  for (const auto& [rel, rank] : mpi["mpi_rank_of_run"].items()) {
    ++runs;
    ranks.insert(rank.get<int>());
    for (const char* f : {"events.csv", "force.csv", "energy.csv"})
      EXPECT_TRUE(slurp(dir / "one" / rel / f) == slurp(dir / "mpi" / rel / f)) << rel << ": " << f << " differs";
    EXPECT_TRUE(fs::exists(dir / "mpi" / (rel + ".rusage.json"))) << rel << ": its cost, written by the rank that ran it";
  }
  EXPECT_EQ(runs, one.value("runs_started", 0U));
  EXPECT_EQ(ranks.size(), 2U) << "the runs were spread over both ranks";
  EXPECT_EQ(slurp(dir / "one" / "accuracy.csv").empty(), false);
}
