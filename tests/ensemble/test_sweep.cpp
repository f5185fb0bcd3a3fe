// `crackle sweep`'s library (src/ensemble/sweep): the plan a sweep prepares before anything runs
// (its options checked, every run's scene parsed, complete runs marked, the SLURM runs' threads)
// and the words its SLURM array runs again. prepare_sweep starts nothing; run_sweep, which starts
// this executable's `run`, is tested through crackle sweep (tests/app).
#include <gtest/gtest.h>

#include "test_files.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "ensemble/sweep.hpp"
#include "scene/scene.hpp"

namespace fs = std::filesystem;
using crackle::ensemble::SweepOptions;

namespace {
SweepOptions options(const fs::path& out) {
  SweepOptions o;
  o.scene = std::string(CRACKLE_SOURCE_DIR) + "/scenes/demo.toml";
  o.out = out.string();
  o.set = {"breaking.m=2,4", "specimen.length=12"};
  o.seeds = "1..2";
  o.jobs = 2;
  return o;
}
bool has(const std::vector<std::string>& v, const std::string& x) { return std::find(v.begin(), v.end(), x) != v.end(); }
}  // namespace

TEST(EnsembleSweep, PreparesThePlanAndMarksCompleteRunsWithoutWriting) {
  const fs::path d = crackle::test::fresh_dir("crackle_sweep_lib_", "prepare");
  fs::create_directories(d / "s" / "m=4" / "seed=2");
  std::ofstream(d / "s" / "m=4" / "seed=2" / "summary.json") << "{}\n";
  const auto p = crackle::ensemble::prepare_sweep(options(d / "s"));
  ASSERT_EQ(p.plan.runs.size(), 4U);
  EXPECT_EQ(p.skipped, 1U);
  EXPECT_EQ(p.plan.runs[3].rel, "m=4/seed=2");
  EXPECT_EQ(p.plan.runs[3].status, crackle::ensemble::Run::Status::complete);
  EXPECT_EQ(p.plan.runs[0].status, crackle::ensemble::Run::Status::pending);
  EXPECT_EQ(p.req.jobs, 2U);
  EXPECT_TRUE(fs::path(p.req.scene).is_absolute());
  EXPECT_EQ(p.manifest, d / "s" / "sweep.json");
  EXPECT_FALSE(fs::exists(p.manifest)) << "preparing writes nothing";
  EXPECT_FALSE(has(p.req.set, "run.threads=1"));
}

TEST(EnsembleSweep, SlurmRunsGetTheTasksCoresAndTheArrayRunsTheSameSweep) {
  const fs::path d = crackle::test::fresh_dir("crackle_sweep_lib_", "slurm");
  SweepOptions o = options(d / "s");
  o.slurm = true;
  o.array.cpus = 3;
  o.redraw = true;
  const auto p = crackle::ensemble::prepare_sweep(o);
  EXPECT_TRUE(has(p.req.set, "run.threads=3"));
  EXPECT_TRUE(has(p.plan.runs[0].overrides, "run.threads=3"));
  const auto args = crackle::ensemble::sweep_args(o, p);
  ASSERT_GE(args.size(), 4U);
  EXPECT_EQ(args[0], "sweep");
  EXPECT_EQ(args[1], p.req.scene);
  EXPECT_EQ(args[3], fs::absolute(d / "s").lexically_normal().string());
  EXPECT_TRUE(has(args, "run.threads=3"));
  EXPECT_TRUE(has(args, "--redraw-structure"));
  EXPECT_FALSE(has(args, "--force"));
  o.set.push_back("run.threads=1");  // given: kept
  EXPECT_FALSE(has(crackle::ensemble::prepare_sweep(o).req.set, "run.threads=3"));
}

TEST(EnsembleSweep, BadInputIsRefusedBeforeAnythingRuns) {
  const fs::path d = crackle::test::fresh_dir("crackle_sweep_lib_", "bad");
  SweepOptions o = options(d / "s");
  o.array_task = 2;
  o.array_tasks = 2;
  EXPECT_THROW(crackle::ensemble::prepare_sweep(o), crackle::scene::SceneError);
  o = options(d / "s");
  o.scene = (d / "missing.toml").string();
  EXPECT_THROW(crackle::ensemble::prepare_sweep(o), crackle::scene::SceneError);
  o = options(d / "s");
  o.set.push_back("specimen.lenght=3");
  EXPECT_THROW(crackle::ensemble::prepare_sweep(o), crackle::scene::SceneError);
  EXPECT_FALSE(fs::exists(d / "s"));
}
