#include "run/run.hpp"

#include <fmt/format.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string_view>

#include "analysis/force_peak.hpp"
#include "ensemble/process_pool.hpp"
#include "io/checkpoint.hpp"
#include "io/output_dir.hpp"
#include "io/vtk_paraview.hpp"
#include "io/vtk_series.hpp"
#include "model/build.hpp"
#include "physics/quasi_static.hpp"
#include "physics/world.hpp"
#include "run/frame_sink.hpp"
#include "run/progress.hpp"
#include "run/run_logs.hpp"
#include "run/summary.hpp"
#include "scene/scene.hpp"

namespace crackle::run {
namespace {

/// Expected duration of a run, for spreading frames over it: t_max when set; otherwise a
/// beam-theory estimate of the time at which the bottom fibre reaches 1.5 λ_ε (three-point
/// bending: ε_b = 6 δ L_c / span², δ = v0 t). A bending-dominated scene (λ_ε ≥ 1) has no such
/// estimate; then 2 × the same with λ_ε = 0.05 is used. Only frame spacing depends on it: a
/// longer run gets more frames, a shorter one fewer.
double expected_duration(const model::Specimen& sp, const scene::SceneDef& def, double dt) {
  if (def.run.t_max > 0) return def.run.t_max;
  const double span = sp.plates.size() >= 2 ? sp.plates[1].centre.x() - sp.plates[0].centre.x() : sp.length;
  const double eps = def.breaking.lambda_eps < 1.0 ? 1.5 * def.breaking.lambda_eps : 2.0 * 1.5 * 0.05;
  const double t = eps * span * span / (6.0 * sp.height) / def.plates.speed + 0.5 * def.plates.ramp_time;
  return std::min(t, static_cast<double>(def.run.max_steps) * dt);
}

std::uint64_t spread_every(std::int64_t frames, double duration, double dt) {
  return static_cast<std::uint64_t>(std::max(1.0, duration / dt / static_cast<double>(std::max<std::int64_t>(frames, 1))));
}

/// What the run loop keeps besides the World and the driver: the sampled curves, the counters of
/// the loop, the output cursors and the cost so far. All of it goes into a checkpoint.
struct RunState {
  std::vector<model::ForceSample> force;
  std::vector<physics::EnergyReport> energy;
  std::uint64_t seen_breaks = 0, equilibria = 0, calls = 0;
  double first_break = 0.0;
  double wall_before = 0.0;  ///< wall time of the run before this process (resumed runs)
  double vtu_s = 0.0, render_s = 0.0;
  std::uint64_t resumes = 0, checkpoints = 0;
  std::uint64_t frames = 0;  ///< rendered frames written
  double next_checkpoint_t = 0.0;
  RunLogs::Cursor logs;

