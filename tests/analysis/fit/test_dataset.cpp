// The `crackle fit` library beyond the reference tables: reading files and columns, every bad
// input refused with the file and line, determinism over thread counts, bounded supports (the
// same fits as `crackle analyze` on 1..N), and the KS conventions shared with fit_powerlaw.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "analysis/fit/dataset.hpp"
#include "analysis/fit_models.hpp"
#include "analysis/fit_powerlaw.hpp"

using namespace crackle::analysis;
using namespace crackle::analysis::fit;
namespace fs = std::filesystem;

namespace {

fs::path write_file(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("crackle_fit_test_" + name);
  std::ofstream(p) << text;
  return p;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

std::vector<double> powerlaw_sample(std::size_t n, double alpha, std::uint64_t seed,
                                    bool discrete) {
  Rng rng(seed);
  std::vector<double> x(n);
  for (auto& v : x)
    v = discrete ? static_cast<double>(sample_zeta(rng, alpha, 1))
                 : sample_powerlaw_cont(rng, alpha, 1.0);
  return x;
}

Sample as_sample(const std::vector<double>& x) {
  Sample s;
  s.source = "synthetic";
  s.x = x;
  for (std::size_t i = 0; i < x.size(); ++i) s.line.push_back(i + 1);
  return s;
}

}  // namespace

TEST(FitInput, OneNumberPerLineAndCsvColumns) {
  auto p = write_file("plain.txt", "# comment\n1\n\n2.5\n  3e2 \n");
  Sample s = read_sample(p.string());
  ASSERT_EQ(s.x.size(), 3u);
  EXPECT_EQ(s.x[2], 300.0);
  EXPECT_EQ(s.line[2], 5u);
  p = write_file("table.csv", "t,size,kept\n0.5,3,1\n0.7,\"10\",0\n");
  s = read_sample(p.string(), "size");
  ASSERT_EQ(s.x.size(), 2u);
  EXPECT_EQ(s.x[1], 10.0);
  s = read_sample(p.string(), "3");  // by number; the header is recognised as text
  EXPECT_EQ(s.x, (std::vector<double>{1.0, 0.0}));
  p = write_file("noheader.tsv", "1\t4\n2\t5\n");
  EXPECT_EQ(read_sample(p.string(), "2").x, (std::vector<double>{4.0, 5.0}));
  p = write_file("spaces.dat", "1 7\n2   8\n");
  EXPECT_EQ(read_sample(p.string(), "2").x, (std::vector<double>{7.0, 8.0}));
}

TEST(FitInput, BadFilesNameTheLineAndWhatWasExpected) {
  EXPECT_NE(
      error_of([] { read_sample("/nonexistent/x.txt"); }).find("/nonexistent/x.txt: no such file"),
      std::string::npos);
  auto p = write_file("text.txt", "1\n2\nthree\n");
  auto e = error_of([&] { read_sample(p.string()); });
  EXPECT_NE(e.find(":3: expected one number per line, got 'three'"), std::string::npos) << e;
  p = write_file("csv_plain.txt", "1,2\n");
  e = error_of([&] { read_sample(p.string()); });
  EXPECT_NE(e.find("--column"), std::string::npos) << e;
  p = write_file("nan.txt", "1\nnan\n");
  EXPECT_NE(error_of([&] { read_sample(p.string()); }).find(":2:"), std::string::npos);
  p = write_file("cols.csv", "a,b\n1,2\n3,x\n4\n");
  e = error_of([&] { read_sample(p.string(), "c"); });
  EXPECT_NE(e.find("no column 'c' in the header (columns: a, b)"), std::string::npos) << e;
  e = error_of([&] { read_sample(p.string(), "b"); });
  EXPECT_NE(e.find(":3: column b: expected a number, got 'x'"), std::string::npos) << e;
  e = error_of([&] { read_sample(p.string(), "0"); });
  EXPECT_NE(e.find("--column 0"), std::string::npos) << e;
  p = write_file("empty.txt", "# nothing\n");
  EXPECT_NE(error_of([&] { read_sample(p.string()); }).find("no numbers"), std::string::npos);
}

TEST(FitDataset, BadDataAreRefusedWithTheLine) {
  FitOptions o;
  o.bootstrap = 0;
  o.gof = 0;
  Sample s = as_sample({3, 4, -2, 5});
  EXPECT_NE(error_of([&] { fit_dataset(s, o); }).find("synthetic:3: negative value -2"),
            std::string::npos);
  s = as_sample(std::vector<double>(50, 7.0));
  EXPECT_NE(error_of([&] { fit_dataset(s, o); }).find("all 50 values equal 7"), std::string::npos);
  s = as_sample({1, 2, 2.5, 3});
  o.discrete = true;
  EXPECT_NE(error_of([&] { fit_dataset(s, o); }).find("synthetic:3: --discrete, but the value 2.5"),
            std::string::npos);
  o.discrete.reset();
  s = as_sample(powerlaw_sample(200, 2.5, 3, true));
  o.xmin = 1e6;
  EXPECT_NE(error_of([&] { fit_dataset(s, o); }).find("too few points above x_min = 1000000"),
            std::string::npos);
  o.xmin = 0.0;
  EXPECT_NE(error_of([&] { fit_dataset(s, o); }).find("--xmin 0"), std::string::npos);
  o.xmin.reset();
  s = as_sample({1, 2, 3, 4, 5});  // fewer than min_tail = 10 values in all
  EXPECT_NE(error_of([&] { fit_dataset(s, o); }).find("too few points"), std::string::npos);
}

TEST(FitDataset, SameResultForEveryThreadCount) {
  const Sample s = as_sample(powerlaw_sample(400, 2.3, 5, false));
  FitOptions o;
  o.bootstrap = 12;
  o.gof = 12;
  o.seed = 99;
  o.threads = 1;
  const auto a = to_json(fit_dataset(s, o)).dump();
  o.threads = 3;
  const auto b = to_json(fit_dataset(s, o)).dump();
  EXPECT_EQ(a, b);
  o.seed = 100;
  EXPECT_NE(to_json(fit_dataset(s, o)).dump(), a) << "the seed changes the bootstrap";
}

TEST(FitDataset, KsOfThePowerLawIsFitPowerlawsConvention) {
  for (const bool disc : {true, false}) {
    const auto x = powerlaw_sample(3000, 2.4, 8, disc);
    FitOptions o;
    o.bootstrap = 0;
    o.gof = 0;
    o.models = {Family::power_law};
    const auto r = fit_dataset(as_sample(x), o);
    PowerLawFit ref;
    if (disc) {
      std::vector<std::int64_t> xi(x.begin(), x.end());
      ref = fit_discrete_powerlaw_scan(xi, {10, std::numeric_limits<double>::infinity(), false});
    } else {
      ref = fit_continuous_powerlaw_scan(x, {10, std::numeric_limits<double>::infinity(), false});
    }
    EXPECT_EQ(r.xmin.value, ref.xmin);
    EXPECT_NEAR(r.models[0].params[0].value, ref.alpha, 1e-12);
    EXPECT_NEAR(r.models[0].ks, ref.ks, 1e-12);
    EXPECT_NEAR(r.models[0].log_likelihood, ref.log_likelihood,
                1e-8 * std::abs(ref.log_likelihood));
  }
}

TEST(FitDataset, BoundedSupportGivesAnalyzesFits) {
  // Burst sizes on 1..N as in a run: the stretched and exponential cutoffs are fit_cutoff_int's
  // (what `crackle analyze` reports), the power law fit_bounded_powerlaw's.
  Rng rng(21);
  std::vector<double> w;
  for (int k = 1; k <= 300; ++k)
    w.push_back(std::pow(k, -1.3) * std::exp(-std::pow(k / 30.0, 1.5)));
  const DiscreteSampler ds(1, w);
  std::vector<double> x(3000);
  for (auto& v : x) v = static_cast<double>(ds(rng));
  FitOptions o;
  o.bootstrap = 0;
  o.gof = 0;
  o.xmin = 1.0;
  o.xmax = 300.0;
  const auto r = fit_dataset(as_sample(x), o);
  std::vector<std::int64_t> xi(x.begin(), x.end());
  const CutoffFit c = fit_cutoff_int(xi, 1, 300);
  const auto& st = r.models[2];
  ASSERT_EQ(st.family, Family::stretched_cutoff);
  // The same optimiser on the same counts; only the order of summing Σ ln x differs (sorted here,
  // run order there), which moves Nelder–Mead's stopping point on the flat optimum by ~1e−8.
  EXPECT_NEAR(st.params[0].value, c.tau, 1e-6);
  EXPECT_NEAR(st.params[1].value, c.b, 1e-6 * c.b);
  EXPECT_NEAR(st.params[2].value, c.delta, 1e-6);
  EXPECT_NEAR(st.log_likelihood, c.log_likelihood, 1e-12 * std::abs(c.log_likelihood));
  EXPECT_NEAR(r.models[0].params[0].value, fit_bounded_powerlaw(xi, 1, 300).alpha, 1e-9);
  // Within its errors the law that made the data is found.
  EXPECT_NEAR(st.params[0].value, 1.3, 4.0 * c.se_tau);
  // A support longer than 1000 integers takes the generic fit (Euler–Maclaurin sums): the same
  // maximum of the same likelihood, up to the optimisers' tolerances.
  std::vector<double> w2;
  for (int k = 1; k <= 3000; ++k)
    w2.push_back(std::pow(k, -1.4) * std::exp(-std::pow(k / 200.0, 0.8)));
  const DiscreteSampler ds2(1, w2);
  std::vector<double> x2(3000);
  for (auto& v : x2) v = static_cast<double>(ds2(rng));
  o.xmax = 3000.0;
  const auto r2 = fit_dataset(as_sample(x2), o);
  const CutoffFit c2 = fit_cutoff_int(std::vector<std::int64_t>(x2.begin(), x2.end()), 1, 3000);
  EXPECT_NEAR(r2.models[2].log_likelihood, c2.log_likelihood, 1e-6 * std::abs(c2.log_likelihood));
  EXPECT_NEAR(r2.models[2].params[0].value, c2.tau, 1e-3);
  EXPECT_NEAR(r2.models[2].params[1].value, c2.b, 1e-3 * c2.b);
  EXPECT_NEAR(r2.models[2].params[2].value, c2.delta, 1e-3);
  const CutoffFit t2 =
      fit_cutoff_int(std::vector<std::int64_t>(x2.begin(), x2.end()), 1, 3000, 1.0);
  EXPECT_NEAR(r2.models[1].log_likelihood, t2.log_likelihood, 1e-6 * std::abs(t2.log_likelihood));
  EXPECT_NEAR(r2.models[0].params[0].value,
              fit_bounded_powerlaw(std::vector<std::int64_t>(x2.begin(), x2.end()), 1, 3000).alpha,
              1e-7);
  o.xmax = 300.0;
  // Bounded support with x_min from the scan: the truncated power law's KS at each candidate.
  o.xmin.reset();
  const auto s = fit_dataset(as_sample(x), o);
  EXPECT_GE(s.xmin.value, 1.0);
  ASSERT_FALSE(s.scan_xmin.empty());
  const auto best = std::min_element(s.scan_ks.begin(), s.scan_ks.end()) - s.scan_ks.begin();
  EXPECT_EQ(s.scan_xmin[static_cast<std::size_t>(best)], s.xmin.value);
}

TEST(FitDataset, TheTableNamesTheDataXminEveryLawAndTheRatios) {
  Sample s = as_sample(powerlaw_sample(400, 2.5, 11, true));
  FitOptions o;
  o.bootstrap = 0;
  o.gof = 0;
  o.threads = 1;
  const FitResult r = fit_dataset(s, o);
  const std::string t = to_table(r);
  EXPECT_EQ(t.rfind("crackle fit synthetic: 400 values, discrete (detected: every value is an integer; "
                    "--continuous to override)\nx_min = ", 0), 0U) << t;
  EXPECT_NE(t.find("(Clauset's KS scan), n_tail = "), std::string::npos) << t;
  EXPECT_NE(t.find("errors: bootstrap over the data, B = 0; p: semi-parametric bootstrap, 0 replicates per law"),
            std::string::npos) << t;
  EXPECT_NE(t.find("model                           log L       KS D      p  parameters (+- bootstrap sd)\n"),
            std::string::npos) << t;
  for (const auto& m : r.models) EXPECT_NE(t.find(std::string("\n") + family_label(m.family)), std::string::npos) << t;
  EXPECT_NE(t.find("\nlikelihood ratios on the tail"), std::string::npos) << t;
  EXPECT_EQ(t.back(), '\n');
}
