// The World's set-up: the time-step estimate, the construction from a specimen (grains, beams,
// plates, the phases of the step), and the derived layouts of the force sums.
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


TimeStepInfo estimate_time_step(const model::Specimen& sp, const scene::SceneDef& def) {
  // Gershgorin bound of the largest eigenvalue of M⁻¹K: for each grain, the absolute row sum
  // of the stiffness of everything attached to it divided by its mass (or inertia). It is an
  // upper bound of ω_max², so Δt_crit = h_crit/ω is on the safe side.
  const auto& fx = def.effects;
  const double Eb = def.material.beam_modulus, t = sp.thickness;
  const double Ep = def.material.particle_modulus, Epl = def.material.plate_modulus;
  std::vector<double> trans(sp.grains.size(), 0.0), rot(sp.grains.size(), 0.0);
  std::vector<double> beam_trans(sp.grains.size(), 0.0), beam_rot(sp.grains.size(), 0.0);
  for (const auto& b : sp.beams) {
    double kt = 0.0, kr = 0.0;
    if (fx.beams) {
      const double EA = Eb * b.area, EI = Eb * b.second_moment, l = b.l0;
      kt += 2.0 * EA / l + 24.0 * EI / (l * l * l) + 12.0 * EI / (l * l);
      kr += 12.0 * EI / (l * l) + 6.0 * EI / l;
      for (const auto g : {b.i, b.j}) {
        beam_trans[g] += kt;
        beam_rot[g] += kr;
      }
    }
    // Overlap stiffness across the shared edge: dF/dδ = E t w / l_c with l_c ≈ l0. Counted
    // for bonded pairs when they feel contacts, and for all neighbours when unbonded contacts
    // are on (broken beams become contacts).
    if (fx.bonded_contacts || fx.contacts) {
      const double kc = Ep * t * b.width / std::max(b.l0, def.material.min_contact_length);
      kt += 2.0 * kc;
      kr += 2.0 * kc * 0.25 * b.l0 * b.l0;
    }
    for (const auto g : {b.i, b.j}) {
      trans[g] += kt;
      rot[g] += kr;
    }
  }
  if (fx.plates) {
    for (std::size_t g = 0; g < sp.grains.size(); ++g) {
      if (!sp.grains[g].on_boundary) continue;
      const auto local = sp.local_vertices(g);
      const double r = radius_of(local);
      const double lc = std::max(def.material.min_contact_length, r);  // smallest likely l_c
      const double kc = Epl * t * (2.0 * r) / lc;
      trans[g] += 2.0 * kc;
      rot[g] += 2.0 * kc * r * r;
    }
  }
  TimeStepInfo ts;
  double w2max = 0.0, wb2max = 0.0;
  for (std::size_t g = 0; g < sp.grains.size(); ++g) {
    w2max = std::max({w2max, trans[g] / sp.grains[g].mass, rot[g] / sp.grains[g].inertia});
    wb2max = std::max({wb2max, beam_trans[g] / sp.grains[g].mass, beam_rot[g] / sp.grains[g].inertia});
  }
  ts.omega_max = std::sqrt(w2max);
  // Damping: a mode of frequency ω gets ζ ≤ min(ηω/2, η ω_b²/(2ω)) from the Kelvin–Voigt
  // beams (ω_b: the beams-only bound) plus γ_g/(2ω) from global drag. Explicit schemes'
  // limits are not monotonic in ζ, so Δt_crit = min over a grid of ω ≤ ω_max and of ζ in
  // [0, ζ_max(ω)] of h_crit(ζ)/ω. Contact damping is left out (it only adds to ζ of contact
  // modes, and ζ = 0 is in the scan).
  const double eta = fx.beam_damping ? def.damping.beam_eta : 0.0;
  const double gg = fx.global_damping ? def.damping.global : 0.0;
  ts.dt_crit = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= 24 && ts.omega_max > 0; ++k) {
    const double w = ts.omega_max * k / 24.0;
    const double zmax = std::min(0.5 * eta * w, 0.5 * eta * wb2max / w) + 0.5 * gg / w;
    for (const double f : {0.0, 0.25, 0.5, 1.0}) {
      const double h = stability_limit_h(def.integrator.scheme, def.integrator.gear_c0, f * zmax);
      if (h / w < ts.dt_crit) {
        ts.dt_crit = h / w;
        ts.h_crit = h;
        ts.zeta = f * zmax;
      }
    }
  }
  if (!std::isfinite(ts.dt_crit)) ts.dt_crit = 1.0;
  ts.dt = def.integrator.dt > 0 ? def.integrator.dt : def.integrator.dt_fraction * ts.dt_crit;
  return ts;
}

