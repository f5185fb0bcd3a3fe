// The five laws of `crackle fit` (src/analysis/fit/models.hpp): normalisations against the mpmath
// values of docs/statistics.md §10.5–10.6 and against long direct sums, CDFs against numerical
// integration, and the samplers by a KS test against the CDF they invert.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/fit/dataset.hpp"
#include "analysis/fit/models.hpp"

using namespace crackle::analysis;
using namespace crackle::analysis::fit;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Σ_{k=a}^{b} e^{h(k)} summed term by term (long double), the reference for Euler–Maclaurin.
double direct_log_sum(const Model& m, double a, double b) {
  long double s = 0.0L;
  const double ref = m.h(a);
  for (double k = a; k <= b; k += 1.0) s += std::exp(static_cast<long double>(m.h(k) - ref));
  return static_cast<double>(std::log(s)) + ref;
}
}  // namespace

TEST(FitModels, DiscreteNormalisationsMatchMpmath) {
  // §10.5: Σ_{k≥7} k^−1.9 e^−0.001k (mpmath nsum with exact tail).
  const Model tpl(Family::exp_cutoff, {true, 7.0, kInf}, {1.9, 1e-3});
  EXPECT_NEAR(std::exp(tpl.log_norm()), 0.1967472396936514, 1e-13);
  // §10.6, words x_min = 7, Z of the stretched cutoff (direct sums in the doc).
  const std::array<std::array<double, 4>, 3> words = {{{1.8, 500, 0.7, 0.238874550757708},
                                                       {0.8, 50, 1.3, 2.9832917080542},
                                                       {1.95, 1e4, 1.0, 0.176457264694804}}};
  for (const auto& w : words) {
    const Model m(Family::stretched_cutoff, {true, 7.0, kInf}, {w[0], w[1], w[2]});
    EXPECT_NEAR(std::exp(m.log_norm()) / w[3], 1.0, 1e-12) << w[0] << " " << w[1] << " " << w[2];
  }
  // §10.6: finite support {1..200}.
  const Model fin(Family::stretched_cutoff, {true, 1.0, 200.0}, {1.3, 40.0, 1.5});
  EXPECT_NEAR(std::exp(fin.log_norm()), 2.65011614551057, 1e-12);
  // The unbounded discrete power law is ζ(α, x_min) (§10.5).
  const Model pl(Family::power_law, {true, 7.0, kInf}, {1.9527274836937172});
  EXPECT_NEAR(std::exp(pl.log_norm()), 0.17609830731288707, 1e-14);
}

TEST(FitModels, EulerMaclaurinAgreesWithLongDirectSums) {
  // Bounded supports long enough to use Euler–Maclaurin at both ends, every family but the ones
  // with closed forms; the reference sums every term.
  const std::vector<std::pair<Family, std::vector<double>>> cases = {
      {Family::power_law, {0.7}},
      {Family::power_law, {2.5}},
      {Family::exp_cutoff, {1.5, 1e-4}},
      {Family::exp_cutoff, {-0.5, 3e-3}},
      {Family::stretched_cutoff, {1.2, 3000.0, 0.6}},
      {Family::stretched_cutoff, {0.5, 2e4, 2.0}},
      {Family::lognormal, {2.0, 1.5}},
      {Family::lognormal, {8.0, 0.7}}};
  for (const auto& [f, p] : cases)
    for (const double a : {1.0, 13.0}) {
      const Model m(f, {true, a, 200000.0}, p);
      const double ref = direct_log_sum(m, a, 200000.0);
      EXPECT_NEAR(m.log_norm(), ref, 1e-12 * std::max(1.0, std::abs(ref)))
          << family_name(f) << " a=" << a;
      // CDF at an interior point: the direct partial sum.
      const double part = direct_log_sum(m, a, 5000.0);
      EXPECT_NEAR(m.cdf(5000.0), std::exp(part - m.log_norm()), 1e-12) << family_name(f);
    }
  // Unbounded: compare with a bounded support so long that the rest is below 1e-15.
  const Model lg(Family::lognormal, {true, 3.0, kInf}, {1.0, 1.0});
  EXPECT_NEAR(lg.log_norm(), direct_log_sum(lg, 3.0, 300000.0), 1e-13);
  const Model st(Family::stretched_cutoff, {true, 2.0, kInf}, {1.5, 500.0, 0.8});
  EXPECT_NEAR(st.log_norm(), direct_log_sum(st, 2.0, 2.0e5), 1e-12);
}

