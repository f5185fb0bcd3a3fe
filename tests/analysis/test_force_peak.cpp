#include <gtest/gtest.h>

#include "analysis/force_peak.hpp"
#include "test_helpers.hpp"

using namespace crackle::analysis;

TEST(ForcePeak, MovingAverageShrinksSymmetricallyAtTheEnds) {
  const auto s = moving_average({1, 2, 3, 4, 100}, 3);
  ASSERT_EQ(s.size(), 5u);
  EXPECT_DOUBLE_EQ(s[0], 1.0);
  EXPECT_DOUBLE_EQ(s[1], 2.0);
  EXPECT_DOUBLE_EQ(s[2], 3.0);
  EXPECT_DOUBLE_EQ(s[3], 107.0 / 3.0);
  EXPECT_DOUBLE_EQ(s[4], 100.0);
  EXPECT_EQ(auto_window(1001), 11u);
  EXPECT_EQ(auto_window(10), 1u);
}

// A parabola peaked at sample 600, alternating noise (+0.05 on odd samples, −0.05 on even ones) and
// a spike of +1 at sample 300 that is the raw maximum. The smoothed peak must be at 600: the spike
// is diluted to 1/11, and an 11-wide window centred on an even sample holds 6 odd samples and 5
// even ones (net +0.05/11), while one centred on an odd sample nets −0.05/11; the parabola changes
// by only (1/400)² between neighbours.
TEST(ForcePeak, SmoothingFindsTheTruePeakAndDamage) {
  std::vector<ForceSample> f;
  for (int i = 0; i <= 1000; ++i) {
    const double x = (i - 600) / 400.0;
    double v = 1.0 - x * x + (i % 2 ? 0.05 : -0.05);
    if (i == 300) v += 1.0;
    f.push_back({static_cast<std::uint64_t>(10 * i), 0.5 * i, 0.001 * i, v, 0.0});
  }
  const auto raw = force_peak(f, 1);
  EXPECT_EQ(raw.index, 300u);
  const auto p = force_peak(f);  // auto window = 11
  EXPECT_EQ(p.window, 11u);
  EXPECT_EQ(p.index, 600u);
  EXPECT_EQ(p.t, 300.0);
  EXPECT_EQ(p.step, 6000u);
  std::vector<BreakEvent> e{test::ev(1, 100.0, 0), test::ev(2, 200.0, 1), test::ev(3, 300.0, 2), test::ev(4, 301.0, 3)};
  EXPECT_DOUBLE_EQ(damage_at(e, p.t, 10), 0.3);  // t ≤ t_peak counts
}

// Quasi-static series (docs/model.md #32): the equilibria rise to 0.4, an avalanche drops the force
// to 0.1 (below half the peak), and the broken halves then carry a rising force up to 0.9. The
// constitutive peak is the 0.4 before the drop; a dynamic sample that dips to 0 inside the
// avalanche is not a candidate and does not end the scan.
TEST(ForcePeak, ThePeakIsTheLargestForceBeforeTheFirstSuddenDrop) {
  std::vector<ForceSample> f;
  auto add = [&](double t, double v, bool eq) {
    ForceSample s{static_cast<std::uint64_t>(t), t, 0.01 * t, v, 0.0};
    s.equilibrium = eq;
    f.push_back(s);
  };
  add(0, 0.0, true);
  add(1, 0.2, true);
  add(2, 0.4, true);
  add(3, 0.0, false);  // ringing inside the avalanche
  add(4, 0.3, true);   // a drop of 25 %: not sudden enough at drop = 0.5
  add(5, 0.35, true);
  add(6, 0.1, true);   // below 0.5 × 0.4: the peak was at t = 2
  add(7, 0.5, true);
  add(8, 0.9, true);
  const auto p = force_peak(f, 0, ForceSignal::elastic, 0.5);
  EXPECT_EQ(p.index, 2u);
  EXPECT_DOUBLE_EQ(p.force, 0.4);
  EXPECT_TRUE(p.dropped);
  EXPECT_DOUBLE_EQ(p.force_after, 0.9);
  // drop = 1: the largest equilibrium force of the run.
  const auto all = force_peak(f, 0, ForceSignal::elastic, 1.0);
  EXPECT_EQ(all.index, 8u);
  EXPECT_FALSE(all.dropped);
  // drop = 0.8: 0.1 ≥ 0.2 × 0.4, no drop counts, the largest force again.
  EXPECT_EQ(force_peak(f, 0, ForceSignal::elastic, 0.8).index, 8u);
  // drop = 0.2: the 25 % drop at t = 4 ends the scan.
  EXPECT_EQ(force_peak(f, 0, ForceSignal::elastic, 0.2).index, 2u);
  EXPECT_THROW(force_peak(f, 0, ForceSignal::elastic, 0.0), std::invalid_argument);
  EXPECT_THROW(force_peak(f, 0, ForceSignal::elastic, 1.5), std::invalid_argument);
}

// The same rule on a dynamic (smoothed) series: a triangle to 1 at sample 100, a fall to 0.2 and a
// second, higher rise to 2 (a post-failure jam).
TEST(ForcePeak, TheDropRuleAppliesToTheSmoothedDynamicCurve) {
  std::vector<ForceSample> f;
  for (int i = 0; i <= 400; ++i) {
    const double v = i <= 100 ? 0.01 * i : i <= 150 ? 1.0 - 0.016 * (i - 100) : 0.2 + 0.0072 * (i - 150);
    f.push_back({static_cast<std::uint64_t>(i), 1.0 * i, 0.01 * i, v, 0.0});
  }
  const auto p = force_peak(f, 1, ForceSignal::elastic, 0.5);
  EXPECT_EQ(p.index, 100u);
  EXPECT_TRUE(p.dropped);
  EXPECT_NEAR(p.force_after, 2.0, 1e-12);
  EXPECT_EQ(force_peak(f, 1, ForceSignal::elastic, 1.0).index, 400u);
}

