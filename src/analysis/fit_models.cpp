#include "analysis/fit_models.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "analysis/optimize.hpp"
#include "analysis/special.hpp"

namespace crackle::analysis {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Standard errors of the internal parameters from the Hessian of the NLL at its minimum.
std::vector<double> internal_se(const Objective& nll, const std::vector<double>& x) {
  const auto H = numerical_hessian(nll, x, 1e-4);
  const auto C = invert(H);
  std::vector<double> se(x.size(), std::numeric_limits<double>::quiet_NaN());
  if (C.empty()) return se;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (C[i][i] > 0.0) se[i] = std::sqrt(C[i][i]);
  return se;
}

/// Counts c_k on {kmin..kmax} and Σ c_k ln k.
struct IntCounts {
  std::int64_t kmin = 1;
  std::vector<double> c;
  double n = 0.0, s1 = 0.0;
};
IntCounts count_int(const std::vector<std::int64_t>& x, std::int64_t kmin, std::int64_t kmax) {
  IntCounts ic;
  ic.kmin = kmin;
  ic.c.assign(static_cast<std::size_t>(kmax - kmin + 1), 0.0);
  for (const auto v : x)
    if (v >= kmin && v <= kmax) {
      ic.c[static_cast<std::size_t>(v - kmin)] += 1.0;
      ic.n += 1.0;
      ic.s1 += std::log(static_cast<double>(v));
    }
  return ic;
}

double mean_of(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

}  // namespace

double log_norm_cutoff_int(double tau, double b, double delta, std::int64_t kmin, std::int64_t kmax) {
  // Sum with a running reference (the first term) to keep magnitudes near 1.
  double z = 0.0;
  const double ref = -tau * std::log(static_cast<double>(kmin)) - std::pow(static_cast<double>(kmin) / b, delta);
  for (std::int64_t k = kmin; kmax == 0 || k <= kmax; ++k) {
    const double kd = static_cast<double>(k);
    const double u = std::pow(kd / b, delta);
    if (kmax == 0 && u > 60.0) break;
    z += std::exp(-tau * std::log(kd) - u - ref);
    if (kmax == 0 && k > 100000000) break;
  }
  return std::log(z) + ref;
}

double log_norm_cutoff_cont(double tau, double b, double delta, double xmin) {
  if (!(xmin > 0.0)) throw std::invalid_argument("log_norm_cutoff_cont: xmin must be > 0");
  return (1.0 - tau) * std::log(b) - std::log(delta) + log_upper_gamma((1.0 - tau) / delta, std::pow(xmin / b, delta));
}

double cutoff_loglik_int(const std::vector<std::int64_t>& x, double tau, double b, double delta, std::int64_t kmin,
                         std::int64_t kmax) {
  double n = 0.0, s = 0.0;
  for (const auto v : x) {
    if (v < kmin || (kmax != 0 && v > kmax)) continue;
    const double vd = static_cast<double>(v);
    n += 1.0;
    s += tau * std::log(vd) + std::pow(vd / b, delta);
  }
  return -n * log_norm_cutoff_int(tau, b, delta, kmin, kmax) - s;
}

double cutoff_loglik_cont(const std::vector<double>& x, double tau, double b, double delta, double xmin) {
  double n = 0.0, s = 0.0;
  for (const double v : x) {
    if (v < xmin) continue;
    n += 1.0;
    s += tau * std::log(v) + std::pow(v / b, delta);
  }
  return -n * log_norm_cutoff_cont(tau, b, delta, xmin) - s;
}

namespace {

/// Shared driver: NLL over (τ, ln b[, ln δ]); returns the fit with errors mapped back.
CutoffFit cutoff_driver(const std::function<double(double, double, double)>& nll3, double n, double bscale,
                        std::optional<double> fixed_delta) {
  const bool fd = fixed_delta.has_value();
  const Objective f = [&](const std::vector<double>& p) {
    const double b = std::exp(p[1]);
    const double d = fd ? *fixed_delta : std::exp(p[2]);
    if (!(d > 1e-3 && d < 50.0) || !(p[0] > -20.0 && p[0] < 20.0)) return kInf;
    return nll3(p[0], b, d);
  };
  std::vector<std::vector<double>> starts;
  for (const double t : {0.5, 1.5, 2.5})
    for (const double bs : {0.3, 1.0, 3.0})
      for (const double d : {0.7, 1.5}) {
        std::vector<double> s{t, std::log(bscale * bs)};
        if (!fd) s.push_back(std::log(d));
        if (fd && d != 0.7) continue;
        starts.push_back(s);
      }
  const std::vector<double> step = fd ? std::vector<double>{0.3, 0.5} : std::vector<double>{0.3, 0.5, 0.3};
  const MinResult r = multistart(f, starts, step);
  CutoffFit out;
  out.tau = r.x[0];
  out.b = std::exp(r.x[1]);
  out.delta = fd ? *fixed_delta : std::exp(r.x[2]);
  out.log_likelihood = -r.f;
  out.n = static_cast<std::size_t>(n);
  out.converged = r.converged;
  const auto se = internal_se(f, r.x);
  out.se_tau = se[0];
  out.se_b = out.b * se[1];
  out.se_delta = fd ? 0.0 : out.delta * se[2];
  return out;
}

}  // namespace

CutoffFit fit_cutoff_int(const std::vector<std::int64_t>& x, std::int64_t kmin, std::int64_t kmax,
                         std::optional<double> fixed_delta) {
  if (kmin < 1 || kmax <= kmin) throw std::invalid_argument("fit_cutoff_int: need 1 ≤ kmin < kmax");
  const IntCounts ic = count_int(x, kmin, kmax);
  if (ic.n < 3.0) throw std::invalid_argument("fit_cutoff_int: < 3 samples in range");
  double mean = 0.0;
  for (std::size_t i = 0; i < ic.c.size(); ++i) mean += ic.c[i] * static_cast<double>(kmin + static_cast<std::int64_t>(i));
  mean /= ic.n;
  auto nll3 = [&](double tau, double b, double d) {
    double s = 0.0;
    for (std::size_t i = 0; i < ic.c.size(); ++i)
      if (ic.c[i] > 0.0) s += ic.c[i] * std::pow(static_cast<double>(kmin + static_cast<std::int64_t>(i)) / b, d);
    return ic.n * log_norm_cutoff_int(tau, b, d, kmin, kmax) + tau * ic.s1 + s;
  };
  CutoffFit out = cutoff_driver(nll3, ic.n, mean, fixed_delta);
  out.a = std::exp(-log_norm_cutoff_int(out.tau, out.b, out.delta, kmin, kmax));
  return out;
}

CutoffFit fit_cutoff_cont(const std::vector<double>& x, double xmin, std::optional<double> fixed_delta) {
  std::vector<double> t;
  for (const double v : x)
    if (v >= xmin) t.push_back(v);
  if (t.size() < 3) throw std::invalid_argument("fit_cutoff_cont: < 3 samples ≥ xmin");
  double s1 = 0.0;
  for (const double v : t) s1 += std::log(v);
  const double n = static_cast<double>(t.size());
  auto nll3 = [&](double tau, double b, double d) {
    double s = 0.0;
    for (const double v : t) s += std::pow(v / b, d);
    const double lz = log_norm_cutoff_cont(tau, b, d, xmin);
    return n * lz + tau * s1 + s;
  };
  CutoffFit out = cutoff_driver(nll3, n, mean_of(t), fixed_delta);
  out.a = std::exp(-log_norm_cutoff_cont(out.tau, out.b, out.delta, xmin));
  return out;
}

MixtureFit fit_ctj_mixture(const std::vector<std::int64_t>& l, std::int64_t kmax, std::int64_t kmin) {
  if (kmin < 1 || kmax <= kmin) throw std::invalid_argument("fit_ctj_mixture: need 1 ≤ kmin < kmax");
  const IntCounts ic = count_int(l, kmin, kmax);
  if (ic.n < 4.0) throw std::invalid_argument("fit_ctj_mixture: < 4 samples in range");
  const std::size_t K = ic.c.size();
  std::vector<double> lnk(K);
  for (std::size_t i = 0; i < K; ++i) lnk[i] = std::log(static_cast<double>(kmin + static_cast<std::int64_t>(i)));
  auto parts = [&](double g, double b, double& H, double& E) {
    H = 0.0;
    E = 0.0;
    for (std::size_t i = 0; i < K; ++i) {
      H += std::exp(-g * lnk[i]);
      E += std::exp(-static_cast<double>(kmin + static_cast<std::int64_t>(i) - kmin) / b);
    }
  };
  // The exponential part is written e^{−(l−kmin)/b}/E' with E' its own sum: identical pmf, no underflow.
  const Objective f = [&](const std::vector<double>& p) {
    const double g = p[0], b = std::exp(p[1]), w = 1.0 / (1.0 + std::exp(-p[2]));
    if (!(g > -10.0 && g < 30.0) || !(b > 1e-3 && b < 1e7)) return kInf;
    double H, E;
    parts(g, b, H, E);
    double nll = 0.0;
    for (std::size_t i = 0; i < K; ++i) {
      if (ic.c[i] == 0.0) continue;
      const double pk = w * std::exp(-g * lnk[i]) / H +
                        (1.0 - w) * std::exp(-static_cast<double>(i) / b) / E;
      nll -= ic.c[i] * std::log(pk);
    }
    return nll;
  };
  std::vector<std::vector<double>> starts;
  const double span = static_cast<double>(kmax - kmin);
  for (const double g : {1.5, 2.5, 4.0})
    for (const double b : {0.05, 0.3})
      for (const double w : {0.5, 0.9}) starts.push_back({g, std::log(b * span), std::log(w / (1.0 - w))});
  const MinResult r = multistart(f, starts, {0.3, 0.5, 0.5});
  MixtureFit out;
  out.gamma = r.x[0];
  out.b = std::exp(r.x[1]);
  out.w = 1.0 / (1.0 + std::exp(-r.x[2]));
  double H, E;
  parts(out.gamma, out.b, H, E);
  out.a = out.w / H;
  // paper's c multiplies e^{−l/b}: c e^{−l/b} = (1−w) e^{−(l−kmin)/b}/E' ⇒ c = (1−w) e^{kmin/b}/E'.
  out.c = (1.0 - out.w) * std::exp(static_cast<double>(kmin) / out.b) / E;
  out.log_likelihood = -r.f;
  out.n = static_cast<std::size_t>(ic.n);
  out.converged = r.converged;
  const auto se = internal_se(f, r.x);
  out.se_gamma = se[0];
  out.se_b = out.b * se[1];
  out.se_w = out.w * (1.0 - out.w) * se[2];
  return out;
}

GammaFit fit_gamma(const std::vector<double>& x) {
  if (x.size() < 2) throw std::invalid_argument("fit_gamma: need ≥ 2 samples");
  double sx = 0.0, sl = 0.0;
  for (const double v : x) {
    if (!(v > 0.0)) throw std::invalid_argument("fit_gamma: samples must be > 0");
    sx += v;
    sl += std::log(v);
  }
  const double n = static_cast<double>(x.size());
  const double mean = sx / n;
  const double s = std::log(mean) - sl / n;
  double k = (3.0 - s + std::sqrt((s - 3.0) * (s - 3.0) + 24.0 * s)) / (12.0 * s);
  for (int it = 0; it < 100; ++it) {
    const double g = std::log(k) - digamma(k) - s;
    const double dg = 1.0 / k - trigamma(k);
    const double next = k - g / dg;
    const double kn = next > 0.0 ? next : 0.5 * k;
    if (std::abs(kn - k) < 1e-14 * k) { k = kn; break; }
    k = kn;
  }
  GammaFit f;
  f.k = k;
  f.theta = mean / k;
  f.n = x.size();
  f.log_likelihood = (k - 1.0) * sl - sx / f.theta - n * (k * std::log(f.theta) + std::lgamma(k));
  // Fisher information per sample: [[ψ1(k), 1/θ], [1/θ, k/θ²]].
  const double a = trigamma(k), b = 1.0 / f.theta, c = k / (f.theta * f.theta);
  const double det = a * c - b * b;
  f.se_k = std::sqrt(c / det / n);
  f.se_theta = std::sqrt(a / det / n);
  return f;
}

GammaFit fit_gamma_truncated(const std::vector<double>& x, double xmin) {
  std::vector<double> t;
  for (const double v : x)
    if (v >= xmin && v > 0.0) t.push_back(v);
  if (t.size() < 3) throw std::invalid_argument("fit_gamma_truncated: < 3 samples ≥ xmin");
  double sx = 0.0, sl = 0.0;
  for (const double v : t) { sx += v; sl += std::log(v); }
  const double n = static_cast<double>(t.size());
  const Objective f = [&](const std::vector<double>& p) {
    const double k = std::exp(p[0]), th = std::exp(p[1]);
    const double lq = xmin > 0.0 ? log_upper_gamma(k, xmin / th) : std::lgamma(k);  // ln Γ(k) + ln Q
    return -((k - 1.0) * sl - sx / th) + n * (k * std::log(th) + lq);
  };
  const GammaFit g0 = fit_gamma(t);
  std::vector<std::vector<double>> starts{{std::log(g0.k), std::log(g0.theta)},
                                          {std::log(0.5 * g0.k), std::log(2.0 * g0.theta)},
                                          {std::log(0.3), std::log(mean_of(t))}};
  const MinResult r = multistart(f, starts, {0.3, 0.3});
  GammaFit out;
  out.k = std::exp(r.x[0]);
  out.theta = std::exp(r.x[1]);
  out.n = t.size();
  out.log_likelihood = -r.f;
  const auto se = internal_se(f, r.x);
  out.se_k = out.k * se[0];
  out.se_theta = out.theta * se[1];
  return out;
}

ProfileFit fit_damage_profile(const std::vector<double>& r, const std::vector<long>& broken,
                              const std::vector<long>& runs) {
  if (r.size() != broken.size() || r.size() != runs.size()) throw std::invalid_argument("fit_damage_profile: sizes differ");
  std::vector<double> rr, kk, mm;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (runs[i] > 0 && r[i] > 0.0) {
      rr.push_back(r[i]);
      kk.push_back(static_cast<double>(broken[i]));
      mm.push_back(static_cast<double>(runs[i]));
    }
  if (rr.size() < 3) throw std::invalid_argument("fit_damage_profile: < 3 usable points");
  const Objective f = [&](const std::vector<double>& p) {
    const double lA = p[0], rho = p[1], r0 = std::exp(p[2]);
    double nll = 0.0;
    for (std::size_t i = 0; i < rr.size(); ++i) {
      double d = std::exp(lA - rho * std::log(rr[i]) - rr[i] / r0);
      d = std::clamp(d, 1e-300, 1.0 - 1e-12);
      nll -= kk[i] * std::log(d) + (mm[i] - kk[i]) * std::log1p(-d);
    }
    return nll;
  };
  const double d1 = std::clamp((kk[0] + 0.5) / (mm[0] + 1.0), 1e-6, 0.99);
  const double rmax = *std::max_element(rr.begin(), rr.end());
  std::vector<std::vector<double>> starts;
  for (const double rho : {0.3, 1.0, 2.0})
    for (const double r0 : {0.05, 0.3, 1.0})
      starts.push_back({std::log(d1) + rho * std::log(rr[0]), rho, std::log(r0 * rmax)});
  const MinResult m = multistart(f, starts, {0.3, 0.3, 0.5});
  ProfileFit out;
  out.A = std::exp(m.x[0]);
  out.rho = m.x[1];
  out.r0 = std::exp(m.x[2]);
  out.log_likelihood = -m.f;
  out.converged = m.converged;
  const auto se = internal_se(f, m.x);
  out.se_A = out.A * se[0];
  out.se_rho = se[1];
  out.se_r0 = out.r0 * se[2];
  return out;
}

PowerOffsetFit fit_damage_vs_m(const std::vector<double>& m, const std::vector<double>& D,
                               const std::vector<double>& sigma) {
  const std::size_t n = m.size();
  if (n < 4 || D.size() != n || sigma.size() != n) throw std::invalid_argument("fit_damage_vs_m: need ≥ 4 points, equal sizes");
  // For fixed μ: weighted linear LS of D on [1, m^{−μ}].
  auto solve = [&](double mu, double& A, double& B) {
    double s = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double w = 1.0 / (sigma[i] * sigma[i]), x = std::pow(m[i], -mu), y = D[i];
      s += w; sx += w * x; sy += w * y; sxx += w * x * x; sxy += w * x * y; syy += w * y * y;
    }
    const double det = s * sxx - sx * sx;
    A = (s * sxy - sx * sy) / det;
    B = (sy * sxx - sx * sxy) / det;
    double chi2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double r = (D[i] - B - A * std::pow(m[i], -mu)) / sigma[i];
      chi2 += r * r;
    }
    return chi2;
  };
  double A = 0.0, B = 0.0;
  // Coarse scan, then Brent around the best grid point (χ²(μ) may have several minima).
  double best_mu = 0.01, best = kInf;
  for (double mu = 0.01; mu <= 10.0; mu *= 1.1) {
    const double c = solve(mu, A, B);
    if (c < best) { best = c; best_mu = mu; }
  }
  const MinResult r = brent_minimize([&](double mu) { return solve(mu, A, B); }, best_mu / 1.1, best_mu * 1.1, 1e-12);
  PowerOffsetFit out;
  out.mu = r.x[0];
  out.chi2 = solve(out.mu, A, B);
  out.A = A;
  out.B = B;
  out.dof = static_cast<int>(n) - 3;
  // Gauss–Newton covariance (JᵀWJ)^{−1}, J columns ∂/∂(B, A, μ).
  std::vector<std::vector<double>> JtJ(3, std::vector<double>(3, 0.0));
  for (std::size_t i = 0; i < n; ++i) {
    const double w = 1.0 / (sigma[i] * sigma[i]), x = std::pow(m[i], -out.mu);
    const double J[3] = {1.0, x, -A * std::log(m[i]) * x};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) JtJ[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)] += w * J[a] * J[b];
  }
  const auto C = invert(JtJ);
  if (!C.empty()) {
    out.se_B = std::sqrt(C[0][0]);
    out.se_A = std::sqrt(C[1][1]);
    out.se_mu = std::sqrt(C[2][2]);
  }
  return out;
}

