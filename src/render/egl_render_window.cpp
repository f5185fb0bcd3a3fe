#include "render/egl_render_window.hpp"

#include <vtkObjectFactory.h>
#include <vtk_glew.h>

#include <string>

#include "render/egl_context.hpp"
#include "render/render_error.hpp"

namespace crackle::render {

vtkStandardNewMacro(EglRenderWindow);

EglRenderWindow::EglRenderWindow() {
  this->SetOwnContext(0);
  this->SetMultiSamples(0);           // deterministic pixels, no resolve pass
  this->SetFrameBlitModeToNoBlit();   // no default framebuffer to blit into
}

EglRenderWindow::~EglRenderWindow() {
  // Release VTK's GL objects while our context is still alive and current.
  if (context_ != nullptr) {
    try {
      context_->make_current();
      this->Finalize();
    } catch (...) {
    }
  }
}

void EglRenderWindow::AttachContext(EglContext* context) {
  context_ = context;
  context_->make_current();
  this->SetIsDirect(1);
  this->SetSupportsOpenGL(1);
  this->SetIsCurrent(true);
  this->SetReadyForRendering(true);
  this->InitializeFromCurrentContext();
  if (!this->Initialized || !this->GlewInitValid || init_failed_) {
    throw RenderError("VTK could not initialise OpenGL on the surfaceless EGL context (glewInit "
                      "returned " + std::to_string(glew_result_) + ", GL " +
                      context_->gl_version() + ")");
  }
}

void EglRenderWindow::MakeCurrent() {
  if (context_ != nullptr) context_->make_current();
  vtkGenericOpenGLRenderWindow::MakeCurrent();
}

bool EglRenderWindow::IsCurrent() {
  const bool current = context_ != nullptr && context_->is_current();
  this->SetIsCurrent(current);
  return current;
}

void EglRenderWindow::OpenGLInitContext() {
  if (this->Initialized || init_failed_) return;  // once: no per-frame ContextCreationTime bump
  this->ContextCreationTime.Modified();
  const GLenum result = glewInit();
  glew_result_ = result;
  // GLEW_ERROR_NO_GLX_DISPLAY: the GLX part of Debian's GLX-built GLEW has no display; the
  // core GL entry points were loaded before that check, so the context is usable.
  if ((result != GLEW_OK && result != GLEW_ERROR_NO_GLX_DISPLAY) || !GLEW_VERSION_3_2) {
    init_failed_ = true;
    vtkErrorMacro("GLEW/OpenGL 3.2 initialisation failed on the EGL context (glewInit = "
                  << result << ", GLEW_VERSION_3_2 = " << (GLEW_VERSION_3_2 ? 1 : 0) << ")");
    return;
  }
  this->GlewInitValid = true;
  this->Initialized = true;
  // As VTK 9.1 does after a successful init: cache the hardware line-width limit.
  GLfloat range[2] = {1.0F, 1.0F};
  glGetFloatv(GL_ALIASED_LINE_WIDTH_RANGE, range);
  this->MaximumHardwareLineWidth = glGetError() == GL_NO_ERROR ? range[1] : 1.0F;
}

}  // namespace crackle::render
