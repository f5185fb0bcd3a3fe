#include "analysis/bursts.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace crackle::analysis {

std::vector<model::BreakEvent> time_ordered(std::vector<model::BreakEvent> events) {
  std::stable_sort(events.begin(), events.end(), [](const model::BreakEvent& a, const model::BreakEvent& b) {
    if (a.t != b.t) return a.t < b.t;
    return a.step < b.step;
  });
  return events;
}

std::vector<Burst> find_bursts(const std::vector<model::BreakEvent>& events, double t_corr) {
  if (!(t_corr > 0.0)) throw std::invalid_argument("find_bursts: t_corr must be > 0");
  const auto ev = time_ordered(events);
  std::vector<Burst> out;
  for (std::size_t k = 0; k < ev.size(); ++k) {
    const auto& e = ev[k];
    if (k == 0 || !(e.t - ev[k - 1].t < t_corr)) {
      Burst b;
      b.t_start = e.t;
      b.step_start = e.step;
      b.y_first = b.y_min = b.y_max = e.y;
      b.first_event = k;
      out.push_back(b);
    } else {
      out.back().h += std::abs(e.y - ev[k - 1].y);
    }
    Burst& b = out.back();
    ++b.size;
    b.t_end = e.t;
    b.step_end = e.step;
    b.y_last = e.y;
    b.y_min = std::min(b.y_min, e.y);
    b.y_max = std::max(b.y_max, e.y);
  }
  return out;
}

std::vector<bool> coherence_mask(const std::vector<Burst>& bursts, double c, double l_p) {
  std::vector<bool> keep(bursts.size());
  for (std::size_t i = 0; i < bursts.size(); ++i) keep[i] = !(bursts[i].h_per_size() > c * l_p);
  return keep;
}

double fraction_removed(const std::vector<bool>& keep) {
  if (keep.empty()) return 0.0;
  const auto removed = std::count(keep.begin(), keep.end(), false);
  return static_cast<double>(removed) / static_cast<double>(keep.size());
}

namespace {
void check_mask(std::size_t n, const std::vector<bool>& keep) {
  if (!keep.empty() && keep.size() != n) throw std::invalid_argument("burst mask size differs from the burst list");
}
bool kept(const std::vector<bool>& keep, std::size_t i) { return keep.empty() || keep[i]; }
}  // namespace

std::vector<Burst> apply_mask(const std::vector<Burst>& bursts, const std::vector<bool>& keep) {
  check_mask(bursts.size(), keep);
  std::vector<Burst> out;
  for (std::size_t i = 0; i < bursts.size(); ++i)
    if (kept(keep, i)) out.push_back(bursts[i]);
  return out;
}

std::vector<std::int64_t> burst_sizes(const std::vector<Burst>& bursts, const std::vector<bool>& keep) {
  check_mask(bursts.size(), keep);
  std::vector<std::int64_t> out;
  for (std::size_t i = 0; i < bursts.size(); ++i)
    if (kept(keep, i)) out.push_back(static_cast<std::int64_t>(bursts[i].size));
  return out;
}

std::vector<double> waiting_times(const std::vector<Burst>& bursts, WaitingRule rule, const std::vector<bool>& keep) {
  check_mask(bursts.size(), keep);
  std::vector<double> out;
  const Burst* prev = nullptr;
  for (std::size_t i = 0; i < bursts.size(); ++i) {
    if (!kept(keep, i)) continue;
    if (prev) out.push_back(bursts[i].t_start - (rule == WaitingRule::end_to_start ? prev->t_end : prev->t_start));
    prev = &bursts[i];
  }
  return out;
}

std::vector<BurstPoint> burst_time_series(const std::vector<Burst>& bursts, const std::vector<bool>& keep) {
  check_mask(bursts.size(), keep);
  std::vector<BurstPoint> out;
  out.reserve(bursts.size());
  for (std::size_t i = 0; i < bursts.size(); ++i)
    out.push_back({bursts[i].t_start, bursts[i].step_start, bursts[i].size, kept(keep, i)});
  return out;
}

}  // namespace crackle::analysis
