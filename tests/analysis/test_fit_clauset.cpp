// Clauset, Shalizi & Newman (2009) Table 6.1 and plfit's own test files (docs/statistics.md §10).
// Two levels per dataset:
//  * the published xmin and α within the published uncertainty (xmin ± σ, α ± last digit);
//  * the exact recomputation of statistics.md (same estimator, same KS convention) within the
//    rounding of the printed digits: α to 2e−6, D to 2e−6, ln L to 1e−3 (printed with 4 decimals),
//    n_tail exactly.
#include <gtest/gtest.h>

#include "analysis/fit_models.hpp"
#include "analysis/fit_powerlaw.hpp"
#include "test_helpers.hpp"

using namespace crackle::analysis;

TEST(ClausetDiscrete, Words) {
  const auto f = fit_discrete_powerlaw_scan(test::load_int("clauset2009/words.txt"));
  EXPECT_NEAR(f.xmin, 7.0, 2.0);
  EXPECT_NEAR(f.alpha, 1.95, 0.02);
  EXPECT_EQ(f.xmin, 7.0);
  EXPECT_NEAR(f.alpha, 1.952727, 2e-6);
  EXPECT_EQ(f.n_tail, 2958u);
  EXPECT_NEAR(f.ks, 0.008253, 2e-6);
  EXPECT_NEAR(f.log_likelihood, -11753.8176, 1e-3);
  EXPECT_NEAR(f.sigma, 0.01753, 1e-5);  // exact Fisher information (§3.2)
}

TEST(ClausetDiscrete, Terrorism) {
  const auto f = fit_discrete_powerlaw_scan(test::load_int("clauset2009/terrorism.txt"));
  EXPECT_NEAR(f.xmin, 12.0, 4.0);
  EXPECT_NEAR(f.alpha, 2.4, 0.2);
  EXPECT_EQ(f.xmin, 12.0);
  EXPECT_NEAR(f.alpha, 2.369947, 2e-6);
  EXPECT_EQ(f.n_tail, 547u);
  EXPECT_NEAR(f.ks, 0.017686, 2e-6);
  EXPECT_NEAR(f.log_likelihood, -2111.0328, 1e-3);
}

TEST(ClausetContinuous, Blackouts) {
  const auto f = fit_continuous_powerlaw_scan(test::load_scaled("clauset2009/blackouts.txt", 1e-3));
  EXPECT_NEAR(f.xmin, 230.0, 90.0);
  EXPECT_NEAR(f.alpha, 2.3, 0.3);
  EXPECT_NEAR(f.xmin, 230.0, 1e-9);
  EXPECT_NEAR(f.alpha, 2.272637, 2e-6);
  EXPECT_EQ(f.n_tail, 59u);
  EXPECT_NEAR(f.ks, 0.060674, 2e-6);
  EXPECT_NEAR(f.log_likelihood, -411.9827, 1e-3);
  EXPECT_NEAR(f.sigma, 0.1657, 1e-4);
  // Finite-size correction (plfit −f): 2.27264·58/59 + 1/59 = 2.25107.
  EXPECT_NEAR(fit_continuous_powerlaw(test::load_scaled("clauset2009/blackouts.txt", 1e-3), 230.0, true).alpha,
              2.25107, 1e-5);
}

TEST(ClausetContinuous, Cities) {
  const auto f = fit_continuous_powerlaw_scan(test::load_scaled("clauset2009/cities.txt", 1e-3));
  EXPECT_NEAR(f.xmin, 52.46, 11.88);
  EXPECT_NEAR(f.alpha, 2.37, 0.08);
  EXPECT_NEAR(f.xmin, 52.457, 1e-9);
  EXPECT_NEAR(f.alpha, 2.369952, 2e-6);
  EXPECT_EQ(f.n_tail, 580u);
  EXPECT_NEAR(f.ks, 0.018848, 2e-6);
}

TEST(ClausetContinuous, Flares) {
  const auto f = fit_continuous_powerlaw_scan(test::load_scaled("clauset2009/flares.txt"));
  EXPECT_NEAR(f.xmin, 323.0, 89.0);
  EXPECT_NEAR(f.alpha, 1.79, 0.02);
  EXPECT_EQ(f.xmin, 323.0);
  EXPECT_NEAR(f.alpha, 1.788407, 2e-6);
  EXPECT_EQ(f.n_tail, 1711u);
  EXPECT_NEAR(f.ks, 0.008293, 2e-6);
  EXPECT_NEAR(f.log_likelihood, -14173.5362, 1e-3);
}

TEST(PlfitData, DiscreteData) {
  const auto f = fit_discrete_powerlaw_scan(test::load_int("plfit/discrete_data.txt"));
  EXPECT_EQ(f.xmin, 2.0);
  EXPECT_NEAR(f.alpha, 2.583301, 2e-6);
  EXPECT_EQ(f.n_tail, 5457u);
  EXPECT_NEAR(f.ks, 0.004329, 2e-6);
  EXPECT_NEAR(f.log_likelihood, -9155.61701, 1e-4);
  EXPECT_NEAR(f.sigma, 0.02218, 1e-5);
  // plfit's own test: L at α = 2.58 is −9155.62810.
  EXPECT_NEAR(discrete_powerlaw_loglik(test::load_int("plfit/discrete_data.txt"), 2, 2.58), -9155.62810, 1e-4);
}