World::World(const model::Specimen& sp, const scene::SceneDef& def) : sp_(sp), def_(def) {
  n_ = sp.grains.size();
  min_area_ = kMinOverlapArea * sp.cell_size * sp.cell_size;
  ts_ = estimate_time_step(sp, def);
  if (def.integrator.dt > ts_.dt_crit && !def.integrator.allow_unstable)
    throw scene::SceneError(fmt::format(
        "{}: key 'integrator.dt': expected a time step below the stability limit {:.4g} τ "
        "(ω_max ≤ {:.4g}/τ, {} limit ωΔt = {:.4g}, damping ratio {:.3g}), got {:.4g}; "
        "use integrator.dt = 0 for dt_fraction × limit, or set integrator.allow_unstable = true",
        def.source, ts_.dt_crit, ts_.omega_max, def.integrator.scheme, ts_.h_crit, ts_.zeta,
        def.integrator.dt));

  if (def.plates.driving == "speed" && def.effects.plates && def.plates.speed * ts_.dt > def.plates.max_step_move)
    throw scene::SceneError(fmt::format(
        "{}: key 'plates.speed': expected at most plates.max_step_move / Δt = {:.4g} / {:.4g} τ = {:.4g} l_p/τ "
        "(the loading plate may move at most {:.4g} l_p per step, docs/model.md #30), got {:.4g}",
        def.source, def.plates.max_step_move, ts_.dt, def.plates.max_step_move / ts_.dt, def.plates.max_step_move,
        def.plates.speed));

#ifdef _OPENMP
  if (def.run.threads > 0) omp_set_num_threads(static_cast<int>(def.run.threads));
#endif

  pos_.assign(3 * n_, 0.0);
  vel_.assign(3 * n_, 0.0);
  force_.assign(3 * n_, 0.0);
  acc_.assign(3 * n_, 0.0);
  inv_mass_.assign(3 * n_, 0.0);
  dof_mass_.assign(3 * n_, 0.0);
  mass_.resize(n_);
  inertia_.resize(n_);
  radius_.resize(n_);
  for (std::size_t g = 0; g < n_; ++g) {
    const auto& gr = sp.grains[g];
    pos_[3 * g] = gr.centroid.x();
    pos_[3 * g + 1] = gr.centroid.y();
    mass_[g] = gr.mass;
    inertia_[g] = gr.inertia;
    inv_mass_[3 * g] = inv_mass_[3 * g + 1] = 1.0 / gr.mass;
    inv_mass_[3 * g + 2] = 1.0 / gr.inertia;
    dof_mass_[3 * g] = dof_mass_[3 * g + 1] = gr.mass;
    dof_mass_[3 * g + 2] = gr.inertia;
    radius_[g] = radius_of(sp.local_vertices(g));
  }
  verts_.resize(sp.vertices.size());
  first_vertex_.resize(n_);
  n_vertices_.resize(n_);
  box_.assign(4 * n_, 0.0);
  for (std::size_t g = 0; g < n_; ++g) {
    first_vertex_[g] = sp.grains[g].first_vertex;
    n_vertices_[g] = sp.grains[g].n_vertices;
    const auto local = sp.local_vertices(g);
    for (std::size_t k = 0; k < local.size(); ++k)
      verts_[sp.grains[g].first_vertex + k] = sp.grains[g].centroid + local[k];
  }

  const std::size_t nb = sp.beams.size();
  bi_.resize(nb);
  bj_.resize(nb);
  rest_.resize(nb);
  e0_.resize(nb);
  shared_.resize(nb);
  broken_.assign(nb, 0);
  break_step_.assign(nb, -1);
  breakable_rank_of_.assign(nb, -1);
  adj_.resize(n_);
  const double Eb = def.material.beam_modulus;
  for (std::size_t b = 0; b < nb; ++b) {
    const auto& be = sp.beams[b];
    // The forces pass sums a grain's force once the items with i ≤ grain are done (phase_forces).
    if (be.i >= be.j)
      throw std::invalid_argument(fmt::format("specimen: beam {} joins grains {} and {}: expected i < j", b, be.i, be.j));
    bi_[b] = be.i;
    bj_[b] = be.j;
    rest_[b] = BeamRest{be.l0, be.angle0, Eb * be.area, Eb * be.second_moment};
    e0_[b] = Vec2(std::cos(be.angle0), std::sin(be.angle0));
    adj_[be.i].emplace_back(be.j, static_cast<std::uint32_t>(b));
    adj_[be.j].emplace_back(be.i, static_cast<std::uint32_t>(b));
    shared_[b] = find_shared_edge(sp, be);
  }
  shared_edge_ = def.contact.bonded_overlap == "shared_edge";
  if (shared_edge_) {
    shared_rest_.assign(nb, SharedEdgeRest{});
    for (std::size_t b = 0; b < nb; ++b) {
      const auto& be = sp.beams[b];
      const auto Pi = sp.initial_polygon(be.i), Pj = sp.initial_polygon(be.j);
      if (shared_[b].i0 < 0 || Pi.size() > geometry::kMaxChainVertices || Pj.size() > geometry::kMaxChainVertices) continue;
      shared_rest_[b] = shared_edge_rest(Pi, Pj, shared_[b], geometry::chain_index(shared_[b], Pi.size(), Pj.size()));
    }
  }
  if (def.effects.beams)
    for (std::uint32_t b = 0; b < nb; ++b) intact_.push_back(b);
  avx2_ = def.run.simd && have_avx2();
  avx512_ = avx2_ && def.run.simd_isa == "avx512" && have_avx512();
  rebuild_beam_slots();
  breakable_rank_ = sp.breakable;
  for (std::size_t r = 0; r < breakable_rank_.size(); ++r)
    breakable_rank_of_[breakable_rank_[r]] = static_cast<std::int32_t>(r);
  rank_broken_.assign(breakable_rank_.size(), 0);
  eta_ = def.damping.beam_eta;

  const double t = sp.thickness;
  grain_contact_ = ContactParams{def.material.particle_modulus * t, def.material.min_contact_length,
                                 def.contact.damping, def.contact.friction, def.contact.tangential_damping};
  plate_contact_ = ContactParams{def.material.plate_modulus * t, def.material.min_contact_length,
                                 def.contact.damping, def.plates.friction, def.contact.tangential_damping};
  if (def.effects.plates) {
    plates_ = sp.plates;
    plate_poly_.resize(plates_.size());
    for (std::size_t p = 0; p < plates_.size(); ++p) plate_poly_[p] = plates_[p].corners();
  }

  integ_ = def.integrator.scheme == "verlet" ? make_verlet(ts_.dt, pos_, vel_)
                                             : make_gear(ts_.dt, def.integrator.gear_c0, pos_, vel_);

  // Assemble the step from the effects the scene names; nothing else is ever called.
  const auto& fx = def.effects;
  const bool any_contacts = fx.contacts || fx.bonded_contacts;
  const bool damp = fx.contact_damping, fric = fx.friction;
  sum_forces_ = fx.beams || any_contacts;
  phases_.push_back({"predict", &World::phase_predict});
  if (fx.plates) phases_.push_back({"move_plates", &World::phase_move_plates});
  if (any_contacts || fx.plates) {
    phases_.push_back({"vertices", &World::phase_vertices});
    phases_.push_back({"neighbors", &World::phase_neighbors});
  }
  // Beams, contacts and sum_forces run in one pass over tiles of grains (phase_forces), which
  // shares its time among the three; the first of them runs it.
  if (fx.beams) beams_fn_ = fx.beam_damping ? &World::beams_range<true> : &World::beams_range<false>;
  if (any_contacts)
    contacts_fn_ = damp ? (fric ? &World::contacts_range<true, true> : &World::contacts_range<true, false>)
                        : (fric ? &World::contacts_range<false, true> : &World::contacts_range<false, false>);
  const char* const force_names[3] = {"beams", "contacts", "sum_forces"};
  const bool force_on[3] = {fx.beams, any_contacts, sum_forces_};
  bool first = true;
  for (std::size_t k = 0; k < 3; ++k) {
    if (!force_on[k]) continue;
    force_phase_[k] = phases_.size();
    phases_.push_back({force_names[k], first ? &World::phase_forces : nullptr});
    first = false;
  }
  if (fx.plates)
    phases_.push_back({"plates", damp ? (fric ? &World::phase_plates<true, true> : &World::phase_plates<true, false>)
                                      : (fric ? &World::phase_plates<false, true> : &World::phase_plates<false, false>)});
  if (fx.global_damping) phases_.push_back({"global_damping", &World::phase_global_damping});
  phases_.push_back({"correct", &World::phase_correct});
  if (fx.breaking && fx.beams) phases_.push_back({"breaking", &World::phase_breaking});
  update_tip();
  if (def.effects.plates) pin_dof_ = pinned_dof();
}

