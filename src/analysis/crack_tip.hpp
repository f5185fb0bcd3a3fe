// Crack tip, fracture process zone (FPZ), crack-tip jumps, nucleation lengths and the damage
// profile ahead of the tip (paper §V; docs/model-brief.md §7.5–7.6, docs/statistics.md §2.4–2.5).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "model/events.hpp"

namespace crackle::analysis {

struct CrackTipOptions {
  std::size_t n_beams = 200;    ///< N, weak-line beams with ranks 0..N-1 (0 = lowest)
  /// Height y of each rank [l_p], size N, increasing; empty = lengths only in beams.
  std::vector<double> heights;
  /// Cross-section L_c [l_p] for the crack length y_tip/L_c; 0 = use ranks: tip/N.
  double L_c = 0.0;
  double window_lo = 0.4, window_hi = 0.6;  ///< crack-length window for sampling l_nucl
  double profile_at = 0.5;                  ///< crack length of the damage-profile snapshot
};

/// A crack-tip jump: the beam at the tip broke and the tip moved to the next intact rank.
struct TipJump {
  double t = 0.0;
  std::uint64_t step = 0;
  std::size_t old_tip = 0, new_tip = 0;  ///< ranks; new_tip = N when everything below N is broken
  std::size_t length = 0;                ///< l_CTJ = new_tip − old_tip ≥ 1 [beams]
  double length_lp = 0.0;                ///< height(new_tip) − height(old_tip) [l_p] (0 without heights)
};

/// A nucleation: a break above the current FPZ top (the highest broken rank), which extends the FPZ.
struct Nucleation {
  double t = 0.0;
  std::uint64_t step = 0;
  std::size_t rank = 0;
  std::size_t tip = 0;            ///< tip rank just before the break
  long fpz_top = -1;              ///< highest broken rank just before (−1: nothing broken yet)
  std::size_t from_fpz = 0;       ///< rank − fpz_top [beams]: the FPZ extension ("my reading")
  std::size_t from_tip = 0;       ///< rank − tip [beams]: the distance to the crack tip
  double from_fpz_lp = 0.0, from_tip_lp = 0.0;  ///< the same in l_p (0 without heights)
  double crack_length = 0.0;      ///< crack length (fraction of L_c) just before the break
  bool in_window = false;         ///< crack_length ∈ [window_lo, window_hi]
};

/// Broken (1) or intact (0) for the beams ahead of the tip at one moment.
struct DamageSnapshot {
  bool taken = false;             ///< false if the crack never reached profile_at
  double t = 0.0;
  std::uint64_t step = 0;
  std::size_t tip = 0;
  std::vector<int> broken;        ///< broken[r−1] for r = 1..N−1−tip (beam tip + r)
  std::vector<double> r_lp;       ///< height(tip + r) − height(tip) [l_p] (empty without heights)
};

struct CrackHistory {
  std::vector<TipJump> jumps;             ///< every CTJ of the run (paper: pooled over the run)
  std::vector<Nucleation> nucleations;    ///< every nucleation, with its in_window flag
  DamageSnapshot profile;                 ///< at the first moment crack length ≥ profile_at
  std::size_t final_tip = 0;
  long final_fpz_top = -1;

  /// l_CTJ in beams for all jumps.
  [[nodiscard]] std::vector<std::int64_t> jump_lengths() const;
  /// l_nucl in beams for the nucleations inside the window, measured from the previous FPZ top
  /// (from_tip = false, default) or from the crack tip (from_tip = true).
  [[nodiscard]] std::vector<std::int64_t> nucleation_lengths(bool from_tip = false) const;
};

/// Replays the breaks in time order (time_ordered(): t, then step, then log order) on the N
/// weak-line ranks and extracts the tip dynamics.
///
/// Definitions (ranks 0..N−1 from the bottom):
/// - tip = the lowest intact rank (N once all are broken); fpz_top = the highest broken rank
///   (−1 before any break); the FPZ is [tip, fpz_top] when fpz_top > tip.
/// - crack length = tip/N, or height(tip)/L_c with heights and L_c (height(N) = L_c).
/// - For each break at rank k, in this order of precedence:
///   1. k == tip: a crack-tip jump; the tip advances through already broken ranks to the next
///      intact one; l_CTJ = new_tip − old_tip. (A break at the tip is never a nucleation, even
///      when the FPZ is empty.)
///   2. k > fpz_top: a nucleation beyond the FPZ; l_nucl = k − fpz_top (FPZ extension) and
///      k − tip (distance from the tip); both are stored, and the sample is flagged in_window when
///      the crack length before the break lies in [window_lo, window_hi].
///   3. otherwise an internal FPZ break: nothing sampled.
/// - Damage profile: right after the first break that makes crack length ≥ profile_at, for
///   r = 1..N−1−tip record whether rank tip + r is broken.
/// Heights: height(r) = heights[r] for 0 ≤ r < N, 0 for r = −1 (the bottom face), and
/// height(N) = L_c if L_c > 0 else heights[N−1].
/// Throws std::invalid_argument on a rank ≥ N or a rank that breaks twice.
CrackHistory replay_crack(const std::vector<model::BreakEvent>& events, const CrackTipOptions& opt);

/// Average of damage snapshots over runs: for each r, k_r broken out of M_r runs that reach r.
struct DamageProfile {
  std::vector<double> r;          ///< r [beams], 1..r_max
  std::vector<long> broken;       ///< k_r
  std::vector<long> runs;         ///< M_r
  std::vector<double> d;          ///< k_r/M_r (NaN where M_r = 0)
  std::vector<double> se;         ///< binomial standard error sqrt(d(1−d)/M_r)
};
DamageProfile average_damage_profiles(const std::vector<DamageSnapshot>& snapshots);

}  // namespace crackle::analysis