// The avalanche rule (docs/model.md #33) on a quasi-static series of 10 weak-line beams. Break
// points (equilibria at a new, larger δ) at t = 1, 3, 6; the avalanche from t = 1 breaks 1 beam,
// the one from t = 3 breaks 2 before a relaxation at t = 4 and 1 more after it (a restart at the
// same δ, t = 5: 3 in all), the one from t = 6 breaks 1. The force never falls below half its
// maximum: the halves jam and carry more (0.9) after the crack ran.
struct QuasiStaticSeries {
  std::vector<ForceSample> f;
  std::vector<BreakEvent> e;
};
QuasiStaticSeries quasi_static_series() {
  QuasiStaticSeries q;
  auto add = [&](double t, double d, double v, bool eq) {
    ForceSample s{static_cast<std::uint64_t>(t), t, d, v, 0.0};
    s.equilibrium = eq;
    q.f.push_back(s);
  };
  add(0, 0.0, 0.0, true);
  add(1, 1.0, 0.4, true);   // break point 1
  add(2, 1.0, 0.38, true);  // relaxed
  add(3, 2.0, 0.5, true);   // break point 2: the crack runs from here
  add(3.5, 2.0, 0.1, false);
  add(4, 2.0, 0.45, true);  // relaxed: a beam is still above 1, the avalanche restarts
  add(5, 2.0, 0.3, true);   // relaxed (a 40 % drop: not below half)
  add(6, 3.0, 0.9, true);   // break point 3: the jammed halves
  add(7, 3.0, 0.85, true);
  q.e = {test::ev(1, 1.5, 0), test::ev(2, 3.2, 1), test::ev(3, 3.7, 2), test::ev(4, 4.5, 3), test::ev(5, 6.5, 4)};
  return q;
}

TEST(ForcePeak, TheScanEndsAtTheFirstAvalancheThatCutsAFractionOfTheWeakLine) {
  const auto [f, e] = quasi_static_series();
  const auto big = first_large_avalanche(f, e, 10, 0.3);
  ASSERT_TRUE(big.has_value());
  EXPECT_DOUBLE_EQ(big->t, 3.0);
  EXPECT_EQ(big->breaks, 3u);
  const auto p = run_force_peak(f, e, 10, 0, 0.5, 0.3);
  EXPECT_EQ(p.index, 3u);  // the break point itself is the last candidate
  EXPECT_DOUBLE_EQ(p.force, 0.5);
  EXPECT_TRUE(p.cut);
  EXPECT_EQ(p.cut_breaks, 3u);
  EXPECT_FALSE(p.dropped);
  EXPECT_DOUBLE_EQ(damage_at(e, p.t, 10), 0.1);
  // 3 of 10 is below 0.4: no avalanche is that large, and without the rule the jam is the peak.
  EXPECT_FALSE(first_large_avalanche(f, e, 10, 0.4).has_value());
  EXPECT_EQ(run_force_peak(f, e, 10, 0, 0.5, 0.4).index, 7u);
  EXPECT_EQ(run_force_peak(f, e, 10, 0, 0.5, 0.0).index, 7u);  // 0: the rule is off
  // 0.1: one beam is enough; the first avalanche, from t = 1, is the large one.
  EXPECT_DOUBLE_EQ(first_large_avalanche(f, e, 10, 0.1)->t, 1.0);
  EXPECT_EQ(run_force_peak(f, e, 10, 0, 0.5, 0.1).index, 1u);
  // A dynamic series (no equilibria) has no avalanches of one load advance: the rule does not apply.
  std::vector<ForceSample> dyn = f;
  for (auto& s : dyn) s.equilibrium = false;
  EXPECT_FALSE(first_large_avalanche(dyn, e, 10, 0.1).has_value());
  EXPECT_THROW(first_large_avalanche(f, e, 10, 1.5), std::invalid_argument);
  EXPECT_THROW(first_large_avalanche(f, e, 0, 0.2), std::invalid_argument);
}

// The quasi-static avalanches of the same series: one per load advance (1, 3 and 1 beams from the
// break points at t = 1, 3 and 6; the restart at t = 4 stays in the second), in order and with
// no time window: the breaks at t = 3.2 and 4.5 are 1.3 apart and still one avalanche. A load
// advance that breaks nothing (the last one, to δ = 4) is not listed; a dynamic series has none.
TEST(ForcePeak, AQuasiStaticAvalancheIsEveryBreakOfOneLoadAdvance) {
  auto [f, e] = quasi_static_series();
  ForceSample last{8, 8.0, 4.0, 0.95, 0.0};
  last.equilibrium = true;
  f.push_back(last);
  const auto a = quasi_static_avalanches(f, e);
  ASSERT_EQ(a.size(), 3u);
  EXPECT_DOUBLE_EQ(a[0].t, 1.0);
  EXPECT_EQ(a[0].breaks, 1u);
  EXPECT_DOUBLE_EQ(a[1].t, 3.0);
  EXPECT_EQ(a[1].breaks, 3u);
  EXPECT_DOUBLE_EQ(a[2].t, 6.0);
  EXPECT_EQ(a[2].breaks, 1u);
  std::size_t total = 0;
  for (const auto& x : a) total += x.breaks;
  EXPECT_EQ(total, e.size());
  for (auto& s : f) s.equilibrium = false;
  EXPECT_TRUE(quasi_static_avalanches(f, e).empty());
}
