// The quasi-static driver: the v0 → 0 limit of the three-point bending test (docs/model.md #24).
//
// Between avalanches the bar is at elastic equilibrium for the held plate displacement δ. The
// plate is advanced straight to the δ at which the first intact weak-line beam reaches failure
// index 1 (predicted from the linear response dq/dδ, then bracketed by equilibrium solves until
// the largest index lies in [1, 1 + quasi_static.break_tol]). The avalanche that follows is
// integrated with the World's own integrator and every force law, the plate held, until it has
// died out (quasi_static.quiet_time / kinetic_tol / max_tail); the state is then relaxed to
// equilibrium. A beam left at or above 1 by the relaxation restarts the dynamics at the same δ.
//
// Clock: a load advance Δδ adds Δδ/v0 of loading time; avalanche steps add Δt each. Events,
// force samples and bursts therefore keep their meaning, with waiting times in loading time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "physics/world.hpp"

namespace crackle::physics {

/// Counters of a quasi-static run (summary.json "quasi_static").
struct QuasiStaticStats {
  std::uint64_t load_advances = 0;     ///< loads to a next break
  std::uint64_t advance_solves = 0;    ///< equilibrium solves in load advances (≥ 1 per advance)
  std::uint64_t avalanches = 0;        ///< dynamic episodes started by a load advance
  std::uint64_t retries = 0;           ///< load-advance solves that failed and were retried with half the advance
  std::uint64_t unstable_advances = 0; ///< load advances that found no equilibrium however small (a mechanism): dynamics took over
  std::uint64_t overshoots = 0;        ///< breaks started past a jump of the equilibrium path (index above the window)
  double max_overshoot = 0.0;          ///< largest failure index - 1 of such a start
  std::uint64_t restarts = 0;          ///< relaxations that left a beam at ≥ 1 (dynamics resumed)
  std::uint64_t relax_resumes = 0;     ///< relaxations that found no equilibrium (dynamics resumed from where they stopped)
  std::uint64_t failed_advances = 0;   ///< load advances ended by max_failed_solves (counted in unstable_advances too)
  std::uint64_t tails_cut = 0;         ///< avalanches ended by max_tail with kinetic energy above kinetic_tol
  std::uint64_t dynamic_steps = 0;     ///< integrated steps
  double dynamic_seconds = 0.0;        ///< wall time of the integrated steps
  double load_seconds = 0.0;           ///< wall time of the load advances (solves, predictions)
  double relax_seconds = 0.0;          ///< wall time of the relaxations after avalanches
  double max_residual = 0.0;           ///< largest residual of an accepted equilibrium [E_b t l_p]
};

class QuasiStaticDriver {
 public:
  /// The world must have been built from def with plates.driving = "quasi_static" (or be a
  /// dynamic world that uses the driver only to find the first break, see first_break_state).
  QuasiStaticDriver(World& world, const scene::SceneDef& def);

  /// What one call of advance() did.
  enum class Did {
    step,         ///< one integrated step of an avalanche
    equilibrium,  ///< relaxed after an avalanche, or loaded to the next break: a new equilibrium
    solve,        ///< an equilibrium solve with nothing to log: one of a load advance still under
                  ///< way, or a relaxation that found no equilibrium (the avalanche goes on)
  };
  /// One unit of work. When the run cannot go on (solver failure, no break possible) it stops
  /// the world with a message naming the case (world.finished(), world.unstable()).
  Did advance();
  [[nodiscard]] bool in_avalanche() const { return state_ == State::avalanche; }
  [[nodiscard]] const QuasiStaticStats& stats() const { return stats_; }
  /// The driver's state into or out of a checkpoint (with the World's, World::state).
  void state(model::StateArchive& ar);

