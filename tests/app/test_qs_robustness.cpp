// The quasi-static driver on a case that used to stop the run (issue 17, docs/model.md #27): at
// half size, stretching, m = 2, seed 12, the relaxation after the avalanche that ends at
// t = 1240 τ (20 of 98 weak-line beams broken) finds no equilibrium: Newton stalls at a residual
// ~10⁻³ even after its damped rounds. Such an avalanche is not over; its dynamics resumes
// (quasi_static.relax_resumes). With relax_rounds = 2 (instead of 6) the case costs ~2 minutes
// and stalls the same way; run.t_max = 1300 τ ends it soon after.
//   - relax_resumes = 4: the run goes on past the stall and completes (t_max), counting ≥ 1 resume;
//   - relax_resumes = 0 (the behaviour before): the run stops there, exit 1, with a message that
//     names the key, and its folder stays DIR.partial.
#include <gtest/gtest.h>

#include "test_files.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "run_crackle.hpp"

namespace fs = std::filesystem;

namespace {

std::string args(const fs::path& out, int resumes) {
  return std::string(CRACKLE_SOURCE_DIR) +
         "/scenes/ensemble/stretching.toml --set breaking.m=2 breaking.seed=12 specimen.seed=12 "
         "output.force_every=200 run.threads=1 quasi_static.relax_rounds=2 run.t_max=1300 "
         "quasi_static.relax_resumes=" +
         std::to_string(resumes) + " -q -o " + out.string();
}

}  // namespace

TEST(QuasiStaticRobustness, AStalledRelaxationResumesTheAvalanche) {
  const fs::path dir = crackle::test::fresh_dir("crackle_qs_", "resume");
  const auto r = crackle::test::run_crackle("run " + args(dir / "run", 4));
  ASSERT_EQ(r.code, 0) << r.output;
  const auto s = nlohmann::json::parse(crackle::test::slurp(dir / "run" / "summary.json"));
  EXPECT_EQ(s["stop_reason"], "t_max reached");
  EXPECT_GE(s["quasi_static"]["relax_resumes"].get<int>(), 1) << s["quasi_static"].dump();
  EXPECT_LE(s["quasi_static"]["relax_resumes"].get<int>(), 4 * s["quasi_static"]["avalanches"].get<int>());
  EXPECT_GE(s["broken"].get<int>(), 20);
}

TEST(QuasiStaticRobustness, WithoutResumesTheSameRunStopsThereAndSaysWhy) {
  const fs::path dir = crackle::test::fresh_dir("crackle_qs_", "noresume");
  const auto r = crackle::test::run_crackle("run " + args(dir / "run", 0));
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("relaxing after the avalanche (0 time(s) resumed, quasi_static.relax_resumes)"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "run" / "summary.json"));
  EXPECT_TRUE(fs::exists(dir / "run.partial" / "events.csv"));
}
