// The analysis pipeline on synthetic run folders with known answers: a hand-made run whose
// bursts, filter, waiting times, crack-tip jumps, nucleations, damage profile and D are counted by
// hand, and an ensemble drawn from known laws whose exponents the fits must recover.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "analysis/pipeline/pipeline.hpp"
#include "analysis/pipeline/synthetic_runs.hpp"

namespace fs = std::filesystem;
using namespace crackle;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("crackle_pipeline_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// A CSV file as rows of name → cell.
std::vector<std::map<std::string, std::string>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> cols;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) cols.push_back(c);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::map<std::string, std::string> r;
    std::size_t i = 0;
    for (std::string c; std::getline(ls, c, ',') && i < cols.size(); ++i) r[cols[i]] = c;
    rows.push_back(r);
  }
  return rows;
}

model::BreakEvent ev(std::uint64_t step, std::uint32_t rank) {
  model::BreakEvent e;
  e.step = step;
  e.t = static_cast<double>(step) * 0.01;
  e.rank = rank;
  e.beam = rank;
  e.y = rank + 0.5;
  return e;
}

const nlohmann::json* find_fit(const nlohmann::json& a, const std::string& limit, const std::string& pool, double m,
                               const std::string& obs, const std::string& model, const std::string& method) {
  for (const auto& f : a["fits"])
    if (f["limit"] == limit && f["pool"] == pool && f["observable"] == obs && f["model"] == model &&
        f["method"] == method && (pool != "m" || f["m"].get<double>() == m))
      return &f;
  return nullptr;
}

double param(const nlohmann::json* f, const std::string& p, const char* what = "value") {
  if (!f || f->at("params")[p][what].is_null()) return std::nan("");
  return f->at("params")[p][what].get<double>();
}

}  // namespace

