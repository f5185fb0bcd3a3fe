// Peak of the loading curve F(t) and the damage accumulated before it, D (paper §III, Fig. 4;
// docs/model-brief.md §7.4, docs/statistics.md §2.6).
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

#include "model/events.hpp"

namespace crackle::analysis {

/// Centred moving average over w samples (w odd; an even w is raised by one).
/// Definition: s_i = mean of x_j for |j − i| ≤ h_i with h = (w−1)/2 and h_i = min(h, i, n−1−i):
/// near the ends the window shrinks symmetrically, so the average stays centred (no lag, no
/// shift of the peak) at the cost of less smoothing in the first and last h samples.
std::vector<double> moving_average(const std::vector<double>& x, std::size_t w);

/// The automatic window: the odd number closest to 1% of the samples, w = 2·round(n/200) + 1 (≥ 1).
/// One per cent of a run spans several periods of the start-up elastic waves that make the raw
/// maximum noisy, while staying short compared with the pre-peak rise of F.
std::size_t auto_window(std::size_t n_samples);

enum class ForceSignal { elastic, total };  ///< f_elastic, or f_elastic + f_damping

struct ForcePeak {
  std::size_t index = 0;      ///< sample index of the maximum of the smoothed force
  double t = 0.0;             ///< t_peak [τ]
  std::uint64_t step = 0;
  double force = 0.0;         ///< smoothed F at the peak
  double force_raw = 0.0;     ///< raw F at the same sample
  double deflection = 0.0;
  std::size_t window = 1;     ///< the w used
  bool dropped = false;       ///< the scan stopped at a drop of the force below (1 − drop) × its running maximum
  double force_after = 0.0;   ///< largest candidate force after that drop (0 if none): a post-failure rise
  bool cut = false;           ///< the scan ended at cut_t (the first large avalanche, see first_large_avalanche)
  std::size_t cut_breaks = 0; ///< run_force_peak: the breaks of that avalanche when it ended the scan
};

/// Peak of the constitutive curve: the largest candidate force before the first candidate below
/// (1 − drop) × the largest candidate so far (the paper's "peak, where the force drops
/// suddenly"; docs/model.md #32). The candidates are the smoothed F(t) (w = 0 means
/// auto_window(n)), or, in a series with equilibrium samples (quasi-static driving), the
/// equilibrium forces unsmoothed (window 1): D(t_peak) then counts the breaks before the
/// avalanche that starts there. drop = 1 gives the largest force of the whole run. The first
/// maximum wins ties. Candidates later than cut_t are not looked at (the first large avalanche,
/// docs/model.md #33: first_large_avalanche); a candidate at cut_t is. Throws
/// std::invalid_argument for an empty series or a drop outside (0, 1].
ForcePeak force_peak(const std::vector<model::ForceSample>& samples, std::size_t w = 0,
                     ForceSignal signal = ForceSignal::elastic, double drop = 1.0,
                     double cut_t = std::numeric_limits<double>::infinity());

/// The avalanches of a quasi-static run, in order (docs/analysis.md, "Quasi-static avalanches"):
/// what one load advance sets off, the breaks after an equilibrium at a deflection larger than
/// the equilibrium before it (the break point that the plate was advanced to) and up to the next
/// such equilibrium, restarts at the same δ included. No time window enters. Empty when the
/// series has no equilibria (dynamic driving). Load advances that break nothing are not listed.
struct Avalanche {
  double t = 0.0;             ///< time of the equilibrium it starts from
  std::size_t breaks = 0;     ///< its size (≥ 1)
  double deflection = 0.0;    ///< the plate's deflection there (held while the avalanche runs)
};
std::vector<Avalanche> quasi_static_avalanches(const std::vector<model::ForceSample>& samples,
                                               const std::vector<model::BreakEvent>& events);

/// The first avalanche of a quasi-static run that breaks at least fraction × n_beams weak-line
/// beams (docs/model.md #33), of quasi_static_avalanches. Returns the time of its break point, or nothing when the series has no equilibria
/// (dynamic driving), fraction is 0 (the rule is off), or no avalanche is that large.
/// Throws std::invalid_argument for a fraction outside [0, 1] or n_beams = 0.
using LargeAvalanche = Avalanche;  ///< t: the force-peak candidates end there
std::optional<LargeAvalanche> first_large_avalanche(const std::vector<model::ForceSample>& samples,
                                                    const std::vector<model::BreakEvent>& events,
                                                    std::size_t n_beams, double fraction);

/// A run's force peak by both rules (docs/model.md #32 and #33): force_peak of the elastic force
/// with the drop rule, its candidates ending at the first avalanche that breaks at least
/// avalanche × n_beams beams (0: no such end). What summary.json and `crackle analyze` report.
ForcePeak run_force_peak(const std::vector<model::ForceSample>& samples, const std::vector<model::BreakEvent>& events,
                         std::size_t n_beams, std::size_t w, double drop, double avalanche);

/// Damage at the peak: D = #{breaks with t ≤ t_peak} / N, with N the number of weak-line beams.
double damage_at(const std::vector<model::BreakEvent>& events, double t_peak, std::size_t n_beams);

}  // namespace crackle::analysis
