#include "analysis/pipeline/run_data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "analysis/events_io.hpp"
#include "analysis/force_peak.hpp"
#include "analysis/pipeline/strata.hpp"
#include "scene/scene.hpp"

namespace crackle::pipeline {

namespace fs = std::filesystem;
namespace an = crackle::analysis;
using nlohmann::json;

namespace {

// ------------------------------------------------------------------------------------------
// Per-run reduction.

std::string scene_signature(scene::SceneDef d) {
  d.breaking.seed = 0;
  d.specimen.seed = 0;
  d.breaking.m = 1.0;
  d.run.name = "run";
  d.run.threads = 0;
  d.run.progress_every = 0;
  d.output = scene::OutputDef{};
  d.render = scene::RenderDef{};
  d.source.clear();
  return scene::to_toml(d);
}

/// Heights of ranks 0..N−1 from the breaks (every rank breaks once in a complete run); a rank
/// that never broke gets the interpolation of its neighbours, and the result is made increasing.
std::vector<double> rank_heights(const std::vector<model::BreakEvent>& ev, std::size_t N, double L_c) {
  std::vector<double> h(N, kNaN);
  for (const auto& e : ev)
    if (e.rank < N) h[e.rank] = e.y;
  for (std::size_t i = 0; i < N; ++i) {
    if (std::isfinite(h[i])) continue;
    std::size_t lo = i, hi = i;
    while (lo > 0 && !std::isfinite(h[lo])) --lo;
    while (hi + 1 < N && !std::isfinite(h[hi])) ++hi;
    const double ylo = std::isfinite(h[lo]) ? h[lo] : 0.0, yhi = std::isfinite(h[hi]) ? h[hi] : L_c;
    const double ilo = std::isfinite(h[lo]) ? static_cast<double>(lo) : -1.0;
    const double ihi = std::isfinite(h[hi]) ? static_cast<double>(hi) : static_cast<double>(N);
    h[i] = ylo + (yhi - ylo) * (static_cast<double>(i) - ilo) / (ihi - ilo);
  }
  for (std::size_t i = 1; i < N; ++i) h[i] = std::max(h[i], h[i - 1] + 1e-9);
  return h;
}

json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error(p.string() + ": cannot read");
  json j;
  in >> j;
  return j;
}

}  // namespace

std::string limit_of_lambda_eps(double lambda_eps) { return lambda_eps < 1.0 ? "stretching" : "bending"; }

std::vector<fs::path> find_run_dirs(const fs::path& root, const fs::path& exclude) {
  auto is_run = [](const fs::path& d) {
    return fs::exists(d / "summary.json") && fs::exists(d / "scene.toml") && fs::exists(d / "events.csv") &&
           fs::exists(d / "force.csv");
  };
  std::vector<fs::path> out;
  if (!fs::is_directory(root)) throw std::runtime_error(root.string() + ": not a folder");
  std::error_code ec;
  const fs::path ex = exclude.empty() ? fs::path() : fs::weakly_canonical(exclude, ec);
  const fs::path root_name = root.filename().empty() ? root.parent_path().filename() : root.filename();
  if (root_name.string().ends_with(".partial"))
    throw std::runtime_error(fmt::format(
        "{}: an incomplete run (a run is renamed from DIR.partial to DIR only when it finishes; this one was "
        "interrupted, failed or killed{}): not counted. Run it again, or analyze the folder of complete runs",
        root.string(), fs::exists(root / "summary.json") ? "" : ", and has no summary.json"));
  if (is_run(root)) return {root};
  std::size_t incomplete = 0;
  fs::path first_incomplete;
  for (auto it = fs::recursive_directory_iterator(root, fs::directory_options::skip_permission_denied);
       it != fs::recursive_directory_iterator(); ++it) {
    if (!it->is_directory()) continue;
    const fs::path p = it->path();
    const std::string name = p.filename().string();
    if (name.size() > 8 && name.ends_with(".partial")) {
      if (incomplete++ == 0) first_incomplete = p;
      it.disable_recursion_pending();
      continue;
    }
    if (!ex.empty() && fs::weakly_canonical(p, ec) == ex) {
      it.disable_recursion_pending();
      continue;
    }
    if (is_run(p)) {
      out.push_back(p);
      it.disable_recursion_pending();
    }
  }
  if (incomplete > 0)
    std::fprintf(stderr, "crackle analyze: note: %zu incomplete run(s) not counted (DIR.partial: interrupted, failed or killed), e.g. %s\n",
                 incomplete, first_incomplete.c_str());
  std::sort(out.begin(), out.end());
  return out;
}

