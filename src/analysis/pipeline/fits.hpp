// The pipeline's fits: a stratified bootstrap over runs (each stratum resampled with
// replacement, deterministic whatever the thread count), fit records with their bootstrap errors
// and degenerate-parameter flags, and the joint burst-size fit over m. Internal to the pipeline.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/pipeline/pipeline.hpp"
#include "analysis/pipeline/strata.hpp"

namespace crackle::pipeline {

using nlohmann::json;

// ------------------------------------------------------------------------------------------
// Stratified bootstrap over runs (each stratum resampled with replacement), in threads.
// Deterministic: replicate b draws from Rng(seed, b) whatever the thread count.

using Estimator = std::function<std::vector<double>(const Strata&)>;

struct Boot {
  std::vector<double> est, sd;
  std::size_t ok = 0, failed = 0;
  std::string error;  ///< the estimator failed on the original runs
};

std::uint64_t name_hash(const std::string& s);

Boot bootstrap(const Strata& strata, const Estimator& est, std::size_t n_params, std::size_t B, std::uint64_t seed,
               unsigned threads);

// ------------------------------------------------------------------------------------------
// Fit records: one per (limit, pool, observable, model, method).

struct FitRecord {
  std::string limit, pool;  ///< pool: "m" (one group), "high", "low", "all" (several m), "limit" (across m)
  double m = kNaN;
  std::string observable, model, method;
  std::vector<std::string> names;
  std::vector<double> values, se_fit, se_boot;
  double n = kNaN, log_likelihood = kNaN;
  std::size_t runs = 0, boot_ok = 0, boot_failed = 0;
  std::string status = "ok";
  json extra = json::object();

  [[nodiscard]] double value(const std::string& name) const {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return values[i];
    return kNaN;
  }
  [[nodiscard]] double boot(const std::string& name) const {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return se_boot[i];
    return kNaN;
  }
};

struct FitMeta {
  std::string limit, pool;
  double m;
  std::string observable, model, method;
};

/// Parameters that ended at the edge of the optimiser's search domain (or beyond any scale the
/// data can resolve) carry no information: they are listed in extra["degenerate"] with the reason,
/// and the validation table does not quote them as results. The limits are those of the fits in
/// src/analysis/fit_models.cpp (τ ∈ (−20, 20), δ ∈ (10⁻³, 50), γ ∈ (−10, 30), μ ∈ [0.01, 10]).
void flag_degenerate(FitRecord& f);

/// Runs an estimator returning [p_0..p_{k−1}, se_0..se_{k−1}, n, logL] with the bootstrap over runs.
FitRecord make_fit(const FitMeta& meta, const std::vector<std::string>& names, const Strata& strata,
                   const Estimator& est, const PipelineOptions& opt, unsigned threads);

json fit_json(const FitRecord& f);

// ------------------------------------------------------------------------------------------
// The joint burst-size fit: shared (τ, δ), one cutoff b_m per m, on the supports 1..N_m
// (docs/statistics.md §6.1). The slope of ln b_m against ln Δ̄_m is a likelihood-based α.

struct JointFit {
  double tau = kNaN, delta = kNaN, alpha_b = kNaN, ll = kNaN;
  std::vector<double> b;
};

JointFit fit_joint_cutoff(const std::vector<std::vector<std::int64_t>>& samples, const std::vector<std::int64_t>& support,
                          const std::vector<double>& tau0, const std::vector<double>& delta0,
                          const std::vector<double>& b0);

}  // namespace crackle::pipeline
