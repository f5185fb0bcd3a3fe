// crackle fit FILE through the executable (issue 22): the table and --json on reference data, the
// same output for every thread count, --plot, every bad input refused with exit 2 and a message
// naming the file and line or option, and the fit of a run's burst sizes giving the numbers that
// `crackle analyze` reports for that run.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "analysis/pipeline/synthetic_runs.hpp"
#include "run_crackle.hpp"
#include "test_files.hpp"

namespace fs = std::filesystem;
using crackle::test::run_crackle;

namespace {

std::string ref(const std::string& rel) {
  return std::string(CRACKLE_SOURCE_DIR) + "/tests/data/statistics_reference/" + rel;
}

nlohmann::json json_of(const std::string& out) {
  const auto b = out.find('{');
  return nlohmann::json::parse(out.substr(b));
}

const nlohmann::json& model(const nlohmann::json& j, const std::string& name) {
  for (const auto& m : j["models"])
    if (m["model"] == name) return m;
  throw std::runtime_error("no model " + name);
}

}  // namespace

TEST(FitCli, TableOnWordsSaysDiscreteAndPrintsEveryLaw) {
  const auto r = run_crackle("fit " + ref("clauset2009/words.txt") + " -B 10 --gof 10 -q");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(
      r.output.find("discrete (detected: every value is an integer; --continuous to override)"),
      std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("x_min = 7 +- "), std::string::npos) << r.output;
  for (const char* s :
       {"power law ", "PL x exp cutoff", "PL x stretched cutoff", "lognormal", "exponential",
        "alpha = 1.95273", "power law vs PL x exp cutoff", "nested, chi2_1", "Vuong"})
    EXPECT_NE(r.output.find(s), std::string::npos) << s << "\n" << r.output;
}

TEST(FitCli, JsonOnBlackoutsInThousands) {
  const auto r = run_crackle("fit " + ref("clauset2009/blackouts.txt") +
                             " --scale 1e-3 --continuous -B 20 --gof 20 --json");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = json_of(r.output);
  EXPECT_EQ(j["discrete"], false);
  EXPECT_EQ(j["discrete_detected"], false);
  EXPECT_NEAR(j["xmin"]["value"].get<double>(), 230.0, 1e-9);
  EXPECT_EQ(j["n_tail"]["value"].get<double>(), 59.0);
  const auto& pl = model(j, "power_law");
  EXPECT_NEAR(pl["params"]["alpha"]["value"].get<double>(), 2.272637, 2e-6);
  EXPECT_GT(pl["params"]["alpha"]["sd"].get<double>(), 0.0);
  EXPECT_EQ(pl["p_replicates"].get<int>() + pl["p_failed"].get<int>(), 20);
  EXPECT_EQ(j["models"].size(), 5u);
  EXPECT_EQ(j["comparisons"].size(), 10u);
}

TEST(FitCli, SameOutputForEveryThreadCount) {
  const std::string base =
      "fit " + ref("plfit/celegans-indegree.dat") + " -B 16 --gof 16 --seed 3 --json";
  const auto a = run_crackle(base + " -j 1"), b = run_crackle(base + " -j 2");
  ASSERT_EQ(a.code, 0) << a.output;
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_EQ(a.output, b.output);
}

TEST(FitCli, PlotDrawsAPngAndAPdf) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const auto d = crackle::test::fresh_dir("crackle_fit_", "plot");
  for (const char* name : {"words.png", "words.pdf"}) {
    const auto r = run_crackle("fit " + ref("clauset2009/words.txt") + " -B 4 --gof 0 -q --plot " +
                               (d / name).string());
    ASSERT_EQ(r.code, 0) << r.output;
    ASSERT_TRUE(fs::exists(d / name));
    EXPECT_GT(fs::file_size(d / name), 10000u);
  }
  const auto r =
      run_crackle("fit " + ref("clauset2009/blackouts.txt") +
                  " --scale 1e-3 --continuous -B 0 --gof 0 -q --plot " + (d / "b.png").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(d / "b.png"));
}

