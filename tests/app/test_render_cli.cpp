// crackle render DIR: snapshots read back from a run's VTU series (io::read_snapshot) equal
// the ones written, and the command re-renders a run's frames and movie like the frames
// rendered while the run simulated.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPointData.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "run_crackle.hpp"
#include "io/vtk_read.hpp"
#include "io/vtk_series.hpp"
#include "model/build.hpp"
#include "model/snapshot.hpp"
#include "scene/scene.hpp"

namespace fs = std::filesystem;
namespace model = crackle::model;
namespace io = crackle::io;
namespace scene = crackle::scene;
using model::Vec2;

namespace {

/// A fresh folder per test, removed afterwards (kept with CRACKLE_KEEP_TMP=1).
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("crackle_render_cli_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    if (std::getenv("CRACKLE_KEEP_TMP") != nullptr) return;
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

using Result = ::crackle::test::CommandResult;
Result shell(const std::string& cmd) { return ::crackle::test::run_shell(cmd); }
Result crackle(const std::string& args) { return ::crackle::test::run_crackle(args); }

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

/// The brief's small run of scenes/demo.toml: 12 × 6 bar, 600 steps, a VTU frame every 200
/// steps (steps 0, 200, 400, 600: 4 frames).
Result small_run(const fs::path& out, const std::string& extra) {
  return crackle("run '" + std::string(CRACKLE_SOURCE_DIR) + "/scenes/demo.toml' -o " + quoted(out) +
                 " -q --set specimen.length=12 specimen.height=6 plates.side=2 plates.support_inset=1"
                 " run.max_steps=600 output.vtu_every=200 " + extra);
}

std::size_t count_files(const fs::path& dir, const std::string& ext) {
  if (!fs::is_directory(dir)) return 0;
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ext) ++n;
  return n;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// ffprobe's frame count (decoding every frame), codec and size of a movie's video stream.
std::string probe(const fs::path& movie) {
  return shell("ffprobe -v error -select_streams v:0 -count_frames -show_entries "
               "stream=codec_name,pix_fmt,width,height,nb_read_frames -of default=noprint_wrappers=1 " +
               quoted(movie)).output;
}

struct Image {
  int width = 0, height = 0, components = 0;
  std::vector<unsigned char> data;
};

Image read_png(const fs::path& file) {
  vtkNew<vtkPNGReader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  Image img;
  vtkImageData* im = reader->GetOutput();
  int dims[3];
  im->GetDimensions(dims);
  img.width = dims[0];
  img.height = dims[1];
  auto* scalars = vtkUnsignedCharArray::SafeDownCast(im->GetPointData()->GetScalars());
  if (scalars == nullptr) return img;
  img.components = scalars->GetNumberOfComponents();
  const auto n = static_cast<std::size_t>(scalars->GetNumberOfValues());
  img.data.assign(scalars->GetPointer(0), scalars->GetPointer(0) + n);
  return img;
}

// ------------------------------------------------------------------ round trip

scene::SceneDef small_scene(double length = 12.0) {
  return scene::parse_scene("[specimen]\nlength = " + std::to_string(length) +
                                "\nheight = 6.0\nseed = 3\n[plates]\nside = 2.0\nsupport_inset = 1.0\n",
                            "small.toml");
}

/// A snapshot of `sp` with everything moved: grains shifted and turned by up to ±12 rad
/// (several turns, to test the branch of the angle), random Float32 fields, some beams
/// broken (when `broken` > 0), plates moved.
model::Snapshot moved_snapshot(const model::Specimen& sp, std::uint32_t seed, double broken_fraction) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<float> uf(-1.0F, 1.0F), pf(0.0F, 1.0F);
  model::Snapshot s;
  s.specimen = &sp;
  s.step = 1234 + seed;
  s.t = 5.678912345678912 + seed;
  s.deflection = 0.012345678912345678 * (1 + seed);
  for (std::size_t g = 0; g < sp.grains.size(); ++g) {
    s.position.push_back(sp.grains[g].centroid + Vec2(0.3 * u(rng), 0.3 * u(rng)));
    s.angle.push_back(12.0 * u(rng));
    s.velocity.emplace_back(1e-3 * u(rng), 1e-3 * u(rng));
    s.omega.push_back(1e-2 * u(rng));
    s.damage.push_back(pf(rng));
  }
  for (std::size_t b = 0; b < sp.beams.size(); ++b) {
    const bool br = pf(rng) < static_cast<float>(broken_fraction);
    s.eps.push_back(br ? 0.0F : 0.05F * uf(rng));
    s.theta1.push_back(br ? 0.0F : 0.1F * uf(rng));
    s.theta2.push_back(br ? 0.0F : 0.1F * uf(rng));
    s.failure.push_back(br ? 0.0F : pf(rng));
    s.broken.push_back(br ? 1 : 0);
    s.break_step.push_back(br ? static_cast<std::int64_t>(b * 7 + 3) : -1);
  }
  for (const auto& p : sp.plates) s.plate_centre.push_back(p.centre + Vec2(0.01 * u(rng), -0.37 * std::fabs(u(rng))));
  s.tip_rank = sp.breakable.empty() ? -1 : 1;
  s.tip_y = 1.2345678901234567;
  s.fpz_top_y = 2.3456789012345678;
  return s;
}

void expect_same(const model::Snapshot& a, const model::Snapshot& w, double& max_angle_err, double& max_vertex_err) {
  const model::Specimen& sp = *w.specimen;
  EXPECT_EQ(a.specimen, w.specimen);
  EXPECT_EQ(a.step, w.step);
  EXPECT_EQ(a.t, w.t);
  EXPECT_EQ(a.deflection, w.deflection);
  ASSERT_EQ(a.position.size(), w.position.size());
  ASSERT_EQ(a.angle.size(), w.angle.size());
  for (std::size_t g = 0; g < w.position.size(); ++g) {
    // positions come from the beams file's Float64 points: bit for bit
    EXPECT_EQ(a.position[g].x(), w.position[g].x()) << g;
    EXPECT_EQ(a.position[g].y(), w.position[g].y()) << g;
    // the angle from the rigid fit: Float64 round-off
    max_angle_err = std::max(max_angle_err, std::fabs(a.angle[g] - w.angle[g]));
    const auto pa = a.polygon(g), pw = w.polygon(g);
    for (std::size_t k = 0; k < pw.size(); ++k) max_vertex_err = std::max(max_vertex_err, (pa[k] - pw[k]).norm());
    EXPECT_EQ(a.velocity[g].x(), static_cast<double>(static_cast<float>(w.velocity[g].x())));
    EXPECT_EQ(a.velocity[g].y(), static_cast<double>(static_cast<float>(w.velocity[g].y())));
    EXPECT_EQ(a.omega[g], static_cast<double>(static_cast<float>(w.omega[g])));
    EXPECT_EQ(a.damage[g], w.damage[g]);
  }
  EXPECT_EQ(a.eps, w.eps);
  EXPECT_EQ(a.theta1, w.theta1);
  EXPECT_EQ(a.theta2, w.theta2);
  EXPECT_EQ(a.failure, w.failure);
  EXPECT_EQ(a.broken, w.broken);
  EXPECT_EQ(a.break_step, w.break_step);
  ASSERT_EQ(a.plate_centre.size(), sp.plates.size());
  for (std::size_t p = 0; p < sp.plates.size(); ++p)
    EXPECT_LE((a.plate_centre[p] - w.plate_centre[p]).norm(), 1e-14 * (1.0 + w.plate_centre[p].norm())) << p;
  EXPECT_EQ(a.tip_rank, w.tip_rank);
  EXPECT_EQ(a.tip_y, w.tip_y);
  EXPECT_EQ(a.fpz_top_y, w.fpz_top_y);
  EXPECT_TRUE(a.force.empty());
}

TEST(ReadSnapshot, RoundTripIsExactToFloat64RoundOff) {
  TempDir tmp;
  const model::Specimen sp = model::build_specimen(small_scene());
  ASSERT_GT(sp.grains.size(), 20U);
  ASSERT_FALSE(sp.breakable.empty());
  const model::Snapshot s0 = moved_snapshot(sp, 0, 0.0);  // no break yet: no cracks file
  const model::Snapshot s1 = moved_snapshot(sp, 1, 0.3);
  {
    io::VtuSeries series(tmp.path(), sp);
    series.write(s0);
    series.write(s1);
  }
  ASSERT_EQ(io::count_frames(tmp.path()), 2U);
  double angle_err = 0.0, vertex_err = 0.0;
  expect_same(io::read_snapshot(tmp.path(), 0, sp), s0, angle_err, vertex_err);
  expect_same(io::read_snapshot(tmp.path(), 1, sp), s1, angle_err, vertex_err);
  // |φ| ≤ 12 rad: a few ulp of 12 is ~1e-14
  EXPECT_LE(angle_err, 2e-14);
  EXPECT_LE(vertex_err, 2e-14);
  RecordProperty("max_angle_error_rad", std::to_string(angle_err));
  std::printf("round trip: max |Δφ| = %.3g rad, max vertex error = %.3g l_p over %zu grains\n", angle_err,
              vertex_err, sp.grains.size());

  // The .pvd serves when the .vtu.series is gone.
  fs::remove(tmp.path() / "grains.vtu.series");
  EXPECT_EQ(io::count_frames(tmp.path()), 2U);
  EXPECT_EQ(io::read_snapshot(tmp.path(), 1, sp).step, s1.step);
  const auto index = io::read_series_index(tmp.path(), "grains");
  ASSERT_EQ(index.size(), 2U);
  EXPECT_EQ(index[1].time, s1.t);
  EXPECT_EQ(index[1].file, "vtu/grains_000001.vtu");
}

/// The message of the std::runtime_error `f` throws ("" if none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(ReadSnapshot, RefusesMismatchesNamingTheFile) {
  TempDir tmp;
  const model::Specimen sp = model::build_specimen(small_scene());
  EXPECT_EQ(io::count_frames(tmp.path()), 0U);
  EXPECT_NE(error_of([&] { (void)io::read_snapshot(tmp.path(), 0, sp); }).find("no VTU time series"), std::string::npos);
  {
    io::VtuSeries series(tmp.path(), sp);
    series.write(moved_snapshot(sp, 0, 0.0));
    series.write(moved_snapshot(sp, 1, 0.2));
  }
  EXPECT_NE(error_of([&] { (void)io::read_snapshot(tmp.path(), 2, sp); }).find("frame 2"), std::string::npos);