namespace {

CutoffFit lsq_driver(const std::vector<double>& lnp, const std::vector<double>& w,
                     const std::function<void(double, double, double, std::vector<double>&)>& lnmodel, double bscale,
                     std::optional<double> fixed_delta) {
  std::vector<double> lm(lnp.size());
  double a_best = 0.0;
  auto chi2 = [&](double tau, double b, double d) {
    lnmodel(tau, b, d, lm);
    double sw = 0.0, sr = 0.0;
    for (std::size_t i = 0; i < lnp.size(); ++i) { sw += w[i]; sr += w[i] * (lnp[i] - lm[i]); }
    const double la = sr / sw;  // profiled ln a
    double c = 0.0;
    for (std::size_t i = 0; i < lnp.size(); ++i) {
      const double r = lnp[i] - la - lm[i];
      c += w[i] * r * r;
    }
    a_best = la;
    return std::isfinite(c) ? c : kInf;
  };
  CutoffFit out = cutoff_driver(chi2, static_cast<double>(lnp.size()), bscale, fixed_delta);
  chi2(out.tau, out.b, out.delta);
  out.a = std::exp(a_best);
  // out.log_likelihood holds −χ² here (see the header).
  // The Hessian of χ² is twice the information of a Gaussian log-likelihood: rescale the errors.
  out.se_tau *= std::sqrt(2.0);
  out.se_b *= std::sqrt(2.0);
  out.se_delta *= std::sqrt(2.0);
  return out;
}

}  // namespace