// N = 10 beams at heights rank + 0.5, L_c = 10, Δt = 0.01, t_corr = 0.1. Bursts:
//   {0} | {1, 2} | {8, 3} (h/Δ = 5/2 > 2: removed) | {4, 5} in one step | {6, 9} | {7}.
TEST(Pipeline, HandMadeRunGivesTheCountedAnswers) {
  const auto d = temp_dir("hand");
  const std::vector<model::BreakEvent> events = {ev(100, 0), ev(200, 1), ev(201, 2), ev(300, 8), ev(301, 3),
                                                 ev(400, 4), ev(400, 5), ev(500, 6), ev(505, 9), ev(600, 7)};
  const auto scene = test::scene_text(false, 2.0, 1, 24.0, 10.0, "[analysis]\nnucl_window_lo = 0.3\nnucl_window_hi = 0.8\n");
  test::write_run(d / "run1", scene, events, test::triangle_force(2.5, 7.0, 0.05), 10, 24.0, 10.0, 0.01);

  const auto dirs = pipeline::find_run_dirs(d);
  ASSERT_EQ(dirs.size(), 1u);
  const auto r = pipeline::load_run(dirs[0], d);
  EXPECT_EQ(r.limit, "stretching");
  EXPECT_EQ(r.N, 10u);
  EXPECT_NEAR(r.t_corr, 0.1, 1e-15);
  EXPECT_EQ(r.bursts, 6u);
  EXPECT_EQ(r.bursts_removed, 1u);
  EXPECT_EQ(r.sizes_all, (std::vector<std::int64_t>{1, 2, 2, 2, 2, 1}));
  EXPECT_EQ(r.sizes, (std::vector<std::int64_t>{1, 2, 2, 2, 1}));
  ASSERT_EQ(r.waiting.size(), 5u);
  const std::vector<double> T{1.0, 0.99, 0.99, 1.0, 0.95};
  for (std::size_t i = 0; i < T.size(); ++i) EXPECT_NEAR(r.waiting[i], T[i], 1e-9) << i;
  EXPECT_EQ(r.multi_break_steps, 1);
  EXPECT_EQ(r.breaks_in_multi_steps, 2);
  EXPECT_EQ(r.break_steps, 9);
  ASSERT_TRUE(r.has_peak);
  EXPECT_NEAR(r.t_peak, 2.5, 1e-9);
  EXPECT_NEAR(r.D, 0.3, 1e-12);  // ranks 0, 1, 2 broke before t = 2.5
  // Tip jumps: ranks 0, 1, 2, 3, 4, 5, 6 one beam each, then rank 7 jumps over the broken 8, 9 → 10.
  EXPECT_EQ(r.ctj, (std::vector<std::int64_t>{1, 1, 1, 1, 1, 1, 1, 3}));
  // Nucleations: rank 8 (FPZ top 2, tip 3, crack 0.35) and rank 9 (FPZ top 8, tip 7, crack 0.75).
  EXPECT_EQ(r.nucl, (std::vector<std::int64_t>{6, 1}));
  EXPECT_EQ(r.nucl_tip, (std::vector<std::int64_t>{5, 2}));
  // Profile right after rank 4 made the crack 0.55 L_c: tip 5, ranks 6..9 = intact, intact, broken, intact.
  ASSERT_TRUE(r.profile.taken);
  EXPECT_EQ(r.profile.tip, 5u);
  EXPECT_EQ(r.profile.broken, (std::vector<int>{0, 0, 1, 0}));
  EXPECT_EQ(r.fpz_at_profile, 3.0);

  pipeline::PipelineOptions opt;
  opt.bootstrap = 0;
  opt.quiet = true;
  const auto a = pipeline::run_pipeline({r}, opt, d / "analysis");
  for (const char* f : {"analysis.json", "runs.csv", "groups.csv", "burst_size.csv", "waiting_time.csv", "ctj.csv",
                        "nucleation.csv", "damage_profile.csv", "damage_vs_m.csv", "force.csv", "burst_series.csv",
                        "curves.csv", "fits.csv", "burst_size_collapse.csv"})
    EXPECT_TRUE(fs::exists(d / "analysis" / f)) << f;
  const auto runs_rows = read_csv(d / "analysis" / "runs.csv");
  ASSERT_EQ(runs_rows.size(), 1u);
  EXPECT_EQ(runs_rows[0].at("delta_max"), "2");  // the largest kept burst
  const auto groups = read_csv(d / "analysis" / "groups.csv");
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_EQ(groups[0].at("limit"), "stretching");
  EXPECT_NEAR(std::stod(groups[0].at("filter_fraction")), 1.0 / 6.0, 1e-9);
  EXPECT_NEAR(std::stod(groups[0].at("D_mean")), 0.3, 1e-12);
  EXPECT_EQ(groups[0].at("multi_break_steps"), "1");
  // The burst-size density: 4 bursts of 2 and 2 of 1 in the unfiltered list; 3 of 2, 2 of 1 kept.
  long n2 = 0;
  for (const auto& row : read_csv(d / "analysis" / "burst_size.csv"))
    if (row.at("variant") == "filtered" && row.at("bin_lo") == "2") n2 = std::stol(row.at("count"));
  EXPECT_EQ(n2, 3);
  const auto profile = read_csv(d / "analysis" / "damage_profile.csv");
  ASSERT_EQ(profile.size(), 4u);
  EXPECT_EQ(profile[2].at("d"), "1");
  EXPECT_EQ(a["groups"][0]["bursts_removed"], 1);
  // A second analysis replaces the folder; a foreign folder is never replaced.
  EXPECT_NO_THROW(pipeline::run_pipeline({r}, opt, d / "analysis"));
  fs::create_directories(d / "foreign");
  std::ofstream(d / "foreign" / "notes.txt") << "mine";
  EXPECT_THROW(pipeline::run_pipeline({r}, opt, d / "foreign"), std::runtime_error);
  EXPECT_TRUE(fs::exists(d / "foreign" / "notes.txt"));
}

