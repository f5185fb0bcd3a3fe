// Synthetic run folders for the pipeline tests: what `crackle run` writes (scene.toml, events.csv,
// force.csv, summary.json), with burst sizes, waiting times and the damage at the force peak drawn
// from known laws, so the analysis has known answers.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "analysis/events_io.hpp"
#include "analysis/random.hpp"
#include "model/events.hpp"
#include "scene/scene.hpp"

namespace crackle::test {

namespace fs = std::filesystem;

/// The resolved scene text of a synthetic run (parsed and range-checked by the scene parser).
inline std::string scene_text(bool bending, double m, std::int64_t seed, double L, double Lc,
                              const std::string& extra = "") {
  const std::string text = fmt::format(
      "[run]\nname = \"synthetic\"\n[specimen]\nlength = {}\nheight = {}\n[breaking]\nlambda_eps = {}\n"
      "lambda_theta = {}\nm = {}\nseed = {}\n{}",
      L, Lc, bending ? 100.0 : 0.05, bending ? 1.0 : 100.0, m, seed, extra);
  return scene::to_toml(scene::parse_scene(text, "synthetic"));
}

/// Writes a complete run folder.
inline void write_run(const fs::path& dir, const std::string& scene_toml, const std::vector<model::BreakEvent>& ev,
                      const std::vector<model::ForceSample>& force, std::size_t N, double L, double Lc, double dt) {
  fs::create_directories(dir);
  std::ofstream(dir / "scene.toml") << scene_toml;
  analysis::write_events_csv((dir / "events.csv").string(), ev);
  analysis::write_force_csv((dir / "force.csv").string(), force);
  nlohmann::json s;
  s["specimen"] = {{"breakable_beams", N}, {"L", L}, {"L_c", Lc}, {"grains", 0}};
  s["dt"] = dt;
  s["steps"] = ev.empty() ? 0 : ev.back().step + 1;
  long multi = 0;
  for (std::size_t i = 1; i < ev.size(); ++i)
    if (ev[i].step == ev[i - 1].step && (i < 2 || ev[i - 2].step != ev[i].step)) ++multi;
  s["multi_break_steps"] = multi;
  s["t_tot"] = ev.empty() ? 0.0 : ev.back().t;
  std::ofstream(dir / "summary.json") << s.dump(2) << "\n";
}

/// A symmetric triangle F(t) on a uniform grid with its apex at t_peak (so any centred smoothing
/// keeps the peak there), from t = 0 to t_end.
inline std::vector<model::ForceSample> triangle_force(double t_peak, double t_end, double ds) {
  std::vector<model::ForceSample> f;
  const auto before = static_cast<long>(std::floor(t_peak / ds));
  const auto after = static_cast<long>(std::ceil((t_end - t_peak) / ds));
  for (long i = -before; i <= after; ++i) {
    model::ForceSample s;
    s.t = t_peak + static_cast<double>(i) * ds;
    s.step = static_cast<std::uint64_t>(std::max(0.0, std::round(s.t / 0.01)));
    s.f_elastic = 1.0 - 0.5 * std::abs(static_cast<double>(i)) / static_cast<double>(std::max(before, after));
    s.deflection = s.t * 1e-3;
    f.push_back(s);
  }
  return f;
}

struct SynthSpec {
  bool bending = false;
  double m = 2.0;
  std::int64_t seed = 1;
  std::size_t N = 600;                          ///< weak-line beams
  double tau = 1.3, b = 10.0, delta = 1.5;      ///< burst sizes ∝ Δ^−τ e^−(Δ/b)^δ on 1..N
  double tau_T = 1.8, b_T = 5.0;                ///< waiting times ∝ T^−τ_T e^−T/b_T on T > t_corr
  double D = 0.2;                               ///< damage at the force peak
  double dt = 0.01;                             ///< t_corr = 10 dt = 0.1
};

/// Bursts of contiguous ranks laid from the bottom up (coherent: h/Δ = L_c/N < 2), separated by
/// the drawn waiting times; breaks inside a burst 2 dt apart. Returns the events; `t_peak` gets
/// the time halfway between break k = round(D N) and break k + 1.
inline std::vector<model::BreakEvent> synthetic_events(const SynthSpec& s, double Lc, double& t_peak) {
  analysis::Rng rng(static_cast<std::uint64_t>(s.seed) * 7919 + static_cast<std::uint64_t>(s.m * 1000.0), 3);
  std::vector<double> w;
  for (std::size_t k = 1; k <= s.N; ++k) {
    const double kd = static_cast<double>(k);
    w.push_back(std::pow(kd, -s.tau) * std::exp(-std::pow(kd / s.b, s.delta)));
  }
  const analysis::DiscreteSampler sizes(1, w);
  const double t_corr = 10.0 * s.dt, xmin = t_corr + 1e-9;
  auto waiting = [&] {
    while (true) {
      const double x = xmin * std::pow(1.0 - rng.uniform(), -1.0 / (s.tau_T - 1.0));
      if (rng.uniform() < std::exp(-(x - xmin) / s.b_T)) return x;
    }
  };
  std::vector<model::BreakEvent> ev;
  double t = 1.0;
  std::uint32_t rank = 0;
  while (rank < s.N) {
    const auto n = std::min<std::int64_t>(sizes(rng), static_cast<std::int64_t>(s.N - rank));
    for (std::int64_t j = 0; j < n; ++j) {
      model::BreakEvent e;
      e.t = t;
      e.step = static_cast<std::uint64_t>(std::llround(t / s.dt));
      e.rank = rank;
      e.beam = rank + 100000;
      e.y = (static_cast<double>(rank) + 0.5) * Lc / static_cast<double>(s.N);
      e.eps = 0.05;
      ev.push_back(e);
      ++rank;
      if (j + 1 < n) t += 2.0 * s.dt;
    }
    t += waiting();
  }
  const auto k = static_cast<std::size_t>(std::max<long>(1, std::lround(s.D * static_cast<double>(s.N))));
  t_peak = 0.5 * (ev[k - 1].t + ev[std::min(k, ev.size() - 1)].t);
  return ev;
}

/// A complete synthetic run folder for `spec`.
inline void make_synthetic_run(const fs::path& dir, const SynthSpec& spec) {
  const double L = 40.0, Lc = static_cast<double>(spec.N) / 2.07;
  double t_peak = 0.0;
  const auto ev = synthetic_events(spec, Lc, t_peak);
  write_run(dir, scene_text(spec.bending, spec.m, spec.seed, L, Lc), ev,
            triangle_force(t_peak, ev.back().t + 1.0, 0.5), spec.N, L, Lc, spec.dt);
}

}  // namespace crackle::test
