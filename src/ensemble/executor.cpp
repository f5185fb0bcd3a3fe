#include "ensemble/executor.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include <fmt/format.h>

namespace crackle::ensemble {
namespace fs = std::filesystem;

std::string format_duration(double s) {
  if (!(s >= 0.0) || s > 1e8) return "?";
  const auto t = static_cast<long>(s + 0.5);
  if (t >= 3600) return fmt::format("{}h{:02}m", t / 3600, (t % 3600) / 60);
  if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

namespace {
fs::path log_of(const fs::path& root, const Run& r) {
  fs::path log = root / r.rel;
  log += ".log";
  return log;
}
}  // namespace

ExecuteResult execute(std::vector<Run>& runs, const fs::path& root, Distributor& dist, const ExecuteOptions& opt,
                      std::size_t skipped) {
  const StopOnSignal signals;  // SIGINT/SIGTERM: stop the children, leave a resumable ensemble
  auto stopped = [] { return StopOnSignal::stop() != 0; };
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const bool tty = isatty(fileno(stderr)) != 0;
  const std::size_t n_total = runs.size();
  ProcessPool running(opt.jobs);
  std::size_t next = 0, finished = 0, failed = 0;
  bool more = true;               // runs left to claim
  std::vector<std::size_t> mine;  // the runs this process ran
  auto last_print = t0 - std::chrono::hours(1);
  bool printed = false;
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  auto progress = [&](bool force_line) {
    if (opt.quiet) return;
    const auto now = Clock::now();
    if (!force_line && std::chrono::duration<double>(now - last_print).count() < (tty ? 1.0 : 30.0)) return;
    last_print = now;
    const double el = elapsed();
    const std::size_t done = skipped + finished;
    const double rate = finished > 0 ? static_cast<double>(finished) / el : 0.0;  // runs/s
    const std::size_t left = n_total - done;
    const std::string eta = finished > 0 ? format_duration(static_cast<double>(left) / rate) : std::string("?");
    std::fprintf(stderr, "%s%s: %zu/%zu runs (%zu skipped, %zu failed, %zu running) | %.2f runs/min | "
                 "%s elapsed, ~%s left%s",
                 tty ? "\r\033[K" : "", opt.who.c_str(), done, n_total, skipped, failed, running.running(), 60.0 * rate,
                 format_duration(el).c_str(), eta.c_str(), tty ? "" : "\n");
    std::fflush(stderr);
    printed = true;
  };

  ExecuteResult res;
  while (true) {
    while (!stopped() && !running.full() && more) {
      const auto k = dist.claim(runs, next);
      if (!k) {
        more = false;
        break;
      }
      const auto& r = runs[*k];
      const fs::path dir = root / r.rel;
      fs::create_directories(dir.parent_path());
      running.start(*k, launch_run(r.scene, dir, r.overrides, log_of(root, r)));
      mine.push_back(*k);
      progress(false);
    }
    dist.serve(runs, next, stopped());
    if (running.empty()) break;
    const auto ended = running.wait_for(std::chrono::milliseconds(dist.mpi() ? 20 : 100));
    if (!ended) {
      if (stopped()) {
        for (const auto k : running.stop_all()) runs[k].status = Run::Status::interrupted;
        break;
      }
      progress(false);
      continue;
    }
    auto& r = runs[ended->job];
    r.wall_s = ended->wall_s;
    r.exit_code = ended->code;
    const fs::path dir = root / r.rel;
    const fs::path log = log_of(root, r);
    if (r.exit_code == 0 && run_complete(dir)) {
      r.status = Run::Status::done;
      if (opt.on_complete) opt.on_complete(r, *ended);
      std::error_code ec;
      if (fs::exists(log, ec) && fs::file_size(log, ec) == 0) fs::remove(log, ec);
    } else {
      r.status = Run::Status::failed;
      if (r.exit_code == 0) r.exit_code = 1;  // exited 0 without a complete folder
      ++failed;
      if (tty && printed && !opt.quiet) std::fprintf(stderr, "\n");
      std::fprintf(stderr, "%s: run %s failed (exit %d); log: %s\n", opt.who.c_str(), r.rel.c_str(), r.exit_code,
                   log.string().c_str());
    }
    ++finished;
    progress(true);
  }
  if (tty && printed && !opt.quiet) std::fprintf(stderr, "\n");
  // Rank 0 answers "no more" until every other rank has finished, then collects their outcomes.
  while (!dist.others_done()) {
    dist.serve(runs, next, true);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!dist.root()) {
    dist.finish(runs, mine);
  } else {
    const auto [ended, failed_there] = dist.collect(runs);
    finished += ended;
    failed += failed_there;
  }
  for (auto& r : runs)  // taken but stopped by a signal before it was started: still to run
    if (r.status == Run::Status::running) r.status = Run::Status::pending;
  res.ended = finished;
  res.failed = failed;
  res.interrupted = stopped();
  res.wall_s = elapsed();
  return res;
}

}  // namespace crackle::ensemble
