#include <gtest/gtest.h>

#include <algorithm>

#include "analysis/bursts.hpp"
#include "analysis/random.hpp"
#include "test_helpers.hpp"

using namespace crackle::analysis;
using test::ev;

namespace {
// t_corr = 10. Gaps: 5, 9 (same burst) | 16 | exactly 10 (new burst: the rule is strict "<") |
// 1, 0 (tie) | 59. y chosen so that burst 3 is incoherent: h = |10−30| + |30−11| = 39, h/Δ = 13.
std::vector<BreakEvent> hand_made() {
  return {ev(0, 0.0, 1, 1.0),  ev(5, 5.0, 2, 2.0),    ev(14, 14.0, 4, 4.0), ev(30, 30.0, 7, 7.0),
          ev(40, 40.0, 10, 10.0), ev(41, 41.0, 30, 30.0), ev(41, 41.0, 11, 11.0), ev(100, 100.0, 50, 50.0)};
}
}  // namespace

TEST(Bursts, SplitsByStrictCorrelationTime) {
  auto e = hand_made();
  std::reverse(e.begin(), e.end());  // input order must not matter except for exact ties
  std::swap(e[1], e[2]);             // keep the tie (41, rank 30) before (41, rank 11) in log order
  const auto b = find_bursts(e, 10.0);
  ASSERT_EQ(b.size(), 4u);
  EXPECT_EQ(b[0].size, 3u);
  EXPECT_EQ(b[1].size, 1u);
  EXPECT_EQ(b[2].size, 3u);
  EXPECT_EQ(b[3].size, 1u);
  EXPECT_EQ(b[0].t_start, 0.0);
  EXPECT_EQ(b[0].t_end, 14.0);
  EXPECT_EQ(b[2].step_start, 40u);
  EXPECT_EQ(b[2].step_end, 41u);
  EXPECT_DOUBLE_EQ(b[0].h, 3.0);
  EXPECT_DOUBLE_EQ(b[2].h, 39.0);
  EXPECT_EQ(b[1].h, 0.0);
  EXPECT_EQ(b[2].y_min, 10.0);
  EXPECT_EQ(b[2].y_max, 30.0);
}

TEST(Bursts, CoherenceFilterAndFraction) {
  const auto b = find_bursts(hand_made(), 10.0);
  const auto keep = coherence_mask(b, 2.0);
  EXPECT_EQ(keep, (std::vector<bool>{true, true, false, true}));
  EXPECT_DOUBLE_EQ(fraction_removed(keep), 0.25);
  // c large enough keeps everything; h/Δ = 13 sits exactly at c = 13 and passes (strict ">").
  EXPECT_DOUBLE_EQ(fraction_removed(coherence_mask(b, 13.0)), 0.0);
  EXPECT_EQ(burst_sizes(b, keep), (std::vector<std::int64_t>{3, 1, 1}));
  EXPECT_EQ(apply_mask(b, keep).size(), 3u);
}

TEST(Bursts, WaitingTimes) {
  const auto b = find_bursts(hand_made(), 10.0);
  const auto keep = coherence_mask(b, 2.0);
  EXPECT_EQ(waiting_times(b), (std::vector<double>{16.0, 10.0, 59.0}));
  EXPECT_EQ(waiting_times(b, WaitingRule::start_to_start), (std::vector<double>{30.0, 10.0, 60.0}));
  EXPECT_EQ(waiting_times(b, WaitingRule::end_to_start, keep), (std::vector<double>{16.0, 70.0}));
  EXPECT_EQ(waiting_times(b, WaitingRule::start_to_start, keep), (std::vector<double>{30.0, 70.0}));
  EXPECT_TRUE(waiting_times(find_bursts({ev(1, 1.0, 0)}, 10.0)).empty());
}

TEST(Bursts, TimeSeries) {
  const auto b = find_bursts(hand_made(), 10.0);
  const auto ts = burst_time_series(b, coherence_mask(b));
  ASSERT_EQ(ts.size(), 4u);
  EXPECT_EQ(ts[3].t_start, 100.0);
  EXPECT_EQ(ts[2].size, 3u);
  EXPECT_FALSE(ts[2].kept);
}

// A renewal process with known sizes: intra-burst gaps < t_corr, inter-burst gaps > t_corr; the
// splitter must reconstruct every size and every waiting time exactly (docs/statistics.md §10.7).
TEST(Bursts, ReconstructsSyntheticRenewalProcess) {
  Rng rng(7);
  std::vector<BreakEvent> e;
  std::vector<std::size_t> sizes;
  std::vector<double> waits;
  double t = 0.0;
  std::uint64_t step = 0;
  for (int k = 0; k < 500; ++k) {
    const std::size_t s = 1 + rng.index(20);
    sizes.push_back(s);
    for (std::size_t j = 0; j < s; ++j) {
      if (j) { const auto g = 1 + rng.index(9); t += static_cast<double>(g); step += g; }  // gaps 1..9 < 10
      e.push_back(ev(step, t, 0, 0.0));
    }
    const auto w = 10 + rng.index(500);  // ≥ t_corr
    waits.push_back(static_cast<double>(w));
    t += static_cast<double>(w);
    step += w;
  }
  waits.pop_back();
  const auto b = find_bursts(e, 10.0);
  ASSERT_EQ(b.size(), sizes.size());
  for (std::size_t k = 0; k < b.size(); ++k) EXPECT_EQ(b[k].size, sizes[k]);
  EXPECT_EQ(waiting_times(b), waits);
}
