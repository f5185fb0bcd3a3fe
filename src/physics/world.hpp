// The World: polygons joined by beams, overlap contacts, three kinematic plates, one time
// integrator, and the breaking rule — assembled from only the effects a scene names.
// The step is a short list of named, timed phases (style.md §2). The World does no I/O.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "geometry/convex.hpp"
#include "model/events.hpp"
#include "model/snapshot.hpp"
#include "model/state_archive.hpp"
#include "model/specimen.hpp"
#include "physics/beam_batch.hpp"
#include "physics/beam_law.hpp"
#include "physics/contact_law.hpp"
#include "physics/integrator.hpp"
#include "physics/shared_edge.hpp"
#include "scene/scene.hpp"

namespace crackle::physics {

/// Energy bookkeeping (model units). Balance: kinetic + beam + contact + dissipated + released
/// = plate_work; residual() is what is left over (integration error).
struct EnergyReport {
  double t = 0.0;
  double kinetic = 0.0;
  double beam_elastic = 0.0;      ///< Σ U_b of intact beams
  double contact_elastic = 0.0;   ///< ∫ -F_el v_n dt over grain and plate contacts
  double plate_work = 0.0;        ///< ∫ F · v_plate dt, work done by the plates
  double dissipated = 0.0;        ///< ∫ power of beam, contact, friction and global damping
  double released = 0.0;          ///< Σ U_b of beams at the moment they broke
  double external_work = 0.0;     ///< ∫ F_ext · v dt of loads set by World::add_external_load (tests)
  [[nodiscard]] double residual() const {
    return plate_work + external_work - (kinetic + beam_elastic + contact_elastic + dissipated + released);
  }
};

struct PhaseTime {
  std::string name;
  double seconds = 0.0;
};

/// Diagnostic counters of the contact geometry (model-brief §11 item 23).
struct ContactStats {
  std::uint64_t evaluated = 0;      ///< overlap polygons computed
  std::uint64_t multi_crossing = 0; ///< more than two boundary crossings
  std::uint64_t no_chord = 0;       ///< fewer than two (nested / degenerate): centre-line normal
  std::uint64_t rebuilds = 0;       ///< neighbour-list rebuilds
  double max_plate_overlap = 0.0;   ///< largest plate–grain overlap area seen [l_p²]
  double max_pair_overlap = 0.0;    ///< largest grain–grain overlap area seen [l_p²]
  std::uint64_t pairs = 0;          ///< candidate grain pairs in the current neighbour list
  std::uint64_t neighbour_pairs = 0;///< of which tessellation neighbours (bonded or broken)
  // contact.bonded_overlap = "shared_edge" (docs/model.md #36): bonded pairs evaluated by the
  // closed form, and those of them handed to the exact clipping (of which by the rotation bound)
  std::uint64_t shared_edge = 0, shared_edge_fallbacks = 0, shared_edge_rotation = 0;
};

/// Stability estimate of the time step.
struct TimeStepInfo {
  double omega_max = 0.0;  ///< Gershgorin bound of the largest angular frequency [1/τ]
  double zeta = 0.0;       ///< damping ratio of the mode that sets the limit
  double h_crit = 0.0;     ///< scheme's stability limit of ω Δt at damping ratio zeta
  double dt_crit = 0.0;    ///< estimated limit of Δt [τ]
  double dt = 0.0;         ///< the step in use
};

/// Estimate of the stability limit for a specimen and scene (no World needed).
TimeStepInfo estimate_time_step(const model::Specimen& sp, const scene::SceneDef& def);

/// The loading plate's speed at time t: v0 (1 − cos(π t/T_r))/2 for t < T_r (`plates.ramp_time`),
/// then v0. A smooth start excites the bar's slow bending modes far less than a jump to v0.
double plate_velocity(const scene::PlatesDef& p, double t);
/// Its displacement, the integral of plate_velocity from 0: v0 (t/2 − T_r/(2π) sin(π t/T_r)) for
/// t < T_r, then v0 (t − T_r/2).
double plate_displacement(const scene::PlatesDef& p, double t);

/// Outcome of one equilibrium solve (World::solve_equilibrium).
struct StaticReport {
  bool converged = false;
  int iterations = 0;         ///< Newton iterations taken
  double residual = 0.0;      ///< largest |F|, |M|/l_p on a grain at the end [E_b t l_p]
  double seconds = 0.0;       ///< wall time of the solve
  bool stalled = false;       ///< accepted below quasi_static.stall_tol after the Newton step stopped descending
  std::string message;        ///< why it did not converge (empty when it did)
};

/// The largest failure index over the intact weak-line beams, and the rank that has it.
struct FailureMax {
  double value = 0.0;
  std::size_t rank = 0;  ///< breakable_count() when no weak-line beam is intact
};

/// Cost and counters of the equilibrium solver (summary.json "quasi_static").
struct StaticStats {
  std::uint64_t solves = 0, iterations = 0, factorizations = 0, line_search_cuts = 0, stalled = 0, damped_relaxations = 0;
  std::uint64_t krylov_iterations = 0;  ///< GMRES iterations (one tangent product and one LU back-substitution each)
  std::uint64_t lu_fallbacks = 0;  ///< gmres Newton steps that did not descend, taken again with the factorized tangent
  std::uint64_t stale_factorizations = 0;  ///< re-factorizations because GMRES needed more than krylov_max iterations
  double seconds = 0.0, assemble_seconds = 0.0, factor_seconds = 0.0, krylov_seconds = 0.0;
  double relaxation_dissipated = 0.0;  ///< energy removed by relaxing ringing states [E_b t l_p²]
  double max_pin_reaction = 0.0;       ///< largest |horizontal force| on the pinned grain at a solve [E_b t l_p]
};

class World {
 public:
  /// Throws scene::SceneError when integrator.dt exceeds the stability limit and
  /// integrator.allow_unstable is false.
  World(const model::Specimen& sp, const scene::SceneDef& def);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  void step();
  /// True when the run should stop (all weak-line beams broken, t_max, max_steps, or a
  /// non-finite state); reason() says which.
  [[nodiscard]] bool finished() const { return !stop_reason_.empty(); }
  [[nodiscard]] const std::string& reason() const { return stop_reason_; }
  /// True when the run was stopped because the integration blew up.
  [[nodiscard]] bool unstable() const { return unstable_; }

