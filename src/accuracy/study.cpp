#include "accuracy/study.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include "analysis/bursts.hpp"
#include "analysis/fit_powerlaw.hpp"
#include "physics/integrator.hpp"

namespace crackle::accuracy {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A value for --set: the shortest decimal that reads back as the same double (12 significant
/// digits first, so that 0.1 × 0.75 is written 0.075), always with a decimal point or an exponent
/// (TOML reads "3" as an integer).
std::string num(double v) {
  const double r = std::stod(fmt::format("{:.12g}", v));
  std::string s = fmt::format("{}", r);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

/// A number for labels: 3 significant digits, no forced ".0".
std::string label(double v) { return fmt::format("{:.3g}", v); }

std::string csv_num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.8g}", v);
}

struct PlanBuilder {
  Plan& plan;
  std::size_t add(const std::string& name, std::vector<std::string> overrides, double speed_ratio = 1.0,
                  double length_scale = 1.0) {
    for (std::size_t i = 0; i < plan.settings.size(); ++i)
      if (plan.settings[i].name == name) return i;
    plan.settings.push_back({name, std::move(overrides), speed_ratio, length_scale, {}});
    return plan.settings.size() - 1;
  }
};

double json_number(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : kNaN;
}

}  // namespace

const std::array<const char*, kObservables> kObservableNames = {"peak_force", "peak_time",      "damage_at_peak",
                                                                 "bursts",     "tau",            "energy_residual"};

Preset parse_preset(const std::string& name) {
  if (name == "ci") return Preset::ci;
  if (name == "full") return Preset::full;
  throw scene::SceneError(fmt::format("--preset: '{}' is not one of ci, full", name));
}

const char* preset_name(Preset p) { return p == Preset::ci ? "ci" : "full"; }

std::vector<std::string> base_overrides() {
  return {"run.name=\"accuracy\"",        "run.t_max=3000.0",          "specimen.length=30.0",
          "specimen.height=12.0",         "breaking.lambda_eps=0.05",  "breaking.lambda_theta=100.0",
          "breaking.theta_unit=\"degree\"", "breaking.m=2.0",          "plates.side=3.0",
          "plates.support_inset=1.5",     "plates.speed=0.003",        "integrator.scheme=\"verlet\"",
          "integrator.dt=0.0",            "integrator.dt_fraction=0.5", "output.vtu_frames=0",
          "output.vtu_every=0",           "render.enabled=false",       "analysis.t_corr_steps=80.0"};
}

