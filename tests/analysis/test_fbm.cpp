// Equal-load-sharing fibre bundle with Weibull(λ, m) thresholds under strain control: the stress
// σ(ε) = (1 − P(ε)) E ε peaks at ε* = λ m^{−1/m}, where the broken fraction is
// D(m) = P(ε*) = 1 − e^{−1/m} (paper §III; docs/statistics.md §10.7).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "analysis/random.hpp"

using namespace crackle::analysis;

namespace {
/// Damage at the peak of the empirical σ(ε): with sorted thresholds ε_(1) ≤ … ≤ ε_(N), the stress
/// just before the k-th break is (N−k+1) ε_(k)/N (E = 1). D = (k*−1)/N at the maximising k*.
double fbm_peak_damage(Rng& rng, std::size_t N, double lambda, double m) {
  std::vector<double> th(N);
  for (auto& v : th) v = sample_weibull(rng, lambda, m);
  std::sort(th.begin(), th.end());
  std::size_t best = 0;
  double smax = -1.0;
  for (std::size_t k = 0; k < N; ++k) {
    const double s = static_cast<double>(N - k) * th[k];
    if (s > smax) { smax = s; best = k; }
  }
  return static_cast<double>(best) / static_cast<double>(N);
}
}  // namespace

// Tolerance: the broken fraction at a fixed ε fluctuates by the binomial standard error
// sqrt(D(1−D)/N); the argmax of the noisy, flat-topped σ(ε) adds a wander of the peak position of
// order N^{−1/3} (a cube-root, Chernoff-type law), larger than N^{−1/2}. We therefore average R
// independent bundles and allow 3·sqrt(D(1−D)/N)·N^{1/6}/√R, i.e. the binomial error inflated
// by the cube-root factor N^{1/6} (= 7.7 at N = 2·10^5). Measured over 40 bundles at N = 2·10^5:
// sd(D)/binomial SE = 4.9 (m = 1) and 4.7 (m = 4), so the bound sits at ≈ 4.6 sd of the mean.
TEST(FibreBundle, DamageAtPeakApproachesMeanField) {
  Rng rng(2024);
  const std::size_t N = 200000;
  const int R = 4;
  for (const double m : {1.0, 2.0, 4.0, 10.0}) {
    double mean = 0.0;
    for (int r = 0; r < R; ++r) mean += fbm_peak_damage(rng, N, 1.0, m) / R;
    const double D = 1.0 - std::exp(-1.0 / m);
    const double se = std::sqrt(D * (1.0 - D) / static_cast<double>(N));
    const double tol = 3.0 * se * std::pow(static_cast<double>(N), 1.0 / 6.0) / std::sqrt(static_cast<double>(R));
    EXPECT_NEAR(mean, D, tol) << "m = " << m;
  }
}
