// The equilibrium solver and the quasi-static driver (issue 16, "Unit tests"): the Newton
// equilibrium against Euler–Bernoulli, its residual, the elastic slope F(δ) of the static bar
// against a slow dynamic run, the predicted next break against where the criterion reaches 1,
// the energy balance, bad input, and determinism on one and two threads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "model/build.hpp"
#include "physics/test_support.hpp"
#include "analysis/force_peak.hpp"
#include "physics/quasi_static.hpp"
#include "physics/world.hpp"
#include "scene/scene.hpp"

using namespace crackle;
using geometry::Vec2;
using testing_support::Fnv;
using testing_support::square_row;

namespace {

/// The small bar of the world tests (16 × 6 l_p), with extra keys.
scene::SceneDef small_bar(std::vector<std::string> extra) {
  std::vector<std::string> ov = {"specimen.length=16", "specimen.height=6", "plates.side=2", "plates.support_inset=1",
                                 "plates.speed=0.002", "specimen.seed=5", "integrator.scheme=verlet",
                                 "integrator.dt_fraction=0.5"};
  ov.insert(ov.end(), extra.begin(), extra.end());
  return scene::parse_scene("", "test", ov);
}

/// A quasi-static run of the small bar to its end; a hash of every event and the final state.
std::uint64_t qs_run_hash(int threads, std::size_t* events = nullptr) {
  auto def = small_bar({"plates.driving=quasi_static", "breaking.m=2", "breaking.lambda_eps=100",
                        "breaking.lambda_theta=1", "run.threads=" + std::to_string(threads)});
  const auto sp = model::build_specimen(def);
  physics::World w(sp, def);
  physics::QuasiStaticDriver drv(w, def);
  while (!w.finished()) drv.advance();
  EXPECT_FALSE(w.unstable()) << w.reason();
  Fnv h;
  for (const auto& e : w.events()) {
    h.add(e.step);
    h.add(e.t);
    h.add(e.beam);
    h.add(e.eps);
  }
  for (double q : w.positions()) h.add(q);
  h.add(w.deflection());
  if (events) *events = w.events().size();
  return h.h;
}

}  // namespace

TEST(Statics, CantileverEquilibriumIsEulerBernoulli) {
  // A clamped row of 8 unit squares with a transverse load P at the last centroid: cubic
  // elements between rigid nodes reproduce the continuum exactly, δ = P L³/(3EI), φ = P L²/(2EI)
  // with L = 7, I = 1/12 (test_validation.cpp, CantileverRowDeflectsAsEulerBernoulli, reaches
  // it by damped dynamics). Newton's method must land on it in a few iterations with the
  // residual below force_tol; what is left is the co-rotational nonlinearity, (δ/L)² ≈ 1e-5.
  const int n = 8;
  const double L = n - 1.0, Ib = 1.0 / 12.0, P = 2e-6;
  const auto sp = square_row(n);
  auto def = scene::parse_scene("", "test",
                                {"effects.contacts=false", "effects.bonded_contacts=false", "effects.plates=false",
                                 "effects.breaking=false", "run.stop_when_broken=false", "quasi_static.force_tol=1e-13"});
  physics::World w(sp, def);
  w.fix_grain(0);
  w.add_external_load(n - 1, {0.0, -P}, 0.0);
  const auto rep = w.solve_equilibrium();
  ASSERT_TRUE(rep.converged) << rep.message;
  EXPECT_LE(rep.iterations, 6);
  EXPECT_LE(w.static_residual(), 1e-13);
  const double delta = -(w.positions()[3 * (n - 1) + 1] - sp.grains[n - 1].centroid.y());
  const double rot = -w.positions()[3 * (n - 1) + 2];
  EXPECT_NEAR(delta / (P * L * L * L / (3.0 * Ib)), 1.0, 1e-4);
  EXPECT_NEAR(rot / (P * L * L / (2.0 * Ib)), 1.0, 1e-4);
  // The load's work P δ/2 is stored in the beams; the solver dissipates the other half.
  EXPECT_NEAR(w.beam_energy(), 0.5 * P * delta, 1e-6 * P * delta);
  EXPECT_NEAR(w.energy().dissipated, 0.5 * P * delta, 1e-3 * P * delta);
  EXPECT_NEAR(w.energy().residual(), 0.0, 1e-3 * P * delta);
  // Velocities are zero and a step from the equilibrium stays there.
  for (double v : w.velocities()) EXPECT_EQ(v, 0.0);
  const double y = w.positions()[3 * (n - 1) + 1];
  for (int k = 0; k < 50; ++k) w.step();
  EXPECT_NEAR(w.positions()[3 * (n - 1) + 1], y, 1e-9 * delta);
}