  // another specimen: other counts
  const model::Specimen other = model::build_specimen(small_scene(14.0));
  ASSERT_NE(other.grains.size(), sp.grains.size());
  EXPECT_NE(error_of([&] { (void)io::read_snapshot(tmp.path(), 0, other); }).find("grains_000000.vtu"), std::string::npos);

  // same counts, one grain's shape changed: not a rigid motion
  model::Specimen warped = sp;
  warped.vertices[warped.grains[5].first_vertex] += Vec2(0.05, 0.0);
  const std::string msg = error_of([&] { (void)io::read_snapshot(tmp.path(), 1, warped); });
  EXPECT_NE(msg.find("grains_000001.vtu"), std::string::npos) << msg;
  EXPECT_NE(msg.find("grain 5"), std::string::npos) << msg;

  // a beam file missing
  fs::remove(tmp.path() / "vtu" / "beams_000001.vtu");
  const std::string missing = error_of([&] { (void)io::read_snapshot(tmp.path(), 1, sp); });
  EXPECT_NE(missing.find("beams_000001.vtu"), std::string::npos) << missing;
  EXPECT_NE(missing.find("missing"), std::string::npos) << missing;
  EXPECT_NO_THROW((void)io::read_snapshot(tmp.path(), 0, sp));

  // files of two frames mixed up
  fs::copy_file(tmp.path() / "vtu" / "beams_000000.vtu", tmp.path() / "vtu" / "beams_000001.vtu");
  const std::string mixed = error_of([&] { (void)io::read_snapshot(tmp.path(), 1, sp); });
  EXPECT_NE(mixed.find("beams_000001.vtu"), std::string::npos) << mixed;
  EXPECT_NE(mixed.find("different frames"), std::string::npos) << mixed;
}

