#include "physics/contact_law.hpp"

#include <algorithm>
#include <cmath>

namespace crackle::physics {

double effective_mass(double mi, double mj) {
  if (std::isinf(mj)) return mi;
  if (std::isinf(mi)) return mj;
  return mi * mj / (mi + mj);
}

// The formulas are at contact_force_scaled() in the header.
template <bool Damping, bool Friction>
ContactForce contact_force(const geometry::Overlap& o, const ContactBody& i,
                           const ContactBody& j, const ContactParams& p) {
  const double c = (Damping || Friction) ? damping_scale(i.mass, j.mass, p) : 0.0;
  return contact_force_scaled<Damping, Friction>(o, i, j, p, c);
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
