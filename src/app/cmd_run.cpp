// crackle run SCENE -o DIR: simulate until the weak line has broken through, writing the
// event log, the loading curve, the energy balance, a summary, and (if asked) VTU frames,
// rendered frames and a movie.
#include <fmt/format.h>

#include <signal.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <fstream>
#include <nlohmann/json.hpp>

#include "analysis/events_io.hpp"
#include "analysis/force_peak.hpp"
#include "app/commands.hpp"
#include "app/progress.hpp"
#include "app/summary.hpp"
#include "io/checkpoint.hpp"
#include "io/output_dir.hpp"
#include "io/vtk_paraview.hpp"
#include "io/vtk_series.hpp"
#include "model/build.hpp"
#include "physics/quasi_static.hpp"
#include "physics/world.hpp"
#include "render/frame_renderer.hpp"
#include "render/movie_writer.hpp"
#include "scene/scene.hpp"

namespace crackle::app {
namespace {

std::string energy_csv_row(const physics::EnergyReport& e) {
  return fmt::format("{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.6g}\n", e.t, e.kinetic,
                     e.beam_elastic, e.contact_elastic, e.plate_work, e.dissipated, e.released, e.residual());
}

/// The run's logs, written as the run goes (issue 18: nothing lost when a run is killed):
/// events.csv gets every break and is flushed after each step that broke a beam; force.csv and
/// energy.csv get their rows as they are sampled and are flushed at least every
/// `kFlushSeconds` of wall time. The bytes are those of analysis::write_events_csv and
/// write_force_csv on the whole run.
class RunLogs {
 public:
  static constexpr double kFlushSeconds = 2.0;

  /// Where the logs stood at a checkpoint: bytes in each file and rows taken from each vector.
  struct Cursor {
    std::uint64_t events_bytes = 0, force_bytes = 0, energy_bytes = 0;
    std::uint64_t n_events = 0, n_force = 0, n_energy = 0;
  };

  RunLogs(const std::filesystem::path& dir, bool equilibrium_column)
      : dir_(dir), eq_(equilibrium_column), events_(open("events.csv")), force_(open("force.csv")),
        energy_(open("energy.csv")) {
    events_ << analysis::events_csv_header;
    force_ << analysis::force_csv_header(eq_);
    energy_ << "t,kinetic,beam_elastic,contact_elastic,plate_work,dissipated,released,residual\n";
    flush_all();
  }
  /// Resuming: each log cut back to its length at the checkpoint (what the killed run wrote
  /// after it is written again, the same bytes) and appended to from there.
  RunLogs(const std::filesystem::path& dir, bool equilibrium_column, const Cursor& at)
      : dir_(dir), eq_(equilibrium_column), events_(reopen("events.csv", at.events_bytes)),
        force_(reopen("force.csv", at.force_bytes)), energy_(reopen("energy.csv", at.energy_bytes)),
        n_events_(at.n_events), n_force_(at.n_force), n_energy_(at.n_energy) {}

  /// Flushes every log and says where they stand (for a checkpoint).
  Cursor cursor() {
    flush_all();
    Cursor c;
    c.events_bytes = static_cast<std::uint64_t>(events_.tellp());
    c.force_bytes = static_cast<std::uint64_t>(force_.tellp());
    c.energy_bytes = static_cast<std::uint64_t>(energy_.tellp());
    c.n_events = n_events_;
    c.n_force = n_force_;
    c.n_energy = n_energy_;
    return c;
  }

  /// Appends what is new in the run's vectors since the last call.
  void update(const std::vector<model::BreakEvent>& events, const std::vector<model::ForceSample>& force,
              const std::vector<physics::EnergyReport>& energy) {
    const bool broke = events.size() > n_events_;
    for (; n_events_ < events.size(); ++n_events_) events_ << analysis::events_csv_row(events[n_events_]);
    for (; n_force_ < force.size(); ++n_force_) force_ << analysis::force_csv_row(force[n_force_], eq_);
    for (; n_energy_ < energy.size(); ++n_energy_) energy_ << energy_csv_row(energy[n_energy_]);
    if (broke) flush(events_, "events.csv");
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_flush_).count() >= kFlushSeconds) {
      flush(force_, "force.csv");
      flush(energy_, "energy.csv");
      last_flush_ = now;
    }
  }

