#include "physics/quasi_static.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <initializer_list>
#include <stdexcept>

namespace crackle::physics {
namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::vector<double> lerp(const std::vector<double>& a, const std::vector<double>& b, double s) {
  std::vector<double> q(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) q[k] = a[k] + s * (b[k] - a[k]);
  return q;
}
}  // namespace

QuasiStaticDriver::QuasiStaticDriver(World& world, const scene::SceneDef& def) : w_(world), def_(def) {
  // The driver loads the bar to its next break. With no beam that can break, the relaxed state
  // has a beam at its threshold that never breaks, and the avalanche restarts for ever (seen:
  // 6.6 million steps at one δ on the CI bar before it was stopped).
  if (!def.effects.breaking || !def.effects.beams)
    throw scene::SceneError(fmt::format(
        "{}: key 'effects.{}': expected true with plates.driving = \"quasi_static\" or plates.start = \"first_break\" "
        "(the bar is loaded to its next break; with no beam that can break the run could never end)",
        def.source, def.effects.beams ? "breaking" : "beams"));
}

void QuasiStaticDriver::state(model::StateArchive& ar) {
  ar.tag("quasi_static");
  auto st = static_cast<std::uint8_t>(state_);
  ar.pod(st);
  if (ar.loading()) {
    if (st > static_cast<std::uint8_t>(State::avalanche)) throw model::StateArchiveError("checkpoint state: a quasi-static driver state out of range");
    state_ = static_cast<State>(st);
  }
  ar.pod(stats_);
  ar.pod(seen_events_);
  ar.pod(last_break_t_);
  ar.pod(last_increment_);
  ar.pod(f_max_);
  ar.pod(tail_force_);
  ar.pod(tail_steps_);
  ar.pod(resumes_);
  auto flags = [&ar](std::initializer_list<bool*> bs) {  // bools as one byte each
    for (bool* b : bs) {
      auto v = static_cast<std::uint8_t>(*b);
      ar.pod(v);
      *b = v != 0;
    }
  };
  flags({&peak_.any, &peak_.fixed, &peak_.group});
  for (double* x : {&peak_.force, &peak_.deflection, &peak_.last_d, &peak_.group_force, &peak_.group_deflection}) ar.pod(*x);
  ar.pod(peak_.group_events);
  // A load advance under way (a checkpoint between two of its solves).
  ar.tag("load_advance");
  flags({&adv_.active, &adv_.bracketed});
  for (double* x : {&adv_.d_start, &adv_.f_start, &adv_.u_start, &adv_.glo, &adv_.ghi, &adv_.cap}) ar.pod(*x);
  for (Advance::Point* pt : {&adv_.lo, &adv_.hi}) {
    ar.pod(pt->d);
    ar.pod(pt->g);
    ar.pod(pt->f);
    ar.vec(pt->q);
  }
  ar.pod(adv_.side);
  ar.pod(adv_.failed_solves);
  ar.pod(adv_.k);
}

bool QuasiStaticDriver::fail(const std::string& what) {
  const std::size_t intact = w_.breakable_count() - w_.broken_count();
  if (intact <= static_cast<std::size_t>(def_.quasi_static.end_intact)) {
    // The weak line is cut but for a beam or two that a wedged, nearly loose pair of halves
    // holds: the bar has failed, and the state the solver cannot find is its collapse.
    w_.stop(fmt::format("the bar failed: {} weak-line beam(s) left intact and no equilibrium at δ = {:.6g} l_p ({})",
                        intact, w_.deflection(), what),
            false);
    return false;
  }
  const bool running = !peak_.fixed && large_avalanche();  // the crack is running in this avalanche
  if ((peak_.fixed || running) && def_.quasi_static.end_past_peak) {
    // Past the force peak the analysis has what it needs (t_peak, F_peak, D): the state the
    // solver cannot find is that of broken halves jammed between the plates (seen: half-size
    // bending m = 1 seed 18, 98 of 100 beams broken, F = 1.82 against the peak's 0.59 at δ =
    // 10.4 l_p, a relaxation with residual 3e-4 after 4 resumes). docs/model.md #35.
    w_.stop(fmt::format("the bar failed: past the force peak ({:.4g} at δ = {:.6g} l_p) no equilibrium at δ = {:.6g} l_p, "
                        "{} weak-line beam(s) intact (quasi_static.end_past_peak; {})",
                        running ? peak_.group_force : peak_.force, running ? peak_.group_deflection : peak_.deflection,
                        w_.deflection(), intact, what),
            false);
    return false;
  }
  const double f_now = w_.force_sample().f_elastic;
  if (w_.broken_count() > 0 && f_max_ > 0.0 && f_now < def_.quasi_static.failed_force * f_max_) {
    // The pieces carry (almost) no load where the solver gave up: a mechanism, with no
    // unique equilibrium to find. The bar has failed (seen: stretching, m = 1, half size, two
    // beams left at the top and the plate force 0).
    w_.stop(fmt::format("the bar failed: plate force {:.4g} < quasi_static.failed_force × peak {:.4g} and no equilibrium at "
                        "δ = {:.6g} l_p, {} weak-line beam(s) intact ({})",
                        f_now, f_max_, w_.deflection(), intact, what),
            false);
    return false;
  }
  w_.stop(fmt::format("{}: quasi-static driving at δ = {:.6g} l_p, t = {:.6g} τ, F = {:.4g} (peak {:.4g}), {} of {} weak-line "
                      "beams broken: {}",
                      def_.source, w_.deflection(), w_.time(), f_now, f_max_, w_.broken_count(),
                      w_.breakable_count(), what),
          true);
  return false;
}

