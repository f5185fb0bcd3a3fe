// Beam force law (src/physics/beam_law.hpp, model-brief §5): forces against the energy by
// finite differences, balance laws, rigid motions, the cantilever, Kelvin–Voigt damping.
#include "physics/beam_law.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <numbers>
#include <random>

namespace {

using crackle::physics::beam_force;
using crackle::physics::BeamRates;
using crackle::physics::BeamRest;
using crackle::physics::BeamResult;
using crackle::physics::Vec2;
using Vec6 = Eigen::Matrix<double, 6, 1>;

constexpr double pi = std::numbers::pi;

std::string fmt_g(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

Vec2 polar(double r, double a) { return {r * std::cos(a), r * std::sin(a)}; }
Vec2 zcross(const Vec2& a) { return {-a.y(), a.x()}; }

// Generalised coordinates q = (x_i, y_i, x_j, y_j, φ_i, φ_j) and the matching forces.
BeamResult eval(const Vec6& q, const BeamRest& b) {
  return beam_force<false>(q.segment<2>(0), q.segment<2>(2), q[4], q[5], b);
}
Vec6 generalized_force(const BeamResult& r) {
  Vec6 g;
  g << r.f_i, r.f_j, r.m_i, r.m_j;
  return g;
}

struct Config {
  Vec6 q;
  BeamRest b;
};

// Random beam near rest: stretch ±10 %, chord rotation and end rotations up to ±0.2 rad.
Config random_config(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.5, 1.5);
  Config c;
  c.b.l0 = pos(rng);
  c.b.angle0 = pi * u(rng);
  const double w = 0.3 + 0.5 * pos(rng);
  c.b.EA = 100.0 * pos(rng) * w;
  c.b.EI = 100.0 * pos(rng) * w * w * w / 12.0;
  const Vec2 xi(3.0 * u(rng), 3.0 * u(rng));
  const double beta = 0.2 * u(rng);
  const Vec2 xj = xi + polar(c.b.l0 * (1.0 + 0.1 * u(rng)), c.b.angle0 + beta);
  c.q << xi, xj, beta + 0.2 * u(rng), beta + 0.2 * u(rng);
  return c;
}

TEST(BeamLaw, ForcesAreMinusEnergyGradient) {
  std::mt19937_64 rng(12345);
  double worst = 0.0;
  for (int n = 0; n < 2000; ++n) {
    const Config c = random_config(rng);
    const Vec6 g = generalized_force(eval(c.q, c.b));
    Vec6 fd;
    const double h = 1e-5;
    for (int k = 0; k < 6; ++k) {
      Vec6 qp = c.q, qm = c.q;
      qp[k] += h;
      qm[k] -= h;
      fd[k] = -(eval(qp, c.b).energy - eval(qm, c.b).energy) / (2.0 * h);
    }
    const double err = (fd - g).norm() / g.norm();
    worst = std::max(worst, err);
    ASSERT_LT(err, 1e-6) << "config " << n << "\nanalytic " << g.transpose() << "\nfd "
                         << fd.transpose();
  }
  RecordProperty("worst_relative_error", fmt_g(worst));
}

TEST(BeamLaw, NewtonThirdLawAndTorqueBalance) {
  std::mt19937_64 rng(777);
  for (int n = 0; n < 1000; ++n) {
    const Config c = random_config(rng);
    const Vec2 xi = c.q.segment<2>(0), xj = c.q.segment<2>(2);
    const BeamResult r = eval(c.q, c.b);
    const double fs = r.f_j.norm() + std::abs(r.m_i) + std::abs(r.m_j);
    EXPECT_LE((r.f_i + r.f_j).norm(), 1e-12 * fs);
    const double torque = r.m_i + r.m_j + crackle::geometry::cross(xi, r.f_i) +
                          crackle::geometry::cross(xj, r.f_j);
    const double scale = std::abs(r.m_i) + std::abs(r.m_j) + (xi.norm() + xj.norm()) * r.f_j.norm();
    ASSERT_LE(std::abs(torque), 1e-12 * scale) << "config " << n;
  }
}

TEST(BeamLaw, RigidMotionIsForceFree) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 1000; ++n) {
    BeamRest b;
    b.l0 = 1.0 + 0.5 * u(rng);
    b.angle0 = pi * u(rng);
    b.EA = 50.0;
    b.EI = 2.0;
    const Vec2 xi0(u(rng), u(rng));
    const Vec2 xj0 = xi0 + polar(b.l0, b.angle0);
    // Rotation by α about a random pivot, then a translation. |α| up to 3π: a cluster that
    // turns past ±π must still carry no bending (Θ is wrapped, β is not).
    const double alpha = 3.0 * pi * u(rng);
    const Vec2 pivot(5.0 * u(rng), 5.0 * u(rng)), shift(5.0 * u(rng), 5.0 * u(rng));
    const Eigen::Rotation2Dd rot(alpha);
    const Vec2 xi = pivot + rot * (xi0 - pivot) + shift;
    const Vec2 xj = pivot + rot * (xj0 - pivot) + shift;
    const BeamResult r = beam_force<false>(xi, xj, alpha, alpha, b);
    ASSERT_LT(std::abs(r.eps), 1e-13) << n;
    ASSERT_LT(std::abs(r.theta1), 1e-13) << n << " alpha " << alpha;
    ASSERT_LT(std::abs(r.theta2), 1e-13) << n;
    // Round-off only: positions up to |x| ~ 10 carry ~1e-15 absolute error.
    ASSERT_LT(r.f_j.norm(), 1e-12 * (b.EA + b.EI / (b.l0 * b.l0)));
    ASSERT_LT(std::abs(r.m_i) + std::abs(r.m_j), 1e-12 * b.EI / b.l0);
    ASSERT_LT(r.energy, 1e-24 * b.EA);
  }
}

