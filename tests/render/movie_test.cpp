// MovieWriter: rendered frames piped to ffmpeg give an H.264/yuv420p mp4 that ffprobe
// accepts with the right frame count and size; failures are loud and leave no movie behind.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>

#include "render/frame_renderer.hpp"
#include "render/movie_writer.hpp"
#include "render/render_error.hpp"
#include "render/test_specimen.hpp"

namespace crackle::render {
namespace {

namespace fs = std::filesystem;

class MovieTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("crackle_movie_test_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir);
  }
  fs::path dir;
};

std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  ::pclose(p);
  return out;
}

std::map<std::string, std::string> probe(const fs::path& file) {
  const std::string out =
      run("ffprobe -v error -select_streams v:0 -count_frames -show_entries "
          "stream=codec_name,pix_fmt,width,height,nb_read_frames,r_frame_rate "
          "-of default=noprint_wrappers=1 '" + file.string() + "' 2>&1");
  std::map<std::string, std::string> kv;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line))
    if (const auto eq = line.find('='); eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 1);
  return kv;
}

std::vector<std::uint8_t> gradient(int w, int h, int k) {
  std::vector<std::uint8_t> f(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)) * 3;
      f[i] = static_cast<std::uint8_t>((x + k * 4) % 256);
      f[i + 1] = static_cast<std::uint8_t>(y % 256);
      f[i + 2] = static_cast<std::uint8_t>((k * 16) % 256);
    }
  return f;
}

TEST_F(MovieTest, RenderedFramesGiveAValidMp4) {
  const auto spec = test::grid_specimen(8, 4);
  RenderOptions ro;
  ro.width = 160;
  ro.height = 120;
  ro.view = View::both;
  ro.strain_range = 0.01;
  FrameRenderer renderer(ro, spec);
  MovieOptions mo;
  mo.width = 160;
  mo.height = 120;
  mo.fps = 10;
  mo.crf = 23;
  mo.preset = "veryfast";
  const fs::path movie = dir / "movie.mp4";
  MovieWriter w(movie, mo);
  EXPECT_TRUE(fs::exists(w.temporary_path()) || !fs::exists(movie));
  auto snap = test::rest_snapshot(spec);
  const int n = 12;
  for (int k = 0; k < n; ++k) {
    for (auto& e : snap.eps) e = 0.001F * static_cast<float>(k - 6);
    snap.t = k;
    snap.step = static_cast<std::uint64_t>(k) * 100U;
    w.add_frame(renderer.render_rgb(snap));
  }
  EXPECT_EQ(w.frames(), static_cast<std::size_t>(n));
  EXPECT_FALSE(fs::exists(movie)) << "the movie appears only when closed";
  w.close();
  ASSERT_TRUE(fs::exists(movie));
  EXPECT_FALSE(fs::exists(w.temporary_path()));
  EXPECT_TRUE(fs::exists(w.log_path()));
  const auto kv = probe(movie);
  EXPECT_EQ(kv.count("codec_name") ? kv.at("codec_name") : "", "h264");
  EXPECT_EQ(kv.count("pix_fmt") ? kv.at("pix_fmt") : "", "yuv420p");
  EXPECT_EQ(kv.count("width") ? kv.at("width") : "", "160");
  EXPECT_EQ(kv.count("height") ? kv.at("height") : "", "120");
  EXPECT_EQ(kv.count("nb_read_frames") ? kv.at("nb_read_frames") : "", std::to_string(n));
  EXPECT_EQ(kv.count("r_frame_rate") ? kv.at("r_frame_rate") : "", "10/1");
  w.close();  // idempotent
}

TEST_F(MovieTest, BadFfmpegArgumentFailsLoudly) {
  MovieOptions mo;
  mo.width = 64;
  mo.height = 48;
  mo.extra_args = {"-c:v", "no_such_encoder_xyz"};
  const fs::path movie = dir / "bad.mp4";
  std::string message;
  try {
    MovieWriter w(movie, mo);
    for (int k = 0; k < 50; ++k) w.add_frame(gradient(64, 48, k));
    w.close();
  } catch (const MovieError& e) {
    message = e.what();
    std::cout << message << "\n";
  }
  EXPECT_NE(message.find("no_such_encoder_xyz"), std::string::npos) << message;
  EXPECT_NE(message.find("exit status"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(movie));
  EXPECT_FALSE(fs::exists(dir / "bad.part.mp4"));
}

TEST_F(MovieTest, UnknownOptionFailsAtClose) {
  MovieOptions mo;
  mo.width = 64;
  mo.height = 48;
  mo.extra_args = {"-definitely_not_an_option", "1"};
  const fs::path movie = dir / "bad2.mp4";
  EXPECT_THROW(
      {
        MovieWriter w(movie, mo);
        for (int k = 0; k < 5; ++k) w.add_frame(gradient(64, 48, k));
        w.close();
      },
      MovieError);
  EXPECT_FALSE(fs::exists(movie));
}

TEST_F(MovieTest, MissingFfmpeg) {
  MovieOptions mo;
  mo.width = 64;
  mo.height = 48;
  mo.ffmpeg = "/nonexistent/bin/ffmpeg";
  EXPECT_THROW(MovieWriter(dir / "m.mp4", mo), MovieError);
  mo.ffmpeg = "crackle-no-such-ffmpeg";
  EXPECT_THROW(MovieWriter(dir / "m.mp4", mo), MovieError);
  EXPECT_FALSE(fs::exists(dir / "m.mp4"));
}

TEST_F(MovieTest, EvenSizesAndFrameSizeEnforced) {
  MovieOptions mo;
  mo.width = 65;
  mo.height = 48;
  EXPECT_THROW(MovieWriter(dir / "odd.mp4", mo), std::invalid_argument);
  mo.width = 64;
  mo.height = 47;
  EXPECT_THROW(MovieWriter(dir / "odd.mp4", mo), std::invalid_argument);
  mo.height = 48;
  MovieWriter w(dir / "ok.mp4", mo);
  EXPECT_THROW(w.add_frame(std::vector<std::uint8_t>(10)), std::invalid_argument);
}

TEST(MovieOptionsTest, FromSceneDef) {
  scene::RenderDef def;
  def.width = 640;
  def.height = 360;
  def.fps = 30;
  def.crf = 18;
  const auto o = MovieOptions::from(def);
  EXPECT_EQ(o.width, 640);
  EXPECT_EQ(o.height, 360);
  EXPECT_EQ(o.fps, 30);
  EXPECT_EQ(o.crf, 18);
}

TEST_F(MovieTest, AbandonedMovieLeavesNothing) {
  MovieOptions mo;
  mo.width = 64;
  mo.height = 48;
  const fs::path movie = dir / "abandoned.mp4";
  fs::path tmp;
  {
    MovieWriter w(movie, mo);
    tmp = w.temporary_path();
    w.add_frame(gradient(64, 48, 0));
  }
  EXPECT_FALSE(fs::exists(movie));
  EXPECT_FALSE(fs::exists(tmp));
}

}  // namespace
}  // namespace crackle::render