  /// Load the bar quasi-statically to the first break, then return the equilibrium at
  /// fraction × its displacement and the quasi-static velocity field v0 dq/dδ there. For the
  /// dynamic driving's start = "first_break". Throws std::runtime_error when it cannot.
  struct StartState {
    double deflection = 0.0, first_break = 0.0;
    std::vector<double> positions, velocities;
  };
  static StartState first_break_state(World& world, const scene::SceneDef& def, double fraction);
  /// Put a dynamic world in that state and set it going: the plate at st.deflection moving at
  /// v0, the grains at st.positions with st.velocities, the clock at δ/v0, and the quiet loading
  /// booked as a quasi-static load advance from rest.
  static void start_dynamic(World& world, const StartState& st);

  /// Test hook: from the n-th relaxation of an avalanche on (1 = the first), report it as finding
  /// no equilibrium, whatever the solver says; 0 = never (the default). Not checkpointed.
  void fail_relaxations_from(std::uint64_t n) { fail_relax_from_ = n; }

 private:
  enum class State { start, loading, avalanche };
  Did advance_once();
  /// The force-peak rules of the analysis (docs/model.md #32, #33) applied to the equilibria as
  /// they come, for the end_deflection stop (#34): called at every equilibrium the run logs.
  void note_equilibrium();
  /// Ends the run at the last equilibrium of a load advance that would take the plate past
  /// quasi_static.end_deflection × the deflection at the force peak (lo: that equilibrium).
  void end_at_deflection_limit(double d_start, double f_start, double u_start, double lo_d, double lo_f);
  /// The load advance to the next break, one equilibrium solve per call (it starts one when none
  /// is under way). The advance has ended when adv_.active is false again: in a break (an
  /// avalanche begins) or with the run stopped (world finished).
  void load_solve();
  void begin_load_advance();
  /// Book the load advance d_start → d (forces f_start, f; beam energy u_start at d_start), advance
  /// the clock by its loading time and start an avalanche there.
  void begin_avalanche(double d_start, double f_start, double u_start, double d, double f);
  void restart_quiet_clock();
  bool end_avalanche();  // false: no equilibrium, the avalanche's dynamics goes on
  bool fail(const std::string& what);

  World& w_;
  scene::SceneDef def_;
  State state_ = State::start;
  QuasiStaticStats stats_;
  std::size_t seen_events_ = 0;
  double last_break_t_ = 0.0;
  double last_increment_ = 0.0;
  double f_max_ = 0.0;                  // largest plate force so far
  double tail_force_ = 0.0;             // sum of the plate force over the steps since the last break
  std::uint64_t tail_steps_ = 0;
  std::uint64_t resumes_ = 0;           // failed relaxations since the last load advance
  std::uint64_t relaxations_ = 0, fail_relax_from_ = 0;  // the test hook fail_relaxations_from
  // A load advance under way (load_solve): its start, the bracket [lo, hi] on the break's δ.
  struct Advance {
    struct Point {
      double d = 0.0, g = 0.0, f = 0.0;
      std::vector<double> q;
    };
    bool active = false;
    double d_start = 0.0, f_start = 0.0, u_start = 0.0;
    Point lo, hi;
    bool bracketed = false;
    int side = 0;                       // Illinois: which end was kept last (-1 lo, +1 hi)
    double glo = 0.0, ghi = 0.0;
    double cap = 0.0;                   // largest advance of the next solve
    std::int64_t failed_solves = 0, k = 0;
  } adv_;
  Advance::Point here() const;  // the world's state as a point of the bracket
  bool large_avalanche() const;  // the avalanche since the last break point fixes the peak (#33)
  // The force peak as the analysis will find it (note_equilibrium).
  struct PeakTrack {
    bool any = false;                   // a candidate has been seen
    bool fixed = false;                 // the peak is past: the force dropped, or a large avalanche ran
    double force = 0.0, deflection = 0.0;  // the best candidate
    double last_d = 0.0;                // deflection of the last equilibrium
    std::size_t group_events = 0;       // breaks logged when the current avalanche's break point was reached
    double group_force = 0.0, group_deflection = 0.0;  // the best candidate up to that break point
    bool group = false;                 // a break point has been seen
  } peak_;
};

}  // namespace crackle::physics