Plan make_plan(Preset preset, const scene::SceneDef& base, const std::vector<std::int64_t>& seeds) {
  Plan plan;
  plan.preset = preset;
  plan.base = base_overrides();
  plan.seeds = seeds;
  const bool full = preset == Preset::full;
  if (plan.seeds.empty()) plan.seeds = full ? std::vector<std::int64_t>{1, 2, 3, 4} : std::vector<std::int64_t>{1, 2};
  PlanBuilder b{plan};
  b.add("base", {});

  // Time step and integrator: Δt = fraction × the estimated limit. The reference is the smallest
  // Δt in units of 1/ω_max (fraction × the scheme's undamped limit of ωΔt): in the full preset Gear
  // at 0.9 of its limit (ωΔt = 0.167, finer than Verlet at 0.1 with 0.2), the most expensive run.
  {
    Family f;
    f.knob = "time_step";
    f.description = "integrator and Δt as a fraction of the estimated stability limit";
    using Point = std::pair<std::string, double>;
    const std::vector<Point> points =
        full ? std::vector<Point>{{"verlet", 0.25}, {"verlet", 0.5}, {"verlet", 0.9}, {"gear5", 0.9}}
             : std::vector<Point>{{"verlet", 0.25}, {"verlet", 0.5}, {"verlet", 0.9}};
    double finest = std::numeric_limits<double>::infinity();
    for (const auto& [scheme, fraction] : points) {
      const bool is_base = scheme == base.integrator.scheme && fraction == base.integrator.dt_fraction;
      const std::size_t s =
          is_base ? 0
                  : b.add(fmt::format("{}_dt{}", scheme, label(fraction)),
                          {"integrator.scheme=\"" + scheme + "\"", "integrator.dt_fraction=" + num(fraction)});
      f.members.push_back(s);
      f.values.push_back(fmt::format("{}@{}", scheme, label(fraction)));
      const double h = fraction * physics::stability_limit_h(scheme, base.integrator.gear_c0, 0.0);
      if (h < finest) {
        finest = h;
        f.reference = s;
      }
    }
    plan.families.push_back(std::move(f));
  }

  // Loading speed; the reference is the quasi-static limit. t_max scales with 1/v0.
  {
    Family f;
    f.knob = "loading_speed";
    f.description = "speed v0 of the loading plate [l_p/τ]";
    const std::vector<double> factors = full ? std::vector<double>{1.0 / 3.0, 1.0, 10.0 / 3.0}
                                             : std::vector<double>{1.0, 10.0 / 3.0};
    double slowest = std::numeric_limits<double>::infinity();
    for (const double k : factors) {
      const double v = std::stod(label(base.plates.speed * k));  // 1e-3, not 0.00099999
      std::size_t s = 0;
      if (k != 1.0) {
        std::vector<std::string> ov{"plates.speed=" + num(v)};
        if (base.run.t_max > 0) ov.push_back("run.t_max=" + num(base.run.t_max * base.plates.speed / v));
        s = b.add(fmt::format("v0_{}", label(v)), ov, v / base.plates.speed);
      }
      f.members.push_back(s);
      f.values.push_back(label(k == 1.0 ? base.plates.speed : v));
      if (v < slowest) {
        slowest = v;
        f.reference = s;
      }
    }
    // The v0 → 0 limit itself (plates.driving = quasi_static, docs/model.md #24) is the
    // reference: "the slowest speed agrees with the next" does not say either is converged.
    const std::size_t qs = b.add("quasi_static", {"plates.driving=\"quasi_static\""});
    f.members.push_back(qs);
    f.values.push_back("quasi-static");
    f.reference = qs;
    plan.families.push_back(std::move(f));
  }

  // Resolution: more polygons across the same bar. L, L_c, the plates, v0, the moduli, ρ and t
  // stay; the cell size a shrinks, and every key measured in cells scales with a, so that a bar
  // of cell size a is exactly the base model with L/a × L_c/a cells (docs/accuracy.md).
  {
    Family f;
    f.knob = "resolution";
    f.description = "polygons across the cross-section L_c (cell size a at fixed L, L_c)";
    const std::vector<double> scales = full ? std::vector<double>{1.5, 1.0, 0.75} : std::vector<double>{1.5, 1.0};
    double finest = std::numeric_limits<double>::infinity();
    for (const double k : scales) {
      std::size_t s = 0;
      const double a = base.specimen.cell_size * k;
      if (k != 1.0)
        s = b.add(fmt::format("cells_{}", label(base.specimen.height / a)),
                  {"specimen.cell_size=" + num(a), "specimen.min_edge=" + num(base.specimen.min_edge * k),
                   "material.min_contact_length=" + num(base.material.min_contact_length * k),
                   "contact.skin=" + num(base.contact.skin * k), "damping.beam_eta=" + num(base.damping.beam_eta * k),
                   "analysis.coherence=" + num(base.analysis.coherence * k)},
                  1.0, k);
      f.members.push_back(s);
      f.values.push_back(label(base.specimen.height / a));
      if (a < finest) {
        finest = a;
        f.reference = s;
      }
    }
    plan.families.push_back(std::move(f));
  }

  // Optional effects, each left out alone; the reference is the base with all of them.
  {
    Family f;
    f.knob = "effects";
    f.description = "each optional effect left out";
    f.reference = 0;
    f.members.push_back(0);
    f.values.push_back("all");
    const std::vector<std::pair<std::string, bool>> effects =
        full ? std::vector<std::pair<std::string, bool>>{{"bonded_contacts", base.effects.bonded_contacts},
                                                         {"friction", base.effects.friction},
                                                         {"contact_damping", base.effects.contact_damping},
                                                         {"beam_damping", base.effects.beam_damping}}
             : std::vector<std::pair<std::string, bool>>{{"friction", base.effects.friction},
                                                         {"beam_damping", base.effects.beam_damping}};
    // Where each effect is computed in the step (World::phase_names): the contact phases carry
    // the bonded-pair overlaps (and their neighbour list), friction and normal damping.
    const std::map<std::string, std::vector<std::string>> phases{
        {"bonded_contacts", {"contacts", "neighbors"}},
        {"friction", {"contacts", "plates"}},
        {"contact_damping", {"contacts", "plates"}},
        {"beam_damping", {"beams"}}};
    for (const auto& [name, on] : effects) {
      if (!on) continue;  // already off in the base scene: nothing to leave out
      const std::size_t s = b.add("no_" + name, {"effects." + name + "=false"});
      plan.settings[s].effect_phases = phases.at(name);
      f.members.push_back(s);
      f.values.push_back(name + "=off");
    }
    plan.families.push_back(std::move(f));
  }

  // The overlap model of bonded neighbours (issue 20, docs/model.md #36): the shared-edge closed
  // form against the exact clipping, the reference, on the same seeds.
  {
    Family f;
    f.knob = "bonded_overlap";
    f.description = "overlap of bonded neighbours: the shared-edge closed form against the exact clipping";
    const bool base_exact = base.contact.bonded_overlap == "exact";
    const std::size_t ex = base_exact ? 0 : b.add("bonded_exact", {"contact.bonded_overlap=\"exact\""});
    const std::size_t se = base_exact ? b.add("bonded_shared_edge", {"contact.bonded_overlap=\"shared_edge\""}) : 0;
    f.members = {ex, se};
    f.values = {"exact", "shared_edge"};
    f.reference = ex;
    plan.families.push_back(std::move(f));
  }
  return plan;
}

