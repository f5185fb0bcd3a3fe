// Bursts (avalanches) of beam breaks, the coherence filter, waiting times and the burst time
// series of Timár & Kun, PRE 2011, §IV (docs/model-brief.md §7.2–7.3, docs/statistics.md §2.1–2.3).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "model/events.hpp"

namespace crackle::analysis {

/// One burst: a maximal run of consecutive breaks (in time order) whose successive gaps are all
/// shorter than t_corr.
struct Burst {
  std::size_t size = 0;               ///< Δ, the number of breaks
  double t_start = 0.0, t_end = 0.0;  ///< times of the first and last break [τ]
  std::uint64_t step_start = 0, step_end = 0;
  double h = 0.0;                     ///< Σ_{j=1}^{Δ-1} |y_j − y_{j+1}| in time order [l_p]
  double y_first = 0.0, y_last = 0.0, y_min = 0.0, y_max = 0.0;
  std::size_t first_event = 0;        ///< index of its first break in the time-sorted event list

  /// h/Δ [l_p]. A single break has h = 0, so singletons always pass the coherence filter.
  [[nodiscard]] double h_per_size() const { return size ? h / static_cast<double>(size) : 0.0; }
};

/// Events sorted by time, ties broken by step and then by their order in the log (stable).
/// Equal t within one step means the dynamics broke several beams in one step; the log order is
/// the order the dynamics wrote them, so it is kept as the "time order inside the burst".
std::vector<model::BreakEvent> time_ordered(std::vector<model::BreakEvent> events);

/// Splits the break sequence into bursts. Definition [S §IV]: after sorting by (t, step, log
/// order), breaks k and k+1 belong to the same burst iff t_{k+1} − t_k < t_corr (strict, as in the
/// paper), so breaks at equal t are always in one burst. `events` need not be sorted.
/// Returns every burst (the unfiltered list) in time order.
std::vector<Burst> find_bursts(const std::vector<model::BreakEvent>& events, double t_corr);

/// Coherence filter [S §IV]: a burst is dropped if h/Δ > c·l_p (paper: c = 2). Lengths in the
/// event log are already in units of l_p, so pass l_p = 1 unless the log uses other units.
/// Returns keep[i] = true for the bursts that pass (a mask over the unfiltered list).
std::vector<bool> coherence_mask(const std::vector<Burst>& bursts, double c = 2.0, double l_p = 1.0);

/// Fraction of bursts removed by a mask (0 for an empty list).
double fraction_removed(const std::vector<bool>& keep);

/// The bursts selected by a mask (a copy; the unfiltered list stays the reference).
std::vector<Burst> apply_mask(const std::vector<Burst>& bursts, const std::vector<bool>& keep);

/// Burst sizes Δ as integers (for the fits), optionally through a mask (empty mask = all).
std::vector<std::int64_t> burst_sizes(const std::vector<Burst>& bursts, const std::vector<bool>& keep = {});

enum class WaitingRule {
  end_to_start,   ///< T_k = t_start(k+1) − t_end(k): the silent period between bursts (default)
  start_to_start  ///< T_k = t_start(k+1) − t_start(k): the inter-burst interval
};

/// Waiting times between consecutive bursts.
///
/// Definition: T_k is computed between burst k and burst k+1 of the chosen sequence, with the
/// rule above. The sequence is either all bursts (`keep` empty; DEFAULT, docs/statistics.md §2.3
/// option (a): a silent period is a time with no break at all, and the coherence filter is about
/// size statistics), or only the bursts passing the filter (`keep` = the mask): then a dropped
/// burst is simply skipped and its breaks lie inside the waiting time of its neighbours
/// (docs/model-brief.md §7.3 recommends this variant; both are available, pass the mask to use it).
/// By construction end-to-start T ≥ t_corr on the unfiltered sequence (an artificial lower
/// cutoff: fit only T ≥ T_min ≥ t_corr). Returns Δ_bursts − 1 values (empty if < 2 bursts).
std::vector<double> waiting_times(const std::vector<Burst>& bursts, WaitingRule rule = WaitingRule::end_to_start,
                                  const std::vector<bool>& keep = {});

/// One point of the burst time series (paper Fig. 5: burst size against the time it started).
struct BurstPoint {
  double t_start = 0.0;
  std::uint64_t step_start = 0;
  std::size_t size = 0;
  bool kept = true;  ///< passes the coherence filter
};
std::vector<BurstPoint> burst_time_series(const std::vector<Burst>& bursts, const std::vector<bool>& keep = {});

}  // namespace crackle::analysis
