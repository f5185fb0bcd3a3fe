// Co-rotational 2D Euler–Bernoulli beam between two polygon centres of mass, and the
// breaking rule. Source: model-brief §5 (kinematics, forces, energy, Kelvin–Voigt damping)
// and §6 (failure index).
#pragma once

#include "geometry/polygon.hpp"
#include "model/events.hpp"
#include "physics/fast_math.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace crackle::physics {

using geometry::Vec2;

/// Rest state and stiffness of one beam (model-brief §5.1).
struct BeamRest {
  double l0 = 1.0;      ///< rest length |R_j - R_i| at t = 0 [l_p]
  double angle0 = 0.0;  ///< polar angle of the rest chord e0 [rad]
  double EA = 1.0;      ///< axial stiffness E_b A_b = E_b w t
  double EI = 1.0;      ///< bending stiffness E_b I_b = E_b t w³/12
};

/// Velocities of the two ends (for Kelvin–Voigt damping, model-brief §5.5).
struct BeamRates {
  Vec2 vi{0.0, 0.0}, vj{0.0, 0.0};
  double omega_i = 0.0, omega_j = 0.0;
  double eta = 0.0;  ///< Kelvin–Voigt retardation time η [τ]
};

/// Forces and moments on the two polygons, the elastic deformation and its energy.
struct BeamResult {
  Vec2 f_i{0.0, 0.0}, f_j{0.0, 0.0};
  double m_i = 0.0, m_j = 0.0;
  double eps = 0.0, theta1 = 0.0, theta2 = 0.0;  ///< elastic ε, Θ1, Θ2
  double energy = 0.0;                           ///< elastic U_b
  double power = 0.0;                            ///< Kelvin–Voigt dissipation (0 without it)
};

/// Angle reduced to (-π, π]. Θ = φ - β is wrapped (not β alone) so that a bonded cluster that
/// turns rigidly past ±π (φ grows without bound, β = angle(d) - angle0 does not) keeps Θ = 0.
inline double wrap_angle(double a) {
  constexpr double pi = std::numbers::pi, two_pi = 2.0 * std::numbers::pi;
  if (a > pi || a <= -pi) a -= two_pi * std::floor((a + pi) / two_pi);
  if (a <= -pi) a += two_pi;  // floor rounding at the boundary
  return a;
}

