#include "ensemble/process_pool.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "io/checkpoint.hpp"

extern char** environ;

namespace crackle::ensemble {
namespace fs = std::filesystem;
namespace {
std::atomic<int> g_stop{0};
extern "C" void on_stop(int sig) { g_stop.store(sig); }
}  // namespace

pid_t spawn(const std::string& exe, std::vector<std::string> args, const fs::path& log, const SpawnOptions& how) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  // The environment: this process's, with how.env's entries in place of those of the same name.
  std::vector<std::string> env_s;
  if (!how.env.empty()) {
    const auto name = [](const std::string& kv) { return kv.substr(0, kv.find('=') + 1); };
    for (char** e = environ; *e; ++e) {
      const std::string kv(*e);
      if (std::none_of(how.env.begin(), how.env.end(), [&](const std::string& x) { return name(x) == name(kv); }))
        env_s.push_back(kv);
    }
    env_s.insert(env_s.end(), how.env.begin(), how.env.end());
  }
  std::vector<char*> envp;
  for (auto& kv : env_s) envp.push_back(kv.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  const std::string log_s = log.string(), err_s = how.err.string();
  posix_spawn_file_actions_addopen(&fa, 1, log_s.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (err_s.empty())
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
  else
    posix_spawn_file_actions_addopen(&fa, 2, err_s.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  char* const* const envv = how.env.empty() ? environ : envp.data();
  const int rc = how.search_path ? posix_spawnp(&pid, exe.c_str(), &fa, nullptr, argv.data(), envv)
                                 : posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), envv);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error(fmt::format("cannot start {}: {}", exe, std::strerror(rc)));
  return pid;
}

int exit_code(int status) {
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

int wait_exit(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return exit_code(status);
}

pid_t launch_run(const std::string& scene, const fs::path& dir, const std::vector<std::string>& overrides,
                 const fs::path& log) {
  std::vector<std::string> args{"crackle", "run", scene, "-o", dir.string(), "--quiet"};
  const auto resume = resume_args(dir);
  args.insert(args.end(), resume.begin(), resume.end());
  if (!overrides.empty()) {
    args.emplace_back("--set");
    args.insert(args.end(), overrides.begin(), overrides.end());
  }
  return spawn("/proc/self/exe", args, log);
}

bool run_complete(const fs::path& dir) { return fs::exists(dir / "summary.json"); }

std::vector<std::string> resume_args(const fs::path& dir) {
  const fs::path partial = fs::path(dir.string() + ".partial");
  // A checkpoint of another build (or a damaged one) cannot be resumed by this one: the run
  // starts again (an ensemble goes on after an upgrade instead of failing each interrupted run).
  try {
    const auto header = io::read_checkpoint_header(partial);
    if (!header || header->build != io::build_id()) return {};
  } catch (const io::CheckpointError&) {
    return {};
  }
  return {"--resume", partial.string()};
}

StopOnSignal::StopOnSignal() {
  g_stop.store(0);
  struct sigaction sa {};
  sa.sa_handler = on_stop;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old_[0]);
  sigaction(SIGTERM, &sa, &old_[1]);
}

StopOnSignal::~StopOnSignal() {
  sigaction(SIGINT, &old_[0], nullptr);
  sigaction(SIGTERM, &old_[1], nullptr);
}

int StopOnSignal::stop() { return g_stop.load(); }

void ProcessPool::start(std::size_t job, pid_t pid) { running_[pid] = {job, Clock::now()}; }

std::optional<ProcessPool::Ended> ProcessPool::wait_for(std::chrono::milliseconds poll) {
  const auto until = Clock::now() + poll;
  while (!running_.empty()) {
    int status = 0;
    rusage ru{};
    const pid_t pid = wait4(-1, &status, WNOHANG, &ru);
    if (pid < 0 && errno != EINTR) throw std::runtime_error(fmt::format("waitpid: {}", std::strerror(errno)));
    if (pid > 0) {
      const auto it = running_.find(pid);
      if (it == running_.end()) continue;  // not one of ours
      Ended e{it->second.first, exit_code(status),
              std::chrono::duration<double>(Clock::now() - it->second.second).count(), ru};
      running_.erase(it);
      return e;
    }
    if (Clock::now() >= until || StopOnSignal::stop() != 0) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(std::min<long>(20, poll.count() > 0 ? poll.count() : 1)));
  }
  return std::nullopt;
}

std::vector<std::size_t> ProcessPool::stop_all() {
  std::vector<std::size_t> jobs;
  for (const auto& [pid, info] : running_) kill(pid, SIGTERM);
  for (const auto& [pid, info] : running_) {
    wait_exit(pid);
    jobs.push_back(info.first);
  }
  running_.clear();
  return jobs;
}

}  // namespace crackle::ensemble
