// Overlap contact force between two polygons (model-brief §4.2–4.4).
#pragma once

#include "geometry/convex.hpp"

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
};

/// Overlap force of an Overlap with valid = true; i and j as in geometry::overlap (n points
/// from i to j). Effects that are off (Damping, Friction) are compiled out. See the .cpp for
/// the formulas.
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

}  // namespace crackle::physics
