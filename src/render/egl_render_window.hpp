// vtkGenericOpenGLRenderWindow bound to an EglContext (VTK 9.1, GLX-built GLEW).
//
// VTK 9.1's OpenGLInitContext() treats every glewInit() result other than GLEW_OK as fatal.
// Debian's GLEW is the GLX build: with an EGL context current it loads the GL entry points
// but then returns GLEW_ERROR_NO_GLX_DISPLAY (glXGetCurrentDisplay() is NULL), which VTK
// prints as "GLEW could not be initialized: Unknown error" and retries (with a context
// timestamp bump that re-uploads every texture) on every Render(). This subclass accepts
// that code once, checks for GL 3.2, and never re-initialises. It also never blits to FBO 0,
// which does not exist in a surfaceless context.
#pragma once

#include <vtkGenericOpenGLRenderWindow.h>

namespace crackle::render {

class EglContext;

class EglRenderWindow : public vtkGenericOpenGLRenderWindow {
 public:
  static EglRenderWindow* New();
  vtkTypeMacro(EglRenderWindow, vtkGenericOpenGLRenderWindow)

  /// Bind to a current EGL context (not owned; must outlive the window) and initialise VTK's
  /// GL state from it. Throws RenderError when GLEW/GL 3.2 cannot be set up.
  void AttachContext(EglContext* context);

  void MakeCurrent() override;
  bool IsCurrent() override;
  void OpenGLInitContext() override;

  /// glewInit() result of the one initialisation (GLEW_OK or GLEW_ERROR_NO_GLX_DISPLAY).
  [[nodiscard]] unsigned glew_result() const { return glew_result_; }

 protected:
  EglRenderWindow();
  ~EglRenderWindow() override;

 private:
  EglContext* context_ = nullptr;
  unsigned glew_result_ = 0;
  bool init_failed_ = false;

 public:
  EglRenderWindow(const EglRenderWindow&) = delete;
  void operator=(const EglRenderWindow&) = delete;
};

}  // namespace crackle::render