// ------------------------------------------------------------------ the command

TEST(RenderCli, ReRendersEveryVtuFrameAndTheMovie) {
  TempDir tmp;
  const fs::path run = tmp.path() / "run";
  const Result r = small_run(run, "render.enabled=false");
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_EQ(io::count_frames(run), 4U);
  ASSERT_FALSE(fs::exists(run / "frames"));

  const Result rr = crackle("render " + quoted(run) + " -q --set render.width=320 render.height=180");
  ASSERT_EQ(rr.code, 0) << rr.output;
  EXPECT_EQ(rr.output, "") << "-q prints nothing";
  const fs::path out = run / "rerender";
  EXPECT_EQ(count_files(out / "frames", ".png"), 4U);
  for (int k = 0; k < 4; ++k) EXPECT_TRUE(fs::exists(out / "frames" / ("frame_00000" + std::to_string(k) + ".png")));
  const std::string info = probe(out / "movie.mp4");
  EXPECT_NE(info.find("codec_name=h264"), std::string::npos) << info;
  EXPECT_NE(info.find("width=320"), std::string::npos) << info;
  EXPECT_NE(info.find("height=180"), std::string::npos) << info;
  EXPECT_NE(info.find("nb_read_frames=4"), std::string::npos) << info;
  const Image img = read_png(out / "frames" / "frame_000003.png");
  EXPECT_EQ(img.width, 320);
  EXPECT_EQ(img.height, 180);
  // the resolved render scene, with the overrides
  const std::string toml = read_text(out / "scene.toml");
  EXPECT_NE(toml.find("width = 320"), std::string::npos);
  EXPECT_FALSE(fs::exists(fs::path(out.string() + ".partial")));

  // again, into -o, with a progress line
  const fs::path out2 = tmp.path() / "again";
  const Result r2 = crackle("render " + quoted(run) + " -o " + quoted(out2) +
                            " --set render.width=320 render.height=180 render.png=false");
  ASSERT_EQ(r2.code, 0) << r2.output;
  EXPECT_NE(r2.output.find("4 frames"), std::string::npos) << r2.output;
  EXPECT_FALSE(fs::exists(out2 / "frames"));
  EXPECT_NE(probe(out2 / "movie.mp4").find("nb_read_frames=4"), std::string::npos);
}

