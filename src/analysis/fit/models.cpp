#include "analysis/fit/models.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "analysis/fit_models.hpp"
#include "analysis/special.hpp"

namespace crackle::analysis::fit {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// B_{2j}/(2j)! for j = 1..6 (Euler–Maclaurin).
constexpr std::array<double, 6> kB = {1.0 / 6.0 / 2.0,        -1.0 / 30.0 / 24.0,
                                      1.0 / 42.0 / 720.0,     -1.0 / 30.0 / 40320.0,
                                      5.0 / 66.0 / 3628800.0, -691.0 / 2730.0 / 479001600.0};

/// ln(e^a − e^b) for a > b (−∞ when a ≤ b).
double log_diff(double a, double b) {
  if (!(a > b)) return -kInf;
  if (b == -kInf) return a;
  return a + std::log1p(-std::exp(b - a));
}

}  // namespace

double log_erfc(double z) {
  if (z < 25.0) return std::log(std::erfc(z));
  const double z2 = z * z, r = 1.0 / (2.0 * z2);
  // erfc z = e^{−z²}/(z√π) · (1 − r + 3r² − 15r³ + 105r⁴ − …), r = 1/(2z²) < 1e−3 here.
  const double series = 1.0 - r * (1.0 - 3.0 * r * (1.0 - 5.0 * r * (1.0 - 7.0 * r)));
  return -z2 - std::log(z * std::sqrt(std::numbers::pi)) + std::log(series);
}

const char* family_name(Family f) {
  switch (f) {
    case Family::power_law:
      return "power_law";
    case Family::exp_cutoff:
      return "power_law_exp_cutoff";
    case Family::stretched_cutoff:
      return "power_law_stretched_cutoff";
    case Family::lognormal:
      return "lognormal";
    case Family::exponential:
      return "exponential";
  }
  return "?";
}

const char* family_label(Family f) {
  switch (f) {
    case Family::power_law:
      return "power law";
    case Family::exp_cutoff:
      return "PL x exp cutoff";
    case Family::stretched_cutoff:
      return "PL x stretched cutoff";
    case Family::lognormal:
      return "lognormal";
    case Family::exponential:
      return "exponential";
  }
  return "?";
}

std::vector<std::string> param_names(Family f) {
  switch (f) {
    case Family::power_law:
      return {"alpha"};
    case Family::exp_cutoff:
      return {"alpha", "lambda"};
    case Family::stretched_cutoff:
      return {"tau", "b", "delta"};
    case Family::lognormal:
      return {"mu", "sigma"};
    case Family::exponential:
      return {"lambda"};
  }
  return {};
}

Family family_from_name(const std::string& name) {
  for (const Family f : kFamilies)
    if (name == family_name(f)) return f;
  throw std::invalid_argument("unknown model '" + name + "'");
}

Tail make_tail(const std::vector<double>& x, const Support& s) {
  Tail t;
  for (const double v : x)
    if (v >= s.xmin && v <= s.xmax) t.raw.push_back(v);
  std::sort(t.raw.begin(), t.raw.end());
  for (const double v : t.raw) {
    if (t.v.empty() || v != t.v.back()) {
      t.v.push_back(v);
      t.c.push_back(0.0);
    }
    t.c.back() += 1.0;
    const double l = std::log(v);
    t.s_log += l;
    t.s_log2 += l * l;
    t.s_x += v;
  }
  t.n = static_cast<double>(t.raw.size());
  return t;
}

Model::Model(Family f, Support s, std::vector<double> params)
    : f_(f), s_(s), p_(std::move(params)) {
  if (p_.size() != param_names(f_).size())
    throw std::invalid_argument("Model: wrong number of parameters");
  bool ok = s_.xmin > 0.0 && s_.xmax > s_.xmin;
  for (const double v : p_) ok = ok && std::isfinite(v);
  if (ok) {
    switch (f_) {
      case Family::power_law:
        ok = s_.bounded() || p_[0] > 1.0;
        break;
      case Family::exp_cutoff:
        ok = p_[1] > 0.0;
        break;
      case Family::stretched_cutoff:
        ok = p_[1] > 0.0 && p_[2] > 0.0;
        break;
      case Family::lognormal:
        ok = p_[1] > 0.0;
        break;
      case Family::exponential:
        ok = p_[0] > 0.0;
        break;
    }
  }
  lnz_ = ok ? log_mass(s_.xmin, s_.xmax) : kInf;
  if (!std::isfinite(lnz_)) lnz_ = kInf;
}

double Model::h(double x) const {
  switch (f_) {
    case Family::power_law:
      return -p_[0] * std::log(x);
    case Family::exp_cutoff:
      return -p_[0] * std::log(x) - p_[1] * x;
    case Family::stretched_cutoff:
      return -p_[0] * std::log(x) - std::pow(x / p_[1], p_[2]);
    case Family::lognormal: {
      const double l = std::log(x) - p_[0];
      return -std::log(x) - l * l / (2.0 * p_[1] * p_[1]);
    }
    case Family::exponential:
      return -p_[0] * x;
  }
  return 0.0;
}

