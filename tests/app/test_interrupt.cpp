// Issue 18, "nothing lost": crackle run writes its logs as it goes; SIGTERM and SIGINT end a run
// with its results in DIR.partial and a summary that says so (exit 128 + signal); kill -9 leaves
// the logs up to the kill; crackle analyze refuses an incomplete run with a message; a run that
// can no longer end stops with a message.
#include <gtest/gtest.h>

#include "test_files.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "run_crackle.hpp"

namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) { return crackle::test::fresh_dir("crackle_interrupt_", name); }
using crackle::test::slurp;

std::size_t lines(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')); }

const std::string kScene = std::string(CRACKLE_SOURCE_DIR) + "/scenes/ci/stretching.toml";
const std::string kSet = " --set run.threads=1 output.force_every=200";

/// Starts a run in the background, waits until its events.csv has `breaks` rows, sends `sig`, and
/// returns the run's exit code.
int run_and_signal(const fs::path& out, const std::string& sig, int breaks) {
  const std::string script =
      std::string(CRACKLE_EXE) + " run " + kScene + " -q -o " + out.string() + kSet + " & pid=$!; ev=" +
      out.string() + ".partial/events.csv; for i in $(seq 1 6000); do " +
      "[ -f $ev ] && [ $(wc -l < $ev) -gt " + std::to_string(breaks) + " ] && break; sleep 0.01; done; kill -" + sig +
      " $pid; wait $pid; exit $?";
  return crackle::test::run_shell("bash -c '" + script + "'").code;
}

struct Reference {
  std::string events, force, energy;
};

/// The uninterrupted run (each test makes its own: ctest runs the tests as parallel processes).
const Reference& reference(const std::string& name) {
  static const Reference ref = [&] {
    const fs::path d = temp_dir("reference_" + name);
    const auto r = crackle::test::run_crackle("run " + kScene + " -q -o " + (d / "run").string() + kSet);
    EXPECT_EQ(r.code, 0) << r.output;
    return Reference{slurp(d / "run" / "events.csv"), slurp(d / "run" / "force.csv"), slurp(d / "run" / "energy.csv")};
  }();
  return ref;
}

}  // namespace

TEST(Interrupt, SigtermKeepsEveryResultInThePartialFolderAndSaysSo) {
  const Reference& ref = reference("sigterm");
  ASSERT_GT(lines(ref.events), 10U);
  for (const auto& [sig, code] : {std::pair<std::string, int>{"TERM", 143}, {"INT", 130}}) {
    const fs::path d = temp_dir("sig" + sig);
    const fs::path out = d / "run";
    EXPECT_EQ(run_and_signal(out, sig, 5), code) << sig;
    EXPECT_FALSE(fs::exists(out)) << "an interrupted run is never renamed to DIR";
    const fs::path part = fs::path(out.string() + ".partial");
    ASSERT_TRUE(fs::exists(part / "summary.json"));
    const auto j = nlohmann::json::parse(slurp(part / "summary.json"));
    EXPECT_EQ(j["interrupted"]["signal"], "SIG" + sig);
    EXPECT_EQ(j["stop_reason"], "interrupted by SIG" + sig);
    // Nothing lost: the breaks so far, exactly as the uninterrupted run has them.
    const std::string ev = slurp(part / "events.csv");
    EXPECT_GT(lines(ev), 5U);
    EXPECT_LT(lines(ev), lines(ref.events)) << "interrupted before the end";
    EXPECT_EQ(ref.events.compare(0, ev.size(), ev), 0) << "events.csv is a prefix of the whole run's";
    // The curves hold the same rows as the whole run's up to the interruption, then the state at the signal.
    const std::string force = slurp(part / "force.csv");
    const std::size_t last_row = force.rfind('\n', force.size() - 2) + 1;
    EXPECT_EQ(ref.force.compare(0, last_row, force, 0, last_row), 0) << "force.csv";
    EXPECT_GT(lines(force), 3U);
    // crackle analyze refuses it, with a message that says why.
    const auto a = crackle::test::run_crackle("analyze " + part.string() + " -o " + (d / "an").string() + " -q");
    EXPECT_NE(a.code, 0) << a.output;
    EXPECT_NE(a.output.find("an incomplete run"), std::string::npos) << a.output;
    // The signal wrote a checkpoint of the state it stopped in: the run resumes from it to the
    // very bytes of the uninterrupted run (the interruption's own last rows are cut off again).
    EXPECT_TRUE(fs::exists(part / "checkpoint.bin"));
    const auto res = crackle::test::run_crackle("run --resume " + part.string() + " -q");
    ASSERT_EQ(res.code, 0) << res.output;
    EXPECT_TRUE(slurp(out / "events.csv") == ref.events) << sig;
    EXPECT_TRUE(slurp(out / "force.csv") == ref.force) << sig;
    EXPECT_TRUE(slurp(out / "energy.csv") == ref.energy) << sig;
  }
}

