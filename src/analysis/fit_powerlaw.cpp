#include "analysis/fit_powerlaw.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "analysis/optimize.hpp"
#include "analysis/special.hpp"

namespace crackle::analysis {
namespace {

struct Tail {
  std::vector<std::int64_t> values;  ///< unique tail values, increasing
  std::vector<double> counts;        ///< their multiplicities
  double n = 0.0, s1 = 0.0;          ///< tail size and Σ ln x
};

Tail make_tail(const std::vector<std::int64_t>& sorted, std::size_t first) {
  Tail t;
  for (std::size_t i = first; i < sorted.size(); ++i) {
    if (t.values.empty() || sorted[i] != t.values.back()) {
      t.values.push_back(sorted[i]);
      t.counts.push_back(0.0);
    }
    t.counts.back() += 1.0;
    t.s1 += std::log(static_cast<double>(sorted[i]));
  }
  t.n = static_cast<double>(sorted.size() - first);
  return t;
}

/// α̂ of the discrete power law: root of g(α) = −ζ'/ζ − s1/n (decreasing), by Newton inside a
/// shrinking bracket [lo, hi] (bisection whenever Newton leaves it).
double discrete_alpha(double xmin, double n, double s1) {
  const double target = s1 / n;
  auto g = [&](double a) { return -hurwitz_zeta_ds(a, xmin) / hurwitz_zeta(a, xmin) - target; };
  double lo = 1.0 + 1e-9, hi = 50.0;
  if (g(hi) > 0.0) return hi;
  double a = 2.0;
  for (int it = 0; it < 200; ++it) {
    const double z = hurwitz_zeta(a, xmin), z1 = hurwitz_zeta_ds(a, xmin), z2 = hurwitz_zeta_ds2(a, xmin);
    const double ga = -z1 / z - target;
    if (ga > 0.0) lo = a; else hi = a;
    const double dg = -(z2 / z - (z1 / z) * (z1 / z));  // −Var(ln x) < 0
    double next = a - ga / dg;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - a) < 1e-13 * a || hi - lo < 1e-13) return next;
    a = next;
  }
  return a;
}

double discrete_sigma(double alpha, double xmin, double n) {
  const double z = hurwitz_zeta(alpha, xmin), z1 = hurwitz_zeta_ds(alpha, xmin), z2 = hurwitz_zeta_ds2(alpha, xmin);
  return 1.0 / std::sqrt(n * (z2 / z - (z1 / z) * (z1 / z)));
}

/// plfit.m discrete KS; stops early (returning a value ≥ stop) once D ≥ stop.
double discrete_ks(const Tail& t, double alpha, double stop) {
  const double xmin = static_cast<double>(t.values.front());
  const double z0 = hurwitz_zeta(alpha, xmin);
  double cum = 0.0, D = 0.0;
  for (std::size_t j = 0; j < t.values.size(); ++j) {
    const double v = static_cast<double>(t.values[j]);
    const double F_before = 1.0 - hurwitz_zeta(alpha, v) / z0;       // P(X < v) = P(X ≤ v−1)
    const double F_at = 1.0 - hurwitz_zeta(alpha, v + 1.0) / z0;     // P(X ≤ v)
    const double S_before = cum / t.n;
    cum += t.counts[j];
    const double S_at = cum / t.n;
    D = std::max({D, std::abs(F_before - S_before), std::abs(F_at - S_at)});
    if (D >= stop) return D;
  }
  return D;
}

PowerLawFit discrete_fit_tail(const Tail& t, std::size_t n_all, double stop) {
  if (t.values.size() < 2) throw std::invalid_argument("fit_discrete_powerlaw: tail needs ≥ 2 distinct values");
  PowerLawFit f;
  f.discrete = true;
  f.xmin = static_cast<double>(t.values.front());
  f.n = n_all;
  f.n_tail = static_cast<std::size_t>(t.n);
  f.alpha = discrete_alpha(f.xmin, t.n, t.s1);
  f.ks = discrete_ks(t, f.alpha, stop);
  return f;
}

void finish_discrete(PowerLawFit& f, const Tail& t) {
  f.sigma = discrete_sigma(f.alpha, f.xmin, t.n);
  f.log_likelihood = -t.n * std::log(hurwitz_zeta(f.alpha, f.xmin)) - f.alpha * t.s1;
}

std::vector<std::int64_t> sorted_copy(const std::vector<std::int64_t>& x) {
  auto s = x;
  std::sort(s.begin(), s.end());
  return s;
}

}  // namespace

double discrete_powerlaw_loglik(const std::vector<std::int64_t>& x, std::int64_t xmin, double alpha) {
  double n = 0.0, s1 = 0.0;
  for (const auto v : x)
    if (v >= xmin) { n += 1.0; s1 += std::log(static_cast<double>(v)); }
  return -n * std::log(hurwitz_zeta(alpha, static_cast<double>(xmin))) - alpha * s1;
}

