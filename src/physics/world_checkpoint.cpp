// The World's state for checkpoints (issue 18): every member that a step reads and that is not
// a function of the specimen and the scene alone. What is derived from saved members (the beam
// slots and their vector lanes, the force-sum layouts) is rebuilt on loading by the functions
// that build it during the run, so the rebuilt arrays are those of the saved run.
#include <fmt/format.h>

#include "physics/world.hpp"

namespace crackle::physics {

void World::state(model::StateArchive& ar) {
  ar.tag("world");
  // Identity: a checkpoint of another specimen fails here rather than in a resized array.
  std::uint64_t grains = n_, beams = bi_.size(), breakable = breakable_rank_.size();
  ar.pod(grains);
  ar.pod(beams);
  ar.pod(breakable);
  if (ar.loading() && (grains != n_ || beams != bi_.size() || breakable != breakable_rank_.size()))
    throw model::StateArchiveError(fmt::format(
        "checkpoint state: {} grains, {} beams, {} weak-line beams, but this scene's specimen has {}, {}, {}", grains,
        beams, breakable, n_, bi_.size(), breakable_rank_.size()));

  ar.tag("grains");
  ar.vec(pos_);
  ar.vec(vel_);
  ar.vec(force_);
  ar.vec(acc_);
  ar.vec(inv_mass_);  // fix_grain
  ar.pairs(loads_);
  ar.vec(verts_);
  ar.vec(box_);
  integ_->state(ar);

  ar.tag("beams");
  ar.vec(broken_);
  ar.vec(break_step_);
  ar.vec(rank_broken_);
  ar.vec(intact_);

  ar.tag("contacts");
  ar.vec(pairs_);
  ar.vec(sep_edge_);
  ar.pairs(plate_pairs_);
  ar.vec(ref_pos_);
  ar.pod(ref_plate_disp_);
  ar.pod(need_rebuild_);

  ar.tag("plates");
  ar.vecs(plate_poly_);
  ar.pod(plate_disp_);
  ar.pod(plate_speed_);
  ar.pod(plate_held_);
  ar.pod(move_origin_t_);
  ar.pod(move_origin_d_);
  ar.pod(moving_from_origin_);
  ar.pod(pin_dof_);

  ar.tag("records");
  ar.pod(step_);
  ar.pod(t_);
  ar.vec(events_);
  ar.pod(n_broken_);
  ar.pod(tip_rank_);
  ar.pod(multi_break_steps_);
  ar.pod(f_el_);
  ar.pod(f_damp_);
  ar.pod(u_beam_step_);
  ar.pod(acc_energy_);
  ar.pod(initial_energy_);
  ar.pod(stats_);
  ar.pod(static_stats_);
  ar.str(stop_reason_);
  ar.pod(unstable_);
  std::vector<double> seconds;
  for (const auto& ph : phases_) seconds.push_back(ph.seconds);
  ar.vec(seconds);
  if (ar.loading() && seconds.size() == phases_.size())
    for (std::size_t k = 0; k < phases_.size(); ++k) phases_[k].seconds = seconds[k];

  tangent_state(ar);

  if (ar.loading()) relayout();
}

}  // namespace crackle::physics
