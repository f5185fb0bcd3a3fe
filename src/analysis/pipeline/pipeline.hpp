// From a folder of complete runs to every number of the paper's figures and the validation
// table (`crackle analyze`, docs/analysis.md): the runs (run_data.hpp) grouped by (limit, m)
// into strata (strata.hpp), pooled densities, fits with bootstrap-over-runs errors (fits.hpp),
// collapse exponents and D(m), written as tidy CSV/JSON (tables.hpp) and the validation
// markdown. All statistics live here (C++ only); the figure scripts read what this writes and
// compute nothing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/fit_models.hpp"
#include "analysis/pipeline/run_data.hpp"

namespace crackle::pipeline {

struct PipelineOptions {
  std::size_t bootstrap = 200;           ///< replicates of the bootstrap over runs (0 = no errors)
  std::uint64_t seed = 20110427;         ///< bootstrap seed (results do not depend on threads)
  int bins_per_decade = 5;               ///< log bins for the densities
  double high_disorder_m = 2.0;          ///< m ≤ this is "high disorder", m > this "low disorder"
  double t_min_factor = 1.0;             ///< waiting-time fits use T ≥ factor · t_corr (≥ 1) ...
  bool t_min_at_mode = true;             ///< ... and T ≥ the modal log bin of the pooled sample
  unsigned threads = 0;                  ///< bootstrap threads; 0 = all cores
  std::size_t curve_points = 4000;       ///< force curves are thinned to at most this many samples
  double t_corr = 0.0;                   ///< burst correlation time [τ] for every run; 0 = each run's analysis.t_corr / t_corr_steps
  double peak_drop = 0.0;                ///< force-peak drop rule for every run (docs/model.md #32); 0 = each run's analysis.peak_drop
  double peak_avalanche = -1.0;          ///< force-peak avalanche rule for every run (docs/model.md #33); < 0 = each run's analysis.peak_avalanche
  bool quiet = false;
};

/// Pools the runs per (limit, m), fits everything, writes the tidy CSV/JSON into `out` (created;
/// replaced atomically) and returns the content of out/analysis.json.
nlohmann::json run_pipeline(const std::vector<RunData>& runs, const PipelineOptions& opt,
                            const std::filesystem::path& out);

/// ln Z of f(x) = x^{−τ} e^{−(x/b)^δ} on [x_min, ∞), by adaptive Simpson in u = ln x (smooth in
/// all parameters; analysis::log_norm_cutoff_cont goes through Γ(s, x), inaccurate for 0 < s ≪ 1).
double log_norm_cutoff_quad(double tau, double ln_b, double delta, double ln_xmin);

/// MLE of that f on the samples ≥ x_min (waiting times), δ free or fixed; multi-start Nelder–Mead
/// over (τ, ln b, ln δ) in the bounds of analysis::fit_cutoff_cont, errors from the Hessian.
/// `start` (τ, ln b[, ln δ]) replaces the grid of starts by a warm start (bootstrap replicates).
analysis::CutoffFit fit_cutoff_cont_quad(const std::vector<double>& x, double xmin,
                                         std::optional<double> fixed_delta = std::nullopt,
                                         const std::vector<double>* start = nullptr);

/// docs/validation.md from analysis.json: one row per published number, the paper's value beside
/// ours ± the bootstrap error, with the system size and the number of runs behind it.
std::string validation_markdown(const nlohmann::json& analysis);

}  // namespace crackle::pipeline
