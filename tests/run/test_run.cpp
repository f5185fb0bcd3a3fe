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
