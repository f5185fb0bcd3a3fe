// crackle bench-render: frames per second of the off-screen renderer (Mesa EGL surfaceless,
// llvmpipe) on a Voronoi bar of about --polygons polygons, per view, with and without the H.264
// encode, and where the frame time goes (geometry on the CPU, rasterisation, read-back).
// The numbers and how to read them are in docs/performance.md (issue 4's target: ≥ 10 frames/s
// at 1280×720 for a 10⁴-polygon bar).
//
// The bar is the default scene's (or --scene's), resized to the requested number of polygons at
// the paper's aspect ratio; the snapshot is the World's after --steps steps of loading, with the
// plate pushed in by --deflection l_p and the weak line broken up to --broken of its beams, so
// that strains, broken beams, the crack tip and both insets are all drawn.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "model/build.hpp"
#include "physics/world.hpp"
#include "render/frame_renderer.hpp"
#include "render/movie_writer.hpp"
#include "scene/scene.hpp"

namespace crackle::app {
namespace {

namespace fs = std::filesystem;

struct BenchRenderOptions {
  std::int64_t polygons = 10000;
  std::vector<std::string> views{"bar", "tip", "both"};
  std::int64_t frames = 20;      ///< timed frames per view
  std::int64_t width = 1280, height = 720;
  std::int64_t steps = 200;      ///< World steps before the snapshot
  double broken = 0.3;           ///< fraction of the weak-line beams broken in the snapshot
  bool encode = true;            ///< also time frames piped to ffmpeg (libx264)
  std::string scene;
  std::vector<std::string> set;
};

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

int cmd_bench_render(const BenchRenderOptions& opt) {
  if (opt.width % 2 != 0 || opt.height % 2 != 0)
    throw scene::SceneError("bench-render: --width and --height must be even (H.264 with yuv420p)");
  scene::SceneDef def = opt.scene.empty() ? scene::parse_scene("", "bench-render", opt.set)
                                          : scene::load_scene(opt.scene, opt.set);
  // Resize at the scene's aspect ratio to about `polygons` cells of the scene's cell size.
  const double aspect = def.specimen.length / def.specimen.height;
  const double cells = static_cast<double>(opt.polygons);
  const double a = def.specimen.cell_size;
  def.specimen.height = std::max(4.0 * a, std::round(std::sqrt(cells / aspect)) * a);
  def.specimen.length = std::max(4.0 * a, std::round(cells / (def.specimen.height / a)) * a);
  def.run.stop_when_broken = false;
  def.run.max_steps = opt.steps + 1;
  const model::Specimen sp = model::build_specimen(def);
  physics::World w(sp, def);
  for (std::int64_t k = 0; k < opt.steps && !w.finished(); ++k) w.step();
  std::vector<model::ForceSample> history;
  for (int k = 0; k < 2000; ++k)  // an F(t) inset of 2000 points
    history.push_back({static_cast<std::uint64_t>(k), 0.5 * k, 1e-3 * k, std::sin(1e-3 * k), 0.0});
  model::Snapshot snap = w.snapshot(history);
  // Break the lowest weak-line beams so that cracks, the tip marker and the damage inset are drawn.
  const std::vector<std::uint32_t>& weak = sp.breakable;  // bottom to top
  const auto nbreak = static_cast<std::size_t>(std::round(opt.broken * static_cast<double>(weak.size())));
  for (std::size_t k = 0; k < nbreak; ++k) {
    snap.broken[weak[k]] = 1;
    snap.break_step[weak[k]] = static_cast<std::int64_t>(k);
    snap.eps[weak[k]] = snap.theta1[weak[k]] = snap.theta2[weak[k]] = 0.0F;
  }
  snap.tip_rank = nbreak < weak.size() ? static_cast<int>(nbreak) : -1;
  snap.tip_y = nbreak < weak.size() ? sp.beams[weak[nbreak]].y_weak : sp.height;
  snap.fpz_top_y = nbreak > 0 ? sp.beams[weak[nbreak - 1]].y_weak : snap.tip_y;

  std::printf("bar %g × %g l_p: %zu polygons, %zu beams (%zu on the weak line, %zu drawn broken); %lld×%lld px\n",
              def.specimen.length, def.specimen.height, sp.grains.size(), sp.beams.size(), weak.size(), nbreak,
              static_cast<long long>(opt.width), static_cast<long long>(opt.height));
  std::printf("%5s %9s %11s %9s %9s %9s %9s %9s %10s %10s\n", "view", "setup/ms", "1st fr/ms", "ms/frame",
              "geom/ms", "rast/ms", "read/ms", "fps", "cpu ms/fr", "+x264 fps");
  for (const auto& vname : opt.views) {
    render::RenderOptions ro = render::RenderOptions::from(def.render);
    ro.width = static_cast<int>(opt.width);
    ro.height = static_cast<int>(opt.height);
    ro.view = render::parse_view(vname);
    const auto t0 = std::chrono::steady_clock::now();
    render::FrameRenderer r(ro, sp);
    const auto t1 = std::chrono::steady_clock::now();
    (void)r.render_rgb(snap);  // the first frame compiles the shaders
    const auto t2 = std::chrono::steady_clock::now();
    render::FrameTiming sum;
    const double c0 = cpu_seconds();
    for (std::int64_t k = 0; k < opt.frames; ++k) {
      snap.t += 1.0;
      (void)r.render_rgb(snap);
      sum.geometry += r.last_timing().geometry;
      sum.render += r.last_timing().render;
      sum.readback += r.last_timing().readback;
    }
    const auto t3 = std::chrono::steady_clock::now();
    const double cpu = cpu_seconds() - c0;
    double enc_fps = std::nan("");
    if (opt.encode) {
      const fs::path tmp = fs::temp_directory_path() / fmt::format("crackle_bench_render_{}.mp4", vname);
      render::MovieOptions mo = render::MovieOptions::from(def.render);
      mo.width = ro.width;
      mo.height = ro.height;
      const auto e0 = std::chrono::steady_clock::now();
      {
        render::MovieWriter mw(tmp, mo);
        for (std::int64_t k = 0; k < opt.frames; ++k) {
          snap.t += 1.0;
          mw.add_frame(r.render_rgb(snap));
        }
        mw.close();
      }
      const double es = std::chrono::duration<double>(std::chrono::steady_clock::now() - e0).count();
      enc_fps = static_cast<double>(opt.frames) / es;
      std::error_code ec;
      fs::remove(tmp, ec);
      fs::remove(fs::path(tmp.string() + ".ffmpeg.log"), ec);
    }
    const auto ms = [](auto d) { return std::chrono::duration<double, std::milli>(d).count(); };
    const double n = static_cast<double>(opt.frames);
    const double per = ms(t3 - t2) / n;
    std::printf("%5s %9.1f %11.1f %9.1f %9.1f %9.1f %9.1f %9.2f %10.1f %10.2f\n", vname.c_str(), ms(t1 - t0),
                ms(t2 - t1), per, sum.geometry / n, sum.render / n, sum.readback / n, 1000.0 / per,
                1000.0 * cpu / n, enc_fps);
    std::fflush(stdout);
    if (&vname == &opt.views.front()) std::printf("      (GL: %s)\n", r.gl_info().c_str());
  }
  return 0;
}

const RegisterCommand reg_bench_render{
    {"bench-render", "measure the off-screen renderer's frames per second per view, with and without encoding", 61,
     [](CLI::App& sub) {
      auto opt = std::make_shared<BenchRenderOptions>();
      sub.add_option("--polygons", opt->polygons, "about this many polygons in the bar")->capture_default_str()->check(CLI::Range(16, 10000000));
      sub.add_option("--views", opt->views, "views to time: bar, tip, both")->capture_default_str()->check(CLI::IsMember({"bar", "tip", "both"}));
      sub.add_option("--frames", opt->frames, "timed frames per view")->capture_default_str()->check(CLI::Range(1, 100000));
      sub.add_option("--width", opt->width, "frame width [px] (even)")->capture_default_str()->check(CLI::Range(64, 8192));
      sub.add_option("--height", opt->height, "frame height [px] (even)")->capture_default_str()->check(CLI::Range(64, 8192));
      sub.add_option("--steps", opt->steps, "World steps before the snapshot")->capture_default_str()->check(CLI::Range(0, 100000000));
      sub.add_option("--broken", opt->broken, "fraction of the weak line drawn broken")->capture_default_str()->check(CLI::Range(0.0, 1.0));
      sub.add_flag("!--no-encode", opt->encode, "do not time the H.264 encode");
      sub.add_option("--scene", opt->scene, "base scene (default: built-in defaults)");
      sub.add_option("--set", opt->set, "override scene keys: --set section.key=value ...")->take_all();
      return std::function<int()>([opt] { return cmd_bench_render(*opt); });
     }}};

}  // namespace
}  // namespace crackle::app