double Model::h_deriv(double x, int order) const {
  const double ix = 1.0 / x;
  switch (f_) {
    case Family::power_law:
      return order == 1 ? -p_[0] * ix : p_[0] * ix * ix;
    case Family::exp_cutoff:
      return order == 1 ? -p_[0] * ix - p_[1] : p_[0] * ix * ix;
    case Family::stretched_cutoff: {
      const double u = std::pow(x / p_[1], p_[2]), d = p_[2];
      return order == 1 ? (-p_[0] - d * u) * ix : (p_[0] - d * (d - 1.0) * u) * ix * ix;
    }
    case Family::lognormal: {
      const double l = std::log(x) - p_[0], s2 = p_[1] * p_[1];
      return order == 1 ? -(1.0 + l / s2) * ix : (1.0 + (l - 1.0) / s2) * ix * ix;
    }
    case Family::exponential:
      return order == 1 ? -p_[0] : 0.0;
  }
  return 0.0;
}

void Model::taylor(double x, std::array<double, 12>& d) const {
  // Coefficients of ln(x + t) − ln x: (−1)^{m−1}/(m x^m).
  std::array<double, 12> lm{};
  double xm = 1.0;
  for (int m = 1; m < 12; ++m) {
    xm *= x;
    lm[static_cast<std::size_t>(m)] = ((m % 2) ? 1.0 : -1.0) / (m * xm);
  }
  d.fill(0.0);
  switch (f_) {
    case Family::power_law:
      for (std::size_t m = 1; m < 12; ++m) d[m] = -p_[0] * lm[m];
      break;
    case Family::exp_cutoff:
      for (std::size_t m = 1; m < 12; ++m) d[m] = -p_[0] * lm[m];
      d[1] -= p_[1];
      break;
    case Family::stretched_cutoff: {
      // (x+t)^δ/b^δ = u (1 + t/x)^δ, binomial series.
      const double u = std::pow(x / p_[1], p_[2]);
      double binom = 1.0, xp = 1.0;
      for (std::size_t m = 1; m < 12; ++m) {
        binom *= (p_[2] - static_cast<double>(m - 1)) / static_cast<double>(m);
        xp *= x;
        d[m] = -p_[0] * lm[m] - u * binom / xp;
      }
      break;
    }
    case Family::lognormal: {
      std::array<double, 12> w = lm;
      w[0] = std::log(x) - p_[0];
      const double s2 = 2.0 * p_[1] * p_[1];
      for (std::size_t m = 1; m < 12; ++m) {
        double sq = 0.0;
        for (std::size_t i = 0; i <= m; ++i) sq += w[i] * w[m - i];
        d[m] = -lm[m] - sq / s2;
      }
      break;
    }
    case Family::exponential:
      d[1] = -p_[0];
      break;
  }
}

double Model::log_upper(double a) const {
  switch (f_) {
    case Family::power_law:
      if (!(p_[0] > 1.0)) return kInf;
      return (1.0 - p_[0]) * std::log(a) - std::log(p_[0] - 1.0);
    case Family::exp_cutoff:
      return log_norm_cutoff_cont(p_[0], 1.0 / p_[1], 1.0, a);
    case Family::stretched_cutoff:
      return log_norm_cutoff_cont(p_[0], p_[1], p_[2], a);
    case Family::lognormal:
      return std::log(p_[1] * std::sqrt(std::numbers::pi / 2.0)) +
             log_erfc((std::log(a) - p_[0]) / (std::numbers::sqrt2 * p_[1]));
    case Family::exponential:
      return -p_[0] * a - std::log(p_[0]);
  }
  return kInf;
}

double Model::log_integral(double a, double b) const {
  if (!(b > a)) return -kInf;
  if (f_ == Family::power_law && b < kInf) {
    const double u = 1.0 - p_[0], r = std::log(b / a);
    if (std::abs(u) * r < 1e-12) return std::log(r);
    if (u > 0.0) return u * std::log(b) - std::log(u) + std::log1p(-std::exp(-u * r));
    return u * std::log(a) - std::log(-u) + std::log1p(-std::exp(u * r));
  }
  if (f_ == Family::lognormal && b < kInf) {
    const double c = std::log(p_[1] * std::sqrt(std::numbers::pi / 2.0));
    const double k = std::numbers::sqrt2 * p_[1];
    const double za = (std::log(a) - p_[0]) / k, zb = (std::log(b) - p_[0]) / k;
    if (za >= 0.0) return c + log_diff(log_erfc(za), log_erfc(zb));
    if (zb <= 0.0) return c + log_diff(log_erfc(-zb), log_erfc(-za));
    return c + std::log(std::erf(zb) - std::erf(za));
  }
  const double la = log_upper(a);
  if (b == kInf) return la;
  return log_diff(la, log_upper(b));
}

