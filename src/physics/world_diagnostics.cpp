// What the World reports: its health (a non-finite or energy-creating integration stops the run),
// the force sample, the energy balance and snapshots.
#include "physics/world.hpp"

#include "physics/fast_math.hpp"
#include "physics/neighbour_batch.hpp"
#include "physics/world_internal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace crackle::physics {
using namespace world_detail;

void World::check_health() {
  // An unstable integration shows as a non-finite state or as kinetic energy the plates never
  // put in: with every other energy term non-negative, K ≤ W_plates + E(0) must hold.
  bool finite = true;
  for (double q : pos_) finite = finite && std::isfinite(q);
  double k = 0.0;
  for (std::size_t q = 0; q < 3 * n_; ++q) k += 0.5 * vel_[q] * vel_[q] * dof_mass_[q];
  const double budget = 1.5 * (acc_energy_.plate_work + acc_energy_.external_work + initial_energy_) + 1e-12;
  if (!finite || !std::isfinite(k) || k > budget) {
    unstable_ = true;
    stop_reason_ = fmt::format(
        "unstable: {} at step {} (t = {:.6g}); the time step {:.4g} τ is too large for this "
        "scene (estimated limit {:.4g} τ)",
        finite && std::isfinite(k) ? fmt::format("kinetic energy {:.4g} exceeds the work put in {:.4g}", k,
                                                 acc_energy_.plate_work + acc_energy_.external_work + initial_energy_)
                                   : std::string("non-finite state"),
        step_, t_, ts_.dt, ts_.dt_crit);
  }
}

// ---- observers -----------------------------------------------------------------------

model::ForceSample World::force_sample() const {
  return {step_, t_, plate_disp_, f_el_, f_damp_};
}

EnergyReport World::energy() const {
  EnergyReport e = acc_energy_;
  e.t = t_;
  double k = 0.0;
  for (std::size_t q = 0; q < 3 * n_; ++q) k += 0.5 * vel_[q] * vel_[q] * dof_mass_[q];
  e.kinetic = k;
  double u = 0.0;
  for (const auto b : intact_) u += beam_state(b).energy;
  e.beam_elastic = u;
  return e;
}

model::Snapshot World::snapshot(const std::vector<model::ForceSample>& history) const {
  model::Snapshot s;
  s.specimen = &sp_;
  s.step = step_;
  s.t = t_;
  s.deflection = plate_disp_;
  s.position.resize(n_);
  s.angle.resize(n_);
  s.velocity.resize(n_);
  s.omega.resize(n_);
  s.damage.assign(n_, 0.0f);
  for (std::size_t g = 0; g < n_; ++g) {
    s.position[g] = {pos_[3 * g], pos_[3 * g + 1]};
    s.angle[g] = pos_[3 * g + 2];
    s.velocity[g] = {vel_[3 * g], vel_[3 * g + 1]};
    s.omega[g] = vel_[3 * g + 2];
    std::size_t nb = adj_[g].size(), nbroken = 0;
    for (const auto& [o, b] : adj_[g]) nbroken += broken_[b];
    s.damage[g] = nb ? static_cast<float>(nbroken) / static_cast<float>(nb) : 0.0f;
  }
  const std::size_t nbm = sp_.beams.size();
  s.eps.assign(nbm, 0.0f);
  s.theta1.assign(nbm, 0.0f);
  s.theta2.assign(nbm, 0.0f);
  s.failure.assign(nbm, 0.0f);
  s.broken = broken_;
  s.break_step = break_step_;
  for (std::size_t b = 0; b < nbm; ++b) {
    if (broken_[b]) continue;
    const BeamResult st = beam_state(b);
    s.eps[b] = static_cast<float>(st.eps);
    s.theta1[b] = static_cast<float>(st.theta1);
    s.theta2[b] = static_cast<float>(st.theta2);
    if (sp_.beams[b].breakable)
      s.failure[b] = static_cast<float>(failure_index(st.eps, st.theta1, st.theta2, sp_.beams[b].eps_th,
                                                      sp_.beams[b].theta_th, def_.breaking.tension_only).value);
  }
  for (std::size_t p = 0; p < sp_.plates.size(); ++p) {
    Vec2 c = sp_.plates[p].centre;
    if (sp_.plates[p].moving) c.y() -= plate_disp_;
    s.plate_centre.push_back(c);
  }
  const std::size_t N = breakable_rank_.size();
  s.tip_rank = tip_rank_ < N ? static_cast<int>(tip_rank_) : -1;
  s.tip_y = tip_rank_ < N ? sp_.beams[breakable_rank_[tip_rank_]].y_weak : sp_.height;
  s.fpz_top_y = s.tip_y;
  for (std::size_t r = N; r-- > 0;)
    if (rank_broken_[r]) {
      s.fpz_top_y = std::max(s.tip_y, sp_.beams[breakable_rank_[r]].y_weak);
      break;
    }
  s.force = history;
  return s;
}
}  // namespace crackle::physics
