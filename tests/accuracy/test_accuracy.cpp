// The accuracy study (issue 6) on synthetic runs: paired error and scatter, the τ fit, the Pareto
// front, the recommendation, effect cost shares, the plan and the tidy table.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <sstream>

#include "accuracy/study.hpp"
#include "physics/integrator.hpp"

using namespace crackle::accuracy;
namespace scene = crackle::scene;
using crackle::model::BreakEvent;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

BreakEvent ev(std::uint64_t step, double t, std::uint32_t rank, double y) {
  BreakEvent e;
  e.step = step;
  e.t = t;
  e.rank = rank;
  e.beam = rank;
  e.y = y;
  return e;
}

/// A complete synthetic run: the five per-run observables, some burst sizes and a cost.
RunObs run(double force, double time, double damage, double residual, std::vector<std::int64_t> sizes, double wall,
           std::uint64_t steps = 1000, std::map<std::string, double> phases = {{"beams", 1.0}, {"contacts", 3.0}}) {
  RunObs r;
  r.ok = true;
  r.x = {force, time, damage, static_cast<double>(sizes.size()), kNaN, residual};
  r.sizes = std::move(sizes);
  r.n_breakable = 30;
  r.x[tau] = fit_tau(r.sizes, r.n_breakable).tau;
  r.wall_s = wall;
  r.steps = steps;
  r.steps_per_s = 360.0 * static_cast<double>(steps) / wall;
  r.phase_seconds = std::move(phases);
  r.dt = 0.01;
  return r;
}

/// Sizes drawn from p(k) ∝ k^-alpha on 1..kmax (deterministic).
std::vector<std::int64_t> powerlaw_sizes(double alpha, std::int64_t kmax, std::size_t n, unsigned seed) {
  std::vector<double> w;
  for (std::int64_t k = 1; k <= kmax; ++k) w.push_back(std::pow(static_cast<double>(k), -alpha));
  std::mt19937_64 rng(seed);
  std::discrete_distribution<std::int64_t> d(w.begin(), w.end());
  std::vector<std::int64_t> x(n);
  for (auto& v : x) v = d(rng) + 1;
  return x;
}
}  // namespace

TEST(AccuracyStats, MeanAndSampleStdSkipNonFinite) {
  EXPECT_DOUBLE_EQ(mean({1.0, 2.0, 3.0, kNaN}), 2.0);
  EXPECT_DOUBLE_EQ(sample_std({1.0, 2.0, 3.0, kNaN}), 1.0);
  EXPECT_TRUE(std::isnan(mean({kNaN})));
  EXPECT_TRUE(std::isnan(sample_std({4.0})));
}

TEST(AccuracyStats, PairedErrorIsSeparatedFromScatter) {
  // A constant shift of 0.1 on a reference that scatters by 1 over the seeds: the paired error is
  // exactly the shift with zero standard error, although the unpaired means differ by as much.
  const std::vector<double> ref{1.0, 2.0, 3.0};
  const std::vector<double> x{1.1, 2.1, 3.1};
  const Comparison c = compare_paired(x, ref);
  EXPECT_NEAR(c.error, 0.1, 1e-12);
  EXPECT_NEAR(c.error_se, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.scatter, 1.0);
  EXPECT_DOUBLE_EQ(c.reference, 2.0);
  EXPECT_NEAR(c.mean, 2.1, 1e-12);
  EXPECT_EQ(c.n, 3u);
  EXPECT_TRUE(c.below);
  // A shift larger than the scatter fails.
  EXPECT_FALSE(compare_paired({2.5, 3.5, 4.5}, ref).below);
}

TEST(AccuracyStats, PairedErrorDropsIncompletePairs) {
  const Comparison c = compare_paired({1.5, kNaN, 3.0}, {1.0, 2.0, 2.0});
  EXPECT_EQ(c.n, 2u);
  EXPECT_DOUBLE_EQ(c.error, 0.75);                                   // (0.5 + 1.0) / 2
  EXPECT_NEAR(c.error_se, std::sqrt(0.125) / std::sqrt(2.0), 1e-12);  // std(0.5, 1.0)/√2
  EXPECT_NEAR(c.scatter, std::sqrt(1.0 / 3.0), 1e-12);               // all three reference seeds
  EXPECT_THROW((void)compare_paired({1.0}, {1.0, 2.0}), std::invalid_argument);
}