// The same breaks in a quasi-static run: load advances to δ = k² at t = k − 0.01 (k = 1..6), each
// relaxed at t = k + 0.1. The avalanches are the breaks of one load advance, whatever their
// spacing in time: {0} | {1, 2} | {8, 3} | {4, 5} | {6, 9} | {7}. With t_corr = 0.005, shorter than
// every gap between break steps, the bursts are single breaks but for {4, 5} (one step). The
// loading times between avalanches are Δδ/v0 = (2k + 1)/0.5 for k = 1..5, whatever the clock did
// in between.
TEST(Pipeline, QuasiStaticAvalanchesAreCountedPerLoadAdvanceWithoutAWindow) {
  const auto d = temp_dir("avalanche");
  const std::vector<model::BreakEvent> events = {ev(100, 0), ev(200, 1), ev(201, 2), ev(300, 8), ev(301, 3),
                                                 ev(400, 4), ev(400, 5), ev(500, 6), ev(505, 9), ev(600, 7)};
  std::vector<model::ForceSample> force;
  auto add = [&](double t, double defl, double F, bool eq) {
    model::ForceSample s;
    s.step = static_cast<std::uint64_t>(std::lround(t * 100.0));
    s.t = t;
    s.deflection = defl;
    s.f_elastic = F;
    s.equilibrium = eq;
    force.push_back(s);
  };
  add(0.0, 0.0, 0.0, true);
  for (int k = 1; k <= 6; ++k) {
    add(k - 0.01, k * k, 0.1 * k, true);         // the break point of advance k
    add(k + 0.02, k * k, 0.1 * k, false);        // inside its avalanche
    add(k + 0.1, k * k, 0.1 * k - 0.05, true);   // relaxed
  }
  const auto scene = test::scene_text(false, 2.0, 1, 24.0, 10.0, "[plates]\nspeed = 0.5\n[analysis]\nt_corr = 0.005\n");
  test::write_run(d / "run1", scene, events, force, 10, 24.0, 10.0, 0.01);
  const auto dirs = pipeline::find_run_dirs(d);
  ASSERT_EQ(dirs.size(), 1u);
  const auto r = pipeline::load_run(dirs[0], d);
  EXPECT_EQ(r.avalanches, (std::vector<std::int64_t>{1, 2, 2, 2, 2, 1}));
  ASSERT_EQ(r.waiting_load.size(), 5u);
  for (int k = 1; k <= 5; ++k) EXPECT_NEAR(r.waiting_load[k - 1], (2.0 * k + 1.0) / 0.5, 1e-12) << k;
  EXPECT_EQ(r.sizes_all, (std::vector<std::int64_t>{1, 1, 1, 1, 1, 2, 1, 1, 1}));
  pipeline::PipelineOptions opt;
  opt.bootstrap = 0;
  opt.quiet = true;
  const auto a = pipeline::run_pipeline({r}, opt, d / "analysis");
  const auto* f = find_fit(a, "stretching", "m", 2.0, "avalanche_size", "powerlaw_stretched_cutoff", "mle");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->at("n").get<double>(), 6.0);
  EXPECT_NEAR(f->at("extra").at("single_fraction").get<double>(), 2.0 / 6.0, 1e-12);
  EXPECT_NEAR(f->at("extra").at("mean_size").get<double>(), 10.0 / 6.0, 1e-12);
  const auto* w = find_fit(a, "stretching", "m", 2.0, "waiting_load", "powerlaw_exp_cutoff", "mle");
  ASSERT_NE(w, nullptr);
  // Log bins from the lowest loading time, 6, at 5 per decade: [6, 9.51) holds 1, [9.51, 15.1) 2 and
  // [15.1, 23.9) 2; the density is highest in the second, so the fit starts there: 10, 14, 18, 22.
  EXPECT_EQ(w->at("n").get<double>(), 4.0);
  EXPECT_NEAR(w->at("extra").at("T_min").get<double>(), 6.0 * std::pow(10.0, 0.2), 1e-9);
  long n2 = 0;
  for (const auto& row : read_csv(d / "analysis" / "burst_size.csv"))
    if (row.at("variant") == "avalanche" && row.at("bin_lo") == "2") n2 = std::stol(row.at("count"));
  EXPECT_EQ(n2, 4);
  // A driven run (no equilibria) has no avalanches and no avalanche fit.
  for (auto& s : force) s.equilibrium = false;
  test::write_run(d / "run1", scene, events, force, 10, 24.0, 10.0, 0.01);
  const auto rd = pipeline::load_run(dirs[0], d);
  EXPECT_TRUE(rd.avalanches.empty());
  EXPECT_TRUE(rd.waiting_load.empty());
  const auto ad = pipeline::run_pipeline({rd}, opt, d / "analysis");
  EXPECT_EQ(find_fit(ad, "stretching", "m", 2.0, "avalanche_size", "powerlaw_stretched_cutoff", "mle"), nullptr);
  EXPECT_EQ(find_fit(ad, "stretching", "m", 2.0, "waiting_load", "powerlaw_exp_cutoff", "mle"), nullptr);
}

TEST(Pipeline, FindsOnlyCompleteRunsAndGroupsByLimitAndM) {
  const auto d = temp_dir("find");
  test::SynthSpec s;
  s.N = 60;
  s.b = 5;
  for (const bool bending : {false, true})
    for (const double m : {2.0, 4.0}) {
      s.bending = bending;
      s.m = m;
      test::make_synthetic_run(d / (bending ? "b" : "s") / fmt::format("m={}", m) / "seed=1", s);
    }
  // Not complete: a partial folder, and a folder without summary.json.
  test::make_synthetic_run(d / "s" / "m=2" / "seed=2.partial", s);
  test::make_synthetic_run(d / "s" / "m=2" / "seed=3", s);
  fs::remove(d / "s" / "m=2" / "seed=3" / "summary.json");
  const auto dirs = pipeline::find_run_dirs(d);
  ASSERT_EQ(dirs.size(), 4u);
  std::vector<pipeline::RunData> runs;
  for (const auto& p : dirs) runs.push_back(pipeline::load_run(p, d));
  std::map<std::string, int> count;
  for (const auto& r : runs) ++count[fmt::format("{} {}", r.limit, r.m)];
  EXPECT_EQ(count["bending 2"], 1);
  EXPECT_EQ(count["bending 4"], 1);
  EXPECT_EQ(count["stretching 2"], 1);
  EXPECT_EQ(count["stretching 4"], 1);
  EXPECT_EQ(pipeline::limit_of_lambda_eps(0.05), "stretching");
  EXPECT_EQ(pipeline::limit_of_lambda_eps(1.0), "bending");
}

