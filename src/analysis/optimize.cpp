#include "analysis/optimize.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace crackle::analysis {
namespace {

double safe(const Objective& f, const std::vector<double>& x, int& n) {
  ++n;
  const double v = f(x);
  return std::isfinite(v) ? v : std::numeric_limits<double>::infinity();
}

MinResult nm_once(const Objective& f, const std::vector<double>& x0, const std::vector<double>& step,
                  const NelderMeadOptions& opt, int& evals) {
  const std::size_t n = x0.size();
  std::vector<std::vector<double>> p(n + 1, x0);
  std::vector<double> fv(n + 1);
  for (std::size_t i = 0; i < n; ++i) p[i + 1][i] += step[i];
  for (std::size_t i = 0; i <= n; ++i) fv[i] = safe(f, p[i], evals);
  std::vector<std::size_t> idx(n + 1);
  std::vector<double> c(n), xr(n), xe(n), xc(n);
  bool conv = false;
  while (evals < opt.max_evals) {
    std::iota(idx.begin(), idx.end(), std::size_t{0});
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return fv[a] < fv[b]; });
    const std::size_t best = idx.front(), worst = idx.back(), second = idx[n - 1];
    // Convergence: f spread and simplex size.
    double size = 0.0;
    for (std::size_t i = 0; i <= n; ++i)
      for (std::size_t k = 0; k < n; ++k)
        size = std::max(size, std::abs(p[i][k] - p[best][k]) / (std::abs(p[best][k]) + opt.xtol));
    const double spread = std::abs(fv[worst] - fv[best]);
    if (std::isfinite(fv[worst]) && spread <= opt.ftol * (std::abs(fv[best]) + opt.ftol) && size <= opt.xtol) {
      conv = true;
      break;
    }
    std::fill(c.begin(), c.end(), 0.0);
    for (std::size_t i = 0; i <= n; ++i)
      if (i != worst)
        for (std::size_t k = 0; k < n; ++k) c[k] += p[i][k] / static_cast<double>(n);
    for (std::size_t k = 0; k < n; ++k) xr[k] = c[k] + (c[k] - p[worst][k]);
    const double fr = safe(f, xr, evals);
    if (fr < fv[best]) {
      for (std::size_t k = 0; k < n; ++k) xe[k] = c[k] + 2.0 * (c[k] - p[worst][k]);
      const double fe = safe(f, xe, evals);
      if (fe < fr) { p[worst] = xe; fv[worst] = fe; }
      else { p[worst] = xr; fv[worst] = fr; }
      continue;
    }
    if (fr < fv[second]) { p[worst] = xr; fv[worst] = fr; continue; }
    const bool outside = fr < fv[worst];
    for (std::size_t k = 0; k < n; ++k)
      xc[k] = outside ? c[k] + 0.5 * (xr[k] - c[k]) : c[k] + 0.5 * (p[worst][k] - c[k]);
    const double fc = safe(f, xc, evals);
    if (fc < (outside ? fr : fv[worst])) { p[worst] = xc; fv[worst] = fc; continue; }
    for (std::size_t i = 0; i <= n; ++i) {
      if (i == best) continue;
      for (std::size_t k = 0; k < n; ++k) p[i][k] = p[best][k] + 0.5 * (p[i][k] - p[best][k]);
      fv[i] = safe(f, p[i], evals);
    }
  }
  const auto b = static_cast<std::size_t>(std::min_element(fv.begin(), fv.end()) - fv.begin());
  return {p[b], fv[b], evals, conv};
}

}  // namespace

MinResult nelder_mead(const Objective& f, std::vector<double> x0, const std::vector<double>& step,
                      const NelderMeadOptions& opt) {
  int evals = 0;
  MinResult r = nm_once(f, x0, step, opt, evals);
  for (int k = 0; k < opt.restarts && evals < opt.max_evals; ++k) {
    // Restart with a fresh simplex, edges scaled to the distance moved (at least 10% of step).
    std::vector<double> st(step.size());
    for (std::size_t i = 0; i < st.size(); ++i) st[i] = std::max(0.1 * step[i], std::abs(r.x[i] - x0[i]) * 0.1);
    x0 = r.x;
    MinResult r2 = nm_once(f, x0, st, opt, evals);
    const bool same = std::abs(r2.f - r.f) <= opt.ftol * (std::abs(r.f) + opt.ftol);
    if (r2.f <= r.f) r = r2;
    if (same && r.converged) break;
  }
  r.evaluations = evals;
  return r;
}