QuasiStaticDriver::Did QuasiStaticDriver::advance() {
  const Did did = advance_once();
  if (did == Did::equilibrium && !w_.finished()) note_equilibrium();  // an equilibrium row of force.csv
  return did;
}

bool QuasiStaticDriver::large_avalanche() const {
  // The avalanche that started at the last break point has broken at least peak_avalanche of the
  // weak line: the peak is the best candidate up to that break point (analysis::first_large_avalanche).
  const PeakTrack& p = peak_;
  const std::size_t events = w_.events().size();
  const double need = def_.analysis.peak_avalanche * static_cast<double>(w_.breakable_count());
  return p.group && def_.analysis.peak_avalanche > 0.0 && events > p.group_events &&
         static_cast<double>(events - p.group_events) >= need;
}

void QuasiStaticDriver::note_equilibrium() {
  PeakTrack& p = peak_;
  if (p.fixed) return;
  const double f = w_.force_sample().f_elastic, d = w_.deflection();
  const std::size_t events = w_.events().size();
  if (large_avalanche()) {
    p.fixed = true;
    p.force = p.group_force;
    p.deflection = p.group_deflection;
    return;
  }
  const bool break_point = !p.any || d > p.last_d;
  p.last_d = std::max(p.last_d, d);
  const double drop = def_.analysis.peak_drop;
  if (p.any && drop < 1.0 && p.force > 0.0 && f < (1.0 - drop) * p.force) {  // analysis::force_peak's drop rule
    p.fixed = true;
    return;
  }
  if (!p.any || f > p.force) {
    p.force = f;
    p.deflection = d;
    p.any = true;
  }
  if (break_point) {
    p.group = true;
    p.group_events = events;
    p.group_force = p.force;
    p.group_deflection = p.deflection;
  }
}

void QuasiStaticDriver::end_at_deflection_limit(double d_start, double f_start, double u_start, double lo_d, double lo_f) {
  if (lo_d > d_start) {  // the advance so far: its loading time and plate work
    w_.book_load_advance(d_start, f_start, lo_d, lo_f, u_start);
    w_.advance_clock((lo_d - d_start) / def_.plates.speed);
  }
  const std::size_t intact = w_.breakable_count() - w_.broken_count();
  w_.stop(fmt::format("the bar failed: past the force peak ({:.4g} at δ = {:.6g} l_p) the next break needs the plate beyond "
                      "quasi_static.end_deflection × that δ = {:.6g} l_p, with {} weak-line beam(s) intact: the broken "
                      "halves are jammed between the plates or tied by a beam that does not break",
                      peak_.force, peak_.deflection, def_.quasi_static.end_deflection * peak_.deflection, intact),
          false);
}

