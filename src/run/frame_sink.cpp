#include "run/frame_sink.hpp"

#include <fmt/format.h>

namespace crackle::run {

FrameSink::FrameSink(const std::filesystem::path& dir, const scene::RenderDef& def, const model::Specimen& sp)
    : dir_(dir), def_(def), renderer_(render::RenderOptions::from(def), sp) {
  if (def.png) std::filesystem::create_directories(dir / "frames");
  if (def.movie) movie_ = std::make_unique<render::MovieWriter>(dir / "movie.mp4", render::MovieOptions::from(def));
}

void FrameSink::add(const model::Snapshot& snap) {
  const auto& rgb = renderer_.render_rgb(snap);
  if (def_.png) renderer_.write_png(dir_ / "frames" / fmt::format("frame_{:06d}.png", count_));
  if (movie_) movie_->add_frame(rgb);
  ++count_;
}

void FrameSink::close() {
  if (movie_) movie_->close();
}

void FrameSink::resume_at(std::size_t n) {
  count_ = n;
  if (movie_)
    for (std::size_t k = 0; k < n; ++k)
      movie_->add_frame(render::read_png_rgb(dir_ / "frames" / fmt::format("frame_{:06d}.png", k),
                                             static_cast<int>(def_.width), static_cast<int>(def_.height)));
}

}  // namespace crackle::run