/// Pixels that differ between the live frames of `run` and the re-rendered ones in `out`.
struct PixelDiff {
  std::size_t frames = 0, differing = 0, total = 0;
  int max_diff = 0;
};

PixelDiff compare_frames(const fs::path& live_dir, const fs::path& again_dir) {
  PixelDiff d;
  for (const auto& e : fs::directory_iterator(live_dir)) {
    if (e.path().extension() != ".png") continue;
    const Image live = read_png(e.path()), again = read_png(again_dir / e.path().filename());
    EXPECT_GT(live.width, 0);
    EXPECT_EQ(again.width, live.width) << e.path();
    EXPECT_EQ(again.height, live.height) << e.path();
    EXPECT_EQ(again.components, live.components) << e.path();
    if (again.data.size() != live.data.size() || live.components == 0) {
      ADD_FAILURE() << e.path() << ": sizes differ";
      continue;
    }
    ++d.frames;
    const auto c = static_cast<std::size_t>(live.components);
    for (std::size_t px = 0; px < live.data.size() / c; ++px) {
      int m = 0;
      for (std::size_t ch = 0; ch < c; ++ch)
        m = std::max(m, std::abs(int{live.data[px * c + ch]} - int{again.data[px * c + ch]}));
      d.differing += m > 0 ? 1 : 0;
      d.max_diff = std::max(d.max_diff, m);
      ++d.total;
    }
  }
  return d;
}

std::uint64_t broken_in(const fs::path& run) {
  const std::string j = read_text(run / "summary.json");
  const auto at = j.find("\"broken\":");
  return at == std::string::npos ? 0 : std::stoull(j.substr(at + 9));
}

TEST(RenderCli, ReRenderedFramesMatchTheLiveFrames) {
  TempDir tmp;
  struct Case {
    const char* name;
    std::string set;
    std::size_t frames;
  };
  // The brief's run (600 steps: nothing breaks yet), and a faster loading run to the end, so
  // that cracks, the tip marker, the process-zone bracket and the damage inset are compared too.
  const std::vector<Case> cases = {
      {"intact", "render.every=200", 4},
      {"broken", "plates.speed=0.03 run.max_steps=20000 output.vtu_every=1000 render.every=1000", 0},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path run = tmp.path() / c.name;
    const Result r = small_run(run, "render.enabled=true render.on_breaks=false render.movie=false "
                                    "render.width=320 render.height=180 " + c.set);
    ASSERT_EQ(r.code, 0) << r.output;
    const std::size_t live = count_files(run / "frames", ".png");
    if (c.frames > 0) {
      EXPECT_EQ(live, c.frames);
    }
    ASSERT_EQ(io::count_frames(run), live) << "one live frame per VTU frame";
    if (std::string(c.name) == "broken") {
      EXPECT_GT(broken_in(run), 0U) << read_text(run / "summary.json");
    }
    const fs::path out = tmp.path() / (std::string(c.name) + "_rr");
    const Result rr = crackle("render " + quoted(run) + " -q -o " + quoted(out) + " --set render.movie=false");
    ASSERT_EQ(rr.code, 0) << rr.output;
    ASSERT_EQ(count_files(out / "frames", ".png"), live);
    const PixelDiff d = compare_frames(run / "frames", out / "frames");
    EXPECT_EQ(d.frames, live);
    std::printf("%s: live vs re-rendered, %zu frames: %zu of %zu pixels differ, max channel difference %d\n",
                c.name, d.frames, d.differing, d.total, d.max_diff);
    RecordProperty(std::string(c.name) + "_differing_pixels", std::to_string(d.differing));
    // eps and the other Float32 arrays, positions (Float64 points) and the text fields are
    // read back exactly; the angles carry Float64 round-off (~1e-15 rad), far below a pixel.
    // In practice the frames are identical; allow a few edge pixels regardless.
    EXPECT_LE(static_cast<double>(d.differing), 1e-3 * static_cast<double>(d.total));
  }
}

