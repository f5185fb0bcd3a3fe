// crackle render DIR: re-render the frames and the movie of a finished (or stopped) run from
// its saved VTU snapshots, without re-simulating. The specimen is rebuilt from DIR/scene.toml
// (build_specimen is deterministic), the snapshots are read back with io::read_snapshot, and
// the F(t) inset is fed from DIR/force.csv. Only [render] keys may be changed: everything
// else is fixed by the snapshots.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "analysis/events_io.hpp"
#include "app/commands.hpp"
#include "run/progress.hpp"
#include "io/output_dir.hpp"
#include "io/vtk_read.hpp"
#include "model/build.hpp"
#include "render/frame_renderer.hpp"
#include "render/movie_writer.hpp"
#include "scene/scene.hpp"

namespace crackle::app {
namespace {

namespace fs = std::filesystem;

struct RenderCliOptions {
  std::string dir;
  std::string out;  ///< "" = DIR/rerender
  std::vector<std::string> set;
  bool quiet = false;
};

/// Bad input: one message on stderr, exit code 2.
int bad_input(const std::string& what) {
  std::fprintf(stderr, "crackle render: error: %s\n", what.c_str());
  return 2;
}

/// The first override that is not a [render] key, or "" if all are.
std::string non_render_override(const std::vector<std::string>& set) {
  for (const auto& ov : set) {
    const std::string key = ov.substr(0, ov.find('='));
    if (!key.starts_with("render.")) return ov;
  }
  return {};
}

/// Whether `inner` is `outer` or lies below it (both absolute and normalised).
bool within(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

fs::path normalised(const fs::path& p) { return fs::weakly_canonical(fs::absolute(p)).lexically_normal(); }

int cmd_render(const RenderCliOptions& opt) {
  const fs::path dir = opt.dir;
  if (!fs::is_directory(dir)) return bad_input(fmt::format("{}: no such run folder", dir.string()));
  const fs::path scene_file = dir / "scene.toml";
  if (!fs::is_regular_file(scene_file))
    return bad_input(fmt::format("{}: no scene.toml: not a crackle run folder", dir.string()));
  if (const std::string ov = non_render_override(opt.set); !ov.empty())
    return bad_input(fmt::format("--set {}: only render.* keys can be changed when re-rendering (the run's "
                                 "other keys are fixed by its saved snapshots)", ov));

  const scene::SceneDef def = scene::load_scene(scene_file, opt.set);  // SceneError: exit 2
  if (!def.render.png && !def.render.movie)
    return bad_input("render.png and render.movie are both false: nothing to write");
  const std::size_t total = io::count_frames(dir);
  if (total == 0)
    return bad_input(fmt::format("{}: no VTU frames (no grains.vtu.series or grains.pvd); the run needs "
                                 "output.vtu_every or output.vtu_frames > 0", dir.string()));

  const fs::path out_path = opt.out.empty() ? dir / "rerender" : fs::path(opt.out);
  {
    const fs::path d = normalised(dir), o = normalised(out_path);
    fs::path o_partial = o;
    o_partial += ".partial";
    if (within(d, o) || within(d, o_partial))
      return bad_input(fmt::format("-o {}: the output folder would replace the run folder {} being read", out_path.string(), dir.string()));
  }

  const model::Specimen sp = model::build_specimen(def);
  // The first frame is read before any output exists: a folder whose files do not match its
  // scene.toml is bad input, not a failure halfway.
  model::Snapshot snap;
  try {
    snap = io::read_snapshot(dir, 0, sp);
  } catch (const std::runtime_error& e) {
    return bad_input(e.what());
  }

  std::vector<model::ForceSample> force;
  if (const fs::path f = dir / "force.csv"; fs::exists(f)) {
    force = analysis::read_force_csv(f.string());
    std::stable_sort(force.begin(), force.end(),
                     [](const model::ForceSample& a, const model::ForceSample& b) { return a.step < b.step; });
  } else if (!opt.quiet) {
    std::fprintf(stderr, "crackle render: %s has no force.csv (a stopped run?): the F(t) inset stays empty\n",
                 dir.c_str());
  }

  io::OutputDir out(out_path);
  io::write_text_atomic(out.path() / "scene.toml", scene::to_toml(def));
  render::FrameRenderer renderer(render::RenderOptions::from(def.render), sp);
  std::unique_ptr<render::MovieWriter> movie;
  if (def.render.movie)
    movie = std::make_unique<render::MovieWriter>(out.path() / "movie.mp4", render::MovieOptions::from(def.render));
  if (def.render.png) fs::create_directories(out.path() / "frames");

  if (!opt.quiet)
    std::fprintf(stderr, "crackle render: %zu frames of %s (%zu grains, %zu beams) at %lldx%lld\n", total,
                 dir.c_str(), sp.grains.size(), sp.beams.size(), static_cast<long long>(def.render.width),
                 static_cast<long long>(def.render.height));
  run::Progress progress(opt.quiet);
  for (std::size_t k = 0; k < total; ++k) {
    if (k > 0) snap = io::read_snapshot(dir, k, sp);
    // The history the live frame had: every sample up to this snapshot's step.
    const auto end = std::upper_bound(force.begin(), force.end(), snap.step,
                                      [](std::uint64_t step, const model::ForceSample& s) { return step < s.step; });
    snap.force.assign(force.begin(), end);
    const auto& rgb = renderer.render_rgb(snap);
    if (def.render.png) renderer.write_png(out.path() / "frames" / fmt::format("frame_{:06d}.png", k));
    if (movie) movie->add_frame(rgb);
    const double done = static_cast<double>(k + 1);
    progress.update(done, static_cast<double>(total),
                    fmt::format("frame {}/{} (step {}) | {:.3g} frames/s", k + 1, total, snap.step,
                                done / std::max(progress.elapsed(), 1e-9)));
  }
  progress.finish();
  if (movie) movie->close();
  out.commit();
  if (!opt.quiet)
    std::printf("crackle render: %zu frames in %.1f s (%.3g frames/s)\n  outputs in %s/ (scene.toml%s%s)\n", total,
                progress.elapsed(), static_cast<double>(total) / std::max(progress.elapsed(), 1e-9),
                out.final_path().c_str(), def.render.png ? ", frames/" : "", def.render.movie ? ", movie.mp4" : "");
  return 0;
}

const RegisterCommand reg_render{
    {"render", "re-render frames and a movie from a run's saved VTU snapshots (no simulation)", 25,
     [](CLI::App& sub) {
       auto opt = std::make_shared<RenderCliOptions>();
       sub.add_option("dir", opt->dir, "run folder (made by crackle run with VTU output)")->required();
       sub.add_option("-o,--out", opt->out, "output folder (default: DIR/rerender)");
       sub.add_option("--set", opt->set, "override render keys: --set render.key=value ...")->take_all();
       sub.add_flag("-q,--quiet", opt->quiet, "no progress output");
       return std::function<int()>([opt] { return cmd_render(*opt); });
     }}};

}  // namespace
}  // namespace crackle::app