std::vector<std::string> World::phase_names() const {
  std::vector<std::string> names;
  for (const auto& p : phases_) names.push_back(p.name);
  return names;
}

std::vector<PhaseTime> World::phase_times() const {
  std::vector<PhaseTime> out;
  for (const auto& p : phases_) out.push_back({p.name, p.seconds});
  return out;
}

void World::set_grain_state(std::size_t g, const Vec2& x, double phi, const Vec2& v, double omega) {
  const double q[3] = {x.x(), x.y(), phi}, qd[3] = {v.x(), v.y(), omega};
  for (int k = 0; k < 3; ++k) {
    pos_[3 * g + k] = q[k];
    vel_[3 * g + k] = qd[k];
    integ_->set_dof(3 * g + k, q[k], qd[k]);
  }
  need_rebuild_ = true;
}

void World::fix_grain(std::size_t g) {
  for (int k = 0; k < 3; ++k) {
    inv_mass_[3 * g + k] = 0.0;
    vel_[3 * g + k] = 0.0;
    integ_->set_dof(3 * g + k, pos_[3 * g + k], 0.0);
  }
}

void World::add_external_load(std::size_t g, const Vec2& f, double torque) {
  if (loads_.empty()) {
    auto at = std::find_if(phases_.begin(), phases_.end(), [](const Phase& p) { return p.name == "correct"; });
    phases_.insert(at, Phase{"loads", &World::phase_loads});
  }
  loads_.emplace_back(static_cast<std::uint32_t>(g), std::array<double, 3>{f.x(), f.y(), torque});
}

