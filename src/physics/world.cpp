#include "physics/world.hpp"

#include "physics/fast_math.hpp"
#include "physics/neighbour_batch.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace crackle::physics {
namespace {

constexpr double kInfMass = std::numeric_limits<double>::infinity();
// Below kMinOverlapArea l_p² an overlap is no contact (model-brief §4.1); l_p = the cell size, so
// the threshold scales with the specimen (min_area_ = kMinOverlapArea · cell_size²).
constexpr double kMinOverlapArea = 1e-10;
// Loops shorter than this run on one thread: a fork/join costs more than it saves.
constexpr std::size_t kParallelMin = 512;

using Clock = std::chrono::steady_clock;

double radius_of(std::span<const Vec2> local) {
  double r = 0.0;
  for (const Vec2& v : local) r = std::max(r, v.norm());
  return r;
}

// Grains per tile of the forces pass (fixed: the sums per tile do not depend on the thread count).
constexpr std::size_t kTileGrains = 128;

}  // namespace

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

void World::phase_loads() {
  double p = 0.0;
  for (const auto& [g, f] : loads_)
    for (int k = 0; k < 3; ++k) {
      force_[3 * g + k] += f[static_cast<std::size_t>(k)];
      p += f[static_cast<std::size_t>(k)] * vel_[3 * g + k];
    }
  acc_energy_.external_work += p * ts_.dt;
}

