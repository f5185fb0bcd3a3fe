// Overlap contact force between two polygons (model-brief §4.2–4.4).
#pragma once

#include "geometry/convex.hpp"

#include <algorithm>
#include <cmath>

namespace crackle::physics {

using geometry::Vec2;

/// Parameters of the overlap force. Units: l_p for lengths, τ for time, grain-mass units.
struct ContactParams {
  double stiffness = 1.0;   ///< E t: F_el = stiffness · A / l_c [force / length]
  double min_length = 0.1;  ///< floor of l_c (model-brief §4.2: l_c ≥ 0.1 l_p) [l_p]
  double gamma_n = 0.0;     ///< normal damping ratio γ_n (dimensionless)
  double mu = 0.3;          ///< Coulomb friction coefficient μ (model-brief §4.4 default)
  double gamma_t = 0.0;     ///< tangential (Haff–Werner) damping ratio γ_t (dimensionless)
};

/// State of one side of a contact: centre of mass, its velocity, angular velocity, mass.
/// mass = +inf marks a kinematic body (a plate); at most one side may be kinematic.
struct ContactBody {
  Vec2 R{0.0, 0.0};
  Vec2 v{0.0, 0.0};
  double omega = 0.0;
  double mass = 1.0;
};

/// Force on j (the force on i is -f_j), both applied at `point` = c_O, and the torques.
struct ContactForce {
  Vec2 f_j{0.0, 0.0};
  double tau_i = 0.0, tau_j = 0.0;
  double fn_elastic = 0.0;  ///< F_el
  double fn_damping = 0.0;  ///< F_n - F_el (so F_el + fn_damping = F_n ≥ 0)
  double ft = 0.0;          ///< signed tangential force along t = ẑ × n
  Vec2 point{0.0, 0.0};
  double vn = 0.0;          ///< normal relative velocity v_rel · n at c_O (j relative to i)
  double vt = 0.0;          ///< tangential relative velocity v_rel · t
};

/// The damping scale sqrt(m_eff · E t) of a pair (see contact_force()).
inline double damping_scale(double mi, double mj, const ContactParams& p);

/// contact_force() with the pair's damping scale c = damping_scale(m_i, m_j, p) given, so that
/// the World computes it once per pair and neighbour list. Inline: the hot loop of the World.
template <bool Damping, bool Friction>
inline ContactForce contact_force_scaled(const geometry::Overlap& o, const ContactBody& i,
                                         const ContactBody& j, const ContactParams& p, double c);

/// Overlap force of an Overlap with valid = true; i and j as in geometry::overlap (n points
/// from i to j). Effects that are off (Damping, Friction) are compiled out. See
/// contact_force_scaled() below for the formulas.
template <bool Damping, bool Friction>
ContactForce contact_force(const geometry::Overlap& o, const ContactBody& i,
                           const ContactBody& j, const ContactParams& p);

extern template ContactForce contact_force<false, false>(const geometry::Overlap&,
                                                         const ContactBody&,
                                                         const ContactBody&,
                                                         const ContactParams&);
extern template ContactForce contact_force<true, false>(const geometry::Overlap&,
                                                        const ContactBody&, const ContactBody&,
                                                        const ContactParams&);
extern template ContactForce contact_force<false, true>(const geometry::Overlap&,
                                                        const ContactBody&, const ContactBody&,
                                                        const ContactParams&);
extern template ContactForce contact_force<true, true>(const geometry::Overlap&,
                                                       const ContactBody&, const ContactBody&,
                                                       const ContactParams&);

/// Effective mass m_i m_j/(m_i + m_j), or the finite one when the other is +inf.
double effective_mass(double mi, double mj);

inline double damping_scale(double mi, double mj, const ContactParams& p) {
  return std::sqrt(effective_mass(mi, mj) * p.stiffness);
}

// Overlap contact force (model-brief §4.2–4.4).
//
// Elastic (§4.2): F_el = E t · A / l_c, l_c = max(4 r_i r_j/(r_i + r_j), min_length) with
// r_i = |c_O - R_i| ([M] form; ≈ l_0 for similar neighbours).
//
// Normal damping (§4.3, Kun-group form with the [M] scale c = sqrt(m_eff E t), [CHOICE]):
// F_d = -γ_n c v_n, v_n = v_rel · n, where v_rel is the velocity of j's material point at c_O
// minus that of i's: v_rel = (v_j + ω_j ẑ×(c_O - R_j)) - (v_i + ω_i ẑ×(c_O - R_i)). Approach
// (v_n < 0) gives a repulsive F_d. The total F_n = max(0, F_el + F_d) is never attractive; the
// reported damping part is F_n - F_el.
//
// Friction (§4.4, Haff–Werner [CHOICE]): t = ẑ × n, v_t = v_rel · t,
// F_t = -sgn(v_t) min(γ_t c |v_t|, μ F_n). Stateless, so it vanishes at zero sliding velocity
// (no static friction).
//
// The force F = F_n n + F_t t acts on j and -F on i, both at c_O; τ = (c_O - R) × F.
template <bool Damping, bool Friction>
inline ContactForce contact_force_scaled(const geometry::Overlap& o, const ContactBody& i,
                                         const ContactBody& j, const ContactParams& p, double c) {
  ContactForce f;
  f.point = o.centroid;
  const Vec2 ai = o.centroid - i.R, aj = o.centroid - j.R;
  const double ri = ai.norm(), rj = aj.norm();
  const double lc_raw = (ri + rj > 0.0) ? 4.0 * ri * rj / (ri + rj) : 0.0;
  const double lc = std::max(lc_raw, p.min_length);
  f.fn_elastic = p.stiffness * o.area / lc;
  double fn = f.fn_elastic;
  double ft = 0.0;
  const Vec2 vi = i.v + i.omega * Vec2(-ai.y(), ai.x());
  const Vec2 vj = j.v + j.omega * Vec2(-aj.y(), aj.x());
  const Vec2 vrel = vj - vi;
  const Vec2 t(-o.normal.y(), o.normal.x());
  f.vn = vrel.dot(o.normal);
  f.vt = vrel.dot(t);
  if constexpr (Damping) {
    fn = std::max(0.0, f.fn_elastic - p.gamma_n * c * f.vn);
    f.fn_damping = fn - f.fn_elastic;
  }
  if constexpr (Friction) {
    const double mag = std::min(p.gamma_t * c * std::abs(f.vt), p.mu * fn);
    ft = f.vt > 0.0 ? -mag : (f.vt < 0.0 ? mag : 0.0);
  }
  (void)c;
  f.ft = ft;
  f.f_j = fn * o.normal + ft * t;
  f.tau_j = geometry::cross(aj, f.f_j);
  f.tau_i = -geometry::cross(ai, f.f_j);
  return f;
}

}  // namespace crackle::physics
