#include "physics/contact_law.hpp"

#include <algorithm>
#include <cmath>

namespace crackle::physics {

using geometry::cross;

double effective_mass(double mi, double mj) {
  if (std::isinf(mj)) return mi;
  if (std::isinf(mi)) return mj;
  return mi * mj / (mi + mj);
}

// Overlap contact force (model-brief §4.2–4.4).
//
// Elastic (§4.2): F_el = E t · A / l_c, l_c = max(4 r_i r_j/(r_i + r_j), min_length) with
// r_i = |c_O - R_i| ([M] form; ≈ l_0 for similar neighbours).
//
// Normal damping (§4.3, Kun-group form with the [M] scale sqrt(m_eff E t), [CHOICE]):
// F_d = -γ_n sqrt(m_eff · E t) v_n, v_n = v_rel · n, where v_rel is the velocity of j's material
// point at c_O minus that of i's: v_rel = (v_j + ω_j ẑ×(c_O - R_j)) - (v_i + ω_i ẑ×(c_O - R_i)).
// Approach (v_n < 0) gives a repulsive F_d. The total F_n = max(0, F_el + F_d) is never
// attractive; the reported damping part is F_n - F_el.
//
// Friction (§4.4, Haff–Werner [CHOICE]): t = ẑ × n, v_t = v_rel · t,
// F_t = -sgn(v_t) min(γ_t sqrt(m_eff · E t) |v_t|, μ F_n). Stateless, so it vanishes at zero
// sliding velocity (no static friction).
//
// The force F = F_n n + F_t t acts on j and -F on i, both at c_O; τ = (c_O - R) × F.
template <bool Damping, bool Friction>
ContactForce contact_force(const geometry::Overlap& o, const ContactBody& i,
                           const ContactBody& j, const ContactParams& p) {
  ContactForce f;
  f.point = o.centroid;
  const Vec2 ai = o.centroid - i.R, aj = o.centroid - j.R;
  const double ri = ai.norm(), rj = aj.norm();
  const double lc_raw = (ri + rj > 0.0) ? 4.0 * ri * rj / (ri + rj) : 0.0;
  const double lc = std::max(lc_raw, p.min_length);
  f.fn_elastic = p.stiffness * o.area / lc;
  double fn = f.fn_elastic;
  double ft = 0.0;

  if constexpr (Damping || Friction) {
    const double c = std::sqrt(effective_mass(i.mass, j.mass) * p.stiffness);
    const Vec2 vi = i.v + i.omega * Vec2(-ai.y(), ai.x());
    const Vec2 vj = j.v + j.omega * Vec2(-aj.y(), aj.x());
    const Vec2 vrel = vj - vi;
    if constexpr (Damping) {
      fn = std::max(0.0, f.fn_elastic - p.gamma_n * c * vrel.dot(o.normal));
      f.fn_damping = fn - f.fn_elastic;
    }
    if constexpr (Friction) {
      const Vec2 t(-o.normal.y(), o.normal.x());
      const double vt = vrel.dot(t);
      const double mag = std::min(p.gamma_t * c * std::abs(vt), p.mu * fn);
      ft = vt > 0.0 ? -mag : (vt < 0.0 ? mag : 0.0);
    }
  }
  f.ft = ft;
  f.f_j = fn * o.normal + ft * Vec2(-o.normal.y(), o.normal.x());
  f.tau_j = cross(aj, f.f_j);
  f.tau_i = -cross(ai, f.f_j);
  return f;
}

template ContactForce contact_force<false, false>(const geometry::Overlap&, const ContactBody&,
                                                  const ContactBody&, const ContactParams&);
template ContactForce contact_force<true, false>(const geometry::Overlap&, const ContactBody&,
                                                 const ContactBody&, const ContactParams&);
template ContactForce contact_force<false, true>(const geometry::Overlap&, const ContactBody&,
                                                 const ContactBody&, const ContactParams&);
template ContactForce contact_force<true, true>(const geometry::Overlap&, const ContactBody&,
                                                const ContactBody&, const ContactParams&);

}  // namespace crackle::physics