TEST(AccuracyStats, BelowScatterNeedsFiniteNumbers) {
  EXPECT_TRUE(below_scatter(0.0, 0.0));  // an observable that never varies, reproduced exactly
  EXPECT_FALSE(below_scatter(1e-9, 0.0));
  EXPECT_TRUE(below_scatter(-0.5, 0.5));
  EXPECT_FALSE(below_scatter(kNaN, 1.0));
  EXPECT_FALSE(below_scatter(0.1, kNaN));
}

TEST(AccuracyStats, TauFitRecoversTheExponent) {
  const auto x = powerlaw_sizes(1.6, 30, 20000, 7);
  const TauFit f = fit_tau(x, 30);
  EXPECT_NEAR(f.tau, 1.6, 4 * f.sigma);
  EXPECT_LT(f.sigma, 0.05);
  EXPECT_EQ(f.n, x.size());
  EXPECT_TRUE(std::isnan(fit_tau({1, 2, 3}, 30).tau));           // too few
  EXPECT_TRUE(std::isnan(fit_tau({2, 2, 2, 2, 2, 2}, 30).tau));  // one distinct size
  EXPECT_TRUE(std::isnan(fit_tau({1, 2, 3, 4, 5}, 1).tau));      // no support
}

TEST(AccuracyPareto, KeepsOnlyNonDominatedPoints) {
  //                 0     1     2     3     4     5 (dup of 1)  6 (NaN)
  const std::vector<double> cost{1.0, 2.0, 3.0, 2.5, 0.5, 2.0, kNaN};
  const std::vector<double> err{5.0, 1.0, 0.1, 2.0, 9.0, 1.0, 0.0};
  const auto f = pareto_front(cost, err);
  const std::vector<bool> expect{true, true, true, false, true, true, false};
  EXPECT_EQ(f, expect);
  EXPECT_EQ(pareto_front({}, {}), std::vector<bool>{});
  EXPECT_THROW((void)pareto_front({1.0}, {}), std::invalid_argument);
  // Equal cost, different error: the larger error is dominated.
  EXPECT_EQ(pareto_front({1.0, 1.0}, {1.0, 2.0}), (std::vector<bool>{true, false}));
}

TEST(AccuracyRecommendation, CheapestPassingWins) {
  EXPECT_EQ(cheapest_passing({10.0, 3.0, 1.0, 2.0}, {true, true, false, true}), std::optional<std::size_t>(3));
  EXPECT_EQ(cheapest_passing({10.0, kNaN}, {true, true}), std::optional<std::size_t>(0));
  EXPECT_FALSE(cheapest_passing({1.0, 2.0}, {false, false}).has_value());
}

TEST(AccuracyCost, ShareFromFractionsInsideRuns) {
  // With the effect its phases take 3 of 4 s of the step; without, 2 of 3 s (the other phases
  // still take 1 s): the effect costs a quarter of the step. Slowing every phase of either run
  // alike (a busy machine) changes no fraction, hence not the share.
  const std::map<std::string, double> with{{"beams", 1.0}, {"contacts", 3.0}}, without{{"beams", 1.0}, {"contacts", 2.0}};
  const std::map<std::string, double> busy{{"beams", 3.0}, {"contacts", 6.0}};
  EXPECT_DOUBLE_EQ(phase_fraction(with, {"contacts"}), 0.75);
  EXPECT_DOUBLE_EQ(phase_fraction(with, {"contacts", "plates"}), 0.75);  // a phase the run lacks counts 0
  EXPECT_TRUE(std::isnan(phase_fraction({}, {"contacts"})));
  EXPECT_NEAR(cost_share(phase_fraction(with, {"contacts"}), phase_fraction(without, {"contacts"})), 0.25, 1e-12);
  EXPECT_NEAR(cost_share(phase_fraction(with, {"contacts"}), phase_fraction(busy, {"contacts"})), 0.25, 1e-12);
  EXPECT_NEAR(cost_share(0.5, 0.5), 0.0, 1e-12);
  EXPECT_TRUE(std::isnan(cost_share(1.0, 0.5)));
}