geometry::SharedEdgeCert World::find_shared_edge(const model::Specimen& sp, const model::Beam& b) {
  // The shared edge's end points are vertices of both cells (build.cpp takes them from cell i;
  // cell j has them up to round-off). Match them in the rest positions: the edge must be one
  // edge of each cell, run i0 → i0 + 1 in i and the opposite way in j.
  const double tol = 1e-9 * sp.cell_size + 1e-12 * std::max(b.edge_a.norm(), b.edge_b.norm());
  const auto Pi = sp.initial_polygon(b.i), Pj = sp.initial_polygon(b.j);
  auto find = [&](const std::vector<Vec2>& P, const Vec2& x) {
    for (std::size_t k = 0; k < P.size(); ++k)
      if ((P[k] - x).norm() <= tol) return static_cast<std::int32_t>(k);
    return std::int32_t{-1};
  };
  auto first_of_edge = [](std::int32_t a, std::int32_t c, std::size_t n) {
    const auto nn = static_cast<std::int32_t>(n);
    if (a < 0 || c < 0) return std::int32_t{-1};
    if ((a + 1) % nn == c) return a;
    if ((c + 1) % nn == a) return c;
    return std::int32_t{-1};  // not one edge (collinear vertices between): generic path
  };
  const std::int32_t ia = find(Pi, b.edge_a), ib = find(Pi, b.edge_b);
  const std::int32_t ja = find(Pj, b.edge_a), jb = find(Pj, b.edge_b);
  const std::int32_t i0 = first_of_edge(ia, ib, Pi.size()), j0 = first_of_edge(ja, jb, Pj.size());
  if (i0 < 0 || j0 < 0 || (i0 == ia) == (j0 == ja)) return {};  // same orientation: not a shared edge
  return geometry::shared_edge_certificate(Pi, Pj, i0, j0);
}

