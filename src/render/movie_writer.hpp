// H.264 movies from raw RGB frames, encoded by the ffmpeg program through a pipe
// (no libav* linking). ffmpeg's log goes to a file next to the movie; the movie is written
// under a temporary name and renamed only when ffmpeg exits cleanly.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "scene/scene.hpp"

namespace crackle::render {

struct MovieOptions {
  int width = 1280;                 ///< frame width [px], even
  int height = 720;                 ///< frame height [px], even
  int fps = 25;
  int crf = 20;                     ///< x264 constant rate factor, 0..51 (18 ≈ visually lossless)
  std::string preset = "medium";    ///< x264 preset
  std::string ffmpeg = "ffmpeg";    ///< program, looked up on PATH unless it contains '/'
  std::vector<std::string> extra_args;  ///< output options added before the file name
  std::filesystem::path log;        ///< ffmpeg's stderr; "" = <movie>.ffmpeg.log

  /// width, height, fps and crf of a scene's [render] table.
  static MovieOptions from(const scene::RenderDef& def);
};

class MovieWriter {
 public:
  /// Starts `ffmpeg -f rawvideo -pix_fmt rgb24 -s WxH -r fps -i - -c:v libx264 -preset P
  /// -pix_fmt yuv420p -crf N -movflags +faststart <extra> <tmp>`. Throws std::invalid_argument
  /// for odd or non-positive sizes and bad fps/crf, MovieError when ffmpeg cannot be started.
  MovieWriter(const std::filesystem::path& path, const MovieOptions& options);
  /// Abandons an unfinished movie: stops ffmpeg and removes the temporary file. Never throws.
  ~MovieWriter();
  MovieWriter(const MovieWriter&) = delete;
  MovieWriter& operator=(const MovieWriter&) = delete;

  /// Append one frame of width*height*3 bytes, top row first. Throws std::invalid_argument
  /// for a wrong size and MovieError (with ffmpeg's log tail) when ffmpeg has died.
  void add_frame(std::span<const std::uint8_t> rgb);

  /// Finish: close the pipe, wait for ffmpeg, and on success rename the temporary file to the
  /// movie's name. Throws MovieError with the log tail on a non-zero exit (the temporary file
  /// is removed). Idempotent after success.
  void close();

  [[nodiscard]] std::size_t frames() const { return frames_; }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] const std::filesystem::path& temporary_path() const { return tmp_; }
  [[nodiscard]] const std::filesystem::path& log_path() const { return log_; }
  /// The argument vector ffmpeg was started with.
  [[nodiscard]] const std::vector<std::string>& command() const { return argv_; }

 private:
  [[noreturn]] void fail(const std::string& what);
  int wait_child();

  std::filesystem::path path_, tmp_, log_;
  MovieOptions options_;
  std::vector<std::string> argv_;
  int pipe_fd_ = -1;
  int pid_ = -1;
  std::string status_ = "still running";
  std::size_t frames_ = 0;
  bool closed_ = false;
};

/// The last `max_bytes` of a text file (whole lines where possible); "" if unreadable.
std::string file_tail(const std::filesystem::path& file, std::size_t max_bytes = 2000);

}  // namespace crackle::render