  [[nodiscard]] std::uint64_t step_count() const { return step_; }
  [[nodiscard]] double time() const { return t_; }
  [[nodiscard]] double dt() const { return ts_.dt; }
  [[nodiscard]] const TimeStepInfo& time_step_info() const { return ts_; }
  [[nodiscard]] double deflection() const { return plate_disp_; }
  [[nodiscard]] const std::vector<model::BreakEvent>& events() const { return events_; }
  [[nodiscard]] std::size_t broken_count() const { return n_broken_; }
  [[nodiscard]] std::size_t breakable_count() const { return breakable_rank_.size(); }
  [[nodiscard]] std::uint64_t multi_break_steps() const { return multi_break_steps_; }
  [[nodiscard]] model::ForceSample force_sample() const;
  [[nodiscard]] EnergyReport energy() const;
  [[nodiscard]] model::Snapshot snapshot(const std::vector<model::ForceSample>& history) const;
  [[nodiscard]] std::vector<PhaseTime> phase_times() const;
  [[nodiscard]] const ContactStats& contact_stats() const { return stats_; }
  [[nodiscard]] std::size_t grain_count() const { return n_; }
  /// Positions (x, y, φ per grain) and velocities, flat.
  [[nodiscard]] const std::vector<double>& positions() const { return pos_; }
  [[nodiscard]] const std::vector<double>& velocities() const { return vel_; }
  /// Names of the phases the scene assembled, in step order.
  [[nodiscard]] std::vector<std::string> phase_names() const;
  /// Crack tip: lowest intact weak-line rank (breakable_count() when all are broken).
  [[nodiscard]] std::size_t tip_rank() const { return tip_rank_; }

