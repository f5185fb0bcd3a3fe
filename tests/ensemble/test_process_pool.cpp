// The ensemble launcher (src/ensemble): children with their logs and exit codes, a few at once,
// stopped on SIGTERM; a run folder's completeness and its resume arguments.
#include <gtest/gtest.h>

#include "test_files.hpp"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "ensemble/process_pool.hpp"
#include "io/checkpoint.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

fs::path temp_dir(const std::string& name) { return crackle::test::fresh_dir("crackle_pool_", name); }
using crackle::test::slurp;
}  // namespace

TEST(ProcessPool, RunsChildrenWithTheirLogsAndExitCodes) {
  const fs::path d = temp_dir("codes");
  crackle::ensemble::ProcessPool pool(2);
  for (std::size_t k = 0; k < 2; ++k)
    pool.start(k, crackle::ensemble::spawn("sh", {"sh", "-c", "echo out" + std::to_string(k) + "; echo err >&2; exit " +
                                                              std::to_string(3 + k)},
                                           d / ("log" + std::to_string(k))));
  EXPECT_TRUE(pool.full());
  std::set<std::pair<std::size_t, int>> ended;
  while (!pool.empty())
    if (const auto e = pool.wait_for(1000ms)) ended.insert({e->job, e->code});
  EXPECT_EQ(ended, (std::set<std::pair<std::size_t, int>>{{0, 3}, {1, 4}}));
  EXPECT_EQ(slurp(d / "log0"), "out0\nerr\n") << "stdout and stderr go to the log";
  EXPECT_THROW(crackle::ensemble::spawn("/no/such/program", {"x"}, d / "log2"), std::runtime_error);
}

TEST(ProcessPool, WaitReturnsNothingWhileChildrenRunAndStopAllEndsThem) {
  const fs::path d = temp_dir("stop");
  crackle::ensemble::ProcessPool pool(1);
  pool.start(7, crackle::ensemble::spawn("sleep", {"sleep", "30"}, d / "log"));
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(pool.wait_for(100ms).has_value());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
  EXPECT_EQ(pool.stop_all(), std::vector<std::size_t>{7});
  EXPECT_TRUE(pool.empty());
}

TEST(ProcessPool, SigtermSetsTheStopFlagOnly) {
  const crackle::ensemble::StopOnSignal guard;
  EXPECT_EQ(crackle::ensemble::StopOnSignal::stop(), 0);
  ::raise(SIGTERM);  // would end the test process without the handler
  EXPECT_EQ(crackle::ensemble::StopOnSignal::stop(), SIGTERM);
}

TEST(ProcessPool, CompleteRunsAndResumeArguments) {
  const fs::path d = temp_dir("folders");
  const fs::path run = d / "m=2" / "seed=1";
  EXPECT_FALSE(crackle::ensemble::run_complete(run));
  EXPECT_TRUE(crackle::ensemble::resume_args(run).empty()) << "no checkpoint: the run starts again";
  fs::create_directories(run.string() + ".partial");
  const fs::path partial = run.string() + ".partial";
  crackle::io::write_checkpoint(partial, {"another build", "x", 0, 0.0, 0, 1, 0}, "state");
  EXPECT_TRUE(crackle::ensemble::resume_args(run).empty()) << "another build's checkpoint: the run starts again";
  std::ofstream(partial / "checkpoint.bin") << "crackle checkpoint 1\n{\"build\":";
  EXPECT_TRUE(crackle::ensemble::resume_args(run).empty()) << "a damaged header: the run starts again";
  crackle::io::write_checkpoint(partial, {crackle::io::build_id(), "x", 0, 0.0, 0, 1, 0}, "state");
  EXPECT_EQ(crackle::ensemble::resume_args(run), (std::vector<std::string>{"--resume", run.string() + ".partial"}));
  fs::create_directories(run);
  std::ofstream(run / "summary.json") << "{}";
  EXPECT_TRUE(crackle::ensemble::run_complete(run));
}
