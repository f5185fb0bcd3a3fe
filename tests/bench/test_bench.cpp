// The World's throughput bench (src/bench, what `crackle bench` prints): a bar of the requested
// size, a case with exactly the steps asked for and its phase times, the best of the repeats per
// size and thread count, the summary against issue 3's targets and the CSV.
#include <gtest/gtest.h>

#include "test_files.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "bench/world_bench.hpp"

namespace fs = std::filesystem;
using namespace crackle::bench;

TEST(Bench, ASmallBarTimesExactlyTheStepsAskedForOnEachThreadCount) {
  BenchOptions o;
  o.sizes = {120};
  o.threads = {1, 2};
  o.steps = 5;
  o.warmup = 2;
  o.repeat = 2;
  const auto base = base_scene(o);
  const auto bar = bar_of_size(base, 120);
  EXPECT_NEAR(bar.specimen.length / bar.specimen.height, 2.0, 0.5) << "L = 2 L_c";
  std::size_t seen = 0;
  const auto cases = run_bench(base, o, [&](const CaseResult&) { ++seen; });
  ASSERT_EQ(cases.size(), 2U);
  EXPECT_EQ(seen, 2U) << "every case is reported as it ends";
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const auto& c = cases[k];
    EXPECT_EQ(c.threads, o.threads[k]);
    EXPECT_EQ(c.steps, 5U);
    EXPECT_GT(c.grains, 60U);
    EXPECT_LT(c.grains, 240U);
    EXPECT_TRUE(std::isfinite(c.rate()) && c.rate() > 0.0);
    EXPECT_FALSE(c.phases.empty());
  }
  const auto d = crackle::test::fresh_dir("crackle_bench_", "csv");
  write_csv((d / "b.csv").string(), cases);
  std::istringstream csv(crackle::test::slurp(d / "b.csv"));
  std::string header, row;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("polygons,threads,steps,wall_s,cpu_s,particle_steps_per_s,overlaps_per_step,s_", 0), 0U) << header;
  std::getline(csv, row);
  EXPECT_EQ(row.rfind(std::to_string(cases[0].grains) + ",1,5,", 0), 0U) << row;
  EXPECT_THROW(write_csv((d / "no" / "such" / "b.csv").string(), cases), std::runtime_error);
}

TEST(Bench, SummarySpeedUpOnTwoThreadsAndFlatnessOverSizes) {
  auto c = [](std::size_t grains, std::int64_t threads, double wall, double cpu) {
    return CaseResult{.grains = grains, .threads = threads, .steps = 100, .wall = wall, .cpu = cpu, .phases = {}};
  };
  // 1000 grains: 1 s on one thread, 0.5 s on two; 4000 grains: 6 s (1.5× the cost per particle-step).
  const Summary s = summarize({c(1000, 1, 1.0, 1.0), c(1000, 2, 0.5, 1.0), c(4000, 1, 6.0, 4.0)}, {1, 2});
  ASSERT_EQ(s.speedups.size(), 1U);
  EXPECT_EQ(s.speedups[0].grains, 1000U);
  EXPECT_NEAR(s.speedups[0].wall, 2.0, 1e-12);
  ASSERT_EQ(s.flatness.size(), 2U);
  EXPECT_EQ(s.flatness[0].threads, 1);
  EXPECT_NEAR(s.flatness[0].wall, 1.5, 1e-12);
  EXPECT_NEAR(s.flatness[0].cpu, 1.0, 1e-12);
  EXPECT_EQ(s.flatness[1].threads, 2);
  EXPECT_DOUBLE_EQ(s.flatness[1].wall, 1.0) << "one size only";
}