TEST(Statics, EquilibriumOfTheLoadedBarHasNoResidualAndBalancesThePlates) {
  // The small bar with every contact effect, held at δ = 0.05 l_p: the solve ends below
  // force_tol (the residual recomputed from scratch), and the bar is in global equilibrium:
  // the top plate's force equals the supports' reactions, which the residual per grain implies.
  auto def = small_bar({"plates.driving=quasi_static", "effects.breaking=false"});
  const auto sp = model::build_specimen(def);
  physics::World w(sp, def);
  w.hold_plate(0.001);
  ASSERT_TRUE(w.solve_equilibrium(false).converged);
  w.hold_plate(0.05);
  const auto rep = w.solve_equilibrium(false);
  ASSERT_TRUE(rep.converged) << rep.message;
  EXPECT_LE(rep.residual, def.quasi_static.force_tol);
  EXPECT_LE(w.static_residual(), def.quasi_static.force_tol);
  EXPECT_GT(w.force_sample().f_elastic, 0.0);
  // The pinned grain carries the net horizontal force of the frictionless plates (their corners
  // dig in unevenly): measured 0.6 % of the plate force here. It stands in for the static
  // friction the dynamic model has no state for; plate friction (μ = 0.3) could carry up to 30 %
  // of the normal force. 2 % is required.
  RecordProperty("pin_reaction_over_force", std::to_string(w.static_stats().max_pin_reaction / w.force_sample().f_elastic));
  EXPECT_LT(w.static_stats().max_pin_reaction, 0.02 * w.force_sample().f_elastic);
}

TEST(QuasiStatic, UnbrokenBarSlopeEqualsASlowDynamicRun) {
  // The elastic slope dF/dδ of the unbroken small bar from equilibria at δ = 0.02 … 0.12 l_p,
  // against a dynamic run at v0 = 2×10⁻³ with a smooth start (the ramp leaves 0.2 % RMS ringing,
  // test_validation.cpp) over the same δ. The dynamic force also carries the viscous parts
  // (Kelvin–Voigt, contact damping, friction), of relative order v0 η / δ ≈ 2e-3 here; 1 % holds
  // both with margin and fails for any error in the static force balance (a missing plate
  // stiffness, a wrong contact term) of that size.
  auto fit = [](const std::vector<double>& x, const std::vector<double>& y) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double n = static_cast<double>(x.size());
    for (std::size_t k = 0; k < x.size(); ++k) {
      sx += x[k];
      sy += y[k];
      sxx += x[k] * x[k];
      sxy += x[k] * y[k];
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
  };
  double static_slope = 0.0;
  {
    auto def = small_bar({"plates.driving=quasi_static", "effects.breaking=false"});
    const auto sp = model::build_specimen(def);
    physics::World w(sp, def);
    std::vector<double> d, f;
    for (double delta = 0.005; delta <= 0.1201; delta += 0.005) {
      w.hold_plate(delta);
      const auto rep = w.solve_equilibrium(false);
      ASSERT_TRUE(rep.converged) << rep.message;
      if (delta < 0.0199) continue;
      d.push_back(delta);
      f.push_back(w.force_sample().f_elastic);
    }
    static_slope = fit(d, f);
  }
  double dynamic_slope = 0.0;
  {
    auto def = small_bar({"effects.breaking=false", "run.stop_when_broken=false", "plates.ramp_time=60"});
    const auto sp = model::build_specimen(def);
    physics::World w(sp, def);
    std::vector<double> d, f;
    while (w.deflection() < 0.12) {
      w.step();
      const auto fs = w.force_sample();
      if (w.step_count() % 10 == 0 && fs.deflection >= 0.02) {
        d.push_back(fs.deflection);
        f.push_back(fs.f_elastic + fs.f_damping);
      }
    }
    dynamic_slope = fit(d, f);
  }
  RecordProperty("static_slope", std::to_string(static_slope));
  RecordProperty("dynamic_slope", std::to_string(dynamic_slope));
  EXPECT_GT(static_slope, 0.0);
  EXPECT_NEAR(static_slope / dynamic_slope, 1.0, 0.01) << static_slope << " vs " << dynamic_slope;
}

