// `crackle fit`'s library on the reference data sets (docs/statistics.md §10): Clauset, Shalizi &
// Newman (2009) Table 6.1 — the published x_min ± σ and α ± its last digit, and the exact
// recomputation within the rounding of its printed digits (α, D to 2e−6; ln L to 1e−3); the
// alternatives and likelihood ratios of §3.9/§10.3 (blackouts, words) to their printed digits;
// the goodness-of-fit p-values within 3 binomial standard deviations sqrt(p(1−p)/B) of the
// published value (plus 0.02 for the published rounding); plfit's own test files (§10.2).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "analysis/events_io.hpp"
#include "analysis/fit/dataset.hpp"

using namespace crackle::analysis;
using namespace crackle::analysis::fit;

namespace {

std::string ref(const std::string& rel) {
  return std::string(CRACKLE_SOURCE_DIR) + "/tests/data/statistics_reference/" + rel;
}
std::string shared_ref(const std::string& rel) {
  return std::string(CRACKLE_SHARED_DIR) + "/statistics_reference/" + rel;
}

FitResult run(const std::string& path, double scale, std::optional<bool> discrete,
              std::size_t gof = 0,
              std::vector<Family> models = {kFamilies.begin(), kFamilies.end()}) {
  FitOptions o;
  o.scale = scale;
  o.discrete = discrete;
  o.bootstrap = 0;
  o.gof = gof;
  o.seed = 12345;
  o.models = std::move(models);
  return fit_dataset(read_sample(path), o);
}

const ModelResult& model(const FitResult& r, Family f) {
  for (const auto& m : r.models)
    if (m.family == f) return m;
  throw std::runtime_error("model not fitted");
}

const Comparison& comparison(const FitResult& r, Family a, Family b) {
  for (const auto& c : r.comparisons)
    if (c.a == a && c.b == b) return c;
  throw std::runtime_error("comparison missing");
}

void expect_row(const FitResult& r, double pub_xmin, double pub_xmin_sd, double pub_alpha,
                double pub_alpha_tol, double xmin, double alpha, double n_tail, double D) {
  const auto& pl = model(r, Family::power_law);
  ASSERT_TRUE(pl.ok) << pl.error;
  EXPECT_NEAR(r.xmin.value, pub_xmin, pub_xmin_sd);
  EXPECT_NEAR(pl.params[0].value, pub_alpha, pub_alpha_tol);
  EXPECT_NEAR(r.xmin.value, xmin, 1e-6 * xmin);
  EXPECT_NEAR(pl.params[0].value, alpha, 2e-6);
  EXPECT_EQ(r.n_tail.value, n_tail);
  EXPECT_NEAR(pl.ks, D, 2e-6);
}

void expect_p(const ModelResult& m, double published) {
  const double B = static_cast<double>(m.p_replicates);
  ASSERT_GT(B, 0.0);
  const double sd = std::sqrt(std::max(published * (1.0 - published), 0.01) / B);
  EXPECT_NEAR(m.p, published, 3.0 * sd + 0.02) << "B = " << B;
}

}  // namespace

TEST(FitTable61, WordsDiscrete) {
  const auto r = run(ref("clauset2009/words.txt"), 1.0, std::nullopt);
  EXPECT_TRUE(r.discrete);
  EXPECT_TRUE(r.discrete_auto);
  expect_row(r, 7, 2, 1.95, 0.02, 7, 1.952727, 2958, 0.008253);
  EXPECT_NEAR(model(r, Family::power_law).log_likelihood, -11753.8176, 1e-3);
  // §10.3: the discrete power law with exponential cutoff and the nested LR test.
  const auto& t = model(r, Family::exp_cutoff);
  ASSERT_TRUE(t.ok) << t.error;
  EXPECT_NEAR(t.params[0].value, 1.943977, 2e-5);
  EXPECT_NEAR(t.params[1].value, 3.46906e-5, 1e-4 * 3.46906e-5 + 2e-9);
  EXPECT_NEAR(t.log_likelihood, -11752.91122, 1e-3);
  const auto& c = comparison(r, Family::power_law, Family::exp_cutoff);
  EXPECT_TRUE(c.nested);
  EXPECT_NEAR(c.R, -0.9064, 1e-3);
  EXPECT_NEAR(c.p, 0.178, 1e-3);
  // The stretched cutoff contains the exponential one: its likelihood is at least as high.
  EXPECT_GE(model(r, Family::stretched_cutoff).log_likelihood, t.log_likelihood - 1e-6);
  // Heavy tail: the power law beats the exponential clearly.
  EXPECT_GT(comparison(r, Family::power_law, Family::exponential).R, 0.0);
}