std::string run_folder(const Setting& s, std::int64_t seed) { return fmt::format("{}/seed={}", s.name, seed); }

std::vector<std::string> run_overrides(const Setting& s, std::int64_t seed, std::int64_t threads) {
  std::vector<std::string> ov = s.overrides;
  ov.push_back(fmt::format("specimen.seed={}", seed));
  ov.push_back(fmt::format("breaking.seed={}", seed));
  ov.push_back(fmt::format("run.threads={}", threads));
  return ov;
}

// ---------------------------------------------------------------------------------------------

double mean(const std::vector<double>& x) {
  double s = 0.0;
  std::size_t n = 0;
  for (const double v : x)
    if (std::isfinite(v)) {
      s += v;
      ++n;
    }
  return n ? s / static_cast<double>(n) : kNaN;
}

double sample_std(const std::vector<double>& x) {
  const double m = mean(x);
  double s = 0.0;
  std::size_t n = 0;
  for (const double v : x)
    if (std::isfinite(v)) {
      s += (v - m) * (v - m);
      ++n;
    }
  return n >= 2 ? std::sqrt(s / static_cast<double>(n - 1)) : kNaN;
}

bool below_scatter(double error, double scatter) {
  return std::isfinite(error) && std::isfinite(scatter) && std::abs(error) <= scatter;
}

Comparison compare_paired(const std::vector<double>& x, const std::vector<double>& ref) {
  if (x.size() != ref.size()) throw std::invalid_argument("compare_paired: one value per seed in both");
  Comparison c;
  std::vector<double> diff;
  std::vector<double> xs;
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (std::isfinite(x[k])) xs.push_back(x[k]);
    if (std::isfinite(x[k]) && std::isfinite(ref[k])) diff.push_back(x[k] - ref[k]);
  }
  c.n = diff.size();
  c.reference = mean(ref);
  c.mean = mean(xs);
  c.scatter = sample_std(ref);
  c.error = mean(diff);
  c.error_se = c.n >= 2 ? sample_std(diff) / std::sqrt(static_cast<double>(c.n)) : kNaN;
  c.below = below_scatter(c.error, c.scatter);
  c.accepted = c.below;
  return c;
}

TauFit fit_tau(const std::vector<std::int64_t>& sizes, std::int64_t kmax, std::size_t min_samples) {
  TauFit t{kNaN, kNaN, 0};
  std::vector<std::int64_t> in;
  for (const auto v : sizes)
    if (v >= 1 && v <= kmax) in.push_back(v);
  t.n = in.size();
  if (kmax < 2 || in.size() < std::max<std::size_t>(min_samples, 2)) return t;
  if (std::all_of(in.begin(), in.end(), [&](std::int64_t v) { return v == in.front(); })) return t;
  const auto f = analysis::fit_bounded_powerlaw(in, 1, kmax);
  t.tau = f.alpha;
  t.sigma = f.sigma;
  return t;
}

std::vector<bool> pareto_front(const std::vector<double>& cost, const std::vector<double>& error) {
  if (cost.size() != error.size()) throw std::invalid_argument("pareto_front: cost and error differ in length");
  const std::size_t n = cost.size();
  std::vector<bool> front(n, false);
  auto finite = [&](std::size_t i) { return std::isfinite(cost[i]) && std::isfinite(error[i]); };
  for (std::size_t i = 0; i < n; ++i) {
    if (!finite(i)) continue;
    bool dominated = false;
    for (std::size_t j = 0; j < n && !dominated; ++j) {
      if (j == i || !finite(j)) continue;
      dominated = cost[j] <= cost[i] && error[j] <= error[i] && (cost[j] < cost[i] || error[j] < error[i]);
    }
    front[i] = !dominated;
  }
  return front;
}

