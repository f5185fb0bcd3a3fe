// The crackle program end to end: bad input gives one message naming file, key and
// expectation, exit code 2 and no output folder; a specimen run writes readable files.
#include <gtest/gtest.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "run_crackle.hpp"

namespace fs = std::filesystem;

namespace {

using Result = ::crackle::test::CommandResult;
Result run(const std::string& args) { return ::crackle::test::run_crackle(args); }

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("crackle_cli_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string scene_path(const std::string& name) { return std::string(CRACKLE_SOURCE_DIR) + "/scenes/" + name; }

}  // namespace

TEST(Cli, BadInputExitsWithCode2AndLeavesNoOutput) {
  const auto d = temp_dir("bad");
  struct Case {
    std::string text, args, expect;
  };
  const std::vector<Case> cases = {
      {"[specimen\nlength = 3\n", "", "bad.toml:1"},                         // syntax
      {"[breaking]\nm = \"x\"\n", "", "breaking.m"},                         // type
      {"[specimen]\nlenght = 30\n", "", "unknown key 'specimen.lenght'"},    // unknown key
      {"[plates]\nspeed = -1\n", "", "plates.speed"},                        // range
      {"[breaking]\nm = 0.1\n", "", "breaking.m"},                           // range
      {"", "integrator.dt=10", "integrator.dt"},                            // unstable time step
      {"", "plates.speed=1e10", "plates.speed"},  // the plate would pass the bar within a step (issue 18)
  };
  for (const auto& c : cases) {
    write(d / "bad.toml", c.text);
    const auto out = d / "out";
    fs::remove_all(out);
    for (const char* cmd : {"specimen", "run"}) {
      // The time-step guard belongs to the dynamics: `specimen` has no time step to refuse.
      if (std::string(cmd) == "specimen" && !c.args.empty()) continue;
      const auto r = run(std::string(cmd) + " " + (d / "bad.toml").string() + " -o " + out.string() +
                         " --set specimen.length=12 specimen.height=5 plates.side=2 plates.support_inset=1 run.max_steps=10 " + c.args);
      EXPECT_EQ(r.code, 2) << cmd << ": " << r.output;
      EXPECT_NE(r.output.find(c.expect), std::string::npos) << r.output;
      EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << "one message: " << r.output;
      EXPECT_FALSE(fs::exists(out)) << "no output folder for bad input";
      EXPECT_FALSE(fs::exists(fs::path(out.string() + ".partial")));
    }
  }
  const auto r = run("specimen " + (d / "missing.toml").string() + " -o " + (d / "o").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("missing.toml: cannot open"), std::string::npos) << r.output;
  // A folder is not a scene (it used to run the built-in default, paper-size scene).
  for (const char* cmd : {"specimen", "run"}) {
    const auto f = run(std::string(cmd) + " " + d.string() + " -o " + (d / "o").string());
    EXPECT_EQ(f.code, 2) << f.output;
    EXPECT_NE(f.output.find("is a folder; expected a scene file"), std::string::npos) << f.output;
    EXPECT_FALSE(fs::exists(d / "o"));
  }
}

TEST(Cli, RefusesToReplaceAFolderThatIsNotCrackleOutput) {
  const auto d = temp_dir("notours");
  write(d / "precious.txt", "keep me");
  const auto r = run("specimen " + scene_path("demo.toml") + " -q -o " + d.string());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(fs::exists(d / "precious.txt"));
}

TEST(Cli, SpecimenWritesResolvedSceneSummaryAndReadableVtu) {
  const auto d = temp_dir("spec");
  const auto out = d / "out";
  const auto r = run("specimen " + scene_path("demo.toml") + " -q -o " + out.string() + " --set breaking.m=6");
  ASSERT_EQ(r.code, 0) << r.output;
  nlohmann::json j;
  std::ifstream(out / "summary.json") >> j;
  EXPECT_GT(j["grains"].get<int>(), 500);
  // The resolved scene reproduces the run: the override is in it, and re-running from it
  // gives the same summary.
  std::ifstream in(out / "scene.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("m = 6.0"), std::string::npos);
  const auto out2 = d / "again";
  ASSERT_EQ(run("specimen " + (out / "scene.toml").string() + " -q -o " + out2.string()).code, 0);
  nlohmann::json j2;
  std::ifstream(out2 / "summary.json") >> j2;
  EXPECT_EQ(j["grains"], j2["grains"]);
  EXPECT_EQ(j["beams"], j2["beams"]);
  EXPECT_EQ(j["breakable_beams"], j2["breakable_beams"]);
  // ParaView reads these with VTK's readers: counts match the summary.
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName((out / "beams.vtu").c_str());
  reader->Update();
  EXPECT_EQ(static_cast<int>(reader->GetOutput()->GetNumberOfCells()), j["beams"].get<int>());
  vtkDataArray* breakable = reader->GetOutput()->GetCellData()->GetArray("breakable");
  ASSERT_NE(breakable, nullptr);
  int n = 0;
  for (vtkIdType k = 0; k < breakable->GetNumberOfTuples(); ++k) n += breakable->GetTuple1(k) > 0.5;
  EXPECT_EQ(n, j["breakable_beams"].get<int>());
}

TEST(Cli, PaperSizeSpecimenHasAbout200WeakLineBeams) {
  const auto d = temp_dir("paper");
  ASSERT_EQ(run("specimen " + scene_path("three_point_bending_stretching.toml") + " -q -o " + (d / "o").string()).code, 0);
  nlohmann::json j;
  std::ifstream(d / "o" / "summary.json") >> j;
  EXPECT_NEAR(j["breakable_beams"].get<double>(), 200.0, 10.0);
  EXPECT_TRUE(fs::exists(d / "o" / "grains.vtu"));
  EXPECT_TRUE(fs::exists(d / "o" / "plates.vtu"));
}