double Model::log_sum(double a, double b) const {
  if (b < a) return -kInf;
  if (f_ == Family::power_law && b == kInf) {
    if (!(p_[0] > 1.0)) return kInf;
    return std::log(hurwitz_zeta(p_[0], a));
  }
  if (f_ == Family::exponential) {
    const double l = p_[0];
    const double head = -l * a - std::log(-std::expm1(-l));
    return b == kInf ? head : head + std::log1p(-std::exp(-l * (b - a + 1.0)));
  }
  // Direct sum until the terms vary slowly (|h'| ≤ 0.5, |h''| ≤ 0.05, k ≥ 64), then
  // Euler–Maclaurin.
  double ref = h(a), sum = 0.0;
  double k = a;
  for (; k <= b; k += 1.0) {
    const double kk = k - a;
    if (kk >= 32.0 && k >= 64.0 && b - k > 256.0) {
      const double d1 = h_deriv(k, 1);
      if ((std::abs(d1) <= 0.5 && std::abs(h_deriv(k, 2)) <= 0.05) || kk > 1e7) break;
    }
    const double hk = h(k);
    if (hk > ref + 600.0) {  // growing terms (h increasing): rescale
      sum *= std::exp(ref - hk);
      ref = hk;
    }
    const double t = std::exp(hk - ref);
    sum += t;
    if (t < 1e-20 * sum && h_deriv(k, 1) < -0.5) return std::log(sum) + ref;
  }
  if (k > b) return std::log(sum) + ref;
  // Σ_{j=k}^{b} f(j) = ∫_k^b f + (f(k) + f(b))/2 + Σ_j B_{2j}/(2j)! (f^{(2j−1)}(b) −
  // f^{(2j−1)}(k)).
  auto odd_derivs = [&](double x, double fx, std::array<double, 6>& out) {
    std::array<double, 12> d{}, e{};
    taylor(x, d);
    e[0] = 1.0;
    for (std::size_t n = 1; n < 12; ++n) {
      double s = 0.0;
      for (std::size_t j = 1; j <= n; ++j) s += static_cast<double>(j) * d[j] * e[n - j];
      e[n] = s / static_cast<double>(n);
    }
    double fact = 1.0;  // (2j−1)!
    for (std::size_t j = 1; j <= 6; ++j) {
      const double m = static_cast<double>(2 * j - 1);
      if (j > 1) fact *= (m - 1.0) * m;
      out[j - 1] = fx * fact * e[2 * j - 1];
    }
  };
  const double fk = std::exp(h(k) - ref);
  double rest = std::exp(log_integral(k, b) - ref) + 0.5 * fk;
  std::array<double, 6> dk{}, db{};
  odd_derivs(k, fk, dk);
  for (std::size_t j = 0; j < 6; ++j) rest -= kB[j] * dk[j];
  if (b < kInf) {
    const double fb = std::exp(h(b) - ref);
    rest += 0.5 * fb;
    odd_derivs(b, fb, db);
    for (std::size_t j = 0; j < 6; ++j) rest += kB[j] * db[j];
  }
  return std::log(sum + rest) + ref;
}

double Model::log_mass(double a, double b) const {
  return s_.discrete ? log_sum(a, b) : log_integral(a, b);
}

double Model::cdf(double x) const {
  if (x < s_.xmin) return 0.0;
  if (x >= s_.xmax) return 1.0;
  if (s_.discrete) return -std::expm1(log_sum(x + 1.0, s_.xmax) - lnz_);
  return -std::expm1(log_integral(x, s_.xmax) - lnz_);
}

double Model::ccdf(double x) const {
  if (x <= s_.xmin) return 1.0;
  if (x > s_.xmax) return 0.0;
  return std::exp(log_mass(x, s_.xmax) - lnz_);
}

double Model::log_likelihood(const Tail& t) const {
  if (!valid()) return -kInf;
  double s = 0.0;
  switch (f_) {
    case Family::power_law:
      s = -p_[0] * t.s_log;
      break;
    case Family::exp_cutoff:
      s = -p_[0] * t.s_log - p_[1] * t.s_x;
      break;
    case Family::lognormal: {
      const double mu = p_[0], s2 = 2.0 * p_[1] * p_[1];
      s = -t.s_log - (t.s_log2 - 2.0 * mu * t.s_log + t.n * mu * mu) / s2;
      break;
    }
    case Family::exponential:
      s = -p_[0] * t.s_x;
      break;
    case Family::stretched_cutoff:
      for (std::size_t i = 0; i < t.v.size(); ++i) s += t.c[i] * h(t.v[i]);
      break;
  }
  return s - t.n * lnz_;
}