TEST(AccuracyCost, PerStepShareNormalisesTheRunLength) {
  // With the effect: 4 s over 1000 steps; without: 3 s over 1500 steps (the run lasted longer).
  EXPECT_NEAR(cost_share_per_step(4.0, 1000.0, 3.0, 1500.0), 0.5, 1e-12);
  EXPECT_NEAR(cost_share_per_step(4.0, 1000.0, 4.0, 1000.0), 0.0, 1e-12);
  EXPECT_TRUE(std::isnan(cost_share_per_step(0.0, 1000.0, 1.0, 1000.0)));
}

TEST(AccuracyRun, ObservablesFromSummaryAndEvents) {
  nlohmann::json s = {{"peak_force", 0.2}, {"peak_time", 300.0}, {"damage_at_peak", 0.25}, {"dt", 0.01},
                      {"steps", 1000},     {"wall_time_s", 2.0}, {"grain_steps_per_s", 1.8e5},
                      {"multi_break_steps", 1}, {"stop_reason", "broken"},
                      {"energy", {{"relative_residual", 1e-3}}},
                      {"specimen", {{"breakable_beams", 10}}},
                      {"phase_seconds", {{"beams", 0.5}, {"contacts", 1.0}}}};
  // Bursts at t_corr = 0.1: {0, 0.05} | {1.0} | {2.0, 2.01, 2.02} with a jump of 20 l_p (incoherent at c = 2).
  const std::vector<BreakEvent> e{ev(0, 0.0, 0, 0.5),    ev(5, 0.05, 1, 1.0),    ev(100, 1.0, 2, 1.5),
                                  ev(200, 2.0, 3, 2.0),  ev(201, 2.01, 4, 22.0), ev(202, 2.02, 5, 2.5)};
  const RunObs r = observe_run(s, e, 0.1, 2.0, 0.5);
  EXPECT_TRUE(r.ok);
  EXPECT_DOUBLE_EQ(r.x[peak_force], 0.2);
  EXPECT_DOUBLE_EQ(r.x[peak_time], 150.0);  // at half the base speed... compared as t·v0/v0_base
  EXPECT_DOUBLE_EQ(r.x[damage_at_peak], 0.25);
  EXPECT_DOUBLE_EQ(r.x[energy_residual], 1e-3);
  EXPECT_DOUBLE_EQ(r.x[bursts], 2.0);
  EXPECT_EQ(r.sizes, (std::vector<std::int64_t>{2, 1}));
  EXPECT_EQ(r.n_breakable, 10);
  EXPECT_EQ(r.steps, 1000u);
  EXPECT_EQ(r.multi_break_steps, 1u);
  EXPECT_EQ(r.stop_reason, "broken");
  EXPECT_DOUBLE_EQ(r.phase_seconds.at("contacts"), 1.0);
  // A wider coherence length keeps the incoherent burst.
  EXPECT_DOUBLE_EQ(observe_run(s, e, 0.1, 20.0, 1.0).x[bursts], 3.0);
  EXPECT_THROW((void)observe_run(s, e, 0.0, 2.0, 1.0), std::invalid_argument);
}

