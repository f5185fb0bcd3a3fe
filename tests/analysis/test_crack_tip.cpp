#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "analysis/crack_tip.hpp"
#include "test_helpers.hpp"

using namespace crackle::analysis;
using test::ev;

namespace {
// N = 10. Order of breaks (rank): 0 3 2 1 7 4 6 5 9 8. Worked out by hand:
//  0: tip → CTJ 1 (tip 1)          3: nucleation, from FPZ top 0: 3, from tip 1: 2
//  2: internal                      1: tip → CTJ through 2, 3 → tip 4, l = 3
//  7: nucleation 7−3 = 4, 7−4 = 3   4: CTJ 1 (tip 5; crack length 0.5 → profile snapshot)
//  6: internal                      5: CTJ through 6, 7 → tip 8, l = 3
//  9: nucleation 9−7 = 2, 9−8 = 1   8: CTJ → tip 10, l = 2
std::vector<BreakEvent> sequence() {
  const std::uint32_t r[] = {0, 3, 2, 1, 7, 4, 6, 5, 9, 8};
  std::vector<BreakEvent> e;
  for (std::uint32_t i = 0; i < 10; ++i) e.push_back(ev(i, static_cast<double>(i), r[i], 0.5 + r[i]));
  return e;
}
}  // namespace

TEST(CrackTip, JumpsNucleationsAndProfile) {
  CrackTipOptions o;
  o.n_beams = 10;
  const auto h = replay_crack(sequence(), o);
  EXPECT_EQ(h.jump_lengths(), (std::vector<std::int64_t>{1, 3, 1, 3, 2}));
  ASSERT_EQ(h.nucleations.size(), 3u);
  EXPECT_EQ(h.nucleations[0].from_fpz, 3u);
  EXPECT_EQ(h.nucleations[0].from_tip, 2u);
  EXPECT_EQ(h.nucleations[1].from_fpz, 4u);
  EXPECT_EQ(h.nucleations[1].from_tip, 3u);
  EXPECT_EQ(h.nucleations[2].from_fpz, 2u);
  EXPECT_EQ(h.nucleations[2].from_tip, 1u);
  // Only the second one happens at crack length 0.4 ∈ [0.4, 0.6].
  EXPECT_EQ(h.nucleation_lengths(false), (std::vector<std::int64_t>{4}));
  EXPECT_EQ(h.nucleation_lengths(true), (std::vector<std::int64_t>{3}));
  ASSERT_TRUE(h.profile.taken);
  EXPECT_EQ(h.profile.tip, 5u);
  EXPECT_EQ(h.profile.broken, (std::vector<int>{0, 1, 0, 0}));
  EXPECT_EQ(h.final_tip, 10u);
  EXPECT_EQ(h.final_fpz_top, 9);

  o.window_lo = 0.0;
  o.window_hi = 1.0;
  const auto all = replay_crack(sequence(), o);
  EXPECT_EQ(all.nucleation_lengths(false), (std::vector<std::int64_t>{3, 4, 2}));
  EXPECT_EQ(all.nucleation_lengths(true), (std::vector<std::int64_t>{2, 3, 1}));
}

TEST(CrackTip, LengthsInLpWithHeights) {
  CrackTipOptions o;
  o.n_beams = 10;
  o.L_c = 10.0;
  for (int r = 0; r < 10; ++r) o.heights.push_back(0.5 + r);
  const auto h = replay_crack(sequence(), o);
  ASSERT_EQ(h.jumps.size(), 5u);
  EXPECT_DOUBLE_EQ(h.jumps[0].length_lp, 1.0);
  EXPECT_DOUBLE_EQ(h.jumps[4].length_lp, 10.0 - 8.5);  // height(N) = L_c
  EXPECT_DOUBLE_EQ(h.nucleations[0].from_fpz_lp, 3.0);
  // crack length = height(tip)/L_c: the snapshot is taken at tip 5 (5.5/10 ≥ 0.5), after break 4.
  EXPECT_EQ(h.profile.tip, 5u);
  EXPECT_DOUBLE_EQ(h.profile.r_lp[0], 1.0);
  // nucleation 2 happens at tip 4: 4.5/10 = 0.45 ∈ window
  EXPECT_TRUE(h.nucleations[1].in_window);
  EXPECT_FALSE(h.nucleations[0].in_window);
}

TEST(CrackTip, RejectsBadRanks) {
  CrackTipOptions o;
  o.n_beams = 10;
  EXPECT_THROW(replay_crack({ev(0, 0.0, 10)}, o), std::invalid_argument);
  EXPECT_THROW(replay_crack({ev(0, 0.0, 2), ev(1, 1.0, 2)}, o), std::invalid_argument);
}

TEST(CrackTip, AverageProfiles) {
  DamageSnapshot a, b;
  a.taken = b.taken = true;
  a.broken = {0, 1, 0, 0};
  b.broken = {1, 1};
  const auto p = average_damage_profiles({a, b, DamageSnapshot{}});
  ASSERT_EQ(p.d.size(), 4u);
  EXPECT_DOUBLE_EQ(p.d[0], 0.5);
  EXPECT_DOUBLE_EQ(p.d[1], 1.0);
  EXPECT_EQ(p.runs[2], 1);
  EXPECT_DOUBLE_EQ(p.se[0], 0.5 / std::sqrt(2.0));
}