std::optional<std::size_t> cheapest_passing(const std::vector<double>& cost, const std::vector<bool>& passes) {
  if (cost.size() != passes.size()) throw std::invalid_argument("cheapest_passing: cost and passes differ in length");
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < cost.size(); ++i)
    if (passes[i] && std::isfinite(cost[i]) && (!best || cost[i] < cost[*best])) best = i;
  return best;
}

double cost_share(double f_with, double f_without) {
  if (!(f_with >= 0.0 && f_with < 1.0) || !(f_without >= 0.0 && f_without < 1.0)) return kNaN;
  return 1.0 - (1.0 - f_with) / (1.0 - f_without);
}

double cost_share_per_step(double phase_seconds_with, double steps_with, double phase_seconds_without,
                           double steps_without) {
  if (!(phase_seconds_with > 0) || !(steps_with > 0) || !(steps_without > 0)) return kNaN;
  return 1.0 - (phase_seconds_without / steps_without) / (phase_seconds_with / steps_with);
}

double phase_fraction(const std::map<std::string, double>& phase_seconds, const std::vector<std::string>& phases) {
  double total = 0.0, in = 0.0;
  for (const auto& [k, v] : phase_seconds) {
    total += v;
    if (std::find(phases.begin(), phases.end(), k) != phases.end()) in += v;
  }
  return total > 0 ? in / total : kNaN;
}

RunObs observe_run(const nlohmann::json& summary, const std::vector<model::BreakEvent>& events, double t_corr,
                   double coherence, double speed_ratio) {
  RunObs r;
  r.x.fill(kNaN);
  r.ok = true;
  r.x[peak_force] = json_number(summary, "peak_force");
  r.x[peak_time] = json_number(summary, "peak_time") * speed_ratio;
  r.x[damage_at_peak] = json_number(summary, "damage_at_peak");
  if (summary.contains("energy")) r.x[energy_residual] = json_number(summary["energy"], "relative_residual");
  if (summary.contains("specimen")) {
    const double n = json_number(summary["specimen"], "breakable_beams");
    r.n_breakable = std::isfinite(n) ? static_cast<std::int64_t>(n) : 0;
  }
  if (!(t_corr > 0)) throw std::invalid_argument("observe_run: t_corr must be > 0");
  const auto b = analysis::find_bursts(events, t_corr);
  const auto keep = analysis::coherence_mask(b, coherence);
  r.sizes = analysis::burst_sizes(b, keep);
  r.x[bursts] = static_cast<double>(r.sizes.size());
  r.x[tau] = fit_tau(r.sizes, r.n_breakable).tau;
  r.dt = json_number(summary, "dt");
  r.wall_s = json_number(summary, "wall_time_s");
  r.steps_per_s = json_number(summary, "grain_steps_per_s");
  if (summary.contains("steps") && summary["steps"].is_number()) r.steps = summary["steps"].get<std::uint64_t>();
  if (summary.contains("multi_break_steps") && summary["multi_break_steps"].is_number())
    r.multi_break_steps = summary["multi_break_steps"].get<std::uint64_t>();
  if (summary.contains("phase_seconds") && summary["phase_seconds"].is_object())
    for (const auto& [k, v] : summary["phase_seconds"].items())
      if (v.is_number()) r.phase_seconds[k] = v.get<double>();
  if (summary.contains("stop_reason") && summary["stop_reason"].is_string())
    r.stop_reason = summary["stop_reason"].get<std::string>();
  return r;
}

// ---------------------------------------------------------------------------------------------

