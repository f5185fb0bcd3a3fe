#include "analysis/special.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace crackle::analysis {
namespace {

// B_{2j}/(2j)! for j = 1..10.
constexpr std::array<double, 10> kBernoulliOverFact = {
    1.0 / 6.0 / 2.0,
    -1.0 / 30.0 / 24.0,
    1.0 / 42.0 / 720.0,
    -1.0 / 30.0 / 40320.0,
    5.0 / 66.0 / 3628800.0,
    -691.0 / 2730.0 / 479001600.0,
    7.0 / 6.0 / 87178291200.0,
    -3617.0 / 510.0 / 20922789888000.0,
    43867.0 / 798.0 / 6402373705728000.0,
    -174611.0 / 330.0 / 2432902008176640000.0};

/// ζ and its first two s-derivatives at once. order = 0, 1, 2.
double zeta_impl(double s, double q, int order) {
  if (!(s > 1.0) || !(q > 0.0)) throw std::domain_error("hurwitz_zeta: needs s > 1, q > 0");
  const int M = q >= 20.0 ? 0 : static_cast<int>(std::ceil(20.0 - q));
  double sum = 0.0;
  for (int k = 0; k < M; ++k) {
    const double x = q + k;
    const double l = std::log(x);
    const double t = std::exp(-s * l);
    sum += order == 0 ? t : (order == 1 ? -l * t : l * l * t);
  }
  const double a = q + M;
  const double la = std::log(a);
  const double sm1 = s - 1.0;
  const double p1 = std::exp(-sm1 * la);  // a^{1−s}
  const double p0 = std::exp(-s * la);    // a^{−s}
  // a^{1−s}/(s−1): derivatives of g(s) = e^{−(s−1) la}/(s−1).
  if (order == 0) sum += p1 / sm1 + 0.5 * p0;
  if (order == 1) sum += p1 * (-la / sm1 - 1.0 / (sm1 * sm1)) - 0.5 * la * p0;
  if (order == 2) sum += p1 * (la * la / sm1 + 2.0 * la / (sm1 * sm1) + 2.0 / (sm1 * sm1 * sm1)) + 0.5 * la * la * p0;
  // Bernoulli terms T_j = C_j P_j(s) a^{−s−2j+1}, P_j(s) = Π_{i=0}^{2j−2} (s+i).
  double P = 1.0, dP = 0.0, d2P = 0.0;  // P and its derivatives, built up by the product rule
  double pw = p0 * a;                   // a^{−s+1}, divided by a² each j → a^{−s−2j+1}
  for (std::size_t j = 1; j <= kBernoulliOverFact.size(); ++j) {
    const int i_lo = j == 1 ? 0 : static_cast<int>(2 * j - 3);
    for (int i = i_lo; i <= static_cast<int>(2 * j - 2); ++i) {
      const double f = s + i;
      d2P = d2P * f + 2.0 * dP;
      dP = dP * f + P;
      P *= f;
    }
    pw /= a * a;
    const double c = kBernoulliOverFact[j - 1] * pw;
    if (order == 0) sum += c * P;
    if (order == 1) sum += c * (dP - la * P);
    if (order == 2) sum += c * (d2P - 2.0 * la * dP + la * la * P);
  }
  return sum;
}

/// ln Γ(a,x) via the Lentz continued fraction (valid for x > 0, any a; fast for x > a + 1).
double log_upper_gamma_cf(double a, double x) {
  constexpr double tiny = 1e-300;
  double b = x + 1.0 - a;
  double c = 1.0 / tiny;
  double d = 1.0 / b;
  double h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < 1e-16) break;
  }
  return -x + a * std::log(x) + std::log(h);
}

/// Regularised lower P(a,x) by its series (x < a + 1).
double gamma_p_series(double a, double x) {
  double ap = a, sum = 1.0 / a, del = sum;
  for (int n = 0; n < 10000; ++n) {
    ap += 1.0;
    del *= x / ap;
    sum += del;
    if (std::abs(del) < std::abs(sum) * 1e-17) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

/// E1(x) = Γ(0,x) for 0 < x ≤ 1 by its power series.
double expint_e1_small(double x) {
  double sum = 0.0, term = 1.0;
  for (int k = 1; k < 200; ++k) {
    term *= -x / k;
    sum += term / k;
    if (std::abs(term) < 1e-18) break;
  }
  return -std::numbers::egamma - std::log(x) - sum;
}

}  // namespace

double hurwitz_zeta(double s, double q) { return zeta_impl(s, q, 0); }
double hurwitz_zeta_ds(double s, double q) { return zeta_impl(s, q, 1); }
double hurwitz_zeta_ds2(double s, double q) { return zeta_impl(s, q, 2); }

double digamma(double x) {
  if (!(x > 0.0)) throw std::domain_error("digamma: x must be > 0");
  double r = 0.0;
  while (x < 12.0) {
    r -= 1.0 / x;
    x += 1.0;
  }
  const double f = 1.0 / (x * x);
  return r + std::log(x) - 0.5 / x -
         f * (1.0 / 12.0 - f * (1.0 / 120.0 - f * (1.0 / 252.0 - f * (1.0 / 240.0 - f * (1.0 / 132.0)))));
}

double trigamma(double x) {
  if (!(x > 0.0)) throw std::domain_error("trigamma: x must be > 0");
  double r = 0.0;
  while (x < 12.0) {
    r += 1.0 / (x * x);
    x += 1.0;
  }
  const double f = 1.0 / (x * x);
  return r + 1.0 / x + 0.5 * f +
         (1.0 / x) * f * (1.0 / 6.0 - f * (1.0 / 30.0 - f * (1.0 / 42.0 - f * (1.0 / 30.0 - f * (5.0 / 66.0)))));
}

double gamma_q(double a, double x) {
  if (!(a > 0.0) || x < 0.0) throw std::domain_error("gamma_q: needs a > 0, x ≥ 0");
  if (x == 0.0) return 1.0;
  if (x < a + 1.0) return 1.0 - gamma_p_series(a, x);
  return std::exp(log_upper_gamma_cf(a, x) - std::lgamma(a));
}

double log_upper_gamma(double s, double x) {
  if (!(x > 0.0)) throw std::domain_error("upper_gamma: x must be > 0");
  if (s > 0.0) {
    if (x < s + 1.0) return std::lgamma(s) + std::log1p(-gamma_p_series(s, x));
    return log_upper_gamma_cf(s, x);
  }
  if (x > 1.0) return log_upper_gamma_cf(s, x);
  // Downward recurrence from a0 ∈ (0, 1], or from a0 = 0 when s is an integer.
  const double n = std::ceil(-s);
  double a0 = s + n;
  double g;
  if (a0 == 0.0) {
    g = expint_e1_small(x);
  } else {
    if (a0 <= 0.0) a0 += 1.0;
    g = std::exp(std::lgamma(a0) + std::log1p(-gamma_p_series(a0, x)));
  }
  for (double a = a0; a - 1.0 >= s - 1e-12; a -= 1.0) g = (g - std::exp((a - 1.0) * std::log(x) - x)) / (a - 1.0);
  return std::log(g);
}

double upper_gamma(double s, double x) { return std::exp(log_upper_gamma(s, x)); }

}  // namespace crackle::analysis
