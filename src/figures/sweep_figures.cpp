#include "figures/sweep_figures.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "analysis/pipeline/run_data.hpp"
#include "ensemble/process_pool.hpp"
#include "figures/scripts.hpp"
#include "io/output_dir.hpp"
#include "scene/scene.hpp"

namespace crackle::figures {
namespace fs = std::filesystem;

namespace {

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

/// Runs `args` (args[0] a file name, not looked up on PATH) with extra environment `env`, its
/// stdout and stderr in LOGDIR/TAG.out and .err; a child that cannot start exits 127.
Proc run_process(const std::vector<std::string>& args, const fs::path& logdir, const std::string& tag,
                 const std::vector<std::string>& env) {
  const fs::path fo = logdir / (tag + ".out"), fe = logdir / (tag + ".err");
  Proc p;
  try {
    p.code = ensemble::wait_exit(ensemble::spawn(args[0], args, fo, {fe, env, false}));
  } catch (const std::runtime_error& e) {
    p.code = 127;
    p.err = e.what();
    return p;
  }
  p.out = slurp(fo);
  p.err = slurp(fe);
  return p;
}

}  // namespace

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

FiguresResult draw_sweep_figures(const FiguresOptions& opt) {
  const fs::path root(opt.dir);
  if (!fs::is_directory(root)) throw std::runtime_error(fmt::format("{}: not a folder", opt.dir));
  FiguresResult res;
  fs::path& analysis = res.analysis;
  if (!opt.analysis.empty()) analysis = opt.analysis;
  else if (fs::exists(root / "analysis.json")) analysis = root;
  else analysis = root / "analysis";
  res.figdir = opt.out.empty() ? root / "figures" : fs::path(opt.out);
  const fs::path& figdir = res.figdir;
  const fs::path scripts = find_figure_scripts("common.py", opt.scripts);
  const std::string python = python_interpreter(opt.python);

  if (opt.reanalyze || !fs::exists(analysis / "analysis.json")) {
    if (analysis == root) throw std::runtime_error("figures: --reanalyze needs the sweep folder, not an analysis folder");
    if (!opt.pipe.quiet) std::fprintf(stderr, "crackle figures: analysing %s first -> %s\n", root.c_str(), analysis.c_str());
    std::vector<pipeline::RunData> runs;
    for (const auto& d : pipeline::find_run_dirs(root, analysis)) runs.push_back(pipeline::load_run(d, root, opt.pipe.curve_points, opt.pipe.t_corr, opt.pipe.peak_drop, opt.pipe.peak_avalanche));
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
  res.scripts = list.size();

  for (const auto& s : list) {
    const std::string tag = s.stem().string();
    const Proc p = run_process({python, s.string(), analysis.string(), figdir.string()}, logdir, tag, env);
    if (p.code != 0) {
      res.failures.push_back(fmt::format("{} (exit {}):\n{}", s.filename().string(), p.code, p.err));
      continue;
    }
    std::istringstream ls(p.out);
    for (std::string f; ls >> f;) res.produced.push_back(f);
    if (!opt.pipe.quiet && !p.err.empty()) std::fprintf(stderr, "%s: %s", s.filename().c_str(), p.err.c_str());
  }
  fs::remove_all(logdir);

  const fs::path frames_root = opt.frames.empty() ? root : fs::path(opt.frames);
  for (const auto& [limit, frame] : latest_frames(frames_root)) {
    const std::string name = "snapshot_" + limit + ".png";
    fs::copy_file(frame, figdir / name, fs::copy_options::overwrite_existing);
    res.produced.push_back(name);
    if (!opt.pipe.quiet) std::fprintf(stderr, "crackle figures: %s <- %s\n", name.c_str(), frame.c_str());
  }
  if (!opt.validation.empty()) {
    const fs::path v(opt.validation);
    if (v.has_parent_path()) fs::create_directories(v.parent_path());
    io::write_text_atomic(v, pipeline::validation_markdown(aj));
  }
  return res;
}

}  // namespace crackle::figures
