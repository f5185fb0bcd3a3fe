// Issue 18, "checkpoint and resume, bit for bit": runs killed with SIGKILL at many points (at
// steps and equilibria drawn at random, right after a break inside an avalanche, halfway through
// writing a checkpoint), in the quasi-static and the constant-speed driving, on 1 and 2 threads,
// and resumed with `crackle run --resume` (again and again, each resume killed in turn), end with
// events.csv, force.csv, energy.csv, the VTU frames and indices, and the final state (summary.json
// state_hash) byte-identical to the uninterrupted run. Nothing is lost at a kill: the partial logs
// are prefixes of the final ones. Checkpoints of another scene, another build, or a damaged file
// are refused with a message and exit code 2.
#include <gtest/gtest.h>

#include "test_files.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "run_crackle.hpp"

namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) { return crackle::test::fresh_dir("crackle_resume_", name); }
using crackle::test::slurp;

nlohmann::json checkpoint_header(const fs::path& partial) {
  std::ifstream in(partial / "checkpoint.bin", std::ios::binary);
  std::string magic, head;
  std::getline(in, magic);
  std::getline(in, head);
  return nlohmann::json::parse(head);
}

const std::string kSource = CRACKLE_SOURCE_DIR;
// ctest -j2 runs two tests side by side on two cores: a two-thread run then waits at every
// OpenMP barrier for a thread that is not scheduled, and libgomp's default spinning makes that
// ruinous (measured with one core busy: 9 min 39 s against 3.9 s with passive waiting for the
// constant-speed case). The wait policy changes no result.
const std::string kPassive = "OMP_WAIT_POLICY=passive " + std::string(CRACKLE_EXE) + " ";