  void state(model::StateArchive& ar) {
    ar.tag("run");
    ar.vec(force);
    ar.vec(energy);
    ar.pod(seen_breaks);
    ar.pod(equilibria);
    ar.pod(calls);
    ar.pod(first_break);
    ar.pod(wall_before);
    ar.pod(vtu_s);
    ar.pod(render_s);
    ar.pod(resumes);
    ar.pod(checkpoints);
    ar.pod(frames);
    ar.pod(next_checkpoint_t);
    ar.pod(logs);
  }
};

/// Test hooks of the kill tests (tests/app/test_resume.cpp), read from the environment:
/// CRACKLE_TEST_KILL_AT_CALL=N kills the process (SIGKILL) right after the N-th unit of work of
/// the loop (a step, or an equilibrium of the quasi-static driving) has been logged;
/// CRACKLE_TEST_KILL_AT_BREAK=K right after the step that broke the K-th beam (inside an
/// avalanche); CRACKLE_TEST_KILL_IN_CHECKPOINT=K halfway through writing the run's K-th checkpoint.
std::uint64_t env_u64(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::strtoull(v, nullptr, 10) : 0;
}

/// The cost of this process's checkpoints, for summary.json.
struct CheckpointCost {
  double seconds = 0.0, max_seconds = 0.0;
  std::uint64_t bytes = 0;
};

/// summary.json of a run that has ended (or stopped at `stop_signal`).
nlohmann::json make_summary(const scene::SceneDef& def, const model::Specimen& sp, const physics::World& world,
                            const physics::QuasiStaticDriver* driver, const RunState& rs, int stop_signal,
                            const char* signal_name, double wall, double process_wall, const CheckpointCost& ck,
                            const io::VtuSeries* vtu, const FrameSink* frames) {
  const auto& force = rs.force;
  const double vtu_s = rs.vtu_s, render_s = rs.render_s;
  const double first_break = rs.first_break;
  nlohmann::json j;
  j["scene"] = def.run.name;
  j["specimen"] = specimen_summary(sp);
  j["stop_reason"] = stop_signal != 0 ? fmt::format("interrupted by {}", signal_name) : world.reason();
  if (stop_signal != 0)
    j["interrupted"] = {{"signal", signal_name}, {"step", world.step_count()}, {"t", world.time()},
                        {"broken", world.broken_count()}};
  j["steps"] = world.step_count();
  j["dt"] = world.dt();
  const auto& ts = world.time_step_info();
  j["dt_limit"] = ts.dt_crit;
  j["omega_max_bound"] = ts.omega_max;
  j["integrator"] = def.integrator.scheme;
  j["t_end"] = world.time();
  j["t_tot"] = world.events().empty() ? 0.0 : world.events().back().t;
  j["broken"] = world.broken_count();
  j["multi_break_steps"] = world.multi_break_steps();
  j["driving"] = def.plates.driving;
  if (driver) {
    const auto& q = driver->stats();
    const auto& st = world.static_stats();
    j["quasi_static"] = {{"load_advances", q.load_advances}, {"advance_solves", q.advance_solves},
                         {"avalanches", q.avalanches}, {"restarts", q.restarts}, {"relax_resumes", q.relax_resumes}, {"retries", q.retries}, {"failed_advances", q.failed_advances},
                         {"overshoots", q.overshoots}, {"unstable_advances", q.unstable_advances}, {"max_overshoot", q.max_overshoot}, {"tails_cut", q.tails_cut},
                         {"dynamic_steps", q.dynamic_steps}, {"max_residual", q.max_residual},
                         {"solves", st.solves}, {"newton_iterations", st.iterations},
                         {"factorizations", st.factorizations}, {"stale_factorizations", st.stale_factorizations}, {"lu_fallbacks", st.lu_fallbacks},
                         {"krylov_iterations", st.krylov_iterations}, {"line_search_cuts", st.line_search_cuts}, {"stalled", st.stalled}, {"damped_relaxations", st.damped_relaxations},
                         {"relaxation_dissipated", st.relaxation_dissipated}, {"max_pin_reaction", st.max_pin_reaction},
                         {"seconds", {{"dynamics", q.dynamic_seconds}, {"load_advances", q.load_seconds},
                                      {"relaxations", q.relax_seconds}, {"assemble", st.assemble_seconds},
                                      {"factorize", st.factor_seconds}, {"krylov", st.krylov_seconds}}}};
  }
  if (first_break > 0.0) j["start"] = {{"first_break_deflection", first_break}, {"start_deflection", def.plates.start_fraction * first_break}};
  if (force.size() > 2) {
    const auto peak = analysis::run_force_peak(force, world.events(), world.breakable_count(),
                                               static_cast<std::size_t>(def.analysis.smooth_window), def.analysis.peak_drop,
                                               def.analysis.peak_avalanche);
    j["peak_force"] = peak.force;
    j["peak_force_raw"] = peak.force_raw;
    j["peak_time"] = peak.t;
    j["peak_deflection"] = peak.deflection;
    j["smooth_window"] = peak.window;
    if (peak.dropped) j["force_max_after_peak"] = peak.force_after;
    if (peak.cut) j["peak_before_avalanche_of"] = peak.cut_breaks;  // docs/model.md #33: the scan ended there
    j["damage_at_peak"] = analysis::damage_at(world.events(), peak.t, world.breakable_count());
  }
  const auto e = world.energy();
  j["energy"] = {{"kinetic", e.kinetic}, {"beam_elastic", e.beam_elastic}, {"contact_elastic", e.contact_elastic},
                 {"plate_work", e.plate_work}, {"dissipated", e.dissipated}, {"released", e.released},
                 {"residual", e.residual()},
                 {"relative_residual", e.plate_work > 0 ? e.residual() / e.plate_work : 0.0}};
  const auto& cs = world.contact_stats();
  j["contacts"] = {{"evaluated", cs.evaluated}, {"multi_crossing", cs.multi_crossing}, {"no_chord", cs.no_chord},
                   {"rebuilds", cs.rebuilds}, {"max_plate_overlap", cs.max_plate_overlap},
                   {"max_plate_overlap_over_mean_area", cs.max_plate_overlap / sp.mean_grain_area()},
                   {"max_pair_overlap", cs.max_pair_overlap}};
  if (def.contact.bonded_overlap == "shared_edge")  // docs/model.md #36
    j["contacts"]["shared_edge"] = {{"evaluated", cs.shared_edge}, {"fallbacks", cs.shared_edge_fallbacks},
                                    {"fallbacks_rotation", cs.shared_edge_rotation}};
  j["wall_time_s"] = wall;
  j["grain_steps_per_s"] = static_cast<double>(world.step_count()) * static_cast<double>(sp.grains.size()) / wall;
  nlohmann::json phases = nlohmann::json::object();
  for (const auto& p : world.phase_times()) phases[p.name] = p.seconds;
  j["phase_seconds"] = phases;
  j["effects"] = world.phase_names();
  if (vtu) j["vtu_frames"] = vtu->frames();
  if (frames) j["rendered_frames"] = frames->frames();
  // Output cost inside the loop (snapshots, VTU files, rendering, encoding), for
  // docs/performance.md: the share of the run's wall time spent on output.
  j["output_seconds"] = {{"vtu", vtu_s}, {"render", render_s}, {"share", (vtu_s + render_s) / wall}};
  // Checkpoints of this process (their cost, for docs/performance.md) and of the whole run.
  j["checkpoints"] = {{"written", rs.checkpoints}, {"resumes", rs.resumes}, {"seconds", ck.seconds},
                      {"max_seconds", ck.max_seconds}, {"bytes", ck.bytes},
                      {"share", ck.seconds / std::max(process_wall, 1e-9)}};
  j["state_hash"] = state_hash(world);
  j["work_units"] = rs.calls;  // steps, and equilibria of the quasi-static driving
  return j;
}

}  // namespace

int RunResult::exit_code() const {
  switch (status) {
    case Status::complete: return 0;
    case Status::unstable: return 1;
    case Status::interrupted: return 128 + signal;
  }
  return 1;
}

RunResult execute(const RunRequest& request) {
  std::string scene_path = request.scene;
  std::filesystem::path out_dir = request.out;
  std::filesystem::path resume_dir;
  const bool resuming = !request.resume.empty();
  if (resuming) {
    // DIR.partial, or DIR whose DIR.partial exists.
    resume_dir = request.resume;
    if (resume_dir.filename().empty()) resume_dir = resume_dir.parent_path();
    if (resume_dir.extension() != ".partial") resume_dir += ".partial";
    if (!std::filesystem::is_directory(resume_dir))
      throw io::CheckpointError(fmt::format("{}: no such folder: --resume expects the DIR.partial of an interrupted run",
                                            resume_dir.string()));
    std::string final_dir = resume_dir.string();
    final_dir.resize(final_dir.size() - std::string_view(".partial").size());
    out_dir = final_dir;
    if (scene_path.empty()) scene_path = (resume_dir / "scene.toml").string();
  }
  const scene::SceneDef def = scene::load_scene(scene_path, request.set);
  std::optional<io::Checkpoint> checkpoint;
  if (resuming) {
    checkpoint = io::read_checkpoint(resume_dir, io::scene_fingerprint(def));
    if (def.render.enabled && def.render.movie && !def.render.png)
      throw scene::SceneError(fmt::format(
          "{}: key 'render.png': a movie resumes from the PNG frames of the run before the checkpoint, but this run "
          "kept none (render.png = false): its movie cannot be resumed. Set render.movie = false to resume without it",
          scene_path));
  }
  const model::Specimen sp = model::build_specimen(def);
  physics::World world(sp, def);  // refuses an unstable Δt before any output exists
  const bool quasi_static = def.plates.driving == "quasi_static";
  RunState rs;
  if (!checkpoint && !quasi_static && def.plates.start == "first_break") {
    // Skip the quiet loading: start at the equilibrium just below the first break, the grains
    // moving with the quasi-static velocity field (found on a quasi-static copy of the world).
    scene::SceneDef qdef = def;
    qdef.plates.driving = "quasi_static";
    physics::World probe(sp, qdef);
    const auto st = physics::QuasiStaticDriver::first_break_state(probe, qdef, def.plates.start_fraction);
    physics::QuasiStaticDriver::start_dynamic(world, st);
    rs.first_break = st.first_break;
  }
  std::unique_ptr<physics::QuasiStaticDriver> driver;
  if (quasi_static) driver = std::make_unique<physics::QuasiStaticDriver>(world, def);
  std::optional<io::OutputDir> out_store;
  if (checkpoint) out_store.emplace(out_dir, io::OutputDir::resume_tag{});
  else out_store.emplace(out_dir);
  io::OutputDir& out = *out_store;
  if (!checkpoint) io::write_text_atomic(out.path() / "scene.toml", scene::to_toml(def));
  if (!request.quiet)
    std::fprintf(stderr, "crackle run: %zu grains, %zu beams, N = %zu; Δt = %.4g τ (limit %.4g); phases:",
                 sp.grains.size(), sp.beams.size(), sp.breakable.size(), world.dt(),
                 world.time_step_info().dt_crit);
  if (!request.quiet) {
    for (const auto& n : world.phase_names()) std::fprintf(stderr, " %s", n.c_str());
    std::fprintf(stderr, "\n");
  }

  const double horizon = expected_duration(sp, def, world.dt());
  // Quasi-static driving: VTU snapshots and frames at the equilibria (before and after each
  // avalanche, about 2 per weak-line beam) and every K integrated steps, spread the same way.
  const auto qs_spread = [&](std::int64_t frames) {
    return static_cast<std::uint64_t>(std::max<std::int64_t>(1, static_cast<std::int64_t>(2 * sp.breakable.size()) / std::max<std::int64_t>(frames, 1)));
  };
  std::unique_ptr<io::VtuSeries> vtu;
  std::uint64_t vtu_every = 0;
  if (def.output.vtu_every > 0 || def.output.vtu_frames > 0) {
    vtu = std::make_unique<io::VtuSeries>(
        out.path(), sp, io::vtu_options(def.output.vtu_layout, def.output.vtu_compression));
    vtu_every = def.output.vtu_every > 0 ? static_cast<std::uint64_t>(def.output.vtu_every)
                                         : spread_every(def.output.vtu_frames, horizon, world.dt());
    io::ParaviewScriptOptions pv;
    pv.eps_range = def.render.strain_range;
    io::write_paraview_script(out.path(), pv);
  }
  std::unique_ptr<FrameSink> frames;
  std::uint64_t frame_every = 0;
  if (def.render.enabled) {
    frames = std::make_unique<FrameSink>(out.path(), def.render, sp);
    frame_every = def.render.every > 0 ? static_cast<std::uint64_t>(def.render.every)
                                       : spread_every(def.render.frames, horizon, world.dt());
  }

  // The checkpoint's payload: the loop's state, the World's, the driver's, the VTU indices.
  auto save_state = [&] {
    auto ar = model::StateArchive::writer();
    rs.state(ar);
    world.state(ar);
    if (driver) driver->state(ar);
    if (vtu) vtu->state(ar);
    return ar.bytes();
  };
  std::unique_ptr<RunLogs> logs_store;
  if (checkpoint) {
    try {
      auto ar = model::StateArchive::reader(checkpoint->payload);
      rs.state(ar);
      world.state(ar);
      if (driver) driver->state(ar);
      if (vtu) vtu->state(ar);
      if (!ar.at_end()) throw model::StateArchiveError("checkpoint state: bytes left over after the last section");
    } catch (const model::StateArchiveError& e) {
      throw io::CheckpointError(fmt::format("{}: {}", (resume_dir / io::kCheckpointFile).string(), e.what()));
    }
    if (frames) frames->resume_at(static_cast<std::size_t>(rs.frames));
    ++rs.resumes;
    logs_store = std::make_unique<RunLogs>(out.path(), driver != nullptr, rs.logs);
    std::filesystem::remove(out.path() / "summary.json");  // the interrupted run's; a new one is written at the end
    if (!request.quiet)
      std::fprintf(stderr, "crackle run: resuming %s from checkpoint %llu at step %llu (t = %.6g τ, %zu/%zu beams broken)\n",
                   resume_dir.c_str(), static_cast<unsigned long long>(checkpoint->header.number),
                   static_cast<unsigned long long>(world.step_count()), world.time(), world.broken_count(),
                   world.breakable_count());
    checkpoint->payload.clear();
    checkpoint->payload.shrink_to_fit();
  } else {
    logs_store = std::make_unique<RunLogs>(out.path(), driver != nullptr);  // force.csv has the equilibrium column iff quasi-static
  }
  RunLogs& logs = *logs_store;
  auto& force = rs.force;
  auto& energy = rs.energy;
  const auto force_every = static_cast<std::uint64_t>(def.output.force_every);
  const auto energy_every = static_cast<std::uint64_t>(def.output.energy_every);
  // SIGINT and SIGTERM (a batch system's kill) only set a flag while the loop runs; it stops at
  // the next step or equilibrium, writes a checkpoint, and leaves DIR.partial (the flag is the
  // one of a sweep's pool: ensemble::StopOnSignal).
  const ensemble::StopOnSignal signals;
  Progress progress(request.quiet);
  using Clock = std::chrono::steady_clock;
  auto timed = [](double& acc, auto&& fn) {
    const auto t0 = Clock::now();
    fn();
    acc += std::chrono::duration<double>(Clock::now() - t0).count();
  };
  if (!checkpoint) {
    force.push_back(world.force_sample());
    force.back().equilibrium = driver != nullptr;  // the unloaded bar
    energy.push_back(world.energy());
    if (vtu) vtu->write(world.snapshot(force));
    if (frames) frames->add(world.snapshot(force));
    logs.update(world.events(), force, energy);
    if (def.output.checkpoint_every > 0) rs.next_checkpoint_t = world.time() + def.output.checkpoint_every;
  }
  const double t_limit = horizon;

  const std::uint64_t kill_at_call = env_u64("CRACKLE_TEST_KILL_AT_CALL");
  const std::uint64_t kill_in_checkpoint = env_u64("CRACKLE_TEST_KILL_IN_CHECKPOINT");
  const std::uint64_t kill_at_break = env_u64("CRACKLE_TEST_KILL_AT_BREAK");
  const std::uint64_t term_in_advance = env_u64("CRACKLE_TEST_TERM_IN_ADVANCE");  // SIGTERM after this many load-advance solves
  std::uint64_t advance_solves = 0;
  CheckpointCost ck;
  auto last_checkpoint = Clock::now();
  auto write_checkpoint = [&] {
    const auto t0 = Clock::now();
    rs.logs = logs.cursor();
    rs.frames = frames ? frames->frames() : 0;
    ++rs.checkpoints;
    const double wall_before = rs.wall_before;
    rs.wall_before += progress.elapsed();  // as the resumed run will count it
    const std::string payload = save_state();
    rs.wall_before = wall_before;
    io::CheckpointHeader h{io::build_id(), io::scene_fingerprint(def), world.step_count(), world.time(),
                           world.broken_count(), rs.checkpoints, rs.calls};
    const bool kill = kill_in_checkpoint != 0 && rs.checkpoints == kill_in_checkpoint;
    io::write_checkpoint(out.path(), h, payload, [&] {
      if (kill) ::raise(SIGKILL);
    });
    ck.bytes = payload.size();
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    ck.seconds += dt;
    ck.max_seconds = std::max(ck.max_seconds, dt);
    last_checkpoint = Clock::now();
  };

  while (!world.finished() && ensemble::StopOnSignal::stop() == 0) {
    // One integrated step, or (quasi-static driving) one equilibrium: a relaxation after an
    // avalanche or a load advance to the next break, sampled as a whole.
    const auto did = driver ? driver->advance() : physics::QuasiStaticDriver::Did::step;
    const bool eq = did == physics::QuasiStaticDriver::Did::equilibrium;
    if (!driver) world.step();
    const std::uint64_t s = world.step_count();
    const bool last = world.finished();
    ++rs.calls;
    rs.equilibria += eq;
    const bool eq_sample = eq && rs.equilibria % qs_spread(def.output.vtu_frames) == 0;
    const bool step_sample = !eq && (!driver || driver->in_avalanche() || last);
    if ((step_sample && s % force_every == 0) || eq || last) {
      force.push_back(world.force_sample());
      force.back().equilibrium = eq && !world.finished();
    }
    if ((step_sample && s % energy_every == 0) || eq || last) energy.push_back(world.energy());
    if (vtu && ((step_sample && s % vtu_every == 0) || (driver && eq_sample) || last))
      timed(rs.vtu_s, [&] { vtu->write(world.snapshot(force)); });
    const std::uint64_t breaks_before = rs.seen_breaks;
    const bool broke = world.events().size() > rs.seen_breaks;
    rs.seen_breaks = world.events().size();
    if (frames && ((step_sample && s % frame_every == 0) || last || (broke && def.render.on_breaks) ||
                   (driver && eq && rs.equilibria % qs_spread(def.render.frames) == 0)))
      timed(rs.render_s, [&] { frames->add(world.snapshot(force)); });
    logs.update(world.events(), force, energy);
    if (!last) {
      const bool by_wall = def.output.checkpoint_wall > 0 &&
                           std::chrono::duration<double>(Clock::now() - last_checkpoint).count() >= def.output.checkpoint_wall;
      const bool by_time = def.output.checkpoint_every > 0 && world.time() >= rs.next_checkpoint_t;
      if (by_time)
        while (rs.next_checkpoint_t <= world.time()) rs.next_checkpoint_t += def.output.checkpoint_every;
      if (by_wall || by_time) write_checkpoint();
    }
    if (did == physics::QuasiStaticDriver::Did::solve && !driver->in_avalanche() && term_in_advance != 0 &&
        ++advance_solves == term_in_advance)
      ::raise(SIGTERM);
    if ((kill_at_call != 0 && rs.calls == kill_at_call) ||
        (kill_at_break != 0 && breaks_before < kill_at_break && rs.seen_breaks >= kill_at_break))
      ::raise(SIGKILL);
    if ((driver ? (rs.calls & 255) == 0 || eq : (s & 255) == 0)) {
      const double frac_t = driver ? 0.0 : std::min(1.0, world.time() / t_limit);
      const double frac_b = static_cast<double>(world.broken_count()) / static_cast<double>(std::max<std::size_t>(1, world.breakable_count()));
      const double rate = static_cast<double>(s) * static_cast<double>(sp.grains.size()) / std::max(progress.elapsed(), 1e-9);
      progress.update(std::max(frac_t, frac_b), 1.0,
                      fmt::format("step {} t={:.4g} broken {}/{} F={:.4g} | {:.3g} grain-steps/s", s, world.time(),
                                  world.broken_count(), world.breakable_count(),
                                  force.back().f_elastic + force.back().f_damping, rate));
    }
  }
  progress.finish();
  if (frames) timed(rs.render_s, [&] { frames->close(); });
  const int stop_signal = ensemble::StopOnSignal::stop();
  // Interrupted: a checkpoint of the state reached, before the interruption's own log rows.
  if (stop_signal != 0 && !world.finished()) write_checkpoint();
  const double wall = rs.wall_before + progress.elapsed();
  if (stop_signal != 0) {
    // The last state goes into the logs as it is, marked by the summary as interrupted.
    force.push_back(world.force_sample());
    energy.push_back(world.energy());
  }
  logs.update(world.events(), force, energy);
  logs.close();

  const char* signal_name = stop_signal == SIGINT ? "SIGINT" : "SIGTERM";
  RunResult result;
  result.summary = make_summary(def, sp, world, driver.get(), rs, stop_signal, signal_name, wall, progress.elapsed(),
                                ck, vtu.get(), frames.get());
  io::write_text_atomic(out.path() / "summary.json", result.summary.dump(2) + "\n");

  result.reason = world.reason();
  result.steps = world.step_count();
  result.t = world.time();
  result.broken = world.broken_count();
  result.breakable = world.breakable_count();
  result.wall_s = wall;
  result.vtu = vtu != nullptr;
  if (frames) result.rendered_frames = frames->frames();
  result.png_frames = def.render.png;
  result.movie = def.render.movie;
  result.folder = out.path();
  if (stop_signal != 0) {
    out.keep();  // never renamed: DIR.partial holds everything computed until the signal
    result.status = RunResult::Status::interrupted;
    result.signal = stop_signal;
    result.signal_name = signal_name;
    return result;
  }
  if (world.unstable()) {
    out.keep();  // not renamed, so never presented as whole; kept for the post-mortem
    result.status = RunResult::Status::unstable;
    return result;
  }
  std::filesystem::remove(out.path() / io::kCheckpointFile);  // a complete run needs none
  out.commit();
  result.folder = out.final_path();
  return result;
}

}  // namespace crackle::run