TEST(AccuracyPlan, FamiliesAndReferences) {
  const scene::SceneDef base = scene::parse_scene("", "base", base_overrides());
  const Plan p = make_plan(Preset::full, base);
  EXPECT_EQ(p.seeds, (std::vector<std::int64_t>{1, 2, 3, 4}));
  ASSERT_EQ(p.families.size(), 5u);
  EXPECT_EQ(p.settings[0].name, "base");
  EXPECT_TRUE(p.settings[0].overrides.empty());
  std::set<std::string> names;
  for (const auto& s : p.settings) EXPECT_TRUE(names.insert(s.name).second) << s.name;
  for (const auto& f : p.families) {
    EXPECT_EQ(f.members.size(), f.values.size());
    EXPECT_NE(std::find(f.members.begin(), f.members.end(), f.reference), f.members.end()) << f.knob;
    EXPECT_NE(std::find(f.members.begin(), f.members.end(), 0u), f.members.end()) << f.knob << " lacks the base";
  }
  auto ref_name = [&](std::size_t fi) { return p.settings[p.families[fi].reference].name; };
  EXPECT_EQ(p.families[0].knob, "time_step");
  // The time-step reference is the smallest Δt in units of 1/ω_max: fraction × the scheme's limit.
  {
    const auto& f = p.families[0];
    auto h = [&](std::size_t s) {
      const auto d = scene::parse_scene(scene::to_toml(base), "base.toml", p.settings[s].overrides);
      return d.integrator.dt_fraction * crackle::physics::stability_limit_h(d.integrator.scheme, d.integrator.gear_c0);
    };
    for (const auto m : f.members) EXPECT_LE(h(f.reference), h(m)) << p.settings[m].name;
    EXPECT_NE(ref_name(0), "base");
  }
  EXPECT_EQ(p.families[1].knob, "loading_speed");
  EXPECT_EQ(ref_name(1), "quasi_static");  // the v0 → 0 limit, not the slowest speed
  EXPECT_EQ(p.families[2].knob, "resolution");
  EXPECT_EQ(ref_name(2), "cells_16");
  EXPECT_EQ(p.families[3].knob, "effects");
  EXPECT_EQ(ref_name(3), "base");
  EXPECT_EQ(p.families[3].members.size(), 5u);
  // The bonded-overlap family: exact (the base, the reference) against shared_edge.
  EXPECT_EQ(p.families[4].knob, "bonded_overlap");
  EXPECT_EQ(ref_name(4), "base");
  ASSERT_EQ(p.families[4].members.size(), 2u);
  EXPECT_EQ(scene::parse_scene(scene::to_toml(base), "base.toml", run_overrides(p.settings[p.families[4].members[1]], 2, 1))
                .contact.bonded_overlap,
            "shared_edge");

  // The slow run gets a proportionally later t_max and its peak time is compared at the base speed.
  const auto slow_it = std::find_if(p.settings.begin(), p.settings.end(), [](const auto& st) { return st.name == "v0_0.001"; });
  ASSERT_NE(slow_it, p.settings.end());
  EXPECT_NEAR(slow_it->speed_ratio, 1.0 / 3.0, 1e-12);
  // The quasi-static reference keeps the base clock (loading time δ/v0 at the base speed).
  const auto& qs = p.settings[p.families[1].reference];
  EXPECT_DOUBLE_EQ(qs.speed_ratio, 1.0);
  EXPECT_EQ(scene::parse_scene(scene::to_toml(base), "base.toml", run_overrides(qs, 2, 1)).plates.driving, "quasi_static");
  // Every run's scene is valid, and the resolution run scales exactly the keys measured in cells.
  for (const auto& s : p.settings) {
    const auto d = scene::parse_scene(scene::to_toml(base), "base.toml", run_overrides(s, 2, 1));
    EXPECT_EQ(d.specimen.seed, 2);
    EXPECT_EQ(d.breaking.seed, 2);
    EXPECT_EQ(d.run.threads, 1);
    if (s.name == "v0_0.001") {
      EXPECT_DOUBLE_EQ(d.plates.speed, 1e-3);
      EXPECT_NEAR(d.run.t_max, 3.0 * base.run.t_max, 1e-9);
    }
    if (s.name == "cells_16") {
      EXPECT_DOUBLE_EQ(d.specimen.cell_size, 0.75);
      EXPECT_DOUBLE_EQ(d.damping.beam_eta, 0.75 * base.damping.beam_eta);
      EXPECT_DOUBLE_EQ(d.material.min_contact_length, 0.75 * base.material.min_contact_length);
      EXPECT_DOUBLE_EQ(d.contact.skin, 0.75 * base.contact.skin);
      EXPECT_DOUBLE_EQ(d.analysis.coherence, 0.75 * base.analysis.coherence);
      EXPECT_DOUBLE_EQ(d.specimen.length, base.specimen.length);  // the bar keeps its size
      EXPECT_DOUBLE_EQ(d.plates.side, base.plates.side);          // and so do the plates
      EXPECT_DOUBLE_EQ(d.material.beam_modulus, base.material.beam_modulus);
      EXPECT_DOUBLE_EQ(s.length_scale, 0.75);
    }
  }
  const Plan ci = make_plan(Preset::ci, base, {4, 5});
  EXPECT_EQ(ci.seeds, (std::vector<std::int64_t>{4, 5}));
  EXPECT_LT(ci.settings.size(), p.settings.size());
  EXPECT_EQ(run_folder(ci.settings[0], 4), "base/seed=4");
  EXPECT_THROW((void)parse_preset("huge"), scene::SceneError);
}

