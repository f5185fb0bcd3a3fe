#include "analysis/force_peak.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace crackle::analysis {

std::vector<double> moving_average(const std::vector<double>& x, std::size_t w) {
  const std::size_t n = x.size();
  if (w % 2 == 0) ++w;
  const std::size_t h = (w - 1) / 2;
  std::vector<double> prefix(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + x[i];
  std::vector<double> s(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t hi = std::min({h, i, n - 1 - i});
    s[i] = (prefix[i + hi + 1] - prefix[i - hi]) / static_cast<double>(2 * hi + 1);
  }
  return s;
}

std::size_t auto_window(std::size_t n_samples) {
  const auto half = static_cast<std::size_t>(std::llround(static_cast<double>(n_samples) / 200.0));
  return 2 * half + 1;
}

ForcePeak force_peak(const std::vector<model::ForceSample>& samples, std::size_t w, ForceSignal signal, double drop,
                     double cut_t) {
  if (samples.empty()) throw std::invalid_argument("force_peak: empty force series");
  if (!(drop > 0.0 && drop <= 1.0)) throw std::invalid_argument("force_peak: drop must lie in (0, 1]");
  std::vector<double> f(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i)
    f[i] = samples[i].f_elastic + (signal == ForceSignal::total ? samples[i].f_damping : 0.0);
  ForcePeak p;
  std::vector<double> cand;  // the candidate force of each sample, NaN where it is none
  if (std::any_of(samples.begin(), samples.end(), [](const model::ForceSample& s) { return s.equilibrium; })) {
    // Quasi-static driving: the loading curve is the sequence of equilibria (no ringing, so no
    // smoothing); the avalanches' dynamic samples in between do not count (docs/model.md).
    cand.assign(samples.size(), std::numeric_limits<double>::quiet_NaN());
    for (std::size_t i = 0; i < samples.size(); ++i)
      if (samples[i].equilibrium) cand[i] = f[i];
    p.window = 1;
  } else {
    if (w == 0) w = auto_window(samples.size());
    if (w % 2 == 0) ++w;
    cand = moving_average(f, w);
    p.window = w;
  }
  bool first = true;
  for (std::size_t i = 0; i < cand.size(); ++i) {
    if (std::isnan(cand[i])) continue;
    if (samples[i].t > cut_t && !first) {
      p.cut = true;
      break;
    }
    if (drop < 1.0 && !first && p.force > 0.0 && cand[i] < (1.0 - drop) * p.force) p.dropped = true;
    if (p.dropped) {
      p.force_after = std::max(p.force_after, cand[i]);
      continue;
    }
    if (first || cand[i] > p.force) {
      p.index = i;
      p.force = cand[i];
      first = false;
    }
  }
  p.force_raw = f[p.index];
  p.t = samples[p.index].t;
  p.step = samples[p.index].step;
  p.deflection = samples[p.index].deflection;
  return p;
}

std::vector<Avalanche> quasi_static_avalanches(const std::vector<model::ForceSample>& samples,
                                               const std::vector<model::BreakEvent>& events) {
  // The break points: equilibria at a deflection beyond the previous equilibrium's.
  std::vector<double> starts, defl;
  double last_d = -std::numeric_limits<double>::infinity();
  for (const auto& s : samples) {
    if (!s.equilibrium) continue;
    if (s.deflection > last_d) {
      starts.push_back(s.t);
      defl.push_back(s.deflection);
    }
    last_d = std::max(last_d, s.deflection);
  }
  std::vector<Avalanche> out;
  std::size_t e = 0;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const double end = k + 1 < starts.size() ? starts[k + 1] : std::numeric_limits<double>::infinity();
    while (e < events.size() && events[e].t <= starts[k]) ++e;  // before this avalanche (none in a sorted log)
    std::size_t n = 0;
    while (e < events.size() && events[e].t <= end) {
      ++n;
      ++e;
    }
    if (n > 0) out.push_back(Avalanche{starts[k], n, defl[k]});
  }
  return out;
}

std::optional<LargeAvalanche> first_large_avalanche(const std::vector<model::ForceSample>& samples,
                                                    const std::vector<model::BreakEvent>& events,
                                                    std::size_t n_beams, double fraction) {
  if (!(fraction >= 0.0 && fraction <= 1.0)) throw std::invalid_argument("first_large_avalanche: fraction must lie in [0, 1]");
  if (n_beams == 0) throw std::invalid_argument("first_large_avalanche: n_beams must be > 0");
  if (fraction == 0.0) return std::nullopt;
  const double need = fraction * static_cast<double>(n_beams);
  for (const auto& a : quasi_static_avalanches(samples, events))
    if (static_cast<double>(a.breaks) >= need) return a;
  return std::nullopt;
}

ForcePeak run_force_peak(const std::vector<model::ForceSample>& samples, const std::vector<model::BreakEvent>& events,
                         std::size_t n_beams, std::size_t w, double drop, double avalanche) {
  const auto big = first_large_avalanche(samples, events, n_beams, avalanche);
  ForcePeak p = force_peak(samples, w, ForceSignal::elastic, drop, big ? big->t : std::numeric_limits<double>::infinity());
  if (p.cut) p.cut_breaks = big->breaks;
  return p;
}

double damage_at(const std::vector<model::BreakEvent>& events, double t_peak, std::size_t n_beams) {
  if (n_beams == 0) throw std::invalid_argument("damage_at: n_beams must be > 0");
  const auto k = std::count_if(events.begin(), events.end(), [&](const auto& e) { return e.t <= t_peak; });
  return static_cast<double>(k) / static_cast<double>(n_beams);
}

}  // namespace crackle::analysis
