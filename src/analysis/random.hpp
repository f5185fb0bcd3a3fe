// A portable random stream (PCG64, libpcg-cpp) and the samplers used by bootstraps and tests.
// No std:: distributions: their algorithms differ between standard libraries, and the test
// seeds must give the same samples everywhere. Every sampler is an explicit inversion or
// rejection algorithm on uniform deviates u = (x >> 11)·2^−53.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <pcg_random.hpp>

namespace crackle::analysis {

class Rng {
 public:
  explicit Rng(std::uint64_t seed, std::uint64_t stream = 0) : g_(seed, stream) {}
  double uniform() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }           ///< [0, 1)
  double uniform_open() { return (static_cast<double>(g_() >> 11) + 0.5) * 0x1.0p-53; }  ///< (0, 1)
  /// Uniform integer in [0, n) by rejection (no modulo bias); n > 0.
  std::uint64_t index(std::uint64_t n);
  double normal();          ///< standard normal, Box–Muller (cos branch only; no cached state)
  double exponential() { return -std::log1p(-uniform()); }
  std::uint64_t raw() { return g_(); }

 private:
  pcg64 g_;
};

/// Weibull(λ, m) by inversion: x = λ (−ln(1−u))^{1/m}.
double sample_weibull(Rng& rng, double lambda, double m);
/// Gamma(k, θ) by Marsaglia–Tsang (k ≥ 1), with the u^{1/k} boost for k < 1.
double sample_gamma(Rng& rng, double k, double theta);
/// Continuous power law p(x) ∝ x^{−α} on [xmin, ∞), α > 1: x = xmin (1−u)^{−1/(α−1)}.
double sample_powerlaw_cont(Rng& rng, double alpha, double xmin);
/// Discrete power law p(k) = k^{−α}/ζ(α, xmin) on k ≥ xmin, α > 1: exact rejection method of
/// Devroye (plfit sampling.c `plfit_rzeta`): b = (1+1/xmin)^{α−1}; repeat
/// X = floor(xmin (1−u)^{−1/(α−1)}), T = (1+1/X)^{α−1} until v X (T−1)/(b−1) ≤ T xmin/b.
std::int64_t sample_zeta(Rng& rng, double alpha, std::int64_t xmin);

/// Sampling from a finite pmf on {k0, k0+1, …} by inverse CDF with binary search.
class DiscreteSampler {
 public:
  DiscreteSampler(std::int64_t k0, const std::vector<double>& weights);  ///< weights ≥ 0, not all 0
  std::int64_t operator()(Rng& rng) const;

 private:
  std::int64_t k0_;
  std::vector<double> cdf_;
};

}  // namespace crackle::analysis