// An ensemble from known laws: Δ ∝ Δ^−1.3 e^−(Δ/b_m)^1.5 with b_m growing with m, T ∝ T^−1.8 e^−T/5
// above t_corr, and D(m) = 0.05 + 0.5 m^−1.5. The fits recover them within their errors.
TEST(Pipeline, RecoversKnownExponentsOfASyntheticEnsemble) {
  const auto d = temp_dir("ensemble");
  const std::vector<double> ms{2, 4, 8, 16};
  for (std::size_t i = 0; i < ms.size(); ++i)
    for (std::int64_t seed = 1; seed <= 4; ++seed) {
      test::SynthSpec s;
      s.m = ms[i];
      s.seed = seed;
      s.N = 400;
      s.b = 4.0 * std::pow(2.0, static_cast<double>(i) / 2.0);
      s.D = 0.05 + 0.5 * std::pow(ms[i], -1.5);
      test::make_synthetic_run(d / fmt::format("m={}", ms[i]) / fmt::format("seed={}", seed), s);
    }
  std::vector<pipeline::RunData> runs;
  for (const auto& p : pipeline::find_run_dirs(d)) runs.push_back(pipeline::load_run(p, d));
  ASSERT_EQ(runs.size(), 16u);
  pipeline::PipelineOptions opt;
  opt.bootstrap = 12;
  opt.quiet = true;
  const auto a = pipeline::run_pipeline(runs, opt, d / "analysis");

  // D(m): exact up to the rounding of D N to whole beams.
  const auto* dm = find_fit(a, "stretching", "limit", 0, "damage_vs_m", "offset_powerlaw", "wlsq");
  ASSERT_NE(dm, nullptr);
  EXPECT_EQ((*dm)["status"], "ok");
  EXPECT_NEAR(param(dm, "mu"), 1.5, 0.05);
  EXPECT_NEAR(param(dm, "B"), 0.05, 0.005);
  EXPECT_NEAR(param(dm, "A"), 0.5, 0.03);

  // Burst sizes: the shared-exponent MLE over m, and every per-m MLE within 4 bootstrap errors.
  const auto* j = find_fit(a, "stretching", "all", 0, "burst_size", "powerlaw_stretched_cutoff_shared", "mle");
  ASSERT_NE(j, nullptr);
  ASSERT_EQ((*j)["status"], "ok");
  const double se_tau = param(j, "tau", "se_boot");
  ASSERT_TRUE(std::isfinite(se_tau) && se_tau > 0 && se_tau < 0.2) << se_tau;
  EXPECT_NEAR(param(j, "tau"), 1.3, std::max(4 * se_tau, 0.05));
  EXPECT_NEAR(param(j, "delta"), 1.5, std::max(4 * param(j, "delta", "se_boot"), 0.1));
  for (const double m : ms) {
    const auto* f = find_fit(a, "stretching", "m", m, "burst_size", "powerlaw_stretched_cutoff", "mle");
    ASSERT_NE(f, nullptr);
    EXPECT_NEAR(param(f, "tau"), 1.3, 4 * param(f, "tau", "se_boot") + 0.02) << "m = " << m;
  }
  // The collapse exponents are close to the exact constraint of a normalised P with Δ̄ = ⟨Δ⟩
  // (α = 1/(2−τ) ≈ 1.43 asymptotically; larger at these small cutoffs, docs/statistics.md §7.1).
  const auto* c = find_fit(a, "stretching", "all", 0, "burst_size", "collapse", "houdayer_hartmann");
  ASSERT_NE(c, nullptr);
  ASSERT_EQ((*c)["status"], "ok");
  EXPECT_GT(param(c, "alpha"), 1.0);
  EXPECT_LT(param(c, "alpha"), 2.5);
  EXPECT_LT(param(c, "beta"), -0.8);
  EXPECT_GT(param(c, "beta"), -5.0);

  // Waiting times: τ_T = 1.8 from the pooled MLE.
  const auto* w = find_fit(a, "stretching", "all", 0, "waiting_time", "powerlaw_stretched_cutoff", "mle");
  ASSERT_NE(w, nullptr);
  EXPECT_NEAR(param(w, "tau"), 1.8, std::max(4 * param(w, "tau", "se_boot"), 0.05));

  // Nothing filtered, no multi-break steps; the validation rows exist and carry the run counts.
  EXPECT_EQ(a["limits"]["stretching"]["filter_fraction"].get<double>(), 0.0);
  EXPECT_EQ(a["limits"]["stretching"]["multi_break_steps"].get<long>(), 0);
  bool found = false;
  for (const auto& r : a["validation"])
    if (r["quantity"].get<std::string>().rfind("μ^s", 0) == 0) {
      found = true;
      EXPECT_EQ(r["runs"], 16);
      EXPECT_NEAR(r["value"].get<double>(), 1.5, 0.05);
    }
  EXPECT_TRUE(found);
  // Every fitted pmf drawn on the integers 1..N (the curves the figures plot) sums to one.
  std::map<std::string, double> sums;
  for (const auto& row : read_csv(d / "analysis" / "curves.csv")) {
    const std::string obs = row.at("observable"), method = row.at("method"), model = row.at("model");
    if (method != "mle" || (obs != "burst_size" && obs != "ctj" && obs != "nucleation")) continue;
    sums[row.at("limit") + " " + row.at("pool") + " " + row.at("m") + " " + obs + " " + model] += std::stod(row.at("y"));
  }
  EXPECT_GE(sums.size(), 8u);
  for (const auto& [k, v] : sums) EXPECT_NEAR(v, 1.0, 1e-6) << k;
  const std::string md = pipeline::validation_markdown(a);
  EXPECT_NE(md.find("| V2 | μ^s"), std::string::npos);
  EXPECT_NE(md.find("1.9 ± 0.1"), std::string::npos);
}

