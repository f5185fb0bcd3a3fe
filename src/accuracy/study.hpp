// The accuracy-versus-cost study (issue 6, "The study"): what Δt, the integrator, the loading
// speed, the resolution and each optional effect do to the answer and to the bill.
//
// The study is a set of *settings* (a list of --set overrides on one base scene), grouped into
// *families*, one per knob. Each family has a reference — its finest setting — and every member
// is compared with that reference over the same seeds, paired per seed:
//
//   error   = mean_k (x_k − x_ref,k)       (k over the seeds present in both)
//   scatter = std_k x_ref,k (n − 1)        (the sample-to-sample scatter of the reference)
//
// so that a numerical error is reported beside the natural scatter of the observable. A setting
// "passes" when |error| ≤ scatter in every physical observable and its energy-balance residual
// stays within a budget (|residual| ≤ energy_tolerance × plate work: the residual is itself a
// measure of numerical error, and its scatter over seeds is no tolerance for it); the
// recommendation of a family is its cheapest passing member (wall time). The burst exponent τ is fitted on the sizes pooled over
// the seeds; its error is τ_pooled − τ_pooled,ref and its scatter the std over seeds of per-seed
// fits of the reference.
//
// Everything here is a pure function of the plan and of parsed run summaries (tests/accuracy);
// report.hpp reads the study folder and writes the report; launch.hpp launches the runs.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/events.hpp"
#include "scene/scene.hpp"

