#include "analysis/random.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace crackle::analysis {

std::uint64_t Rng::index(std::uint64_t n) {
  if (n == 0) throw std::invalid_argument("Rng::index: n must be > 0");
  const std::uint64_t limit = (~std::uint64_t{0}) - (~std::uint64_t{0}) % n;
  for (;;) {
    const std::uint64_t x = g_();
    if (x < limit) return x % n;
  }
}

double Rng::normal() {
  const double u1 = uniform_open();
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

double sample_weibull(Rng& rng, double lambda, double m) {
  return lambda * std::pow(-std::log1p(-rng.uniform()), 1.0 / m);
}

double sample_gamma(Rng& rng, double k, double theta) {
  if (!(k > 0.0) || !(theta > 0.0)) throw std::invalid_argument("sample_gamma: k, θ must be > 0");
  if (k < 1.0) return sample_gamma(rng, k + 1.0, theta) * std::pow(rng.uniform_open(), 1.0 / k);
  const double d = k - 1.0 / 3.0;
  const double c = 1.0 / std::sqrt(9.0 * d);
  for (;;) {
    double x, v;
    do {
      x = rng.normal();
      v = 1.0 + c * x;
    } while (v <= 0.0);
    v = v * v * v;
    const double u = rng.uniform_open();
    if (std::log(u) < 0.5 * x * x + d - d * v + d * std::log(v)) return d * v * theta;
  }
}

double sample_powerlaw_cont(Rng& rng, double alpha, double xmin) {
  return xmin * std::pow(1.0 - rng.uniform(), -1.0 / (alpha - 1.0));
}

std::int64_t sample_zeta(Rng& rng, double alpha, std::int64_t xmin) {
  if (!(alpha > 1.0) || xmin < 1) throw std::invalid_argument("sample_zeta: needs α > 1, xmin ≥ 1");
  const double xm = static_cast<double>(xmin);
  const double am1 = alpha - 1.0;
  const double b = std::pow(1.0 + 1.0 / xm, am1);
  for (;;) {
    const double u = rng.uniform();
    const double v = rng.uniform();
    const double X = std::floor(xm * std::pow(1.0 - u, -1.0 / am1));
    if (X > 9.0e18) continue;  // beyond int64: reject (probability ~ X^{1−α}, negligible)
    const double T = std::pow(1.0 + 1.0 / X, am1);
    if (v * X * (T - 1.0) / (b - 1.0) <= T * xm / b) return static_cast<std::int64_t>(X);
  }
}

DiscreteSampler::DiscreteSampler(std::int64_t k0, const std::vector<double>& weights) : k0_(k0) {
  double s = 0.0;
  cdf_.reserve(weights.size());
  for (const double w : weights) {
    if (!(w >= 0.0)) throw std::invalid_argument("DiscreteSampler: negative weight");
    s += w;
    cdf_.push_back(s);
  }
  if (!(s > 0.0)) throw std::invalid_argument("DiscreteSampler: all weights zero");
  for (double& c : cdf_) c /= s;
  cdf_.back() = 1.0;
}

std::int64_t DiscreteSampler::operator()(Rng& rng) const {
  const double u = rng.uniform();
  const auto it = std::upper_bound(cdf_.begin(), cdf_.end(), u);
  return k0_ + static_cast<std::int64_t>(it - cdf_.begin());
}

}  // namespace crackle::analysis
