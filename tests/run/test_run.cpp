// The run library (src/run, issue 19) through its entry point run::execute, in this process: a
// run ends with its folder renamed and a summary that says what the result says; SIGTERM stops a
// run with everything in DIR.partial and a checkpoint, from which a resume ends bit for bit like
// the uninterrupted run; bad input throws before any folder exists.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "analysis/events_io.hpp"
#include "analysis/force_peak.hpp"
#include "io/checkpoint.hpp"
#include "run/run.hpp"
#include "scene/scene.hpp"
#include "test_files.hpp"

namespace fs = std::filesystem;
using crackle::run::RunRequest;
using crackle::run::RunResult;
using crackle::test::slurp;

namespace {

fs::path temp_dir(const std::string& name) { return crackle::test::fresh_dir("crackle_run_lib_", name); }

const std::string kStretching = std::string(CRACKLE_SOURCE_DIR) + "/scenes/ci/stretching.toml";

std::size_t lines(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')); }

nlohmann::json summary_of(const fs::path& dir) { return nlohmann::json::parse(slurp(dir / "summary.json")); }

extern "C" void ignore_signal(int) {}

}  // namespace

TEST(RunLibrary, ACompleteRunIsRenamedAndItsSummaryIsTheResults) {
  const fs::path d = temp_dir("complete");
  RunRequest req;
  req.scene = kStretching;
  req.set = {"specimen.length=12", "specimen.height=5", "plates.side=2", "plates.support_inset=1",
             "plates.driving=speed", "run.max_steps=300", "run.threads=1"};
  req.out = d / "run";
  req.quiet = true;
  const RunResult r = crackle::run::execute(req);
  EXPECT_EQ(r.status, RunResult::Status::complete);
  EXPECT_EQ(r.exit_code(), 0);
  EXPECT_EQ(r.folder, d / "run");
  EXPECT_FALSE(fs::exists(d / "run.partial"));
  EXPECT_FALSE(fs::exists(d / "run" / crackle::io::kCheckpointFile));
  for (const char* f : {"scene.toml", "events.csv", "force.csv", "energy.csv", "summary.json"})
    EXPECT_TRUE(fs::exists(d / "run" / f)) << f;
  EXPECT_EQ(r.steps, 300U);
  EXPECT_GT(r.breakable, 0U);
  EXPECT_FALSE(r.vtu);
  EXPECT_FALSE(r.rendered_frames.has_value());
  const auto s = summary_of(d / "run");
  EXPECT_EQ(s, r.summary);
  EXPECT_EQ(s["steps"].get<std::uint64_t>(), r.steps);
  EXPECT_EQ(s["stop_reason"].get<std::string>(), r.reason);
  EXPECT_EQ(s["broken"].get<std::size_t>(), r.broken);
  EXPECT_EQ(s["work_units"].get<std::uint64_t>(), 300U);
  EXPECT_EQ(s["checkpoints"]["resumes"].get<int>(), 0);
  EXPECT_FALSE(s.contains("interrupted"));
  EXPECT_EQ(s["state_hash"].get<std::string>().size(), 16U);
  // force.csv: the header, the unloaded bar, then one row every output.force_every steps and the last.
  EXPECT_GE(lines(slurp(d / "run" / "force.csv")), 3U);
}

TEST(RunLibrary, SigtermStopsTheRunAndTheResumeEndsLikeTheUninterruptedRun) {
  const fs::path d = temp_dir("sigterm");
  RunRequest req;
  req.scene = kStretching;
  req.set = {"run.threads=1", "output.force_every=200", "output.checkpoint_wall=0"};
  req.quiet = true;
  req.out = d / "ref";
  const RunResult ref = crackle::run::execute(req);
  ASSERT_EQ(ref.status, RunResult::Status::complete);
  const std::string ref_events = slurp(d / "ref" / "events.csv");
  ASSERT_GT(lines(ref_events), 10U);

  // A signal that comes before or after the run's own handlers are in place must not end this
  // process: they are restored to this one when the run ends.
  struct sigaction sa {}, old_term {};
  sa.sa_handler = ignore_signal;
  sigemptyset(&sa.sa_mask);
  ASSERT_EQ(sigaction(SIGTERM, &sa, &old_term), 0);
  req.out = d / "run";
  const fs::path events = d / "run.partial" / "events.csv";
  std::atomic<bool> sent{false};
  std::thread killer([&] {
    for (int i = 0; i < 6000; ++i) {
      if (fs::exists(events) && lines(slurp(events)) > 5) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    sent = true;
    ::kill(::getpid(), SIGTERM);
  });
  const RunResult cut = crackle::run::execute(req);
  killer.join();
  sigaction(SIGTERM, &old_term, nullptr);
  ASSERT_TRUE(sent);
  ASSERT_EQ(cut.status, RunResult::Status::interrupted) << "the run ended before the signal";
  EXPECT_EQ(cut.signal, SIGTERM);
  EXPECT_EQ(cut.signal_name, "SIGTERM");
  EXPECT_EQ(cut.exit_code(), 128 + SIGTERM);
  EXPECT_EQ(cut.folder, d / "run.partial");
  EXPECT_FALSE(fs::exists(d / "run"));
  EXPECT_TRUE(fs::exists(d / "run.partial" / crackle::io::kCheckpointFile));
  const auto cs = summary_of(d / "run.partial");
  EXPECT_EQ(cs["stop_reason"].get<std::string>(), "interrupted by SIGTERM");
  EXPECT_EQ(cs["interrupted"]["signal"].get<std::string>(), "SIGTERM");
  EXPECT_LT(cut.broken, ref.broken);

  RunRequest again;
  again.resume = d / "run.partial";
  again.set = {"run.threads=2"};
  again.quiet = true;
  const RunResult done = crackle::run::execute(again);
  ASSERT_EQ(done.status, RunResult::Status::complete);
  EXPECT_EQ(done.folder, d / "run");
  EXPECT_FALSE(fs::exists(d / "run.partial"));
  EXPECT_FALSE(fs::exists(d / "run" / crackle::io::kCheckpointFile));
  EXPECT_EQ(slurp(d / "run" / "events.csv"), ref_events);
  EXPECT_EQ(slurp(d / "run" / "force.csv"), slurp(d / "ref" / "force.csv"));
  const auto s = summary_of(d / "run");
  EXPECT_EQ(s["checkpoints"]["resumes"].get<int>(), 1);
  EXPECT_EQ(s["state_hash"], ref.summary["state_hash"]);
  EXPECT_EQ(s["steps"], ref.summary["steps"]);
}

TEST(RunLibrary, BadInputThrowsBeforeAnyFolderExists) {
  const fs::path d = temp_dir("bad");
  RunRequest req;
  req.scene = (d / "missing.toml").string();
  req.out = d / "run";
  req.quiet = true;
  EXPECT_THROW(crackle::run::execute(req), crackle::scene::SceneError);
  req.scene = kStretching;
  req.set = {"breaking.m=-1"};
  EXPECT_THROW(crackle::run::execute(req), crackle::scene::SceneError);
  EXPECT_FALSE(fs::exists(d / "run"));
  EXPECT_FALSE(fs::exists(d / "run.partial"));
  RunRequest resume;
  resume.resume = d / "nothing";
  resume.quiet = true;
  EXPECT_THROW(crackle::run::execute(resume), crackle::io::CheckpointError);
}

// summary.json's force peak in a quasi-static run whose crack runs in one avalanche (docs/model.md
// #33): the small bar of the driver tests (16 × 6 l_p, bending limit, m = 2, seed 3) breaks 8 of its
// 12 weak-line beams in the avalanche at its peak. The summary must name that avalanche's breaks
// (peak_before_avalanche_of) and give the peak and D that the analysis finds in the run's own
// events.csv and force.csv; with analysis.peak_avalanche = 0 the scan is not cut and the key is absent.
TEST(RunLibrary, TheSummaryNamesTheAvalancheThatEndedTheForcePeakScan) {
  auto run = [](const std::string& name, const std::string& fraction) {
    const fs::path d = temp_dir(name);
    RunRequest req;
    req.scene = kStretching;
    req.set = {"specimen.length=16", "specimen.height=6", "plates.side=2", "plates.support_inset=1",
               "plates.speed=0.002", "specimen.seed=3", "breaking.seed=3", "integrator.scheme=verlet",
               "integrator.dt_fraction=0.5", "plates.driving=quasi_static", "breaking.m=2",
               "breaking.lambda_eps=100", "breaking.lambda_theta=1", "run.threads=1",
               "analysis.peak_avalanche=" + fraction};
    req.out = d / "run";
    req.quiet = true;
    const RunResult r = crackle::run::execute(req);
    EXPECT_EQ(r.status, RunResult::Status::complete) << r.reason;
    return std::make_pair(d / "run", r.breakable);
  };
  const auto [cut, n] = run("avalanche_cut", "0.2");
  const auto s = summary_of(cut);
  const auto events = crackle::analysis::read_events_csv((cut / "events.csv").string());
  const auto force = crackle::analysis::read_force_csv((cut / "force.csv").string());
  const auto big = crackle::analysis::first_large_avalanche(force, events, n, 0.2);
  ASSERT_TRUE(big.has_value()) << "no avalanche breaks a fifth of the weak line: pick another seed";
  ASSERT_TRUE(s.contains("peak_before_avalanche_of")) << s.dump(1);
  EXPECT_EQ(s["peak_before_avalanche_of"].get<std::size_t>(), big->breaks);
  EXPECT_GE(static_cast<double>(big->breaks), 0.2 * static_cast<double>(n));
  const auto pk = crackle::analysis::run_force_peak(force, events, n, 1, 0.5, 0.2);
  EXPECT_EQ(s["peak_time"].get<double>(), pk.t);
  EXPECT_EQ(s["peak_force"].get<double>(), pk.force);
  EXPECT_LE(pk.t, big->t);
  EXPECT_EQ(s["damage_at_peak"].get<double>(), crackle::analysis::damage_at(events, pk.t, n));
  // Without the rule the peak scan runs on, and the key is absent.
  const auto s0 = summary_of(run("avalanche_off", "0").first);
  EXPECT_FALSE(s0.contains("peak_before_avalanche_of")) << s0.dump(1);
}