namespace crackle::accuracy {

// ---------------------------------------------------------------------------------------------
// Observables

enum Observable : std::size_t { peak_force, peak_time, damage_at_peak, bursts, tau, energy_residual };
inline constexpr std::size_t kObservables = 6;
/// Column names, in the order of the enum.
extern const std::array<const char*, kObservables> kObservableNames;

// ---------------------------------------------------------------------------------------------
// The plan

enum class Preset { ci, full };
/// "ci" | "full"; throws scene::SceneError otherwise.
Preset parse_preset(const std::string& name);
const char* preset_name(Preset p);

/// One point of the study: the base scene plus `overrides`.
struct Setting {
  std::string name;                    ///< unique; the run folders are DIR/<name>/seed=<k>
  std::vector<std::string> overrides;  ///< --set items on top of the base scene
  /// v0 / v0_base. The peak time is compared as t_peak · v0 / v0_base: the time the base
  /// loading speed needs for the same deflection (t_peak itself scales trivially with 1/v0).
  double speed_ratio = 1.0;
  /// a / a_base (resolution). The coherence length of the burst filter is c · a.
  double length_scale = 1.0;
  /// Effects family: the phases of the step (World::phase_names) the left-out effect lives in.
  std::vector<std::string> effect_phases;
};

/// One knob: its values, each a setting, compared with the reference (the finest value).
struct Family {
  std::string knob;                  ///< "time_step", "loading_speed", "resolution", "effects"
  std::string description;
  std::size_t reference = 0;         ///< index into Plan::settings
  std::vector<std::size_t> members;  ///< indices into Plan::settings (the reference included)
  std::vector<std::string> values;   ///< label of each member's value (same order)
};

struct Plan {
  Preset preset = Preset::ci;
  std::vector<std::string> base;        ///< overrides that turn the built-in defaults into the base scene
  std::vector<Setting> settings;        ///< settings[0] is the base setting itself
  std::vector<Family> families;
  std::vector<std::int64_t> seeds;      ///< specimen.seed = breaking.seed = k for every setting
  double energy_tolerance = 1e-2;       ///< accepted |relative energy residual| of a setting
};

/// The base scene of the study: a small bar (30 × 12 l_p, N ≈ 27 weak-line beams) with the
/// physics of the paper-size stretching scene (λ_ε = 0.05, λ_Θ = 100°, m = 2) and the numerics of
/// the demo (velocity Verlet at half its limit, v0 = 3e-3 l_p/τ, plates of side 3). The burst
/// window is analysis.t_corr_steps = 80 base steps ≈ 1 τ, the time a wave needs to cross a cell:
/// with the default 10 steps (0.12 τ here) nearly every burst of this bar is a single break.
std::vector<std::string> base_overrides();

/// Settings and families of a preset, around `base` (the resolved base scene: the scaled keys of
/// the resolution family are multiples of its values). `seeds` empty: the preset's seeds.
Plan make_plan(Preset preset, const scene::SceneDef& base, const std::vector<std::int64_t>& seeds = {});

/// Folder of one run, relative to the study folder.
std::string run_folder(const Setting& s, std::int64_t seed);
/// The full --set list of one run: the setting's overrides, the seeds and the thread count.
std::vector<std::string> run_overrides(const Setting& s, std::int64_t seed, std::int64_t threads);

// ---------------------------------------------------------------------------------------------
// One run, reduced to the observables

struct RunObs {
  bool ok = false;                               ///< a complete run was read
  std::array<double, kObservables> x{};          ///< tau: the fit of this run alone (NaN if < 5 bursts)
  std::vector<std::int64_t> sizes;               ///< burst sizes passing the coherence filter
  std::int64_t n_breakable = 0;                  ///< N, the largest possible burst
  double dt = 0.0, wall_s = 0.0, steps_per_s = 0.0;
  double cpu_s = std::numeric_limits<double>::quiet_NaN();  ///< CPU time of the run's process (rusage), if known
  std::uint64_t steps = 0, multi_break_steps = 0;
  std::map<std::string, double> phase_seconds;
  std::string stop_reason;
};

/// Observables of a run from its summary.json and events.csv. Bursts: find_bursts with t_corr [τ]
/// (the same window in τ for every setting of the study), then coherence_mask(c); their number
/// and sizes are those passing the filter. τ of the run: fit_bounded_powerlaw on {1..N}.
RunObs observe_run(const nlohmann::json& summary, const std::vector<model::BreakEvent>& events, double t_corr,
                   double coherence, double speed_ratio);

// ---------------------------------------------------------------------------------------------
// Statistics (pure; tests/accuracy/test_accuracy.cpp)

double mean(const std::vector<double>& x);         ///< of the finite values; NaN if none
double sample_std(const std::vector<double>& x);   ///< (n − 1) of the finite values; NaN if < 2

struct Comparison {
  double reference = 0.0;  ///< mean of the reference over the seeds
  double mean = 0.0;       ///< mean of the setting over the seeds
  double error = 0.0;      ///< mean paired difference setting − reference
  double error_se = 0.0;   ///< its standard error, std(differences)/√n (NaN if n < 2)
  double scatter = 0.0;    ///< std over seeds of the reference
  std::size_t n = 0;       ///< seeds present in both
  bool below = false;      ///< |error| ≤ scatter (both finite)
  bool accepted = false;   ///< counts as passing: `below`, or for the energy residual |mean| ≤ tolerance
};

/// Per-seed paired comparison; x[k] and ref[k] belong to the same seed, NaN = missing.
Comparison compare_paired(const std::vector<double>& x, const std::vector<double>& ref);

/// |error| ≤ scatter, with both finite (a zero scatter is passed only by a zero error).
bool below_scatter(double error, double scatter);

/// Burst exponent of pooled sizes on {1..kmax} (fit_bounded_powerlaw); NaN if fewer than
/// `min_samples` sizes or only one distinct size (the likelihood has no interior maximum).
struct TauFit {
  double tau = 0.0, sigma = 0.0;
  std::size_t n = 0;
};
TauFit fit_tau(const std::vector<std::int64_t>& sizes, std::int64_t kmax, std::size_t min_samples = 5);

/// Non-dominated points when minimising both cost and error: point i is on the front unless some
/// j has cost_j ≤ cost_i and error_j ≤ error_i with one of them strictly smaller. Points with a
/// non-finite coordinate are never on the front and dominate nothing. Equal points are all kept.
std::vector<bool> pareto_front(const std::vector<double>& cost, const std::vector<double>& error);

/// Index of the cheapest passing candidate (finite cost); nullopt if none passes.
std::optional<std::size_t> cheapest_passing(const std::vector<double>& cost, const std::vector<bool>& passes);

/// Cost share of an effect from the phase timers, from shares *within* runs: with f the share of
/// the step spent in the phases the effect lives in (f_with in the runs with it, f_without in the
/// runs without), and the other phases taking the same time per step in both,
///   cost share = 1 − (1 − f_with)/(1 − f_without).
/// Only ratios inside one run enter, so a machine shared with other work (which slows every
/// phase alike) does not bias it — unlike a comparison of seconds between runs.
double cost_share(double f_with, double f_without);

/// The same from absolute per-step times: 1 − (phase time per step without)/(with). Kept beside
/// the first as a check; it is biased whenever the load of the machine differs between the runs.
double cost_share_per_step(double phase_seconds_with, double steps_with, double phase_seconds_without,
                           double steps_without);

/// Share of a run's step time spent in `phases` (NaN without phase timers).
double phase_fraction(const std::map<std::string, double>& phase_seconds, const std::vector<std::string>& phases);

// ---------------------------------------------------------------------------------------------
// The study

struct MemberResult {
  std::size_t setting = 0;
  std::string value;
  bool is_reference = false;
  std::array<Comparison, kObservables> obs{};
  std::array<bool, kObservables> pareto{};   ///< on the front of |error| against wall time
  bool passes = false;                       ///< accepted in every observable
  std::size_t runs = 0;                      ///< complete runs (of the plan's seeds)
  double wall_s = 0.0, wall_sd = 0.0;        ///< mean and std of the wall time per run [s]
  double cpu_s = 0.0;                        ///< mean CPU time per run [s] (NaN if unknown)
  double steps_per_s = 0.0;                  ///< mean grain-steps/s
  double steps = 0.0;                        ///< mean number of steps per run
  double dt = 0.0;                           ///< mean Δt [τ]
  double cost_share = 0.0;                   ///< effects: share of the step time the effect costs (NaN otherwise)
  double cost_share_per_step = 0.0;          ///< effects: the same from least per-step seconds (a check)
  /// effects: 1 − CPU time per run without / with (wall time where CPU time is unknown). Unlike
  /// the cost share it includes what the effect does to Δt (its damping can lower the stability
  /// limit) and to how long the run lasts.
  double run_saving = 0.0;
  std::map<std::string, double> phase_share; ///< effects: per phase, the saved share of the step time (per step)
};

struct FamilyResult {
  std::string knob, description;
  std::size_t reference = 0;                 ///< index into members
  std::vector<MemberResult> members;
  std::optional<std::size_t> recommended;    ///< index into members (time_step, loading_speed, resolution)
};

struct StudyResult {
  std::vector<FamilyResult> families;
  std::vector<std::string> droppable_effects;     ///< effects whose absence stays below the scatter
  std::vector<std::string> recommended_overrides; ///< the picks of the families, as --set items
  std::vector<double> t_corr;                     ///< per seed, the burst window used [τ]
  std::vector<std::string> failed_runs;           ///< folders without a complete run
};

/// Analyses the runs: runs[s][k] is setting s and plan.seeds[k] (ok = false where missing).
/// Pareto flags are set per observable over every non-reference member of every family.
StudyResult analyse(const Plan& plan, const std::vector<std::vector<RunObs>>& runs);

/// Tidy table: one row per family member and observable. Columns: setting, knob, value,
/// observable, reference, error, scatter, wall_s, steps_per_s, then mean, error_se, n_seeds,
/// is_reference, below_scatter, accepted, passes, pareto, cost_share, recommended, cpu_s.
std::string to_csv(const Plan& plan, const StudyResult& r);
nlohmann::json to_json(const Plan& plan, const StudyResult& r, const std::vector<std::vector<RunObs>>& runs);
/// The tables of docs/accuracy.md (markdown), from the result alone.
std::string to_markdown(const Plan& plan, const StudyResult& r);

}  // namespace crackle::accuracy
