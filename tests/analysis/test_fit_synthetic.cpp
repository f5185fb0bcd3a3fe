// Synthetic samples from known laws at fixed seeds (PCG64 + explicit inversion/rejection, so the
// samples are the same on every platform). Each estimate must lie within 3 of its own estimated
// standard errors of the true value: for a well-specified MLE the z-score is ≈ N(0,1), so a
// single check fails with probability 0.27% — and with fixed seeds the outcome is reproducible.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/bootstrap.hpp"
#include "analysis/fit_models.hpp"
#include "analysis/fit_powerlaw.hpp"
#include "analysis/random.hpp"

using namespace crackle::analysis;

namespace {
#define EXPECT_WITHIN_3SE(est, truth, se)                                              \
  do {                                                                                 \
    EXPECT_TRUE(std::isfinite(se) && (se) > 0.0) << #se " = " << (se);                 \
    EXPECT_LE(std::abs((est) - (truth)), 3.0 * (se)) << #est " = " << (est) << " ± " << (se); \
  } while (0)

double cutoff_pmf(double k, double tau, double b, double delta) { return std::pow(k, -tau) * std::exp(-std::pow(k / b, delta)); }

std::vector<std::int64_t> sample_cutoff(Rng& rng, std::size_t n, double tau, double b, double delta, int kmax) {
  std::vector<double> w;
  for (int k = 1; k <= kmax; ++k) w.push_back(cutoff_pmf(k, tau, b, delta));
  const DiscreteSampler s(1, w);
  std::vector<std::int64_t> x(n);
  for (auto& v : x) v = s(rng);
  return x;
}
}  // namespace

TEST(SyntheticFit, DiscretePowerLaw) {
  Rng rng(101);
  std::vector<std::int64_t> x(5000);
  for (auto& v : x) v = sample_zeta(rng, 2.5, 1);
  const auto f = fit_discrete_powerlaw(x, 1);
  EXPECT_WITHIN_3SE(f.alpha, 2.5, f.sigma);
  // The same law above xmin = 5 (the sampler's exactness at xmin > 1).
  std::vector<std::int64_t> y(5000);
  for (auto& v : y) v = sample_zeta(rng, 2.2, 5);
  const auto g = fit_discrete_powerlaw(y, 5);
  EXPECT_WITHIN_3SE(g.alpha, 2.2, g.sigma);
}

TEST(SyntheticFit, ContinuousPowerLawAndScan) {
  Rng rng(102);
  std::vector<double> x(5000);
  for (auto& v : x) v = sample_powerlaw_cont(rng, 2.2, 3.0);
  const auto f = fit_continuous_powerlaw(x, 3.0);
  EXPECT_WITHIN_3SE(f.alpha, 2.2, f.sigma);
  // Truncated Pareto on [3, 30] from the same law's samples inside the range.
  const auto t = fit_truncated_continuous_powerlaw(x, 3.0, 30.0);
  EXPECT_WITHIN_3SE(t.alpha, 2.2, t.sigma);
}

TEST(SyntheticFit, BoundedPowerLawBelowOne) {
  Rng rng(103);
  const auto x = sample_cutoff(rng, 5000, 0.8, 1e300, 1.0, 200);  // pure k^−0.8 on 1..200
  const auto f = fit_bounded_powerlaw(x, 1, 200);
  EXPECT_WITHIN_3SE(f.alpha, 0.8, f.sigma);
}

TEST(SyntheticFit, StretchedCutoffOnBoundedSupport) {
  Rng rng(104);
  const auto x = sample_cutoff(rng, 20000, 1.3, 40.0, 1.5, 200);
  const auto f = fit_cutoff_int(x, 1, 200);
  EXPECT_WITHIN_3SE(f.tau, 1.3, f.se_tau);
  EXPECT_WITHIN_3SE(f.b, 40.0, f.se_b);
  EXPECT_WITHIN_3SE(f.delta, 1.5, f.se_delta);
}