CutoffFit fit_cutoff_logbins(const Histogram& h, std::optional<double> fixed_delta) {
  std::vector<double> lnp, w;
  std::vector<std::size_t> bins;
  for (std::size_t k = 0; k < h.size(); ++k)
    if (h.counts[k] > 0) {
      lnp.push_back(std::log(h.density[k]));
      w.push_back(static_cast<double>(h.counts[k]));
      bins.push_back(k);
    }
  if (lnp.size() < 4) throw std::invalid_argument("fit_cutoff_logbins: < 4 non-empty bins");
  const double bscale = h.center[bins[bins.size() / 2]];
  auto lnmodel = [&](double tau, double b, double d, std::vector<double>& out) {
    for (std::size_t i = 0; i < bins.size(); ++i) {
      const double e0 = h.edges[bins[i]], e1 = h.edges[bins[i] + 1];
      double avg = 0.0;
      if (h.integer) {
        for (double j = e0; j < e1; j += 1.0) avg += std::exp(-tau * std::log(j) - std::pow(j / b, d));
        avg /= (e1 - e0);
      } else {
        constexpr int M = 32;  // Simpson in u = ln x: ∫ f(x) x du
        const double u0 = std::log(e0), hu = (std::log(e1) - u0) / M;
        for (int q = 0; q <= M; ++q) {
          const double x = std::exp(u0 + q * hu);
          const double c = (q == 0 || q == M) ? 1.0 : (q % 2 ? 4.0 : 2.0);
          avg += c * x * std::exp(-tau * std::log(x) - std::pow(x / b, d));
        }
        avg *= hu / 3.0 / (e1 - e0);
      }
      out[i] = std::log(avg);
    }
  };
  return lsq_driver(lnp, w, lnmodel, bscale, fixed_delta);
}

CutoffFit fit_cutoff_points(const std::vector<double>& x, const std::vector<double>& p, const std::vector<double>& w,
                            std::optional<double> fixed_delta) {
  std::vector<double> lnp, ww, xx;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (p[i] > 0.0 && x[i] > 0.0 && w[i] > 0.0) { lnp.push_back(std::log(p[i])); ww.push_back(w[i]); xx.push_back(x[i]); }
  if (lnp.size() < 4) throw std::invalid_argument("fit_cutoff_points: < 4 usable points");
  auto lnmodel = [&](double tau, double b, double d, std::vector<double>& out) {
    for (std::size_t i = 0; i < xx.size(); ++i) out[i] = -tau * std::log(xx[i]) - std::pow(xx[i] / b, d);
  };
  return lsq_driver(lnp, ww, lnmodel, xx[xx.size() / 2], fixed_delta);
}

}  // namespace crackle::analysis
