// crackle sweep SCENE --set breaking.m=1,2,4 --seeds 1..K -o DIR: an ensemble of runs.
//
// A comma list in a --set value is a sweep axis; the runs are the product of all axes and the
// seeds. Each run is a child process of this executable (`/proc/self/exe run ...`) writing its
// own folder DIR/<axis>=<value>/.../seed=<k>; several run at once. A run folder that is complete
// (holds summary.json: `crackle run` renames DIR.partial only when it finished) is skipped, so an
// interrupted sweep resumes where it stopped. DIR/sweep.json lists every run with its overrides
// and status. See docs/analysis.md.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

// The C API only (Open MPI's mpi.h would pull in its deprecated C++ bindings).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include "app/commands.hpp"
#include "ensemble/process_pool.hpp"
#include "io/checkpoint.hpp"
#include "io/output_dir.hpp"
#include "scene/scene.hpp"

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
  // SLURM (docs/analysis.md, "On a cluster")
  bool slurm = false;             ///< write DIR/slurm/array.sh and the manifest; run nothing
  unsigned slurm_tasks = 0;       ///< array tasks (0: one per pending run, at most 1000)
  unsigned slurm_cpus = 1;        ///< cores per task (run.threads of its runs)
  std::string slurm_time = "24:00:00";
  std::vector<std::string> slurm_options;  ///< extra #SBATCH lines
  int array_task = -1;            ///< the chunk entry point: this task's runs are those with index % tasks == task
  unsigned array_tasks = 0;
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
  enum class Status { pending, complete, done, failed, interrupted, running } status = Status::pending;
  int rank = 0;  ///< the MPI rank that ran it (0 without MPI)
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
    case PlannedRun::Status::running: return "running";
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
    if (r.rank > 0) jr["mpi_rank"] = r.rank;
    runs.push_back(jr);
  }
  j["runs"] = runs;
  return j;
}


