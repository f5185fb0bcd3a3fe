// crackle bench: throughput of the World (particle-steps per second) on generated bars of a
// given number of polygons, on one or more threads, with the share of each phase of the step.
// The numbers and how to read them are in docs/performance.md.
//
// Each case is a bar L = 2 L_c of about N polygons (vectorizable lattice, a = 1) under the
// default scene — Gear, beams with Kelvin–Voigt damping, contacts between unbonded and bonded
// pairs with damping and friction, three plates, breaking — plus any --set overrides. So
// that the contact work is that of a loaded, vibrating bar and not of a bar at rest (where
// every bonded pair touches with zero overlap), every polygon starts with a small random
// velocity (--thermal, deterministic), which keeps about half the bonded pairs in overlap,
// as in a fracture run. The timed steps follow --warmup untimed steps.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "model/build.hpp"
#include "physics/world.hpp"
#include "scene/scene.hpp"

namespace crackle::app {
namespace {

struct BenchOptions {
  std::vector<std::int64_t> sizes{2500, 10000, 40000};
  std::vector<std::int64_t> threads{1, 2};
  std::string scene;            ///< base scene; empty = built-in defaults
  std::vector<std::string> set; ///< --set overrides on top of it
  double seconds = 2.0;         ///< least timed wall time per case
  std::int64_t steps = 0;       ///< if > 0: exactly this many timed steps (for callgrind)
  std::int64_t warmup = 300;    ///< untimed steps before timing
  std::int64_t repeat = 3;      ///< repetitions; the best is reported
  double thermal = 1e-3;        ///< amplitude of the random initial velocities [l_p/τ]
  std::string csv;              ///< also write the table here
};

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

struct CaseResult {
  std::size_t grains = 0;
  std::int64_t threads = 0;
  std::uint64_t steps = 0;
  double wall = 0.0, cpu = 0.0;
  double contacts_per_step = 0.0;  ///< overlap polygons computed per step
  std::uint64_t pairs = 0, neighbour_pairs = 0;  ///< candidate pairs at the end, of which neighbours
  std::vector<physics::PhaseTime> phases;
  [[nodiscard]] double rate() const { return static_cast<double>(steps * grains) / wall; }
};

CaseResult run_case(const model::Specimen& sp, scene::SceneDef def, std::int64_t threads,
                    const BenchOptions& opt) {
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

int cmd_bench(const BenchOptions& opt) {
  scene::SceneDef base = opt.scene.empty() ? scene::parse_scene("", "bench", opt.set)
                                           : scene::load_scene(opt.scene, opt.set);
  std::vector<CaseResult> best;
  std::printf("%9s %7s %7s %8s %11s %9s %9s %8s %14s  %s\n", "polygons", "threads", "steps", "wall/s",
              "p-steps/s", "ns/p-step", "cpu-ns/ps", "cpu/wall", "ovl/nbr/pairs", "phase shares of the step");
  for (const auto n : opt.sizes) {
    scene::SceneDef def = base;
    const double h = std::round(std::sqrt(static_cast<double>(n) / 2.0) / def.specimen.cell_size) * def.specimen.cell_size;
    def.specimen.height = h;
    def.specimen.length = std::round(static_cast<double>(n) / h / def.specimen.cell_size) * def.specimen.cell_size;
    const model::Specimen sp = model::build_specimen(def);
    for (const auto th : opt.threads) {
      CaseResult b;
      for (std::int64_t r = 0; r < std::max<std::int64_t>(1, opt.repeat); ++r) {
        CaseResult c = run_case(sp, def, th, opt);
        if (b.steps == 0 || c.rate() > b.rate()) b = c;
      }
      double total = 0.0;
      for (const auto& p : b.phases) total += p.seconds;
      std::string shares;
      for (const auto& p : b.phases)
        if (p.seconds > 0.005 * total) shares += fmt::format(" {} {:.0f}%", p.name, 100.0 * p.seconds / total);
      const double ng = static_cast<double>(b.grains);
      std::printf("%9zu %7lld %7llu %8.3f %11.4g %9.1f %9.1f %8.2f %4.2f/%4.2f/%4.2f %s\n", b.grains,
                  static_cast<long long>(th), static_cast<unsigned long long>(b.steps), b.wall, b.rate(), 1e9 / b.rate(),
                  1e9 * b.cpu / static_cast<double>(b.steps * b.grains), b.cpu / b.wall,
                  b.contacts_per_step / ng, static_cast<double>(b.neighbour_pairs) / ng, static_cast<double>(b.pairs) / ng,
                  shares.c_str());
      std::fflush(stdout);
      best.push_back(b);
    }
  }
  // Summary against the targets of issue 3: speed-up on 2 threads, flatness of the cost. On a
  // shared machine wall time includes time the process was not running; with one thread the
  // process CPU time is the steadier measure, so both are given.
  std::map<std::size_t, std::map<std::int64_t, const CaseResult*>> by_size;
  for (const auto& b : best) by_size[b.grains][b.threads] = &b;
  std::printf("\n");
  for (const auto& [n, by] : by_size)
    if (by.count(1) && by.count(2))
      std::printf("%zu polygons: speed-up on 2 threads %.2f (wall)\n", n, by.at(2)->rate() / by.at(1)->rate());
  for (const auto th : opt.threads) {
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
    if (lo > 0)
      std::printf("%lld thread(s): cost per particle-step varies by %.2f× over the sizes (wall), %.2f× (CPU time)\n",
                  static_cast<long long>(th), hi / lo, chi / clo);
  }
  if (!opt.csv.empty()) {
    std::ofstream out(opt.csv);
    out << "polygons,threads,steps,wall_s,cpu_s,particle_steps_per_s,overlaps_per_step";
    if (!best.empty())
      for (const auto& p : best.front().phases) out << ",s_" << p.name;
    out << "\n";
    for (const auto& b : best) {
      out << fmt::format("{},{},{},{:.6g},{:.6g},{:.6g},{:.6g}", b.grains, b.threads, b.steps, b.wall, b.cpu,
                         b.rate(), b.contacts_per_step);
      for (const auto& p : b.phases) out << fmt::format(",{:.6g}", p.seconds);
      out << "\n";
    }
    if (!out) throw std::runtime_error(opt.csv + ": write failed");
  }
  return 0;
}

const RegisterCommand reg_bench{
    {"bench", "measure throughput (particle-steps/s) on generated bars, per thread count and phase", 60,
     [](CLI::App& sub) {
       auto opt = std::make_shared<BenchOptions>();
       sub.add_option("--sizes", opt->sizes, "numbers of polygons of the bars")->capture_default_str();
       sub.add_option("--threads", opt->threads, "thread counts")->capture_default_str();
       sub.add_option("--scene", opt->scene, "base scene (default: built-in defaults)");
       sub.add_option("--set", opt->set, "override scene keys: --set section.key=value ...")->take_all();
       sub.add_option("--seconds", opt->seconds, "least timed wall time per case")->capture_default_str();
       sub.add_option("--steps", opt->steps, "exactly this many timed steps (0: time-based)")->capture_default_str();
       sub.add_option("--warmup", opt->warmup, "untimed steps before timing")->capture_default_str();
       sub.add_option("--repeat", opt->repeat, "repetitions per case (best reported)")->capture_default_str();
       sub.add_option("--thermal", opt->thermal, "random initial velocity amplitude [l_p/τ]")->capture_default_str();
       sub.add_option("--csv", opt->csv, "also write the results as CSV");
       return std::function<int()>([opt] { return cmd_bench(*opt); });
     }}};

}  // namespace
}  // namespace crackle::app
