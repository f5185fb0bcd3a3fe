// The integrators on the harmonic oscillator: the stability limit from the amplification
// matrix agrees with direct integration, and the schemes have their order of accuracy.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "physics/integrator.hpp"

using namespace crackle::physics;

namespace {
/// Integrates q̈ = -q - 2ζ q̇ (ω = 1) for `steps` and returns the final energy ratio.
double run_oscillator(const std::string& scheme, double h, double zeta, int steps, double c0 = 0.15) {
  std::vector<double> pos{1.0}, vel{0.0}, acc{0.0};
  auto integ = scheme == "verlet" ? make_verlet(h, pos, vel) : make_gear(h, c0, pos, vel);
  integ->set_dof(0, 1.0, 0.0, -1.0);
  for (int k = 0; k < steps; ++k) {
    integ->predict(pos, vel);
    acc[0] = -pos[0] - 2.0 * zeta * vel[0];
    integ->correct(acc, pos, vel);
    if (!std::isfinite(pos[0])) return INFINITY;
  }
  return pos[0] * pos[0] + vel[0] * vel[0];
}
}  // namespace

TEST(Stability, VerletLimitIsTwo) { EXPECT_NEAR(stability_limit_h("verlet", 0.0), 2.0, 1e-9); }

TEST(Stability, MatrixLimitMatchesDirectIntegration) {
  for (const char* scheme : {"verlet", "gear5"}) {
    for (const double c0 : {0.15, 0.1875}) {
      for (const double zeta : {0.0, 0.1}) {
        const double h = stability_limit_h(scheme, c0, zeta);
        // Below the limit the amplitude stays bounded (Verlet's q² + q̇² oscillates by a factor
        // 1/(1 - h²/4) at most, ≈ 5 at 0.9 × 2). Above it, it grows like ρ^(2n) with ρ the
        // matrix's spectral radius: integrate for n = 20/ln ρ steps, expecting e^40, and ask
        // for e^20 to leave room for transients. This checks the matrix against the code.
        EXPECT_LT(run_oscillator(scheme, 0.9 * h, zeta, 50000, c0), 10.0) << scheme << " c0 " << c0 << " ζ " << zeta;
        const double rho = amplification_radius(scheme, c0, zeta, 1.3 * h);
        ASSERT_GT(rho, 1.0);
        const int n = static_cast<int>(std::min(2e7, 20.0 / std::log(rho)));
        EXPECT_GT(run_oscillator(scheme, 1.3 * h, zeta, n, c0), std::exp(20.0)) << scheme << " c0 " << c0 << " ζ " << zeta << " rho " << rho;
      }
    }
  }
}

TEST(Accuracy, PhaseErrorShrinksWithOrder) {
  // After one period 2π the exact solution returns to q = 1. Halving h divides the error by
  // 2^p with p the global order: 2 for Verlet; the 6-value Gear scheme is far more accurate.
  auto err = [](const std::string& s, double h) {
    std::vector<double> pos{1.0}, vel{0.0}, acc{0.0};
    auto integ = s == "verlet" ? make_verlet(h, pos, vel) : make_gear(h, 0.1875, pos, vel);
    integ->set_dof(0, 1.0, 0.0, -1.0);  // consistent start: q̈(0) = -q(0)
    const int n = static_cast<int>(std::lround(2.0 * std::numbers::pi / h));
    for (int k = 0; k < n; ++k) {
      integ->predict(pos, vel);
      acc[0] = -pos[0];
      integ->correct(acc, pos, vel);
    }
    return std::hypot(pos[0] - std::cos(n * h), vel[0] + std::sin(n * h));
  };
  const double h = 2.0 * std::numbers::pi / 200.0;
  const double rv = err("verlet", h) / err("verlet", h / 2);
  EXPECT_NEAR(rv, 4.0, 0.2);  // second order
  EXPECT_LT(err("gear5", h), 0.1 * err("verlet", h));
}