// Cantilever: i clamped (x_i, φ_i fixed), a transverse tip force P e0⊥ at j, no tip moment.
// Small-load Euler–Bernoulli: tip deflection P l³/(3EI), tip rotation P l²/(2EI), no axial
// displacement. Solved by Newton on the nonlinear law with a finite-difference stiffness.
TEST(BeamLaw, CantileverTipDeflection) {
  std::mt19937_64 rng(4242);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 50; ++n) {
    BeamRest b;
    b.l0 = 1.0 + 0.5 * u(rng);
    b.angle0 = pi * u(rng);
    b.EA = 40.0 * (1.5 + u(rng));
    b.EI = 0.5 * (1.5 + u(rng));
    const Vec2 xi(u(rng), u(rng));
    const Vec2 e0 = polar(1.0, b.angle0), e0p = zcross(e0);
    const Vec2 xj0 = xi + b.l0 * e0;
    const double L = b.l0;
    const double P = 1e-5 * 3.0 * b.EI / (L * L);  // deflection ≈ 1e-5 l0
    auto residual = [&](const Eigen::Vector3d& x) {
      const BeamResult r = beam_force<false>(xi, x.head<2>(), 0.0, x[2], b);
      const Vec2 f = r.f_j + P * e0p;
      return Eigen::Vector3d(f.x(), f.y(), r.m_j);
    };
    Eigen::Vector3d x(xj0.x(), xj0.y(), 0.0);
    for (int it = 0; it < 6; ++it) {
      Eigen::Matrix3d K;
      const double h = 1e-7 * L;
      for (int k = 0; k < 3; ++k) {
        Eigen::Vector3d xp = x, xm = x;
        xp[k] += h;
        xm[k] -= h;
        K.col(k) = (residual(xp) - residual(xm)) / (2.0 * h);
      }
      x -= K.partialPivLu().solve(residual(x));
    }
    const Vec2 dx = x.head<2>() - xj0;
    const double v = dx.dot(e0p), v_th = P * L * L * L / (3.0 * b.EI);
    const double phi_th = P * L * L / (2.0 * b.EI);
    EXPECT_NEAR(v / v_th, 1.0, 1e-6) << n;
    EXPECT_NEAR(x[2] / phi_th, 1.0, 1e-6) << n;
    // Axial tip displacement is second order: the chord turns by β ≈ v/L (arc, -v²/(2L)) and
    // the load gains an axial component P sin β (stretch P v/EA = 3EI v²/(EA L³)).
    const double u_ax = -v * v / (2.0 * L) + 3.0 * b.EI * v * v / (b.EA * L * L * L);
    EXPECT_NEAR(dx.dot(e0) / u_ax, 1.0, 1e-3) << n;
  }
}