TEST(QuasiStatic, NextBreakIsWhereTheCriterionReachesOneWithNoBeamAbove) {
  // The driver loads the bar to its first break. There, the largest failure index is in
  // [1, 1 + break_tol]; an equilibrium solved afresh at (1 - 2 break_tol) × that δ has every
  // beam below 1 (so no earlier δ breaks a beam: the index rises with δ on the way there); and
  // the linear prediction from the equilibrium at 0.9 δ* lands within 2 % of δ*.
  auto def = small_bar({"plates.driving=quasi_static"});
  const auto sp = model::build_specimen(def);
  double d_star = 0.0;
  {
    physics::World w(sp, def);
    physics::QuasiStaticDriver drv(w, def);
    while (!w.finished() && !drv.in_avalanche()) drv.advance();
    ASSERT_TRUE(drv.in_avalanche()) << w.reason();
    const auto fm = w.max_failure();
    EXPECT_GE(fm.value, 1.0);
    EXPECT_LE(fm.value, 1.0 + def.quasi_static.break_tol);
    EXPECT_EQ(w.broken_count(), 0u);
    d_star = w.deflection();
    w.step();  // the first step of the avalanche breaks that beam
    ASSERT_EQ(w.events().size(), 1u);
    EXPECT_EQ(w.events()[0].rank, fm.rank);
  }
  physics::World w(sp, def);
  for (const double s : {0.25, 0.5, 0.75, 0.9}) {
    w.hold_plate(s * d_star);
    ASSERT_TRUE(w.solve_equilibrium(false).converged);
  }
  const auto dq = w.load_response();
  const double pred = 0.9 * d_star + w.predict_break(dq, 10.0);
  EXPECT_NEAR(pred / d_star, 1.0, 0.02);
  w.hold_plate((1.0 - 2.0 * def.quasi_static.break_tol) * d_star);
  ASSERT_TRUE(w.solve_equilibrium(false).converged);
  EXPECT_LT(w.max_failure().value, 1.0);
}

TEST(QuasiStatic, RunEndsBrokenWithBalancedEnergyAndLoadingClock) {
  // A whole quasi-static run of the small bar (bending limit): every weak-line beam breaks, the
  // energy balance closes to 0.2 % of the plate work (the integration error of the avalanches'
  // energy bookkeeping, as in dynamic runs), the clock is the loading time δ/v0 plus the
  // integrated steps, and between avalanches the state is an equilibrium at rest.
  auto def = small_bar({"plates.driving=quasi_static", "breaking.lambda_eps=100", "breaking.lambda_theta=1"});
  const auto sp = model::build_specimen(def);
  physics::World w(sp, def);
  physics::QuasiStaticDriver drv(w, def);
  std::size_t equilibria = 0;
  while (!w.finished()) {
    if (drv.advance() == physics::QuasiStaticDriver::Did::equilibrium && !w.finished()) {
      ++equilibria;
      EXPECT_EQ(w.energy().kinetic, 0.0);
      const double clock = w.deflection() / def.plates.speed + static_cast<double>(w.step_count()) * w.dt();
      EXPECT_NEAR(w.time(), clock, 1e-9 * clock);
    }
  }
  EXPECT_EQ(w.reason(), "all weak-line beams broken");
  EXPECT_EQ(w.broken_count(), w.breakable_count());
  EXPECT_GE(drv.stats().avalanches, 2u);
  EXPECT_GE(equilibria, 2 * drv.stats().avalanches - 1);
  const auto e = w.energy();
  EXPECT_GT(e.plate_work, 0.0);
  EXPECT_LT(std::abs(e.residual()), 2e-3 * e.plate_work);
  for (const auto& ev : w.events()) EXPECT_GE(ev.t, 0.0);
}