TEST(FitCli, BadInputExitsTwoWithAClearMessage) {
  const auto d = crackle::test::fresh_dir("crackle_fit_", "bad");
  std::ofstream(d / "text.txt") << "1\n2\n3\nfour\n";
  std::ofstream(d / "neg.txt") << "1\n2\n-3\n4\n";
  std::ofstream(d / "equal.txt") << "5\n5\n5\n5\n5\n5\n5\n5\n5\n5\n5\n5\n";
  std::ofstream(d / "few.txt") << "1\n2\n3\n4\n5\n6\n7\n8\n9\n10\n11\n12\n";
  std::ofstream(d / "t.csv") << "a,b\n1,2\n3,4\n";
  const std::pair<std::string, std::string> cases[] = {
      {"fit " + (d / "missing.txt").string(), "missing.txt: no such file"},
      {"fit " + (d / "text.txt").string(), "text.txt:4: expected one number per line, got 'four'"},
      {"fit " + (d / "neg.txt").string(), "neg.txt:3: negative value -3"},
      {"fit " + (d / "equal.txt").string(), "all 12 values equal 5"},
      {"fit " + (d / "few.txt").string() + " --xmin 8", "too few points above x_min = 8"},
      {"fit " + (d / "few.txt").string() + " --xmin abc",
       "--xmin abc: expected 'auto' or a positive number"},
      {"fit " + (d / "few.txt").string() + " --plot out.txt",
       "--plot out.txt: expected a file name ending in .png or .pdf"},
      {"fit " + (d / "t.csv").string() + " --column c",
       "no column 'c' in the header (columns: a, b)"},
      {"fit " + (d / "t.csv").string(), "(a table? choose a column with --column NAME|K)"},
      {"fit " + (d / "few.txt").string() + " --discrete --continuous", "excludes"},
      {"fit " + (d / "few.txt").string() + " --scale 0", "--scale 0: expected a positive number"},
  };
  for (const auto& [args, msg] : cases) {
    const auto r = run_crackle(args + " -B 0 --gof 0");
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(msg), std::string::npos) << args << "\n" << r.output;
  }
}

TEST(FitCli, BurstSizesOfARunGiveAnalyzesNumbers) {
  // One synthetic run (burst sizes ∝ Δ^−1.3 e^−(Δ/12)^1.5 on 1..N); `crackle analyze` fits the
  // stretched cutoff on 1..N to its coherence-filtered sizes; `crackle fit` on those sizes with
  // --xmin 1 --xmax N must give the same τ, b, δ (the same estimator: analysis::fit_cutoff_int;
  // only the summation order differs, ~1e−8).
  const auto d = crackle::test::fresh_dir("crackle_fit_", "analyze");
  crackle::test::SynthSpec s;
  s.N = 1000;
  s.b = 12.0;
  crackle::test::make_synthetic_run(d / "runs" / "m=2" / "seed=1", s);
  auto r =
      run_crackle("analyze " + (d / "runs").string() + " -o " + (d / "an").string() + " -B 0 -q");
  ASSERT_EQ(r.code, 0) << r.output;
  // fits.csv: limit,pool,m,observable,model,method,param,value,...
  std::map<std::string, double> analyze;
  {
    std::ifstream in(d / "an" / "fits.csv");
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::vector<std::string> f;
      std::stringstream ss(line);
      for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
      if (f.size() > 7 && f[3] == "burst_size" && f[4] == "powerlaw_stretched_cutoff" &&
          f[5] == "mle")
        analyze[f[6]] = std::stod(f[7]);
    }
  }
  ASSERT_EQ(analyze.count("tau"), 1u);
  // burst_series.csv: limit,m,run,t_start,size,kept; the fit sees the kept ones (column 5).
  {
    std::ifstream in(d / "an" / "burst_series.csv");
    std::ofstream out(d / "sizes.csv");
    std::string line;
    std::getline(in, line);
    out << "size\n";
    while (std::getline(in, line)) {
      std::vector<std::string> f;
      std::stringstream ss(line);
      for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
      if (f.size() == 6 && f[5] == "1") out << f[4] << "\n";
    }
  }
  r = run_crackle("fit " + (d / "sizes.csv").string() + " --column size --xmin 1 --xmax " +
                  std::to_string(s.N) + " -B 0 --gof 0 --json");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = json_of(r.output);
  const auto& st = model(j, "power_law_stretched_cutoff")["params"];
  EXPECT_NEAR(st["tau"]["value"].get<double>(), analyze["tau"], 1e-6);
  EXPECT_NEAR(st["b"]["value"].get<double>(), analyze["b"], 1e-6 * analyze["b"]);
  EXPECT_NEAR(st["delta"]["value"].get<double>(), analyze["delta"], 1e-6);
  EXPECT_TRUE(j["discrete"].get<bool>());
}