PowerLawFit fit_discrete_powerlaw(const std::vector<std::int64_t>& x, std::int64_t xmin) {
  if (xmin < 1) throw std::invalid_argument("fit_discrete_powerlaw: xmin must be ≥ 1");
  const auto s = sorted_copy(x);
  const auto first = static_cast<std::size_t>(std::lower_bound(s.begin(), s.end(), xmin) - s.begin());
  const Tail t = make_tail(s, first);
  PowerLawFit f = discrete_fit_tail(t, x.size(), std::numeric_limits<double>::infinity());
  f.xmin = static_cast<double>(xmin);
  finish_discrete(f, t);
  return f;
}

PowerLawFit fit_discrete_powerlaw_scan(const std::vector<std::int64_t>& x, const XminScanOptions& opt) {
  const auto s = sorted_copy(x);
  const auto lo = std::lower_bound(s.begin(), s.end(), std::int64_t{1});
  PowerLawFit best;
  best.ks = std::numeric_limits<double>::infinity();
  std::size_t best_first = 0;
  std::vector<double> cx, cks, ca;
  for (auto it = lo; it != s.end();) {
    const std::int64_t v = *it;
    const auto next = std::upper_bound(it, s.end(), v);
    if (next == s.end()) break;  // the largest value is not a candidate
    const auto first = static_cast<std::size_t>(it - s.begin());
    if (static_cast<double>(v) > opt.xmin_max) break;
    if (s.size() - first >= opt.min_tail) {
      const Tail t = make_tail(s, first);
      const double stop = opt.keep_curve ? std::numeric_limits<double>::infinity() : best.ks;
      PowerLawFit f = discrete_fit_tail(t, x.size(), stop);
      if (opt.keep_curve) { cx.push_back(f.xmin); cks.push_back(f.ks); ca.push_back(f.alpha); }
      if (f.ks < best.ks) { best = f; best_first = first; }
    }
    it = next;
  }
  if (!std::isfinite(best.ks)) throw std::invalid_argument("fit_discrete_powerlaw_scan: no xmin candidate");
  finish_discrete(best, make_tail(s, best_first));
  best.scan_xmin = std::move(cx);
  best.scan_ks = std::move(cks);
  best.scan_alpha = std::move(ca);
  return best;
}

namespace {

/// Continuous fit on the sorted tail s[first..]; `suffix[i]` = Σ_{j≥i} ln s_j.
PowerLawFit cont_fit_sorted(const std::vector<double>& s, const std::vector<double>& logs,
                            const std::vector<double>& suffix, std::size_t first, bool finite, double stop) {
  PowerLawFit f;
  const double xmin = s[first];
  const double lxm = logs[first];
  const double n = static_cast<double>(s.size() - first);
  const double sl = suffix[first] - n * lxm;  // Σ ln(x/xmin)
  f.xmin = xmin;
  f.n_tail = s.size() - first;
  f.n = s.size();
  f.alpha = 1.0 + n / sl;
  if (finite) f.alpha = f.alpha * (n - 1.0) / n + 1.0 / n;
  f.sigma = (f.alpha - 1.0) / std::sqrt(n);
  f.log_likelihood = n * std::log((f.alpha - 1.0) / xmin) - f.alpha * sl;
  double D = 0.0;
  const double e = 1.0 - f.alpha;
  for (std::size_t i = first; i < s.size(); ++i) {
    const double P = 1.0 - std::exp(e * (logs[i] - lxm));
    D = std::max(D, std::abs(P - static_cast<double>(i - first) / n));
    if (D >= stop) break;
  }
  f.ks = D;
  return f;
}

}  // namespace

PowerLawFit fit_continuous_powerlaw(const std::vector<double>& x, double xmin, bool finite_size) {
  std::vector<double> s;
  for (const double v : x)
    if (v >= xmin) s.push_back(v);
  if (s.size() < 2) throw std::invalid_argument("fit_continuous_powerlaw: tail needs ≥ 2 samples");
  std::sort(s.begin(), s.end());
  std::vector<double> logs(s.size()), suffix(s.size() + 1, 0.0);
  for (std::size_t i = 0; i < s.size(); ++i) logs[i] = std::log(s[i]);
  for (std::size_t i = s.size(); i-- > 0;) suffix[i] = suffix[i + 1] + logs[i];
  // The tail's smallest sample may exceed xmin: fit with the given xmin.
  const double n = static_cast<double>(s.size());
  PowerLawFit f;
  const double sl = suffix[0] - n * std::log(xmin);
  f.xmin = xmin;
  f.n = x.size();
  f.n_tail = s.size();
  f.alpha = 1.0 + n / sl;
  if (finite_size) f.alpha = f.alpha * (n - 1.0) / n + 1.0 / n;
  f.sigma = (f.alpha - 1.0) / std::sqrt(n);
  f.log_likelihood = n * std::log((f.alpha - 1.0) / xmin) - f.alpha * sl;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double P = 1.0 - std::pow(s[i] / xmin, 1.0 - f.alpha);
    f.ks = std::max(f.ks, std::abs(P - static_cast<double>(i) / n));
  }
  return f;
}