TEST(QuasiStatic, AvalanchesAreDeterministicOnOneAndTwoThreads) {
  std::size_t n1 = 0, n2 = 0;
  const auto h1 = qs_run_hash(1, &n1);
  const auto h2 = qs_run_hash(2, &n2);
  EXPECT_GT(n1, 0u);
  EXPECT_EQ(n1, n2);
  EXPECT_EQ(h1, h2);
  EXPECT_EQ(h1, qs_run_hash(1));
}

TEST(QuasiStatic, DynamicStartAtTheFirstBreakConvergesToTheQuasiStaticBreak) {
  // plates.start = first_break: the dynamic world starts at 0.9 δ* on the equilibrium, moving
  // with v0 dq/dδ. Its first break comes late by the dynamic lag, which must shrink as v0 falls
  // (measured on this bar: 2.8 % at v0 = 2×10⁻³) and be below 1 % at v0 = 5×10⁻⁴.
  auto qdef = small_bar({"plates.driving=quasi_static"});
  const auto sp = model::build_specimen(qdef);
  physics::World probe(sp, qdef);
  const auto st = physics::QuasiStaticDriver::first_break_state(probe, qdef, 0.9);
  EXPECT_NEAR(st.deflection, 0.9 * st.first_break, 1e-12);
  auto lag = [&](double v0) {
    auto def = small_bar({"plates.speed=" + std::to_string(v0)});
    physics::World w(sp, def);
    auto at_v0 = st;
    for (double& v : at_v0.velocities) v *= v0 / qdef.plates.speed;
    physics::QuasiStaticDriver::start_dynamic(w, at_v0);
    EXPECT_NEAR(w.time(), st.deflection / v0, 1e-9 * w.time());
    while (w.events().empty() && !w.finished()) w.step();
    EXPECT_FALSE(w.events().empty());
    return w.deflection() / st.first_break - 1.0;
  };
  const double fast = lag(2e-3), slow = lag(5e-4);
  RecordProperty("lag_2e-3", std::to_string(fast));
  RecordProperty("lag_5e-4", std::to_string(slow));
  EXPECT_GT(fast, slow);
  EXPECT_GE(slow, -1e-3);
  EXPECT_LT(slow, 0.01);
}

TEST(QuasiStatic, BadKeysAreRefusedWithTheKeyNamed) {
  auto expect_error = [](const std::vector<std::string>& ov, const std::string& key) {
    try {
      scene::parse_scene("", "scene.toml", ov);
      ADD_FAILURE() << "accepted: " << ov.back();
    } catch (const scene::SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      // A key from --set is named with its --set, one from the file with the file.
      const bool from_file = ov.size() > 1;
      if (from_file) {
        EXPECT_NE(std::string(e.what()).find("scene.toml"), std::string::npos) << e.what();
      }
    }
  };
  expect_error({"plates.driving=slow"}, "plates.driving");
  expect_error({"plates.driving=quasi_static", "plates.start=first_break"}, "plates.start");
  expect_error({"quasi_static.force_tol=0"}, "quasi_static.force_tol");
  expect_error({"quasi_static.quiet_time=50", "quasi_static.max_tail=10"}, "quasi_static.max_tail");
  expect_error({"quasi_static.force_tol=1e-6", "quasi_static.stall_tol=1e-8"}, "quasi_static.stall_tol");
  expect_error({"plates.start_fraction=1.5"}, "plates.start_fraction");
  expect_error({"quasi_static.linear_solver=cg"}, "quasi_static.linear_solver");
  expect_error({"quasi_static.krylov_max=5", "quasi_static.krylov_refresh=8"}, "quasi_static.krylov_refresh");
}

