#include <gtest/gtest.h>

#include <cmath>

#include "analysis/histogram.hpp"
#include "test_helpers.hpp"

using namespace crackle::analysis;

// docs/statistics.md §5 test vector (words, x_lo = 1, 5 bins per decade). Counts are exact
// integers; densities are count/(n·w) and are compared to the 8 printed digits (1e−8 relative).
TEST(Histogram, WordsLogBinsMatchTheReferenceVector) {
  const auto x = test::load_int("clauset2009/words.txt");
  ASSERT_EQ(x.size(), 18855u);
  const auto h = log_bins_int(x, 5, 1);
  const std::vector<double> edges{1, 2, 3, 4, 7, 10, 16, 26, 40, 64, 100, 159, 252};
  for (std::size_t k = 0; k < edges.size(); ++k) EXPECT_EQ(h.edges[k], edges[k]) << k;
  const std::vector<double> widths{1, 1, 1, 3, 3, 6, 10, 14, 24, 36, 59, 93};
  for (std::size_t k = 0; k < widths.size(); ++k) EXPECT_EQ(h.width[k], widths[k]) << k;
  const std::vector<long> counts{9161, 3085, 1629, 2022, 893, 795, 486, 270};
  const std::vector<double> dens{0.48586582, 0.16361708, 0.08639618, 0.03574649,
                                 0.01578715, 0.00702731, 0.00257757, 0.00102284};
  for (std::size_t k = 0; k < counts.size(); ++k) {
    EXPECT_EQ(h.counts[k], counts[k]) << k;
    EXPECT_NEAR(h.density[k], dens[k], 1e-8 + 1e-7 * dens[k]) << k;
  }
  // The last edge is max + 1 = 14087, and Σ p_k w_k = 1 over all bins (every sample is binned).
  EXPECT_EQ(h.edges.back(), 14087.0);
  double s = 0.0;
  for (std::size_t k = 0; k < h.size(); ++k) s += h.density[k] * h.width[k];
  EXPECT_NEAR(s, 1.0, 1e-12);
  EXPECT_NEAR(h.error[0], std::sqrt(9161.0) / 18855.0, 1e-15);
}

TEST(Histogram, IntegerBinsRespectTheSupportAndNormaliseByAllSamples) {
  // support 1..200: last edge 201; a sample outside (0) counts in n_total only.
  std::vector<std::int64_t> x{0, 1, 1, 2, 5, 150, 200};
  const auto h = log_bins_int(x, 5, 1, 200);
  EXPECT_EQ(h.edges.back(), 201.0);
  EXPECT_EQ(h.n_total, 7u);
  long total = 0;
  for (const long c : h.counts) total += c;
  EXPECT_EQ(total, 6);
  EXPECT_DOUBLE_EQ(h.density[0], 2.0 / 7.0);
  const auto lin = linear_bins_int(x, 1, 1, 5);
  EXPECT_EQ(lin.counts, (std::vector<long>{2, 1, 0, 0, 1}));
}

TEST(Histogram, ContinuousLogAndLinearBins) {
  std::vector<double> x{1.0, 1.5, 2.0, 9.99, 10.0, 55.0};
  const auto h = log_bins(x, 1, 1.0);  // edges 1, 10, 100
  ASSERT_EQ(h.size(), 2u);
  EXPECT_EQ(h.counts, (std::vector<long>{4, 2}));
  EXPECT_NEAR(h.density[0], 4.0 / (6.0 * 9.0), 1e-15);
  EXPECT_NEAR(h.center[1], std::sqrt(1000.0), 1e-12);
  const auto l = linear_bins(x, 2, 0.0, 60.0);
  EXPECT_EQ(l.counts, (std::vector<long>{5, 1}));
  const auto l2 = linear_bins({0.0, 1.0}, 2, 0.0, 1.0);  // hi itself falls in the last bin
  EXPECT_EQ(l2.counts, (std::vector<long>{1, 1}));
}