namespace {

double phase_total(const RunObs& r) {
  double s = 0.0;
  for (const auto& [k, v] : r.phase_seconds) s += v;
  return s;
}

/// Mean over the complete runs of a setting of f(run).
template <class F>
double mean_over(const std::vector<RunObs>& runs, F f) {
  std::vector<double> v;
  for (const auto& r : runs)
    if (r.ok) v.push_back(f(r));
  return mean(v);
}

std::vector<std::int64_t> pooled_sizes(const std::vector<RunObs>& runs, std::int64_t& kmax) {
  std::vector<std::int64_t> all;
  for (const auto& r : runs)
    if (r.ok) {
      all.insert(all.end(), r.sizes.begin(), r.sizes.end());
      kmax = std::max(kmax, r.n_breakable);
    }
  return all;
}

Comparison compare_tau(const std::vector<RunObs>& setting, const std::vector<RunObs>& ref, bool same) {
  Comparison c;
  std::int64_t kmax_s = 0, kmax_r = 0;
  const auto sizes_s = pooled_sizes(setting, kmax_s);
  const auto sizes_r = pooled_sizes(ref, kmax_r);
  const TauFit ts = fit_tau(sizes_s, kmax_s);
  const TauFit tr = fit_tau(sizes_r, kmax_r);
  std::vector<double> per_seed;
  for (const auto& r : ref) per_seed.push_back(r.ok ? r.x[tau] : kNaN);
  c.n = 0;
  for (std::size_t k = 0; k < setting.size() && k < ref.size(); ++k)
    if (setting[k].ok && ref[k].ok) ++c.n;
  c.reference = tr.tau;
  c.mean = ts.tau;
  c.error = same ? 0.0 : ts.tau - tr.tau;
  c.error_se = same ? 0.0 : std::hypot(ts.sigma, tr.sigma);
  c.scatter = sample_std(per_seed);
  c.below = below_scatter(c.error, c.scatter);
  c.accepted = c.below;
  return c;
}

/// Least per-step phase time over the complete runs of a setting (a phase name, or all: empty).
double least_per_step(const std::vector<RunObs>& runs, const std::string& phase) {
  double best = kNaN;
  for (const auto& r : runs) {
    if (!r.ok || r.steps == 0) continue;
    double t = 0.0;
    if (phase.empty()) {
      t = phase_total(r);
    } else {
      const auto it = r.phase_seconds.find(phase);
      t = it == r.phase_seconds.end() ? 0.0 : it->second;
    }
    const double per = t / static_cast<double>(r.steps);
    if (!(per >= best)) best = per;  // also replaces NaN
  }
  return best;
}

}  // namespace