  void close() {
    flush_all();
    for (auto* f : {&events_, &force_, &energy_}) f->close();
  }

 private:
  using Clock = std::chrono::steady_clock;

  std::ofstream open(const char* name) {
    std::ofstream f(dir_ / name, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error(fmt::format("{}: cannot write", (dir_ / name).string()));
    return f;
  }
  std::ofstream reopen(const char* name, std::uint64_t bytes) {
    const auto path = dir_ / name;
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec || size < bytes)
      throw io::CheckpointError(fmt::format("{}: {} bytes, but the checkpoint was written when it had {}: the folder "
                                           "is not the one the checkpoint belongs to",
                                           path.string(), ec ? 0 : size, bytes));
    std::filesystem::resize_file(path, bytes);
    std::ofstream f(path, std::ios::binary | std::ios::app);
    if (!f) throw std::runtime_error(fmt::format("{}: cannot write", path.string()));
    return f;
  }
  void flush(std::ofstream& f, const char* name) {
    f.flush();
    if (!f) throw std::runtime_error(fmt::format("{}: write failed", (dir_ / name).string()));
  }
  void flush_all() {
    flush(events_, "events.csv");
    flush(force_, "force.csv");
    flush(energy_, "energy.csv");
    last_flush_ = Clock::now();
  }

  std::filesystem::path dir_;
  bool eq_;
  std::ofstream events_, force_, energy_;
  std::size_t n_events_ = 0, n_force_ = 0, n_energy_ = 0;
  Clock::time_point last_flush_ = Clock::now();
};

/// SIGINT and SIGTERM (a batch system's kill) end the run at the next step or equilibrium: the
/// logs are closed, summary.json says the run was interrupted and why, DIR.partial stays.
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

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

/// Frames while simulating: PNG files and/or a movie, at a cadence and after breaks.
class FrameSink {
 public:
  FrameSink(const std::filesystem::path& dir, const scene::RenderDef& def, const model::Specimen& sp)
      : dir_(dir), def_(def), renderer_(render::RenderOptions::from(def), sp) {
    if (def.png) std::filesystem::create_directories(dir / "frames");
    if (def.movie) movie_ = std::make_unique<render::MovieWriter>(dir / "movie.mp4", render::MovieOptions::from(def));
  }
  void add(const model::Snapshot& snap) {
    const auto& rgb = renderer_.render_rgb(snap);
    if (def_.png) renderer_.write_png(dir_ / "frames" / fmt::format("frame_{:06d}.png", count_));
    if (movie_) movie_->add_frame(rgb);
    ++count_;
  }
  void close() {
    if (movie_) movie_->close();
  }
  [[nodiscard]] std::size_t frames() const { return count_; }
  /// Resuming: the frames written before the checkpoint are on disk as PNG files; the next is
  /// number `n`. A movie starts again from them (the killed run's ffmpeg never finished it), so
  /// it gets the same frames as the uninterrupted run's.
  void resume_at(std::size_t n) {
    count_ = n;
    if (movie_)
      for (std::size_t k = 0; k < n; ++k)
        movie_->add_frame(render::read_png_rgb(dir_ / "frames" / fmt::format("frame_{:06d}.png", k),
                                               static_cast<int>(def_.width), static_cast<int>(def_.height)));
  }

 private:
  std::filesystem::path dir_;
  scene::RenderDef def_;
  render::FrameRenderer renderer_;
  std::unique_ptr<render::MovieWriter> movie_;
  std::size_t count_ = 0;
};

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

