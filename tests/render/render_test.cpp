// Off-screen frames of a tiny hand-made specimen, rendered with no DISPLAY: size, the strain
// colour code at beam midpoints, broken-beam dots, the crack-tip marker and the process-zone
// bracket, orientation, determinism, PNG output.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <algorithm>
#include <unistd.h>

#include "render/frame_renderer.hpp"
#include "render/render_error.hpp"
#include "render/shaders.hpp"
#include "render/strain_colour.hpp"
#include "render/test_specimen.hpp"

namespace crackle::render {
namespace {

using model::Vec2;
using test::grid_specimen;
using test::rest_snapshot;

struct Rgb {
  int r = 0, g = 0, b = 0;
};

Rgb pixel(const std::vector<std::uint8_t>& img, int width, const Pixel& p) {
  const auto x = static_cast<std::size_t>(std::floor(p.x));
  const auto y = static_cast<std::size_t>(std::floor(p.y));
  const std::size_t i = (y * static_cast<std::size_t>(width) + x) * 3;
  return {img[i], img[i + 1], img[i + 2]};
}

std::ostream& operator<<(std::ostream& os, const Rgb& c) {
  return os << "(" << c.r << "," << c.g << "," << c.b << ")";
}

bool is_red(const Rgb& c) { return c.r > 170 && c.g < 70 && c.b < 70; }
bool is_dark(const Rgb& c) { return c.r + c.g + c.b < 150; }
bool is_yellow(const Rgb& c) { return c.r > 200 && c.g > 180 && c.b < 80; }
bool is_blue_or_green(const Rgb& c) { return std::max(c.g, c.b) > c.r + 60; }
bool is_magenta(const Rgb& c) { return c.r > 170 && c.b > 170 && c.g < 60; }

RenderOptions small_options(View view = View::bar, int w = 480, int h = 360) {
  RenderOptions o;
  o.width = w;
  o.height = h;
  o.view = view;
  o.strain_range = 0.01;
  o.beam_width = 0.3;
  o.tip_window = 6.0;
  return o;
}

class RenderTest : public ::testing::Test {
 protected:
  model::Specimen spec = grid_specimen(8, 4);
};

TEST_F(RenderTest, NoDisplayAndImageSize) {
  ASSERT_EQ(std::getenv("DISPLAY"), nullptr);
  FrameRenderer r(small_options(View::both, 320, 240), spec);
  EXPECT_FALSE(r.gl_info().empty());
  std::cout << "GL: " << r.gl_info() << "\n";
  const auto img = r.render_rgb(rest_snapshot(spec));
  EXPECT_EQ(img.size(), 320U * 240U * 3U);
  EXPECT_EQ(r.last_frame(), img);
  // something besides the white background was drawn
  std::size_t non_white = 0;
  for (std::size_t i = 0; i < img.size(); i += 3)
    non_white += (img[i] < 250 || img[i + 1] < 250 || img[i + 2] < 250) ? 1 : 0;
  EXPECT_GT(non_white, img.size() / 3 / 10);
}

TEST_F(RenderTest, StrainColourCodeAtBeamMidpoints) {
  FrameRenderer r(small_options(), spec);
  auto snap = rest_snapshot(spec);
  const double range = 0.01;
  struct Case {
    std::uint32_t i, j;
    float eps;
    bool (*check)(const Rgb&);
    const char* what;
  };
  // grains are numbered row * 8 + column; stay away from the weak line (x = 4) and plates
  const std::array<Case, 6> cases{{
      {8, 9, static_cast<float>(0.5 * range), is_red, "stretched (red)"},
      {16, 17, static_cast<float>(1.0 * range), is_dark, "strongly stretched (black)"},
      {10, 11, static_cast<float>(5.0 * range), is_dark, "beyond the range (clamped black)"},
      {9, 17, static_cast<float>(-0.5 * range), is_blue_or_green, "compressed (green)"},
      {14, 22, static_cast<float>(-1.0 * range), is_blue_or_green, "strongly compressed (blue)"},
      {13, 14, 0.0F, is_yellow, "unstressed (yellow)"},
  }};
  for (const auto& c : cases) snap.eps[test::beam_between(spec, c.i, c.j)] = c.eps;
  const auto img = r.render_rgb(snap);
  EXPECT_DOUBLE_EQ(r.last_strain_range(), range);
  for (const auto& c : cases) {
    const Vec2 mid = 0.5 * (spec.grains[c.i].centroid + spec.grains[c.j].centroid);
    const auto p = r.project(View::bar, mid);
    ASSERT_TRUE(p.has_value());
    const Rgb got = pixel(img, 480, *p);
    EXPECT_TRUE(c.check(got)) << c.what << ": pixel " << got << " at " << p->x << "," << p->y;
    // the shader and the colour bar's table agree
    const auto want = strain_colour(static_cast<double>(c.eps) / range);
    EXPECT_NEAR(got.r, 255.0 * static_cast<double>(want[0]), 4.0) << c.what;
    EXPECT_NEAR(got.g, 255.0 * static_cast<double>(want[1]), 4.0) << c.what;
    EXPECT_NEAR(got.b, 255.0 * static_cast<double>(want[2]), 4.0) << c.what;
  }
  // compressed halves: green at -0.5, blue at -1
  const Rgb green = pixel(img, 480, *r.project(View::bar, Vec2(1.5, 2.0)));
  const Rgb blue = pixel(img, 480, *r.project(View::bar, Vec2(6.5, 2.0)));
  EXPECT_GT(green.g, green.b) << green;
  EXPECT_GT(blue.b, blue.g) << blue;
}

TEST_F(RenderTest, BrokenBeamDotCrackAndTipMarker) {
  FrameRenderer r(small_options(), spec);
  auto snap = rest_snapshot(spec);
  test::break_ranks(spec, snap, {0});
  ASSERT_EQ(snap.tip_rank, 1);
  const auto img = r.render_rgb(snap);

  // red dot at (weak_line_x, y_weak) of the broken beam
  const Vec2 dot(spec.weak_line_x, spec.beams[spec.breakable[0]].y_weak);
  const Rgb d = pixel(img, 480, *r.project(View::bar, dot));
  EXPECT_TRUE(is_red(d)) << "dot " << d;
  // crack segment along the shared edge (x = 4, y in [0, 1]), outside the dot
  const Rgb c = pixel(img, 480, *r.project(View::bar, Vec2(4.0, 0.06)));
  EXPECT_TRUE(is_dark(c)) << "crack " << c;
  // no dot at the intact beam above
  const Rgb intact = pixel(img, 480, *r.project(View::bar, Vec2(4.0, 2.5)));
  EXPECT_FALSE(is_red(intact)) << intact;

  // the tip marker: apex at the first intact beam's crossing, body to its left
  const Vec2 tip(spec.weak_line_x, 1.5);
  EXPECT_NEAR(r.last_tip_point().x(), tip.x(), 1e-12);
  EXPECT_NEAR(r.last_tip_point().y(), tip.y(), 1e-12);
  const Rgb in = pixel(img, 480, *r.project(View::bar, tip + Vec2(-0.45, 0.0)));
  EXPECT_TRUE(is_magenta(in)) << "tip marker " << in;
  for (double dy : {-0.6, 0.6}) {
    const Rgb out = pixel(img, 480, *r.project(View::bar, tip + Vec2(-0.45, dy)));
    EXPECT_FALSE(is_magenta(out)) << "tip marker too tall at dy=" << dy << ": " << out;
  }
  const Rgb right = pixel(img, 480, *r.project(View::bar, tip + Vec2(0.3, 0.0)));
  EXPECT_FALSE(is_magenta(right)) << "tip marker right of the apex: " << right;
}

TEST_F(RenderTest, ProcessZoneBracket) {
  FrameRenderer r(small_options(), spec);
  auto snap = rest_snapshot(spec);
  test::break_ranks(spec, snap, {0, 2});  // tip at rank 1 (y = 1.5), process zone up to y = 2.5
  ASSERT_EQ(snap.tip_rank, 1);
  ASSERT_DOUBLE_EQ(snap.fpz_top_y, 2.5);
  const auto img = r.render_rgb(snap);
  const Rgb bracket = pixel(img, 480, *r.project(View::bar, Vec2(4.8, 2.0)));
  EXPECT_TRUE(is_magenta(bracket)) << bracket;
  const Rgb above = pixel(img, 480, *r.project(View::bar, Vec2(4.8, 3.2)));
  EXPECT_FALSE(is_magenta(above)) << above;
  // both broken beams have dots
  for (int rank : {0, 2}) {
    const Vec2 dot(spec.weak_line_x, spec.beams[spec.breakable[static_cast<std::size_t>(rank)]].y_weak);
    EXPECT_TRUE(is_red(pixel(img, 480, *r.project(View::bar, dot)))) << "rank " << rank;
  }
}

TEST_F(RenderTest, TipViewFollowsTheTip) {
  FrameRenderer r(small_options(View::both, 640, 360), spec);
  auto snap = rest_snapshot(spec);
  test::break_ranks(spec, snap, {0, 1});
  const auto img = r.render_rgb(snap);
  const Vec2 tip(spec.weak_line_x, 2.5);
  const auto p = r.project(View::tip, tip);
  ASSERT_TRUE(p.has_value());
  // the close-up is centred on the tip and the marker is drawn there too
  const Rgb in = pixel(img, 640, *r.project(View::tip, tip + Vec2(-0.3, 0.0)));
  EXPECT_TRUE(is_magenta(in)) << in;
  EXPECT_TRUE(r.project(View::bar, tip).has_value());
  EXPECT_FALSE(r.project(View::tip, tip + Vec2(10.0, 0.0)).has_value());
}

TEST_F(RenderTest, NotUpsideDown) {
  FrameRenderer r(small_options(), spec);
  const auto img = r.render_rgb(rest_snapshot(spec));
  const Vec2 top_plate = spec.plates[2].centre;
  const auto pt = r.project(View::bar, top_plate);
  const auto pb = r.project(View::bar, spec.plates[0].centre);
  ASSERT_TRUE(pt && pb);
  EXPECT_LT(pt->y, pb->y);  // the loading plate is above the supports: nearer row 0
  const Rgb c = pixel(img, 480, *pt);
  // plate fill (0.32, 0.36, 0.44)
  EXPECT_NEAR(c.r, 82, 6);
  EXPECT_NEAR(c.g, 92, 6);
  EXPECT_NEAR(c.b, 112, 6);
  // and just below the bottom of the bar, between the supports, is background
  const Rgb below = pixel(img, 480, *r.project(View::bar, Vec2(4.0, -0.5)));
  EXPECT_GT(below.r + below.g + below.b, 740) << below;
}

TEST_F(RenderTest, Deterministic) {
  FrameRenderer r(small_options(View::both, 320, 240), spec);
  auto a = rest_snapshot(spec);
  test::break_ranks(spec, a, {0});
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.02F, 0.02F);
  for (auto& e : a.eps) e = u(rng);
  for (int k = 0; k < 10; ++k) a.force.push_back({static_cast<std::uint64_t>(k), k * 1.0, k * 0.1, k * 0.3, 0.0});
  a.t = 9.0;
  const auto first = r.render_rgb(a);
  const auto second = r.render_rgb(a);
  EXPECT_EQ(first, second);
  // frames in between with other histories and axis ranges must not leak into the next one
  auto other = rest_snapshot(spec);
  (void)r.render_rgb(other);  // empty force history
  for (int k = 0; k < 30; ++k)
    other.force.push_back({static_cast<std::uint64_t>(k), k * 10.0, k * 0.1, k * 3.0 - 20.0, 0.0});
  other.t = 290.0;
  (void)r.render_rgb(other);  // negative forces, another range
  other.force.push_back({1000, 2e5, 1.0, 1e-3, 0.0});
  other.t = 2e5;
  (void)r.render_rgb(other);  // a long run
  const auto third = r.render_rgb(a);
  if (third != first) {
    int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
    for (int y = 0; y < 240; ++y)
      for (int x = 0; x < 320; ++x)
        for (int c = 0; c < 3; ++c) {
          const auto i = static_cast<std::size_t>((y * 320 + x) * 3 + c);
          if (third[i] != first[i]) {
            x0 = std::min(x0, x); y0 = std::min(y0, y); x1 = std::max(x1, x); y1 = std::max(y1, y);
          }
        }
    ADD_FAILURE() << "frames differ in x " << x0 << ".." << x1 << ", y " << y0 << ".." << y1;
  }
  // a second renderer (its own context) gives the same pixels
  FrameRenderer r2(small_options(View::both, 320, 240), spec);
  EXPECT_EQ(r2.render_rgb(a), first);
}

TEST_F(RenderTest, AutoRangeAndChecks) {
  RenderOptions o = small_options();
  o.strain_range = 0.0;
  FrameRenderer r(o, spec);
  auto snap = rest_snapshot(spec);
  for (std::size_t b = 0; b < snap.eps.size(); ++b) snap.eps[b] = 0.001F * static_cast<float>(b % 10);
  (void)r.render_rgb(snap);
  EXPECT_NEAR(r.last_strain_range(), 0.009, 1e-6);
  auto bad = snap;
  bad.eps.pop_back();
  EXPECT_THROW((void)r.render_rgb(bad), std::invalid_argument);
  RenderOptions tiny = small_options();
  tiny.width = 10;
  EXPECT_THROW(FrameRenderer(tiny, spec), std::invalid_argument);
  EXPECT_EQ(parse_view("tip"), View::tip);
  EXPECT_THROW(parse_view("side"), std::invalid_argument);
}

TEST_F(RenderTest, FromSceneDef) {
  scene::RenderDef def;
  def.width = 640;
  def.height = 480;
  def.view = "tip";
  def.strain_range = 0.02;
  def.tip_window = 12.0;
  def.draw_cracks = false;
  const auto o = RenderOptions::from(def);
  EXPECT_EQ(o.width, 640);
  EXPECT_EQ(o.height, 480);
  EXPECT_EQ(o.view, View::tip);
  EXPECT_DOUBLE_EQ(o.strain_range, 0.02);
  EXPECT_DOUBLE_EQ(o.tip_window, 12.0);
  EXPECT_FALSE(o.draw_cracks);
}

TEST_F(RenderTest, ChartsAndColourBarDrawn) {
  FrameRenderer r(small_options(View::bar, 640, 480), spec);
  auto snap = rest_snapshot(spec);
  test::break_ranks(spec, snap, {0, 1});
  for (int k = 0; k <= 50; ++k)
    snap.force.push_back({static_cast<std::uint64_t>(k), k * 1.0, k * 0.01, std::sin(k * 0.1), 0.0});
  snap.t = 50.0;
  const auto img = r.render_rgb(snap);
  // the bottom strip (charts + colour bar) holds dark axis/text pixels, the red current point
  // of F(t) and the colour bar's yellow
  std::size_t dark = 0, red = 0, yellow = 0;
  for (int y = 480 - 150; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const Rgb c = pixel(img, 640, Pixel{x + 0.5, y + 0.5});
      dark += is_dark(c) ? 1 : 0;
      red += is_red(c) ? 1 : 0;
      yellow += is_yellow(c) ? 1 : 0;
    }
  EXPECT_GT(dark, 500U);
  EXPECT_GT(red, 10U);
  EXPECT_GT(yellow, 20U);
}

TEST_F(RenderTest, WritesPng) {
  FrameRenderer r(small_options(View::both, 320, 240), spec);
  EXPECT_THROW(r.write_png("/tmp/never.png"), RenderError);
  (void)r.render_rgb(rest_snapshot(spec));
  const auto path = std::filesystem::temp_directory_path() /
                    ("crackle_render_test_" + std::to_string(::getpid()) + ".png");
  r.write_png(path);
  std::ifstream in(path, std::ios::binary);
  std::array<unsigned char, 24> head{};
  in.read(reinterpret_cast<char*>(head.data()), head.size());
  ASSERT_TRUE(in.good());
  EXPECT_EQ(head[1], 'P');
  EXPECT_EQ(head[2], 'N');
  EXPECT_EQ(head[3], 'G');
  const auto be32 = [&](std::size_t o) {
    return (head[o] << 24) | (head[o + 1] << 16) | (head[o + 2] << 8) | head[o + 3];
  };
  EXPECT_EQ(be32(16), 320);
  EXPECT_EQ(be32(20), 240);
  if (const char* keep = std::getenv("CRACKLE_KEEP_PNG"); keep != nullptr)
    std::filesystem::copy_file(path, keep, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::remove(path);
}

// Without a usable Mesa EGL the renderer throws a RenderError that says what is missing,
// and never falls back to X. Run in a child process with glvnd pointed at no vendor.
TEST(EglFailure, ThrowsClearError) {
  if (std::getenv("CRACKLE_EGL_FAILURE_CHILD") != nullptr) {
    const auto spec = grid_specimen(4, 2);
    try {
      FrameRenderer r(small_options(), spec);
      ADD_FAILURE() << "rendering set up without an EGL vendor";
    } catch (const RenderError& e) {
      std::cout << "CHILD-ERROR: " << e.what() << "\n";
    }
    return;
  }
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  const std::string cmd = "env -u DISPLAY __EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent/crackle.json "
                          "CRACKLE_EGL_FAILURE_CHILD=1 '" + self +
                          "' --gtest_filter=EglFailure.ThrowsClearError 2>&1";
  std::string out;
  if (FILE* p = ::popen(cmd.c_str(), "r"); p != nullptr) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
    EXPECT_EQ(::pclose(p), 0) << out;
  }
  EXPECT_NE(out.find("CHILD-ERROR: headless EGL"), std::string::npos) << out;
  EXPECT_NE(out.find("EGL_MESA_platform_surfaceless"), std::string::npos) << out;
}

TEST(Shaders, EmbeddedAndUsedStops) {
  const auto names = shader_names();
  for (const char* n : {"strain_colour.glsl", "beam_vs_dec.glsl", "beam_vs_impl.glsl",
                        "beam_fs_dec.glsl", "beam_fs_impl.glsl"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  EXPECT_NE(shader_source("strain_colour.glsl").find("crackleStrainColour"), std::string::npos);
  EXPECT_THROW((void)shader_source("nope.glsl"), RenderError);
  // CRACKLE_SHADER_DIR overrides the embedded copies (same text here: the source tree's)
  const std::string embedded = shader_source("beam_fs_impl.glsl");
  setenv("CRACKLE_SHADER_DIR", CRACKLE_SOURCE_DIR "/shaders", 1);
  EXPECT_EQ(shader_source("beam_fs_impl.glsl"), embedded);
  setenv("CRACKLE_SHADER_DIR", "/nonexistent", 1);
  EXPECT_THROW((void)shader_source("beam_fs_impl.glsl"), RenderError);
  unsetenv("CRACKLE_SHADER_DIR");
  EXPECT_LE(strain_colour_stops().size(), 8U);
}

TEST(StrainColour, Code) {
  const auto y = strain_colour(0.0);
  EXPECT_GT(y[0], 0.9F);
  EXPECT_GT(y[1], 0.8F);
  EXPECT_LT(y[2], 0.2F);
  const auto black = strain_colour(1.0);
  EXPECT_LT(black[0] + black[1] + black[2], 0.05F);
  EXPECT_EQ(strain_colour(7.0), black);
  const auto red = strain_colour(0.5);
  EXPECT_GT(red[0], 0.8F);
  EXPECT_LT(red[1], 0.1F);
  const auto green = strain_colour(-0.5);
  EXPECT_GT(green[1], green[0]);
  EXPECT_GT(green[1], green[2]);
  const auto blue = strain_colour(-1.0);
  EXPECT_GT(blue[2], blue[0]);
  EXPECT_GT(blue[2], blue[1]);
  const std::vector<float> eps{0.0F, -4.0F, 1.0F, 2.0F, 3.0F};
  const std::vector<std::uint8_t> broken{0, 1, 0, 0, 0};
  EXPECT_DOUBLE_EQ(strain_range(eps, broken, 0.5), 0.5);
  EXPECT_DOUBLE_EQ(strain_range(eps, broken, 0.0), 3.0);  // -4 is broken and ignored
  EXPECT_DOUBLE_EQ(strain_range(eps, broken, 0.0, 0.5), 1.0);
}

// Frame time at the default scene size on a bar of 200 × 93 square grains (≈ 18600 grains,
// ≈ 37000 beams). Runs only with CRACKLE_RENDER_TIMING=1.
TEST(RenderTiming, FullSize1280x720) {
  if (std::getenv("CRACKLE_RENDER_TIMING") == nullptr) GTEST_SKIP() << "set CRACKLE_RENDER_TIMING=1";
  const auto spec = grid_specimen(200, 93, 5.0);
  // a bending-like state: tension at the bottom middle, compression under the top plate,
  // a sagging bar, and a crack with a process zone
  auto snap = rest_snapshot(spec);
  const double L = spec.length, h = spec.height;
  for (std::size_t g = 0; g < spec.grains.size(); ++g) {
    const Vec2 c = spec.grains[g].centroid;
    snap.position[g] = c + Vec2(0.0, -1.5 * std::sin(M_PI * c.x() / L));
  }
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.0015);
  for (std::size_t b = 0; b < spec.beams.size(); ++b) {
    const auto& beam = spec.beams[b];
    const Vec2 m = 0.5 * (spec.grains[beam.i].centroid + spec.grains[beam.j].centroid);
    const double bend = -0.02 * (m.y() - 0.5 * h) / (0.5 * h) * std::sin(M_PI * m.x() / L);
    const bool horizontal = std::fabs(std::cos(beam.angle0)) > 0.5;
    snap.eps[b] = static_cast<float>((horizontal ? bend : -0.3 * bend) + noise(rng));
  }
  test::break_ranks(spec, snap, {0, 1, 2, 3, 4, 5, 6, 7, 9, 10, 12, 15, 19});
  for (int k = 0; k < 20000; ++k)
    snap.force.push_back({static_cast<std::uint64_t>(k), k * 0.05, k * 1e-5, std::sin(k * 1e-3), 0.0});
  for (View v : {View::bar, View::tip, View::both}) {
    RenderOptions o;
    o.view = v;
    const auto t0 = std::chrono::steady_clock::now();
    FrameRenderer r(o, spec);
    const auto t1 = std::chrono::steady_clock::now();
    (void)r.render_rgb(snap);  // first frame compiles shaders
    const auto t2 = std::chrono::steady_clock::now();
    const int n = 10;
    FrameTiming sum;
    const std::clock_t c0 = std::clock();
    for (int k = 0; k < n; ++k) {
      snap.t = 1000.0 + k;
      (void)r.render_rgb(snap);
      sum.geometry += r.last_timing().geometry / n;
      sum.render += r.last_timing().render / n;
      sum.readback += r.last_timing().readback / n;
    }
    const auto t3 = std::chrono::steady_clock::now();
    const auto ms = [](auto d) { return std::chrono::duration<double, std::milli>(d).count(); };
    std::cout << "view " << view_name(v) << ": setup " << ms(t1 - t0) << " ms, first frame "
              << ms(t2 - t1) << " ms, then " << ms(t3 - t2) / n << " ms/frame (geometry "
              << sum.geometry << ", render " << sum.render << ", readback " << sum.readback << "), CPU "
              << 1000.0 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC / n << " ms/frame\n";
    if (std::getenv("CRACKLE_KEEP_PNG") != nullptr)
      r.write_png(std::string(std::getenv("CRACKLE_KEEP_PNG")) + "." + std::string(view_name(v)) + ".png");
  }
}

}  // namespace
}  // namespace crackle::render

