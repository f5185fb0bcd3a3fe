// Off-screen frames of a bending simulation: polygons, beams coloured by strain, broken
// weak-line beams, the crack tip and the process zone, the plates, a colour bar, a scale bar,
// the time stamp, and two VTK chart insets (F(t) and the damage along the weak line).
// Rendering is headless (Mesa EGL surfaceless + VTK; docs/rendering.md): no X server, no
// DISPLAY. One GL context and one VTK window per FrameRenderer, made once and reused.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "model/snapshot.hpp"
#include "model/specimen.hpp"
#include "scene/scene.hpp"

namespace crackle::render {

enum class View {
  bar,   ///< the whole bar
  tip,   ///< a close-up that follows the crack tip
  both,  ///< the bar and the close-up side by side, charts below
};

/// "bar" | "tip" | "both"; throws std::invalid_argument otherwise.
View parse_view(std::string_view name);
std::string_view view_name(View v);

struct RenderOptions {
  int width = 1280;               ///< frame width [px]
  int height = 720;               ///< frame height [px]
  View view = View::both;
  double strain_range = 0.0;      ///< colour range ±ε; 0 = auto: the 98th percentile of |ε| over
                                  ///< the intact beams of each frame, rounded up to 2 digits
  double tip_window = 20.0;       ///< side of the close-up view [l_p]
  bool draw_cracks = true;        ///< crack segments along broken beams' shared edges

  // style
  double beam_width = 0.3;        ///< drawn beam width as a fraction of the beam's w
  double min_beam_px = 1.0;       ///< ... but at least this many pixels
  std::string font_file;          ///< TrueType font; "" = DejaVu Sans if installed, else VTK's Arial

  /// The render options of a scene ([render] table).
  static RenderOptions from(const scene::RenderDef& def);
};

/// Pixel position in a frame: x to the right, y down from the top row (continuous; the
/// pixel is (floor(x), floor(y))).
struct Pixel {
  double x = 0.0, y = 0.0;
};

/// Where the time of the last frame went [ms].
struct FrameTiming {
  double geometry = 0.0;  ///< building the polygon, beam, marker and chart data (CPU)
  double render = 0.0;    ///< vtkRenderWindow::Render (llvmpipe rasterisation, uploads)
  double readback = 0.0;  ///< glReadPixels and the row flip
};

class FrameRenderer {
 public:
  /// Sets up the EGL context, the VTK window and all actors for `specimen` (which must
  /// outlive the renderer). Throws RenderError when headless GL is unavailable and
  /// std::invalid_argument for bad options (size below 64 px, tip_window <= 0, ...).
  FrameRenderer(const RenderOptions& options, const model::Specimen& specimen);
  ~FrameRenderer();
  FrameRenderer(const FrameRenderer&) = delete;
  FrameRenderer& operator=(const FrameRenderer&) = delete;

  /// Render one frame; returns width*height*3 bytes of RGB, top row first. The snapshot's
  /// per-grain/per-beam arrays must match the specimen (std::invalid_argument otherwise).
  std::vector<std::uint8_t> render_rgb(const model::Snapshot& snapshot);

  /// The last rendered frame (empty before the first render).
  [[nodiscard]] const std::vector<std::uint8_t>& last_frame() const { return frame_; }

  /// Write the last rendered frame as PNG. Throws RenderError.
  void write_png(const std::filesystem::path& path) const;

  /// Where world point `p` [l_p] lands in the last frame's `view` pane ("bar" or "tip");
  /// nullopt when that pane is not shown or the point falls outside it.
  [[nodiscard]] std::optional<Pixel> project(View pane, const model::Vec2& p) const;

  [[nodiscard]] const FrameTiming& last_timing() const { return timing_; }

  /// The ε colour range used by the last frame.
  [[nodiscard]] double last_strain_range() const { return last_range_; }
  /// Where the crack-tip marker's apex was drawn in the last frame [l_p].
  [[nodiscard]] model::Vec2 last_tip_point() const { return last_tip_; }

  [[nodiscard]] const RenderOptions& options() const { return options_; }
  /// "GL_VERSION / GL_RENDERER" of the context.
  [[nodiscard]] std::string gl_info() const;

 private:
  struct Impl;
  RenderOptions options_;
  std::unique_ptr<Impl> impl_;
  std::vector<std::uint8_t> frame_;
  double last_range_ = 0.0;
  FrameTiming timing_;
  model::Vec2 last_tip_{0.0, 0.0};
};

/// The pixels of a PNG frame written by FrameRenderer::write_png, top row first (as render_rgb
/// returns them), for re-encoding a movie when a run resumes. Throws RenderError when the file
/// cannot be read or is not an RGB image of width × height.
std::vector<std::uint8_t> read_png_rgb(const std::filesystem::path& path, int width, int height);

}  // namespace crackle::render