/// A hash of the final state (positions, velocities, broken beams) for summary.json: two runs
/// that end in the same state have the same hash.
std::string state_hash(const physics::World& w) {
  auto bytes = [](const auto& v) {
    return std::string_view(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(v[0]));
  };
  std::uint64_t h = io::fnv1a(bytes(w.positions()));
  h = io::fnv1a(bytes(w.velocities()), h);
  for (const auto& e : w.events())
    h = io::fnv1a(std::string_view(reinterpret_cast<const char*>(&e.beam), sizeof e.beam), h);
  return fmt::format("{:016x}", h);
}

struct RunOptions {
  CommonOptions common;
  std::string resume;
};

const RegisterCommand reg_run{{"run", "simulate the fracture; write statistics, VTU, frames and a movie", 20,
                               [](CLI::App& sub) {
                                 auto opt = std::make_shared<RunOptions>();
                                 add_scene_options(sub, opt->common);
                                 sub.get_option("scene")
                                     ->required(false)
                                     ->description("scene file (TOML), see docs/scenes.md; with --resume, the run's own scene.toml by default");
                                 sub.add_option("--resume", opt->resume,
                                                "continue the interrupted run in DIR.partial (or DIR) from its newest checkpoint, "
                                                "bit for bit; only run.threads, run.progress_every and output.checkpoint_* may be --set");
                                 return std::function<int()>([opt] {
                                   if (opt->resume.empty() && opt->common.scene.empty()) {
                                     std::fprintf(stderr, "crackle run: expected a scene file (or --resume DIR.partial)\n");
                                     return 2;
                                   }
                                   return cmd_run(opt->common, opt->resume);
                                 });
                               }}};

}  // namespace

