// Overlap contact force (src/physics/contact_law.hpp, model-brief §4.2–4.4): action and
// reaction, torque balance, F_n ≥ 0, the Coulomb cap, no dissipation without relative motion.
#include "physics/contact_law.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace {

using namespace crackle::physics;
using crackle::geometry::cross;
using crackle::geometry::Overlap;
using crackle::geometry::Scratch;
using Poly = std::vector<Vec2>;
constexpr double pi = std::numbers::pi;

Poly random_convex(std::mt19937_64& rng, const Vec2& centre) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 4 + static_cast<int>(u(rng) * 5.0);
  std::vector<double> ang;
  for (int k = 0; k < n; ++k) ang.push_back(2.0 * pi * (k + 0.3 * u(rng)) / n);
  const double r = 0.4 + 0.2 * u(rng);
  Poly p;
  for (double a : ang) p.push_back(centre + r * Vec2(std::cos(a), std::sin(a)));
  return p;
}

struct Pair {
  Poly Pi, Pj;
  ContactBody i, j;
  ContactParams p;
};

Pair random_pair(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Pair c;
  const Vec2 o(5.0 * u(rng), 5.0 * u(rng));
  c.Pi = random_convex(rng, o);
  c.Pj = random_convex(rng, o + 0.8 * Vec2(std::cos(pi * u(rng)), std::sin(pi * u(rng))));
  c.i.R = crackle::geometry::mass_properties(c.Pi).centroid;
  c.j.R = crackle::geometry::mass_properties(c.Pj).centroid;
  const double vs = std::pow(10.0, 2.0 * u(rng));  // velocities over four decades
  c.i.v = vs * Vec2(u(rng), u(rng));
  c.j.v = vs * Vec2(u(rng), u(rng));
  c.i.omega = vs * u(rng);
  c.j.omega = vs * u(rng);
  c.i.mass = 1.0 + 0.5 * u(rng);
  c.j.mass = 1.0 + 0.5 * u(rng);
  c.p.stiffness = 100.0;
  c.p.min_length = 0.1;
  c.p.gamma_n = 0.5 * (1.0 + u(rng));
  c.p.gamma_t = 0.5 * (1.0 + u(rng));
  c.p.mu = 0.3 * (1.0 + u(rng));
  return c;
}

template <bool D, bool F>
void check_balance(const Overlap& o, const ContactBody& i, const ContactBody& j,
                   const ContactParams& p) {
  const ContactForce f = contact_force<D, F>(o, i, j, p);
  const double fn = f.fn_elastic + f.fn_damping;
  ASSERT_GE(fn, 0.0);
  ASSERT_NEAR(f.f_j.dot(o.normal), fn, 1e-12 * (std::abs(fn) + std::abs(f.ft)));
  ASSERT_LE(std::abs(f.ft), p.mu * fn * (1.0 + 1e-15));
  if constexpr (!F) {
    ASSERT_EQ(f.ft, 0.0);
  }
  if constexpr (!D) {
    ASSERT_EQ(f.fn_damping, 0.0);
  }
  // Torque about the origin: R_i × f_i + τ_i + R_j × f_j + τ_j = 0 with f_i = -f_j.
  const double tot = cross(i.R, -f.f_j) + f.tau_i + cross(j.R, f.f_j) + f.tau_j;
  const double scale = (i.R.norm() + j.R.norm() + 1.0) * f.f_j.norm();
  ASSERT_LE(std::abs(tot), 1e-13 * scale);
  // Both torques are those of the force at c_O.
  ASSERT_NEAR(f.tau_j, cross(o.centroid - j.R, f.f_j), 1e-14 * scale);
}

TEST(ContactLaw, BalanceNonNegativeNormalAndCoulombCap) {
  std::mt19937_64 rng(1);
  Scratch s;
  int used = 0, clipped = 0, capped = 0;
  for (int n = 0; n < 3000; ++n) {
    const Pair c = random_pair(rng);
    const Overlap o = crackle::geometry::overlap(c.Pi, c.Pj, c.i.R, c.j.R, 1e-10, s);
    if (!o.valid) continue;
    ++used;
    check_balance<false, false>(o, c.i, c.j, c.p);
    check_balance<true, false>(o, c.i, c.j, c.p);
    check_balance<false, true>(o, c.i, c.j, c.p);
    check_balance<true, true>(o, c.i, c.j, c.p);
    const ContactForce f = contact_force<true, true>(o, c.i, c.j, c.p);
    clipped += f.fn_elastic + f.fn_damping == 0.0;
    capped += std::abs(f.ft) == c.p.mu * (f.fn_elastic + f.fn_damping) && f.ft != 0.0;
  }
  EXPECT_GT(used, 1000);
  EXPECT_GT(clipped, 10);  // the cut-off F_n = max(0, ·) was exercised
  EXPECT_GT(capped, 10);   // and so was the Coulomb cap
}

