// A headless OpenGL context: Mesa EGL on the surfaceless platform (EGL_MESA_platform_surfaceless),
// desktop OpenGL 3.2 core, no window system and no X server. There is no default framebuffer;
// VTK renders into its own FBOs. See docs/rendering.md.
#pragma once

#include <string>

namespace crackle::render {

class EglContext {
 public:
  /// Creates and makes current a surfaceless GL 3.2 core context. Sets LP_NUM_THREADS
  /// (llvmpipe rasterizer threads) when it is unset. Throws RenderError naming the failed
  /// step; never falls back to X/GLX.
  EglContext();
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  /// Make this context current on the calling thread (surfaceless). Throws RenderError.
  void make_current() const;
  [[nodiscard]] bool is_current() const;

  /// GL_VERSION / GL_RENDERER strings, queried once at creation (e.g. "4.5 (Core Profile)
  /// Mesa 22.3.6", "llvmpipe (LLVM 15.0.6, 256 bits)").
  [[nodiscard]] const std::string& gl_version() const { return gl_version_; }
  [[nodiscard]] const std::string& gl_renderer() const { return gl_renderer_; }

 private:
  void* display_ = nullptr;  // EGLDisplay (shared, reference-counted per process)
  void* context_ = nullptr;  // EGLContext
  std::string gl_version_, gl_renderer_;
};

}  // namespace crackle::render