/// Beam force law.
///
/// Kinematics (§5.2): d = x_j - x_i, l = |d|, e = d/l, e⊥ = ẑ×e; chord rotation
/// β = atan2(e0 × d, e0 · d) with e0 = (cos angle0, sin angle0) the rest chord direction, i.e.
/// the angle from e0 to d in (-π, π] (an argument near zero, so that the polynomial of
/// chord_atan2 applies and β carries no round-off of angle0); ε = (l - l0)/l0;
/// Θ1 = φ_i - β, Θ2 = φ_j - β, both wrapped to (-π, π] (grains start at φ = 0). Wrapping adds
/// a constant 2πk, so the gradient is unchanged.
///
/// Energy (§5.4): U = ½ EA l0 ε² + (2EI/l0)(Θ1² + Θ1Θ2 + Θ2²).
///
/// Forces are exactly -∂U/∂q. With ∂ε/∂x_j = e/l0, ∂β/∂x_j = e⊥/l, ∂Θk/∂β = -1,
/// ∂Θ1/∂φ_i = ∂Θ2/∂φ_j = 1 (and the opposite signs for x_i):
///   ∂U/∂φ_i = (EI/l0)(4Θ1 + 2Θ2)             ⇒ M_i = -(EI/l0)(4Θ1 + 2Θ2)
///   ∂U/∂φ_j = (EI/l0)(2Θ1 + 4Θ2)             ⇒ M_j = -(EI/l0)(2Θ1 + 4Θ2)
///   ∂U/∂x_j = EA ε e - (6EI/(l0 l))(Θ1+Θ2) e⊥ ⇒ f_j = -N e + Q e⊥, f_i = -f_j,
/// with N = EA ε (tension > 0) and Q = 6EI(Θ1 + Θ2)/(l0 l). Note l0·l, not l0²: that is the
/// exact gradient (§5.3 [CHOICE]). Torque balance about any point is then exact:
///   M_i + M_j + d × f_j = -(6EI/l0)(Θ1+Θ2) + l Q = 0.
///
/// Kelvin–Voigt (KelvinVoigt = true, §5.5): N, M, Q are evaluated at (ε + ηε̇, Θ1 + ηΘ̇1,
/// Θ2 + ηΘ̇2), with ε̇ = e·(v_j - v_i)/l0, β̇ = e⊥·(v_j - v_i)/l, Θ̇k = ω_k - β̇. A rigid motion
/// has ε̇ = Θ̇k = 0, so it is undamped. The reported ε, Θ and U are the elastic ones; `power`
/// is the dissipated power η ṡᵀ K ṡ with s = (ε, Θ1, Θ2) and K = diag(EA l0) ⊕ (EI/l0)[[4,2],[2,4]].
///
/// This overload takes the rest direction e0 precomputed (the World keeps it per beam).
template <bool KelvinVoigt>
inline BeamResult beam_force_e0(const Vec2& xi, const Vec2& xj, double phi_i, double phi_j,
                                const BeamRest& b, const Vec2& e0, const BeamRates& rates = {}) {
  BeamResult r;
  const double dx = xj.x() - xi.x(), dy = xj.y() - xi.y();
  const double l = std::sqrt(dx * dx + dy * dy);
  const double il = 1.0 / l;                // one division for e, β̇ and Q
  const double ex = dx * il, ey = dy * il;  // e; e⊥ = (-ey, ex)
  const double beta = chord_atan2(e0.x() * dy - e0.y() * dx, e0.x() * dx + e0.y() * dy);

  r.eps = (l - b.l0) / b.l0;
  r.theta1 = wrap_angle(phi_i - beta);
  r.theta2 = wrap_angle(phi_j - beta);
  // k = EI/l0 once: 2k and 4k are (2EI)/l0 and (4EI)/l0 bit for bit (scaling by a power of two
  // is exact), two divisions fewer per beam.
  const double k = b.EI / b.l0;
  r.energy = 0.5 * b.EA * b.l0 * r.eps * r.eps +
             (2.0 * k) * (r.theta1 * r.theta1 + r.theta1 * r.theta2 + r.theta2 * r.theta2);

  double eps = r.eps, t1 = r.theta1, t2 = r.theta2;
  if constexpr (KelvinVoigt) {
    const double dvx = rates.vj.x() - rates.vi.x(), dvy = rates.vj.y() - rates.vi.y();
    const double eps_dot = (ex * dvx + ey * dvy) / b.l0;
    const double beta_dot = (ex * dvy - ey * dvx) * il;
    const double t1_dot = rates.omega_i - beta_dot, t2_dot = rates.omega_j - beta_dot;
    eps += rates.eta * eps_dot;
    t1 += rates.eta * t1_dot;
    t2 += rates.eta * t2_dot;
    r.power = rates.eta * (b.EA * b.l0 * eps_dot * eps_dot +
                           4.0 * k * (t1_dot * t1_dot + t1_dot * t2_dot + t2_dot * t2_dot));
  }
  const double N = b.EA * eps;
  const double Q = 6.0 * k * (t1 + t2) * il;
  r.m_i = -k * (4.0 * t1 + 2.0 * t2);
  r.m_j = -k * (2.0 * t1 + 4.0 * t2);
  r.f_j = Vec2(-Q * ey - N * ex, Q * ex - N * ey);
  r.f_i = -r.f_j;
  return r;
}

/// The beam force law with the rest direction taken from b.angle0 (see beam_force_e0).
template <bool KelvinVoigt>
inline BeamResult beam_force(const Vec2& xi, const Vec2& xj, double phi_i, double phi_j,
                             const BeamRest& b, const BeamRates& rates = {}) {
  return beam_force_e0<KelvinVoigt>(xi, xj, phi_i, phi_j, b, Vec2(std::cos(b.angle0), std::sin(b.angle0)),
                                    rates);
}

/// Value of the breaking rule and the term that dominates it.
struct FailureIndex {
  double value = 0.0;     ///< p ≥ 1 ⇒ the beam breaks
  double stretch = 0.0;   ///< (ε₊/ε_th)²
  double bend = 0.0;      ///< max(|Θ1|, |Θ2|)/Θ_th
  model::BreakMode mode = model::BreakMode::stretching;
};

/// Breaking rule (model-brief §6): p = (ε₊/ε_th)² + max(|Θ1|, |Θ2|)/Θ_th, with ε₊ = max(ε, 0)
/// when tension_only (compression does not break a beam, the recommended [CHOICE]) and
/// ε₊ = ε otherwise. `mode` names the larger of the two terms (ties: stretching).
inline FailureIndex failure_index(double eps, double theta1, double theta2, double eps_th,
                                  double theta_th, bool tension_only) {
  FailureIndex f;
  const double ep = tension_only ? std::max(eps, 0.0) : eps;
  f.stretch = (ep / eps_th) * (ep / eps_th);
  f.bend = std::max(std::abs(theta1), std::abs(theta2)) / theta_th;
  f.value = f.stretch + f.bend;
  f.mode = f.bend > f.stretch ? model::BreakMode::bending : model::BreakMode::stretching;
  return f;
}

}  // namespace crackle::physics