#include "model/build.hpp"

namespace crackle::render {
namespace {

// Frames of a real (Voronoi) specimen from the scene defaults: a look at the polygons and
// the frame time at the default size.
// Runs only with CRACKLE_RENDER_TIMING=1; CRACKLE_KEEP_PNG=<prefix> keeps the frame.
TEST(RenderVoronoi, DemoFrame) {
  if (std::getenv("CRACKLE_RENDER_TIMING") == nullptr) GTEST_SKIP() << "set CRACKLE_RENDER_TIMING=1";
  scene::SceneDef def;  // the default bar, 200 x 93 l_p
  const auto spec = model::build_specimen(def);
  auto snap = rest_snapshot(spec);
  for (std::size_t b = 0; b < spec.beams.size(); ++b) {
    const auto& beam = spec.beams[b];
    const Vec2 m = 0.5 * (spec.grains[beam.i].centroid + spec.grains[beam.j].centroid);
    const double bend = -0.02 * (m.y() - 0.5 * spec.height) / (0.5 * spec.height) *
                        std::sin(M_PI * m.x() / spec.length);
    snap.eps[b] = static_cast<float>(bend * std::fabs(std::cos(beam.angle0)));
  }
  test::break_ranks(spec, snap, {0, 1, 2, 3, 4, 6, 9});
  for (int k = 0; k < 2000; ++k)
    snap.force.push_back({static_cast<std::uint64_t>(k), k * 1.0, k * 3e-4, 5.0 * std::sin(k * 1e-3), 0.0});
  snap.t = 2000.0;
  FrameRenderer r(RenderOptions{}, spec);
  (void)r.render_rgb(snap);
  FrameTiming sum;
  const int n = 10;
  const std::clock_t c0 = std::clock();
  for (int k = 0; k < n; ++k) {
    (void)r.render_rgb(snap);
    sum.geometry += r.last_timing().geometry / n;
    sum.render += r.last_timing().render / n;
    sum.readback += r.last_timing().readback / n;
  }
  const double cpu = 1000.0 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC / n;
  std::cout << "1280x720 both: " << sum.geometry + sum.render + sum.readback << " ms/frame wall (geometry "
            << sum.geometry << ", render " << sum.render << ", readback " << sum.readback << "), "
            << cpu << " ms/frame CPU (all threads)\n";
  std::cout << spec.grains.size() << " grains, " << spec.beams.size() << " beams, "
            << spec.breakable.size() << " on the weak line\n";
  if (std::getenv("CRACKLE_KEEP_PNG") != nullptr)
    r.write_png(std::string(std::getenv("CRACKLE_KEEP_PNG")) + ".voronoi.png");
}

}  // namespace
}  // namespace crackle::render