namespace {
/// The ci plan with synthetic runs: setting s on seed k has force = 1 + k + shift[s] (scatter 1
/// over the seeds of every setting), the same bursts, and a wall time cost[s].
struct Synthetic {
  Plan plan;
  std::vector<std::vector<RunObs>> runs;
};
Synthetic synthetic(const std::map<std::string, double>& shift, const std::map<std::string, double>& cost) {
  Synthetic s;
  s.plan = make_plan(Preset::ci, scene::parse_scene("", "base", base_overrides()), {1, 2, 3});
  for (const auto& st : s.plan.settings) {
    std::vector<RunObs> row;
    const double d = shift.count(st.name) ? shift.at(st.name) : 0.0;
    const double w = cost.count(st.name) ? cost.at(st.name) : 10.0;
    for (std::size_t k = 0; k < 3; ++k) {
      const auto kk = static_cast<double>(k);
      const auto sizes = powerlaw_sizes(1.5, 30, 40, static_cast<unsigned>(k));
      std::map<std::string, double> phases{{"beams", 1.0}, {"contacts", 3.0}};
      if (st.name == "no_friction") phases["contacts"] = 2.0;  // friction costs a quarter of the step
      row.push_back(run(1.0 + kk + d, 100.0 + 10.0 * kk, 0.1 + 0.01 * kk, 1e-3 * (1.0 + kk), sizes, w, 1000, phases));
    }
    s.runs.push_back(std::move(row));
  }
  return s;
}
}  // namespace

