// crackle sweep, analyze and figures through the executable: the expansion of sweep axes × seeds,
// resuming by skipping complete run folders, failures named in the exit, and the figures drawn
// from a small synthetic analysis (skipped when /usr/bin/python3 has no matplotlib).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "run_crackle.hpp"
#include "analysis/pipeline/synthetic_runs.hpp"

namespace fs = std::filesystem;

namespace {

using Result = ::crackle::test::CommandResult;
Result run(const std::string& args) { return ::crackle::test::run_crackle(args); }

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("crackle_sweep_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<std::string> lines_starting(const std::string& text, const std::string& prefix) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (l.rfind(prefix, 0) == 0) out.push_back(l);
  return out;
}

/// A bar small enough that a run takes a fraction of a second (stopped after a few steps).
const std::string kTiny = "specimen.length=12 specimen.height=5 plates.side=2 plates.support_inset=1 run.max_steps=30";

std::string demo() { return std::string(CRACKLE_SOURCE_DIR) + "/scenes/demo.toml"; }

}  // namespace

TEST(Sweep, ExpandsAxesTimesSeedsInOrder) {
  const auto d = temp_dir("expand");
  auto r = run("sweep " + demo() + " -o " + (d / "s").string() +
               " --set breaking.m=1,2,4 plates.speed=1e-3,2e-3 specimen.length=30 --seeds 1..2 --dry-run");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto runs = lines_starting(r.output, "run ");
  ASSERT_EQ(runs.size(), 12u) << r.output;  // 3 × 2 points × 2 seeds
  EXPECT_EQ(runs[0].substr(0, runs[0].find(' ', 4)), "run m=1/speed=1e-3/seed=1");
  EXPECT_EQ(runs[1].substr(0, runs[1].find(' ', 4)), "run m=1/speed=1e-3/seed=2");
  EXPECT_EQ(runs[2].substr(0, runs[2].find(' ', 4)), "run m=1/speed=2e-3/seed=1");
  EXPECT_EQ(runs[11].substr(0, runs[11].find(' ', 4)), "run m=4/speed=2e-3/seed=2");
  // Fixed keys, axis values and the seed reach every run; the structure is reused by default.
  EXPECT_NE(runs[3].find("specimen.length=30"), std::string::npos) << runs[3];
  EXPECT_NE(runs[3].find("breaking.m=1 "), std::string::npos) << runs[3];
  EXPECT_NE(runs[3].find("plates.speed=2e-3"), std::string::npos) << runs[3];
  EXPECT_NE(runs[3].find("breaking.seed=2"), std::string::npos) << runs[3];
  EXPECT_EQ(runs[3].find("specimen.seed"), std::string::npos) << runs[3];
  EXPECT_FALSE(fs::exists(d / "s")) << "a dry run creates nothing";

  r = run("sweep " + demo() + " -o " + (d / "s").string() + " --set breaking.m=2,4 --seeds 3,7 --redraw-structure -n");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto rr = lines_starting(r.output, "run ");
  ASSERT_EQ(rr.size(), 4u);
  EXPECT_EQ(rr[1].substr(0, rr[1].find(' ', 4)), "run m=2/seed=7");
  EXPECT_NE(rr[1].find("breaking.seed=7"), std::string::npos);
  EXPECT_NE(rr[1].find("specimen.seed=7"), std::string::npos);

  // Two axes with the same last key component get their full keys as folder labels.
  r = run("sweep " + demo() + " -o " + (d / "s").string() + " --set specimen.seed=1,2 --seeds 1 -n");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(lines_starting(r.output, "run specimen.seed=1/seed=1 ").size(), 1u) << r.output;
}