QuasiStaticDriver::Did QuasiStaticDriver::advance_once() {
  if (w_.finished()) return Did::step;
  switch (state_) {
    case State::start: {
      // The unloaded bar at its first equilibrium (at rest it is one: no beam is strained).
      w_.hold_plate(w_.deflection());
      const auto rep = w_.solve_equilibrium(false);
      if (!rep.converged) fail("the unloaded bar: " + rep.message);
      state_ = State::loading;
      return Did::equilibrium;
    }
    case State::loading: {
      // One equilibrium solve of the load advance per call, so that a signal, a checkpoint or
      // a kill between two solves finds the advance's bracket in the driver's state.
      const auto t0 = Clock::now();
      load_solve();
      stats_.load_seconds += seconds_since(t0);
      return adv_.active ? Did::solve : Did::equilibrium;  // ended: a break reached, or the run stopped
    }
    case State::avalanche: break;
  }
  const auto t0 = Clock::now();
  w_.step();
  ++stats_.dynamic_steps;
  stats_.dynamic_seconds += seconds_since(t0);
  const double f_now = w_.force_sample().f_elastic;
  f_max_ = std::max(f_max_, f_now);
  tail_force_ += f_now;
  ++tail_steps_;
  if (w_.events().size() > seen_events_) {
    seen_events_ = w_.events().size();
    restart_quiet_clock();
  }
  if (w_.finished()) return Did::step;
  const auto& qs = def_.quasi_static;
  const double quiet = w_.time() - last_break_t_;
  // Died out: no break for quiet_time and the kinetic energy below kinetic_tol × the beams'
  // elastic energy (checked every 16 steps), or no break for max_tail whatever the kinetic energy.
  if (quiet < qs.quiet_time || (w_.step_count() & 15) != 0) return Did::step;
  const EnergyReport e = w_.energy();
  const bool calm = e.kinetic <= qs.kinetic_tol * e.beam_elastic;
  if (!calm && quiet < qs.max_tail) return Did::step;
  stats_.tails_cut += !calm;
  if (tail_steps_ > 0 && tail_force_ / static_cast<double>(tail_steps_) < def_.quasi_static.failed_force * f_max_) {
    // The pieces no longer carry the load: complete failure (a mechanism has no unique
    // equilibrium to relax to).
    w_.stop(fmt::format("the bar failed: mean plate force {:.4g} < quasi_static.failed_force × peak {:.4g}",
                        tail_force_ / static_cast<double>(tail_steps_), f_max_),
            false);
    return Did::equilibrium;
  }
  // A relaxation that found no equilibrium is not logged as one: its state is where the solver
  // stopped, and the avalanche goes on from it.
  return end_avalanche() || w_.finished() ? Did::equilibrium : Did::solve;
}

bool QuasiStaticDriver::end_avalanche() {
  const auto t0 = Clock::now();
  auto rep = w_.solve_equilibrium(true);
  stats_.relax_seconds += seconds_since(t0);
  if (fail_relax_from_ > 0 && ++relaxations_ >= fail_relax_from_) {
    rep.converged = false;
    rep.message = "no equilibrium (test hook fail_relaxations_from)";
  }
  if (!rep.converged) {
    if (resumes_ < static_cast<std::uint64_t>(def_.quasi_static.relax_resumes)) {
      // No equilibrium near the state the avalanche died out in (a relaxation stalled at a
      // residual ~10⁻² post-peak, half size): the avalanche is not over. Its dynamics, with
      // breaking, goes on from where the relaxation stopped (at rest); the next time it dies out
      // it is relaxed again.
      ++resumes_;
      ++stats_.relax_resumes;
      restart_quiet_clock();
      state_ = State::avalanche;
      return false;
    }
    fail(fmt::format("relaxing after the avalanche ({} time(s) resumed, quasi_static.relax_resumes): {}", resumes_,
                     rep.message));
    return false;
  }
  stats_.max_residual = std::max(stats_.max_residual, rep.residual);
  if (w_.max_failure().value >= 1.0) {
    // The relaxed state has a beam at or above its threshold: the avalanche goes on.
    ++stats_.restarts;
    restart_quiet_clock();
    state_ = State::avalanche;
    return true;
  }
  state_ = State::loading;
  return true;
}

void QuasiStaticDriver::begin_avalanche(double d_start, double f_start, double u_start, double d, double f) {
  resumes_ = 0;
  w_.book_load_advance(d_start, f_start, d, f, u_start);
  w_.advance_clock((d - d_start) / def_.plates.speed);
  ++stats_.avalanches;
  state_ = State::avalanche;
  restart_quiet_clock();
  if (def_.run.t_max > 0 && w_.time() >= def_.run.t_max) w_.stop("t_max reached", false);
}

