// The physics checks of .ci/figures (src/figures/physics_checks.py, issue 17) must fail when the
// physics is broken. The control: a quasi-static mini-ensemble of the CI bar without disorder
// (breaking.disorder = none: every threshold at the Weibull mean, so m changes the thresholds by
// Γ(1 + 1/m) only, ≤ 1 %). Then D(m) does not fall with m (the same D at every m), and the check
// "D(m) falls with m" fails in both limits (stretching asks for the drop by two errors, bending for
// a drop above zero); the script exits 1, and 0 with --expect-fail.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "run_crackle.hpp"

namespace fs = std::filesystem;

TEST(PhysicsChecks, FailWithoutDisorder) {
  const fs::path d = fs::temp_directory_path() / "crackle_physics_checks";
  fs::remove_all(d);
  const std::string src = CRACKLE_SOURCE_DIR;
  for (const char* lim : {"stretching", "bending"}) {
    const auto r = ::crackle::test::run_crackle("sweep " + src + "/scenes/ci/" + lim + ".toml -o " + (d / "runs" / lim).string() +
                                                " --set breaking.m=1,4,50 breaking.disorder=none output.force_every=200"
                                                " run.threads=1 --seeds 1..2 --redraw-structure -j 2 -q");
    ASSERT_EQ(r.code, 0) << r.output;
  }
  auto r = ::crackle::test::run_crackle("analyze " + (d / "runs").string() + " -o " + (d / "analysis").string() +
                                        " -B 20 --t-corr 5 -q");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string checks = "/usr/bin/python3 " + src + "/src/figures/physics_checks.py " + (d / "analysis").string();
  const auto out = ::crackle::test::run_shell(checks);
  EXPECT_EQ(out.code, 1) << out.output;
  EXPECT_NE(out.output.find("FAIL  D(m) falls with m, stretching"), std::string::npos) << out.output;
  EXPECT_NE(out.output.find("FAIL  D(m) falls with m, bending"), std::string::npos) << out.output;
  EXPECT_EQ(::crackle::test::run_shell(checks + " --expect-fail").code, 0);
  fs::remove_all(d);
}
