// `crackle fit` as a library: the crackling-noise statistics of any sample (docs/fit.md).
//  1. x_min by Clauset's KS method (the power law's KS distance, minimised over the unique
//     values; fit_powerlaw.hpp's scans), or fixed by the caller; optional upper bound x_max.
//  2. The five laws of models.hpp by maximum likelihood on the same tail [x_min, x_max].
//  3. Errors: a nonparametric bootstrap over the data (B replicates), each re-running step 1 and 2:
//     the standard deviation of every parameter, of x_min and of n_tail.
//  4. Goodness of fit per law, p = #{D_b ≥ D}/B. The power law: Clauset's semi-parametric
//     bootstrap (each value drawn from the fitted law with probability n_tail/n, else resampled
//     from the data below x_min; x_min and α re-fitted in every replicate). The other laws are
//     judged on the tail that x_min defines: n_tail draws from the fitted law on [x_min, x_max],
//     its parameters re-fitted at that x_min (Clauset's procedure with x_min fixed).
//  5. Likelihood ratios between every pair of laws on that tail: R, Vuong's normalised ratio
//     R/(√n σ) and its two-sided p = erfc(|R|/√(2nσ²)); for nested pairs p = erfc(√|R|) (χ²₁).
// Deterministic: replicate b of each kind draws from its own PCG stream (seed, kind·2^32 + b), so
// the result does not depend on the thread count.
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "analysis/fit/input.hpp"
#include "analysis/fit/models.hpp"

namespace crackle::analysis::fit {

struct FitOptions {
  std::optional<bool> discrete;  ///< unset: discrete when every (scaled) value is an integer
  double scale = 1.0;            ///< every value is multiplied by this first
  std::optional<double> xmin;    ///< unset: Clauset's KS scan
  std::optional<double> xmax;    ///< unset: unbounded; values above it are dropped
  std::size_t bootstrap = 100;   ///< -B: replicates for the errors (0: none)
  std::size_t gof = 100;         ///< replicates for each p-value (0: none)
  std::uint64_t seed = 1;
  unsigned threads = 0;       ///< 0: all cores
  std::size_t min_tail = 10;  ///< x_min candidates keep at least this many values
  std::vector<Family> models{kFamilies.begin(), kFamilies.end()};
};

struct Estimate {
  std::string name;
  double value = 0.0, sd = 0.0;  ///< sd: bootstrap standard deviation (NaN without bootstrap)
  double p16 = 0.0, p84 = 0.0;   ///< the bootstrap's 16th and 84th percentiles (robust when skewed)
};

struct ModelResult {
  Family family = Family::power_law;
  bool ok = false;
  std::string error;  ///< why the fit failed (ok = false)
  std::string note;   ///< a parameter on the optimiser's bound (the law degenerates)
  std::vector<Estimate> params;
  double log_likelihood = 0.0;
  double ks = 0.0;  ///< KS distance on the tail (conventions in docs/fit.md)
  double p = 0.0;   ///< goodness-of-fit p (NaN without replicates)
  std::size_t p_replicates = 0, p_failed = 0;
  std::size_t boot_failed = 0;  ///< error-bootstrap replicates where this law's fit failed
};

struct Comparison {
  Family a = Family::power_law, b = Family::power_law;
  double R = 0.0;           ///< Σ ln p_a − ln p_b (> 0 favours a)
  double normalized = 0.0;  ///< R/(√n σ)
  double p = 0.0;           ///< nested: Q(k/2, |R|); otherwise Vuong: erfc(|R|/√(2nσ²))
  bool nested = false;
  int dof = 0;  ///< nested: the number of extra parameters k
};

struct FitResult {
  std::string source, column;
  std::size_t n = 0;  ///< values used (after dropping those > x_max)
  std::size_t n_read = 0, n_above_xmax = 0;
  double scale = 1.0;
  bool discrete = false, discrete_auto = false;
  bool xmin_auto = true;
  Estimate xmin, n_tail;
  double xmax = 0.0;  ///< +∞ when unbounded
  double tail_max = 0.0;
  std::size_t bootstrap = 0, boot_failed = 0, gof = 0;
  std::uint64_t seed = 0;
  std::vector<ModelResult> models;
  std::vector<Comparison> comparisons;
  std::vector<double> scan_xmin, scan_ks;  ///< the D(x_min) curve of the scan
};

/// The whole analysis. Throws InputError for bad input (negative values, non-integers under
/// --discrete, all values equal, fewer than min_tail values at or above x_min, x_min ≤ 0).
FitResult fit_dataset(const Sample& sample, const FitOptions& opt);

/// The fitted model of one result (for plots and tests).
Model fitted_model(const FitResult& r, const ModelResult& m);

/// The result as JSON (every number of the terminal table and more).
nlohmann::json to_json(const FitResult& r);
/// The terminal table of `crackle fit` (table.cpp): the data set, x_min and n_tail, then per law
/// log L, KS D, p and the parameters with their bootstrap errors, then the likelihood ratios.
std::string to_table(const FitResult& r);

/// What `--plot` draws: the empirical CCDF and log-binned density of all values, and for every
/// fitted law its CCDF and bin-averaged density, scaled by n_tail/n (computed here; the Python
/// script only draws).
nlohmann::json plot_json(const Sample& sample, const FitResult& r, int bins_per_decade = 8);

/// Vuong / nested likelihood ratio between two laws on one tail.
Comparison compare_models(const Model& a, const Model& b, const Tail& t, bool nested);

/// KS distance between a model and the tail (plfit.m conventions: continuous max_i |F(z_i) −
/// (i−1)/n| over the sorted tail; discrete max over the observed values of |F − S| just below and
/// at each).
double ks_distance(const Model& m, const Tail& t);

/// MLE of one family on a tail; `start` (optional) holds the fitted power law and, for the
/// stretched cutoff, the exponential-cutoff fit, used as starting points. Throws on failure.
Model fit_family(Family f, const Tail& t, const Support& s,
                 const std::vector<const Model*>& start = {});

}  // namespace crackle::analysis::fit