TEST(FitTable61, TerrorismDiscrete) {
  const auto r = run(ref("clauset2009/terrorism.txt"), 1.0, std::nullopt);
  expect_row(r, 12, 4, 2.4, 0.2, 12, 2.369947, 547, 0.017686);
  EXPECT_NEAR(model(r, Family::power_law).log_likelihood, -2111.0328, 1e-3);
}

TEST(FitTable61, BlackoutsContinuousAlternativesAndP) {
  const auto r = run(ref("clauset2009/blackouts.txt"), 1e-3, false, 400);
  EXPECT_FALSE(r.discrete);
  expect_row(r, 230, 90, 2.3, 0.3, 230, 2.272637, 59, 0.060674);
  const auto& pl = model(r, Family::power_law);
  EXPECT_NEAR(pl.log_likelihood, -411.9827, 1e-3);
  expect_p(pl, 0.62);
  // §10.3 alternatives at x_min = 230.
  const auto& e = model(r, Family::exponential);
  EXPECT_NEAR(e.params[0].value, 2.03159e-3, 1e-8);
  const auto& t = model(r, Family::exp_cutoff);
  EXPECT_NEAR(t.params[0].value, 2.081166, 2e-5);
  EXPECT_NEAR(t.params[1].value, 1.282445e-4, 2e-9);
  EXPECT_NEAR(t.log_likelihood, -411.6009, 1e-3);
  const auto& l = model(r, Family::lognormal);
  EXPECT_NEAR(l.params[0].value, 0.15397, 2e-4);
  EXPECT_NEAR(l.params[1].value, 2.29981, 2e-5);
  EXPECT_NEAR(l.log_likelihood, -411.7418, 1e-3);
  // §3.9 likelihood ratios (values and signs).
  const auto& ce = comparison(r, Family::power_law, Family::exponential);
  EXPECT_FALSE(ce.nested);
  EXPECT_NEAR(ce.R, 12.7545, 1e-3);
  EXPECT_NEAR(ce.normalized, 1.4330, 1e-3);
  EXPECT_NEAR(ce.p, 0.1519, 1e-3);
  const auto& ct = comparison(r, Family::power_law, Family::exp_cutoff);
  EXPECT_TRUE(ct.nested);
  EXPECT_NEAR(ct.R, -0.3818, 1e-3);
  EXPECT_NEAR(ct.p, 0.3822, 1e-3);
  const auto& cl = comparison(r, Family::power_law, Family::lognormal);
  EXPECT_NEAR(cl.normalized, -0.416, 1e-3);
  EXPECT_NEAR(cl.p, 0.678, 1e-3);
  // Every law's p-value exists and is a probability.
  for (const auto& m : r.models) {
    EXPECT_EQ(m.p_replicates + m.p_failed, 400u) << family_name(m.family);
    EXPECT_GE(m.p, 0.0);
    EXPECT_LE(m.p, 1.0);
  }
}

TEST(FitTable61, CitiesContinuous) {
  const auto r =
      run(ref("clauset2009/cities.txt"), 1e-3, false, 0, {Family::power_law, Family::exponential});
  expect_row(r, 52.46, 11.88, 2.37, 0.08, 52.457, 2.369952, 580, 0.018848);
  EXPECT_NEAR(model(r, Family::power_law).log_likelihood, -3117.5989, 1e-3);
}

TEST(FitTable61, FlaresContinuous) {
  // Integer-valued but continuous (pitfall 21): --continuous.
  const auto r =
      run(ref("clauset2009/flares.txt"), 1.0, false, 0, {Family::power_law, Family::exponential});
  expect_row(r, 323, 89, 1.79, 0.02, 323, 1.788407, 1711, 0.008293);
  EXPECT_NEAR(model(r, Family::power_law).log_likelihood, -14173.5362, 1e-3);
}

TEST(FitTable61, FiresContinuous) {
  const std::string f = shared_ref("clauset2009/fires.txt");
  if (!std::filesystem::exists(f))
    GTEST_SKIP() << f << " absent (not copied into tests/data: 1 MB)";
  const auto r = run(f, 1.0, std::nullopt, 0, {Family::power_law, Family::exponential});
  EXPECT_FALSE(r.discrete);
  expect_row(r, 6324, 3487, 2.2, 0.3, 6324, 2.163629, 521, 0.035698);
  EXPECT_NEAR(model(r, Family::power_law).log_likelihood, -5449.6311, 1e-3);
}