TEST(Interrupt, KillNineLeavesTheLogsUpToTheKillAndAnalyzeDoesNotCountIt) {
  const Reference& ref = reference("kill9");
  const fs::path d = temp_dir("kill9");
  const fs::path out = d / "s" / "m=2" / "seed=1";
  fs::create_directories(out.parent_path());
  EXPECT_EQ(run_and_signal(out, "KILL", 8), 137);
  const fs::path part = fs::path(out.string() + ".partial");
  EXPECT_FALSE(fs::exists(part / "summary.json")) << "killed before the summary";
  const std::string ev = slurp(part / "events.csv");
  EXPECT_GT(lines(ev), 8U) << "events are flushed at every break";
  EXPECT_EQ(ref.events.compare(0, ev.size(), ev), 0);
  // Inside a folder of runs it is not counted, and a note says so.
  const auto a = crackle::test::run_crackle("analyze " + (d / "s").string() + " -o " + (d / "an").string() + " -q");
  EXPECT_NE(a.output.find("1 incomplete run(s) not counted"), std::string::npos) << a.output;
  const auto b = crackle::test::run_crackle("analyze " + part.string() + " -o " + (d / "an2").string() + " -q");
  EXPECT_NE(b.code, 0);
  EXPECT_NE(b.output.find("has no summary.json"), std::string::npos) << b.output;
}

TEST(Interrupt, ARunWhosePlatePassedTheBarStopsWithAMessage) {
  // Nothing can break (effects.breaking = false) and nothing else ends the run: it used to run
  // forever. It stops once the plate has moved the bar's height.
  const fs::path d = temp_dir("never");
  const auto r = crackle::test::run_crackle(
      "run " + std::string(CRACKLE_SOURCE_DIR) + "/scenes/demo.toml -q -o " + (d / "run").string() +
      " --set effects.breaking=false render.enabled=false output.vtu_frames=0 specimen.length=20 specimen.height=8 "
      "plates.side=2 plates.support_inset=1 plates.speed=0.5 plates.ramp_time=0 run.threads=1");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("more than the bar's height"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "run"));
  EXPECT_TRUE(fs::exists(d / "run.partial" / "force.csv")) << "the results until then are kept";
}

TEST(Interrupt, AQuasiStaticRunWithNothingToBreakIsRefused) {
  // Quasi-static driving loads to the next break; with effects.breaking = false the relaxed bar
  // kept a beam at its threshold that never broke, and the avalanche restarted for ever.
  const fs::path d = temp_dir("qs_never");
  const auto r = crackle::test::run_crackle("run " + std::string(CRACKLE_SOURCE_DIR) + "/scenes/ci/stretching.toml -q -o " +
                                            (d / "run").string() + " --set effects.breaking=false");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("key 'effects.breaking': expected true with plates.driving = \"quasi_static\""), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(d / "run"));
}