  // ---- statics: equilibrium and the quasi-static driving (world_statics.cpp) ------------
  /// Newton's method on the elastic forces (beams, overlap contacts, plates; velocity-dependent
  /// forces vanish at rest) from the current positions, with velocities set to zero first (the
  /// kinetic energy is booked as relaxation dissipation). The plate is held where it is. Ends
  /// with the integrator's history reset to this state at rest. relaxation = true books the
  /// energy the solver removes (kinetic energy, work of the net force) as dissipated; false
  /// leaves the energy account alone (a load advance, booked by book_load_advance).
  StaticReport solve_equilibrium(bool relaxation = true);
  /// The elastic forces at the current positions with the grains at rest, into the force
  /// array; returns their largest component (|F|, |M|/l_p) over the free grains [E_b t l_p].
  double static_residual();
  /// Hold the top plate at displacement d from now on (steps do not move it).
  void hold_plate(double d);
  /// Plate work of a quasi-static load advance δ0 → δ1 between two equilibria with forces F0 and
  /// F1: ½ (F0 + F1)(δ1 - δ0); booked as contact energy less the change of the beams' energy
  /// (no dissipation between breaks in the v0 → 0 limit).
  void book_load_advance(double d0, double f0, double d1, double f1, double u_beam0);
  /// Advance the clock by dt without integrating (loading time δ/v0 of the quasi-static driver).
  void advance_clock(double dt) { t_ += dt; }
  /// Start a dynamic run from here: the plate at d, moving at v0 from now on, grains at the
  /// given velocities (flat, 3 per grain); the clock is set to d/v0.
  void start_moving(double d, const std::vector<double>& vel);
  /// Largest failure index over the intact weak-line beams at the current positions.
  [[nodiscard]] FailureMax max_failure() const;
  /// The linear response dq/dδ of the equilibrium at the current state to the plate
  /// displacement: K dq = ∂F/∂δ with the tangent stiffness K (finite differences of the force
  /// laws). The state must be an equilibrium.
  std::vector<double> load_response();
  /// Smallest s > 0 at which some intact weak-line beam reaches failure index `target` when the
  /// positions move along q + s dq (beam kinematics exact, s found by bisection; the failure
  /// index is convex along the path); +inf when none does within s_max.
  [[nodiscard]] double predict_break(const std::vector<double>& dq, double s_max, double target = 1.0) const;
  /// Largest change of an intact weak-line beam's failure index when the positions move by dq.
  [[nodiscard]] double failure_change(const std::vector<double>& dq) const;
  /// Overwrite the positions (3 per grain), velocities zero (warm starts of the solver).
  void set_positions(const std::vector<double>& q);
  [[nodiscard]] const StaticStats& static_stats() const { return static_stats_; }
  /// Beam elastic energy at the current positions.
  [[nodiscard]] double beam_energy() const;

  /// Stop the run here with this reason; error = true marks it failed (like an unstable run).
  void stop(const std::string& reason, bool error) {
    stop_reason_ = reason;
    unstable_ = unstable_ || error;
  }

  /// The run's whole mutable state into (or, when ar.loading(), out of) a checkpoint
  /// (world_checkpoint.cpp): grain states, integrator history, broken beams, neighbour and plate
  /// lists with their caches, plates, clocks, records, counters, and the quasi-static
  /// preconditioner. Loading needs a World built from the same specimen and scene; the run then
  /// goes on bit for bit as the one that was saved.
  void state(model::StateArchive& ar);

  /// For tests: set the state of grain g (position, angle, velocity, angular velocity).
  void set_grain_state(std::size_t g, const Vec2& x, double phi, const Vec2& v, double omega);
  /// For tests: hold grain g where it is (infinite mass and moment of inertia: it is never
  /// accelerated; its velocity is set to zero). A clamp for cantilevers.
  void fix_grain(std::size_t g);
  /// For tests: a constant external force f and torque on grain g from now on (added to any
  /// earlier load on it). The first call assembles a "loads" phase before "correct"; its work
  /// is EnergyReport::external_work.
  void add_external_load(std::size_t g, const Vec2& f, double torque);

 private:
  struct Phase {
    std::string name;
    void (World::*run)();  // nullptr: timed by the pass that does its work (phase_forces)
    double seconds = 0.0;
  };
  // phases
  void phase_predict();
  void phase_move_plates();
  void place_plates();  // the plates' polygons at plate_disp_
  void phase_vertices();
  void phase_neighbors();
  void phase_forces();  // beams, contacts and sum_forces, tile by tile
  template <bool KV> void beams_range(std::size_t s0, std::size_t s1, double& u, double& p);
  struct TileSums;
  template <bool Damping, bool Friction> void contacts_range(std::size_t s0, std::size_t s1, TileSums& part);
  void sum_grain(std::size_t g);
  [[nodiscard]] std::uint32_t first_partner(std::size_t g) const;
  template <bool Damping, bool Friction> void phase_plates();
  void phase_global_damping();
  void phase_loads();
  void phase_correct();
  void phase_breaking();

