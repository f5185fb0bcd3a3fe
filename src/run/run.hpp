// One run of the model, the library of `crackle run` (issue 19): the scene is simulated until
// the weak line has broken through (or t_max, or max_steps), with the event log, the loading
// curve and the energy balance written as the run goes, VTU frames, rendered frames and a movie
// if the scene asks, checkpoints, and summary.json at the end. Everything is written to
// DIR.partial/, renamed DIR/ once the run is complete.
//
// From C++ (a scripted run):
//
//   crackle::run::RunRequest req;
//   req.scene = "scenes/ci/bending.toml";
//   req.set = {"breaking.m=4", "run.threads=2"};
//   req.out = "out/m4";
//   req.quiet = true;
//   const crackle::run::RunResult r = crackle::run::execute(req);
//   if (r.status == crackle::run::RunResult::Status::complete) ... r.summary["peak_force"] ...
//
// While it runs, SIGINT and SIGTERM stop it at the next step or equilibrium (ensemble::StopOnSignal):
// the state reached goes into a checkpoint, the logs are closed, summary.json says why, and
// DIR.partial stays, to be continued with `resume`. A bad scene throws scene::SceneError, a
// checkpoint that cannot be used io::CheckpointError (crackle: exit 2); other failures throw
// std::runtime_error. Any exception removes DIR.partial.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace crackle::run {

struct RunRequest {
  /// The scene file (TOML, docs/scenes.md); with `resume`, empty = the run's own scene.toml.
  std::string scene;
  std::vector<std::string> set;  ///< section.key=value overrides of the scene
  /// The output folder DIR (written as DIR.partial/, renamed when complete); with `resume`, the
  /// folder of the interrupted run instead.
  std::filesystem::path out = "out";
  /// The DIR.partial (or DIR) of an interrupted run, continued from its newest checkpoint bit for
  /// bit; then only run.threads, run.progress_every and output.checkpoint_* may be `set`.
  std::filesystem::path resume;
  bool quiet = false;  ///< no progress line and no lines on the run's start and resume (stderr)
};

struct RunResult {
  enum class Status {
    complete,     ///< the run ended normally; its folder is `folder` (DIR)
    interrupted,  ///< SIGINT or SIGTERM: DIR.partial holds everything until then and a checkpoint
    unstable,     ///< the World stopped as unphysical (`reason`); DIR.partial kept for the post-mortem
  };
  Status status = Status::complete;
  int signal = 0;           ///< SIGINT or SIGTERM when interrupted
  std::string signal_name;  ///< "SIGINT" or "SIGTERM" when interrupted
  std::string reason;       ///< why the World stopped (physics::World::reason)
  std::uint64_t steps = 0;
  double t = 0.0;  ///< τ
  std::size_t broken = 0, breakable = 0;
  double wall_s = 0.0;  ///< the whole run's wall time, resumed processes included
  std::filesystem::path folder;  ///< DIR when complete, DIR.partial otherwise
  bool vtu = false;              ///< VTU frames were written (*.pvd, vtu/)
  std::optional<std::size_t> rendered_frames;  ///< frames rendered, when the scene renders
  bool png_frames = false, movie = false;      ///< they are in frames/, in movie.mp4
  nlohmann::json summary;                      ///< what summary.json holds

  /// crackle run's exit code: 0 complete, 1 unstable, 128 + the signal when interrupted.
  [[nodiscard]] int exit_code() const;
};

RunResult execute(const RunRequest& request);

}  // namespace crackle::run