StudyResult analyse(const Plan& plan, const std::vector<std::vector<RunObs>>& runs) {
  if (runs.size() != plan.settings.size()) throw std::invalid_argument("analyse: one run list per setting");
  for (const auto& r : runs)
    if (r.size() != plan.seeds.size()) throw std::invalid_argument("analyse: one run per seed");
  StudyResult out;
  for (std::size_t s = 0; s < plan.settings.size(); ++s)
    for (std::size_t k = 0; k < plan.seeds.size(); ++k)
      if (!runs[s][k].ok) out.failed_runs.push_back(run_folder(plan.settings[s], plan.seeds[k]));

  for (const auto& f : plan.families) {
    FamilyResult fr;
    fr.knob = f.knob;
    fr.description = f.description;
    const auto& ref = runs[f.reference];
    for (std::size_t m = 0; m < f.members.size(); ++m) {
      const std::size_t s = f.members[m];
      const auto& rs = runs[s];
      MemberResult mr;
      mr.setting = s;
      mr.value = f.values[m];
      mr.is_reference = s == f.reference;
      if (mr.is_reference) fr.reference = m;
      for (std::size_t o = 0; o < kObservables; ++o) {
        if (o == tau) {
          mr.obs[o] = compare_tau(rs, ref, mr.is_reference);
          continue;
        }
        std::vector<double> x, xr;
        for (std::size_t k = 0; k < plan.seeds.size(); ++k) {
          x.push_back(rs[k].ok ? rs[k].x[o] : kNaN);
          xr.push_back(ref[k].ok ? ref[k].x[o] : kNaN);
        }
        mr.obs[o] = compare_paired(x, xr);
      }
      auto& e = mr.obs[energy_residual];
      e.accepted = std::isfinite(e.mean) && std::abs(e.mean) <= plan.energy_tolerance;
      mr.passes = std::all_of(mr.obs.begin(), mr.obs.end(), [](const Comparison& c) { return c.accepted; });
      std::vector<double> walls;
      for (const auto& r : rs)
        if (r.ok) {
          walls.push_back(r.wall_s);
          ++mr.runs;
        }
      mr.wall_s = mean(walls);
      mr.wall_sd = sample_std(walls);
      mr.steps_per_s = mean_over(rs, [](const RunObs& r) { return r.steps_per_s; });
      mr.steps = mean_over(rs, [](const RunObs& r) { return static_cast<double>(r.steps); });
      mr.cpu_s = mean_over(rs, [](const RunObs& r) { return r.cpu_s; });
      mr.dt = mean_over(rs, [](const RunObs& r) { return r.dt; });
      mr.run_saving = kNaN;
      mr.cost_share = kNaN;
      mr.cost_share_per_step = kNaN;
      if (f.knob == "effects" && !mr.is_reference) {
        // Shares inside each run, averaged over the seeds (robust to the machine's load).
        const auto& phases = plan.settings[s].effect_phases;
        const double f_on = mean_over(ref, [&](const RunObs& r) { return phase_fraction(r.phase_seconds, phases); });
        const double f_off = mean_over(rs, [&](const RunObs& r) { return phase_fraction(r.phase_seconds, phases); });
        mr.cost_share = cost_share(f_on, f_off);
        // Per step, the least over the seeds of each setting (least disturbed by other load).
        const double on = least_per_step(ref, ""), off = least_per_step(rs, "");
        mr.cost_share_per_step = cost_share_per_step(on, 1.0, off, 1.0);
        const double cpu_on = mean_over(ref, [](const RunObs& r) { return r.cpu_s; });
        const double wall_on = mean_over(ref, [](const RunObs& r) { return r.wall_s; });
        mr.run_saving = std::isfinite(cpu_on) && std::isfinite(mr.cpu_s) && cpu_on > 0 ? 1.0 - mr.cpu_s / cpu_on
                        : wall_on > 0                                                   ? 1.0 - mr.wall_s / wall_on
                                                                                        : kNaN;
        std::set<std::string> names;
        for (const auto& r : ref)
          for (const auto& [k, v] : r.phase_seconds) names.insert(k);
        for (const auto& r : rs)
          for (const auto& [k, v] : r.phase_seconds) names.insert(k);
        for (const auto& name : names)
          mr.phase_share[name] = (least_per_step(ref, name) - least_per_step(rs, name)) / on;
      }
      fr.members.push_back(std::move(mr));
    }
    if (f.knob != "effects") {
      std::vector<double> cost;
      std::vector<bool> passes;
      for (const auto& mr : fr.members) {
        cost.push_back(mr.runs == plan.seeds.size() ? mr.wall_s : kNaN);  // only complete settings
        passes.push_back(mr.passes);
      }
      fr.recommended = cheapest_passing(cost, passes);
    } else {
      for (const auto& mr : fr.members)
        if (!mr.is_reference && mr.passes && mr.runs == plan.seeds.size()) {
          const auto& ov = plan.settings[mr.setting].overrides;
          out.droppable_effects.push_back(mr.value.substr(0, mr.value.find('=')));
          out.recommended_overrides.insert(out.recommended_overrides.end(), ov.begin(), ov.end());
        }
    }
    if (fr.recommended && (f.knob == "time_step" || f.knob == "loading_speed"))
      for (const auto& o : plan.settings[fr.members[*fr.recommended].setting].overrides)
        if (o.rfind("run.t_max=", 0) != 0) out.recommended_overrides.push_back(o);
    out.families.push_back(std::move(fr));
  }

  // Pareto fronts of |error| against wall time, per observable, over every compared setting.
  for (std::size_t o = 0; o < kObservables; ++o) {
    std::vector<double> cost, err;
    std::vector<std::pair<std::size_t, std::size_t>> where;
    for (std::size_t fi = 0; fi < out.families.size(); ++fi)
      for (std::size_t m = 0; m < out.families[fi].members.size(); ++m) {
        const auto& mr = out.families[fi].members[m];
        if (mr.is_reference) continue;
        cost.push_back(mr.wall_s);
        err.push_back(std::abs(mr.obs[o].error));
        where.emplace_back(fi, m);
      }
    const auto front = pareto_front(cost, err);
    for (std::size_t i = 0; i < where.size(); ++i)
      out.families[where[i].first].members[where[i].second].pareto[o] = front[i];
  }
  return out;
}

// ---------------------------------------------------------------------------------------------