RunData load_run(const fs::path& dir, const fs::path& root, std::size_t curve_points, double t_corr, double peak_drop,
                 double peak_avalanche) {
  RunData r;
  r.dir = dir;
  r.rel = fs::relative(dir, root).generic_string();
  if (r.rel.empty() || r.rel == ".") r.rel = dir.filename().string();
  const scene::SceneDef def = scene::load_scene(dir / "scene.toml");
  r.limit = limit_of_lambda_eps(def.breaking.lambda_eps);
  r.m = def.breaking.m;
  r.seed = def.breaking.seed;
  r.specimen_seed = def.specimen.seed;
  r.signature = scene_signature(def);
  r.v0 = def.plates.speed;
  r.scheme = def.integrator.scheme;
  r.driving = def.plates.driving;
  r.L = def.specimen.length;
  r.L_c = def.specimen.height;
  const json s = read_json(dir / "summary.json");
  if (!s.contains("specimen") || !s["specimen"].contains("breakable_beams") || !s.contains("dt"))
    throw std::runtime_error((dir / "summary.json").string() + ": no specimen.breakable_beams or dt");
  r.N = s["specimen"]["breakable_beams"].get<std::size_t>();
  if (s["specimen"].contains("L_c")) r.L_c = s["specimen"]["L_c"].get<double>();
  if (s["specimen"].contains("L")) r.L = s["specimen"]["L"].get<double>();
  r.dt = s["dt"].get<double>();
  r.steps = s.value("steps", std::uint64_t{0});
  r.multi_break_steps_summary = s.contains("multi_break_steps") ? s["multi_break_steps"].get<long>() : -1;
  r.t_corr = t_corr > 0.0 ? t_corr : def.analysis.t_corr > 0.0 ? def.analysis.t_corr : def.analysis.t_corr_steps * r.dt;
  if (r.N == 0) throw std::runtime_error(dir.string() + ": no weak-line beams");

  const auto ev = an::time_ordered(an::read_events_csv((dir / "events.csv").string()));
  r.breaks = ev.size();
  r.t_tot = ev.empty() ? 0.0 : ev.back().t;
  for (std::size_t i = 0; i < ev.size();) {
    std::size_t j = i;
    while (j < ev.size() && ev[j].step == ev[i].step) ++j;
    ++r.break_steps;
    if (j - i > 1) {
      ++r.multi_break_steps;
      r.breaks_in_multi_steps += static_cast<long>(j - i);
    }
    i = j;
  }
  const auto bursts = an::find_bursts(ev, r.t_corr);
  const auto keep = an::coherence_mask(bursts, def.analysis.coherence, 1.0);
  r.bursts = bursts.size();
  r.bursts_removed = static_cast<std::size_t>(std::count(keep.begin(), keep.end(), false));
  r.sizes = an::burst_sizes(bursts, keep);
  r.sizes_all = an::burst_sizes(bursts);
  r.waiting = an::waiting_times(bursts, an::WaitingRule::end_to_start);
  r.waiting_ss = an::waiting_times(bursts, an::WaitingRule::start_to_start);
  r.waiting_filtered = an::waiting_times(bursts, an::WaitingRule::end_to_start, keep);
  r.series = an::burst_time_series(bursts, keep);

  const auto force = an::read_force_csv((dir / "force.csv").string());
  {
    const auto av = an::quasi_static_avalanches(force, ev);
    for (std::size_t k = 0; k < av.size(); ++k) {
      r.avalanches.push_back(static_cast<std::int64_t>(av[k].breaks));
      // The time the plate, at the loading clock's speed v0, takes from one avalanche's break
      // point to the next: the waiting time of the v0 → 0 limit (docs/analysis.md).
      if (k > 0 && r.v0 > 0.0) r.waiting_load.push_back((av[k].deflection - av[k - 1].deflection) / r.v0);
    }
  }
  if (force.size() > 2) {
    const auto peak = an::run_force_peak(force, ev, r.N, static_cast<std::size_t>(def.analysis.smooth_window),
                                         peak_drop > 0.0 ? peak_drop : def.analysis.peak_drop,
                                         peak_avalanche >= 0.0 ? peak_avalanche : def.analysis.peak_avalanche);
    r.has_peak = true;
    r.t_peak = peak.t;
    r.F_peak = peak.force;
    r.D = an::damage_at(ev, peak.t, r.N);
    std::vector<double> f;
    for (const auto& x : force) f.push_back(x.f_elastic);
    const auto sm = an::moving_average(f, peak.window);
    r.F_max_raw = *std::max_element(f.begin(), f.end());
    const std::size_t stride = std::max<std::size_t>(1, (force.size() + curve_points - 1) / std::max<std::size_t>(1, curve_points));
    for (std::size_t i = 0; i < force.size(); i += stride) {
      r.force_t.push_back(force[i].t);
      r.force_f.push_back(f[i]);
      r.force_smooth.push_back(sm[i]);
    }
  }

  an::CrackTipOptions co;
  co.n_beams = r.N;
  co.heights = rank_heights(ev, r.N, r.L_c);
  co.L_c = r.L_c;
  co.window_lo = def.analysis.nucl_window_lo;
  co.window_hi = def.analysis.nucl_window_hi;
  co.profile_at = 0.5;
  const auto hist = an::replay_crack(ev, co);
  r.ctj = hist.jump_lengths();
  r.nucl = hist.nucleation_lengths(false);
  r.nucl_tip = hist.nucleation_lengths(true);
  r.profile = hist.profile;
  if (r.profile.taken)
    for (std::size_t i = r.profile.broken.size(); i-- > 0;)
      if (r.profile.broken[i]) {
        r.fpz_at_profile = static_cast<double>(i + 1);
        break;
      }
  return r;
}

}  // namespace crackle::pipeline