// The waiting-time fit integrates its normaliser numerically: it agrees with the closed form
// (b^{1−τ}/δ) Γ((1−τ)/δ, (x_min/b)^δ) wherever that is accurate, and recovers τ near 1, where the
// closed form's Γ(s, x) for 0 < s ≪ 1 cancels catastrophically.
TEST(Pipeline, WaitingTimeNormaliserAndFitNearTauOne) {
  double worst = 0.0;
  for (const double tau : {-3.0, 0.3, 0.8, 1.5, 1.9, 2.5, 4.0})
    for (const double b : {0.5, 5.0, 100.0, 1e4})
      for (const double d : {0.05, 0.3, 1.0, 1.5, 5.0, 30.0}) {
        const double s = (1.0 - tau) / d;
        if (s > 0.0 && s < 0.05) continue;  // the region where the closed form is unreliable
        const double lib = analysis::log_norm_cutoff_cont(tau, b, d, 0.1);
        const double q = pipeline::log_norm_cutoff_quad(tau, std::log(b), d, std::log(0.1));
        worst = std::max(worst, std::abs(lib - q) / std::max(1.0, std::abs(lib)));
      }
  EXPECT_LT(worst, 2e-4);

  // τ = 1.05, exponential cutoff at b = 20, x ≥ 0.1: a Pareto proposal accepted with e^{−x/b}.
  analysis::Rng rng(11);
  std::vector<double> x;
  while (x.size() < 3000) {
    const double v = 0.1 * std::pow(1.0 - rng.uniform(), -1.0 / 0.05);
    if (rng.uniform() < std::exp(-(v - 0.1) / 20.0)) x.push_back(v);
  }
  const auto f = pipeline::fit_cutoff_cont_quad(x, 0.1, 1.0);
  ASSERT_TRUE(std::isfinite(f.se_tau));
  EXPECT_NEAR(f.tau, 1.05, 4 * f.se_tau + 0.01);
  EXPECT_NEAR(f.b, 20.0, 4 * f.se_b + 1.0);
  EXPECT_NEAR(f.log_likelihood, analysis::cutoff_loglik_cont(x, f.tau, f.b, 1.0, 0.1), 0.05);
  const auto g = pipeline::fit_cutoff_cont_quad(x, 0.1);  // δ free: close to 1
  EXPECT_NEAR(g.tau, 1.05, 4 * g.se_tau + 0.02);
  EXPECT_NEAR(g.delta, 1.0, 4 * g.se_delta + 0.05);
}
