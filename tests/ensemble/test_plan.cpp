// The ensemble's run list and manifest (src/ensemble/plan), on its own: the sweep's product of
// axes and seeds, the overrides each run gets, the refusals of malformed --set and --seeds, the
// manifest check that keeps two ensembles from mixing in one folder. The run loop (executor.hpp)
// starts this executable's `run` and is tested through crackle sweep and accuracy (tests/app).
#include <gtest/gtest.h>

#include "test_files.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "ensemble/plan.hpp"
#include "scene/scene.hpp"

namespace fs = std::filesystem;

namespace {
crackle::ensemble::SweepRequest request(std::vector<std::string> set, std::string seeds) {
  crackle::ensemble::SweepRequest r;
  r.scene = "/abs/scene.toml";
  r.set = std::move(set);
  r.seeds = std::move(seeds);
  r.redraw = true;
  r.jobs = 2;
  r.concurrent = 2;
  return r;
}
bool has(const std::vector<std::string>& v, const std::string& x) { return std::find(v.begin(), v.end(), x) != v.end(); }
}  // namespace

TEST(EnsemblePlan, AxesTimesSeedsFirstAxisOutermostSeedsInnermost) {
  const auto plan = crackle::ensemble::make_sweep_plan(
      request({"breaking.m=1,4", "plates.speed=0.01,0.02", "output.force_every=200"}, "3..4"));
  ASSERT_EQ(plan.runs.size(), 8U);
  EXPECT_EQ(plan.fixed, (std::vector<std::string>{"output.force_every=200"}));
  ASSERT_EQ(plan.axes.size(), 2U);
  EXPECT_EQ(plan.axes[0].label, "m");
  EXPECT_EQ(plan.runs[0].rel, "m=1/speed=0.01/seed=3");
  EXPECT_EQ(plan.runs[1].rel, "m=1/speed=0.01/seed=4");
  EXPECT_EQ(plan.runs[2].rel, "m=1/speed=0.02/seed=3");
  EXPECT_EQ(plan.runs[7].rel, "m=4/speed=0.02/seed=4");
  const auto& ov = plan.runs[7].overrides;
  for (const char* o : {"output.force_every=200", "breaking.m=4", "plates.speed=0.02", "breaking.seed=4", "specimen.seed=4"})
    EXPECT_TRUE(has(ov, o)) << o;
  EXPECT_TRUE(std::any_of(ov.begin(), ov.end(), [](const std::string& o) { return o.rfind("run.threads=", 0) == 0; }));
  EXPECT_EQ(plan.runs[7].scene, "/abs/scene.toml");
  EXPECT_EQ(plan.runs[7].seed, 4);
}

TEST(EnsemblePlan, MalformedSetAndSeedsAreRefused) {
  using crackle::scene::SceneError;
  EXPECT_THROW(crackle::ensemble::make_sweep_plan(request({"breaking.m"}, "1")), SceneError);
  EXPECT_THROW(crackle::ensemble::make_sweep_plan(request({"breaking.m=1,1"}, "1")), SceneError);
  EXPECT_THROW(crackle::ensemble::make_sweep_plan(request({"breaking.seed=3"}, "1")), SceneError);
  EXPECT_THROW(crackle::ensemble::make_sweep_plan(request({"specimen.seed=3"}, "1")), SceneError) << "with --redraw-structure";
  EXPECT_THROW(crackle::ensemble::parse_seeds("5..2"), SceneError);
  EXPECT_THROW(crackle::ensemble::parse_seeds("1,x"), SceneError);
  EXPECT_THROW(crackle::ensemble::parse_seeds("1,2,1"), SceneError);
  EXPECT_EQ(crackle::ensemble::parse_seeds("1..3,10"), (std::vector<std::int64_t>{1, 2, 3, 10}));
  EXPECT_EQ(crackle::ensemble::split_values("[1,2],\"a,b\",3"), (std::vector<std::string>{"[1,2]", "\"a,b\"", "3"}));
}

TEST(EnsemblePlan, TheManifestOfAnotherSweepIsRefused) {
  const fs::path d = crackle::test::fresh_dir("crackle_plan_", "manifest");
  const auto req = request({"breaking.m=1,2"}, "1..2");
  const auto plan = crackle::ensemble::make_sweep_plan(req);
  const auto j = crackle::ensemble::sweep_manifest(req, plan);
  EXPECT_EQ(j["runs"].size(), 4U);
  EXPECT_EQ(j["runs"][0]["status"], "pending");
  std::ofstream(d / "sweep.json") << j.dump(2);
  EXPECT_NO_THROW(crackle::ensemble::check_manifest(d / "sweep.json", j)) << "the same sweep resumes";
  auto other = req;
  other.set = {"breaking.m=1,2", "output.force_every=100"};
  EXPECT_THROW(crackle::ensemble::check_manifest(d / "sweep.json", crackle::ensemble::sweep_manifest(other, crackle::ensemble::make_sweep_plan(other))),
               crackle::scene::SceneError);
  EXPECT_NO_THROW(crackle::ensemble::check_manifest(d / "none.json", j)) << "no manifest yet: a new sweep";
}