TEST(Statics, KrylovAndLuSolversReachTheSameEquilibria) {
  // quasi_static.linear_solver: "gmres" (the tangent applied matrix-free, preconditioned by an
  // older LU factorization) and "lu" (factorized at every Newton iteration) solve the same
  // equations: the equilibria at a sequence of plate displacements agree to what force_tol
  // allows (a residual of 1e-9 E t l_p on a bar of stiffness ~1 E t moves grains by ~1e-9 l_p;
  // 1e-7 l_p is required), the residuals are below force_tol, and gmres re-uses its factorization
  // (fewer factorizations than Newton iterations), which is what it is for.
  auto run = [](const std::string& solver, physics::StaticStats& st) {
    auto def = small_bar({"plates.driving=quasi_static", "effects.breaking=false", "quasi_static.linear_solver=" + solver});
    const auto sp = model::build_specimen(def);
    physics::World w(sp, def);
    std::vector<double> out;
    for (double delta = 0.005; delta <= 0.1001; delta += 0.005) {
      w.hold_plate(delta);
      const auto rep = w.solve_equilibrium(false);
      EXPECT_TRUE(rep.converged) << solver << ": " << rep.message;
      EXPECT_LE(w.static_residual(), def.quasi_static.force_tol) << solver;
      out.insert(out.end(), w.positions().begin(), w.positions().end());
    }
    st = w.static_stats();
    return out;
  };
  physics::StaticStats lu, kr;
  const auto a = run("lu", lu), b = run("gmres", kr);
  ASSERT_EQ(a.size(), b.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, std::abs(a[k] - b[k]));
  RecordProperty("max_position_difference", std::to_string(worst));
  EXPECT_LT(worst, 1e-7);
  EXPECT_EQ(lu.krylov_iterations, 0u);
  EXPECT_GT(kr.krylov_iterations, 0u);
  EXPECT_EQ(lu.factorizations, lu.iterations);
  EXPECT_LT(kr.factorizations, kr.iterations / 2);
}

TEST(QuasiStatic, KrylovAndLuSolversBreakTheSameBeamsAtTheSameLoads) {
  // A whole quasi-static run of the small bar with either linear solver: the same beams break in
  // the same order, at event times (δ/v0 plus the integrated steps) equal to break_tol relative.
  // Each break is loaded to a failure index anywhere in [1, 1 + break_tol], and the index grows
  // ∝ δ (rotation term) to ∝ δ² (strain term), so two brackets of the same path may land up to
  // break_tol apart in δ (measured: 5e-5 for the first break, ≤ 5e-6 for the others).
  auto events = [](const std::string& solver) {
    auto def = small_bar({"plates.driving=quasi_static", "breaking.m=2", "breaking.lambda_eps=100",
                          "breaking.lambda_theta=1", "quasi_static.linear_solver=" + solver});
    const auto sp = model::build_specimen(def);
    physics::World w(sp, def);
    physics::QuasiStaticDriver drv(w, def);
    while (!w.finished()) drv.advance();
    EXPECT_FALSE(w.unstable()) << w.reason();
    return w.events();
  };
  const auto a = events("lu"), b = events("gmres");
  ASSERT_GT(a.size(), 2u);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].beam, b[k].beam) << "event " << k;
    EXPECT_NEAR(a[k].t / b[k].t, 1.0, 1e-4) << "event " << k;
  }
}

