#include "analysis/collapse.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "analysis/optimize.hpp"

namespace crackle::analysis {

Quality houdayer_hartmann(const std::vector<ScaledCurve>& curves, const QualityOptions& opt) {
  double sum = 0.0;
  std::size_t terms = 0;
  for (std::size_t i = 0; i < curves.size(); ++i) {
    const auto& ci = curves[i];
    for (std::size_t j = 0; j < ci.x.size(); ++j) {
      const double x = ci.x[j];
      if (x < opt.x_lo || x > opt.x_hi) continue;
      double K = 0, Kx = 0, Ky = 0, Kxx = 0, Kxy = 0;
      int used = 0;
      for (std::size_t k = 0; k < curves.size(); ++k) {
        if (k == i) continue;
        const auto& ck = curves[k];
        if (ck.x.size() < 2) continue;
        // first index with x_k > x; the bracket is (idx−1, idx).
        const auto it = std::upper_bound(ck.x.begin(), ck.x.end(), x);
        if (it == ck.x.begin() || it == ck.x.end()) continue;
        const auto idx = static_cast<std::size_t>(it - ck.x.begin());
        for (const std::size_t q : {idx - 1, idx}) {
          const double w = 1.0 / (ck.dy[q] * ck.dy[q]);
          K += w;
          Kx += w * ck.x[q];
          Ky += w * ck.y[q];
          Kxx += w * ck.x[q] * ck.x[q];
          Kxy += w * ck.x[q] * ck.y[q];
        }
        ++used;
      }
      if (used == 0) continue;
      const double D = K * Kxx - Kx * Kx;
      if (!(D > 0.0)) continue;
      const double A = (Ky * Kxx - Kx * Kxy) / D;
      const double B = (K * Kxy - Kx * Ky) / D;
      const double Y = A + B * x;
      const double dY2 = (Kxx - 2.0 * x * Kx + x * x * K) / D;
      const double r = ci.y[j] - Y;
      sum += r * r / (ci.dy[j] * ci.dy[j] + dY2);
      ++terms;
    }
  }
  Quality q;
  q.terms = terms;
  if (terms) q.S = sum / static_cast<double>(terms);
  return q;
}

std::vector<ScaledCurve> scale_curves(const std::vector<CollapseInput>& in, double alpha, double beta,
                                      const CollapseOptions& opt) {
  std::vector<ScaledCurve> out;
  for (const auto& c : in) {
    ScaledCurve s;
    const double ls = std::log(c.scale);
    for (std::size_t k = 0; k < c.hist.size(); ++k) {
      if (c.hist.counts[k] < std::max(1L, opt.min_count) || !(c.hist.density[k] > 0.0)) continue;
      const double x = c.hist.center[k];
      if (opt.x_lo > 0.0 && x < opt.x_lo) continue;
      if (opt.x_hi > 0.0 && x > opt.x_hi) continue;
      s.x.push_back(std::log(x) - alpha * ls);
      s.y.push_back(std::log(c.hist.density[k]) - beta * ls);
      s.dy.push_back(1.0 / std::sqrt(static_cast<double>(c.hist.counts[k])));
    }
    out.push_back(std::move(s));
  }
  return out;
}

CollapseResult fit_collapse(const std::vector<CollapseInput>& in, const CollapseOptions& opt) {
  if (in.size() < 2) throw std::invalid_argument("fit_collapse: need ≥ 2 curves");
  const auto S = [&](double a, double b) { return houdayer_hartmann(scale_curves(in, a, b, opt), opt.window); };
  const Objective f = [&](const std::vector<double>& p) {
    const Quality q = S(p[0], p[1]);
    return q.terms >= 3 ? q.S : std::numeric_limits<double>::infinity();
  };
  auto starts = opt.starts;
  if (starts.empty())
    for (const double a : {0.8, 1.2, 1.6, 2.0})
      for (const double b : {-3.0, -1.5, -0.5}) starts.push_back({a, b});
  NelderMeadOptions nm;
  nm.ftol = 1e-10;
  nm.xtol = 1e-8;
  nm.max_evals = 4000;
  const MinResult r = multistart(f, starts, {0.1, 0.2}, nm);
  CollapseResult res;
  res.alpha = r.x[0];
  res.beta = r.x[1];
  const Quality q = S(res.alpha, res.beta);
  res.S = q.S;
  res.terms = q.terms;
  // S_min + 1 rule, one exponent at a time (bisection for the crossing within ±2).
  auto crossing = [&](int which, double dir) {
    const double target = res.S + 1.0;
    auto at = [&](double d) {
      std::vector<double> p{res.alpha, res.beta};
      p[static_cast<std::size_t>(which)] += dir * d;
      return f(p);
    };
    double lo = 0.0, hi = 2.0;
    if (at(hi) < target) return hi;
    for (int it = 0; it < 50; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (at(mid) < target) lo = mid; else hi = mid;
    }
    return 0.5 * (lo + hi);
  };
  res.alpha_lo = res.alpha - crossing(0, -1.0);
  res.alpha_hi = res.alpha + crossing(0, 1.0);
  res.beta_lo = res.beta - crossing(1, -1.0);
  res.beta_hi = res.beta + crossing(1, 1.0);
  return res;
}

std::vector<double> collapse_constraint(double tau) {
  if (tau >= 2.0) throw std::invalid_argument("collapse_constraint: τ must be < 2");
  if (tau <= 1.0) return {1.0, -1.0};
  return {1.0 / (2.0 - tau), -tau / (2.0 - tau)};
}

}  // namespace crackle::analysis
