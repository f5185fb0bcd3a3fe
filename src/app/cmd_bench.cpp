// crackle bench: throughput of the World (particle-steps per second) on generated bars of a
// given number of polygons, on one or more threads, with the share of each phase of the step.
// The numbers and how to read them are in docs/performance.md; the cases (a bar L = 2 L_c of
// about N polygons under the default scene plus --set, with small random initial velocities so
// that the contacts work as in a fracture run) are bench::run_bench (src/bench/world_bench.cpp).
// This file parses the options and prints the table, row by row as the cases end.
#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <string>

#include "app/commands.hpp"
#include "bench/world_bench.hpp"

namespace crackle::app {
namespace {

void print_row(const bench::CaseResult& b) {
  double total = 0.0;
  for (const auto& p : b.phases) total += p.seconds;
  std::string shares;
  for (const auto& p : b.phases)
    if (p.seconds > 0.005 * total) shares += fmt::format(" {} {:.0f}%", p.name, 100.0 * p.seconds / total);
  const double ng = static_cast<double>(b.grains);
  std::printf("%9zu %7lld %7llu %8.3f %11.4g %9.1f %9.1f %8.2f %4.2f/%4.2f/%4.2f %s\n", b.grains,
              static_cast<long long>(b.threads), static_cast<unsigned long long>(b.steps), b.wall, b.rate(),
              1e9 / b.rate(), 1e9 * b.cpu / static_cast<double>(b.steps * b.grains), b.cpu / b.wall,
              b.contacts_per_step / ng, static_cast<double>(b.neighbour_pairs) / ng, static_cast<double>(b.pairs) / ng,
              shares.c_str());
  std::fflush(stdout);
}

int cmd_bench(const bench::BenchOptions& opt) {
  const scene::SceneDef base = bench::base_scene(opt);
  std::printf("%9s %7s %7s %8s %11s %9s %9s %8s %14s  %s\n", "polygons", "threads", "steps", "wall/s",
              "p-steps/s", "ns/p-step", "cpu-ns/ps", "cpu/wall", "ovl/nbr/pairs", "phase shares of the step");
  const auto cases = bench::run_bench(base, opt, print_row);
  // Summary against the targets of issue 3: speed-up on 2 threads, flatness of the cost.
  const bench::Summary s = bench::summarize(cases, opt.threads);
  std::printf("\n");
  for (const auto& x : s.speedups) std::printf("%zu polygons: speed-up on 2 threads %.2f (wall)\n", x.grains, x.wall);
  for (const auto& f : s.flatness)
    std::printf("%lld thread(s): cost per particle-step varies by %.2f× over the sizes (wall), %.2f× (CPU time)\n",
                static_cast<long long>(f.threads), f.wall, f.cpu);
  if (!opt.csv.empty()) bench::write_csv(opt.csv, cases);
  return 0;
}

const RegisterCommand reg_bench{
    {"bench", "measure throughput (particle-steps/s) on generated bars, per thread count and phase", 60,
     [](CLI::App& sub) {
       auto opt = std::make_shared<bench::BenchOptions>();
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
