// Time integrators for the grains' degrees of freedom q = (x, y, φ) per grain, stored flat
// (3 values per grain). Both schemes expose the state at which forces are evaluated
// (pos, vel) and take the generalized accelerations back.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "model/state_archive.hpp"

namespace crackle::physics {

/// Largest h = ω Δt for which the scheme is stable on the oscillator q̈ = -ω² q - 2ζω q̇:
/// the spectral radius of its one-step amplification matrix stays ≤ 1 (bisection, Eigen
/// eigenvalues). Undamped velocity Verlet gives exactly 2.
double stability_limit_h(const std::string& scheme, double gear_c0, double zeta = 0.0);

/// Spectral radius of the one-step amplification matrix at h = ω Δt (> 1: unstable).
double amplification_radius(const std::string& scheme, double gear_c0, double zeta, double h);

class Integrator {
 public:
  virtual ~Integrator() = default;
  /// Advance to the predicted state at t + Δt; pos/vel hold where forces are evaluated.
  virtual void predict(std::vector<double>& pos, std::vector<double>& vel) = 0;
  /// Correct with the accelerations at the predicted state; pos/vel become the new state.
  virtual void correct(const std::vector<double>& acc, std::vector<double>& pos,
                       std::vector<double>& vel) = 0;
  /// Overwrite degree of freedom k with its value, rate and acceleration (higher Gear
  /// derivatives are set to zero).
  virtual void set_dof(std::size_t k, double q, double qdot, double qddot = 0.0) = 0;
  /// Its history (Gear's scaled derivatives, Verlet's x, v, a) into or out of a checkpoint.
  virtual void state(model::StateArchive& ar) = 0;
};

/// 6-value Gear predictor–corrector ("5th order", model-brief §3): r_k = Δt^k/k! q^(k),
/// k = 0..5; predictor r^P = P r (Pascal matrix); Δ = a Δt²/2 - r_2^P; r_k = r_k^P + c_k Δ with
/// c = (c0, 251/360, 1, 11/18, 1/6, 1/60). c0 = 3/16 for position-only forces; 3/20 is
/// recommended by Allen & Tildesley for velocity-dependent (damped) forces.
std::unique_ptr<Integrator> make_gear(double dt, double c0, const std::vector<double>& pos,
                                      const std::vector<double>& vel);

/// Velocity Verlet; forces are evaluated at v(t) + a(t) Δt as the velocity estimate.
std::unique_ptr<Integrator> make_verlet(double dt, const std::vector<double>& pos,
                                        const std::vector<double>& vel);

}  // namespace crackle::physics
