// Data collapse P_m(Δ) = Δ̄_m^β f(Δ/Δ̄_m^α) across several m, judged by the Houdayer–Hartmann
// quality S (PRB 70, 014418 (2004); docs/statistics.md §7).
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

#include "analysis/histogram.hpp"

namespace crackle::analysis {

/// One curve of scaled points, sorted by x; dy > 0 are the errors of y.
struct ScaledCurve {
  std::vector<double> x, y, dy;
};

struct QualityOptions {
  double x_lo = -std::numeric_limits<double>::infinity();  ///< only points with x in [x_lo, x_hi]
  double x_hi = std::numeric_limits<double>::infinity();   ///< contribute to S
};

struct Quality {
  double S = std::numeric_limits<double>::infinity();
  std::size_t terms = 0;  ///< 𝒩, the number of points that had a master-curve estimate
};

/// Houdayer–Hartmann quality. For every point (i, j) with x_ij in the window, take from every
/// other curve i' the two points bracketing it, x_{i'j'} ≤ x_ij < x_{i'(j'+1)}; fit a straight
/// line through all of them with weights w = 1/dy² (K=Σw, Kx=Σwx, Ky=Σwy, Kxx=Σwx², Kxy=Σwxy,
/// Δ = K Kxx − Kx², A = (Ky Kxx − Kx Kxy)/Δ, B = (K Kxy − Kx Ky)/Δ); the master-curve value is
/// Y = A + B x_ij with dY² = (Kxx − 2 x_ij Kx + x_ij² K)/Δ. Then
///   S = (1/𝒩) Σ (y_ij − Y_ij)² / (dy_ij² + dY_ij²),
/// averaged over all points that have at least one bracketing curve (autoScale's averaging, not
/// pyfssa's per-curve mean). S ≈ 1 for a collapse consistent with the errors. Bracketing
/// neighbours are taken from the whole curves, not only from inside the window.
Quality houdayer_hartmann(const std::vector<ScaledCurve>& curves, const QualityOptions& opt = {});

/// One curve of the family to collapse: a log-binned P_m and its scaling variable Δ̄_m.
struct CollapseInput {
  Histogram hist;      ///< log-binned density of Δ (or T)
  double scale = 1.0;  ///< Δ̄_m (the mean size)
};

struct CollapseOptions {
  long min_count = 5;             ///< drop bins with fewer counts (σ(ln p) = 1/√c is unreliable)
  double x_lo = 0.0, x_hi = 0.0;  ///< window on Δ (unscaled) kept before scaling; 0 = no limit
  QualityOptions window;          ///< window on the scaled ln-abscissa for S
  std::vector<std::vector<double>> starts;  ///< (α, β) starts; empty = a default 4×3 grid
};

struct CollapseResult {
  double alpha = 0.0, beta = 0.0, S = 0.0;
  std::size_t terms = 0;
  double alpha_lo = 0.0, alpha_hi = 0.0, beta_lo = 0.0, beta_hi = 0.0;  ///< S_min + 1 rule
};

/// Scaled curves in log coordinates: X = ln x_k − α ln Δ̄_m, Y = ln p_k − β ln Δ̄_m,
/// dY = 1/√c_k (Poisson), with x_k the bin centre.
std::vector<ScaledCurve> scale_curves(const std::vector<CollapseInput>& in, double alpha, double beta,
                                      const CollapseOptions& opt = {});

/// Finds (α, β) minimising S by multi-start Nelder–Mead (S is discontinuous: bracketing
/// neighbours switch as curves slide). Errors by the autoScale rule: vary one exponent with the
/// other fixed until S = S_min + 1 (bisection on a bracket of ±2).
/// Convention: P = Δ̄^β f(Δ/Δ̄^α) with P normalised, so β < 0; the paper quotes |β| (§7.1).
CollapseResult fit_collapse(const std::vector<CollapseInput>& in, const CollapseOptions& opt = {});

/// The exact constraints of a normalised P with Δ̄ = ⟨Δ⟩ (docs/statistics.md §7.1):
/// 1 < τ < 2 → α = 1/(2−τ), β = −τ/(2−τ); τ < 1 (∫f finite) → α = 1, β = −1.
/// Returns {α, β}; throws for τ ≥ 2 (the mean is not set by the cutoff alone).
std::vector<double> collapse_constraint(double tau);

}  // namespace crackle::analysis