namespace {
/// A quasi-static run of the small bar, its equilibria logged as the run loop logs them (the
/// unloaded bar, then every equilibrium the driver reports), and the plate deflection of each break.
struct LoggedRun {
  std::vector<model::ForceSample> equilibria;
  std::vector<model::BreakEvent> events;
  std::vector<double> break_deflection;
  std::string reason;
  double deflection = 0.0, clock_error = 0.0, residual = 0.0, plate_work = 0.0;
  std::size_t n_beams = 0;
  bool unstable = false;
  // Per relaxation of an avalanche (an equilibrium reached after dynamic steps): the breaks so far
  // and the plate deflection.
  std::vector<std::size_t> relax_events;
  std::vector<double> relax_deflection;
};
LoggedRun logged_qs_run(const std::string& end_deflection, std::uint64_t fail_relax_from = 0,
                        const std::vector<std::string>& extra = {}) {
  std::vector<std::string> sets = {"plates.driving=quasi_static", "breaking.lambda_eps=100", "breaking.lambda_theta=1",
                                   "breaking.m=2", "specimen.seed=3", "breaking.seed=3",
                                   "quasi_static.end_deflection=" + end_deflection};
  sets.insert(sets.end(), extra.begin(), extra.end());
  auto def = small_bar(sets);
  const auto sp = model::build_specimen(def);
  physics::World w(sp, def);
  physics::QuasiStaticDriver drv(w, def);
  drv.fail_relaxations_from(fail_relax_from);
  LoggedRun r;
  auto log_eq = [&] {
    r.equilibria.push_back(w.force_sample());
    r.equilibria.back().equilibrium = true;
  };
  log_eq();
  bool stepped = false;
  while (!w.finished()) {
    const auto did = drv.advance();
    const bool eq = did == physics::QuasiStaticDriver::Did::equilibrium;
    if (eq && stepped && !w.finished()) {
      r.relax_events.push_back(w.events().size());
      r.relax_deflection.push_back(w.deflection());
    }
    stepped = did == physics::QuasiStaticDriver::Did::step;
    if (eq && !w.finished()) log_eq();
    while (r.break_deflection.size() < w.events().size()) r.break_deflection.push_back(w.deflection());
  }
  r.unstable = w.unstable();
  r.events = w.events();
  r.reason = w.reason();
  r.deflection = w.deflection();
  r.n_beams = w.breakable_count();
  const double clock = w.deflection() / def.plates.speed + static_cast<double>(w.step_count()) * w.dt();
  r.clock_error = std::abs(w.time() - clock) / clock;
  r.residual = w.energy().residual();
  r.plate_work = w.energy().plate_work;
  return r;
}
/// The force peak the analysis finds in a logged run (window 1; #32's drop 0.5, #33's fraction 0.2).
analysis::ForcePeak peak_of(const LoggedRun& r) {
  return analysis::run_force_peak(r.equilibria, r.events, r.n_beams, 1, 0.5, 0.2);
}
/// The first n breaks of a and b are the same beams at the same times, bit for bit.
void expect_same_breaks(const LoggedRun& a, const LoggedRun& b, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(a.events[i].beam, b.events[i].beam) << "break " << i;
    EXPECT_EQ(a.events[i].t, b.events[i].t) << "break " << i;
  }
}
}  // namespace

// The jam stop (docs/model.md #34). The small bar at m = 2 (seed 3) in the bending limit breaks
// beams well past its force peak (stable crack growth, then the last beams of the broken halves). With
// end_deflection = R between 1 and (deflection of the last break) / (deflection at the peak), the
// run must end, as failed and not as an error, at the last equilibrium below R × the peak's
// deflection; the peak the driver tracks must be the one the analysis finds in the logged
// equilibria (analysis::run_force_peak, the same rules); the breaks up to there must be those of
// the run without the stop, bit for bit; and the clock and the energy account must still close.
TEST(QuasiStatic, EndDeflectionStopsAJammedRunPastThePeakAsTheAnalysisSeesIt) {
  const LoggedRun full = logged_qs_run("0");
  ASSERT_FALSE(full.unstable) << full.reason;
  ASSERT_EQ(full.reason, "all weak-line beams broken");
  const auto pk = peak_of(full);
  ASSERT_GT(pk.deflection, 0.0);
  const double last = full.break_deflection.back();
  ASSERT_GT(last, 1.2 * pk.deflection) << "the small bar breaks no beam well past its peak: pick another seed";
  const double R = 0.5 * (1.0 + last / pk.deflection);
  const LoggedRun cut = logged_qs_run(std::to_string(R));
  EXPECT_FALSE(cut.unstable) << cut.reason;
  EXPECT_NE(cut.reason.find("quasi_static.end_deflection"), std::string::npos) << cut.reason;
  EXPECT_LE(cut.deflection, R * pk.deflection * (1.0 + 1e-12));
  // The breaks with the plate below R × δ_peak, and no other.
  std::size_t below = 0;
  while (below < full.events.size() && full.break_deflection[below] <= R * pk.deflection) ++below;
  ASSERT_LT(below, full.events.size());
  ASSERT_EQ(cut.events.size(), below);
  expect_same_breaks(cut, full, below);
  const auto pk_cut = peak_of(cut);
  EXPECT_EQ(pk_cut.deflection, pk.deflection);
  EXPECT_LT(cut.clock_error, 1e-9);
  EXPECT_LT(std::abs(cut.residual), 2e-3 * cut.plate_work);
}

