#include "physics/world.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace crackle::physics {
namespace {

constexpr double kInfMass = std::numeric_limits<double>::infinity();
constexpr double kMinOverlapArea = 1e-10;  // l_p²: below this, no contact (model-brief §4.1)
// Loops shorter than this run on one thread: a fork/join costs more than it saves.
constexpr std::size_t kParallelMin = 4096;

using Clock = std::chrono::steady_clock;

double radius_of(std::span<const Vec2> local) {
  double r = 0.0;
  for (const Vec2& v : local) r = std::max(r, v.norm());
  return r;
}

/// True when max_i a·x ≤ min_j a·x: polygon i lies on the low side of a line ⟂ a, j on the
/// high side (touching counts as separated: the overlap area is then zero).
bool separated_along(const Vec2& a, std::span<const Vec2> pi, std::span<const Vec2> pj) {
  double hi = -std::numeric_limits<double>::infinity();
  for (const Vec2& v : pi) hi = std::max(hi, a.dot(v));
  for (const Vec2& v : pj)
    if (a.dot(v) < hi) return false;
  return true;
}

/// An edge normal of either polygon that separates them (separating axis theorem), or NaN
/// when none does (the polygons overlap by less than the contact threshold).
Vec2 find_separating_axis(std::span<const Vec2> pi, std::span<const Vec2> pj) {
  for (int side = 0; side < 2; ++side) {
    const auto P = side == 0 ? pi : pj;
    for (std::size_t k = 0; k < P.size(); ++k) {
      const Vec2 e = P[(k + 1) % P.size()] - P[k];
      Vec2 a{e.y(), -e.x()};  // outward normal of a CCW edge
      if (side == 1) a = -a;  // axis oriented from i to j
      if (separated_along(a, pi, pj)) return a;
    }
  }
  return Vec2{std::nan(""), 0.0};
}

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
  ts_ = estimate_time_step(sp, def);
  if (def.integrator.dt > ts_.dt_crit && !def.integrator.allow_unstable)
    throw scene::SceneError(fmt::format(
        "{}: key 'integrator.dt': expected a time step below the stability limit {:.4g} τ "
        "(ω_max ≤ {:.4g}/τ, {} limit ωΔt = {:.4g}, damping ratio {:.3g}), got {:.4g}; "
        "use integrator.dt = 0 for dt_fraction × limit, or set integrator.allow_unstable = true",
        def.source, ts_.dt_crit, ts_.omega_max, def.integrator.scheme, ts_.h_crit, ts_.zeta,
        def.integrator.dt));

#ifdef _OPENMP
  if (def.run.threads > 0) omp_set_num_threads(static_cast<int>(def.run.threads));
  scratch_.resize(static_cast<std::size_t>(omp_get_max_threads()));
#else
  scratch_.resize(1);
#endif
  for (auto& s : scratch_) s.reserve(64);

  pos_.assign(3 * n_, 0.0);
  vel_.assign(3 * n_, 0.0);
  force_.assign(3 * n_, 0.0);
  acc_.assign(3 * n_, 0.0);
  inv_mass_.assign(3 * n_, 0.0);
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
    radius_[g] = radius_of(sp.local_vertices(g));
  }
  verts_.resize(sp.vertices.size());
  for (std::size_t g = 0; g < n_; ++g) {
    const auto local = sp.local_vertices(g);
    for (std::size_t k = 0; k < local.size(); ++k)
      verts_[sp.grains[g].first_vertex + k] = sp.grains[g].centroid + local[k];
  }

  const std::size_t nb = sp.beams.size();
  bi_.resize(nb);
  bj_.resize(nb);
  rest_.resize(nb);
  broken_.assign(nb, 0);
  break_step_.assign(nb, -1);
  breakable_rank_of_.assign(nb, -1);
  adj_.resize(n_);
  const double Eb = def.material.beam_modulus;
  for (std::size_t b = 0; b < nb; ++b) {
    const auto& be = sp.beams[b];
    bi_[b] = be.i;
    bj_[b] = be.j;
    rest_[b] = BeamRest{be.l0, be.angle0, Eb * be.area, Eb * be.second_moment};
    adj_[be.i].emplace_back(be.j, static_cast<std::uint32_t>(b));
    adj_[be.j].emplace_back(be.i, static_cast<std::uint32_t>(b));
  }
  if (def.effects.beams)
    for (std::uint32_t b = 0; b < nb; ++b) intact_.push_back(b);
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
  phases_.push_back({"predict", &World::phase_predict});
  if (fx.plates) phases_.push_back({"move_plates", &World::phase_move_plates});
  if (any_contacts || fx.plates) {
    phases_.push_back({"vertices", &World::phase_vertices});
    phases_.push_back({"neighbors", &World::phase_neighbors});
  }
  if (fx.beams)
    phases_.push_back({"beams", fx.beam_damping ? &World::phase_beams<true> : &World::phase_beams<false>});
  if (any_contacts)
    phases_.push_back({"contacts", damp ? (fric ? &World::phase_contacts<true, true> : &World::phase_contacts<true, false>)
                                        : (fric ? &World::phase_contacts<false, true> : &World::phase_contacts<false, false>)});
  if (fx.plates)
    phases_.push_back({"plates", damp ? (fric ? &World::phase_plates<true, true> : &World::phase_plates<true, false>)
                                      : (fric ? &World::phase_plates<false, true> : &World::phase_plates<false, false>)});
  if (fx.global_damping) phases_.push_back({"global_damping", &World::phase_global_damping});
  phases_.push_back({"correct", &World::phase_correct});
  if (fx.breaking && fx.beams) phases_.push_back({"breaking", &World::phase_breaking});
  update_tip();
}

