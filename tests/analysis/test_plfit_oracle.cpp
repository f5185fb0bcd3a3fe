// Debian's plfit CLI as an independent oracle (docs/statistics.md §4.2, §10.2). Skipped when
// /usr/bin/plfit is absent. plfit prints 6 significant digits, so α and D agree to 1e−5 relative
// and xmin exactly (discrete) or to 6 digits (continuous).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "analysis/fit_powerlaw.hpp"
#include "test_helpers.hpp"

#include "plfit_cli.hpp"

using namespace crackle::analysis;

namespace {
using crackle::test::kPlfit;
using crackle::test::PlfitOut;
using crackle::test::run_plfit;
}  // namespace

class PlfitOracle : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kPlfit)) GTEST_SKIP() << "plfit CLI not installed";
  }
};

TEST_F(PlfitOracle, DiscreteFiles) {
  for (const char* rel : {"clauset2009/words.txt", "clauset2009/terrorism.txt", "plfit/discrete_data.txt",
                          "plfit/condmat2005-degree.dat"}) {
    const auto o = run_plfit(test::ref_path(rel));
    ASSERT_EQ(o.kind, 'D') << rel;
    const auto f = fit_discrete_powerlaw_scan(test::load_int(rel, 1));
    EXPECT_EQ(f.xmin, o.xmin) << rel;
    EXPECT_NEAR(f.alpha, o.alpha, 1e-5 * o.alpha) << rel;
    EXPECT_NEAR(f.ks, o.D, 1e-5 * o.D) << rel;
  }
}

TEST_F(PlfitOracle, ContinuousFiles) {
  // blackouts in thousands: written to a temporary file for plfit.
  const auto tmp = std::filesystem::temp_directory_path() / "crackle_plfit_blackouts.txt";
  {
    std::ofstream f(tmp);
    f.precision(17);
    for (const double v : test::load_scaled("clauset2009/blackouts.txt", 1e-3)) f << v << '\n';
  }
  const std::pair<std::string, std::string> files[] = {{test::ref_path("plfit/continuous_data.txt"), ""},
                                                       {tmp.string(), "-c"},
                                                       {test::ref_path("clauset2009/flares.txt"), "-c"}};
  for (const auto& [file, flags] : files) {
    const auto o = run_plfit(file, flags);
    ASSERT_EQ(o.kind, 'C') << file;
    std::vector<double> x;
    std::ifstream in(file);
    for (double v; in >> v;) x.push_back(v);
    const auto f = fit_continuous_powerlaw_scan(x);
    EXPECT_NEAR(f.xmin, o.xmin, 1e-5 * o.xmin) << file;
    EXPECT_NEAR(f.alpha, o.alpha, 1e-5 * o.alpha) << file;
    EXPECT_NEAR(f.ks, o.D, 1e-5 * o.D) << file;
  }
  std::filesystem::remove(tmp);
}
