// The C++ side of the figures (src/figures): the script lookup and the Python's default, every
// fig_*.py run on an analysis with the failures listed and the latest frame copied, and the plot
// of crackle fit. Stand-in scripts keep it quick; the real ones run in tests/app.
#include <gtest/gtest.h>

#include "test_files.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "analysis/fit/dataset.hpp"
#include "figures/fit_plot.hpp"
#include "figures/scripts.hpp"
#include "figures/sweep_figures.hpp"
#include "scene/scene.hpp"

namespace fs = std::filesystem;
using namespace crackle::figures;

namespace {
fs::path dir(const std::string& name) { return crackle::test::fresh_dir("crackle_figures_lib_", name); }
void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}
bool python_has_matplotlib() {
  return std::system("/usr/bin/python3 -c 'import matplotlib, numpy' >/dev/null 2>&1") == 0;
}
}  // namespace

TEST(FigureScripts, FoundInTheGivenFolderOrTheSourceTreeAndThePythonsDefault) {
  const fs::path d = dir("lookup");
  write(d / "only_here.py", "\n");
  EXPECT_EQ(find_figure_scripts("only_here.py", d.string()), d.lexically_normal());
  EXPECT_TRUE(fs::exists(find_figure_scripts("common.py", d.string()) / "common.py")) << "found past the given folder";
  EXPECT_THROW(find_figure_scripts("no_such_script.py", d.string()), std::runtime_error);
  EXPECT_EQ(python_interpreter("/opt/py"), "/opt/py");
  const char* old = std::getenv("CRACKLE_PYTHON");
  const std::string saved = old ? old : "";
  ::setenv("CRACKLE_PYTHON", "/env/python", 1);
  EXPECT_EQ(python_interpreter(""), "/env/python");
  ::unsetenv("CRACKLE_PYTHON");
  EXPECT_EQ(python_interpreter(""), "/usr/bin/python3");
  if (old) ::setenv("CRACKLE_PYTHON", saved.c_str(), 1);
}

TEST(SweepFigures, RunsEveryScriptListsTheFailuresAndCopiesTheLatestFrame) {
  if (!python_has_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const fs::path d = dir("sweep");
  write(d / "analysis" / "analysis.json", "{}\n");
  write(d / "scripts" / "common.py", "\n");
  // A script gets the analysis and figure folders and prints the files it wrote.
  write(d / "scripts" / "fig_a.py",
        "import os, sys\nopen(os.path.join(sys.argv[2], 'a.png'), 'w').write(os.environ['MPLBACKEND'])\nprint('a.png')\n");
  write(d / "scripts" / "fig_b.py", "import sys\nsys.exit('deliberately broken')\n");
  write(d / "scripts" / "not_a_figure.py", "import sys\nsys.exit(1)\n");
  write(d / "runs" / "r" / "scene.toml", crackle::scene::to_toml(crackle::scene::parse_scene("", "test", {})));
  write(d / "runs" / "r" / "frames" / "frame_000001.png", "frame");
  FiguresOptions o;
  o.dir = (d / "analysis").string();
  o.out = (d / "fig").string();
  o.scripts = (d / "scripts").string();
  o.frames = (d / "runs").string();
  o.python = "/usr/bin/python3";
  o.pipe.quiet = true;
  const FiguresResult r = draw_sweep_figures(o);
  EXPECT_EQ(r.analysis, d / "analysis") << "a folder holding analysis.json is the analysis";
  EXPECT_EQ(r.scripts, 2U);
  EXPECT_EQ(crackle::test::slurp(d / "fig" / "a.png"), "Agg");
  ASSERT_EQ(r.failures.size(), 1U);
  EXPECT_EQ(r.failures[0].rfind("fig_b.py (exit 1):\n", 0), 0U) << r.failures[0];
  EXPECT_NE(r.failures[0].find("deliberately broken"), std::string::npos) << r.failures[0];
  ASSERT_EQ(r.produced.size(), 2U);
  EXPECT_EQ(r.produced[0], "a.png");
  EXPECT_EQ(r.produced[1].rfind("snapshot_", 0), 0U);
  EXPECT_EQ(crackle::test::slurp(d / "fig" / r.produced[1]), "frame");

  o.python = (d / "no_python").string();
  EXPECT_THROW(draw_sweep_figures(o), std::runtime_error);
  o.dir = (d / "none").string();
  EXPECT_THROW(draw_sweep_figures(o), std::runtime_error);
}

TEST(FitPlot, TheScriptGetsThePlotDataAndItsFailureIsReported) {
  const fs::path d = dir("fit");
  crackle::analysis::fit::Sample s;
  s.source = "test";
  for (int k = 1; k <= 40; ++k) {
    s.x.push_back(1.0 / (1.0 - (k - 0.5) / 40.0));
    s.line.push_back(static_cast<std::size_t>(k));
  }
  crackle::analysis::fit::FitOptions fo;
  fo.bootstrap = fo.gof = 0;
  fo.threads = 1;
  const auto r = crackle::analysis::fit::fit_dataset(s, fo);
  write(d / "ok" / "fit_plot.py", "import json, sys\nj = json.load(open(sys.argv[1]))\nopen(sys.argv[2], 'w').write('plot')\n");
  FitPlot p = draw_fit_plot(s, r, d / "out.png", "/usr/bin/python3", (d / "ok").string());
  EXPECT_TRUE(p.ok) << p.log;
  EXPECT_EQ(crackle::test::slurp(d / "out.png"), "plot");
  write(d / "bad" / "fit_plot.py", "import sys\nsys.exit('no matplotlib here')\n");
  p = draw_fit_plot(s, r, d / "out2.png", "/usr/bin/python3", (d / "bad").string());
  EXPECT_FALSE(p.ok);
  EXPECT_EQ(p.python, "/usr/bin/python3");
  EXPECT_NE(p.log.find("no matplotlib here"), std::string::npos) << p.log;
  p = draw_fit_plot(s, r, d / "out3.png", (d / "no_python").string(), (d / "ok").string());
  EXPECT_FALSE(p.ok);
  EXPECT_EQ(p.log, "could not start it");
}