void World::step() {
  if (finished()) return;
  if (step_ == 0) {
    const auto e = energy();
    initial_energy_ = e.kinetic + e.beam_elastic;
  }
  for (auto& ph : phases_) {
    if (ph.run == nullptr) continue;  // a part of the forces pass, which times it
    if (ph.run == &World::phase_forces) {  // shares its own time among its phases
      phase_forces();
      continue;
    }
    const auto t0 = Clock::now();
    (this->*ph.run)();
    ph.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  }
  ++step_;
  t_ += ts_.dt;
  // Stop conditions.
  if (def_.run.stop_when_broken && !breakable_rank_.empty() && n_broken_ == breakable_rank_.size())
    stop_reason_ = "all weak-line beams broken";
  else if (def_.run.t_max > 0 && t_ >= def_.run.t_max)
    stop_reason_ = "t_max reached";
  else if (step_ >= static_cast<std::uint64_t>(def_.run.max_steps))
    stop_reason_ = "max_steps reached";
  else if (plate_disp_ > sp_.height && def_.effects.plates)
    // The loading plate has moved the bar's height: past the bar, nothing more can load it.
    stop(fmt::format("{}: the loading plate has moved {:.4g} l_p, more than the bar's height {:.4g} l_p, with {} of {} "
                     "weak-line beams broken: the run can no longer end by breaking (check plates.speed, the "
                     "thresholds, and effects.breaking)",
                     def_.source, plate_disp_, sp_.height, n_broken_, breakable_rank_.size()),
         true);
  if ((step_ & 63) == 0 || finished()) check_health();
}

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
  first_partner_.resize(n_);
  for (std::size_t g = 0; g < n_; ++g) {
    append(beam_push_, g);
    append(pair_push_, g);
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

void World::layout_pairs() {
  pair_push_.layout(n_, pairs_.size(), [&](std::size_t s) { return std::pair{pairs_[s].i, pairs_[s].j}; });
}

void World::relayout() {
  // Derived arrays, rebuilt as the run builds them: the contact pairs' force-sum layout (as
  // rebuild_neighbors), then the beam slots, whose rebuild lays out the sums of both.
  if (def_.effects.contacts || def_.effects.bonded_contacts) layout_pairs();
  rebuild_beam_slots();
}

double plate_velocity(const scene::PlatesDef& p, double t) {
  if (p.ramp_time <= 0.0 || t >= p.ramp_time) return p.speed;
  if (t <= 0.0) return 0.0;
  return 0.5 * p.speed * (1.0 - std::cos(M_PI * t / p.ramp_time));
}

double plate_displacement(const scene::PlatesDef& p, double t) {
  if (t <= 0.0) return 0.0;
  if (p.ramp_time <= 0.0) return p.speed * t;
  if (t >= p.ramp_time) return p.speed * (t - 0.5 * p.ramp_time);
  return p.speed * (0.5 * t - p.ramp_time / (2.0 * M_PI) * std::sin(M_PI * t / p.ramp_time));
}

// ---- phases ---------------------------------------------------------------------------

void World::phase_predict() {
  integ_->predict(pos_, vel_);
  if (!sum_forces_) std::fill(force_.begin(), force_.end(), 0.0);
}

void World::phase_move_plates() {
  // The top plate moves down at v0; the supports are fixed. Evaluated at t + Δt. Held where it
  // is under the quasi-static driving (hold_plate); from a start point after start_moving.
  const double t = t_ + ts_.dt;
  if (plate_held_) {
    plate_speed_ = 0.0;
  } else if (moving_from_origin_) {
    plate_disp_ = move_origin_d_ + def_.plates.speed * (t - move_origin_t_);
    plate_speed_ = def_.plates.speed;
  } else {
    plate_disp_ = plate_displacement(def_.plates, t);
    plate_speed_ = plate_velocity(def_.plates, t);
  }
  place_plates();
}

void World::place_plates() {
  for (std::size_t p = 0; p < plates_.size(); ++p) {
    model::Plate moved = plates_[p];
    if (moved.moving) moved.centre.y() -= plate_disp_;
    plate_poly_[p] = moved.corners();
  }
}

void World::phase_vertices() {
  const Vec2* local_all = sp_.vertices.data();
#pragma omp parallel for schedule(static) if (n_ > kParallelMin)
  for (std::size_t g = 0; g < n_; ++g) {
    double s, c;
    small_sincos(pos_[3 * g + 2], s, c);
    const double X = pos_[3 * g], Y = pos_[3 * g + 1];
    const std::size_t first = first_vertex_[g], nv = n_vertices_[g];
    const Vec2* local = local_all + first;
    Vec2* out = verts_.data() + first;
    double xlo = std::numeric_limits<double>::infinity(), ylo = xlo, xhi = -xlo, yhi = -xlo;
    for (std::size_t k = 0; k < nv; ++k) {
      const double x = X + (c * local[k].x() - s * local[k].y());
      const double y = Y + (s * local[k].x() + c * local[k].y());
      out[k] = Vec2(x, y);
      xlo = std::min(xlo, x);
      xhi = std::max(xhi, x);
      ylo = std::min(ylo, y);
      yhi = std::max(yhi, y);
    }
    double* b = box_.data() + 4 * g;
    b[0] = xlo;
    b[1] = ylo;
    b[2] = xhi;
    b[3] = yhi;
  }
}

void World::phase_neighbors() {
  if (!need_rebuild_) {
    // Rebuild when anything moved more than half the skin since the last build.
    const double half = 0.5 * def_.contact.skin;
    if (std::abs(plate_disp_ - ref_plate_disp_) > half) need_rebuild_ = true;
    bool moved = false;
#pragma omp parallel for schedule(static) reduction(|| : moved) if (n_ > kParallelMin)
    for (std::size_t g = 0; g < n_; ++g) {
      const double dx = pos_[3 * g] - ref_pos_[3 * g], dy = pos_[3 * g + 1] - ref_pos_[3 * g + 1];
      const double dphi = std::abs(pos_[3 * g + 2] - ref_pos_[3 * g + 2]);
      moved = moved || (std::sqrt(dx * dx + dy * dy) + dphi * radius_[g] > half);
    }
    need_rebuild_ = need_rebuild_ || moved;
  }
  if (need_rebuild_) rebuild_neighbors();
}

void World::rebuild_neighbors() {
  need_rebuild_ = false;
  ++stats_.rebuilds;
  ref_pos_ = pos_;
  ref_plate_disp_ = plate_disp_;
  const double skin = def_.contact.skin;
  const auto& fx = def_.effects;
  pairs_.clear();
  stats_.neighbour_pairs = 0;
  if (fx.contacts || fx.bonded_contacts) {
    // Cell list over the grains' bounding circles.
    const double rmax = *std::max_element(radius_.begin(), radius_.end());
    const double cell = 2.0 * rmax + skin;
    double xmin = pos_[0], ymin = pos_[1], xmax = pos_[0], ymax = pos_[1];
    for (std::size_t g = 0; g < n_; ++g) {
      xmin = std::min(xmin, pos_[3 * g]);
      xmax = std::max(xmax, pos_[3 * g]);
      ymin = std::min(ymin, pos_[3 * g + 1]);
      ymax = std::max(ymax, pos_[3 * g + 1]);
    }
    const auto nx = static_cast<std::size_t>((xmax - xmin) / cell) + 1;
    const auto ny = static_cast<std::size_t>((ymax - ymin) / cell) + 1;
    std::vector<std::uint32_t> head(nx * ny, UINT32_MAX), next(n_, UINT32_MAX);
    auto cell_of = [&](std::size_t g, std::size_t& cx, std::size_t& cy) {
      cx = std::min(nx - 1, static_cast<std::size_t>((pos_[3 * g] - xmin) / cell));
      cy = std::min(ny - 1, static_cast<std::size_t>((pos_[3 * g + 1] - ymin) / cell));
    };
    for (std::size_t g = n_; g-- > 0;) {
      std::size_t cx, cy;
      cell_of(g, cx, cy);
      next[g] = head[cy * nx + cx];
      head[cy * nx + cx] = static_cast<std::uint32_t>(g);
    }
    for (std::uint32_t i = 0; i < n_; ++i) {
      std::size_t cx, cy;
      cell_of(i, cx, cy);
      for (std::size_t yy = cy > 0 ? cy - 1 : 0; yy <= std::min(ny - 1, cy + 1); ++yy)
        for (std::size_t xx = cx > 0 ? cx - 1 : 0; xx <= std::min(nx - 1, cx + 1); ++xx)
          for (auto j = head[yy * nx + xx]; j != UINT32_MAX; j = next[j]) {
            if (j <= i) continue;
            const double dx = pos_[3 * j] - pos_[3 * i], dy = pos_[3 * j + 1] - pos_[3 * i + 1];
            const double r = radius_[i] + radius_[j] + skin;
            if (dx * dx + dy * dy > r * r) continue;
            bool bonded = false;
            std::int64_t beam = -1;
            for (const auto& [nb, b] : adj_[i])
              if (nb == j) {
                beam = b;
                if (!broken_[b] && fx.beams) bonded = true;
              }
            if (!(bonded ? fx.bonded_contacts : fx.contacts)) continue;
            Pair p{i, j, geometry::SharedEdgeCert{}, damping_scale(mass_[i], mass_[j], grain_contact_), {}};
            // (A chain index holds polygons of up to 256 vertices; larger ones take the general path.)
            if (beam >= 0 && n_vertices_[i] <= geometry::kMaxChainVertices && n_vertices_[j] <= geometry::kMaxChainVertices)
              p.cert = shared_[static_cast<std::size_t>(beam)];
            // Until the next rebuild every point of a grain moves less than skin/2 (the trigger
            // in phase_neighbors), so a gap between the outlines wider than the skin cannot close:
            // such a pair would only ever push zeros. Tessellation neighbours touch (gap ≈ 0).
            if (p.cert.i0 < 0 && geometry::separation_gap(polygon(i), polygon(j)) > skin) continue;
            if (p.cert.i0 >= 0) {
              p.chain = geometry::chain_index(p.cert, n_vertices_[i], n_vertices_[j]);
            } else {
              // Start clipping with the edge of j that faces i (outward normal closest to the
              // direction to i): it usually cuts most.
              const auto Pj = polygon(j);
              const Vec2 d(pos_[3 * i] - pos_[3 * j], pos_[3 * i + 1] - pos_[3 * j + 1]);
              double best = -std::numeric_limits<double>::infinity();
              for (std::size_t k = 0; k < Pj.size(); ++k) {
                const Vec2 e = Pj[k + 1 == Pj.size() ? 0 : k + 1] - Pj[k];
                const double score = (e.y() * d.x() - e.x() * d.y()) / e.norm();
                if (score > best && k < geometry::kMaxChainVertices) {
                  best = score;
                  p.chain.a[0] = static_cast<std::uint8_t>(k);
                }
              }
            }
            pairs_.push_back(p);
          }
    }
    // Deterministic order whatever the traversal.
    std::sort(pairs_.begin(), pairs_.end(),
              [](const Pair& a, const Pair& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
    for (const auto& p : pairs_) stats_.neighbour_pairs += p.cert.i0 >= 0;
    sep_edge_.assign(pairs_.size(), -1);
    layout_pairs();
    layout_sums();
  }
  stats_.pairs = pairs_.size();
  plate_pairs_.clear();
  if (fx.plates) {
    for (std::uint32_t p = 0; p < plates_.size(); ++p) {
      const Vec2 c = 0.25 * (plate_poly_[p][0] + plate_poly_[p][1] + plate_poly_[p][2] + plate_poly_[p][3]);
      const double rp = plates_[p].side * std::sqrt(0.5);
      for (std::uint32_t g = 0; g < n_; ++g) {
        const double dx = pos_[3 * g] - c.x(), dy = pos_[3 * g + 1] - c.y();
        const double r = rp + radius_[g] + skin;
        if (dx * dx + dy * dy <= r * r) plate_pairs_.emplace_back(p, g);
      }
    }
  }
}

template <bool KV>
void World::beams_range(std::size_t s0, std::size_t s1, double& u, double& p) {
  const BeamBatch batch{slot_.data(), &lanes_, pos_.data(), vel_.data(), eta_, beam_push_.push};
  if (avx2_)
    beam_batch_avx2<KV>(batch, s0, s1, u, p);
  else
    beam_batch_scalar<KV>(batch, s0, s1, u, p);
}

template <bool Damping, bool Friction>
void World::contacts_range(std::size_t s0, std::size_t s1, TileSums& part) {
  auto apply = [&](std::size_t s, const geometry::Overlap& o) {
    const Pair& pr = pairs_[s];
    const std::uint32_t i = pr.i, j = pr.j;
    sep_edge_[s] = -1;
    const ContactBody bi{{pos_[3 * i], pos_[3 * i + 1]}, {vel_[3 * i], vel_[3 * i + 1]}, vel_[3 * i + 2], mass_[i]};
    const ContactBody bj{{pos_[3 * j], pos_[3 * j + 1]}, {vel_[3 * j], vel_[3 * j + 1]}, vel_[3 * j + 2], mass_[j]};
    const ContactForce f = contact_force_scaled<Damping, Friction>(o, bi, bj, grain_contact_, pr.damp_scale);
    // The serial scatter this replaces did force_i -= f_j: the same as adding -1 × f_j (sum_grain).
    pair_push_.push[s] = Push{f.f_j.x(), f.f_j.y(), {f.tau_i, f.tau_j}};
    // Powers at the contact point: elastic part into the "spring", damping parts dissipated.
    part.pe += -f.fn_elastic * f.vn;
    part.pd += -(f.fn_damping * f.vn + f.ft * f.vt);
    ++part.evaluated;
    part.multi += o.n_crossings > 2;
    part.no_chord += o.n_crossings < 2;
    part.max_area = std::max(part.max_area, o.area);
  };
  // The general clipper, for pairs without a certificate that holds now. Cached separating
  // edge: most candidate pairs stay separated by the edge line that separated them last step.
  auto generic = [&](std::size_t s) {
    const Pair& pr = pairs_[s];
    const auto pi = polygon(pr.i);
    const auto pj = polygon(pr.j);
    std::int32_t& sep = sep_edge_[s];
    if (sep >= 0) {
      const auto k = static_cast<std::size_t>(sep);
      if (k < pi.size() ? geometry::edge_separates(pi, k, pj) : geometry::edge_separates(pj, k - pi.size(), pi))
        return;
    }
    const Vec2 Ri{pos_[3 * pr.i], pos_[3 * pr.i + 1]}, Rj{pos_[3 * pr.j], pos_[3 * pr.j + 1]};
    const geometry::Overlap o = geometry::overlap_from_edge(pi, pj, Ri, Rj, min_area_, pr.first_edge());
    if (!o.valid) {
      sep = geometry::find_separating_edge(pi, pj);
      return;
    }
    apply(s, o);
  };
  // With AVX2, every pair of certified tessellation neighbours goes to the lanes of the
  // vector kernel (certificate tests, overlap and force, neighbour_batch.hpp), a batch at a
  // time, applied in pair order within the batch; the few lanes it hands back take
  // neighbour_overlap, those whose certificate does not hold now the general clipper.
  thread_local NeighbourLanes lanes;
  lanes.n = 0;
  auto flush = [&] {
    if (lanes.n == 0) return;
    if (avx512_)
      neighbour_contacts_avx512<Damping, Friction>(lanes, grain_contact_, min_area_);
    else
      neighbour_contacts_avx2<Damping, Friction>(lanes, grain_contact_, min_area_);
    for (std::size_t l = 0; l < lanes.n; ++l) {
      const std::size_t s = lanes.pair[l];
      const double status = lanes.status[l];
      if (status >= NeighbourLanes::kHandBack) {  // rare: decided by the scalar rules
        const Pair& pr = pairs_[s];
        const std::uint32_t i = pr.i, j = pr.j;
        if (status == NeighbourLanes::kGeneric) {
          generic(s);
          continue;
        }
        geometry::Overlap o;
        geometry::neighbour_overlap(polygon(i), polygon(j), {pos_[3 * i], pos_[3 * i + 1]},
                                    {pos_[3 * j], pos_[3 * j + 1]}, pos_[3 * i + 2] - pos_[3 * j + 2], pr.cert,
                                    min_area_, o);
        if (o.valid) apply(s, o);
        continue;
      }
      // kContact or kNone, without a branch: a lane with no contact holds zeros.
      const bool contact = status == NeighbourLanes::kContact;
      sep_edge_[s] = contact ? -1 : sep_edge_[s];
      pair_push_.push[s] = Push{lanes.fjx[l], lanes.fjy[l], {lanes.tau_i[l], lanes.tau_j[l]}};
      part.pe += lanes.p_el[l];
      part.pd += lanes.p_dis[l];
      part.evaluated += contact;
      part.max_area = std::max(part.max_area, lanes.area[l]);
    }
    lanes.n = 0;
  };
  for (std::size_t s = s0; s < s1; ++s) {
    const Pair& pr = pairs_[s];
    const std::uint32_t i = pr.i, j = pr.j;
    // No force unless a contact is found below (a lane's result overwrites this in flush).
    pair_push_.push[s] = Push{0.0, 0.0, {0.0, 0.0}};
    if (pr.cert.i0 >= 0) {
      // Tessellation neighbours near their rest shapes: the O(1) test and overlap.
      if (avx2_) {
        // The pair takes the next lane, which is kept unless the pair is apart under its
        // certificate (no force); put forms φ_i - φ_j itself.
        lanes.put(polygon(i).data(), polygon(j).data(), pr.chain, pr.cert, pos_.data() + 3 * i, pos_.data() + 3 * j,
                  vel_.data() + 3 * i, vel_.data() + 3 * j, pr.damp_scale, static_cast<std::uint32_t>(s));
        if (lanes.n == NeighbourLanes::W) flush();
        continue;
      }
      const double dphi = pos_[3 * i + 2] - pos_[3 * j + 2];
      geometry::Overlap o;
      const auto res = geometry::neighbour_overlap(polygon(i), polygon(j), {pos_[3 * i], pos_[3 * i + 1]},
                                                   {pos_[3 * j], pos_[3 * j + 1]}, dphi, pr.cert, min_area_, o);
      if (res == geometry::NeighbourResult::separated) continue;
      if (res == geometry::NeighbourResult::computed) {
        if (o.valid) apply(s, o);
        continue;
      }
    } else {
      const double* bxi = box_.data() + 4 * i;
      const double* bxj = box_.data() + 4 * j;
      if (bxi[0] > bxj[2] || bxj[0] > bxi[2] || bxi[1] > bxj[3] || bxj[1] > bxi[3]) continue;
    }
    generic(s);
  }
  flush();
}

void World::sum_grain(std::size_t g) {
  // Beams then contacts, each in ascending item order (see Pushes).
  if (avx2_)
    sum_pushes_avx2(push_store_.data(), sum_order_.data(), sum_start_[g], sum_start_[g + 1], &force_[3 * g]);
  else
    sum_pushes(push_store_.data(), sum_order_.data(), sum_start_[g], sum_start_[g + 1], &force_[3 * g]);
}

std::uint32_t World::first_partner(std::size_t g) const {
  // Items are sorted by (i, j) and j_slot by (j, i): the first item with j = g has the smallest i.
  std::uint32_t lo = static_cast<std::uint32_t>(g);
  if (beam_push_.laid_out() && beam_push_.j_start[g] < beam_push_.j_start[g + 1])
    lo = std::min(lo, slot_[beam_push_.j_slot[beam_push_.j_start[g]]].i);
  if (pair_push_.laid_out() && pair_push_.j_start[g] < pair_push_.j_start[g + 1])
    lo = std::min(lo, pairs_[pair_push_.j_slot[pair_push_.j_start[g]]].i);
  return lo;
}

void World::phase_forces() {
  // One pass over tiles of kTileGrains grains in grain order: the tile's beams and contact pairs
  // (the items whose i lies in the tile; items are sorted by (i, j)), then the force sums of its
  // grains, while their pushes are still in the cache. A grain's items are those where it is i
  // (this tile) and those where it is j, whose i is smaller: done in this tile or an earlier
  // one. Each thread takes one contiguous range of tiles, balanced by the time each tile took
  // in the last step (a bent bar overlaps on its compressed side: equal counts are not equal
  // work); a grain with an item in an earlier thread's range is summed after the pass. Sums are
  // formed per tile (fixed, whatever the thread count) and then in tile order, so the results
  // do not depend on the thread count or on the split, and each grain's force is summed in the
  // same order as by a serial scatter. The wall time of the pass is shared among the beams,
  // contacts and sum_forces phases in proportion to the time the threads spent in each.
  const auto t_pass = Clock::now();
  const std::size_t ntiles = (n_ + kTileGrains - 1) / kTileGrains;
  tile_sums_.assign(ntiles, TileSums{});
  int nt = 1;
#ifdef _OPENMP
  if (n_ > kParallelMin) nt = std::max(1, omp_get_max_threads());
#endif
  if (tile_work_.size() != ntiles) tile_work_.assign(ntiles, 1.0);
  split_.assign(static_cast<std::size_t>(nt) + 1, ntiles);
  split_[0] = 0;
  {
    double total = 0.0;
    for (std::size_t t = 0; t < ntiles; ++t) total += tile_work_[t];
    double acc = 0.0;
    std::size_t r = 1;
    for (std::size_t t = 0; t < ntiles && r < static_cast<std::size_t>(nt); ++t) {
      acc += tile_work_[t];
      while (r < static_cast<std::size_t>(nt) && acc >= total * static_cast<double>(r) / nt) split_[r++] = t + 1;
    }
  }
  deferred_.resize(static_cast<std::size_t>(nt));
  sub_seconds_.assign(3 * static_cast<std::size_t>(nt), 0.0);
  const bool beams = !slot_.empty() && beams_fn_ != nullptr, contacts = !pairs_.empty() && contacts_fn_ != nullptr;
#pragma omp parallel num_threads(nt) if (nt > 1)
  {
#ifdef _OPENMP
    // Should the runtime give fewer threads than asked for, the ones it gives take every range.
    const auto tid = static_cast<std::size_t>(omp_get_thread_num());
    const auto got = static_cast<std::size_t>(omp_get_num_threads());
#else
    const std::size_t tid = 0, got = 1;
#endif
    double* sub = sub_seconds_.data() + 3 * tid;
    for (std::size_t range = tid; range < static_cast<std::size_t>(nt); range += got) {
      std::vector<std::uint32_t>& deferred = deferred_[range];
      deferred.clear();
      const std::size_t range_start = split_[range] * kTileGrains;
      for (std::size_t t = split_[range]; t < split_[range + 1]; ++t) {
        const std::size_t g0 = t * kTileGrains, g1 = std::min(n_, g0 + kTileGrains);
        TileSums& part = tile_sums_[t];
        const auto c0 = Clock::now();
        if (beams) (this->*beams_fn_)(beam_push_.i_start[g0], beam_push_.i_start[g1], part.u, part.p_beam);
        const auto c1 = Clock::now();
        if (contacts) (this->*contacts_fn_)(pair_push_.i_start[g0], pair_push_.i_start[g1], part);
        const auto c2 = Clock::now();
        for (std::size_t g = g0; g < g1; ++g) {
          if (range_start > 0 && first_partner_[g] < range_start)
            deferred.push_back(static_cast<std::uint32_t>(g));
          else
            sum_grain(g);
        }
        const auto c3 = Clock::now();
        sub[0] += std::chrono::duration<double>(c1 - c0).count();
        sub[1] += std::chrono::duration<double>(c2 - c1).count();
        sub[2] += std::chrono::duration<double>(c3 - c2).count();
        tile_work_[t] = std::chrono::duration<double>(c3 - c0).count();
      }
    }
  }  // omp parallel
  const auto t_sums = Clock::now();
  for (const auto& d : deferred_)
    for (const std::uint32_t g : d) sum_grain(g);
  double u = 0.0, pb = 0.0, pe = 0.0, pd = 0.0;
  for (const TileSums& part : tile_sums_) {
    u += part.u;
    pb += part.p_beam;
    pe += part.pe;
    pd += part.pd;
    stats_.evaluated += part.evaluated;
    stats_.multi_crossing += part.multi;
    stats_.no_chord += part.no_chord;
    stats_.max_pair_overlap = std::max(stats_.max_pair_overlap, part.max_area);
  }
  u_beam_step_ = u;
  if (def_.effects.beams && def_.effects.beam_damping) acc_energy_.dissipated += pb * ts_.dt;
  acc_energy_.contact_elastic += pe * ts_.dt;
  acc_energy_.dissipated += pd * ts_.dt;
  const auto t_end = Clock::now();
  double part_s[3] = {0.0, 0.0, 0.0};
  for (std::size_t k = 0; k < sub_seconds_.size(); ++k) part_s[k % 3] += sub_seconds_[k];
  part_s[2] += std::chrono::duration<double>(t_end - t_sums).count();
  const double wall = std::chrono::duration<double>(t_end - t_pass).count();
  const double busy = part_s[0] + part_s[1] + part_s[2];
  for (std::size_t k = 0; k < 3; ++k)
    if (force_phase_[k] != kNoPhase) phases_[force_phase_[k]].seconds += busy > 0.0 ? wall * part_s[k] / busy : wall / 3.0;
}

template <bool Damping, bool Friction>
void World::phase_plates() {
  const std::size_t m = plate_pairs_.size();
  double fel = 0.0, fdamp = 0.0, pe = 0.0, pd = 0.0, work = 0.0;
  const Vec2 v_top{0.0, -plate_speed_};
  for (std::size_t s = 0; s < m; ++s) {
    const auto [p, g] = plate_pairs_[s];
    const auto pg = polygon(g);
    const auto& pp = plate_poly_[p];
    const Vec2 centre = 0.25 * (pp[0] + pp[1] + pp[2] + pp[3]);
    const Vec2 vp = plates_[p].moving ? v_top : Vec2{0.0, 0.0};
    const ContactBody plate{centre, vp, 0.0, kInfMass};
    const ContactBody grain{{pos_[3 * g], pos_[3 * g + 1]}, {vel_[3 * g], vel_[3 * g + 1]}, vel_[3 * g + 2], mass_[g]};
    const auto o = geometry::overlap_from_edge(pp, pg, plate.R, grain.R, min_area_, 0);
    if (!o.valid) continue;
    const auto f = contact_force<Damping, Friction>(o, plate, grain, plate_contact_);
    force_[3 * g] += f.f_j.x();
    force_[3 * g + 1] += f.f_j.y();
    force_[3 * g + 2] += f.tau_j;
    pe += -f.fn_elastic * f.vn;
    pd += -(f.fn_damping * f.vn + f.ft * f.vt);
    work += f.f_j.dot(vp);
    stats_.max_plate_overlap = std::max(stats_.max_plate_overlap, o.area);
    if (plates_[p].moving) {
      // Force of the bar on the top plate, upward positive (model-brief §4.6).
      fel -= f.fn_elastic * o.normal.y();
      fdamp -= (f.f_j.y() - f.fn_elastic * o.normal.y());
    }
  }
  f_el_ = fel;
  f_damp_ = fdamp;
  acc_energy_.contact_elastic += pe * ts_.dt;
  acc_energy_.dissipated += pd * ts_.dt;
  acc_energy_.plate_work += work * ts_.dt;
}

void World::phase_global_damping() {
  const double g = def_.damping.global;
  double p = 0.0;
  for (std::size_t k = 0; k < 3 * n_; ++k) {
    const double m = dof_mass_[k];
    force_[k] -= g * m * vel_[k];
    p += g * m * vel_[k] * vel_[k];
  }
  acc_energy_.dissipated += p * ts_.dt;
}

void World::phase_correct() {
  const std::size_t nd = 3 * n_;
#pragma omp parallel for simd schedule(static) if (nd > 3 * kParallelMin)
  for (std::size_t k = 0; k < nd; ++k) acc_[k] = force_[k] * inv_mass_[k];
  integ_->correct(acc_, pos_, vel_);
}

BeamResult World::beam_state(std::size_t b) const {
  const std::uint32_t i = bi_[b], j = bj_[b];
  return beam_force_e0<false>({pos_[3 * i], pos_[3 * i + 1]}, {pos_[3 * j], pos_[3 * j + 1]},
                              pos_[3 * i + 2], pos_[3 * j + 2], rest_[b], e0_[b]);
}

void World::phase_breaking() {
  // Breaking rule at the corrected state (seed Eq. (break)); every beam at or above 1 is
  // removed in this step and logged.
  std::size_t broke = 0;
  for (std::size_t r = 0; r < breakable_rank_.size(); ++r) {
    if (rank_broken_[r]) continue;
    const std::uint32_t b = breakable_rank_[r];
    const BeamResult st = beam_state(b);
    const auto& be = sp_.beams[b];
    const FailureIndex fi = failure_index(st.eps, st.theta1, st.theta2, be.eps_th, be.theta_th,
                                          def_.breaking.tension_only);
    if (fi.value < 1.0) continue;
    rank_broken_[r] = 1;
    broken_[b] = 1;
    break_step_[b] = static_cast<std::int64_t>(step_ + 1);
    ++n_broken_;
    ++broke;
    model::BreakEvent ev;
    ev.step = step_ + 1;
    ev.t = t_ + ts_.dt;
    ev.beam = b;
    ev.rank = static_cast<std::uint32_t>(r);
    ev.y = be.y_weak;
    ev.eps = st.eps;
    ev.theta1 = st.theta1;
    ev.theta2 = st.theta2;
    ev.mode = fi.mode;
    ev.energy = st.energy;
    events_.push_back(ev);
    acc_energy_.released += st.energy;
  }
  if (broke == 0) return;
  if (broke > 1) ++multi_break_steps_;
  intact_.erase(std::remove_if(intact_.begin(), intact_.end(), [&](std::uint32_t b) { return broken_[b] != 0; }),
                intact_.end());
  rebuild_beam_slots();
  need_rebuild_ = true;  // the broken pairs now meet as unbonded contacts
  update_tip();
}

void World::update_tip() {
  tip_rank_ = 0;
  while (tip_rank_ < rank_broken_.size() && rank_broken_[tip_rank_]) ++tip_rank_;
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
