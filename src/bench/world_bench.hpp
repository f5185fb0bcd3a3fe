// The throughput of the World (issue 19: moved from src/app/cmd_bench.cpp, what `crackle bench`
// measures): particle-steps per second on generated bars of a given number of polygons, on one or
// more threads, with the share of each phase of the step. The numbers and how to read them are in
// docs/performance.md.
//
// Each case is a bar L = 2 L_c of about N polygons (vectorizable lattice, a = 1) under the
// default scene — Gear, beams with Kelvin–Voigt damping, contacts between unbonded and bonded
// pairs with damping and friction, three plates, breaking — plus any --set overrides. So
// that the contact work is that of a loaded, vibrating bar and not of a bar at rest (where
// every bonded pair touches with zero overlap), every polygon starts with a small random
// velocity (thermal, deterministic), which keeps about half the bonded pairs in overlap,
// as in a fracture run. The timed steps follow `warmup` untimed steps.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "model/specimen.hpp"
#include "physics/world.hpp"
#include "scene/scene.hpp"

namespace crackle::bench {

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

/// The base scene of the cases: opt.scene (or the built-in defaults) with opt.set. Throws
/// scene::SceneError.
scene::SceneDef base_scene(const BenchOptions& opt);

/// `base` resized to a bar L = 2 L_c of about n polygons of its cell size.
scene::SceneDef bar_of_size(const scene::SceneDef& base, std::int64_t n);

/// One timed case: `def` on `threads` threads after opt.warmup steps, for opt.steps steps or at
/// least opt.seconds. Throws std::runtime_error when the run becomes unstable.
CaseResult run_case(const model::Specimen& sp, scene::SceneDef def, std::int64_t threads, const BenchOptions& opt);

/// Every case, sizes outermost, each the best (highest rate) of opt.repeat; `on_case` gets each
/// as it is done.
std::vector<CaseResult> run_bench(const scene::SceneDef& base, const BenchOptions& opt,
                                  const std::function<void(const CaseResult&)>& on_case = {});

/// Against the targets of issue 3: the speed-up on 2 threads per size, and per thread count how
/// much the cost per particle-step varies over the sizes (max/min), in wall and in CPU time.
struct Summary {
  struct Speedup {
    std::size_t grains = 0;
    double wall = 0.0;  ///< rate on 2 threads / rate on 1
  };
  struct Flatness {
    std::int64_t threads = 0;
    double wall = 0.0, cpu = 0.0;  ///< max/min over the sizes of the cost per particle-step
  };
  std::vector<Speedup> speedups;    ///< sizes with both 1 and 2 threads, ascending
  std::vector<Flatness> flatness;   ///< in the order of `threads`, those with a case
};
Summary summarize(const std::vector<CaseResult>& cases, const std::vector<std::int64_t>& threads);

/// The cases as CSV: polygons, threads, steps, wall_s, cpu_s, particle_steps_per_s,
/// overlaps_per_step and s_<phase> per phase. Throws std::runtime_error when it cannot be written.
void write_csv(const std::string& path, const std::vector<CaseResult>& cases);

}  // namespace crackle::bench