template <class Ends>
void World::Pushes::layout(std::size_t n_grains, std::size_t m, Ends ends) {
  j_slot.resize(m);
  i_start.assign(n_grains + 1, 0);
  j_start.assign(n_grains + 1, 0);
  for (std::size_t s = 0; s < m; ++s) {
    const auto [i, j] = ends(s);
    ++i_start[i + 1];
    ++j_start[j + 1];
  }
  for (std::size_t g = 0; g < n_grains; ++g) {
    i_start[g + 1] += i_start[g];
    j_start[g + 1] += j_start[g];
  }
  std::vector<std::uint32_t> fill(j_start.begin(), j_start.end() - 1);
  for (std::size_t s = 0; s < m; ++s) j_slot[fill[ends(s).second]++] = static_cast<std::uint32_t>(s);
}

void World::layout_sums() {
  const std::size_t nb = beam_push_.items(), np = pair_push_.items();
  // Codes are 2 × place + side in 32 bits.
  if (nb + np > std::numeric_limits<std::uint32_t>::max() / 2)
    throw std::length_error("world: " + std::to_string(nb + np) + " beams and contact pairs exceed the 2^31 the force sums index");
  push_store_.assign(nb + np, Push{0.0, 0.0, {0.0, 0.0}});
  beam_push_.push = push_store_.data();
  pair_push_.push = beam_push_.push + nb;
  sum_order_.clear();
  sum_order_.reserve(2 * (nb + np));
  sum_start_.assign(n_ + 1, 0);
  auto append = [&](const Pushes& p, std::size_t g) {
    if (!p.laid_out()) return;
    const auto base = static_cast<std::uint32_t>(p.push - push_store_.data());
    for (std::uint32_t e = p.j_start[g]; e < p.j_start[g + 1]; ++e) sum_order_.push_back(2 * (base + p.j_slot[e]) + 1);
    for (std::uint32_t e = p.i_start[g]; e < p.i_start[g + 1]; ++e) sum_order_.push_back(2 * (base + e));
  };
  // The shared-edge batch folded into the beams: each entry's beam place (pairs and beams are
  // both sorted by (i, j), i < j), or no folding when an entry's beam is not among the intact
  // ones (after a break, until the next rebuild of the pairs relays the batch).
  fold_ = false;
  sliver_batch_.unfold();
  beam_folded_.assign(nb, 0);
  std::vector<std::uint8_t> pair_folded;
  if (shared_edge_ && def_.effects.beams && beams_fn_ != nullptr && sliver_batch_.size() > 0 && beam_push_.laid_out()) {
    std::vector<std::uint32_t> beam(sliver_batch_.size());
    bool all = true;
    for (std::size_t e = 0; e < sliver_batch_.size() && all; ++e) {
      const Pair& pr = pairs_[sliver_batch_.slot[e]];
      all = false;
      for (std::uint32_t s = beam_push_.i_start[pr.i]; s < beam_push_.i_start[pr.i + 1]; ++s)
        if (slot_[s].i == pr.i && slot_[s].j == pr.j) {
          beam[e] = s;
          all = true;
        }
    }
    if (all) {
      fold_ = true;
      fold_kv_ = def_.effects.beam_damping;
      sliver_batch_.fold(beam, lanes_);
      pair_folded.assign(np, 0);
      for (std::size_t e = 0; e < sliver_batch_.size(); ++e) {
        beam_folded_[beam[e]] = 1;
        pair_folded[sliver_batch_.slot[e]] = 1;
      }
    }
  }
  // Without folding every pair place is summed; with it the entries' are not (no push there).
  auto append_pairs = [&](const Pushes& p, std::size_t g) {
    if (!p.laid_out()) return;
    const auto base = static_cast<std::uint32_t>(p.push - push_store_.data());
    for (std::uint32_t e = p.j_start[g]; e < p.j_start[g + 1]; ++e)
      if (!fold_ || pair_folded[p.j_slot[e]] == 0) sum_order_.push_back(2 * (base + p.j_slot[e]) + 1);
    for (std::uint32_t e = p.i_start[g]; e < p.i_start[g + 1]; ++e)
      if (!fold_ || pair_folded[e] == 0) sum_order_.push_back(2 * (base + e));
  };
  first_partner_.resize(n_);
  for (std::size_t g = 0; g < n_; ++g) {
    append(beam_push_, g);
    append_pairs(pair_push_, g);
    sum_start_[g + 1] = static_cast<std::uint32_t>(sum_order_.size());
    first_partner_[g] = first_partner(g);
  }
}

