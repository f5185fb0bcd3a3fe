#include "render/movie_writer.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

#include "render/render_error.hpp"

extern char** environ;

namespace crackle::render {

namespace {

std::string exit_description(int status) {
  if (WIFEXITED(status)) return fmt::format("exit status {}", WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return fmt::format("killed by signal {}", WTERMSIG(status));
  return fmt::format("wait status {}", status);
}

/// write() all of `data` to a pipe without dying of SIGPIPE when the reader has gone:
/// SIGPIPE is blocked on this thread for the call and a pending one is consumed.
bool write_all(int fd, const std::uint8_t* data, std::size_t n) {
  sigset_t pipe_set, old;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  sigset_t pending_before;
  sigpending(&pending_before);
  const bool was_pending = sigismember(&pending_before, SIGPIPE) == 1;
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old);
  bool ok = true;
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      ok = false;
      break;
    }
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  if (!ok && errno == EPIPE && !was_pending) {
    const timespec zero{0, 0};
    sigtimedwait(&pipe_set, nullptr, &zero);  // swallow the SIGPIPE we caused
  }
  const int saved = errno;
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  errno = saved;
  return ok;
}

}  // namespace

MovieOptions MovieOptions::from(const scene::RenderDef& def) {
  MovieOptions o;
  o.width = static_cast<int>(def.width);
  o.height = static_cast<int>(def.height);
  o.fps = static_cast<int>(def.fps);
  o.crf = static_cast<int>(def.crf);
  return o;
}

std::string file_tail(const std::filesystem::path& file, std::size_t max_bytes) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return "";
  std::ostringstream all;
  all << in.rdbuf();
  std::string s = all.str();
  if (s.size() > max_bytes) {
    s = s.substr(s.size() - max_bytes);
    if (const auto nl = s.find('\n'); nl != std::string::npos && nl + 1 < s.size()) s = s.substr(nl + 1);
  }
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

MovieWriter::MovieWriter(const std::filesystem::path& path, const MovieOptions& options)
    : path_(path), options_(options) {
  if (options.width <= 0 || options.height <= 0 || options.width % 2 != 0 || options.height % 2 != 0)
    throw std::invalid_argument(fmt::format(
        "movie frames must have even, positive width and height for yuv420p, not {}x{}",
        options.width, options.height));
  if (options.fps <= 0 || options.fps > 1000) throw std::invalid_argument("movie fps must be 1..1000");
  if (options.crf < 0 || options.crf > 51) throw std::invalid_argument("movie crf must be 0..51");

  // <dir>/<stem>.part<ext>: ffmpeg picks the container from the extension.
  tmp_ = path_.parent_path() / (path_.stem().string() + ".part" + path_.extension().string());
  log_ = options.log.empty() ? std::filesystem::path(path_.string() + ".ffmpeg.log") : options.log;
  if (!path_.parent_path().empty()) std::filesystem::create_directories(path_.parent_path());

  argv_ = {options.ffmpeg, "-hide_banner", "-y",
           "-f", "rawvideo", "-pix_fmt", "rgb24",
           "-s", fmt::format("{}x{}", options.width, options.height),
           "-r", std::to_string(options.fps),
           "-i", "-",
           "-c:v", "libx264", "-preset", options.preset,
           "-pix_fmt", "yuv420p", "-crf", std::to_string(options.crf),
           "-r", std::to_string(options.fps),
           "-movflags", "+faststart"};
  argv_.insert(argv_.end(), options.extra_args.begin(), options.extra_args.end());
  argv_.push_back(tmp_.string());

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw MovieError(std::string("movie: pipe() failed: ") + std::strerror(errno));
  const int log_fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) {
    const int e = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    throw MovieError("movie: cannot open ffmpeg log " + log_.string() + ": " + std::strerror(e));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, log_fd, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, log_fd, STDERR_FILENO);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t def;
  sigemptyset(&def);
  sigaddset(&def, SIGPIPE);
  posix_spawnattr_setsigdefault(&attr, &def);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF);

  std::vector<char*> args;
  for (auto& a : argv_) args.push_back(a.data());
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = options.ffmpeg.find('/') == std::string::npos
                     ? posix_spawnp(&pid, options.ffmpeg.c_str(), &actions, &attr, args.data(), environ)
                     : posix_spawn(&pid, options.ffmpeg.c_str(), &actions, &attr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(fds[0]);
  ::close(log_fd);
  if (rc != 0) {
    ::close(fds[1]);
    throw MovieError(fmt::format("movie: cannot start '{}': {} (is ffmpeg installed and on PATH?)",
                                 options.ffmpeg, std::strerror(rc)));
  }
  pid_ = pid;
  pipe_fd_ = fds[1];
}

MovieWriter::~MovieWriter() {
  if (closed_) return;
  if (pipe_fd_ >= 0) ::close(pipe_fd_);
  pipe_fd_ = -1;
  if (pid_ > 0) {
    // An abandoned movie: ffmpeg sees EOF and finishes quickly; make sure it is gone.
    ::kill(pid_, SIGTERM);
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
  }
  std::error_code ec;
  std::filesystem::remove(tmp_, ec);
}

int MovieWriter::wait_child() {
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0) {
    if (errno != EINTR) {
      status = -1;
      break;
    }
  }
  pid_ = -1;
  status_ = status < 0 ? "could not be waited for" : exit_description(status);
  return status;
}

void MovieWriter::fail(const std::string& what) {
  if (pipe_fd_ >= 0) ::close(pipe_fd_);
  pipe_fd_ = -1;
  if (pid_ > 0) wait_child();
  const std::string status = status_;
  closed_ = true;
  std::error_code ec;
  std::filesystem::remove(tmp_, ec);
  throw MovieError(fmt::format("movie {}: {} (ffmpeg {}); last lines of {}:\n{}", path_.string(), what,
                               status, log_.string(), file_tail(log_)));
}

void MovieWriter::add_frame(std::span<const std::uint8_t> rgb) {
  const std::size_t expected =
      static_cast<std::size_t>(options_.width) * static_cast<std::size_t>(options_.height) * 3;
  if (rgb.size() != expected)
    throw std::invalid_argument(fmt::format("movie frame has {} bytes, expected {} ({}x{}x3)",
                                            rgb.size(), expected, options_.width, options_.height));
  if (closed_ || pipe_fd_ < 0) throw MovieError("movie " + path_.string() + ": add_frame after close");
  if (!write_all(pipe_fd_, rgb.data(), rgb.size()))
    fail(fmt::format("writing frame {} to ffmpeg failed ({})", frames_, std::strerror(errno)));
  ++frames_;
}

void MovieWriter::close() {
  if (closed_) {
    if (std::filesystem::exists(path_)) return;
    throw MovieError("movie " + path_.string() + ": close after a failed encode");
  }
  ::close(pipe_fd_);
  pipe_fd_ = -1;
  const int status = wait_child();
  if (status < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) fail("encoding failed");
  if (frames_ == 0) fail("no frames were written");
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) fail("cannot rename " + tmp_.string() + ": " + ec.message());
  closed_ = true;
}

}  // namespace crackle::render