TEST(AccuracyStudy, ErrorsScatterRecommendationAndEffects) {
  // ci plan: time_step {verlet 0.25 (ref), 0.5 (base), 0.9}; loading {base (ref), v0 = 0.01};
  // resolution {cells 8, base (ref)}; effects {base, no friction, no beam damping}.
  const Synthetic s = synthetic({{"verlet_dt0.9", 2.0}, {"no_beam_damping", 0.5}},
                                {{"verlet_dt0.25", 40.0}, {"base", 20.0}, {"verlet_dt0.9", 11.0},
                                 {"v0_0.01", 6.0}, {"cells_8", 5.0}, {"no_friction", 15.0}});
  const StudyResult r = analyse(s.plan, s.runs);
  ASSERT_EQ(r.families.size(), 5u);
  EXPECT_TRUE(r.failed_runs.empty());

  const auto& ts = r.families[0];
  EXPECT_EQ(ts.knob, "time_step");
  EXPECT_EQ(s.plan.settings[ts.members[ts.reference].setting].name, "verlet_dt0.25");
  for (const auto& m : ts.members) {
    const auto& c = m.obs[peak_force];
    EXPECT_DOUBLE_EQ(c.scatter, 1.0);
    EXPECT_DOUBLE_EQ(c.reference, 2.0);
    if (s.plan.settings[m.setting].name == "verlet_dt0.9") {
      EXPECT_NEAR(c.error, 2.0, 1e-12);
      EXPECT_FALSE(c.below);
      EXPECT_FALSE(m.passes);
    } else {
      EXPECT_NEAR(c.error, 0.0, 1e-12);
      EXPECT_TRUE(m.passes);
    }
    EXPECT_EQ(m.runs, 3u);
    EXPECT_EQ(m.obs[tau].n, 3u);
    EXPECT_TRUE(std::isfinite(m.obs[tau].scatter));
    EXPECT_DOUBLE_EQ(m.obs[tau].error, 0.0);  // the same sizes everywhere
  }
  // The cheapest passing member is the base (20 s): verlet 0.9 is cheaper but fails.
  ASSERT_TRUE(ts.recommended.has_value());
  EXPECT_EQ(s.plan.settings[ts.members[*ts.recommended].setting].name, "base");

  const auto& ls = r.families[1];
  ASSERT_TRUE(ls.recommended.has_value());
  EXPECT_EQ(s.plan.settings[ls.members[*ls.recommended].setting].name, "v0_0.01");
  const auto& res = r.families[2];
  ASSERT_TRUE(res.recommended.has_value());
  EXPECT_EQ(s.plan.settings[res.members[*res.recommended].setting].name, "cells_8");

  const auto& fx = r.families[3];
  for (const auto& m : fx.members) {
    const auto& name = s.plan.settings[m.setting].name;
    if (name == "no_friction") {
      EXPECT_NEAR(m.cost_share, 0.25, 1e-12);
      EXPECT_NEAR(m.cost_share_per_step, 0.25, 1e-12);
      EXPECT_NEAR(m.run_saving, 0.25, 1e-12);  // no CPU times: 1 − 15 s / 20 s of wall time
      EXPECT_DOUBLE_EQ(m.dt, 0.01);
      EXPECT_NEAR(m.phase_share.at("contacts"), 0.25, 1e-12);
      EXPECT_NEAR(m.phase_share.at("beams"), 0.0, 1e-12);
      EXPECT_TRUE(m.passes);
    }
    if (name == "no_beam_damping") {
      EXPECT_NEAR(m.cost_share, 0.0, 1e-12);
      EXPECT_TRUE(m.passes);  // a shift of 0.5 < scatter 1
    }
    if (m.is_reference) {
      EXPECT_TRUE(std::isnan(m.cost_share));
    }
  }
  EXPECT_EQ(r.droppable_effects, (std::vector<std::string>{"friction", "beam_damping"}));
  // The recommended overrides: the base integrator (no override), v0 = 0.01 without its t_max, both effects off.
  const std::vector<std::string> expect{"plates.speed=0.01", "effects.friction=false", "effects.beam_damping=false"};
  EXPECT_EQ(r.recommended_overrides, expect);

  // Pareto front of the force error: the cheapest member (cells_8, error 0) dominates everything
  // with a larger or equal error and a larger cost; verlet 0.9 (error 2) is dominated too.
  for (const auto& f : r.families)
    for (const auto& m : f.members) {
      const auto& name = s.plan.settings[m.setting].name;
      if (m.is_reference) {
        EXPECT_FALSE(m.pareto[peak_force]);
        continue;
      }
      EXPECT_EQ(m.pareto[peak_force], name == "cells_8") << f.knob << " " << name;
    }

  // The tidy table: one row per member and observable, every number finite.
  const std::string csv = to_csv(s.plan, r);
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("setting,knob,value,observable,reference,error,scatter,wall_s,steps_per_s", 0), 0u);
  std::size_t rows = 0, members = 0;
  for (const auto& f : r.families) members += f.members.size();
  while (std::getline(in, line)) {
    ++rows;
    std::stringstream ls2(line);
    std::string cellv;
    for (int c = 0; c < 9 && std::getline(ls2, cellv, ','); ++c)
      if (c >= 4) {
        EXPECT_NE(cellv, "nan") << line;
      }
  }
  EXPECT_EQ(rows, members * kObservables);
  const auto j = to_json(s.plan, r, s.runs);
  EXPECT_EQ(j["families"].size(), 5u);
  EXPECT_EQ(j["recommendation"]["droppable_effects"].size(), 2u);
  EXPECT_NE(to_markdown(s.plan, r).find("effects that can be left out: friction, beam_damping"), std::string::npos);
}

