// Power-law fits by maximum likelihood on raw samples: Clauset, Shalizi & Newman (2009) for the
// unbounded discrete (Hurwitz zeta) and continuous laws with a KS-chosen xmin, and the doubly
// truncated discrete law on a finite support {kmin..kmax} (docs/statistics.md §3.1–3.3, §3.7).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace crackle::analysis {

struct PowerLawFit {
  double alpha = 0.0;
  double xmin = 0.0;
  std::size_t n = 0;         ///< all samples
  std::size_t n_tail = 0;    ///< samples ≥ xmin
  double sigma = 0.0;        ///< asymptotic standard error of α
  double ks = 0.0;           ///< KS distance D of the tail (conventions at the functions)
  double log_likelihood = 0.0;
  bool discrete = false;
  std::vector<double> scan_xmin, scan_ks, scan_alpha;  ///< the whole D(xmin) curve (scan only)
};

struct XminScanOptions {
  std::size_t min_tail = 1;   ///< skip candidates with fewer tail samples
  double xmin_max = std::numeric_limits<double>::infinity();  ///< largest candidate tried
  bool keep_curve = false;    ///< fill scan_* (disables the early exit of the KS sum)
};

/// Discrete power law p(x) = x^{−α}/ζ(α, xmin) for x ≥ xmin (samples < xmin ignored, values < 1
/// must be removed by the caller). α̂ maximises L(α) = −n ln ζ(α,xmin) − α Σ ln x_i; L is concave,
/// so dL/dα = −n ζ'/ζ − Σ ln x_i = 0 is solved by safeguarded Newton on α ∈ (1, 50].
/// σ = 1/sqrt(n [ζ''/ζ − (ζ'/ζ)²]) (the inverse Fisher information; Var_α ln x).
/// KS as Clauset's plfit.m: max over every integer k ∈ [xmin, max x] of |F(k) − S_n(k)|, evaluated
/// exactly at the observed values and just after them, where the extremes lie.
/// Throws std::invalid_argument if the tail has < 2 distinct values (α̂ → ∞).
PowerLawFit fit_discrete_powerlaw(const std::vector<std::int64_t>& x, std::int64_t xmin);

/// CSN xmin selection: every unique value except the largest is a candidate; the smallest KS
/// distance wins, the first (smallest xmin) on ties.
PowerLawFit fit_discrete_powerlaw_scan(const std::vector<std::int64_t>& x, const XminScanOptions& opt = {});

/// Continuous power law p(x) = ((α−1)/xmin)(x/xmin)^{−α}: α̂ = 1 + n/Σ ln(x_i/xmin);
/// finite_size: α* = α̂(n−1)/n + 1/n (plfit −f). σ = (α̂−1)/√n. KS as plfit.m:
/// D = max_i |P(z_i) − (i−1)/n| over the sorted tail z_1..z_n (ties not merged).
PowerLawFit fit_continuous_powerlaw(const std::vector<double>& x, double xmin, bool finite_size = false);
PowerLawFit fit_continuous_powerlaw_scan(const std::vector<double>& x, const XminScanOptions& opt = {});

/// Truncated continuous power law on [xmin, xmax] (Aban et al. 2006): any real α.
/// p(x) = x^{−α}/Z, Z = (xmax^{1−α} − xmin^{1−α})/(1−α) (ln(xmax/xmin) at α = 1); α̂ by Brent on
/// [−10, 20], σ from the curvature of L.
PowerLawFit fit_truncated_continuous_powerlaw(const std::vector<double>& x, double xmin, double xmax);

/// Doubly truncated discrete power law p(k) = k^{−α}/H(α), H = Σ_{j=kmin}^{kmax} j^{−α}, any real α
/// (α ≤ 1 is legal on a bounded support; the paper's τ_Δ^b = 0.8). The score equation
/// ⟨ln k⟩_α = (1/n) Σ ln x_i has a unique root because ⟨ln k⟩_α decreases in α: bisection on
/// [−20, 50]. σ² = 1/(n Var_α[ln k]). Samples outside [kmin, kmax] are ignored.
PowerLawFit fit_bounded_powerlaw(const std::vector<std::int64_t>& x, std::int64_t kmin, std::int64_t kmax);

/// ln ζ(α, xmin) − the discrete log-likelihood pieces, exposed for tests and LR tests.
double discrete_powerlaw_loglik(const std::vector<std::int64_t>& x, std::int64_t xmin, double alpha);

}  // namespace crackle::analysis
