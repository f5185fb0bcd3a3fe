// io::write_paraview_script: the script names every set, and runs against a stand-in
// paraview.simple (tests/io/fake_paraview) over a real series; CI has no ParaView.
#include <cstdlib>

#include "io/vtk_fixture.hpp"
#include "io/vtk_paraview.hpp"
#include "io/vtk_series.hpp"

namespace crackle::io::testing {
namespace {

TEST(VtkParaview, ScriptNamesEveryCollection) {
  const TempDir tmp;
  const fs::path script = write_paraview_script(tmp.path());
  EXPECT_EQ(script, tmp.path() / "open_in_paraview.py");
  const std::string text = slurp(script);
  for (const std::string_view set : series_sets)
    EXPECT_NE(text.find(concat("\"", set, ".pvd\"")), std::string::npos) << set;
  EXPECT_NE(text.find("from paraview.simple import"), std::string::npos);
  EXPECT_NE(text.find("PVDReader"), std::string::npos);
  EXPECT_NE(text.find("ColorBy(d, (\"CELLS\", \"eps\"))"), std::string::npos);
  EXPECT_NE(text.find("EPS_RANGE = None"), std::string::npos);
  EXPECT_NE(text.find(fs::absolute(tmp.path()).string()), std::string::npos);
  EXPECT_NE(text.find("    (0, 1, 0.88, 0.1),\n"), std::string::npos);  // yellow at eps = 0
  EXPECT_EQ(text.find('@'), std::string::npos) << "a marker was left unfilled";
  EXPECT_TRUE(tmp_files(tmp.path()).empty());
}

TEST(VtkParaview, OptionsReachTheScript) {
  const TempDir tmp;
  ParaviewScriptOptions o;
  o.eps_range = 0.0025;
  o.eps_colours = {{-1.0, {0.0, 0.0, 1.0}}, {1.0, {1.0, 0.0, 0.0}}};
  const std::string text = slurp(write_paraview_script(tmp.path(), o));
  EXPECT_NE(text.find("EPS_RANGE = 0.0025\n"), std::string::npos);
  EXPECT_NE(text.find("EPS_COLOURS = [\n    (-1, 0, 0, 1),\n    (1, 1, 0, 0),\n]"),
            std::string::npos);

  o.eps_colours = {{0.5, {0.0, 0.0, 1.0}}, {0.5, {1.0, 0.0, 0.0}}};
  EXPECT_THROW(write_paraview_script(tmp.path(), o), std::invalid_argument);
  o.eps_colours.resize(1);
  EXPECT_THROW(write_paraview_script(tmp.path(), o), std::invalid_argument);
}

TEST(VtkParaview, ScriptRunsAgainstStandInParaview) {
  const fs::path python = "/usr/bin/python3";
  if (!fs::exists(python)) GTEST_SKIP() << "no " << python;
  const TempDir tmp;
  const model::Specimen sp = small_specimen();
  // Written into "<run>.partial" and renamed afterwards, as io::OutputDir does.
  const fs::path partial = tmp.path() / "run.partial", run = tmp.path() / "run";
  {
    VtuSeries series(partial, sp);
    series.write(small_snapshot(sp, 0, 0.0));
    series.write(small_snapshot(sp, 10, 0.5, {0}));
    write_paraview_script(partial);
  }
  fs::rename(partial, run);
  const fs::path log = tmp.path() / "log.txt";
  // From another working directory, so that the script must find its folder itself.
  const std::string cmd =
      concat("cd / && PYTHONPATH=", CRACKLE_SOURCE_DIR "/tests/io/fake_paraview ", python.string(),
             " ", (run / "open_in_paraview.py").string(), " > ", log.string(), " 2>&1");
  EXPECT_EQ(std::system(cmd.c_str()), 0) << slurp(log);
  const std::string out = slurp(log);
  EXPECT_NE(out.find("opened beams, cracks, grains, plates, tip from " + run.string()),
            std::string::npos)
      << out;
  EXPECT_NE(out.find(concat("PVDReader ", (run / "cracks.pvd").string())), std::string::npos)
      << out;
  EXPECT_NE(out.find("beams: eps coloured on [-0.004, 0.004]"), std::string::npos) << out;
}

}  // namespace
}  // namespace crackle::io::testing
