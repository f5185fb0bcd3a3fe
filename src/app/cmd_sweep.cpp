// crackle sweep SCENE --set breaking.m=1,2,4 --seeds 1..K -o DIR: an ensemble of runs.
//
// A comma list in a --set value is a sweep axis; the runs are the product of all axes and the
// seeds. Each run is a child process of this executable (`/proc/self/exe run ...`) writing its
// own folder DIR/<axis>=<value>/.../seed=<k>; several run at once. A run folder that is complete
// (holds summary.json: `crackle run` renames DIR.partial only when it finished) is skipped, so an
// interrupted sweep resumes where it stopped. DIR/sweep.json lists every run with its overrides
// and status. See docs/analysis.md.
#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "app/commands.hpp"
#include "io/checkpoint.hpp"
#include "io/output_dir.hpp"
#include "scene/scene.hpp"

extern char** environ;

namespace crackle::app {
namespace {
namespace fs = std::filesystem;
using scene::SceneError;

struct SweepOptions {
  std::string scene;
  std::string out;
  std::vector<std::string> set;
  std::string seeds = "1";
  bool reuse = false, redraw = false;
  unsigned jobs = 0;
  bool quiet = false;
  bool dry_run = false;
  bool force = false;
};

struct Axis {
  std::string key;
  std::vector<std::string> values;
  std::string label;  ///< folder label: the last key component, or the full key if ambiguous
};

struct PlannedRun {
  std::string rel;                                          ///< folder relative to DIR
  std::vector<std::pair<std::string, std::string>> point;  ///< axis key → value
  std::int64_t seed = 0;
  std::vector<std::string> overrides;                       ///< every --set given to the child
  enum class Status { pending, complete, done, failed, interrupted } status = Status::pending;
  int exit_code = 0;
  double wall_s = 0.0;
};

const char* status_name(PlannedRun::Status s) {
  switch (s) {
    case PlannedRun::Status::pending: return "pending";
    case PlannedRun::Status::complete: return "skipped (complete)";
    case PlannedRun::Status::done: return "done";
    case PlannedRun::Status::failed: return "failed";
    case PlannedRun::Status::interrupted: return "interrupted";
  }
  return "?";
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

/// Splits a TOML value at top-level commas (not inside [...], {...} or quotes).
std::vector<std::string> split_values(const std::string& v) {
  std::vector<std::string> out;
  std::string cur;
  int depth = 0;
  char quote = 0;
  for (const char c : v) {
    if (quote) {
      if (c == quote) quote = 0;
      cur += c;
      continue;
    }
    if (c == '"' || c == '\'') quote = c;
    else if (c == '[' || c == '{') ++depth;
    else if (c == ']' || c == '}') --depth;
    if (c == ',' && depth == 0) {
      out.push_back(trim(cur));
      cur.clear();
      continue;
    }
    cur += c;
  }
  out.push_back(trim(cur));
  return out;
}

/// "1..5", "1,3,7", "1..3,10": non-negative integers, no duplicates, in the given order.
std::vector<std::int64_t> parse_seeds(const std::string& spec) {
  std::vector<std::int64_t> out;
  auto number = [&](const std::string& s) {
    std::size_t pos = 0;
    long long v = 0;
    try {
      v = std::stoll(s, &pos);
    } catch (const std::exception&) {
      pos = 0;
    }
    if (s.empty() || pos != s.size() || v < 0)
      throw SceneError(fmt::format("--seeds: '{}' is not a non-negative integer (expected e.g. 1..10 or 1,2,5)", s));
    return static_cast<std::int64_t>(v);
  };
  for (const auto& item : split_values(spec)) {
    const auto dots = item.find("..");
    if (dots == std::string::npos) {
      out.push_back(number(item));
      continue;
    }
    const std::int64_t a = number(trim(item.substr(0, dots))), b = number(trim(item.substr(dots + 2)));
    if (b < a) throw SceneError(fmt::format("--seeds: empty range '{}'", item));
    if (b - a > 100000) throw SceneError(fmt::format("--seeds: range '{}' is too long", item));
    for (std::int64_t k = a; k <= b; ++k) out.push_back(k);
  }
  std::set<std::int64_t> seen;
  for (const auto k : out)
    if (!seen.insert(k).second) throw SceneError(fmt::format("--seeds: seed {} given twice", k));
  return out;
}

/// Characters safe in a folder name; everything else becomes '_'. Quotes are dropped.
std::string folder_value(const std::string& v) {
  std::string out;
  for (const char c : v) {
    if (c == '"' || c == '\'') continue;
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                    c == '-' || c == '+' || c == '_';
    out += ok ? c : '_';
  }
  return out.empty() ? std::string("_") : out;
}

struct Plan {
  std::vector<std::string> fixed;  ///< --set items without a comma list
  std::vector<Axis> axes;
  std::vector<std::int64_t> seeds;
  std::vector<PlannedRun> runs;
};

Plan make_plan(const SweepOptions& opt, unsigned jobs) {
  Plan plan;
  std::set<std::string> keys;
  for (const auto& item : opt.set) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw SceneError(fmt::format("--set '{}': expected section.key=value", item));
    const std::string key = trim(item.substr(0, eq));
    if (!keys.insert(key).second) throw SceneError(fmt::format("--set: key {} given twice", key));
    const auto values = split_values(item.substr(eq + 1));
    if (values.size() == 1) {
      plan.fixed.push_back(key + "=" + values[0]);
      continue;
    }
    for (const auto& v : values)
      if (v.empty()) throw SceneError(fmt::format("--set '{}': empty value in the list", item));
    std::set<std::string> seen;
    for (const auto& v : values)
      if (!seen.insert(v).second) throw SceneError(fmt::format("--set {}: value {} given twice", key, v));
    plan.axes.push_back({key, values, {}});
  }
  if (keys.count("breaking.seed"))
    throw SceneError("--set breaking.seed: the sweep sets it from --seeds; use --seeds instead");
  if (opt.redraw && keys.count("specimen.seed"))
    throw SceneError("--set specimen.seed with --redraw-structure: the sweep sets it from --seeds");
  if (opt.reuse && opt.redraw) throw SceneError("--reuse-structure and --redraw-structure exclude each other");
  const bool user_threads = keys.count("run.threads") > 0;

  // Folder labels: the last component of the key unless two axes (or "seed") would collide.
  std::map<std::string, int> uses;
  for (const auto& a : plan.axes) ++uses[a.key.substr(a.key.rfind('.') + 1)];
  for (auto& a : plan.axes) {
    const std::string shortk = a.key.substr(a.key.rfind('.') + 1);
    a.label = (uses[shortk] > 1 || shortk == "seed") ? a.key : shortk;
  }
  plan.seeds = parse_seeds(opt.seeds);

  // Product of the axes (first axis outermost, last fastest), then the seeds innermost.
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const unsigned threads = std::max(1u, cores / std::max(1u, jobs));
  std::size_t points = 1;
  for (const auto& a : plan.axes) points *= a.values.size();
  for (std::size_t p = 0; p < points; ++p) {
    std::vector<std::size_t> idx(plan.axes.size(), 0);
    std::size_t rest = p;
    for (std::size_t a = plan.axes.size(); a-- > 0;) {
      idx[a] = rest % plan.axes[a].values.size();
      rest /= plan.axes[a].values.size();
    }
    for (const auto seed : plan.seeds) {
      PlannedRun r;
      r.seed = seed;
      std::string rel;
      r.overrides = plan.fixed;
      for (std::size_t a = 0; a < plan.axes.size(); ++a) {
        const auto& ax = plan.axes[a];
        const std::string& v = ax.values[idx[a]];
        r.point.emplace_back(ax.key, v);
        r.overrides.push_back(ax.key + "=" + v);
        rel += ax.label + "=" + folder_value(v) + "/";
      }
      rel += fmt::format("seed={}", seed);
      r.rel = rel;
      r.overrides.push_back(fmt::format("breaking.seed={}", seed));
      if (opt.redraw) r.overrides.push_back(fmt::format("specimen.seed={}", seed));
      if (!user_threads) r.overrides.push_back(fmt::format("run.threads={}", threads));
      plan.runs.push_back(std::move(r));
    }
  }
  std::set<std::string> rels;
  for (const auto& r : plan.runs)
    if (!rels.insert(r.rel).second)
      throw SceneError(fmt::format("sweep: two runs would share the folder {} (values that differ only in "
                                   "characters replaced by '_')", r.rel));
  return plan;
}

std::atomic<int> g_signal{0};
extern "C" void on_signal(int sig) { g_signal.store(sig); }

std::string fmt_duration(double s) {
  if (!(s >= 0.0) || s > 1e8) return "?";
  const auto t = static_cast<long>(s + 0.5);
  if (t >= 3600) return fmt::format("{}h{:02}m", t / 3600, (t % 3600) / 60);
  if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

nlohmann::json sweep_json(const SweepOptions& opt, const Plan& plan, const std::string& scene_abs, unsigned jobs) {
  nlohmann::json j;
  j["scene"] = scene_abs;
  j["structure"] = opt.redraw ? "redraw" : "reuse";
  j["fixed"] = plan.fixed;
  j["jobs"] = jobs;
  nlohmann::json axes = nlohmann::json::array();
  for (const auto& a : plan.axes) axes.push_back({{"key", a.key}, {"values", a.values}, {"folder_label", a.label}});
  j["axes"] = axes;
  j["seeds"] = plan.seeds;
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& r : plan.runs) {
    nlohmann::json point = nlohmann::json::object();
    for (const auto& [k, v] : r.point) point[k] = v;
    nlohmann::json jr = {{"dir", r.rel}, {"seed", r.seed}, {"point", point}, {"overrides", r.overrides},
                         {"status", status_name(r.status)}};
    if (r.status == PlannedRun::Status::done || r.status == PlannedRun::Status::failed) {
      jr["exit_code"] = r.exit_code;
      jr["wall_s"] = r.wall_s;
    }
    if (r.status == PlannedRun::Status::failed) jr["log"] = r.rel + ".log";
    runs.push_back(jr);
  }
  j["runs"] = runs;
  return j;
}

bool complete(const fs::path& dir) { return fs::exists(dir / "summary.json"); }

pid_t launch(const std::string& scene_abs, const fs::path& run_dir, const std::vector<std::string>& overrides,
             const fs::path& log) {
  std::vector<std::string> args{"crackle", "run", scene_abs, "-o", run_dir.string(), "--quiet"};
  // An interrupted run with a checkpoint continues from it (its scene and overrides are the
  // ones it was started with, which crackle run checks against the checkpoint).
  const fs::path partial = fs::path(run_dir.string() + ".partial");
  if (fs::exists(partial / io::kCheckpointFile)) {
    args.emplace_back("--resume");
    args.push_back(partial.string());
  }
  if (!overrides.empty()) {
    args.emplace_back("--set");
    args.insert(args.end(), overrides.begin(), overrides.end());
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  const std::string log_s = log.string();
  posix_spawn_file_actions_addopen(&fa, 1, log_s.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, "/proc/self/exe", &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error(fmt::format("cannot start a child run: {}", std::strerror(rc)));
  return pid;
}

int cmd_sweep(const SweepOptions& opt) {
  const unsigned jobs = opt.jobs > 0 ? opt.jobs : std::max(1u, std::thread::hardware_concurrency());
  if (!fs::exists(opt.scene)) throw SceneError(fmt::format("{}: no such scene file", opt.scene));
  const std::string scene_abs = fs::absolute(opt.scene).lexically_normal().string();
  Plan plan = make_plan(opt, jobs);
  // Every run's scene is checked before anything starts: a typo fails the sweep, not run 17.
  for (const auto& r : plan.runs) (void)scene::load_scene(scene_abs, r.overrides);

  const fs::path root(opt.out);
  for (auto& r : plan.runs)
    if (complete(root / r.rel)) r.status = PlannedRun::Status::complete;
  const auto n_total = plan.runs.size();
  const auto n_skip = static_cast<std::size_t>(std::count_if(
      plan.runs.begin(), plan.runs.end(), [](const PlannedRun& r) { return r.status == PlannedRun::Status::complete; }));

  if (opt.dry_run) {
    for (const auto& r : plan.runs) {
      std::string ov;
      for (const auto& o : r.overrides) ov += " " + o;
      std::printf("%s %s%s\n", r.status == PlannedRun::Status::complete ? "skip" : "run", r.rel.c_str(), ov.c_str());
    }
    std::printf("crackle sweep: %zu runs, %zu complete, %zu to run (dry run: nothing started)\n", n_total, n_skip,
                n_total - n_skip);
    return 0;
  }

  fs::create_directories(root);
  const fs::path sj = root / "sweep.json";
  if (fs::exists(sj) && !opt.force) {
    std::ifstream in(sj);
    nlohmann::json old;
    try {
      in >> old;
    } catch (const std::exception&) {
      old = nlohmann::json::object();
    }
    const nlohmann::json now = sweep_json(opt, plan, scene_abs, jobs);
    if (old.value("scene", std::string()) != now["scene"].get<std::string>() || old.value("fixed", nlohmann::json()) != now["fixed"] ||
        old.value("structure", std::string()) != now["structure"].get<std::string>())
      throw SceneError(fmt::format(
          "{}: holds a sweep of another scene, fixed --set values or structure mode; resuming would mix "
          "ensembles (use another -o, or --force)",
          sj.string()));
  }
  io::write_text_atomic(sj, sweep_json(opt, plan, scene_abs, jobs).dump(2) + "\n");

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const bool tty = isatty(fileno(stderr)) != 0;
  std::map<pid_t, std::pair<std::size_t, Clock::time_point>> running;
  std::size_t next = 0, finished = 0, failed = 0;
  auto last_print = t0 - std::chrono::hours(1);
  bool printed = false;
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  auto progress = [&](bool force_line) {
    if (opt.quiet) return;
    const auto now = Clock::now();
    if (!force_line && std::chrono::duration<double>(now - last_print).count() < (tty ? 1.0 : 30.0)) return;
    last_print = now;
    const double el = elapsed();
    const std::size_t done = n_skip + finished;
    const double rate = finished > 0 ? static_cast<double>(finished) / el : 0.0;  // runs/s
    const std::size_t left = n_total - done;
    const std::string eta = finished > 0 ? fmt_duration(static_cast<double>(left) / rate) : std::string("?");
    std::fprintf(stderr, "%scrackle sweep: %zu/%zu runs (%zu skipped, %zu failed, %zu running) | %.2f runs/min | "
                 "%s elapsed, ~%s left%s",
                 tty ? "\r\033[K" : "", done, n_total, n_skip, failed, running.size(), 60.0 * rate,
                 fmt_duration(el).c_str(), eta.c_str(), tty ? "" : "\n");
    std::fflush(stderr);
    printed = true;
  };

  while (true) {
    while (g_signal.load() == 0 && running.size() < jobs && next < plan.runs.size()) {
      auto& r = plan.runs[next];
      if (r.status != PlannedRun::Status::pending) {
        ++next;
        continue;
      }
      const fs::path dir = root / r.rel;
      fs::create_directories(dir.parent_path());
      fs::path log = dir;
      log += ".log";
      const pid_t pid = launch(scene_abs, dir, r.overrides, log);
      running[pid] = {next, Clock::now()};
      ++next;
      progress(false);
    }
    if (running.empty()) break;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid == 0 || (pid < 0 && errno == EINTR)) {
      if (g_signal.load() != 0) {
        for (const auto& [p, info] : running) kill(p, SIGTERM);
        for (const auto& [p, info] : running) {
          waitpid(p, &status, 0);
          plan.runs[info.first].status = PlannedRun::Status::interrupted;
        }
        running.clear();
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      progress(false);
      continue;
    }
    if (pid < 0) throw std::runtime_error(fmt::format("waitpid: {}", std::strerror(errno)));
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    auto& r = plan.runs[it->second.first];
    r.wall_s = std::chrono::duration<double>(Clock::now() - it->second.second).count();
    running.erase(it);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    const fs::path dir = root / r.rel;
    fs::path log = dir;
    log += ".log";
    if (r.exit_code == 0 && complete(dir)) {
      r.status = PlannedRun::Status::done;
      std::error_code ec;
      if (fs::exists(log, ec) && fs::file_size(log, ec) == 0) fs::remove(log, ec);
    } else {
      r.status = PlannedRun::Status::failed;
      if (r.exit_code == 0) r.exit_code = 1;  // exited 0 without a complete folder
      ++failed;
      if (tty && printed && !opt.quiet) std::fprintf(stderr, "\n");
      std::fprintf(stderr, "crackle sweep: run %s failed (exit %d); log: %s\n", r.rel.c_str(), r.exit_code,
                   log.string().c_str());
    }
    ++finished;
    progress(true);
  }
  if (tty && printed && !opt.quiet) std::fprintf(stderr, "\n");
  io::write_text_atomic(sj, sweep_json(opt, plan, scene_abs, jobs).dump(2) + "\n");

  std::vector<std::string> failed_runs;
  for (const auto& r : plan.runs)
    if (r.status == PlannedRun::Status::failed) failed_runs.push_back(r.rel);
  if (g_signal.load() != 0) {
    std::fprintf(stderr, "crackle sweep: interrupted; %zu/%zu runs complete. Run the same command again to resume.\n",
                 n_skip + finished - failed, n_total);
    return 130;
  }
  if (!opt.quiet)
    std::printf("crackle sweep: %zu runs in %s: %zu done, %zu skipped (complete), %zu failed; %s\n", n_total,
                fmt_duration(elapsed()).c_str(), finished - failed, n_skip, failed, (root / "sweep.json").c_str());
  if (!failed_runs.empty()) {
    std::string list;
    for (const auto& f : failed_runs) list += "\n  " + (root / f).string() + "  (log: " + (root / f).string() + ".log)";
    std::fprintf(stderr, "crackle sweep: error: %zu run(s) failed:%s\n", failed_runs.size(), list.c_str());
    return 1;
  }
  return 0;
}

const RegisterCommand reg_sweep{
    {"sweep", "run an ensemble: the product of --set lists (a,b,c) and --seeds, several runs at once", 30,
     [](CLI::App& sub) {
       auto opt = std::make_shared<SweepOptions>();
       sub.add_option("scene", opt->scene, "scene file (TOML), see docs/scenes.md")->required();
       sub.add_option("-o,--out", opt->out, "sweep folder: one run folder per point and seed")->required();
       sub.add_option("--set", opt->set,
                      "override scene keys: --set section.key=value ...; a comma list "
                      "(breaking.m=1,2,4) is a sweep axis")
           ->take_all();
       sub.add_option("--seeds", opt->seeds,
                      "seeds, e.g. 1..10 or 1,2,5: each sets breaking.seed (and specimen.seed with "
                      "--redraw-structure)")
           ->capture_default_str();
       auto* reuse = sub.add_flag("--reuse-structure", opt->reuse,
                                  "keep the scene's specimen.seed for every run: one tessellation across m and "
                                  "seeds, only the thresholds change (default; the paper's setting)");
       auto* redraw = sub.add_flag("--redraw-structure", opt->redraw,
                                   "set specimen.seed = seed too: each seed draws its own tessellation (shared "
                                   "by the runs of that seed across the axes)");
       reuse->excludes(redraw);
       sub.add_option("-j,--jobs", opt->jobs, "runs at once (0 = number of cores)")->capture_default_str();
       sub.add_flag("-q,--quiet", opt->quiet, "no progress line");
       sub.add_flag("-n,--dry-run", opt->dry_run, "print the runs and which are complete; start nothing");
       sub.add_flag("--force", opt->force, "resume even if DIR/sweep.json records another scene or settings");
       return std::function<int()>([opt] { return cmd_sweep(*opt); });
     }}};

}  // namespace
}  // namespace crackle::app
