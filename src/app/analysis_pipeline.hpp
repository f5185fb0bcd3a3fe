// From a folder of complete runs to every number of the paper's figures and the validation
// table: per-run samples (bursts, waiting times, crack-tip jumps, nucleation lengths, damage
// snapshots, force peak), groups by (limit, m), pooled densities, fits with bootstrap-over-runs
// errors, collapse exponents, D(m). All statistics of `crackle analyze` live here (C++ only); the
// figure scripts read the tidy CSV/JSON this writes and compute nothing. docs/analysis.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <optional>

#include "analysis/bursts.hpp"
#include "analysis/fit_models.hpp"
#include "analysis/crack_tip.hpp"
#include "model/events.hpp"

namespace crackle::app {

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
  bool quiet = false;
};

/// "stretching" when λ_ε < 1 (the seed's stretching limit has λ_ε = 0.05), else "bending".
std::string limit_of_lambda_eps(double lambda_eps);

/// Everything one complete run folder contributes (the raw logs are reduced on loading).
struct RunData {
  std::filesystem::path dir;
  std::string rel;                       ///< folder relative to the analysed root
  std::string limit;
  double m = 0.0;
  std::int64_t seed = 0, specimen_seed = 0;
  std::string signature;                 ///< resolved scene without seeds, m, names, output: pooling check
  std::size_t N = 0;                     ///< weak-line beams
  double L = 0.0, L_c = 0.0, v0 = 0.0, dt = 0.0, t_corr = 0.0;
  std::string scheme;
  std::string driving;  ///< plates.driving: "speed" or "quasi_static"
  std::uint64_t steps = 0;
  std::size_t breaks = 0;
  long multi_break_steps = 0;            ///< steps with > 1 break (from events.csv)
  long multi_break_steps_summary = -1;   ///< the same as summary.json reports (−1 if absent)
  long breaks_in_multi_steps = 0;        ///< breaks that happened in such steps
  long break_steps = 0;                  ///< steps with ≥ 1 break
  std::size_t bursts = 0, bursts_removed = 0;  ///< unfiltered bursts, and those h/Δ removed
  std::vector<std::int64_t> sizes;       ///< Δ of the bursts passing the coherence filter
  std::vector<std::int64_t> sizes_all;   ///< Δ of every burst
  std::vector<double> waiting;           ///< T end-to-start on the unfiltered sequence (default)
  std::vector<double> waiting_ss;        ///< T start-to-start, unfiltered
  std::vector<double> waiting_filtered;  ///< T end-to-start on the filtered sequence
  std::vector<std::int64_t> ctj;         ///< l_CTJ [beams], whole run
  std::vector<std::int64_t> nucl, nucl_tip;  ///< l_nucl [beams] in the window: from the FPZ top / from the tip
  analysis::DamageSnapshot profile;      ///< beams ahead of the tip when the crack spans L_c/2
  double fpz_at_profile = 0.0;           ///< FPZ length then [beams] (highest broken − tip; 0 if none)
  bool has_peak = false;
  double t_peak = 0.0, F_peak = 0.0, F_max_raw = 0.0, D = 0.0, t_tot = 0.0;
  std::vector<double> force_t, force_f, force_smooth;    ///< thinned F(t) (elastic part), raw and smoothed
  std::vector<analysis::BurstPoint> series;              ///< burst time series
};

/// Folders under `root` holding a complete run: summary.json, scene.toml, events.csv and
/// force.csv (a `crackle run` folder is renamed from DIR.partial only when complete). Folders
/// named *.partial and everything under `exclude` are skipped. Sorted by path.
std::vector<std::filesystem::path> find_run_dirs(const std::filesystem::path& root,
                                                 const std::filesystem::path& exclude = {});

/// Reads one run folder (scene through scene::load_scene) and reduces it to samples.
RunData load_run(const std::filesystem::path& dir, const std::filesystem::path& root, std::size_t curve_points = 4000,
                 double t_corr = 0.0);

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

}  // namespace crackle::app