void World::rebuild_beam_slots() {
  const std::size_t m = intact_.size();
  slot_.resize(m);
  for (std::size_t s = 0; s < m; ++s) {
    const std::uint32_t b = intact_[s];
    slot_[s] = BeamSlot{bi_[b], bj_[b], rest_[b], e0_[b]};
  }
  lanes_.assign(slot_);
  beam_push_.layout(n_, m, [&](std::size_t s) { return std::pair{slot_[s].i, slot_[s].j}; });
  layout_sums();
}

const SharedEdgeRest* World::sliver_rest(const Pair& p) const {
  const SharedEdgeRest* rest = nullptr;
  if (p.cert.i0 >= 0 && def_.effects.beams)
    for (const auto& [nb, b] : adj_[p.i])
      if (nb == p.j && !broken_[b] && shared_rest_[b].valid()) rest = &shared_rest_[b];
  return rest;
}

void World::layout_pairs() {
  pair_push_.layout(n_, pairs_.size(), [&](std::size_t s) { return std::pair{pairs_[s].i, pairs_[s].j}; });
  // The shared-edge model's constants for the bonded certified pairs; every other pair (unbonded,
  // or a broken bond) keeps an invalid entry and takes the exact clipping.
  sliver_batch_.clear();
  others_.clear();
  if (!shared_edge_) return;
  for (std::size_t s = 0; s < pairs_.size(); ++s) {
    const Pair& p = pairs_[s];
    const SharedEdgeRest* rest = sliver_rest(p);
    const auto slot = static_cast<std::uint32_t>(s);
    if (rest == nullptr) {
      others_.push_back(OtherPair{slot, p.i, p.j, p.cert.i0 >= 0 ? 1u : 0u});
      continue;
    }
    const std::uint32_t fi = first_vertex_[p.i], fj = first_vertex_[p.j];
    const std::uint32_t v[4] = {fi + p.chain.a[1], fi + p.chain.a[2], fj + p.chain.b[1], fj + p.chain.b[2]};
    sliver_batch_.add(slot, p.i, p.j, v, p.damp_scale, *rest);
  }
  sliver_batch_.pack();
  sliver_status_.assign(sliver_batch_.size(), 0);
}

void World::relayout() {
  // Derived arrays, rebuilt as the run builds them: the contact pairs' force-sum layout (as
  // rebuild_neighbors), then the beam slots, whose rebuild lays out the sums of both.
  if (def_.effects.contacts || def_.effects.bonded_contacts) layout_pairs();
  rebuild_beam_slots();
}
}  // namespace crackle::physics