std::string to_csv(const Plan& plan, const StudyResult& r) {
  std::ostringstream out;
  out << "setting,knob,value,observable,reference,error,scatter,wall_s,steps_per_s,mean,error_se,n_seeds,"
         "is_reference,below_scatter,accepted,passes,pareto,cost_share,recommended,cpu_s\n";
  for (const auto& f : r.families)
    for (std::size_t m = 0; m < f.members.size(); ++m) {
      const auto& mr = f.members[m];
      for (std::size_t o = 0; o < kObservables; ++o) {
        const auto& c = mr.obs[o];
        out << plan.settings[mr.setting].name << ',' << f.knob << ',' << mr.value << ',' << kObservableNames[o] << ','
            << csv_num(c.reference) << ',' << csv_num(c.error) << ',' << csv_num(c.scatter) << ','
            << csv_num(mr.wall_s) << ',' << csv_num(mr.steps_per_s) << ',' << csv_num(c.mean) << ','
            << csv_num(c.error_se) << ',' << c.n << ',' << (mr.is_reference ? 1 : 0) << ',' << (c.below ? 1 : 0) << ','
            << (c.accepted ? 1 : 0) << ',' << (mr.passes ? 1 : 0) << ',' << (mr.pareto[o] ? 1 : 0) << ',' << csv_num(mr.cost_share) << ','
            << (f.recommended && *f.recommended == m ? 1 : 0) << ',' << csv_num(mr.cpu_s) << '\n';
      }
    }
  return out.str();
}

