// crackle figures DIR -o FIGDIR: every figure of the paper's results from the analysis of a
// sweep. The matplotlib scripts (src/figures/fig_*.py) only read DIR/analysis/*.csv|json and draw;
// if the analysis is missing (or --reanalyze) it is computed first, so one command turns a sweep
// into the figures (and, with --validation, the validation table). Rendered frames found under
// DIR (**/frames/*.png, from `crackle run` with [render]) give snapshot_<limit>.png.
#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "analysis/pipeline/pipeline.hpp"
#include "app/commands.hpp"
#include "app/figure_scripts.hpp"
#include "io/output_dir.hpp"
#include "scene/scene.hpp"

extern char** environ;

namespace crackle::app {
namespace {
namespace fs = std::filesystem;

struct FiguresOptions {
  std::string dir;
  std::string out;
  std::string analysis;
  std::string python;
  std::string scripts;
  std::string validation;
  std::string frames;
  bool reanalyze = false;
  pipeline::PipelineOptions pipe;
};

struct Proc {
  int code = 0;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Proc run_process(const std::vector<std::string>& args, const fs::path& logdir, const std::string& tag,
                 const std::vector<std::string>& extra_env) {
  std::vector<std::string> a = args;
  std::vector<char*> argv;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_s;
  for (char** e = environ; *e; ++e) {
    const std::string kv(*e);
    bool overridden = false;
    for (const auto& x : extra_env)
      if (kv.substr(0, kv.find('=') + 1) == x.substr(0, x.find('=') + 1)) overridden = true;
    if (!overridden) env_s.push_back(kv);
  }
  env_s.insert(env_s.end(), extra_env.begin(), extra_env.end());
  std::vector<char*> envp;
  for (auto& s : env_s) envp.push_back(s.data());
  envp.push_back(nullptr);
  const std::string fo = (logdir / (tag + ".out")).string(), fe = (logdir / (tag + ".err")).string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, fo.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, fe.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  Proc p;
  if (rc != 0) {
    p.code = 127;
    p.err = fmt::format("cannot start {}: {}", args[0], std::strerror(rc));
    return p;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) break;
  p.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  p.out = slurp(fo);
  p.err = slurp(fe);
  return p;
}

/// Latest rendered frame per limit: DIR/**/frames/*.png, the limit from the run's scene.toml.
std::map<std::string, fs::path> latest_frames(const fs::path& root) {
  std::map<std::string, std::pair<fs::file_time_type, fs::path>> best;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(root, fs::directory_options::skip_permission_denied, ec);
       it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) break;
    if (!it->is_regular_file() || it->path().extension() != ".png" || it->path().parent_path().filename() != "frames")
      continue;
    fs::path run = it->path().parent_path().parent_path();
    while (!run.empty() && run != root.parent_path() && !fs::exists(run / "scene.toml")) run = run.parent_path();
    if (!fs::exists(run / "scene.toml")) continue;
    std::string limit;
    try {
      limit = pipeline::limit_of_lambda_eps(scene::load_scene(run / "scene.toml").breaking.lambda_eps);
    } catch (const std::exception&) {
      continue;
    }
    const auto t = fs::last_write_time(it->path(), ec);
    auto& b = best[limit];
    if (b.second.empty() || t > b.first || (t == b.first && it->path() > b.second)) b = {t, it->path()};
  }
  std::map<std::string, fs::path> out;
  for (const auto& [k, v] : best) out[k] = v.second;
  return out;
}

int cmd_figures(const FiguresOptions& opt) {
  const fs::path root(opt.dir);
  if (!fs::is_directory(root)) throw std::runtime_error(fmt::format("{}: not a folder", opt.dir));
  fs::path analysis;
  if (!opt.analysis.empty()) analysis = opt.analysis;
  else if (fs::exists(root / "analysis.json")) analysis = root;
  else analysis = root / "analysis";
  const fs::path figdir = opt.out.empty() ? root / "figures" : fs::path(opt.out);
  const fs::path scripts = find_figure_scripts("common.py", opt.scripts);
  std::string python = opt.python;
  if (python.empty()) {
    const char* e = std::getenv("CRACKLE_PYTHON");
    python = (e && *e) ? e : "/usr/bin/python3";
  }

  if (opt.reanalyze || !fs::exists(analysis / "analysis.json")) {
    if (analysis == root) throw std::runtime_error("figures: --reanalyze needs the sweep folder, not an analysis folder");
    if (!opt.pipe.quiet) std::fprintf(stderr, "crackle figures: analysing %s first -> %s\n", root.c_str(), analysis.c_str());
    std::vector<pipeline::RunData> runs;
    for (const auto& d : pipeline::find_run_dirs(root, analysis)) runs.push_back(pipeline::load_run(d, root, opt.pipe.curve_points, opt.pipe.t_corr, opt.pipe.peak_drop));
    if (runs.empty()) throw std::runtime_error(fmt::format("{}: no analysis.json and no complete runs", root.string()));
    (void)pipeline::run_pipeline(runs, opt.pipe, analysis);
  }
  nlohmann::json aj;
  {
    std::ifstream in(analysis / "analysis.json");
    in >> aj;
  }

  fs::create_directories(figdir);
  const fs::path logdir = fs::temp_directory_path() / fmt::format("crackle-figures-{}", getpid());
  fs::create_directories(logdir);
  const std::vector<std::string> env{"MPLBACKEND=Agg", "PYTHONDONTWRITEBYTECODE=1",
                                     "MPLCONFIGDIR=" + (logdir / "mpl").string()};
  const Proc probe = run_process({python, "-c", "import matplotlib, numpy"}, logdir, "probe", env);
  if (probe.code != 0) {
    fs::remove_all(logdir);
    throw std::runtime_error(fmt::format("figures: {} cannot import matplotlib/numpy (Debian: apt-get install "
                                         "python3-matplotlib python3-numpy; or --python):\n{}",
                                         python, probe.err));
  }
  std::vector<fs::path> list;
  for (const auto& e : fs::directory_iterator(scripts))
    if (e.path().extension() == ".py" && e.path().filename().string().rfind("fig_", 0) == 0) list.push_back(e.path());
  std::sort(list.begin(), list.end());
  if (list.empty()) throw std::runtime_error(fmt::format("figures: no fig_*.py in {}", scripts.string()));

  std::vector<std::string> produced, failures;
  for (const auto& s : list) {
    const std::string tag = s.stem().string();
    const Proc p = run_process({python, s.string(), analysis.string(), figdir.string()}, logdir, tag, env);
    if (p.code != 0) {
      failures.push_back(fmt::format("{} (exit {}):\n{}", s.filename().string(), p.code, p.err));
      continue;
    }
    std::istringstream ls(p.out);
    for (std::string f; ls >> f;) produced.push_back(f);
    if (!opt.pipe.quiet && !p.err.empty()) std::fprintf(stderr, "%s: %s", s.filename().c_str(), p.err.c_str());
  }
  fs::remove_all(logdir);

  const fs::path frames_root = opt.frames.empty() ? root : fs::path(opt.frames);
  for (const auto& [limit, frame] : latest_frames(frames_root)) {
    const std::string name = "snapshot_" + limit + ".png";
    fs::copy_file(frame, figdir / name, fs::copy_options::overwrite_existing);
    produced.push_back(name);
    if (!opt.pipe.quiet) std::fprintf(stderr, "crackle figures: %s <- %s\n", name.c_str(), frame.c_str());
  }
  if (!opt.validation.empty()) {
    const fs::path v(opt.validation);
    if (v.has_parent_path()) fs::create_directories(v.parent_path());
    io::write_text_atomic(v, pipeline::validation_markdown(aj));
  }
  if (!failures.empty()) {
    for (const auto& f : failures) std::fprintf(stderr, "crackle figures: error: %s\n", f.c_str());
    std::fprintf(stderr, "crackle figures: error: %zu of %zu scripts failed\n", failures.size(), list.size());
    return 1;
  }
  if (!opt.pipe.quiet)
    std::printf("crackle figures: %zu files from %zu scripts in %s (analysis %s)\n", produced.size(), list.size(),
                figdir.c_str(), analysis.c_str());
  return 0;
}

const RegisterCommand reg_figures{
    {"figures", "draw every figure of the paper from the analysis of a sweep (PDF and PNG)", 50, [](CLI::App& sub) {
       auto opt = std::make_shared<FiguresOptions>();
       sub.add_option("dir", opt->dir, "sweep folder (analysed into DIR/analysis if not yet), or an analysis folder")
           ->required();
       sub.add_option("-o,--out", opt->out, "figure folder (default DIR/figures)");
       sub.add_option("--analysis", opt->analysis, "analysis folder (default DIR/analysis)");
       sub.add_option("--python", opt->python, "Python with matplotlib (default $CRACKLE_PYTHON or /usr/bin/python3)");
       sub.add_option("--scripts", opt->scripts, "folder of the fig_*.py scripts (default: found automatically)");
       sub.add_option("--validation", opt->validation, "also write the validation table (Markdown) here");
       sub.add_option("--frames", opt->frames, "where to look for rendered frames (**/frames/*.png; default DIR)");
       sub.add_flag("--reanalyze", opt->reanalyze, "run the analysis again even if DIR/analysis exists");
       sub.add_option("-B,--bootstrap", opt->pipe.bootstrap, "bootstrap replicates when analysing")->capture_default_str();
       sub.add_option("--t-corr", opt->pipe.t_corr, "burst correlation time [tau] for every run when analysing (0 = the runs' own)")
           ->capture_default_str()
           ->check(CLI::Range(0.0, 1e9));
       sub.add_option("--peak-drop", opt->pipe.peak_drop,
                      "force-peak drop rule for every run when analysing (0 = the runs' own analysis.peak_drop)")
           ->check(CLI::Range(0.0, 1.0));
       sub.add_flag("-q,--quiet", opt->pipe.quiet, "less output");
       return std::function<int()>([opt] { return cmd_figures(*opt); });
     }}};

}  // namespace
}  // namespace crackle::app