TEST(BeamLaw, KelvinVoigtStretchRateAndRigidRotation) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 500; ++n) {
    Config c = random_config(rng);
    const Vec2 xi = c.q.segment<2>(0), xj = c.q.segment<2>(2);
    const double pi_ = c.q[4], pj = c.q[5];
    const Vec2 e = (xj - xi).normalized();
    const BeamResult el = beam_force<false>(xi, xj, pi_, pj, c.b);
    BeamRates rt;
    rt.eta = 0.05 * (1.5 + u(rng));

    // Pure stretch rate: the extra force on j is -η EA ε̇ e, with no moments.
    const double eps_dot = u(rng);
    rt.vi = Vec2(u(rng), u(rng));
    rt.vj = rt.vi + eps_dot * c.b.l0 * e;
    const BeamResult kv = beam_force<true>(xi, xj, pi_, pj, c.b, rt);
    const Vec2 df = kv.f_j - el.f_j;
    const Vec2 expect = -rt.eta * c.b.EA * eps_dot * e;
    ASSERT_LE((df - expect).norm(), 1e-12 * (el.f_j.norm() + expect.norm())) << n;
    ASSERT_NEAR(kv.m_i, el.m_i, 1e-12 * std::abs(el.m_i) + 1e-14);
    ASSERT_NEAR(kv.m_j, el.m_j, 1e-12 * std::abs(el.m_j) + 1e-14);
    ASSERT_EQ(kv.energy, el.energy);
    ASSERT_EQ(kv.eps, el.eps);

    // Rigid rotation at constant ω about a random point plus a translation: no damping.
    const double w = 3.0 * u(rng);
    const Vec2 pivot(u(rng), u(rng)), V(u(rng), u(rng));
    rt.vi = V + w * zcross(xi - pivot);
    rt.vj = V + w * zcross(xj - pivot);
    rt.omega_i = rt.omega_j = w;
    const BeamResult rr = beam_force<true>(xi, xj, pi_, pj, c.b, rt);
    const double fs = el.f_j.norm() + std::abs(el.m_i) + std::abs(el.m_j);
    ASSERT_LE((rr.f_j - el.f_j).norm(), 1e-12 * fs) << n;
    ASSERT_LE(std::abs(rr.m_i - el.m_i) + std::abs(rr.m_j - el.m_j), 1e-12 * fs) << n;
  }
}

TEST(BeamLaw, FailureIndex) {
  using crackle::model::BreakMode;
  using crackle::physics::failure_index;
  auto f = failure_index(0.02, 0.001, -0.003, 0.04, 0.01, true);
  EXPECT_DOUBLE_EQ(f.stretch, 0.25);
  EXPECT_DOUBLE_EQ(f.bend, 0.3);
  EXPECT_DOUBLE_EQ(f.value, 0.55);
  EXPECT_EQ(f.mode, BreakMode::bending);
  f = failure_index(-0.08, 0.0, 0.0, 0.04, 0.01, true);  // compression does not count
  EXPECT_EQ(f.value, 0.0);
  f = failure_index(-0.08, 0.0, 0.0, 0.04, 0.01, false);
  EXPECT_DOUBLE_EQ(f.value, 4.0);
  EXPECT_EQ(f.mode, BreakMode::stretching);
}

}  // namespace