namespace {
nlohmann::json jnum(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
}  // namespace

nlohmann::json to_json(const Plan& plan, const StudyResult& r, const std::vector<std::vector<RunObs>>& runs) {
  nlohmann::json j;
  j["preset"] = preset_name(plan.preset);
  j["base_overrides"] = plan.base;
  j["energy_tolerance"] = plan.energy_tolerance;
  j["criterion"] = "a setting passes when |error| <= scatter in peak_force, peak_time, damage_at_peak, bursts and "
                   "tau, and |mean energy residual| <= energy_tolerance; a knob's recommendation is its cheapest "
                   "passing setting (mean wall time per run)";
  j["seeds"] = plan.seeds;
  j["observables"] = kObservableNames;
  nlohmann::json settings = nlohmann::json::array();
  for (std::size_t s = 0; s < plan.settings.size(); ++s) {
    const auto& st = plan.settings[s];
    nlohmann::json js{{"name", st.name}, {"overrides", st.overrides}, {"speed_ratio", st.speed_ratio},
                      {"length_scale", st.length_scale}, {"effect_phases", st.effect_phases}};
    nlohmann::json jr = nlohmann::json::array();
    for (std::size_t k = 0; k < plan.seeds.size(); ++k) {
      const auto& ro = runs[s][k];
      nlohmann::json one{{"seed", plan.seeds[k]}, {"folder", run_folder(st, plan.seeds[k])}, {"complete", ro.ok}};
      if (ro.ok) {
        for (std::size_t o = 0; o < kObservables; ++o) one[kObservableNames[o]] = jnum(ro.x[o]);
        one["burst_sizes"] = ro.sizes;
        one["N"] = ro.n_breakable;
        one["dt"] = jnum(ro.dt);
        one["steps"] = ro.steps;
        one["wall_s"] = jnum(ro.wall_s);
        one["cpu_s"] = jnum(ro.cpu_s);
        one["grain_steps_per_s"] = jnum(ro.steps_per_s);
        one["multi_break_steps"] = ro.multi_break_steps;
        one["stop_reason"] = ro.stop_reason;
        one["phase_seconds"] = ro.phase_seconds;
      }
      jr.push_back(one);
    }
    js["runs"] = jr;
    settings.push_back(js);
  }
  j["settings"] = settings;
  nlohmann::json fams = nlohmann::json::array();
  for (const auto& f : r.families) {
    nlohmann::json jf{{"knob", f.knob}, {"description", f.description},
                      {"reference", plan.settings[f.members[f.reference].setting].name}};
    jf["recommended"] = f.recommended ? nlohmann::json(plan.settings[f.members[*f.recommended].setting].name)
                                      : nlohmann::json(nullptr);
    nlohmann::json mem = nlohmann::json::array();
    for (const auto& mr : f.members) {
      nlohmann::json jm{{"setting", plan.settings[mr.setting].name}, {"value", mr.value},
                        {"is_reference", mr.is_reference}, {"passes", mr.passes}, {"runs", mr.runs},
                        {"wall_s", jnum(mr.wall_s)}, {"wall_sd", jnum(mr.wall_sd)},
                        {"cpu_s", jnum(mr.cpu_s)},  {"grain_steps_per_s", jnum(mr.steps_per_s)},
                        {"steps", jnum(mr.steps)}, {"dt", jnum(mr.dt)}};
      if (f.knob == "effects" && !mr.is_reference) {
        jm["cost_share"] = jnum(mr.cost_share);
        jm["cost_share_per_step"] = jnum(mr.cost_share_per_step);
        jm["effect_phases"] = plan.settings[mr.setting].effect_phases;
        jm["run_saving"] = jnum(mr.run_saving);
        nlohmann::json ps = nlohmann::json::object();
        for (const auto& [k, v] : mr.phase_share) ps[k] = jnum(v);
        jm["phase_share_saved"] = ps;
      }
      nlohmann::json obs = nlohmann::json::object();
      for (std::size_t o = 0; o < kObservables; ++o) {
        const auto& c = mr.obs[o];
        obs[kObservableNames[o]] = {{"reference", jnum(c.reference)}, {"mean", jnum(c.mean)},
                                    {"error", jnum(c.error)},         {"error_se", jnum(c.error_se)},
                                    {"scatter", jnum(c.scatter)},     {"n", c.n},
                                    {"below_scatter", c.below},       {"accepted", c.accepted},
                                    {"pareto", mr.pareto[o]}};
      }
      jm["observables"] = obs;
      mem.push_back(jm);
    }
    jf["members"] = mem;
    fams.push_back(jf);
  }
  j["families"] = fams;
  j["recommendation"] = {{"overrides", r.recommended_overrides}, {"droppable_effects", r.droppable_effects}};
  j["t_corr"] = r.t_corr;
  j["failed_runs"] = r.failed_runs;
  return j;
}

std::string to_markdown(const Plan& plan, const StudyResult& r) {
  auto cell = [](const Comparison& c, bool is_ref) {
    if (is_ref) return fmt::format("{:.4g} ± {:.2g}", c.reference, c.scatter);
    return fmt::format("{}{:+.2g} ± {:.1g}", c.accepted ? "" : "**", c.error, c.error_se) + (c.accepted ? "" : "**");
  };
  std::ostringstream out;
  for (const auto& f : r.families) {
    out << "\n**" << f.knob << "** — " << f.description << "; reference "
        << f.members[f.reference].value << " (its row: mean ± scatter over seeds).\n\n";
    out << "| value | setting | wall s/run | CPU s/run | grain-steps/s |";
    for (const auto* n : kObservableNames) out << ' ' << n << " |";
    if (f.knob == "effects") out << " step cost share | Δt ratio | run saving |";
    out << " passes |\n|---|---|---|---|---|";
    for (std::size_t o = 0; o < kObservables; ++o) out << "---|";
    if (f.knob == "effects") out << "---|---|---|";
    out << "---|\n";
    for (std::size_t m = 0; m < f.members.size(); ++m) {
      const auto& mr = f.members[m];
      out << "| " << mr.value << (f.recommended && *f.recommended == m ? " ✔" : "") << " | `"
          << plan.settings[mr.setting].name << "` | " << fmt::format("{:.1f}", mr.wall_s) << " | "
          << fmt::format("{:.1f}", mr.cpu_s) << " | " << fmt::format("{:.3g}", mr.steps_per_s) << " |";
      for (std::size_t o = 0; o < kObservables; ++o) out << ' ' << cell(mr.obs[o], mr.is_reference) << " |";
      if (f.knob == "effects") {
        if (mr.is_reference)
          out << " — | — | — |";
        else
          out << fmt::format(" {:.0f} % | {:.2f} | {:.0f} % |", 100.0 * mr.cost_share,
                             mr.dt / f.members[f.reference].dt, 100.0 * mr.run_saving);
      }
      out << ' ' << (mr.is_reference ? "ref" : (mr.passes ? "yes" : "no")) << " |\n";
    }
  }
  out << fmt::format("\nRecommended (per knob, the cheapest value whose error is below the scatter in every physical "
                     "observable, with |energy residual| ≤ {:g} of the plate work):",
                     plan.energy_tolerance);
  for (const auto& f : r.families)
    if (f.knob != "effects")
      out << "\n- " << f.knob << ": "
          << (f.recommended ? f.members[*f.recommended].value + " (`" +
                                  plan.settings[f.members[*f.recommended].setting].name + "`)"
                            : std::string("none passes; keep the reference"));
  out << "\n- effects that can be left out: ";
  if (r.droppable_effects.empty()) out << "none";
  for (std::size_t i = 0; i < r.droppable_effects.size(); ++i) out << (i ? ", " : "") << r.droppable_effects[i];
  out << "\n- as --set: ";
  for (const auto& o : r.recommended_overrides) out << '`' << o << "` ";
  out << "\n";
  return out.str();
}

}  // namespace crackle::accuracy