// A solver failure past the force peak (docs/model.md #35). The same small bar, its relaxations made
// to fail (the driver's test hook) from one of them on. Past the peak the run must end as failed,
// not as an error, with the breaks up to that relaxation those of the run that never failed, and
// the same force peak for the analysis; with quasi_static.end_past_peak = false it must stop with
// the error of relax_resumes, as it must when the first relaxation fails, before the peak.
TEST(QuasiStatic, ASolverFailurePastThePeakEndsTheRunAsFailedAndBeforeItAsAnError) {
  const LoggedRun full = logged_qs_run("0");
  ASSERT_FALSE(full.unstable) << full.reason;
  const auto pk = peak_of(full);
  ASSERT_GT(pk.deflection, 0.0);
  ASSERT_GE(full.relax_events.size(), 3u);
  // The first relaxation at or past the peak's break point with more than end_intact = 1 beam
  // intact (at most one intact ends the run as failed anyway), and the first of all, before the
  // peak. On this bar (12 beams) that is the relaxation of the avalanche that runs the crack: 8
  // breaks at the peak's δ, so the driver must see the crack run from the breaks alone (#33), before
  // the avalanche has found an equilibrium.
  std::uint64_t late = 0;
  for (std::size_t k = 0; k < full.relax_events.size() && late == 0; ++k)
    if (full.relax_deflection[k] >= pk.deflection && full.relax_events[k] + 1 < full.n_beams) late = k + 1;
  ASSERT_GT(late, 0u) << "no relaxation past the peak with two beams intact: pick another seed";
  ASSERT_LT(full.relax_deflection.front(), pk.deflection);

  const LoggedRun past = logged_qs_run("0", late);
  EXPECT_FALSE(past.unstable) << past.reason;
  EXPECT_NE(past.reason.find("quasi_static.end_past_peak"), std::string::npos) << past.reason;
  const std::size_t kept = full.relax_events[late - 1];
  ASSERT_GE(past.events.size(), kept);
  expect_same_breaks(past, full, kept);
  const auto pk_past = peak_of(past);
  EXPECT_EQ(pk_past.deflection, pk.deflection);
  EXPECT_EQ(pk_past.force, pk.force);

  // Without resumes the failure comes before the avalanche has logged any equilibrium: the driver
  // must see from its breaks alone that the crack runs.
  const LoggedRun now = logged_qs_run("0", late, {"quasi_static.relax_resumes=0"});
  EXPECT_FALSE(now.unstable) << now.reason;
  EXPECT_NE(now.reason.find("quasi_static.end_past_peak"), std::string::npos) << now.reason;
  const auto pk_now = peak_of(now);
  EXPECT_EQ(pk_now.deflection, pk.deflection);

  const LoggedRun off = logged_qs_run("0", late, {"quasi_static.end_past_peak=false"});
  EXPECT_TRUE(off.unstable) << off.reason;
  EXPECT_NE(off.reason.find("quasi_static.relax_resumes"), std::string::npos) << off.reason;

  const LoggedRun early = logged_qs_run("0", 1);
  EXPECT_TRUE(early.unstable) << early.reason;
  EXPECT_NE(early.reason.find("quasi_static.relax_resumes"), std::string::npos) << early.reason;
}