TEST(SyntheticFit, StretchedCutoffTauBelowOne) {
  Rng rng(105);
  const auto x = sample_cutoff(rng, 20000, 0.8, 30.0, 1.3, 200);
  const auto f = fit_cutoff_int(x, 1, 200);
  EXPECT_WITHIN_3SE(f.tau, 0.8, f.se_tau);
  EXPECT_WITHIN_3SE(f.b, 30.0, f.se_b);
  EXPECT_WITHIN_3SE(f.delta, 1.3, f.se_delta);
}

TEST(SyntheticFit, PowerLawExponentialCutoff) {
  Rng rng(106);
  const auto x = sample_cutoff(rng, 20000, 1.5, 50.0, 1.0, 200);
  const auto f = fit_cutoff_int(x, 1, 200, 1.0);
  EXPECT_EQ(f.delta, 1.0);
  EXPECT_WITHIN_3SE(f.tau, 1.5, f.se_tau);
  EXPECT_WITHIN_3SE(f.b, 50.0, f.se_b);
}

TEST(SyntheticFit, ContinuousCutoff) {
  // x ≥ 1 from x^−1.6 e^{−x/100}: power-law proposal, accepted with probability e^{−(x−1)/100}.
  Rng rng(107);
  std::vector<double> x;
  while (x.size() < 10000) {
    const double v = sample_powerlaw_cont(rng, 1.6, 1.0);
    if (rng.uniform() < std::exp(-(v - 1.0) / 100.0)) x.push_back(v);
  }
  const auto f = fit_cutoff_cont(x, 1.0, 1.0);
  EXPECT_WITHIN_3SE(f.tau, 1.6, f.se_tau);
  EXPECT_WITHIN_3SE(f.b, 100.0, f.se_b);
}

TEST(SyntheticFit, Gamma) {
  Rng rng(108);
  std::vector<double> x(5000);
  for (auto& v : x) v = sample_gamma(rng, 0.7, 2.0);
  const auto g = fit_gamma(x);
  EXPECT_WITHIN_3SE(g.k, 0.7, g.se_k);
  EXPECT_WITHIN_3SE(g.theta, 2.0, g.se_theta);
  // Left-truncated at 0.5 (waiting times T ≥ t_corr): the truncated likelihood recovers the law.
  const auto t = fit_gamma_truncated(x, 0.5);
  EXPECT_WITHIN_3SE(t.k, 0.7, t.se_k);
  EXPECT_WITHIN_3SE(t.theta, 2.0, t.se_theta);
  std::vector<double> y(5000);
  for (auto& v : y) v = sample_gamma(rng, 3.5, 0.5);  // the k ≥ 1 branch of the sampler
  const auto h = fit_gamma(y);
  EXPECT_WITHIN_3SE(h.k, 3.5, h.se_k);
}

TEST(SyntheticFit, CrackTipMixture) {
  Rng rng(109);
  const double g = 2.5, b = 30.0, w = 0.7;
  double H = 0, E = 0;
  for (int l = 1; l <= 200; ++l) { H += std::pow(l, -g); E += std::exp(-(l - 1) / b); }
  std::vector<double> p;
  for (int l = 1; l <= 200; ++l) p.push_back(w * std::pow(l, -g) / H + (1 - w) * std::exp(-(l - 1) / b) / E);
  const DiscreteSampler s(1, p);
  std::vector<std::int64_t> x(20000);
  for (auto& v : x) v = s(rng);
  const auto f = fit_ctj_mixture(x, 200);
  EXPECT_WITHIN_3SE(f.gamma, g, f.se_gamma);
  EXPECT_WITHIN_3SE(f.b, b, f.se_b);
  EXPECT_WITHIN_3SE(f.w, w, f.se_w);
  // The paper's a and c reproduce the pmf: a l^−γ + c e^{−l/b} at l = 3.
  EXPECT_NEAR(f.a * std::pow(3.0, -f.gamma) + f.c * std::exp(-3.0 / f.b),
              f.w * std::pow(3.0, -f.gamma) / [&] { double h = 0; for (int l = 1; l <= 200; ++l) h += std::pow(l, -f.gamma); return h; }() +
                  (1 - f.w) * std::exp(-2.0 / f.b) / [&] { double e = 0; for (int l = 1; l <= 200; ++l) e += std::exp(-(l - 1) / f.b); return e; }(),
              1e-12);
}