  void rebuild_neighbors();
  void rebuild_beam_slots();
  void layout_pairs();  // pair_push_ laid out over pairs_
  void relayout();  // after loading a checkpoint: the pair and beam layouts of the loaded lists
  void check_health();
  void update_tip();
  [[nodiscard]] BeamResult beam_state(std::size_t b) const;
  [[nodiscard]] std::span<const Vec2> polygon(std::uint32_t g) const {
    return {verts_.data() + first_vertex_[g], n_vertices_[g]};
  }

  // statics (world_statics.cpp)
  struct Tangent;  // sparse tangent stiffness and its factorization
  struct TangentDeleter {
    void operator()(Tangent* t) const;
  };
  std::unique_ptr<Tangent, TangentDeleter> tangent_;
  void assemble_tangent();
  void tangent_state(model::StateArchive& ar);  // the preconditioner's matrices (world_statics.cpp)
  /// Solves K x = b for the tangent K = -∂F/∂q at pos_, whose forces are f0 (quasi_static.linear_solver).
  bool solve_tangent(const Eigen::VectorXd& b, const std::vector<double>& f0, Eigen::VectorXd& x, bool exact = false);
  bool gmres(const Eigen::VectorXd& b, const std::vector<double>& f0, Eigen::VectorXd& x);
  void tangent_times(const Eigen::VectorXd& v, const std::vector<double>& f0, Eigen::VectorXd& out);
  void newton(StaticReport& rep, double& r, int& it);
  void damped_relaxation(std::int64_t steps, double gamma);
  /// Failure index of the beam of weak-line rank r at the positions q + s dq.
  [[nodiscard]] double failure_along(std::size_t r, const std::vector<double>& dq, double s) const;
  void pose_vertices(std::uint32_t g, const double* q, std::vector<Vec2>& out) const;
  StaticStats static_stats_;
  [[nodiscard]] std::size_t pinned_dof() const;
  std::size_t pin_dof_ = static_cast<std::size_t>(-1);  // statics: x of one grain held (pinned_dof)
  /// Degrees of freedom the statics solve for: not held by fix_grain, not the pinned x.
  [[nodiscard]] bool free_dof(std::size_t k) const { return inv_mass_[k] > 0.0 && k != pin_dof_; }
  bool plate_held_ = false;
  double move_origin_t_ = 0.0, move_origin_d_ = 0.0;  // start_moving: disp = d0 + v0 (t - t0)
  bool moving_from_origin_ = false;

  const model::Specimen& sp_;
  scene::SceneDef def_;
  std::size_t n_ = 0;
  TimeStepInfo ts_;
  std::unique_ptr<Integrator> integ_;
  std::vector<Phase> phases_;
  bool sum_forces_ = false;  // a sum_forces phase writes force_ (else predict zeroes it)

  // grain state, 3 dof per grain (x, y, φ)
  std::vector<double> pos_, vel_, force_, acc_, inv_mass_, dof_mass_;  // dof_mass_: m, m, I per grain
  std::vector<double> mass_, inertia_, radius_;
  std::vector<std::pair<std::uint32_t, std::array<double, 3>>> loads_;  // external loads (tests)
  // grain geometry, refreshed every step by phase_vertices: world-frame vertices (Specimen
  // offsets) and bounding boxes (x_lo, y_lo, x_hi, y_hi per grain)
  std::vector<Vec2> verts_;
  std::vector<std::uint32_t> first_vertex_, n_vertices_;
  std::vector<double> box_;

