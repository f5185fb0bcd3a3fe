// Errors of the off-screen renderer and the movie encoder.
#pragma once

#include <stdexcept>
#include <string>

namespace crackle::render {

/// The headless GL path could not be set up or a frame could not be produced. The message
/// names the failing step (EGL call and error code, GL version, shader compile, ...).
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// ffmpeg could not be started, died, or exited non-zero. The message ends with the tail of
/// ffmpeg's log.
class MovieError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace crackle::render
