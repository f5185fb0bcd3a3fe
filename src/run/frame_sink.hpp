// Rendered frames while a run simulates: PNG files and/or a movie, at a cadence and after breaks.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>

#include "model/specimen.hpp"
#include "render/frame_renderer.hpp"
#include "render/movie_writer.hpp"
#include "scene/scene.hpp"

namespace crackle::run {

class FrameSink {
 public:
  FrameSink(const std::filesystem::path& dir, const scene::RenderDef& def, const model::Specimen& sp);
  void add(const model::Snapshot& snap);
  void close();
  [[nodiscard]] std::size_t frames() const { return count_; }
  /// Resuming: the frames written before the checkpoint are on disk as PNG files; the next is
  /// number `n`. A movie starts again from them (the killed run's ffmpeg never finished it), so
  /// it gets the same frames as the uninterrupted run's.
  void resume_at(std::size_t n);

 private:
  std::filesystem::path dir_;
  scene::RenderDef def_;
  render::FrameRenderer renderer_;
  std::unique_ptr<render::MovieWriter> movie_;
  std::size_t count_ = 0;
};

}  // namespace crackle::run