  // beams. Cold, by beam id: end grains, rest state, rest direction, broken flag.
  std::vector<std::uint32_t> bi_, bj_;
  std::vector<BeamRest> rest_;
  std::vector<Vec2> e0_;
  std::vector<std::uint8_t> broken_;
  std::vector<std::int64_t> break_step_;
  std::vector<std::int32_t> breakable_rank_of_;  // beam id -> rank or -1
  std::vector<std::uint32_t> breakable_rank_;    // rank -> beam id
  std::vector<std::uint8_t> rank_broken_;
  double eta_ = 0.0;
  // Hot, per slot of the intact beams (ascending id), rebuilt when beams break.
  std::vector<std::uint32_t> intact_;  // intact beam ids, ascending
  std::vector<BeamSlot> slot_;
  BeamLanes lanes_;         // slot_ as one array per quantity, for the AVX2 kernel
  // run.simd and the processor has AVX2: beams by beam_batch_avx2 (bit for bit the scalar law),
  // certified-neighbour contacts by neighbour_contacts_avx2, or _avx512 where the processor has it
  // and run.simd_isa allows it (the same to round-off as the scalar path; the two widths the same
  // bits)
  bool avx2_ = false, avx512_ = false;
  /// The items' pushes (one Push per item: the force on its j and both moments), laid out so
  /// that each grain sums its own in ascending item order — the order of a serial scatter over
  /// the items, so the sums are the same bit for bit whatever the thread count. Items are sorted
  /// by (i, j): for grain g the items where g is j (i < g) come first, sorted by i, then those
  /// where g is i, which are contiguous. push[s] is written in item order (a thread writes only
  /// the cache lines of its own items: no false sharing); j_slot lists the items sorted by (j, i),
  /// j_start[g] … j_start[g + 1] and i_start[g] … i_start[g + 1] bound grain g's. An item that
  /// exerts no force pushes zeros, which leave a sum that starts at +0 unchanged bit for bit
  /// (−0 on the i side too: a sum that starts at +0 never becomes −0).
  ///
  /// push points into push_store_ (beams, then pairs; layout_sums), and sum_order_ lists, grain
  /// after grain (grain g: sum_start_[g] … sum_start_[g + 1]), 2 × (place in push_store_) + side
  /// (0: the grain is the item's i and takes −f and m[0]; 1: its j, f and m[1]) in the order they
  /// are summed: beams' j-items, beams' i-items, pairs' j-items, pairs' i-items, each in ascending
  /// item order. One list per grain is one loop with one exit to predict instead of four; −1 × f
  /// is −f exactly, so the sums are those of separate pushes on i and on j.
  struct Pushes {
    Push* push = nullptr;
    std::vector<std::uint32_t> j_slot, i_start, j_start;
    template <class Ends> void layout(std::size_t n_grains, std::size_t m, Ends ends);
    [[nodiscard]] std::size_t items() const { return j_slot.size(); }
    [[nodiscard]] bool laid_out() const { return !i_start.empty(); }  // not before the first layout
  };
  void layout_sums();
  std::vector<Push> push_store_;
  std::vector<std::uint32_t> sum_order_, sum_start_;
  std::vector<std::uint32_t> first_partner_;  // per grain: first_partner(g), kept by layout_sums
  Pushes beam_push_;

