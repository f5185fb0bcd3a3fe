// Mass properties of known polygons against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "geometry/polygon.hpp"

using crackle::geometry::mass_properties;
using crackle::geometry::Vec2;

TEST(MassProperties, UnitSquareFarFromOrigin) {
  // Square of side s: A = s², J = s⁴/6 about the centroid. Offset 1e6 checks the
  // centroid-relative evaluation (J_O - A|X|² would lose every digit here).
  const double s = 1.5;
  const Vec2 o{1e6, -2e6};
  std::vector<Vec2> sq = {o, o + Vec2{s, 0}, o + Vec2{s, s}, o + Vec2{0, s}};
  const auto mp = mass_properties(sq);
  EXPECT_NEAR(mp.area, s * s, 1e-9);
  EXPECT_NEAR(mp.centroid.x(), o.x() + s / 2, 1e-9);
  EXPECT_NEAR(mp.centroid.y(), o.y() + s / 2, 1e-9);
  EXPECT_NEAR(mp.polar_moment, std::pow(s, 4) / 6.0, 1e-8);
}

TEST(MassProperties, RightTriangle) {
  // Legs a, b: A = ab/2, centroid (a/3, b/3), J = A (a² + b²)/18.
  const double a = 3.0, b = 2.0;
  std::vector<Vec2> t = {{0, 0}, {a, 0}, {0, b}};
  const auto mp = mass_properties(t);
  EXPECT_NEAR(mp.area, a * b / 2, 1e-14);
  EXPECT_NEAR(mp.centroid.x(), a / 3, 1e-14);
  EXPECT_NEAR(mp.centroid.y(), b / 3, 1e-14);
  EXPECT_NEAR(mp.polar_moment, mp.area * (a * a + b * b) / 18.0, 1e-13);
}

TEST(MassProperties, RegularHexagon) {
  // Side s: A = 3√3 s²/2, J = 5√3 s⁴/8 about the centre.
  const double s = 0.7;
  std::vector<Vec2> h;
  for (int k = 0; k < 6; ++k) {
    const double a = k * std::numbers::pi / 3.0;
    h.emplace_back(2.0 + s * std::cos(a), 3.0 + s * std::sin(a));
  }
  const auto mp = mass_properties(h);
  EXPECT_NEAR(mp.area, 3 * std::sqrt(3.0) * s * s / 2, 1e-14);
  EXPECT_NEAR(mp.centroid.x(), 2.0, 1e-14);
  EXPECT_NEAR(mp.centroid.y(), 3.0, 1e-14);
  EXPECT_NEAR(mp.polar_moment, 5 * std::sqrt(3.0) * std::pow(s, 4) / 8, 1e-14);
}

TEST(MassProperties, ClockwiseGivesNegativeArea) {
  std::vector<Vec2> cw = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
  EXPECT_NEAR(mass_properties(cw).area, -1.0, 1e-15);
  EXPECT_FALSE(crackle::geometry::is_convex_ccw(cw));
}
