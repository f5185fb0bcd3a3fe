#include "analysis/crack_tip.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "analysis/bursts.hpp"

namespace crackle::analysis {

std::vector<std::int64_t> CrackHistory::jump_lengths() const {
  std::vector<std::int64_t> out;
  out.reserve(jumps.size());
  for (const auto& j : jumps) out.push_back(static_cast<std::int64_t>(j.length));
  return out;
}

std::vector<std::int64_t> CrackHistory::nucleation_lengths(bool from_tip) const {
  std::vector<std::int64_t> out;
  for (const auto& n : nucleations)
    if (n.in_window) out.push_back(static_cast<std::int64_t>(from_tip ? n.from_tip : n.from_fpz));
  return out;
}

CrackHistory replay_crack(const std::vector<model::BreakEvent>& events, const CrackTipOptions& opt) {
  const std::size_t N = opt.n_beams;
  if (N == 0) throw std::invalid_argument("replay_crack: n_beams must be > 0");
  const bool have_h = !opt.heights.empty();
  if (have_h && opt.heights.size() != N) throw std::invalid_argument("replay_crack: heights.size() != n_beams");
  const auto height = [&](long r) -> double {
    if (!have_h) return 0.0;
    if (r < 0) return 0.0;
    if (static_cast<std::size_t>(r) >= N) return opt.L_c > 0.0 ? opt.L_c : opt.heights.back();
    return opt.heights[static_cast<std::size_t>(r)];
  };
  const auto crack_length = [&](std::size_t tip) -> double {
    if (have_h && opt.L_c > 0.0) return height(static_cast<long>(tip)) / opt.L_c;
    return static_cast<double>(tip) / static_cast<double>(N);
  };

  std::vector<char> broken(N, 0);
  std::size_t tip = 0;
  long top = -1;
  CrackHistory h;
  for (const auto& e : time_ordered(events)) {
    const std::size_t k = e.rank;
    if (k >= N) throw std::invalid_argument("replay_crack: rank " + std::to_string(k) + " >= N");
    if (broken[k]) throw std::invalid_argument("replay_crack: rank " + std::to_string(k) + " breaks twice");
    const double len_before = crack_length(tip);
    broken[k] = 1;
    if (k == tip) {
      std::size_t nt = tip;
      while (nt < N && broken[nt]) ++nt;
      h.jumps.push_back({e.t, e.step, tip, nt, nt - tip,
                         height(static_cast<long>(nt)) - height(static_cast<long>(tip))});
      tip = nt;
    } else if (static_cast<long>(k) > top) {
      Nucleation n;
      n.t = e.t;
      n.step = e.step;
      n.rank = k;
      n.tip = tip;
      n.fpz_top = top;
      n.from_fpz = static_cast<std::size_t>(static_cast<long>(k) - top);
      n.from_tip = k - tip;  // k > top ≥ tip − 1 and k ≠ tip, so k > tip
      n.from_fpz_lp = height(static_cast<long>(k)) - height(top);
      n.from_tip_lp = height(static_cast<long>(k)) - height(static_cast<long>(tip));
      n.crack_length = len_before;
      n.in_window = len_before >= opt.window_lo && len_before <= opt.window_hi;
      h.nucleations.push_back(n);
    }
    if (static_cast<long>(k) > top) top = static_cast<long>(k);
    if (!h.profile.taken && crack_length(tip) >= opt.profile_at) {
      DamageSnapshot& s = h.profile;
      s.taken = true;
      s.t = e.t;
      s.step = e.step;
      s.tip = tip;
      for (std::size_t r = 1; tip + r < N; ++r) {
        s.broken.push_back(broken[tip + r]);
        if (have_h) s.r_lp.push_back(height(static_cast<long>(tip + r)) - height(static_cast<long>(tip)));
      }
    }
  }
  h.final_tip = tip;
  h.final_fpz_top = top;
  return h;
}

DamageProfile average_damage_profiles(const std::vector<DamageSnapshot>& snapshots) {
  std::size_t rmax = 0;
  for (const auto& s : snapshots)
    if (s.taken) rmax = std::max(rmax, s.broken.size());
  DamageProfile p;
  p.broken.assign(rmax, 0);
  p.runs.assign(rmax, 0);
  for (const auto& s : snapshots) {
    if (!s.taken) continue;
    for (std::size_t i = 0; i < s.broken.size(); ++i) {
      p.broken[i] += s.broken[i];
      ++p.runs[i];
    }
  }
  for (std::size_t i = 0; i < rmax; ++i) {
    p.r.push_back(static_cast<double>(i + 1));
    const double M = static_cast<double>(p.runs[i]);
    const double d = M > 0 ? static_cast<double>(p.broken[i]) / M : std::numeric_limits<double>::quiet_NaN();
    p.d.push_back(d);
    p.se.push_back(M > 0 ? std::sqrt(d * (1.0 - d) / M) : std::numeric_limits<double>::quiet_NaN());
  }
  return p;
}

}  // namespace crackle::analysis