// ---- sampling

Sampler::Sampler(const Model& m) : m_(m) {
  if (!m.valid()) throw std::invalid_argument("Sampler: the model cannot be normalised");
  const Support& s = m.support();
  const bool simple =
      m.family() == Family::exponential || (m.family() == Family::power_law && !s.bounded());
  if (!s.discrete || simple) return;
  const double lnz = m.log_norm();
  double cum = 0.0;
  double k = s.xmin;
  constexpr std::size_t kTable = std::size_t{1} << 20;
  for (std::size_t i = 0; i < kTable && k <= s.xmax; ++i, k += 1.0) {
    cum += std::exp(m.h(k) - lnz);
    cdf_.push_back(cum);
    if ((i + 1) % 4096 == 0 && m.log_mass(k + 1.0, s.xmax) - lnz < std::log(1e-17)) {
      k += 1.0;
      k_end_ = k;
      return;  // the rest is negligible
    }
  }
  k_end_ = k;
  if (k <= s.xmax) {
    rest_ = std::exp(m.log_mass(k, s.xmax) - lnz);
    const double hi = s.bounded() ? s.xmax + 0.5 : s.xmax;
    cont_ = std::make_unique<Model>(m.family(), Support{false, k - 0.5, hi}, m.params());
    if (!cont_->valid())
      throw std::invalid_argument("Sampler: the tail of the model cannot be normalised");
  }
}

double Sampler::continuous_inverse(double a, double b, double u) const {
  // Solve g(t) = ln mass(e^t, b) − target = 0, target = ln(1 − u) + ln mass(a, b); g decreases.
  const Model& m = cont_ ? *cont_ : m_;
  const double target = std::log1p(-u) + m.log_mass(a, b);
  auto g = [&](double t) { return m.log_mass(std::exp(t), b) - target; };
  double lo = std::log(a), hi;
  if (b < kInf) {
    hi = std::log(b);
  } else {
    double step = 1.0;
    hi = lo + step;
    while (g(hi) > 0.0 && hi < 1e3) {
      lo = hi;
      step *= 2.0;
      hi = lo + step;
    }
  }
  double t = 0.5 * (lo + hi);
  for (int it = 0; it < 200; ++it) {
    const double gt = g(t);
    if (!std::isfinite(gt)) {
      hi = t;  // beyond the representable mass: move left
    } else if (gt > 0.0) {
      lo = t;
    } else {
      hi = t;
    }
    if (hi - lo < 1e-14 * std::max(1.0, std::abs(t))) break;
    double next = 0.5 * (lo + hi);
    if (std::isfinite(gt)) {
      const double x = std::exp(t);
      const double dg = -std::exp(t + m.h(x) - m.log_mass(x, b));
      if (dg < 0.0 && std::isfinite(dg)) {
        const double nt = t - gt / dg;
        if (nt > lo && nt < hi) next = nt;
      }
      if (std::abs(gt) < 1e-14) break;
    }
    t = next;
  }
  return std::clamp(std::exp(t), a, b);
}

double Sampler::operator()(Rng& rng) const {
  const Support& s = m_.support();
  const auto& p = m_.params();
  if (!s.discrete) {
    if (m_.family() == Family::power_law && !s.bounded())
      return sample_powerlaw_cont(rng, p[0], s.xmin);
    const double u = rng.uniform();
    if (m_.family() == Family::exponential) {
      const double w = s.bounded() ? -std::expm1(-p[0] * (s.xmax - s.xmin)) : 1.0;
      return std::min(s.xmax, s.xmin - std::log1p(-u * w) / p[0]);
    }
    return continuous_inverse(s.xmin, s.xmax, u);
  }
  if (m_.family() == Family::power_law && !s.bounded())
    return static_cast<double>(sample_zeta(rng, p[0], static_cast<std::int64_t>(s.xmin)));
  if (m_.family() == Family::exponential) {
    const double u = rng.uniform();
    const double w = s.bounded() ? -std::expm1(-p[0] * (s.xmax - s.xmin + 1.0)) : 1.0;
    const double j = std::floor(-std::log1p(-u * w) / p[0]);
    return std::min(s.xmax, s.xmin + j);
  }
  const double total = (cdf_.empty() ? 0.0 : cdf_.back()) + rest_;
  const double u = rng.uniform() * total;
  if (!cdf_.empty() && u < cdf_.back()) {
    const auto it = std::upper_bound(cdf_.begin(), cdf_.end(), u);
    return s.xmin + static_cast<double>(it - cdf_.begin());
  }
  const double x = continuous_inverse(cont_->support().xmin, cont_->support().xmax, rng.uniform());
  return std::clamp(std::floor(x + 0.5), k_end_, s.xmax);
}

}  // namespace crackle::analysis::fit