TEST(FitTable61, PublishedPValuesOfTheDiscreteSets) {
  // CSN's p = 0.68 (terrorism); B = 100 replicates, x_min re-fitted in each.
  const auto t = run(ref("clauset2009/terrorism.txt"), 1.0, true, 100, {Family::power_law});
  expect_p(model(t, Family::power_law), 0.68);
  // Words: the published 0.49 (⚠ not re-checked in statistics.md §10.1) is reproduced neither here
  // (0.677 with B = 1000) nor by Debian's plfit -p exact (0.669 with 625 replicates, seed 42), so
  // words is checked against plfit's value: FitVsPlfit.DiscretePValues.
}

TEST(FitTable61, PublishedPValuesOfTheContinuousSets) {
  // CSN's p = 0.76 (cities), 1.00 (flares); B = 100.
  const auto c = run(ref("clauset2009/cities.txt"), 1e-3, false, 100, {Family::power_law});
  expect_p(model(c, Family::power_law), 0.76);
  const auto f = run(ref("clauset2009/flares.txt"), 1.0, false, 100, {Family::power_law});
  expect_p(model(f, Family::power_law), 1.00);
}

TEST(FitTable61, PublishedPValueOfFires) {
  // CSN's p = 0.05 (plfit -p exact -e 0.05 -s 42 gives 0.02); B = 100 replicates of 2·10⁵ values.
  const std::string f = shared_ref("clauset2009/fires.txt");
  if (!std::filesystem::exists(f)) GTEST_SKIP() << f << " absent";
  const auto r = run(f, 1.0, false, 100, {Family::power_law});
  expect_p(model(r, Family::power_law), 0.05);
}

TEST(FitPlfitData, SyntheticAndNetworkFiles) {
  // §10.2 recomputed values; the network files contain zeros, which lie below x_min.
  auto r = run(ref("plfit/discrete_data.txt"), 1.0, std::nullopt, 0, {Family::power_law});
  EXPECT_TRUE(r.discrete);
  EXPECT_EQ(r.xmin.value, 2.0);
  EXPECT_NEAR(model(r, Family::power_law).params[0].value, 2.583301, 2e-6);
  EXPECT_EQ(r.n_tail.value, 5457.0);
  EXPECT_NEAR(model(r, Family::power_law).log_likelihood, -9155.61701, 1e-4);
  r = run(ref("plfit/continuous_data.txt"), 1.0, std::nullopt, 0, {Family::power_law});
  EXPECT_FALSE(r.discrete);
  EXPECT_NEAR(r.xmin.value, 1.4362829, 1e-6);
  EXPECT_NEAR(model(r, Family::power_law).params[0].value, 2.532820, 2e-6);
  EXPECT_EQ(r.n_tail.value, 5844.0);
  EXPECT_NEAR(model(r, Family::power_law).log_likelihood, -9276.4235, 1e-3);
  r = run(ref("plfit/celegans-indegree.dat"), 1.0, std::nullopt, 0, {Family::power_law});
  EXPECT_EQ(r.xmin.value, 10.0);
  EXPECT_NEAR(model(r, Family::power_law).params[0].value, 2.997200, 2e-6);
  EXPECT_NEAR(model(r, Family::power_law).log_likelihood, -245.14869, 1e-4);
  r = run(ref("plfit/condmat2005-degree.dat"), 1.0, std::nullopt, 0, {Family::power_law});
  EXPECT_EQ(r.xmin.value, 49.0);
  EXPECT_NEAR(model(r, Family::power_law).params[0].value, 3.686343, 2e-6);
  EXPECT_EQ(r.n_tail.value, 739.0);
  EXPECT_NEAR(model(r, Family::power_law).log_likelihood, -3152.48302, 1e-4);
}

TEST(FitPlfitData, OtherCelegansFilesAgainstPlfitTests) {
  // plfit's test suite (§10.2): α to its printed 5 digits, x_min exactly, L to 1e−4, D to 1e−4
  // (the suite's D uses plfit's KS; ours differs in the 4th digit for indegree, §10.2).
  const std::pair<const char*, std::array<double, 3>> files[] = {
      {"plfit/celegans-outdegree.dat", {3.3778, 11, -232.80207}},
      {"plfit/celegans-totaldegree.dat", {3.29264, 18, -315.78214}}};
  for (const auto& [rel, e] : files) {
    const std::string f = shared_ref(rel);
    if (!std::filesystem::exists(f)) GTEST_SKIP() << f << " absent";
    const auto r = run(f, 1.0, std::nullopt, 0, {Family::power_law});
    EXPECT_EQ(r.xmin.value, e[1]) << rel;
    EXPECT_NEAR(model(r, Family::power_law).params[0].value, e[0], 1e-4) << rel;
    EXPECT_NEAR(model(r, Family::power_law).log_likelihood, e[2], 1e-3) << rel;
  }
}