int cmd_run(const CommonOptions& opt_in, const std::string& resume) {
  CommonOptions opt = opt_in;
  std::filesystem::path resume_dir;
  if (!resume.empty()) {
    // DIR.partial, or DIR whose DIR.partial exists.
    resume_dir = resume;
    if (resume_dir.filename().empty()) resume_dir = resume_dir.parent_path();
    if (resume_dir.extension() != ".partial") resume_dir += ".partial";
    if (!std::filesystem::is_directory(resume_dir))
      throw io::CheckpointError(fmt::format("{}: no such folder: --resume expects the DIR.partial of an interrupted run",
                                           resume_dir.string()));
    std::string final_dir = resume_dir.string();
    final_dir.resize(final_dir.size() - std::string_view(".partial").size());
    opt.out = final_dir;
    if (opt.scene.empty()) opt.scene = (resume_dir / "scene.toml").string();
  }
  const scene::SceneDef def = scene::load_scene(opt.scene, opt.set);
  std::optional<io::Checkpoint> checkpoint;
  if (!resume.empty()) {
    checkpoint = io::read_checkpoint(resume_dir, io::scene_fingerprint(def));
    if (def.render.enabled && def.render.movie && !def.render.png)
      throw scene::SceneError(fmt::format(
          "{}: key 'render.png': a movie resumes from the PNG frames of the run before the checkpoint, but this run "
          "kept none (render.png = false): its movie cannot be resumed. Set render.movie = false to resume without it",
          opt.scene));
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
  if (checkpoint) out_store.emplace(std::filesystem::path(opt.out), io::OutputDir::resume_tag{});
  else out_store.emplace(std::filesystem::path(opt.out));
  io::OutputDir& out = *out_store;
  if (!checkpoint) io::write_text_atomic(out.path() / "scene.toml", scene::to_toml(def));
  if (!opt.quiet)
    std::fprintf(stderr, "crackle run: %zu grains, %zu beams, N = %zu; Δt = %.4g τ (limit %.4g); phases:",
                 sp.grains.size(), sp.beams.size(), sp.breakable.size(), world.dt(),
                 world.time_step_info().dt_crit);
  if (!opt.quiet) {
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
    if (!opt.quiet)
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
  const StopSignals signals;
  Progress progress(opt.quiet);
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
  double checkpoint_s = 0.0, checkpoint_max_s = 0.0;
  std::uint64_t checkpoint_bytes = 0;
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
    checkpoint_bytes = payload.size();
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    checkpoint_s += dt;
    checkpoint_max_s = std::max(checkpoint_max_s, dt);
    last_checkpoint = Clock::now();
  };

  while (!world.finished() && g_stop_signal == 0) {
    // One integrated step, or (quasi-static driving) one equilibrium: a relaxation after an
    // avalanche or a load advance to the next break, sampled as a whole.
    const bool eq = driver && driver->advance() == physics::QuasiStaticDriver::Did::equilibrium;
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
  const int stop_signal = g_stop_signal;
  // Interrupted: a checkpoint of the state reached, before the interruption's own log rows.
  if (stop_signal != 0 && !world.finished()) write_checkpoint();
  const double wall = rs.wall_before + progress.elapsed();
  const double vtu_s = rs.vtu_s, render_s = rs.render_s;
  const double first_break = rs.first_break;
  if (stop_signal != 0) {
    // The last state goes into the logs as it is, marked by the summary as interrupted.
    force.push_back(world.force_sample());
    energy.push_back(world.energy());
  }
  logs.update(world.events(), force, energy);
  logs.close();

  nlohmann::json j;
  j["scene"] = def.run.name;
  j["specimen"] = specimen_summary(sp);
  const char* signal_name = stop_signal == SIGINT ? "SIGINT" : "SIGTERM";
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
    const auto peak = analysis::force_peak(force, static_cast<std::size_t>(def.analysis.smooth_window), analysis::ForceSignal::elastic, def.analysis.peak_drop);
    j["peak_force"] = peak.force;
    j["peak_force_raw"] = peak.force_raw;
    j["peak_time"] = peak.t;
    j["peak_deflection"] = peak.deflection;
    j["smooth_window"] = peak.window;
    if (peak.dropped) j["force_max_after_peak"] = peak.force_after;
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
  j["checkpoints"] = {{"written", rs.checkpoints}, {"resumes", rs.resumes}, {"seconds", checkpoint_s},
                      {"max_seconds", checkpoint_max_s}, {"bytes", checkpoint_bytes},
                      {"share", checkpoint_s / std::max(progress.elapsed(), 1e-9)}};
  j["state_hash"] = state_hash(world);
  j["work_units"] = rs.calls;  // steps, and equilibria of the quasi-static driving
  io::write_text_atomic(out.path() / "summary.json", j.dump(2) + "\n");

  if (stop_signal != 0) {
    out.keep();  // never renamed: DIR.partial holds everything computed until the signal
    std::fprintf(stderr, "crackle run: interrupted by %s at step %llu (t = %.6g τ, %zu/%zu beams broken); "
                 "the results so far are in %s/\n", signal_name, static_cast<unsigned long long>(world.step_count()),
                 world.time(), world.broken_count(), world.breakable_count(), out.path().c_str());
    return 128 + stop_signal;
  }
  if (world.unstable()) {
    out.keep();  // not renamed, so never presented as whole; kept for the post-mortem
    std::fprintf(stderr, "crackle run: error: %s\n  the results until then are in %s/ (not a complete run)\n",
                 world.reason().c_str(), out.path().c_str());
    return 1;
  }
  std::filesystem::remove(out.path() / io::kCheckpointFile);  // a complete run needs none
  out.commit();
  if (!opt.quiet)
    std::printf("crackle run: %s after %llu steps (t = %.5g τ, %.1f s wall); %zu/%zu beams broken\n"
                "  outputs in %s/ (scene.toml, events.csv, force.csv, energy.csv, summary.json%s)\n",
                world.reason().c_str(), static_cast<unsigned long long>(world.step_count()), world.time(), wall,
                world.broken_count(), world.breakable_count(), out.final_path().c_str(),
                vtu ? ", *.pvd, vtu/" : "");
  if (!opt.quiet && frames)
    std::printf("  %zu frames%s%s\n", frames->frames(), def.render.png ? " in frames/" : "",
                def.render.movie ? ", movie.mp4" : "");
  return 0;
}

}  // namespace crackle::app