TEST(Sweep, BadInputIsRefusedBeforeAnythingRuns) {
  const auto d = temp_dir("bad");
  for (const std::string args : {"--set breaking.m=2,0.1", "--set breaking.seed=3", "--set specimen.lenght=3,4",
                                 "--seeds 3..1", "--seeds 1,1", "--set breaking.m=2,2"}) {
    const auto r = run("sweep " + demo() + " -o " + (d / "s").string() + " " + args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.output;
    EXPECT_FALSE(fs::exists(d / "s")) << args;
  }
  const auto r = run("sweep " + demo() + " -o " + (d / "s").string() + " --reuse-structure --redraw-structure");
  EXPECT_NE(r.code, 0);
}

TEST(Sweep, RunsInParallelResumesAndNamesFailures) {
  const auto d = temp_dir("resume");
  const std::string base = "sweep " + demo() + " -o " + (d / "s").string() + " -j 2 --set breaking.m=2,4 " + kTiny;
  // A complete folder made beforehand (it has summary.json) is skipped, not rerun.
  fs::create_directories(d / "s" / "m=4" / "seed=2");
  std::ofstream(d / "s" / "m=4" / "seed=2" / "summary.json") << "{}\n";
  std::ofstream(d / "s" / "m=4" / "seed=2" / "scene.toml") << "# placeholder\n";
  auto r = run(base + " --seeds 1..2 -n");
  EXPECT_EQ(lines_starting(r.output, "skip m=4/seed=2").size(), 1u) << r.output;
  EXPECT_EQ(lines_starting(r.output, "run ").size(), 3u) << r.output;

  r = run(base + " --seeds 1..2");
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* p : {"m=2/seed=1", "m=2/seed=2", "m=4/seed=1"}) {
    EXPECT_TRUE(fs::exists(d / "s" / p / "summary.json")) << p;
    EXPECT_TRUE(fs::exists(d / "s" / p / "events.csv")) << p;
    EXPECT_FALSE(fs::exists(d / "s" / (std::string(p) + ".partial"))) << p;
  }
  EXPECT_EQ(fs::file_size(d / "s" / "m=4" / "seed=2" / "summary.json"), 3u) << "the complete folder was left alone";
  std::ifstream in(d / "s" / "sweep.json");
  nlohmann::json j;
  in >> j;
  ASSERT_EQ(j["runs"].size(), 4u);
  EXPECT_EQ(j["runs"][0]["dir"], "m=2/seed=1");
  EXPECT_EQ(j["runs"][0]["status"], "done");
  EXPECT_EQ(j["runs"][3]["status"], "skipped (complete)");
  EXPECT_EQ(j["axes"][0]["key"], "breaking.m");
  // The run's scene carries the sweep's values.
  EXPECT_NE(std::string(std::istreambuf_iterator<char>(std::ifstream(d / "s" / "m=4" / "seed=1" / "scene.toml").rdbuf()), {})
                .find("m = 4"),
            std::string::npos);

  // Resume: everything complete, nothing runs.
  r = run(base + " --seeds 1..2");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("0 done, 4 skipped"), std::string::npos) << r.output;

  // More seeds later: only the new ones run.
  r = run(base + " --seeds 1..3 -q");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(d / "s" / "m=4" / "seed=3" / "summary.json"));

  // Another scene or other fixed keys in the same folder: refused (would mix ensembles).
  r = run("sweep " + demo() + " -o " + (d / "s").string() + " --set breaking.m=2,4 specimen.length=13 --seeds 1");
  EXPECT_EQ(r.code, 2) << r.output;

  // Runs that fail at run time (an unstable Δt is refused by the dynamics) are named; exit 1.
  r = run("sweep " + demo() + " -o " + (d / "f").string() + " -j 2 --set breaking.m=2,4 integrator.dt=10 " + kTiny +
          " --seeds 1 -q");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("m=2/seed=1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("m=4/seed=1"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(d / "f" / "m=2" / "seed=1.log"));
}

TEST(Figures, DrawsEveryFigureFromASyntheticAnalysis) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib, numpy' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const auto d = temp_dir("figures");
  for (const bool bending : {false, true})
    for (const double m : {2.0, 6.0, 20.0})
      for (std::int64_t seed = 1; seed <= 2; ++seed) {
        crackle::test::SynthSpec s;
        s.bending = bending;
        s.m = m;
        s.seed = seed;
        s.N = 80;
        s.b = m;
        s.D = 0.1 + 0.4 / m;
        crackle::test::make_synthetic_run(d / "runs" / (bending ? "bending" : "stretching") /
                                              fmt::format("m={}", m) / fmt::format("seed={}", seed),
                                          s);
      }
  // A rendered frame in one run becomes the snapshot of its limit.
  fs::create_directories(d / "runs" / "bending" / "m=2" / "seed=1" / "frames");
  fs::copy_file(std::string(CRACKLE_SOURCE_DIR) + "/src/figures/common.py",
                d / "runs" / "bending" / "m=2" / "seed=1" / "frames" / "frame_000001.png");
  auto r = run("analyze " + (d / "runs").string() + " -B 4 -q --validation " + (d / "validation.md").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(d / "runs" / "analysis" / "analysis.json"));
  EXPECT_TRUE(fs::exists(d / "validation.md"));
  r = run("figures " + (d / "runs").string() + " -o " + (d / "fig").string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::vector<std::string> stems{"damage_vs_m"};
  for (const char* l : {"stretching", "bending"})
    for (const char* w : {"force", "burst_series", "burst_size", "collapse", "waiting_time", "ctj", "nucleation",
                          "damage_profile"})
      stems.push_back(std::string(w) + "_" + l);
  for (const auto& s : stems)
    for (const char* ext : {".pdf", ".png"}) {
      const fs::path p = d / "fig" / (s + ext);
      ASSERT_TRUE(fs::exists(p)) << p;
      EXPECT_GT(fs::file_size(p), 5000u) << p;
    }
  EXPECT_TRUE(fs::exists(d / "fig" / "snapshot_bending.png"));
  EXPECT_FALSE(fs::exists(d / "fig" / "snapshot_stretching.png"));
  // The synthetic runs are driven (no equilibria): no quasi-static avalanches, so neither the
  // figure beyond the paper nor its caption.
  for (const char* l : {"stretching", "bending"})
    for (const char* ext : {".png", ".pdf", ".caption.md"})
      EXPECT_FALSE(fs::exists(d / "fig" / (std::string("quasi_static_") + l + ext))) << l << ext;

  // A failing script is an error that shows its stderr.
  fs::create_directories(d / "scripts");
  for (const auto& e : fs::directory_iterator(std::string(CRACKLE_SOURCE_DIR) + "/src/figures"))
    if (e.path().extension() == ".py") fs::copy_file(e.path(), d / "scripts" / e.path().filename());
  std::ofstream(d / "scripts" / "fig_zz_broken.py") << "import sys\nsys.exit('deliberately broken')\n";
  r = run("figures " + (d / "runs").string() + " -o " + (d / "fig2").string() + " --scripts " + (d / "scripts").string());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("fig_zz_broken.py"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("deliberately broken"), std::string::npos) << r.output;
}