/// Hands out the runs of a sweep. Without MPI: in plan order, in this process. Under mpirun
/// (Open MPI; found by OMPI_COMM_WORLD_SIZE, or PMIX_RANK / PMI_RANK of another launcher), rank 0
/// owns the plan and answers the other ranks' requests for the next run (dynamic distribution:
/// a rank asks when one of its -j slots is free); every rank runs its runs as child processes,
/// as without MPI, and sends rank 0 their outcomes at the end. Rank 0 writes sweep.json.
class Distributor {
 public:
  static constexpr int kAsk = 11, kGive = 12, kResult = 13;
  Distributor() {
    const bool launched = std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMIX_RANK") || std::getenv("PMI_RANK");
    if (!launched) return;
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SINGLE, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    MPI_Comm local;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &local);
    MPI_Comm_size(local, &local_size_);
    MPI_Comm_free(&local);
    active_ = true;
  }
  ~Distributor() {
    if (active_) MPI_Finalize();
  }
  Distributor(const Distributor&) = delete;
  Distributor& operator=(const Distributor&) = delete;

  [[nodiscard]] bool mpi() const { return active_ && size_ > 1; }
  /// A SLURM array task: only the runs with index % tasks == task.
  void chunk(unsigned task, unsigned tasks) {
    task_ = task;
    tasks_ = tasks;
  }
  [[nodiscard]] bool in_chunk(std::size_t k) const { return tasks_ == 0 || k % tasks_ == task_; }
  [[nodiscard]] bool root() const { return rank_ == 0; }
  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }
  /// Ranks on this node (they share its cores).
  [[nodiscard]] unsigned local_size() const { return static_cast<unsigned>(std::max(1, local_size_)); }

  /// Rank 0 tells the others whether the sweep starts (false: a bad scene or sweep.json).
  bool agree(bool ok) {
    if (!mpi()) return ok;
    int v = ok ? 1 : 0;
    MPI_Bcast(&v, 1, MPI_INT, 0, MPI_COMM_WORLD);
    return v != 0;
  }
  /// The index of the next pending run, or none. Rank 0 (and a process without MPI) takes it from
  /// the plan; the others ask rank 0.
  std::optional<std::size_t> claim(std::vector<PlannedRun>& runs, std::size_t& next) {
    if (!mpi() || root()) return take(runs, next);
    int ask = 0;
    MPI_Send(&ask, 1, MPI_INT, 0, kAsk, MPI_COMM_WORLD);
    long long idx = -1;
    MPI_Recv(&idx, 1, MPI_LONG_LONG, 0, kGive, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (idx < 0) return std::nullopt;
    runs[static_cast<std::size_t>(idx)].status = PlannedRun::Status::running;
    return static_cast<std::size_t>(idx);
  }
  /// Rank 0: answers the requests that are waiting (none when `stopping`: every answer is "no more").
  void serve(std::vector<PlannedRun>& runs, std::size_t& next, bool stopping) {
    if (!mpi() || !root()) return;
    int flag = 1;
    while (true) {
      MPI_Status st;
      MPI_Iprobe(MPI_ANY_SOURCE, kAsk, MPI_COMM_WORLD, &flag, &st);
      if (!flag) return;
      int msg = 0;
      MPI_Recv(&msg, 1, MPI_INT, st.MPI_SOURCE, kAsk, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (msg == 1) {  // that rank has finished
        ++left_;
        continue;
      }
      const auto got = stopping ? std::nullopt : take(runs, next);
      const long long idx = got ? static_cast<long long>(*got) : -1;
      MPI_Send(&idx, 1, MPI_LONG_LONG, st.MPI_SOURCE, kGive, MPI_COMM_WORLD);
    }
  }
  [[nodiscard]] bool others_done() const { return !mpi() || !root() || left_ == size_ - 1; }
  /// A rank other than 0: no more requests; then its runs' outcomes to rank 0.
  void finish(const std::vector<PlannedRun>& runs, const std::vector<std::size_t>& mine) {
    if (!mpi() || root()) return;
    int bye = 1;
    MPI_Send(&bye, 1, MPI_INT, 0, kAsk, MPI_COMM_WORLD);
    std::vector<double> out;
    for (const auto k : mine)
      out.insert(out.end(), {static_cast<double>(k), static_cast<double>(static_cast<int>(runs[k].status)),
                             static_cast<double>(runs[k].exit_code), runs[k].wall_s});
    MPI_Send(out.data(), static_cast<int>(out.size()), MPI_DOUBLE, 0, kResult, MPI_COMM_WORLD);
  }
  /// Rank 0: the other ranks' outcomes into the plan; returns how many of them ended and failed.
  std::pair<std::size_t, std::size_t> collect(std::vector<PlannedRun>& runs) {
    std::size_t ended = 0, failed = 0;
    if (!mpi() || !root()) return {0, 0};
    for (int r = 1; r < size_; ++r) {
      MPI_Status st;
      MPI_Probe(MPI_ANY_SOURCE, kResult, MPI_COMM_WORLD, &st);
      int n = 0;
      MPI_Get_count(&st, MPI_DOUBLE, &n);
      std::vector<double> in(static_cast<std::size_t>(n));
      MPI_Recv(in.data(), n, MPI_DOUBLE, st.MPI_SOURCE, kResult, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      for (std::size_t k = 0; k + 3 < in.size(); k += 4) {
        auto& run = runs[static_cast<std::size_t>(in[k])];
        run.status = static_cast<PlannedRun::Status>(static_cast<int>(in[k + 1]));
        run.exit_code = static_cast<int>(in[k + 2]);
        run.wall_s = in[k + 3];
        run.rank = st.MPI_SOURCE;
        if (run.status == PlannedRun::Status::done || run.status == PlannedRun::Status::failed) ++ended;
        if (run.status == PlannedRun::Status::failed) ++failed;
      }
    }
    // Runs handed out whose rank sent no outcome for them cannot be: every rank reports all it took.
    return {ended, failed};
  }
  /// Every rank exits with rank 0's code.
  int exit_code(int code) {
    if (!mpi()) return code;
    MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
    return code;
  }

 private:
  std::optional<std::size_t> take(std::vector<PlannedRun>& runs, std::size_t& next) const {
    while (next < runs.size() && (runs[next].status != PlannedRun::Status::pending || !in_chunk(next))) ++next;
    if (next >= runs.size()) return std::nullopt;
    runs[next].status = PlannedRun::Status::running;  // taken: its outcome is set when it ends
    return next++;
  }
  bool active_ = false;
  unsigned task_ = 0, tasks_ = 0;
  int rank_ = 0, size_ = 1, local_size_ = 1;
  int left_ = 0;
};

/// A word for a POSIX shell, in single quotes.
std::string shell_quote(const std::string& w) {
  std::string q = "'";
  for (const char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// DIR/slurm/array.sh: a job array whose task K runs the chunk K of the sweep through the same
/// entry point (`crackle sweep ... --array-task K --array-tasks N`), with this executable.
fs::path write_slurm_script(const SweepOptions& opt, const std::string& scene_abs, const fs::path& root,
                            std::size_t pending) {
  const unsigned tasks = opt.slurm_tasks > 0 ? opt.slurm_tasks
                                             : static_cast<unsigned>(std::clamp<std::size_t>(pending, 1, 1000));
  const fs::path exe = fs::read_symlink("/proc/self/exe");
  std::string cmd = shell_quote(exe.string()) + " sweep " + shell_quote(scene_abs) + " -o " +
                    shell_quote(fs::absolute(root).lexically_normal().string());
  if (!opt.set.empty()) {
    cmd += " --set";
    for (const auto& k : opt.set) cmd += " " + shell_quote(k);
  }
  cmd += " --seeds " + shell_quote(opt.seeds) + (opt.redraw ? " --redraw-structure" : "") + (opt.force ? " --force" : "");
  cmd += " -j 1 -q --array-task \"$SLURM_ARRAY_TASK_ID\" --array-tasks " + std::to_string(tasks);
  std::string text = "#!/bin/bash\n# Written by crackle sweep --slurm; submit with: sbatch " + (root / "slurm" / "array.sh").string() +
                     "\n# Task K runs the runs of index % " + std::to_string(tasks) +
                     " == K (round robin over the sweep's run list). Submit it again to go on after a time limit:\n"
                     "# complete runs are skipped, interrupted ones resume from their checkpoints (docs/analysis.md).\n";
  text += "#SBATCH --job-name=crackle-sweep\n";
  text += fmt::format("#SBATCH --array=0-{}\n", tasks - 1);
  text += fmt::format("#SBATCH --ntasks=1\n#SBATCH --cpus-per-task={}\n", opt.slurm_cpus);
  text += "#SBATCH --time=" + opt.slurm_time + "\n";
  text += "#SBATCH --output=" + (fs::absolute(root) / "slurm" / "task-%a.log").lexically_normal().string() + "\n";
  // SIGTERM to the batch shell (crackle itself, by exec) 120 s before the time limit: the runs
  // write their checkpoints and stop.
  text += "#SBATCH --signal=B:TERM@120\n";
  for (const auto& o : opt.slurm_options) text += "#SBATCH " + o + "\n";
  text += "export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}\n";
  text += "exec " + cmd + "\n";
  fs::create_directories(root / "slurm");
  const fs::path path = root / "slurm" / "array.sh";
  io::write_text_atomic(path, text);
  fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec, fs::perm_options::add);
  return path;
}

int cmd_sweep(const SweepOptions& opt_in) {
  SweepOptions opt = opt_in;
  const bool task_mode = opt.array_task >= 0;
  if (task_mode && (opt.array_tasks == 0 || static_cast<unsigned>(opt.array_task) >= opt.array_tasks))
    throw SceneError(fmt::format("--array-task {}: expected 0 ≤ task < --array-tasks ({})", opt.array_task, opt.array_tasks));
  // A SLURM array's runs use the cores of their task: run.threads = --slurm-cpus unless set.
  if (opt.slurm && std::none_of(opt.set.begin(), opt.set.end(), [](const std::string& k) { return k.rfind("run.threads=", 0) == 0; }))
    opt.set.push_back(fmt::format("run.threads={}", opt.slurm_cpus));
  Distributor dist;
  if (task_mode) dist.chunk(static_cast<unsigned>(opt.array_task), opt.array_tasks);
  // Under MPI the ranks of a node share its cores: -j runs per rank (default: its share of the
  // cores), and threads per run the cores over all runs at once on the node.
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const unsigned jobs = opt.jobs > 0 ? opt.jobs : std::max(1u, cores / dist.local_size());
  if (!fs::exists(opt.scene)) throw SceneError(fmt::format("{}: no such scene file", opt.scene));
  const std::string scene_abs = fs::absolute(opt.scene).lexically_normal().string();
  Plan plan = make_plan(opt, jobs * dist.local_size());
  // Every run's scene is checked before anything starts: a typo fails the sweep, not run 17.
  for (const auto& r : plan.runs) (void)scene::load_scene(scene_abs, r.overrides);

  const fs::path root(opt.out);
  for (auto& r : plan.runs)
    if (ensemble::run_complete(root / r.rel)) r.status = PlannedRun::Status::complete;
  const auto n_total = plan.runs.size();
  const auto n_skip = static_cast<std::size_t>(std::count_if(
      plan.runs.begin(), plan.runs.end(), [](const PlannedRun& r) { return r.status == PlannedRun::Status::complete; }));

  if (opt.dry_run && !dist.root()) return 0;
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

  const fs::path sj = root / "sweep.json";
  auto sweep_doc = [&] {
    auto j = sweep_json(opt, plan, scene_abs, jobs);
    if (dist.mpi()) j["mpi_ranks"] = dist.size();
    return j;
  };
  // The manifest: an existing one must be of this sweep; a new one is written (array tasks only
  // read it: they write slurm/task-K.json).
  auto check_manifest = [&] {
    fs::create_directories(root);
    if (task_mode && !fs::exists(sj))
      throw SceneError(fmt::format("{}: no sweep manifest: an array task runs a sweep that crackle sweep --slurm wrote", sj.string()));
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
    if (!task_mode) io::write_text_atomic(sj, sweep_doc().dump(2) + "\n");
  };
  // Rank 0 checks it; the other ranks start only on its word.
  if (dist.root()) {
    try {
      check_manifest();
    } catch (...) {
      dist.agree(false);
      throw;
    }
    dist.agree(true);
  } else if (!dist.agree(false)) {
    return 2;  // rank 0 found the sweep.json of another sweep
  }
  if (opt.slurm) {
    const std::size_t pending = n_total - n_skip;
    const fs::path script = write_slurm_script(opt, scene_abs, root, pending);
    std::printf("crackle sweep: %zu runs, %zu complete; SLURM job array written: %s\n  submit: sbatch %s\n", n_total,
                n_skip, script.c_str(), script.c_str());
    return 0;
  }

  const ensemble::StopOnSignal signals;  // SIGINT/SIGTERM: stop the children, leave a resumable sweep
  auto stopped = [] { return ensemble::StopOnSignal::stop() != 0; };

  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const bool tty = isatty(fileno(stderr)) != 0;
  ensemble::ProcessPool running(jobs);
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
    const std::size_t done = n_skip + finished;
    const double rate = finished > 0 ? static_cast<double>(finished) / el : 0.0;  // runs/s
    const std::size_t left = n_total - done;
    const std::string eta = finished > 0 ? fmt_duration(static_cast<double>(left) / rate) : std::string("?");
    std::fprintf(stderr, "%scrackle sweep: %zu/%zu runs (%zu skipped, %zu failed, %zu running) | %.2f runs/min | "
                 "%s elapsed, ~%s left%s",
                 tty ? "\r\033[K" : "", done, n_total, n_skip, failed, running.running(), 60.0 * rate,
                 fmt_duration(el).c_str(), eta.c_str(), tty ? "" : "\n");
    std::fflush(stderr);
    printed = true;
  };

  while (true) {
    while (!stopped() && !running.full() && more) {
      const auto k = dist.claim(plan.runs, next);
      if (!k) {
        more = false;
        break;
      }
      auto& r = plan.runs[*k];
      const fs::path dir = root / r.rel;
      fs::create_directories(dir.parent_path());
      fs::path log = dir;
      log += ".log";
      running.start(*k, ensemble::launch_run(scene_abs, dir, r.overrides, log));
      mine.push_back(*k);
      progress(false);
    }
    dist.serve(plan.runs, next, stopped());
    if (running.empty()) break;
    const auto ended = running.wait_for(std::chrono::milliseconds(dist.mpi() ? 20 : 100));
    if (!ended) {
      if (stopped()) {
        for (const auto k : running.stop_all()) plan.runs[k].status = PlannedRun::Status::interrupted;
        break;
      }
      progress(false);
      continue;
    }
    auto& r = plan.runs[ended->job];
    r.wall_s = ended->wall_s;
    r.exit_code = ended->code;
    const fs::path dir = root / r.rel;
    fs::path log = dir;
    log += ".log";
    if (r.exit_code == 0 && ensemble::run_complete(dir)) {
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
  // Rank 0 answers "no more" until every other rank has finished, then collects their outcomes.
  while (!dist.others_done()) {
    dist.serve(plan.runs, next, true);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!dist.root()) {
    dist.finish(plan.runs, mine);
    return dist.exit_code(0);
  }
  {
    const auto [ended, failed_there] = dist.collect(plan.runs);
    finished += ended;
    failed += failed_there;
  }
  for (auto& r : plan.runs)  // taken but stopped by a signal before it was started: still to run
    if (r.status == PlannedRun::Status::running) r.status = PlannedRun::Status::pending;
  if (task_mode) {
    // This task's runs only; sweep.json stays the manifest (tasks run at once and never write it).
    auto j = sweep_doc();
    nlohmann::json mine_j = nlohmann::json::array();
    for (std::size_t k = 0; k < plan.runs.size(); ++k)
      if (dist.in_chunk(k)) mine_j.push_back(j["runs"][k]);
    j["runs"] = mine_j;
    j["array_task"] = opt.array_task;
    j["array_tasks"] = opt.array_tasks;
    fs::create_directories(root / "slurm");
    io::write_text_atomic(root / "slurm" / fmt::format("task-{}.json", opt.array_task), j.dump(2) + "\n");
  } else {
    io::write_text_atomic(sj, sweep_doc().dump(2) + "\n");
  }

  std::vector<std::string> failed_runs;
  for (const auto& r : plan.runs)
    if (r.status == PlannedRun::Status::failed) failed_runs.push_back(r.rel);
  if (stopped()) {
    std::fprintf(stderr, "crackle sweep: interrupted; %zu/%zu runs complete. Run the same command again to resume.\n",
                 n_skip + finished - failed, n_total);
    return dist.exit_code(130);
  }
  if (!opt.quiet)
    std::printf("crackle sweep: %zu runs in %s: %zu done, %zu skipped (complete), %zu failed; %s\n", n_total,
                fmt_duration(elapsed()).c_str(), finished - failed, n_skip, failed, (root / "sweep.json").c_str());
  if (!failed_runs.empty()) {
    std::string list;
    for (const auto& f : failed_runs) list += "\n  " + (root / f).string() + "  (log: " + (root / f).string() + ".log)";
    std::fprintf(stderr, "crackle sweep: error: %zu run(s) failed:%s\n", failed_runs.size(), list.c_str());
    return dist.exit_code(1);
  }
  return dist.exit_code(0);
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
       sub.add_flag("--slurm", opt->slurm,
                    "write DIR/sweep.json and a SLURM job array DIR/slurm/array.sh (submit it with sbatch) instead of running");
       sub.add_option("--slurm-tasks", opt->slurm_tasks, "array tasks (0: one per run to do, at most 1000)")->capture_default_str();
       sub.add_option("--slurm-cpus", opt->slurm_cpus, "cores per array task, the runs' run.threads")->capture_default_str();
       sub.add_option("--slurm-time", opt->slurm_time, "time limit per task (#SBATCH --time)")->capture_default_str();
       sub.add_option("--slurm-option", opt->slurm_options, "an extra #SBATCH line, e.g. --slurm-option '--partition=short'")
           ->take_all();
       sub.add_option("--array-task", opt->array_task,
                      "run only the chunk of this SLURM array task (the runs of index % --array-tasks == K); the entry "
                      "point of DIR/slurm/array.sh");
       sub.add_option("--array-tasks", opt->array_tasks, "the number of array tasks the sweep is split into");
       return std::function<int()>([opt] { return cmd_sweep(*opt); });
     }}};

}  // namespace
}  // namespace crackle::app