TEST(RenderCli, BadInputIsOneMessageAndExitCode2) {
  TempDir tmp;
  const auto one_message = [](const Result& r, const std::string& expect) {
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(expect), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  };
  one_message(crackle("render " + quoted(tmp.path() / "nowhere")), "no such run folder");
  fs::create_directories(tmp.path() / "empty");
  one_message(crackle("render " + quoted(tmp.path() / "empty")), "no scene.toml");

  // a run without VTU output
  const fs::path novtu = tmp.path() / "novtu";
  ASSERT_EQ(crackle("run '" + std::string(CRACKLE_SOURCE_DIR) + "/scenes/demo.toml' -o " + quoted(novtu) +
                    " -q --set specimen.length=12 specimen.height=6 plates.side=2 plates.support_inset=1 "
                    "run.max_steps=20 output.vtu_frames=0 render.enabled=false")
                .code,
            0);
  one_message(crackle("render " + quoted(novtu)), "no VTU frames");
  EXPECT_FALSE(fs::exists(novtu / "rerender"));

  const fs::path run = tmp.path() / "run";
  ASSERT_EQ(small_run(run, "render.enabled=false run.max_steps=200").code, 0);
  one_message(crackle("render " + quoted(run) + " --set render.width=320 specimen.length=30"),
              "only render.* keys");
  one_message(crackle("render " + quoted(run) + " --set render.width=321"), "render.width");
  one_message(crackle("render " + quoted(run) + " --set render.png=false render.movie=false"), "nothing to write");
  one_message(crackle("render " + quoted(run) + " -o " + quoted(run)), "would replace the run folder");
  one_message(crackle("render " + quoted(run) + " -o " + quoted(tmp.path())), "would replace the run folder");
  EXPECT_TRUE(fs::exists(run / "scene.toml")) << "the run is untouched";
  EXPECT_FALSE(fs::exists(run / "rerender"));
  EXPECT_FALSE(fs::exists(run / "rerender.partial"));

  // a scene.toml that no longer matches the saved frames
  std::string toml = read_text(run / "scene.toml");
  const auto at = toml.find("seed = 7");
  ASSERT_NE(at, std::string::npos) << toml;
  toml.replace(at, 8, "seed = 8");
  std::ofstream(run / "scene.toml") << toml;
  const Result m = crackle("render " + quoted(run));
  EXPECT_EQ(m.code, 2) << m.output;
  EXPECT_NE(m.output.find("grains_000000.vtu"), std::string::npos) << m.output;
}

}  // namespace

namespace {

// crackle bench-render measures, it does not assert speed: here only that it renders the bar
// it was asked for, in every view, and reports a finite, positive rate for each (the numbers
// themselves go to docs/performance.md).
TEST(BenchRender, ReportsAFiniteFrameRatePerViewForTheRequestedBar) {
  const Result r = crackle("bench-render --polygons 400 --frames 2 --steps 5 --width 320 --height 180 --no-encode");
  ASSERT_EQ(r.code, 0) << r.output;
  std::istringstream in(r.output);
  std::string line;
  std::size_t polygons = 0;
  std::vector<std::string> views;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string first;
    ls >> first;
    if (first == "bar" && line.find("polygons") != std::string::npos) {
      const auto c = line.find(": ");
      polygons = std::stoul(line.substr(c + 2));
      continue;
    }
    if (first != "bar" && first != "tip" && first != "both") continue;
    double setup = 0, first_ms = 0, per = 0, geom = 0, rast = 0, read = 0, fps = 0;
    if (!(ls >> setup >> first_ms >> per >> geom >> rast >> read >> fps)) continue;
    views.push_back(first);
    EXPECT_TRUE(std::isfinite(fps) && fps > 0.0) << line;
    EXPECT_NEAR(1000.0 / per, fps, 0.01 * fps) << line;
  }
  EXPECT_EQ(views, (std::vector<std::string>{"bar", "tip", "both"})) << r.output;
  EXPECT_GT(polygons, 300u) << r.output;
  EXPECT_LT(polygons, 500u) << r.output;
  const Result bad = crackle("bench-render --polygons 4");
  EXPECT_EQ(bad.code, 2) << bad.output;
}

}  // namespace
