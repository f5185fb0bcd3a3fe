// The launch of the accuracy study (src/accuracy/launch): what prepare_study finds before
// anything runs: the plan of a preset on the base scene, the runs still to do (a complete folder
// is skipped), jobs and threads, and the refusals (a seed twice, a folder of another base scene).
// run_study, which starts this executable's `run`, is tested through crackle accuracy (tests/app).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "accuracy/launch.hpp"

namespace fs = std::filesystem;
using namespace crackle::accuracy;

namespace {
fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("crackle_accuracy_launch_" + name);
  fs::remove_all(d);
  return d;
}
StudyOptions ci(const fs::path& out) {
  StudyOptions o;
  o.preset = "ci";
  o.seeds = {1, 4};
  o.set = {"run.t_max=20"};
  o.jobs = 1;
  o.out = out.string();
  return o;
}
}  // namespace

TEST(AccuracyLaunch, PrepareFindsTheRunsToDoAndWritesNothing) {
  const fs::path d = fresh("prepare");
  const PreparedStudy p = prepare_study(ci(d));
  EXPECT_EQ(p.preset, Preset::ci);
  EXPECT_EQ(p.plan.seeds, (std::vector<std::int64_t>{1, 4}));
  EXPECT_EQ(p.n_total, p.plan.settings.size() * 2);
  EXPECT_EQ(p.todo.size(), p.n_total);
  EXPECT_EQ(p.call.runs_skipped, 0U);
  EXPECT_EQ(p.call.jobs, 1U);
  EXPECT_GE(p.call.threads, 1);
  EXPECT_EQ(p.base.run.t_max, 20.0) << "--set reaches the base scene";
  EXPECT_EQ(p.base_text, crackle::scene::to_toml(p.base));
  for (std::size_t k = 1; k < p.todo.size(); ++k) EXPECT_GE(p.todo[k - 1].cost, p.todo[k].cost) << "longest first";
  EXPECT_FALSE(fs::exists(d)) << "preparing writes nothing";

  // A complete run folder is skipped; the same base.toml resumes.
  fs::create_directories(d / p.todo[0].rel);
  std::ofstream(d / p.todo[0].rel / "summary.json") << "{}\n";
  std::ofstream(d / "base.toml") << p.base_text;
  const PreparedStudy again = prepare_study(ci(d));
  EXPECT_EQ(again.call.runs_skipped, 1U);
  EXPECT_EQ(again.todo.size(), p.n_total - 1);
}

TEST(AccuracyLaunch, ASeedTwiceOrAnotherBaseSceneIsRefused) {
  const fs::path d = fresh("refused");
  StudyOptions o = ci(d);
  o.seeds = {3, 3};
  EXPECT_THROW(prepare_study(o), crackle::scene::SceneError);
  fs::create_directories(d);
  std::ofstream(d / "base.toml") << "# another base scene\n";
  EXPECT_THROW(prepare_study(ci(d)), crackle::scene::SceneError);
  o = ci(d);
  o.set.push_back("no_such.key=1");
  EXPECT_THROW(prepare_study(o), crackle::scene::SceneError);
}