TEST(AccuracyStudy, EnergyResidualIsJudgedByItsBudget) {
  // The residual of verlet 0.9 is 4e-3 above the reference (scatter 1e-3 over the seeds): not below
  // the scatter, but within a 1e-2 budget, so the setting passes; with a 1e-3 budget it fails.
  Synthetic s = synthetic({}, {{"verlet_dt0.9", 1.0}});
  std::size_t fast = 0;
  for (std::size_t i = 0; i < s.plan.settings.size(); ++i)
    if (s.plan.settings[i].name == "verlet_dt0.9") fast = i;
  for (auto& r : s.runs[fast]) r.x[energy_residual] += 4e-3;
  auto member = [&](const StudyResult& r) -> const MemberResult& {
    for (const auto& m : r.families[0].members)
      if (m.setting == fast) return m;
    throw std::logic_error("verlet_dt0.9 is not in the time-step family");
  };
  const StudyResult loose = analyse(s.plan, s.runs);
  EXPECT_FALSE(member(loose).obs[energy_residual].below);
  EXPECT_TRUE(member(loose).obs[energy_residual].accepted);
  EXPECT_TRUE(member(loose).passes);
  ASSERT_TRUE(loose.families[0].recommended.has_value());
  EXPECT_EQ(loose.families[0].members[*loose.families[0].recommended].setting, fast);
  s.plan.energy_tolerance = 1e-3;
  const StudyResult strict = analyse(s.plan, s.runs);
  EXPECT_FALSE(member(strict).obs[energy_residual].accepted);
  EXPECT_FALSE(member(strict).passes);
}

TEST(AccuracyStudy, EffectCostShareIsRobustToTheMachinesLoad) {
  Synthetic s = synthetic({}, {});
  std::size_t nf = 0;
  for (std::size_t i = 0; i < s.plan.settings.size(); ++i)
    if (s.plan.settings[i].name == "no_friction") nf = i;
  EXPECT_EQ(s.plan.settings[nf].effect_phases, (std::vector<std::string>{"contacts", "plates"}));
  // One seed of each setting ran while the machine was busy: all its phases took twice as long;
  // and every run of the setting without friction ran on a busier machine (1.5×).
  for (auto& [k, v] : s.runs[0][1].phase_seconds) v *= 2.0;
  for (auto& [k, v] : s.runs[nf][2].phase_seconds) v *= 2.0;
  for (auto& run_k : s.runs[nf])
    for (auto& [k, v] : run_k.phase_seconds) v *= 1.5;
  const StudyResult r = analyse(s.plan, s.runs);
  for (const auto& m : r.families[3].members)
    if (m.setting == nf) {
      EXPECT_NEAR(m.cost_share, 0.25, 1e-12);          // shares inside runs: unaffected
      EXPECT_NEAR(m.cost_share_per_step, -0.125, 1e-12);  // seconds between runs: 1 − 4.5/4, biased
    }
}

TEST(AccuracyStudy, MissingRunsAreReportedAndNotRecommended) {
  Synthetic s = synthetic({}, {{"verlet_dt0.9", 1.0}});
  s.runs[1][2].ok = false;  // settings[1] is the first new setting; drop its last seed
  const std::string missing = s.plan.settings[1].name;
  const StudyResult r = analyse(s.plan, s.runs);
  ASSERT_EQ(r.failed_runs.size(), 1u);
  EXPECT_EQ(r.failed_runs[0], missing + "/seed=3");
  for (const auto& f : r.families)
    for (std::size_t m = 0; m < f.members.size(); ++m)
      if (s.plan.settings[f.members[m].setting].name == missing) {
        EXPECT_EQ(f.members[m].runs, 2u);
        EXPECT_EQ(f.members[m].obs[peak_force].n, 2u);
        EXPECT_FALSE(f.recommended && *f.recommended == m);  // an incomplete setting is never recommended
      }
}