TEST(SyntheticFit, BinomialDamageProfile) {
  Rng rng(110);
  const double A = 0.8, rho = 0.7, r0 = 20.0;
  std::vector<double> r;
  std::vector<long> k, M;
  for (int i = 1; i <= 100; ++i) {
    const double d = A * std::pow(i, -rho) * std::exp(-i / r0);
    long c = 0;
    for (int s = 0; s < 400; ++s) c += rng.uniform() < d;
    r.push_back(i);
    k.push_back(c);
    M.push_back(400);
  }
  const auto f = fit_damage_profile(r, k, M);
  EXPECT_WITHIN_3SE(f.A, A, f.se_A);
  EXPECT_WITHIN_3SE(f.rho, rho, f.se_rho);
  EXPECT_WITHIN_3SE(f.r0, r0, f.se_r0);
}

TEST(SyntheticFit, DamageVersusM) {
  Rng rng(111);
  const double B = 0.05, A = 0.6, mu = 1.5, sig = 0.004;
  std::vector<double> m{1, 1.5, 2, 3, 4, 6, 8, 12, 20, 35, 50}, D, s;
  for (const double mi : m) {
    D.push_back(B + A * std::pow(mi, -mu) + sig * rng.normal());
    s.push_back(sig);
  }
  const auto f = fit_damage_vs_m(m, D, s);
  EXPECT_WITHIN_3SE(f.B, B, f.se_B);
  EXPECT_WITHIN_3SE(f.A, A, f.se_A);
  EXPECT_WITHIN_3SE(f.mu, mu, f.se_mu);
  // χ² ~ χ²_8: far below 30 (p < 2e−4) when the model and errors are right.
  EXPECT_LT(f.chi2, 30.0);
}

// The paper-style LSQ on log bins must land near the truth as well; its errors treat c_k as
// inverse variances of ln p_k (an approximation), so allow 4 of them.
TEST(SyntheticFit, LeastSquaresOnLogBins) {
  Rng rng(112);
  const auto x = sample_cutoff(rng, 50000, 1.3, 40.0, 1.5, 200);
  const auto f = fit_cutoff_logbins(log_bins_int(x, 10, 1, 200));
  EXPECT_LE(std::abs(f.tau - 1.3), 4.0 * f.se_tau) << f.tau << " ± " << f.se_tau;
  EXPECT_LE(std::abs(f.delta - 1.5), 4.0 * f.se_delta) << f.delta << " ± " << f.se_delta;
  // a is the normaliser 1/Z when the histogram is normalised: Z(1.3, 40, 1.5) = 2.6501 (§10.6).
  EXPECT_NEAR(f.a, 1.0 / 2.65011614551057, 0.05 / 2.65);
}

// Bootstrap over runs: for independent runs of iid samples the bootstrap spread of α̂ must agree
// with the asymptotic σ. With B = 300 replicates the sd itself is uncertain by ≈ 1/√(2B) = 4%;
// ±25% leaves room for the O(1/√n_run) non-normality of the per-run pools.
TEST(SyntheticFit, BootstrapOverRuns) {
  Rng rng(113);
  std::vector<std::vector<std::int64_t>> runs(40);
  for (auto& r : runs) {
    r.resize(100);
    for (auto& v : r) v = sample_zeta(rng, 2.5, 1);
  }
  const auto est = [](const std::vector<std::vector<std::int64_t>>& rs) {
    return std::vector<double>{fit_discrete_powerlaw(pool_runs(rs), 1).alpha};
  };
  const auto bs = bootstrap_runs(runs, est, 300, 7);
  const auto f = fit_discrete_powerlaw(pool_runs(runs), 1);
  EXPECT_EQ(bs.failed, 0u);
  EXPECT_EQ(bs.estimate[0], f.alpha);
  EXPECT_NEAR(bs.sd[0] / f.sigma, 1.0, 0.25);
  // Same seed, same replicates.
  EXPECT_EQ(bootstrap_runs(runs, est, 20, 7).replicates, bootstrap_runs(runs, est, 20, 7).replicates);
}
