#include "render/egl_context.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string_view>
#include <thread>

#include "render/render_error.hpp"

namespace crackle::render {

namespace {

std::string egl_error_name(EGLint code) {
  switch (code) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CURRENT_SURFACE: return "EGL_BAD_CURRENT_SURFACE";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_SURFACE: return "EGL_BAD_SURFACE";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    case EGL_BAD_NATIVE_PIXMAP: return "EGL_BAD_NATIVE_PIXMAP";
    case EGL_BAD_NATIVE_WINDOW: return "EGL_BAD_NATIVE_WINDOW";
    case EGL_CONTEXT_LOST: return "EGL_CONTEXT_LOST";
    default: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "0x%04x", static_cast<unsigned>(code));
      return buf;
    }
  }
}

[[noreturn]] void fail(const std::string& what) {
  throw RenderError("headless EGL: " + what + " failed (" + egl_error_name(eglGetError()) +
                    "); the renderer needs Mesa's EGL with EGL_MESA_platform_surfaceless "
                    "(packages libegl1, libegl-mesa0, libgl1-mesa-dri); it does not fall back "
                    "to X");
}

bool has_extension(const char* list, std::string_view name) {
  if (list == nullptr) return false;
  std::string_view all(list);
  std::size_t pos = 0;
  while (pos < all.size()) {
    const std::size_t end = std::min(all.find(' ', pos), all.size());
    if (all.substr(pos, end - pos) == name) return true;
    pos = end + 1;
  }
  return false;
}

// One EGLDisplay per process: eglGetPlatformDisplay returns the same handle for the same
// platform/native display, and eglTerminate would tear it down for every context, so the
// display is reference-counted across EglContext instances.
std::mutex g_display_mutex;
EGLDisplay g_display = EGL_NO_DISPLAY;
int g_display_refs = 0;

EGLDisplay acquire_display() {
  std::lock_guard lock(g_display_mutex);
  if (g_display_refs > 0) {
    ++g_display_refs;
    return g_display;
  }
  // llvmpipe reads LP_NUM_THREADS when the driver loads; keep it bounded and explicit.
  if (std::getenv("LP_NUM_THREADS") == nullptr) {
    const unsigned hw = std::max(1U, std::min(8U, std::thread::hardware_concurrency()));
    setenv("LP_NUM_THREADS", std::to_string(hw).c_str(), 0);
  }
  const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!has_extension(client_ext, "EGL_EXT_platform_base") ||
      !has_extension(client_ext, "EGL_MESA_platform_surfaceless")) {
    throw RenderError(
        std::string("headless EGL: the EGL client lacks EGL_EXT_platform_base or "
                    "EGL_MESA_platform_surfaceless (client extensions: ") +
        (client_ext ? client_ext : "none") + "); install Mesa's EGL (libegl-mesa0)");
  }
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (get_platform_display == nullptr) fail("eglGetProcAddress(eglGetPlatformDisplayEXT)");
  EGLDisplay dpy = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (dpy == EGL_NO_DISPLAY) fail("eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA)");
  EGLint major = 0, minor = 0;
  if (eglInitialize(dpy, &major, &minor) != EGL_TRUE) fail("eglInitialize (surfaceless)");
  g_display = dpy;
  g_display_refs = 1;
  return dpy;
}

void release_display() {
  std::lock_guard lock(g_display_mutex);
  if (g_display_refs > 0 && --g_display_refs == 0) {
    eglTerminate(g_display);
    g_display = EGL_NO_DISPLAY;
  }
}

}  // namespace

EglContext::EglContext() {
  EGLDisplay dpy = acquire_display();
  display_ = dpy;
  try {
    const char* ext = eglQueryString(dpy, EGL_EXTENSIONS);
    if (!has_extension(ext, "EGL_KHR_surfaceless_context"))
      throw RenderError("headless EGL: display lacks EGL_KHR_surfaceless_context");
    if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) fail("eglBindAPI(EGL_OPENGL_API)");

    EGLConfig config = nullptr;  // EGL_NO_CONFIG_KHR
    if (!has_extension(ext, "EGL_KHR_no_config_context")) {
      const EGLint attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
      EGLint n = 0;
      if (eglChooseConfig(dpy, attribs, &config, 1, &n) != EGL_TRUE || n < 1)
        fail("eglChooseConfig(EGL_OPENGL_BIT)");
    }
    const EGLint ctx_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3,
                                  EGL_CONTEXT_MINOR_VERSION, 2,
                                  EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                  EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                  EGL_NONE};
    EGLContext ctx = eglCreateContext(dpy, config, EGL_NO_CONTEXT, ctx_attribs);
    if (ctx == EGL_NO_CONTEXT) fail("eglCreateContext(OpenGL 3.2 core)");
    context_ = ctx;
    make_current();

    const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    if (version == nullptr)
      throw RenderError("headless EGL: glGetString(GL_VERSION) returned NULL with the "
                        "surfaceless context current");
    gl_version_ = version;
    gl_renderer_ = renderer ? renderer : "";
  } catch (...) {
    if (context_ != nullptr) {
      eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(dpy, static_cast<EGLContext>(context_));
    }
    release_display();
    throw;
  }
}

EglContext::~EglContext() {
  auto* dpy = static_cast<EGLDisplay>(display_);
  auto* ctx = static_cast<EGLContext>(context_);
  if (eglGetCurrentContext() == ctx) eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(dpy, ctx);
  release_display();
}

void EglContext::make_current() const {
  auto* ctx = static_cast<EGLContext>(context_);
  eglBindAPI(EGL_OPENGL_API);  // per thread; eglGetCurrentContext answers for the bound API
  if (eglGetCurrentContext() == ctx) return;
  if (eglMakeCurrent(static_cast<EGLDisplay>(display_), EGL_NO_SURFACE, EGL_NO_SURFACE, ctx) != EGL_TRUE)
    fail("eglMakeCurrent(EGL_NO_SURFACE, EGL_NO_SURFACE)");
}

bool EglContext::is_current() const {
  eglBindAPI(EGL_OPENGL_API);
  return eglGetCurrentContext() == static_cast<EGLContext>(context_);
}

}  // namespace crackle::render