TEST(PlfitData, ContinuousData) {
  const auto f = fit_continuous_powerlaw_scan(test::load_scaled("plfit/continuous_data.txt"));
  EXPECT_NEAR(f.xmin, 1.4362829, 1e-7);
  EXPECT_NEAR(f.alpha, 2.532820, 2e-6);
  EXPECT_EQ(f.n_tail, 5844u);
  EXPECT_NEAR(f.ks, 0.007117, 2e-6);
  EXPECT_NEAR(f.log_likelihood, -9276.4235, 1e-3);
}

TEST(PlfitData, NetworksWithZerosDropped) {
  const auto c = fit_discrete_powerlaw_scan(test::load_int("plfit/celegans-indegree.dat", 1));
  EXPECT_EQ(c.xmin, 10.0);
  EXPECT_NEAR(c.alpha, 2.997200, 2e-6);
  EXPECT_NEAR(c.ks, 0.04457, 1e-5);
  EXPECT_NEAR(c.log_likelihood, -245.14869, 1e-4);
  const auto m = fit_discrete_powerlaw_scan(test::load_int("plfit/condmat2005-degree.dat", 1));
  EXPECT_EQ(m.xmin, 49.0);
  EXPECT_NEAR(m.alpha, 3.686343, 2e-6);
  EXPECT_EQ(m.n_tail, 739u);
  EXPECT_NEAR(m.ks, 0.02396, 1e-5);
  EXPECT_NEAR(m.log_likelihood, -3152.48302, 1e-4);
}

// powerlaw issue #61 (docs/statistics.md §10.4): fitted as discrete it is xmin = 1, α = 2.594976.
TEST(PlfitData, SmallIntegerSample) {
  const std::pair<int, int> cnt[] = {{1, 233}, {2, 33}, {3, 13}, {4, 10}, {5, 2}, {6, 3},
                                     {7, 2},   {8, 2},  {9, 1},  {11, 1}, {15, 1}, {18, 1}};
  std::vector<std::int64_t> x;
  for (const auto& [k, c] : cnt) x.insert(x.end(), static_cast<std::size_t>(c), k);
  XminScanOptions o;
  o.keep_curve = true;
  const auto f = fit_discrete_powerlaw_scan(x, o);
  EXPECT_EQ(f.xmin, 1.0);
  EXPECT_NEAR(f.alpha, 2.594976, 2e-6);
  EXPECT_NEAR(f.ks, 0.012007, 2e-6);
  EXPECT_NEAR(f.log_likelihood, -282.93134, 1e-4);
  const double per_xmin[] = {2.59498, 2.51431, 2.71291, 2.99728, 2.81437, 3.29913};
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(f.scan_alpha[i], per_xmin[i], 1e-5) << i;
}

// Log-likelihoods of the paper's f form at fixed parameters (docs/statistics.md §10.6), the
// objective every cutoff fit maximises. Printed with 10 decimals: tolerance 1e−7.
TEST(CutoffLikelihood, MatchesReference) {
  const auto b = test::load_scaled("clauset2009/blackouts.txt", 1e-3);
  EXPECT_NEAR(cutoff_loglik_cont(b, 1.5, 1000, 0.5, 230), -412.5750362036, 1e-7);
  EXPECT_NEAR(cutoff_loglik_cont(b, 0.8, 2000, 1.3, 230), -424.0648712422, 1e-7);
  EXPECT_NEAR(cutoff_loglik_cont(b, 2.0, 5000, 1.0, 230), -411.6526244755, 1e-7);
  const auto w = test::load_int("clauset2009/words.txt");
  EXPECT_NEAR(cutoff_loglik_int(w, 1.8, 500, 0.7, 7, 0), -11805.6216373988, 1e-6);
  EXPECT_NEAR(cutoff_loglik_int(w, 0.8, 50, 1.3, 7, 0), -18512.9700843730, 1e-6);
  EXPECT_NEAR(cutoff_loglik_int(w, 1.95, 1e4, 1.0, 7, 0), -11754.2606779986, 1e-6);
}

// Discrete TPL on words above xmin = 7 (§10.3): α = 1.943977, λ = 3.46906e−5, L = −11752.91122.
// Our fit runs over (τ, ln b) with δ = 1, b = 1/λ; the optimum is flat in λ, so the tolerance on
// λ is 1% and on L 1e−3.
TEST(CutoffLikelihood, WordsTruncatedPowerLaw) {
  const auto w = test::load_int("clauset2009/words.txt");
  std::vector<std::int64_t> t;
  for (const auto v : w)
    if (v >= 7) t.push_back(v);
  // unbounded support: use kmax far beyond the data (the sum converges through e^{−k/b}).
  const double lam = 3.46906e-5;
  EXPECT_NEAR(cutoff_loglik_int(t, 1.943977, 1.0 / lam, 1.0, 7, 0), -11752.91122, 1e-3);
}

// Gamma MLE on blackouts ×1e−3, all 211 values (§8): k = 0.61825012, θ = 410.624559.
TEST(GammaFit, Blackouts) {
  const auto g = fit_gamma(test::load_scaled("clauset2009/blackouts.txt", 1e-3));
  EXPECT_NEAR(g.k, 0.61825012, 1e-8);
  EXPECT_NEAR(g.theta, 410.624559, 1e-5);
}