  // contacts
  // Per beam id: the shared edge of its two cells and the certificate of the O(1) overlap
  // (geometry::neighbour_overlap); i0 < 0 when the cells' outlines do not allow it.
  std::vector<geometry::SharedEdgeCert> shared_;
  static geometry::SharedEdgeCert find_shared_edge(const model::Specimen& sp, const model::Beam& b);
  struct Pair {  // 56 bytes: the contacts pass reads the whole list every step
    std::uint32_t i, j;
    geometry::SharedEdgeCert cert;  // i0 < 0: not tessellation neighbours (or no certificate)
    double damp_scale;              // sqrt(m_eff E t), see contact_force_scaled
    // With a certificate: the chains around the shared edge. Without: chain.a[0] is the edge of
    // j the generic clipping starts with (first_edge()).
    geometry::ChainIndex chain;
    /// The edge of j the general clipper starts with: the shared edge for neighbours.
    [[nodiscard]] std::size_t first_edge() const {
      return cert.i0 >= 0 ? static_cast<std::size_t>(cert.j0) : std::size_t{chain.a[0]};
    }
  };
  static_assert(sizeof(Pair) == 56);
  std::vector<Pair> pairs_;
  Pushes pair_push_;
  // contact.bonded_overlap = "shared_edge": the model's rest constants, and the pairs it evaluates
  // (the bonded certified pairs whose constants are valid; laid out with the pairs, layout_pairs)
  bool shared_edge_ = false;
  std::vector<SharedEdgeRest> shared_rest_;  // per beam id
  // The shared-edge constants of pair p's intact bond, or null: the pair takes the exact clipping
  // (not certified, unbonded, the bond broken or beams off, or no valid constants).
  const SharedEdgeRest* sliver_rest(const Pair& p) const;
  SliverBatch sliver_batch_;                 // the bonded pairs the model evaluates, by slot
  // The other pairs, ascending by slot, with their grains: the contacts pass visits them sparsely,
  // and a read of the 56-byte Pair record for i and j alone missed the cache (most are settled by
  // the bounding boxes).
  struct OtherPair {
    std::uint32_t slot, i, j, certified;  // certified: cert.i0 >= 0 (a broken or unmodelled bond)
  };
  std::vector<OtherPair> others_;
  std::vector<std::uint8_t> sliver_status_;  // per batch entry, written by the batch
  // The batch folded into the beams (layout_sums, when every entry's beam is intact and beams and
  // their phase are on): an entry's beam and sliver are computed together and pushed as one, to
  // the beam's place; the entries' pair places are left out of the sums, and beams_range skips
  // the folded beams (beam_folded_, per beam place). A fallback's exact push is added to its
  // beam's after the contacts pass.
  bool fold_ = false, fold_kv_ = false;
  std::vector<std::uint8_t> beam_folded_;
  std::vector<std::int32_t> sep_edge_;  // per pair: last separating edge (find_separating_edge), -1: none
  // The forces pass. Per tile of grains: partial sums (beam energy and Kelvin–Voigt power,
  // contact powers and statistics), so that reductions do not depend on the thread count, and
  // the time the tile took in the last step [s] (the split among threads).
  struct TileSums {
    double u = 0.0, p_beam = 0.0, pe = 0.0, pd = 0.0, max_area = 0.0;
    std::uint64_t evaluated = 0, multi = 0, no_chord = 0;
    std::uint64_t sliver = 0, fallback = 0, rotation = 0;  // shared-edge model
  };
  std::vector<TileSums> tile_sums_;
  std::vector<double> tile_work_;
  std::vector<std::size_t> split_;                   // per thread: first tile of its range
  std::vector<std::vector<std::uint32_t>> deferred_;  // per range: grains summed after the pass
  std::vector<double> sub_seconds_;                  // per thread: beams, contacts, sums [s]
  void (World::*beams_fn_)(std::size_t, std::size_t, double&, double&) = nullptr;
  void (World::*contacts_fn_)(std::size_t, std::size_t, TileSums&) = nullptr;
  static constexpr std::size_t kNoPhase = static_cast<std::size_t>(-1);
  std::array<std::size_t, 3> force_phase_{kNoPhase, kNoPhase, kNoPhase};  // beams, contacts, sum_forces
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> adj_;  // grain -> (nbr, beam)
  std::vector<double> ref_pos_;  // positions at the last rebuild
  double ref_plate_disp_ = 0.0;
  bool need_rebuild_ = true;
  double min_area_ = 0.0;  // overlaps below this area are no contact [l_p²·cell²]
  ContactParams grain_contact_, plate_contact_;

  // plates
  std::vector<model::Plate> plates_;
  std::vector<std::vector<Vec2>> plate_poly_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> plate_pairs_;  // (plate, grain)
  double plate_disp_ = 0.0;
  double plate_speed_ = 0.0;  ///< the top plate's speed at t + Δt (set by move_plates)

  // records
  std::uint64_t step_ = 0;
  double t_ = 0.0;
  std::vector<model::BreakEvent> events_;
  std::size_t n_broken_ = 0;
  std::size_t tip_rank_ = 0;
  std::uint64_t multi_break_steps_ = 0;
  double f_el_ = 0.0, f_damp_ = 0.0;  // force on the top plate at the last step
  double u_beam_step_ = 0.0;
  EnergyReport acc_energy_;            // integrated parts
  double initial_energy_ = 0.0;        // K + U at step 0
  ContactStats stats_;
  std::string stop_reason_;
  bool unstable_ = false;
};

}  // namespace crackle::physics