void QuasiStaticDriver::restart_quiet_clock() {
  last_break_t_ = w_.time();
  tail_force_ = 0.0;
  tail_steps_ = 0;
}

QuasiStaticDriver::Advance::Point QuasiStaticDriver::here() const {
  return {w_.deflection(), w_.max_failure().value, w_.force_sample().f_elastic, w_.positions()};
}

void QuasiStaticDriver::begin_load_advance() {
  Advance& a = adv_;
  a = Advance{};
  a.lo = here();
  a.d_start = a.lo.d;
  a.f_start = a.lo.f;
  a.u_start = w_.beam_energy();
  a.cap = def_.quasi_static.max_increment;  // halved after a solve that fails
  a.active = true;
}

void QuasiStaticDriver::load_solve() {
  const auto& qs = def_.quasi_static;
  const double target_hi = 1.0 + qs.break_tol;
  Advance& a = adv_;
  using Point = Advance::Point;
  auto end = [&] { a.active = false; };
  if (!a.active) {
    begin_load_advance();
    if (w_.breakable_count() == w_.broken_count()) {
      fail("no intact weak-line beam is left to load");
      return end();
    }
  }
  const double guard = def_.specimen.height;  // a plate deeper than the bar is tall: no break can be found
  if (a.k >= qs.max_bracket) {
    fail(fmt::format("no plate displacement with the largest failure index in [1, {}] after {} equilibrium solves "
                     "(quasi_static.max_bracket)", target_hi, qs.max_bracket));
    return end();
  }
  ++a.k;
  double d;
  std::vector<double> guess;
  if (!a.bracketed) {
    // Predict from the linear response at lo (the world is at lo's equilibrium). Before the
    // plate carries any load its contacts are only touching and the response is not yet
    // defined: a first small step engages them.
    const bool loaded = a.lo.f > 0.0;
    const std::vector<double> dq = loaded ? w_.load_response() : std::vector<double>(a.lo.q.size(), 0.0);
    // Aimed at the middle of the window [1, 1 + break_tol]: aimed at 1, the nonlinearity left
    // each equilibrium a hair below 1 and the advances shrank without end (measured: 1000
    // solves creeping to δ* in steps of 1e-10 l_p on a bending CI bar).
    double s = loaded ? w_.predict_break(dq, guard, 1.0 + 0.5 * qs.break_tol) : 0.0;
    if (!(s > 0.0) || !std::isfinite(s)) s = loaded ? a.cap : std::min(a.cap, 1e-3 * def_.specimen.cell_size);
    s = std::min(s, a.cap);
    guess = a.lo.q;
    for (std::size_t i = 0; i < guess.size(); ++i) guess[i] += s * dq[i];
    d = a.lo.d + s;
  } else {
    // Regula falsi (Illinois) on g(δ) - (1 + break_tol/2) between lo and hi.
    d = a.lo.d + (a.hi.d - a.lo.d) * a.glo / (a.glo - a.ghi);
    const double span = a.hi.d - a.lo.d;
    if (!(d > a.lo.d + 1e-3 * span && d < a.hi.d - 1e-3 * span)) d = 0.5 * (a.lo.d + a.hi.d);
    d = std::min(d, a.lo.d + a.cap);
    guess = lerp(a.lo.q, a.hi.q, (d - a.lo.d) / span);
  }
  if (peak_.fixed && qs.end_deflection > 0.0 && d > qs.end_deflection * peak_.deflection) {
    // The world may be at hi's state: back to lo, the last equilibrium below the limit.
    w_.set_positions(a.lo.q);
    w_.hold_plate(a.lo.d);
    w_.static_residual();
    end_at_deflection_limit(a.d_start, a.f_start, a.u_start, a.lo.d, a.lo.f);
    return end();
  }
  if (d > a.d_start + guard) {
    fail(fmt::format("no weak-line beam reaches its threshold before the plate has moved {:.4g} l_p (the bar's height)", guard));
    return end();
  }
  w_.set_positions(guess);
  w_.hold_plate(d);
  const StaticReport rep = w_.solve_equilibrium(false);
  ++stats_.advance_solves;
  if (!rep.converged) {
    // Too far for Newton from this guess: back to lo with half the advance.
    ++stats_.retries;
    a.cap = 0.5 * (d - a.lo.d);
    // lo is an accepted equilibrium: its state is restored, not solved for again (a second
    // solve of a state accepted as stalled could stall differently).
    w_.set_positions(a.lo.q);
    w_.hold_plate(a.lo.d);
    w_.static_residual();
    // Every failed solve costs a damped-dynamics round (2000 steps): solves that fail and
    // succeed by turns crept for 11–17 min in one advance on two half-size runs.
    const bool too_many = ++a.failed_solves >= qs.max_failed_solves;
    if (a.cap < 1e-6 * def_.specimen.cell_size || too_many) {
      // No equilibrium however small the advance: the bar is unstable here (broken into
      // pieces that a held plate cannot hold still, a mechanism). What happens next is dynamic:
      // an avalanche from the last equilibrium with the plate just past it.
      w_.hold_plate(a.lo.d + a.cap);
      ++stats_.unstable_advances;
      stats_.failed_advances += too_many;
      begin_avalanche(a.d_start, a.f_start, a.u_start, a.lo.d + a.cap, a.lo.f);
      return end();
    }
    return;
  }
  stats_.max_residual = std::max(stats_.max_residual, rep.residual);
  a.cap = std::min(qs.max_increment, 2.0 * a.cap);  // a solve that converged lets the advance grow back
  Point p = here();
  f_max_ = std::max(f_max_, p.f);
  // The equilibrium path can jump where a contact's crossing topology changes: then no δ
  // puts the largest index inside the window, and the bracket closes on the jump. The break
  // starts from the equilibrium just past it (counted as an overshoot).
  const bool closed = a.bracketed && p.g > target_hi && p.d - a.lo.d <= 1e-9 * std::max(1.0, p.d);
  if (closed) {
    ++stats_.overshoots;
    stats_.max_overshoot = std::max(stats_.max_overshoot, p.g - 1.0);
  }
  if ((p.g >= 1.0 && p.g <= target_hi) || closed) {
    last_increment_ = p.d - a.d_start;
    ++stats_.load_advances;
    begin_avalanche(a.d_start, a.f_start, a.u_start, p.d, p.f);
    return end();
  }
  const double target = 1.0 + 0.5 * qs.break_tol;
  if (p.g < 1.0) {
    a.lo = std::move(p);
    a.glo = a.lo.g - target;
    if (a.bracketed && a.side == -1) a.ghi *= 0.5;
    a.side = -1;
  } else {
    a.hi = std::move(p);
    a.ghi = a.hi.g - target;
    if (a.bracketed && a.side == +1) a.glo *= 0.5;
    a.side = +1;
    if (!a.bracketed) a.glo = a.lo.g - target;
    a.bracketed = true;
  }
}

