// crackle run SCENE -o DIR: simulate until the weak line has broken through, writing the
// event log, the loading curve, the energy balance, a summary, and (if asked) VTU frames,
// rendered frames and a movie. The run itself is src/run (run::execute); this file parses the
// options and prints the outcome.
#include <cstdio>
#include <memory>

#include "app/commands.hpp"
#include "run/run.hpp"

namespace crackle::app {
namespace {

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

int cmd_run(const CommonOptions& opt, const std::string& resume) {
  run::RunRequest req;
  req.scene = opt.scene;
  req.set = opt.set;
  req.out = opt.out;
  req.resume = resume;
  req.quiet = opt.quiet;
  const run::RunResult r = run::execute(req);
  switch (r.status) {
    case run::RunResult::Status::interrupted:
      std::fprintf(stderr, "crackle run: interrupted by %s at step %llu (t = %.6g τ, %zu/%zu beams broken); "
                   "the results so far are in %s/\n", r.signal_name.c_str(), static_cast<unsigned long long>(r.steps),
                   r.t, r.broken, r.breakable, r.folder.c_str());
      break;
    case run::RunResult::Status::unstable:
      std::fprintf(stderr, "crackle run: error: %s\n  the results until then are in %s/ (not a complete run)\n",
                   r.reason.c_str(), r.folder.c_str());
      break;
    case run::RunResult::Status::complete:
      if (opt.quiet) break;
      std::printf("crackle run: %s after %llu steps (t = %.5g τ, %.1f s wall); %zu/%zu beams broken\n"
                  "  outputs in %s/ (scene.toml, events.csv, force.csv, energy.csv, summary.json%s)\n",
                  r.reason.c_str(), static_cast<unsigned long long>(r.steps), r.t, r.wall_s, r.broken, r.breakable,
                  r.folder.c_str(), r.vtu ? ", *.pvd, vtu/" : "");
      if (r.rendered_frames)
        std::printf("  %zu frames%s%s\n", *r.rendered_frames, r.png_frames ? " in frames/" : "",
                    r.movie ? ", movie.mp4" : "");
      break;
  }
  return r.exit_code();
}

}  // namespace crackle::app
