#include "bench/world_bench.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <limits>
#include <map>
#include <stdexcept>

#include "model/build.hpp"

namespace crackle::bench {
namespace {

/// splitmix64: a portable, seeded stream of uniform numbers in [-1, 1).
double noise(std::uint64_t k) {
  std::uint64_t z = k + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return 2.0 * static_cast<double>(z >> 11) * 0x1.0p-53 - 1.0;
}

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

scene::SceneDef base_scene(const BenchOptions& opt) {
  return opt.scene.empty() ? scene::parse_scene("", "bench", opt.set) : scene::load_scene(opt.scene, opt.set);
}

scene::SceneDef bar_of_size(const scene::SceneDef& base, std::int64_t n) {
  scene::SceneDef def = base;
  const double h = std::round(std::sqrt(static_cast<double>(n) / 2.0) / def.specimen.cell_size) * def.specimen.cell_size;
  def.specimen.height = h;
  def.specimen.length = std::round(static_cast<double>(n) / h / def.specimen.cell_size) * def.specimen.cell_size;
  return def;
}

CaseResult run_case(const model::Specimen& sp, scene::SceneDef def, std::int64_t threads, const BenchOptions& opt) {
  def.run.threads = threads;
  def.run.stop_when_broken = false;
  def.run.max_steps = std::numeric_limits<std::int64_t>::max() / 2;
  physics::World w(sp, def);
  for (std::size_t g = 0; g < sp.grains.size(); ++g) {
    const double a = opt.thermal;
    w.set_grain_state(g, sp.grains[g].centroid, 0.0, {a * noise(3 * g), a * noise(3 * g + 1)},
                      a * noise(3 * g + 2) / std::sqrt(sp.grains[g].inertia / sp.grains[g].mass));
  }
  for (std::int64_t k = 0; k < opt.warmup && !w.finished(); ++k) w.step();
  const auto ph0 = w.phase_times();
  const auto ev0 = w.contact_stats().evaluated;
  const std::uint64_t s0 = w.step_count();
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = process_cpu_seconds();
  double el = 0.0;
  if (opt.steps > 0) {
    for (std::int64_t k = 0; k < opt.steps && !w.finished(); ++k) w.step();
    el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  while (opt.steps <= 0 && !w.finished() && (el < opt.seconds || w.step_count() - s0 < 20)) {
    for (int k = 0; k < 10 && !w.finished(); ++k) w.step();
    el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  if (w.unstable()) throw std::runtime_error("bench: the run became unstable: " + w.reason());
  CaseResult r;
  r.grains = sp.grains.size();
  r.threads = threads;
  r.steps = w.step_count() - s0;
  r.wall = el;
  r.cpu = process_cpu_seconds() - c0;
  r.contacts_per_step = static_cast<double>(w.contact_stats().evaluated - ev0) / static_cast<double>(r.steps);
  r.pairs = w.contact_stats().pairs;
  r.neighbour_pairs = w.contact_stats().neighbour_pairs;
  r.phases = w.phase_times();
  for (std::size_t p = 0; p < r.phases.size(); ++p) r.phases[p].seconds -= ph0[p].seconds;
  return r;
}

std::vector<CaseResult> run_bench(const scene::SceneDef& base, const BenchOptions& opt,
                                  const std::function<void(const CaseResult&)>& on_case) {
  std::vector<CaseResult> best;
  for (const auto n : opt.sizes) {
    const scene::SceneDef def = bar_of_size(base, n);
    const model::Specimen sp = model::build_specimen(def);
    for (const auto th : opt.threads) {
      CaseResult b;
      for (std::int64_t r = 0; r < std::max<std::int64_t>(1, opt.repeat); ++r) {
        CaseResult c = run_case(sp, def, th, opt);
        if (b.steps == 0 || c.rate() > b.rate()) b = c;
      }
      if (on_case) on_case(b);
      best.push_back(b);
    }
  }
  return best;
}

Summary summarize(const std::vector<CaseResult>& cases, const std::vector<std::int64_t>& threads) {
  // On a shared machine wall time includes time the process was not running; with one thread
  // the process CPU time is the steadier measure, so both are given.
  std::map<std::size_t, std::map<std::int64_t, const CaseResult*>> by_size;
  for (const auto& b : cases) by_size[b.grains][b.threads] = &b;
  Summary s;
  for (const auto& [n, by] : by_size)
    if (by.count(1) && by.count(2)) s.speedups.push_back({n, by.at(2)->rate() / by.at(1)->rate()});
  for (const auto th : threads) {
    double lo = 0, hi = 0, clo = 0, chi = 0;
    for (const auto& [n, by] : by_size) {
      if (!by.count(th)) continue;
      const CaseResult& r = *by.at(th);
      const double c = 1.0 / r.rate(), cc = r.cpu / static_cast<double>(r.steps * r.grains);
      lo = lo == 0 ? c : std::min(lo, c);
      hi = std::max(hi, c);
      clo = clo == 0 ? cc : std::min(clo, cc);
      chi = std::max(chi, cc);
    }
    if (lo > 0) s.flatness.push_back({th, hi / lo, chi / clo});
  }
  return s;
}

void write_csv(const std::string& path, const std::vector<CaseResult>& cases) {
  std::ofstream out(path);
  out << "polygons,threads,steps,wall_s,cpu_s,particle_steps_per_s,overlaps_per_step";
  if (!cases.empty())
    for (const auto& p : cases.front().phases) out << ",s_" << p.name;
  out << "\n";
  for (const auto& b : cases) {
    out << fmt::format("{},{},{},{:.6g},{:.6g},{:.6g},{:.6g}", b.grains, b.threads, b.steps, b.wall, b.cpu, b.rate(),
                       b.contacts_per_step);
    for (const auto& p : b.phases) out << fmt::format(",{:.6g}", p.seconds);
    out << "\n";
  }
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace crackle::bench
