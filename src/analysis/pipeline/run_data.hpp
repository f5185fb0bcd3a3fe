// One run folder of an ensemble reduced to the samples the statistics need (docs/analysis.md,
// "From one run to samples"): bursts, waiting times, crack-tip jumps, nucleation lengths, the
// damage snapshot, the force peak and the thinned force curve.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "analysis/bursts.hpp"
#include "analysis/crack_tip.hpp"
#include "model/events.hpp"

namespace crackle::pipeline {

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
  std::vector<std::int64_t> avalanches;  ///< breaks per load advance, quasi-static runs (no window; empty if driven)
  std::vector<double> waiting;           ///< T end-to-start on the unfiltered sequence (default)
  std::vector<double> waiting_ss;        ///< T start-to-start, unfiltered
  std::vector<double> waiting_filtered;  ///< T end-to-start on the filtered sequence
  std::vector<double> waiting_load;      ///< quasi-static runs: loading time Δδ/v0 between consecutive avalanches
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
/// t_corr > 0, peak_drop > 0 and peak_avalanche ≥ 0 replace the run's analysis.t_corr,
/// analysis.peak_drop and analysis.peak_avalanche.
RunData load_run(const std::filesystem::path& dir, const std::filesystem::path& root, std::size_t curve_points = 4000,
                 double t_corr = 0.0, double peak_drop = 0.0, double peak_avalanche = -1.0);

}  // namespace crackle::pipeline
