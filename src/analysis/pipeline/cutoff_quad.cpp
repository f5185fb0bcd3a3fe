#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "analysis/fit_models.hpp"
#include "analysis/optimize.hpp"
#include "analysis/pipeline/pipeline.hpp"
#include "analysis/pipeline/strata.hpp"

namespace crackle::pipeline {

namespace an = crackle::analysis;

// ------------------------------------------------------------------------------------------
// The paper's f on the continuous support [T_min, ∞) for waiting times, with the normaliser by
// quadrature. analysis::fit_cutoff_cont uses Z = (b^{1−τ}/δ) Γ((1−τ)/δ, (T_min/b)^δ), and
// analysis::log_upper_gamma loses all accuracy for 0 < s ≪ 1 with x < s + 1 (lgamma(s) +
// log1p(−P(s, x)) cancels; near s = 1e−12 it is off by 5e−4 and at smaller s it reaches −∞), so
// the optimiser finds spurious optima at τ → 1⁺ (seen on the CI ensemble: log L = −148 reported,
// −778 true). Here Z = ∫ exp((1−τ)u − e^{δ(u − ln b)}) du over u = ln x ≥ ln T_min, by Simpson's
// rule on a grid fine in u, which is smooth in (τ, b, δ) everywhere.

double log_norm_cutoff_quad(double tau, double lb, double d, double lxmin) {
  // Exponent φ(u) = (1−τ)u − e^{δ(u − ln b)}; its slope λ = (1−τ) − δ e^{δ(u − ln b)} sets the
  // panel width h = 0.15/max(|λ|, √|φ''|, 0.03) of composite Simpson (halved until the far end obeys it too),
  // so (λh)^4/180 < 3e−6 per panel: |Δ ln Z| < 1e−4 against the closed form where that is exact. The
  // integral ends where y = (x/b)^δ reaches max(90, 3y* + 60), y* = (1−τ)/δ the maximum of the
  // integrand in y: the left-out tail is below e^−40 of the peak.
  const double yend = std::max(90.0, 3.0 * (1.0 - tau) / d + 60.0);
  const double uhi = std::max(lxmin + 0.5, lb + std::log(yend) / d);
  auto phi = [&](double u) { return (1.0 - tau) * u - std::exp(d * (u - lb)); };
  double ref = phi(lxmin), sum = 0.0;  // Σ of panel integrals, in units of e^ref
  auto add = [&](double e, double w) {
    if (e > ref) {
      sum *= std::exp(ref - e);
      ref = e;
    }
    sum += w * std::exp(e - ref);
  };
  double u = lxmin;
  for (int panel = 0; panel < 200000 && u < uhi; ++panel) {
    auto width = [&](double v) {  // from the slope λ and the curvature φ'' = −δ² e^{δ(v − ln b)}
      const double y = std::exp(d * (v - lb));
      return 0.15 / std::max({std::abs((1.0 - tau) - d * y), d * std::sqrt(y), 0.03});
    };
    double h = width(u);
    for (int k = 0; k < 40 && width(u + 2.0 * h) < h; ++k) h *= 0.5;  // the slope at the far end too
    h = std::min(h, 0.5 * (uhi - u));
    const double e0 = phi(u), e1 = phi(u + h), e2 = phi(u + 2.0 * h);
    add(e0, h / 3.0);
    add(e1, 4.0 * h / 3.0);
    add(e2, h / 3.0);
    u += 2.0 * h;
    if (uhi - u < 1e-9) break;
    // Past the maximum and e^−45 below it: the rest adds nothing (and the slope there is steep).
    if (e2 < ref - 45.0 && (1.0 - tau) - d * std::exp(d * (u - lb)) < 0.0) break;
  }
  return ref + std::log(sum);
}

/// MLE of f(x) ∝ x^{−τ} e^{−(x/b)^δ} on x ≥ xmin (fixed_delta: δ fixed, e.g. 1). Same
/// parametrisation, bounds and starts as analysis::fit_cutoff_cont; errors from the Hessian.
an::CutoffFit fit_cutoff_cont_quad(const std::vector<double>& x, double xmin, std::optional<double> fixed_delta,
                                   const std::vector<double>* start) {
  std::vector<double> lx;
  for (const double v : x)
    if (v >= xmin && v > 0.0) lx.push_back(std::log(v));
  if (lx.size() < 3) throw std::invalid_argument("waiting-time fit: < 3 samples ≥ T_min");
  const double n = static_cast<double>(lx.size()), lxmin = std::log(xmin);
  double s1 = 0.0, mean = 0.0;
  for (const double v : lx) {
    s1 += v;
    mean += std::exp(v) / n;
  }
  const bool fd = fixed_delta.has_value();
  const an::Objective f = [&](const std::vector<double>& p) {
    const double tau = p[0], lb = p[1], d = fd ? *fixed_delta : std::exp(p[2]);
    if (!(d > 1e-3 && d < 50.0) || !(tau > -20.0 && tau < 20.0) || !(std::abs(lb) < 700.0))
      return std::numeric_limits<double>::infinity();
    double t = 0.0;
    for (const double v : lx) t += std::exp(d * (v - lb));
    return n * log_norm_cutoff_quad(tau, lb, d, lxmin) + tau * s1 + t;
  };
  std::vector<std::vector<double>> starts;
  if (start && start->size() == (fd ? 2u : 3u)) {
    // Warm start (bootstrap replicates): the original optimum and one step away from it.
    starts.push_back(*start);
    auto s2 = *start;
    s2[0] += 0.3;
    starts.push_back(s2);
  } else {
    for (const double t : {0.5, 1.5, 2.5})
      for (const double bs : {0.3, 1.0, 3.0})
        for (const double d : {0.7, 1.5}) {
          if (fd && d != 0.7) continue;
          std::vector<double> st{t, std::log(mean * bs)};
          if (!fd) st.push_back(std::log(d));
          starts.push_back(st);
        }
  }
  const std::vector<double> step = fd ? std::vector<double>{0.3, 0.5} : std::vector<double>{0.3, 0.5, 0.3};
  an::NelderMeadOptions nm;
  nm.max_evals = 4000;  // per start: a converging start needs a few hundred; degenerate valleys never end
  const an::MinResult r = an::multistart(f, starts, step, nm);
  an::CutoffFit out;
  out.tau = r.x[0];
  out.b = std::exp(r.x[1]);
  out.delta = fd ? *fixed_delta : std::exp(r.x[2]);
  out.log_likelihood = -r.f;
  out.n = lx.size();
  out.converged = r.converged;
  out.a = std::exp(-log_norm_cutoff_quad(out.tau, r.x[1], out.delta, lxmin));
  const auto C = an::invert(an::numerical_hessian(f, r.x, 1e-4));
  auto se = [&](std::size_t i) { return (!C.empty() && C[i][i] > 0.0) ? std::sqrt(C[i][i]) : kNaN; };
  out.se_tau = se(0);
  out.se_b = out.b * se(1);
  out.se_delta = fd ? 0.0 : out.delta * se(2);
  return out;
}

}  // namespace crackle::pipeline
