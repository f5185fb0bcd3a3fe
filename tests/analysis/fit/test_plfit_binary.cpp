// `crackle fit`'s library against Debian's plfit binary (/usr/bin/plfit, §4.2/§10.2) on every
// reference file; skipped when plfit is absent. plfit prints 6 significant digits: x_min exactly
// (discrete) or to 1e−5 relative, α and D to 1e−5 relative. The p-value of blackouts against
// plfit's exact bootstrap (-p exact) within 3 standard deviations of the difference of two
// binomial estimates.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "analysis/events_io.hpp"
#include "analysis/fit/dataset.hpp"

#include "plfit_cli.hpp"

using namespace crackle::analysis;
using namespace crackle::analysis::fit;
namespace fs = std::filesystem;

namespace {
using crackle::test::kPlfit;
using crackle::test::PlfitOut;
using crackle::test::run_plfit;

std::string find_ref(const std::string& rel) {
  const std::string a = std::string(CRACKLE_SOURCE_DIR) + "/tests/data/statistics_reference/" + rel;
  if (fs::exists(a)) return a;
  return std::string(CRACKLE_SHARED_DIR) + "/statistics_reference/" + rel;
}

/// A scaled copy for plfit (which has no scale option).
std::string scaled_copy(const std::string& file, double scale) {
  if (scale == 1.0) return file;
  const fs::path tmp =
      fs::temp_directory_path() / ("crackle_fit_plfit_" + fs::path(file).filename().string());
  std::ofstream f(tmp);
  f.precision(17);
  for (const double v : read_numbers(file)) f << v * scale << '\n';
  return tmp.string();
}
}  // namespace

class FitVsPlfit : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kPlfit))
      GTEST_SKIP() << "plfit not installed (.ci/install-deps.sh installs it)";
  }
};

TEST_F(FitVsPlfit, EveryReferenceFile) {
  struct F {
    const char* rel;
    double scale;
    bool discrete;
  };
  const F files[] = {
      {"clauset2009/words.txt", 1, true},          {"clauset2009/terrorism.txt", 1, true},
      {"clauset2009/blackouts.txt", 1e-3, false},  {"clauset2009/cities.txt", 1e-3, false},
      {"clauset2009/flares.txt", 1, false},        {"clauset2009/fires.txt", 1, false},
      {"plfit/discrete_data.txt", 1, true},        {"plfit/continuous_data.txt", 1, false},
      {"plfit/celegans-indegree.dat", 1, true},    {"plfit/celegans-outdegree.dat", 1, true},
      {"plfit/celegans-totaldegree.dat", 1, true}, {"plfit/condmat2005-degree.dat", 1, true}};
  int compared = 0;
  for (const auto& f : files) {
    const std::string path = find_ref(f.rel);
    if (!fs::exists(path)) continue;
    const std::string pf = scaled_copy(path, f.scale);
    const PlfitOut o = run_plfit(pf, f.discrete ? "" : "-c");
    ASSERT_EQ(o.kind, f.discrete ? 'D' : 'C') << f.rel;
    FitOptions opt;
    opt.scale = f.scale;
    opt.discrete = f.discrete;
    opt.bootstrap = 0;
    opt.gof = 0;
    opt.models = {Family::power_law};
    const FitResult r = fit_dataset(read_sample(path), opt);
    const auto& pl = r.models.front();
    if (f.discrete)
      EXPECT_EQ(r.xmin.value, o.xmin) << f.rel;
    else
      EXPECT_NEAR(r.xmin.value, o.xmin, 1e-5 * o.xmin) << f.rel;
    EXPECT_NEAR(pl.params[0].value, o.alpha, 1e-5 * o.alpha) << f.rel;
    EXPECT_NEAR(pl.ks, o.D, 1e-5 * o.D) << f.rel;
    EXPECT_NEAR(pl.log_likelihood, o.L, 1e-5 * std::abs(o.L) + 0.01) << f.rel;
    if (pf != path) fs::remove(pf);
    ++compared;
  }
  // Nine of the twelve files are in the repository (tests/data/statistics_reference); fires.txt and
  // the two other celegans degree files come from ../shared when a checkout has it (a fresh clone
  // on a user's machine has not: 9 are compared there, 12 in the project's workspace).
  EXPECT_GE(compared, 9);
}

/// Our power-law p-value (gof replicates) against plfit's exact bootstrap (plfit_reps replicates)
/// on the same file: within 3 standard deviations of the difference of two binomial estimates.
static void expect_same_p(const PlfitOut& o, std::size_t plfit_reps, const std::string& path, bool discrete, double scale,
                          std::size_t gof, std::uint64_t seed) {
  ASSERT_TRUE(std::isfinite(o.p)) << path;
  FitOptions opt;
  opt.scale = scale;
  opt.discrete = discrete;
  opt.bootstrap = 0;
  opt.gof = gof;
  opt.seed = seed;
  opt.models = {Family::power_law};
  const FitResult r = fit_dataset(read_sample(path), opt);
  const double p = r.models.front().p;
  const double sd = std::sqrt(o.p * (1.0 - o.p) * (1.0 / static_cast<double>(gof) + 1.0 / static_cast<double>(plfit_reps)));
  EXPECT_NEAR(p, o.p, 3.0 * sd) << path << ": plfit p = " << o.p;
}

TEST_F(FitVsPlfit, BlackoutsPValue) {
  const std::string path = find_ref("clauset2009/blackouts.txt");
  const std::string pf = scaled_copy(path, 1e-3);
  const PlfitOut o =
      run_plfit(pf, "-c -p exact -s 42");  // plfit's default precision 0.01: 2500 replicates
  fs::remove(pf);
  expect_same_p(o, 2500, path, false, 1e-3, 400, 7);
}

TEST_F(FitVsPlfit, DiscretePValues) {
  // words and terrorism: plfit -p exact with -e 0.03 (278 replicates) against ours with B = 200.
  for (const char* rel : {"clauset2009/words.txt", "clauset2009/terrorism.txt"}) {
    const std::string path = find_ref(rel);
    expect_same_p(run_plfit(path, "-p exact -e 0.03 -s 42"), 278, path, true, 1.0, 200, 8);
  }
}