/// The files compared byte for byte: the logs, the VTU indices and frames, the rendered frames
/// and the movie.
std::vector<fs::path> compared_files(const fs::path& run) {
  std::vector<fs::path> files = {"events.csv", "force.csv", "energy.csv"};
  for (const auto& e : fs::recursive_directory_iterator(run)) {
    const auto rel = fs::relative(e.path(), run);
    const auto ext = rel.extension().string();
    if (ext == ".vtu" || ext == ".series" || ext == ".pvd" || ext == ".png" || ext == ".mp4") files.push_back(rel);
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// A kill: what triggers it (the test hooks of src/run/run.cpp) and the threads of the
/// process that is killed. Each is placed after the state the run has reached (its checkpoint's
/// work units and breaks), so that it fires:
///  - call: at a work unit (step or equilibrium) drawn at random in the next third of the rest;
///  - brk: right after the step that breaks the beam after next, inside an avalanche;
///  - checkpoint: halfway through writing the next checkpoint but one.
enum class Hook { call, brk, checkpoint };
struct Kill {
  Hook hook;
  int threads = 1;
};

struct Case {
  std::string name, scene, set;  // set: --set overrides of reference and killed runs alike
  double checkpoint_every = 0;   // τ
  std::vector<Kill> kills;
  int final_threads = 1;
};

std::size_t rows(const fs::path& csv) {
  const std::string s = slurp(csv);
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}

void check_case(const Case& c) {
  const fs::path dir = temp_dir(c.name);
  const std::string scene = kSource + "/scenes/ci/" + c.scene + ".toml";
  const fs::path ref = dir / "ref", run = dir / "run";
  const fs::path partial = fs::path(run.string() + ".partial");
  auto r = crackle::test::run_shell(kPassive + "run " + scene + " -q -o " + ref.string() + " --set " + c.set +
                                      " run.threads=1 output.checkpoint_wall=0");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto ref_summary = nlohmann::json::parse(slurp(ref / "summary.json"));
  const auto units = ref_summary["work_units"].get<std::uint64_t>();
  ASSERT_GT(units, 100U);
  // The beams break in the first part of the run (then the broken bar's motion dies out): call
  // kills are drawn in the part up to the step of the break at 90 % of the count (a work unit is
  // a step or an equilibrium, so about there), so that the break kills after them find breaks.
  std::vector<std::uint64_t> break_steps;
  {
    std::istringstream ev(slurp(ref / "events.csv"));
    std::string line;
    std::getline(ev, line);  // header
    while (std::getline(ev, line)) break_steps.push_back(std::stoull(line.substr(0, line.find(','))));
  }
  ASSERT_GT(break_steps.size(), 10U);
  const std::uint64_t breaking_units = break_steps[break_steps.size() * 9 / 10];
  ASSERT_GT(breaking_units, 100U);

  std::mt19937_64 rng(std::hash<std::string>{}(c.name));
  const std::string ckpt = " output.checkpoint_wall=0 output.checkpoint_every=" + std::to_string(c.checkpoint_every);
  std::uint64_t last_call = 0;
  int killed = 0;
  for (std::size_t k = 0; k < c.kills.size(); ++k) {
    const Kill& kill = c.kills[k];
    const bool have = fs::exists(partial / "checkpoint.bin");
    const auto head = have ? checkpoint_header(partial) : nlohmann::json{{"work_units", 0}, {"number", 0}, {"broken", 0}};
    std::string env;
    switch (kill.hook) {
      case Hook::call: {
        const std::uint64_t from = std::max(last_call, head["work_units"].get<std::uint64_t>()) + 1;
        const std::uint64_t end = from + 12 < breaking_units ? breaking_units : units;
        ASSERT_LT(from + 12, end) << c.name << ": no work left to kill in";
        std::uniform_int_distribution<std::uint64_t> pick(from, from + (end - from) / 4);
        last_call = pick(rng);
        env = "CRACKLE_TEST_KILL_AT_CALL=" + std::to_string(last_call);
        break;
      }
      case Hook::brk: {
        const std::size_t broken = fs::exists(partial / "events.csv") ? rows(partial / "events.csv") - 1 : 0;
        env = "CRACKLE_TEST_KILL_AT_BREAK=" + std::to_string(std::min(broken + 2, break_steps.size()));
        break;
      }
      case Hook::checkpoint:
        env = "CRACKLE_TEST_KILL_IN_CHECKPOINT=" + std::to_string(head["number"].get<std::uint64_t>() + 2);
        break;
    }
    const std::string threads = " run.threads=" + std::to_string(kill.threads);
    const std::string cmd = killed == 0 ? "run " + scene + " -q -o " + run.string() + " --set " + c.set + threads + ckpt
                                        : "run --resume " + partial.string() + " -q --set" + threads;
    r = crackle::test::run_shell(env + " " + kPassive + cmd);
    ASSERT_TRUE(r.code == 137 || r.code == -1) << c.name << " kill " << k << " (" << env << "): expected SIGKILL, exit "
                                               << r.code << "\n" << r.output;
    ++killed;
    ASSERT_FALSE(fs::exists(run)) << "a killed run is never renamed to DIR";
    // Nothing lost: what is on disk is a prefix of the whole run's logs, up to the kill.
    for (const char* f : {"events.csv", "force.csv", "energy.csv"}) {
      const std::string part = slurp(partial / f), whole = slurp(ref / f);
      EXPECT_EQ(whole.compare(0, part.size(), part), 0) << c.name << " kill " << k << ": " << f << " is not a prefix";
    }
    if (kill.hook == Hook::brk) {
      EXPECT_EQ(rows(partial / "events.csv"), std::stoull(env.substr(env.find('=') + 1)) + 1)
          << c.name << ": every break until the kill is in events.csv";
    }
    if (kill.hook == Hook::checkpoint) {
      EXPECT_TRUE(fs::exists(partial / "checkpoint.bin.tmp")) << "killed while writing the checkpoint";
      ASSERT_TRUE(fs::exists(partial / "checkpoint.bin")) << "the previous checkpoint stays";
      EXPECT_EQ(checkpoint_header(partial)["number"].get<std::uint64_t>(), head["number"].get<std::uint64_t>() + 1);
    }
  }
  r = crackle::test::run_shell(kPassive + "run --resume " + partial.string() + " -q --set run.threads=" + std::to_string(c.final_threads));
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_TRUE(fs::exists(run / "summary.json"));
  EXPECT_FALSE(fs::exists(run / "checkpoint.bin")) << "a complete run keeps no checkpoint";
  EXPECT_FALSE(fs::exists(partial));
  const auto files = compared_files(ref);
  EXPECT_EQ(files, compared_files(run));
  for (const auto& f : files) EXPECT_TRUE(slurp(ref / f) == slurp(run / f)) << c.name << ": " << f << " differs";
  const auto s = nlohmann::json::parse(slurp(run / "summary.json"));
  EXPECT_EQ(s["state_hash"], ref_summary["state_hash"]);
  EXPECT_EQ(s["steps"], ref_summary["steps"]);
  // Resumes on the path of checkpoints to the end (a resume killed before its first checkpoint
  // leaves no trace in the next one).
  EXPECT_GE(s["checkpoints"]["resumes"].get<int>(), 1);
  EXPECT_LE(s["checkpoints"]["resumes"].get<int>(), killed);
  std::printf("%s: %d kills, resumed to the same bytes (%zu files; state %s)\n", c.name.c_str(), killed, files.size(),
              s["state_hash"].get<std::string>().c_str());
}

const std::string kLogs = "output.force_every=200";

}  // namespace

// 24 kills in all: 6 per case, each kind twice; 1 and 2 threads, changed between resumes.
TEST(Resume, QuasiStaticStretchingOneThread) {
  check_case({"qs_stretching_1", "stretching", kLogs, 20.0,
              {{Hook::call}, {Hook::brk}, {Hook::checkpoint}, {Hook::call}, {Hook::brk}, {Hook::checkpoint}}, 1});
}

TEST(Resume, QuasiStaticStretchingTwoThreads) {
  check_case({"qs_stretching_2", "stretching", kLogs, 20.0,
              {{Hook::brk, 2}, {Hook::call, 2}, {Hook::checkpoint, 2}, {Hook::brk, 1}, {Hook::call, 2}, {Hook::checkpoint, 2}},
              2});
}

TEST(Resume, QuasiStaticBending) {
  check_case({"qs_bending", "bending", kLogs, 10.0,
              {{Hook::call}, {Hook::checkpoint, 2}, {Hook::brk}, {Hook::call, 2}, {Hook::brk}, {Hook::checkpoint}}, 1});
}

TEST(Resume, ConstantSpeedWithVtuFrames) {
  check_case({"speed", "stretching", kLogs + " plates.driving=speed plates.start=first_break output.vtu_every=2000", 20.0,
              {{Hook::brk}, {Hook::call, 2}, {Hook::brk, 2}, {Hook::checkpoint}, {Hook::call}, {Hook::checkpoint, 2}},
              2});
}

// A rendered run: the PNG frames, and the movie, which a resume encodes again from the frames
// before the checkpoint.
TEST(Resume, RenderedFramesAndMovie) {
  check_case({"render", "stretching",
              kLogs + " render.enabled=true render.frames=80 render.width=320 render.height=180 render.on_breaks=false", 20.0,
              {{Hook::brk}, {Hook::checkpoint}, {Hook::call}}, 1});
}

// SIGTERM inside a load advance (issue 17): the quasi-static driver takes one equilibrium solve
// per work unit, so a signal between two solves of one advance checkpoints the advance's bracket
// and the resume goes on inside it. The bending CI bar at m = 2 takes several solves for most of
// its advances; the run is stopped after the 3rd such solve, resumed and stopped after 10 more,
// then resumed to the end: the same bytes and state as the run never stopped.
TEST(Resume, SigtermInsideALoadAdvanceResumesInsideIt) {
  const fs::path dir = temp_dir("term_in_advance");
  const std::string scene = kSource + "/scenes/ci/bending.toml";
  const std::string set = " --set breaking.m=2 " + kLogs + " run.threads=1 output.checkpoint_wall=0";
  const fs::path ref = dir / "ref", run = dir / "run", partial = dir / "run.partial";
  auto r = crackle::test::run_shell(kPassive + "run " + scene + " -q -o " + ref.string() + set);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto ref_summary = nlohmann::json::parse(slurp(ref / "summary.json"));
  const auto& q = ref_summary["quasi_static"];
  ASSERT_GT(q["advance_solves"].get<std::uint64_t>(), q["load_advances"].get<std::uint64_t>() + 15)
      << "the advances must take more than one solve for this test to stop inside one";
  r = crackle::test::run_shell("CRACKLE_TEST_TERM_IN_ADVANCE=3 " + kPassive + "run " + scene + " -q -o " + run.string() + set);
  ASSERT_EQ(r.code, 143) << r.output;
  ASSERT_TRUE(fs::exists(partial / "checkpoint.bin"));
  r = crackle::test::run_shell("CRACKLE_TEST_TERM_IN_ADVANCE=10 " + kPassive + "run --resume " + partial.string() + " -q");
  ASSERT_EQ(r.code, 143) << r.output;
  EXPECT_GE(checkpoint_header(partial)["number"].get<std::uint64_t>(), 2U);
  r = crackle::test::run_shell(kPassive + "run --resume " + partial.string() + " -q");
  ASSERT_EQ(r.code, 0) << r.output;
  for (const auto& f : compared_files(ref)) EXPECT_TRUE(slurp(ref / f) == slurp(run / f)) << f << " differs";
  const auto s = nlohmann::json::parse(slurp(run / "summary.json"));
  EXPECT_EQ(s["state_hash"], ref_summary["state_hash"]);
  EXPECT_EQ(s["checkpoints"]["resumes"].get<int>(), 2);
}

TEST(Resume, RefusesAnotherSceneAnotherBuildAndADamagedCheckpoint) {
  const fs::path dir = temp_dir("refuse");
  const fs::path partial = dir / "run.partial";
  const std::string scene = kSource + "/scenes/ci/stretching.toml";
  auto r = crackle::test::run_shell("CRACKLE_TEST_KILL_AT_BREAK=5 " + std::string(CRACKLE_EXE) + " run " + scene +
                                    " -q -o " + (dir / "run").string() + " --set output.checkpoint_every=20 run.threads=1");
  ASSERT_TRUE(r.code == 137 || r.code == -1) << r.output;
  ASSERT_TRUE(fs::exists(partial / "checkpoint.bin"));
  const std::string good = slurp(partial / "checkpoint.bin");
  auto expect_refused = [&](const std::string& args, const std::string& says) {
    const auto res = crackle::test::run_crackle("run --resume " + partial.string() + " -q " + args);
    EXPECT_EQ(res.code, 2) << res.output;
    EXPECT_NE(res.output.find(says), std::string::npos) << res.output;
    EXPECT_NE(res.output.find("checkpoint.bin"), std::string::npos) << "names the file: " << res.output;
  };
  expect_refused("--set breaking.m=3", "another scene");
  // Another build: the header names the writer's build.
  {
    std::string other = good;
    const auto at = other.find("\"build\":\"crackle ");
    ASSERT_NE(at, std::string::npos);
    other.replace(at + 9, 8, "crackle!");
    std::ofstream(partial / "checkpoint.bin", std::ios::binary | std::ios::trunc) << other;
    expect_refused("", "another build");
  }
  // Truncated (a copy cut short; a crash mid-write leaves checkpoint.bin.tmp instead).
  std::ofstream(partial / "checkpoint.bin", std::ios::binary | std::ios::trunc) << good.substr(0, good.size() - 100);
  expect_refused("", "truncated or corrupt");
  // One byte changed in the state.
  {
    std::string bad = good;
    bad[bad.size() - 50] = static_cast<char>(bad[bad.size() - 50] ^ 0x10);
    std::ofstream(partial / "checkpoint.bin", std::ios::binary | std::ios::trunc) << bad;
    expect_refused("", "truncated or corrupt");
  }
  fs::remove(partial / "checkpoint.bin");
  expect_refused("", "no checkpoint to resume from");
  const auto none = crackle::test::run_crackle("run --resume " + (dir / "nothing").string() + " -q");
  EXPECT_EQ(none.code, 2) << none.output;
  EXPECT_NE(none.output.find("no such folder"), std::string::npos) << none.output;
  // A movie without PNG frames cannot be encoded again from them.
  {
    const fs::path movie = dir / "movie.partial";
    const auto k = crackle::test::run_shell("CRACKLE_TEST_KILL_AT_BREAK=5 " + std::string(CRACKLE_EXE) + " run " + scene +
                                            " -q -o " + (dir / "movie").string() +
                                            " --set output.checkpoint_every=20 run.threads=1 render.enabled=true "
                                            "render.png=false render.width=320 render.height=180");
    ASSERT_TRUE(k.code == 137 || k.code == -1) << k.output;
    const auto res = crackle::test::run_crackle("run --resume " + movie.string() + " -q");
    EXPECT_EQ(res.code, 2) << res.output;
    EXPECT_NE(res.output.find("key 'render.png'"), std::string::npos) << res.output;
  }
  // The untouched checkpoint still resumes.
  std::ofstream(partial / "checkpoint.bin", std::ios::binary | std::ios::trunc) << good;
  r = crackle::test::run_crackle("run --resume " + partial.string() + " -q");
  EXPECT_EQ(r.code, 0) << r.output;
}
