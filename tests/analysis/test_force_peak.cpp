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