PowerLawFit fit_continuous_powerlaw_scan(const std::vector<double>& x, const XminScanOptions& opt) {
  std::vector<double> s;
  for (const double v : x)
    if (v > 0.0) s.push_back(v);
  std::sort(s.begin(), s.end());
  std::vector<double> logs(s.size()), suffix(s.size() + 1, 0.0);
  for (std::size_t i = 0; i < s.size(); ++i) logs[i] = std::log(s[i]);
  for (std::size_t i = s.size(); i-- > 0;) suffix[i] = suffix[i + 1] + logs[i];
  PowerLawFit best;
  best.ks = std::numeric_limits<double>::infinity();
  std::vector<double> cx, cks, ca;
  for (std::size_t i = 0; i < s.size();) {
    std::size_t next = i;
    while (next < s.size() && s[next] == s[i]) ++next;
    if (next == s.size() || s[i] > opt.xmin_max) break;
    if (s.size() - i >= opt.min_tail) {
      const double stop = opt.keep_curve ? std::numeric_limits<double>::infinity() : best.ks;
      PowerLawFit f = cont_fit_sorted(s, logs, suffix, i, false, stop);
      if (opt.keep_curve) { cx.push_back(f.xmin); cks.push_back(f.ks); ca.push_back(f.alpha); }
      if (f.ks < best.ks) best = f;
    }
    i = next;
  }
  if (!std::isfinite(best.ks)) throw std::invalid_argument("fit_continuous_powerlaw_scan: no xmin candidate");
  best.n = x.size();
  best.scan_xmin = std::move(cx);
  best.scan_ks = std::move(cks);
  best.scan_alpha = std::move(ca);
  return best;
}

PowerLawFit fit_truncated_continuous_powerlaw(const std::vector<double>& x, double xmin, double xmax) {
  if (!(xmax > xmin) || !(xmin > 0.0)) throw std::invalid_argument("fit_truncated_continuous_powerlaw: need 0 < xmin < xmax");
  double n = 0.0, s1 = 0.0;
  for (const double v : x)
    if (v >= xmin && v <= xmax) { n += 1.0; s1 += std::log(v); }
  if (n < 2.0) throw std::invalid_argument("fit_truncated_continuous_powerlaw: < 2 samples in range");
  const double lr = std::log(xmax / xmin);
  auto nll = [&](double a) {
    const double u = 1.0 - a;
    // ln Z = (1−α) ln xmin + ln[(e^{(1−α) lr} − 1)/(1−α)]
    const double lz = std::abs(u) < 1e-12 ? std::log(lr) : u * std::log(xmin) + std::log(std::expm1(u * lr) / u);
    return n * lz + a * s1;
  };
  const MinResult r = brent_minimize(nll, -10.0, 20.0, 1e-12);
  PowerLawFit f;
  f.alpha = r.x[0];
  f.xmin = xmin;
  f.n = x.size();
  f.n_tail = static_cast<std::size_t>(n);
  f.log_likelihood = -r.f;
  const double h = 1e-4;
  const double curv = (nll(f.alpha + h) - 2.0 * r.f + nll(f.alpha - h)) / (h * h);
  f.sigma = 1.0 / std::sqrt(curv);
  return f;
}

PowerLawFit fit_bounded_powerlaw(const std::vector<std::int64_t>& x, std::int64_t kmin, std::int64_t kmax) {
  if (kmin < 1 || kmax <= kmin) throw std::invalid_argument("fit_bounded_powerlaw: need 1 ≤ kmin < kmax");
  double n = 0.0, s1 = 0.0;
  for (const auto v : x)
    if (v >= kmin && v <= kmax) { n += 1.0; s1 += std::log(static_cast<double>(v)); }
  if (n < 1.0) throw std::invalid_argument("fit_bounded_powerlaw: no samples in range");
  const double target = s1 / n;
  // ⟨ln k⟩_α and Var_α[ln k] (shifted by the largest term for stability).
  auto moments = [&](double a, double& mean, double& var, double& lnH) {
    const double ref = -a * (a >= 0 ? std::log(static_cast<double>(kmin)) : std::log(static_cast<double>(kmax)));
    double z = 0.0, m1 = 0.0, m2 = 0.0;
    for (std::int64_t k = kmin; k <= kmax; ++k) {
      const double l = std::log(static_cast<double>(k));
      const double w = std::exp(-a * l - ref);
      z += w;
      m1 += w * l;
      m2 += w * l * l;
    }
    mean = m1 / z;
    var = m2 / z - mean * mean;
    lnH = std::log(z) + ref;
  };
  double lo = -20.0, hi = 50.0, mean = 0.0, var = 0.0, lnH = 0.0;
  for (int it = 0; it < 200 && hi - lo > 1e-13; ++it) {
    const double mid = 0.5 * (lo + hi);
    moments(mid, mean, var, lnH);
    if (mean > target) lo = mid; else hi = mid;
  }
  PowerLawFit f;
  f.discrete = true;
  f.alpha = 0.5 * (lo + hi);
  moments(f.alpha, mean, var, lnH);
  f.xmin = static_cast<double>(kmin);
  f.n = x.size();
  f.n_tail = static_cast<std::size_t>(n);
  f.sigma = 1.0 / std::sqrt(n * var);
  f.log_likelihood = -n * lnH - f.alpha * s1;
  return f;
}

}  // namespace crackle::analysis