World::~World() = default;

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

void World::step() {
  if (finished()) return;
  if (step_ == 0) {
    const auto e = energy();
    initial_energy_ = e.kinetic + e.beam_elastic;
  }
  for (auto& ph : phases_) {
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
  if ((step_ & 63) == 0 || finished()) check_health();
}

void World::check_health() {
  // An unstable integration shows as a non-finite state or as kinetic energy the plates never
  // put in: with every other energy term non-negative, K ≤ W_plates + E(0) must hold.
  bool finite = true;
  for (double q : pos_) finite = finite && std::isfinite(q);
  double k = 0.0;
  for (std::size_t q = 0; q < 3 * n_; ++q) k += 0.5 * vel_[q] * vel_[q] / inv_mass_[q];
  const double budget = 1.5 * (acc_energy_.plate_work + initial_energy_) + 1e-12;
  if (!finite || !std::isfinite(k) || k > budget) {
    unstable_ = true;
    stop_reason_ = fmt::format(
        "unstable: {} at step {} (t = {:.6g}); the time step {:.4g} τ is too large for this "
        "scene (estimated limit {:.4g} τ)",
        finite && std::isfinite(k) ? fmt::format("kinetic energy {:.4g} exceeds the work put in {:.4g}", k,
                                                 acc_energy_.plate_work + initial_energy_)
                                   : std::string("non-finite state"),
        step_, t_, ts_.dt, ts_.dt_crit);
  }
}

// ---- phases ---------------------------------------------------------------------------

void World::phase_predict() {
  integ_->predict(pos_, vel_);
  std::fill(force_.begin(), force_.end(), 0.0);
}

void World::phase_move_plates() {
  // The top plate moves down at v0; the supports are fixed. Evaluated at t + Δt.
  plate_disp_ = def_.plates.speed * (t_ + ts_.dt);
  for (std::size_t p = 0; p < plates_.size(); ++p) {
    model::Plate moved = plates_[p];
    if (moved.moving) moved.centre.y() -= plate_disp_;
    plate_poly_[p] = moved.corners();
  }
}

void World::phase_vertices() {
  for (std::size_t g = 0; g < n_; ++g) {
    const double c = std::cos(pos_[3 * g + 2]), s = std::sin(pos_[3 * g + 2]);
    const Vec2 R{pos_[3 * g], pos_[3 * g + 1]};
    const auto local = sp_.local_vertices(g);
    Vec2* out = verts_.data() + sp_.grains[g].first_vertex;
    for (std::size_t k = 0; k < local.size(); ++k)
      out[k] = R + Vec2{c * local[k].x() - s * local[k].y(), s * local[k].x() + c * local[k].y()};
  }
}

void World::phase_neighbors() {
  if (!need_rebuild_) {
    // Rebuild when anything moved more than half the skin since the last build.
    const double half = 0.5 * def_.contact.skin;
    if (std::abs(plate_disp_ - ref_plate_disp_) > half) need_rebuild_ = true;
    for (std::size_t g = 0; g < n_ && !need_rebuild_; ++g) {
      const double dx = pos_[3 * g] - ref_pos_[3 * g], dy = pos_[3 * g + 1] - ref_pos_[3 * g + 1];
      const double dphi = std::abs(pos_[3 * g + 2] - ref_pos_[3 * g + 2]);
      if (std::sqrt(dx * dx + dy * dy) + dphi * radius_[g] > half) need_rebuild_ = true;
    }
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
            for (const auto& [nb, b] : adj_[i])
              if (nb == j && !broken_[b] && fx.beams) bonded = true;
            if (bonded ? fx.bonded_contacts : fx.contacts) pairs_.push_back({i, j});
          }
    }
    // Deterministic order whatever the traversal.
    std::sort(pairs_.begin(), pairs_.end(),
              [](const Pair& a, const Pair& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
    sep_axis_.assign(pairs_.size(), Vec2{std::nan(""), 0.0});
  }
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
void World::phase_beams() {
  const std::size_t m = intact_.size();
  beam_out_.resize(m);
  if constexpr (KV) beam_power_.resize(m);
#pragma omp parallel for schedule(static) if (m > kParallelMin)
  for (std::size_t s = 0; s < m; ++s) {
    const std::uint32_t b = intact_[s], i = bi_[b], j = bj_[b];
    const Vec2 xi{pos_[3 * i], pos_[3 * i + 1]}, xj{pos_[3 * j], pos_[3 * j + 1]};
    if constexpr (KV) {
      const BeamRates rates{{vel_[3 * i], vel_[3 * i + 1]}, {vel_[3 * j], vel_[3 * j + 1]},
                            vel_[3 * i + 2], vel_[3 * j + 2], eta_};
      beam_out_[s] = beam_force<true>(xi, xj, pos_[3 * i + 2], pos_[3 * j + 2], rest_[b], rates);
      // Kelvin–Voigt dissipation: η ṡᵀ K ṡ with s = (ε, Θ1, Θ2) and
      // K = diag(EA l0) ⊕ (EI/l0)[[4, 2], [2, 4]].
      const Vec2 d = xj - xi;
      const double l = d.norm();
      const Vec2 e = d / l, ep{-e.y(), e.x()};
      const Vec2 dv = rates.vj - rates.vi;
      const double ed = e.dot(dv) / rest_[b].l0, bd = ep.dot(dv) / l;
      const double t1 = rates.omega_i - bd, t2 = rates.omega_j - bd;
      beam_power_[s] = eta_ * (rest_[b].EA * rest_[b].l0 * ed * ed +
                               4.0 * rest_[b].EI / rest_[b].l0 * (t1 * t1 + t1 * t2 + t2 * t2));
    } else {
      beam_out_[s] = beam_force<false>(xi, xj, pos_[3 * i + 2], pos_[3 * j + 2], rest_[b]);
    }
  }
  // Scatter in beam order: the same sums whatever the thread count.
  double u = 0.0, p = 0.0;
  for (std::size_t s = 0; s < m; ++s) {
    const std::uint32_t b = intact_[s], i = bi_[b], j = bj_[b];
    const BeamResult& r = beam_out_[s];
    force_[3 * i] += r.f_i.x();
    force_[3 * i + 1] += r.f_i.y();
    force_[3 * i + 2] += r.m_i;
    force_[3 * j] += r.f_j.x();
    force_[3 * j + 1] += r.f_j.y();
    force_[3 * j + 2] += r.m_j;
    u += r.energy;
    if constexpr (KV) p += beam_power_[s];
  }
  u_beam_step_ = u;
  acc_energy_.dissipated += p * ts_.dt;
}

template <bool Damping, bool Friction>
void World::phase_contacts() {
  const std::size_t m = pairs_.size();
  pair_out_.resize(m);
#pragma omp parallel for schedule(dynamic, 256) if (m > kParallelMin)
  for (std::size_t s = 0; s < m; ++s) {
#ifdef _OPENMP
    auto& scratch = scratch_[static_cast<std::size_t>(omp_get_thread_num())];
#else
    auto& scratch = scratch_[0];
#endif
    const auto [i, j] = pairs_[s];
    PairOut& out = pair_out_[s];
    out.valid = false;
    const auto pi = std::span<const Vec2>(verts_.data() + sp_.grains[i].first_vertex, sp_.grains[i].n_vertices);
    const auto pj = std::span<const Vec2>(verts_.data() + sp_.grains[j].first_vertex, sp_.grains[j].n_vertices);
    // Cached separating axis: most candidate pairs (bonded neighbours in tension, grains
    // across the skin) stay separated along the axis that separated them last step.
    Vec2& axis = sep_axis_[s];
    if (!std::isnan(axis.x()) && separated_along(axis, pi, pj)) continue;
    if (!geometry::boxes_overlap(geometry::bounding_box(pi), geometry::bounding_box(pj))) continue;
    const ContactBody bi{{pos_[3 * i], pos_[3 * i + 1]}, {vel_[3 * i], vel_[3 * i + 1]}, vel_[3 * i + 2], mass_[i]};
    const ContactBody bj{{pos_[3 * j], pos_[3 * j + 1]}, {vel_[3 * j], vel_[3 * j + 1]}, vel_[3 * j + 2], mass_[j]};
    const auto o = geometry::overlap(pi, pj, bi.R, bj.R, kMinOverlapArea, scratch);
    if (!o.valid) {
      axis = find_separating_axis(pi, pj);
      continue;
    }
    axis = Vec2{std::nan(""), 0.0};
    out.valid = true;
    out.crossings = o.n_crossings;
    out.f = contact_force<Damping, Friction>(o, bi, bj, grain_contact_);
    // Powers at the contact point: elastic part into the "spring", damping parts dissipated.
    const Vec2 ai = o.centroid - bi.R, aj = o.centroid - bj.R;
    const Vec2 vrel = (bj.v + bj.omega * Vec2{-aj.y(), aj.x()}) - (bi.v + bi.omega * Vec2{-ai.y(), ai.x()});
    const double vn = vrel.dot(o.normal), vt = vrel.dot(Vec2{-o.normal.y(), o.normal.x()});
    out.p_elastic = -out.f.fn_elastic * vn;
    out.p_damp = -(out.f.fn_damping * vn + out.f.ft * vt);
    out.area = o.area;
  }
  double pe = 0.0, pd = 0.0;
  for (std::size_t s = 0; s < m; ++s) {
    const PairOut& out = pair_out_[s];
    if (!out.valid) continue;
    const auto [i, j] = pairs_[s];
    force_[3 * i] -= out.f.f_j.x();
    force_[3 * i + 1] -= out.f.f_j.y();
    force_[3 * i + 2] += out.f.tau_i;
    force_[3 * j] += out.f.f_j.x();
    force_[3 * j + 1] += out.f.f_j.y();
    force_[3 * j + 2] += out.f.tau_j;
    pe += out.p_elastic;
    pd += out.p_damp;
    ++stats_.evaluated;
    if (out.crossings > 2) ++stats_.multi_crossing;
    if (out.crossings < 2) ++stats_.no_chord;
    stats_.max_pair_overlap = std::max(stats_.max_pair_overlap, out.area);
  }
  acc_energy_.contact_elastic += pe * ts_.dt;
  acc_energy_.dissipated += pd * ts_.dt;
}

template <bool Damping, bool Friction>
void World::phase_plates() {
  const std::size_t m = plate_pairs_.size();
  plate_out_.resize(m);
  auto& scratch = scratch_[0];
  double fel = 0.0, fdamp = 0.0, pe = 0.0, pd = 0.0, work = 0.0;
  const Vec2 v_top{0.0, -def_.plates.speed};
  for (std::size_t s = 0; s < m; ++s) {
    const auto [p, g] = plate_pairs_[s];
    const auto pg = std::span<const Vec2>(verts_.data() + sp_.grains[g].first_vertex, sp_.grains[g].n_vertices);
    const auto& pp = plate_poly_[p];
    const Vec2 centre = 0.25 * (pp[0] + pp[1] + pp[2] + pp[3]);
    const Vec2 vp = plates_[p].moving ? v_top : Vec2{0.0, 0.0};
    const ContactBody plate{centre, vp, 0.0, kInfMass};
    const ContactBody grain{{pos_[3 * g], pos_[3 * g + 1]}, {vel_[3 * g], vel_[3 * g + 1]}, vel_[3 * g + 2], mass_[g]};
    const auto o = geometry::overlap(pp, pg, plate.R, grain.R, kMinOverlapArea, scratch);
    if (!o.valid) continue;
    const auto f = contact_force<Damping, Friction>(o, plate, grain, plate_contact_);
    force_[3 * g] += f.f_j.x();
    force_[3 * g + 1] += f.f_j.y();
    force_[3 * g + 2] += f.tau_j;
    const Vec2 aj = o.centroid - grain.R;
    const Vec2 vrel = (grain.v + grain.omega * Vec2{-aj.y(), aj.x()}) - vp;
    const double vn = vrel.dot(o.normal), vt = vrel.dot(Vec2{-o.normal.y(), o.normal.x()});
    pe += -f.fn_elastic * vn;
    pd += -(f.fn_damping * vn + f.ft * vt);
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
    const double m = 1.0 / inv_mass_[k];
    force_[k] -= g * m * vel_[k];
    p += g * m * vel_[k] * vel_[k];
  }
  acc_energy_.dissipated += p * ts_.dt;
}

void World::phase_correct() {
  for (std::size_t k = 0; k < 3 * n_; ++k) acc_[k] = force_[k] * inv_mass_[k];
  integ_->correct(acc_, pos_, vel_);
}

BeamResult World::beam_state(std::size_t b) const {
  const std::uint32_t i = bi_[b], j = bj_[b];
  return beam_force<false>({pos_[3 * i], pos_[3 * i + 1]}, {pos_[3 * j], pos_[3 * j + 1]},
                           pos_[3 * i + 2], pos_[3 * j + 2], rest_[b]);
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
  for (std::size_t q = 0; q < 3 * n_; ++q) k += 0.5 * vel_[q] * vel_[q] / inv_mass_[q];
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

template void World::phase_beams<true>();
template void World::phase_beams<false>();

}  // namespace crackle::physics