// Exchanging i and j gives the same polygon O (other vertex order), the opposite normal and
// the opposite force: action equals reaction, independently of the argument order.
TEST(ContactLaw, SwappingBodiesReversesTheForce) {
  std::mt19937_64 rng(2);
  Scratch s;
  for (int n = 0; n < 3000; ++n) {
    const Pair c = random_pair(rng);
    const Overlap oij = crackle::geometry::overlap(c.Pi, c.Pj, c.i.R, c.j.R, 1e-10, s);
    const Overlap oji = crackle::geometry::overlap(c.Pj, c.Pi, c.j.R, c.i.R, 1e-10, s);
    ASSERT_EQ(oij.valid, oji.valid);
    if (!oij.valid || oij.n_crossings != 2) continue;
    ASSERT_NEAR(oij.area, oji.area, 1e-14);
    ASSERT_LT((oij.normal + oji.normal).norm(), 1e-9);
    const ContactForce a = contact_force<true, true>(oij, c.i, c.j, c.p);
    const ContactForce b = contact_force<true, true>(oji, c.j, c.i, c.p);
    const double scale = a.f_j.norm() + 1e-300;
    // Both forces are ≥ 0 clipped and capped, so compare only away from the cut-offs.
    ASSERT_LT((a.f_j + b.f_j).norm(), 1e-8 * scale + 1e-12) << n;
    ASSERT_NEAR(a.tau_i, b.tau_j, 1e-8 * scale + 1e-12);
    ASSERT_NEAR(a.tau_j, b.tau_i, 1e-8 * scale + 1e-12);
  }
}

TEST(ContactLaw, NoDissipationWithoutRelativeMotion) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Scratch s;
  int used = 0;
  for (int n = 0; n < 2000; ++n) {
    Pair c = random_pair(rng);
    const Overlap o = crackle::geometry::overlap(c.Pi, c.Pj, c.i.R, c.j.R, 1e-10, s);
    if (!o.valid) continue;
    ++used;
    // A common rigid motion: translation V and rotation Ω about any point.
    const Vec2 V(u(rng), u(rng)), pivot(u(rng), u(rng));
    const double W = u(rng);
    auto rigid = [&](const Vec2& R) -> Vec2 { return V + W * Vec2(-(R - pivot).y(), (R - pivot).x()); };
    c.i.v = rigid(c.i.R);
    c.j.v = rigid(c.j.R);
    c.i.omega = c.j.omega = W;
    const ContactForce f = contact_force<true, true>(o, c.i, c.j, c.p);
    const ContactForce e = contact_force<false, false>(o, c.i, c.j, c.p);
    ASSERT_LE(std::abs(f.fn_damping), 1e-12 * e.fn_elastic + 1e-14);
    ASSERT_LE(std::abs(f.ft), 1e-12 * e.fn_elastic + 1e-14);
  }
  EXPECT_GT(used, 500);
}

TEST(ContactLaw, ElasticMagnitudeDampingSignAndKinematicPlate) {
  // Unit square i and a plate j overlapping it by 0.1 from above.
  const Poly sq = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const Poly plate = {{-2, 0.9}, {3, 0.9}, {3, 5.9}, {-2, 5.9}};
  Scratch s;
  ContactBody i{{0.5, 0.5}, {0, 0}, 0.0, 2.0};
  ContactBody j{{0.5, 3.4}, {0, 0}, 0.0, std::numeric_limits<double>::infinity()};
  const Overlap o = crackle::geometry::overlap(sq, plate, i.R, j.R, 1e-10, s);
  ASSERT_TRUE(o.valid);
  ContactParams p;
  p.stiffness = 50.0;
  p.gamma_n = 0.3;
  p.gamma_t = 0.2;
  p.mu = 0.5;
  // r_i = 0.45, r_j = 2.45: l_c = 4 r_i r_j/(r_i + r_j).
  const double lc = 4.0 * 0.45 * 2.45 / (0.45 + 2.45);
  ContactForce f = contact_force<false, false>(o, i, j, p);
  EXPECT_NEAR(f.fn_elastic, 50.0 * 0.1 / lc, 1e-12);
  EXPECT_NEAR((f.f_j - Vec2(0, f.fn_elastic)).norm(), 0.0, 1e-12);
  // Plate moving down (approach) at 0.01: F_d = +γ_n sqrt(m_i k) 0.01 with m_eff = m_i.
  j.v = {0.0, -0.01};
  f = contact_force<true, false>(o, i, j, p);
  EXPECT_NEAR(f.fn_damping, 0.3 * std::sqrt(2.0 * 50.0) * 0.01, 1e-14);
  EXPECT_DOUBLE_EQ(effective_mass(2.0, 3.0), 1.2);
  // Plate sliding to the right, slowly: viscous friction opposes the sliding of j.
  j.v = {1e-3, 0.0};
  f = contact_force<false, true>(o, i, j, p);
  const Vec2 t(-o.normal.y(), o.normal.x());
  EXPECT_NEAR(f.ft * t.x(), -0.2 * std::sqrt(2.0 * 50.0) * 1e-3, 1e-14);
  // Fast: capped at μ F_n.
  j.v = {10.0, 0.0};
  f = contact_force<false, true>(o, i, j, p);
  EXPECT_NEAR(std::abs(f.ft), 0.5 * f.fn_elastic, 1e-14);
  EXPECT_LT(f.f_j.x(), 0.0);
  // Degenerate centroid positions: l_c is floored at min_length.
  Overlap o2 = o;
  o2.centroid = i.R;
  f = contact_force<false, false>(o2, i, j, p);
  EXPECT_NEAR(f.fn_elastic, 50.0 * 0.1 / p.min_length, 1e-12);
}

}  // namespace
