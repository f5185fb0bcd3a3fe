#include <gtest/gtest.h>

#include <cmath>

#include "analysis/fit_models.hpp"
#include "analysis/special.hpp"

using namespace crackle::analysis;

// Reference values: docs/statistics.md §10.5 (mpmath, 16+ digits). The Euler–Maclaurin remainder is
// < 1e−13 relative for these arguments, so 1e−12 relative is the tolerance.
TEST(Special, HurwitzZetaAndDerivative) {
  struct Row { double s, q, z, dz; };
  const Row rows[] = {{1.9527274836937172, 7, 0.17609830731288707, -0.51495716619753294},
                      {2.5, 1, 1.3414872572509172, -0.38734195032620997},
                      {2.5833013428010525, 2, 0.3111322040965491, -0.34268872776904358},
                      {3, 10, 0.0055249174854010337, -0.015213323694964127}};
  for (const auto& r : rows) {
    EXPECT_NEAR(hurwitz_zeta(r.s, r.q), r.z, 1e-12 * r.z) << r.s;
    EXPECT_NEAR(hurwitz_zeta_ds(r.s, r.q), r.dz, 1e-12 * std::abs(r.dz)) << r.s;
  }
  // ζ(2,1) = π²/6 and the second derivative against a central difference of the first (h = 1e−4:
  // truncation ~h² ζ'''' ≈ 1e−8).
  EXPECT_NEAR(hurwitz_zeta(2.0, 1.0), M_PI * M_PI / 6.0, 1e-14);
  const double h = 1e-4;
  const double d2 = (hurwitz_zeta_ds(2.7, 3.0) - hurwitz_zeta_ds(2.7 - 2 * h, 3.0)) / (2 * h);
  EXPECT_NEAR(hurwitz_zeta_ds2(2.7 - h, 3.0), d2, 1e-7);
}

TEST(Special, IncompleteGammaWithNegativeFirstArgument) {
  EXPECT_NEAR(upper_gamma(-0.5, 1.0), 0.17814771178156069, 1e-13);
  EXPECT_NEAR(upper_gamma(-1.5, 0.01), 648.93004941255623, 1e-11 * 648.93);
  EXPECT_NEAR(upper_gamma(-1.0811656742583535, 0.029496243097325837), 37.328137436177786, 1e-11 * 37.33);
  // s > 0 against Γ(s)Q(s,x), and Γ(1, x) = e^{−x}, Γ(0, x) = E1(x) (E1(2) = 0.04890051070806112).
  EXPECT_NEAR(upper_gamma(1.0, 3.0), std::exp(-3.0), 1e-15);
  EXPECT_NEAR(upper_gamma(0.0, 2.0), 0.04890051070806112, 1e-14);
  EXPECT_NEAR(upper_gamma(0.0, 0.5), 0.5597735947761608, 1e-14);
  EXPECT_NEAR(gamma_q(2.5, 1.0) * std::tgamma(2.5), upper_gamma(2.5, 1.0), 1e-13);
}

TEST(Special, DigammaTrigamma) {
  EXPECT_NEAR(digamma(1.0), -0.5772156649015329, 1e-14);
  EXPECT_NEAR(trigamma(1.0), M_PI * M_PI / 6.0, 1e-13);
  EXPECT_NEAR(digamma(0.5), -1.9635100260214235, 1e-14);
  EXPECT_NEAR(trigamma(0.5), M_PI * M_PI / 2.0, 1e-12);
}

// Normalisers of the paper's f form (docs/statistics.md §10.5–10.6).
TEST(Special, CutoffNormalisers) {
  EXPECT_NEAR(std::exp(log_norm_cutoff_int(1.9, 1000.0, 1.0, 7, 0)), 0.1967472396936514, 1e-13);
  EXPECT_NEAR(std::exp(log_norm_cutoff_int(1.3, 40.0, 1.5, 1, 200)), 2.65011614551057, 1e-12);
  EXPECT_NEAR(std::exp(log_norm_cutoff_cont(1.5, 1000.0, 0.5, 230.0)), 0.044617742573124, 1e-13);
  EXPECT_NEAR(std::exp(log_norm_cutoff_cont(0.8, 2000.0, 1.3, 230.0)), 6.58642291425787, 1e-11);
  EXPECT_NEAR(std::exp(log_norm_cutoff_cont(2.0, 5000.0, 1.0, 230.0)), 0.00364288144158134, 1e-15);
  EXPECT_NEAR(std::exp(log_norm_cutoff_int(1.8, 500.0, 0.7, 7, 0)), 0.238874550757708, 1e-12);
  EXPECT_NEAR(std::exp(log_norm_cutoff_int(0.8, 50.0, 1.3, 7, 0)), 2.9832917080542, 1e-11);
  EXPECT_NEAR(std::exp(log_norm_cutoff_int(1.95, 1e4, 1.0, 7, 0)), 0.176457264694804, 1e-12);
}
