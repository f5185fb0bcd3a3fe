// A progress line on stderr: rate and time left, rewritten in place on a terminal, one line
// per interval otherwise; silent with --quiet.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>
#include <unistd.h>

namespace crackle::run {

class Progress {
 public:
  explicit Progress(bool quiet, double interval_s = 1.0)
      : quiet_(quiet), tty_(isatty(fileno(stderr)) != 0), interval_(interval_s),
        start_(Clock::now()), last_(start_) {}

  /// `done` of `total` units of work (any unit); `what` is appended to the line.
  void update(double done, double total, const std::string& what) {
    if (quiet_) return;
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_).count() < interval_) return;
    last_ = now;
    const double el = std::chrono::duration<double>(now - start_).count();
    const double frac = total > 0 ? done / total : 0.0;
    const double left = frac > 0 ? el * (1.0 - frac) / frac : 0.0;
    std::fprintf(stderr, "%s[%5.1f%%] %s | %.0f s elapsed, ≤ %.0f s left%s", tty_ ? "\r\033[K" : "",
                 100.0 * frac, what.c_str(), el, left, tty_ ? "" : "\n");
    std::fflush(stderr);
    printed_ = true;
  }
  void finish() {
    if (!quiet_ && printed_ && tty_) std::fprintf(stderr, "\n");
  }
  [[nodiscard]] double elapsed() const {
    return std::chrono::duration<double>(Clock::now() - start_).count();
  }

 private:
  using Clock = std::chrono::steady_clock;
  bool quiet_, tty_, printed_ = false;
  double interval_;
  Clock::time_point start_, last_;
};

}  // namespace crackle::run