MinResult multistart(const Objective& f, const std::vector<std::vector<double>>& starts,
                     const std::vector<double>& step, const NelderMeadOptions& opt) {
  MinResult best;
  best.f = std::numeric_limits<double>::infinity();
  int total = 0;
  for (const auto& s : starts) {
    MinResult r = nelder_mead(f, s, step, opt);
    total += r.evaluations;
    if (r.f < best.f || best.x.empty()) best = r;
  }
  best.evaluations = total;
  return best;
}

MinResult brent_minimize(const std::function<double(double)>& f, double a, double b, double tol) {
  constexpr double cgold = 0.3819660112501051;
  double x = a + cgold * (b - a), w = x, v = x;
  double fx = f(x), fw = fx, fv = fx;
  double d = 0.0, e = 0.0;
  int evals = 1;
  bool conv = false;
  for (int it = 0; it < 500; ++it) {
    const double xm = 0.5 * (a + b);
    const double tol1 = tol + 1e-12 * std::abs(x), tol2 = 2.0 * tol1;
    if (std::abs(x - xm) <= tol2 - 0.5 * (b - a)) { conv = true; break; }
    bool golden = true;
    if (std::abs(e) > tol1) {
      double r = (x - w) * (fx - fv), q = (x - v) * (fx - fw), p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      q = std::abs(q);
      if (std::abs(p) < std::abs(0.5 * q * e) && p > q * (a - x) && p < q * (b - x)) {
        e = d;
        d = p / q;
        const double u = x + d;
        if (u - a < tol2 || b - u < tol2) d = xm >= x ? tol1 : -tol1;
        golden = false;
      }
    }
    if (golden) {
      e = (x >= xm ? a : b) - x;
      d = cgold * e;
    }
    const double u = std::abs(d) >= tol1 ? x + d : x + (d > 0 ? tol1 : -tol1);
    double fu = f(u);
    ++evals;
    if (!std::isfinite(fu)) fu = std::numeric_limits<double>::infinity();
    if (fu <= fx) {
      (u >= x ? a : b) = x;
      v = w; fv = fw; w = x; fw = fx; x = u; fx = fu;
    } else {
      (u < x ? a : b) = u;
      if (fu <= fw || w == x) { v = w; fv = fw; w = u; fw = fu; }
      else if (fu <= fv || v == x || v == w) { v = u; fv = fu; }
    }
  }
  return {{x}, fx, evals, conv};
}

std::vector<std::vector<double>> numerical_hessian(const Objective& f, const std::vector<double>& x, double eps) {
  const std::size_t n = x.size();
  std::vector<std::vector<double>> H(n, std::vector<double>(n));
  std::vector<double> h(n);
  for (std::size_t i = 0; i < n; ++i) h[i] = eps * std::max(std::abs(x[i]), 1.0);
  const double f0 = f(x);
  auto at = [&](std::size_t i, double di, std::size_t j, double dj) {
    auto y = x;
    y[i] += di;
    y[j] += dj;
    return f(y);
  };
  for (std::size_t i = 0; i < n; ++i) {
    H[i][i] = (at(i, h[i], i, 0.0) - 2.0 * f0 + at(i, -h[i], i, 0.0)) / (h[i] * h[i]);
    for (std::size_t j = 0; j < i; ++j) {
      const double v = (at(i, h[i], j, h[j]) - at(i, h[i], j, -h[j]) - at(i, -h[i], j, h[j]) + at(i, -h[i], j, -h[j])) /
                       (4.0 * h[i] * h[j]);
      H[i][j] = H[j][i] = v;
    }
  }
  return H;
}

std::vector<std::vector<double>> invert(const std::vector<std::vector<double>>& a) {
  const auto n = static_cast<Eigen::Index>(a.size());
  Eigen::MatrixXd m(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) m(i, j) = a[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  Eigen::FullPivLU<Eigen::MatrixXd> lu(m);
  if (!lu.isInvertible()) return {};
  const Eigen::MatrixXd inv = lu.inverse();
  std::vector<std::vector<double>> out(a.size(), std::vector<double>(a.size()));
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) out[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = inv(i, j);
  return out;
}

}  // namespace crackle::analysis