TEST(FitModels, ContinuousMassesMatchQuadrature) {
  // §10.6 blackouts ×1e−3, x_min = 230: Z of the stretched cutoff by quadrature.
  const Model a(Family::stretched_cutoff, {false, 230.0, kInf}, {1.5, 1000.0, 0.5});
  EXPECT_NEAR(std::exp(a.log_norm()), 0.044617742573124, 1e-13);
  const Model b(Family::stretched_cutoff, {false, 230.0, kInf}, {2.0, 5000.0, 1.0});
  EXPECT_NEAR(std::exp(b.log_norm()), 0.00364288144158134, 1e-15);
  // Bounded supports: Simpson in ln x on [2, 500] for every family.
  const std::vector<std::pair<Family, std::vector<double>>> cases = {
      {Family::power_law, {0.6}},        {Family::power_law, {2.2}},
      {Family::exp_cutoff, {1.4, 0.01}}, {Family::stretched_cutoff, {1.1, 80.0, 1.7}},
      {Family::lognormal, {-3.0, 1.2}},  {Family::lognormal, {3.0, 0.5}},
      {Family::exponential, {0.02}}};
  for (const auto& [f, p] : cases) {
    const Model m(f, {false, 2.0, 500.0}, p);
    const int M = 20000;
    const double u0 = std::log(2.0), hu = (std::log(500.0) - u0) / M;
    double s = 0.0;
    for (int q = 0; q <= M; ++q) {
      const double x = std::exp(u0 + q * hu);
      s += (q == 0 || q == M ? 1.0 : (q % 2 ? 4.0 : 2.0)) * x * std::exp(m.h(x));
    }
    s *= hu / 3.0;
    EXPECT_NEAR(m.log_norm(), std::log(s), 1e-10) << family_name(f);
  }
  // Lognormal far in its upper tail: ln erfc without underflow (z ≈ 40).
  const Model far(Family::lognormal, {false, 1e25, kInf}, {0.0, 1.0});
  EXPECT_TRUE(std::isfinite(far.log_norm()));
  EXPECT_NEAR(far.cdf(1.01e25), 1.0 - std::exp(far.log_mass(1.01e25, kInf) - far.log_norm()),
              1e-12);
}

TEST(FitModels, SamplersPassAKsTestAgainstTheirCdf) {
  // 20000 draws; the KS distance of an exact sampler exceeds 1.63/√n with probability 1 %
  // (continuous; discrete KS is conservative). Fixed seeds, so the test is deterministic.
  const std::vector<std::tuple<Family, bool, double, double, std::vector<double>>> cases = {
      {Family::power_law, true, 3.0, kInf, {2.3}},
      {Family::power_law, true, 1.0, 400.0, {0.8}},
      {Family::power_law, false, 1.5, kInf, {2.6}},
      {Family::exp_cutoff, true, 2.0, kInf, {1.6, 2e-3}},
      {Family::exp_cutoff, false, 1.0, kInf, {0.6, 0.05}},
      {Family::stretched_cutoff, true, 1.0, kInf, {1.3, 40.0, 1.5}},
      {Family::stretched_cutoff, false, 10.0, kInf, {1.8, 5000.0, 0.5}},
      {Family::stretched_cutoff, true, 1.0, 1e7, {1.05, 2e6, 0.7}},  // mass beyond the 2^20 table
      {Family::lognormal, true, 5.0, kInf, {1.0, 2.0}},
      {Family::lognormal, false, 100.0, kInf, {2.0, 1.5}},
      {Family::exponential, true, 4.0, kInf, {0.3}},
      {Family::exponential, false, 4.0, 50.0, {0.1}}};
  std::uint64_t seed = 11;
  for (const auto& [f, disc, xmin, xmax, p] : cases) {
    const Model m(f, {disc, xmin, xmax}, p);
    ASSERT_TRUE(m.valid()) << family_name(f);
    const Sampler s(m);
    Rng rng(++seed);
    std::vector<double> x(20000);
    for (auto& v : x) v = s(rng);
    for (const double v : x) {
      ASSERT_GE(v, xmin);
      ASSERT_LE(v, xmax);
      if (disc) {
        ASSERT_EQ(v, std::floor(v));
      }
    }
    const Tail t = make_tail(x, m.support());
    EXPECT_LT(ks_distance(m, t), 1.63 / std::sqrt(20000.0))
        << family_name(f) << (disc ? " discrete" : " continuous");
  }
}