QuasiStaticDriver::StartState QuasiStaticDriver::first_break_state(World& probe, const scene::SceneDef& def,
                                                                     double fraction) {
  const std::vector<double> rest = probe.positions();
  QuasiStaticDriver d(probe, def);
  while (!probe.finished() && !d.in_avalanche()) d.advance();
  if (probe.unstable() || !d.in_avalanche())
    throw std::runtime_error(fmt::format("{}: key 'plates.start': the first break could not be found: {}", def.source,
                                         probe.reason()));
  StartState s;
  s.first_break = probe.deflection();
  s.deflection = fraction * s.first_break;
  probe.set_positions(lerp(rest, probe.positions(), fraction));
  probe.hold_plate(s.deflection);
  const auto rep = probe.solve_equilibrium(false);
  if (!rep.converged)
    throw std::runtime_error(fmt::format("{}: key 'plates.start_fraction': no equilibrium at δ = {:.6g}: {}", def.source,
                                         s.deflection, rep.message));
  s.positions = probe.positions();
  s.velocities = probe.load_response();
  for (double& v : s.velocities) v *= def.plates.speed;
  return s;
}

void QuasiStaticDriver::start_dynamic(World& world, const StartState& st) {
  world.set_positions(st.positions);
  world.hold_plate(st.deflection);
  world.static_residual();  // the plate force at the start
  world.book_load_advance(0.0, 0.0, st.deflection, world.force_sample().f_elastic, 0.0);
  world.start_moving(st.deflection, st.velocities);
}

}  // namespace crackle::physics
