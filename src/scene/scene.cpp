// The only reader of scene files. Every key is registered once in key_specs(): its section,
// name, unit, meaning, range and where it lives in SceneDef. Parsing, range checks, the
// resolved scene written next to a run's outputs, and docs/scenes.md all come from that list.
#include "scene/scene.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <toml++/toml.h>
#include <variant>

namespace crackle::scene {
namespace {

using Value = std::variant<bool, std::int64_t, double, std::string>;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = false;  ///< lo excluded
};
Range at_least(double lo) { return {lo, kInf, false}; }
Range above(double lo) { return {lo, kInf, true}; }
Range between(double lo, double hi) { return {lo, hi, false}; }

struct KeySpec {
  std::string section, key, unit, doc;
  Range range;
  std::vector<std::string> choices;  ///< allowed strings (empty = any)
  std::function<void(SceneDef&, const Value&)> set;
  std::function<Value(const SceneDef&)> get;
  [[nodiscard]] std::string path() const { return section + "." + key; }
};

template <class Sec, class T>
KeySpec spec(const char* section, Sec SceneDef::*sec, const char* key, T Sec::*field,
             const char* unit, const char* doc, Range range = {},
             std::vector<std::string> choices = {}) {
  KeySpec s{section, key, unit, doc, range, std::move(choices), {}, {}};
  s.set = [sec, field](SceneDef& d, const Value& v) { (d.*sec).*field = std::get<T>(v); };
  s.get = [sec, field](const SceneDef& d) { return Value{(d.*sec).*field}; };
  return s;
}

const std::vector<KeySpec>& key_specs() {
  using S = SceneDef;
  static const std::vector<KeySpec> specs = {
      // [run]
      spec("run", &S::run, "name", &RunDef::name, "-", "label of the run, copied to summary.json"),
      spec("run", &S::run, "t_max", &RunDef::t_max, "τ", "stop time; 0 = no limit", at_least(0)),
      spec("run", &S::run, "max_steps", &RunDef::max_steps, "steps", "hard limit on the number of steps", at_least(1)),
      spec("run", &S::run, "stop_when_broken", &RunDef::stop_when_broken, "-", "stop as soon as every weak-line beam is broken"),
      spec("run", &S::run, "threads", &RunDef::threads, "-", "worker threads; 0 = all cores. Results do not depend on it", between(0, 256)),
      spec("run", &S::run, "simd", &RunDef::simd, "-", "vector kernels where the processor has AVX2 or AVX-512: beams (bit for bit the scalar law) and bonded-neighbour contacts (the same overlaps and forces to round-off, ~1e-15 relative). Results do not depend on the thread count either way"),
      spec("run", &S::run, "simd_isa", &RunDef::simd_isa, "-", "the widest instruction set of the bonded-neighbour contact kernel, if the processor has it (else AVX2): eight lanes (avx512) or four (avx2), the same bits either way", {}, {"avx512", "avx2"}),
      spec("run", &S::run, "progress_every", &RunDef::progress_every, "steps", "steps between progress lines; 0 = about one per second", at_least(0)),
      // [specimen]
      spec("specimen", &S::specimen, "length", &SpecimenDef::length, "l_p", "bar length L", between(4, 1e4)),
      spec("specimen", &S::specimen, "height", &SpecimenDef::height, "l_p", "bar height (cross-section) L_c", between(2, 1e4)),
      spec("specimen", &S::specimen, "cell_size", &SpecimenDef::cell_size, "l_p", "lattice spacing a; the unit l_p := a, so keep 1 unless rescaling", above(0)),
      spec("specimen", &S::specimen, "lattice", &SpecimenDef::lattice, "-", "seed lattice: one seed per a×a cell, or a Poisson process of density 1/a²", {}, {"vectorizable", "poisson"}),
      spec("specimen", &S::specimen, "disorder", &SpecimenDef::disorder, "-", "vectorizable lattice: seeds fall in a centred sub-square of side disorder·a", {0.0, 1.0, true}),
      spec("specimen", &S::specimen, "edge_margin", &SpecimenDef::edge_margin, "a", "seeds are kept at least this far from the bar outline (avoids slivers)", between(0, 0.5)),
      spec("specimen", &S::specimen, "min_edge", &SpecimenDef::min_edge, "l_p", "shared edges shorter than this get no beam", between(0, 0.5)),
      spec("specimen", &S::specimen, "seed", &SpecimenDef::seed, "-", "tessellation seed", at_least(0)),
      spec("specimen", &S::specimen, "weak_line_offset", &SpecimenDef::weak_line_offset, "l_p", "weak line at x = L/2 + offset"),
      spec("specimen", &S::specimen, "thickness", &SpecimenDef::thickness, "l_p", "out-of-plane thickness t (mass, beam section, contact force)", above(0)),
      spec("specimen", &S::specimen, "density", &SpecimenDef::density, "ρ", "mass density", above(0)),
      // [material]
      spec("material", &S::material, "beam_modulus", &MaterialDef::beam_modulus, "E_b", "Young's modulus of the beams", above(0)),
      spec("material", &S::material, "particle_modulus", &MaterialDef::particle_modulus, "E_b", "overlap stiffness E_p between grains", at_least(0)),
      spec("material", &S::material, "plate_modulus", &MaterialDef::plate_modulus, "E_b", "overlap stiffness between plates and grains", above(0)),
      spec("material", &S::material, "min_contact_length", &MaterialDef::min_contact_length, "l_p", "floor of the contact length l_c in F = E t A / l_c", above(0)),
      // [breaking]
      spec("breaking", &S::breaking, "lambda_eps", &BreakingDef::lambda_eps, "-", "Weibull scale λ_ε of the strain thresholds", above(0)),
      spec("breaking", &S::breaking, "lambda_theta", &BreakingDef::lambda_theta, "theta_unit", "Weibull scale λ_Θ of the bending thresholds", above(0)),
      spec("breaking", &S::breaking, "m", &BreakingDef::m, "-", "Weibull exponent of both thresholds (paper: 1 ≤ m ≤ 50)", between(0.5, 1000)),
      spec("breaking", &S::breaking, "seed", &BreakingDef::seed, "-", "threshold seed, separate from the tessellation seed", at_least(0)),
      spec("breaking", &S::breaking, "theta_unit", &BreakingDef::theta_unit, "-", "unit of lambda_theta", {}, {"degree", "radian"}),
      spec("breaking", &S::breaking, "tension_only", &BreakingDef::tension_only, "-", "use max(ε, 0) in the breaking rule: compression alone never breaks a beam"),
      spec("breaking", &S::breaking, "disorder", &BreakingDef::disorder, "-", "weibull: thresholds drawn from Weibull(λ, m); none: every weak-line beam at the Weibull mean λ Γ(1 + 1/m), no disorder (a control: the statistics checks of .ci/figures must fail on it)", {}, {"weibull", "none"}),
      // [plates]
      spec("plates", &S::plates, "side", &PlatesDef::side, "l_p", "side S of the three square plates", above(0)),
      spec("plates", &S::plates, "support_inset", &PlatesDef::support_inset, "l_p", "support plate centres at x = inset and x = L - inset", at_least(0)),
      spec("plates", &S::plates, "load_offset", &PlatesDef::load_offset, "l_p", "loading plate centre at x = L/2 + offset"),
      spec("plates", &S::plates, "speed", &PlatesDef::speed, "l_p/τ", "speed v0 of the loading plate", above(0)),
      spec("plates", &S::plates, "max_step_move", &PlatesDef::max_step_move, "l_p", "driving = speed: a run is refused when v0 Δt exceeds this, the plate's move per step (half the largest plate overlap of the shipped runs, docs/model.md #30)", {0.0, 1.0, true}),
      spec("plates", &S::plates, "ramp_time", &PlatesDef::ramp_time, "τ", "the plate speed rises smoothly, v0 (1 − cos(π t/T_r))/2, over this time; 0 = at once", at_least(0)),
      spec("plates", &S::plates, "friction", &PlatesDef::friction, "-", "Coulomb coefficient between plates and grains", at_least(0)),
      spec("plates", &S::plates, "driving", &PlatesDef::driving, "-", "speed: the top plate moves at v0, every step integrated; quasi_static: the v0 → 0 limit (equilibrium between avalanches, the plate advanced straight to the next break, avalanches integrated with the plate held; docs/model.md #24)", {}, {"speed", "quasi_static"}),
      spec("plates", &S::plates, "start", &PlatesDef::start, "-", "driving = speed: start from the unloaded bar (rest) or from the equilibrium at start_fraction × the first break's displacement, grains moving at v0 dq/dδ (first_break)", {}, {"rest", "first_break"}),
      spec("plates", &S::plates, "start_fraction", &PlatesDef::start_fraction, "-", "start = first_break: the starting displacement as a fraction of the first break's", {0.0, 1.0, true}),
      // [contact]
      spec("contact", &S::contact, "damping", &ContactDef::damping, "-", "normal damping γ_n in F_d = -γ_n sqrt(m_eff E t) v_n", at_least(0)),
      spec("contact", &S::contact, "friction", &ContactDef::friction, "-", "Coulomb coefficient μ between grains", at_least(0)),
      spec("contact", &S::contact, "tangential_damping", &ContactDef::tangential_damping, "-", "γ_t in F_t = -sgn(v_t) min(γ_t sqrt(m_eff E t)|v_t|, μ F_n)", at_least(0)),
      spec("contact", &S::contact, "skin", &ContactDef::skin, "l_p", "neighbour-list skin: the list is rebuilt when a grain moved skin/2", above(0)),
      spec("contact", &S::contact, "bonded_overlap", &ContactDef::bonded_overlap, "-", "overlap of bonded neighbours: exact (polygon clipping) or shared_edge (a closed form in the relative motion at the shared edge, exact to first order, falling back to the clipping where its assumptions fail; docs/model.md #36)", {}, {"exact", "shared_edge"}),
      // [damping]
      spec("damping", &S::damping, "beam_eta", &DampingDef::beam_eta, "τ", "Kelvin–Voigt time η of the beams", at_least(0)),
      spec("damping", &S::damping, "global", &DampingDef::global, "1/τ", "global drag rate γ_g (force -γ_g m v, torque -γ_g I ω)", at_least(0)),
      // [integrator]
      spec("integrator", &S::integrator, "scheme", &IntegratorDef::scheme, "-", "gear5: 6-value Gear predictor–corrector; verlet: velocity Verlet", {}, {"gear5", "verlet"}),
      spec("integrator", &S::integrator, "dt", &IntegratorDef::dt, "τ", "time step; 0 = dt_fraction × the estimated stability limit", at_least(0)),
      spec("integrator", &S::integrator, "dt_fraction", &IntegratorDef::dt_fraction, "-", "Δt as a fraction of the stability limit when dt = 0", {0.0, 1.0, true}),
      spec("integrator", &S::integrator, "allow_unstable", &IntegratorDef::allow_unstable, "-", "accept a dt above the estimated stability limit"),
      spec("integrator", &S::integrator, "gear_c0", &IntegratorDef::gear_c0, "-", "Gear corrector coefficient c0 (3/16 = 0.1875 conservative, 3/20 = 0.15 velocity-dependent forces)", between(0, 1)),
      // [effects]
      spec("effects", &S::effects, "beams", &EffectsDef::beams, "-", "elastic beams between bonded grains"),
      spec("effects", &S::effects, "breaking", &EffectsDef::breaking, "-", "weak-line beams break by the failure index"),
      spec("effects", &S::effects, "contacts", &EffectsDef::contacts, "-", "overlap force between grains that are not bonded"),
      spec("effects", &S::effects, "bonded_contacts", &EffectsDef::bonded_contacts, "-", "overlap force also between bonded neighbours"),
      spec("effects", &S::effects, "plates", &EffectsDef::plates, "-", "the three loading plates"),
      spec("effects", &S::effects, "friction", &EffectsDef::friction, "-", "tangential friction in contacts"),
      spec("effects", &S::effects, "contact_damping", &EffectsDef::contact_damping, "-", "normal damping in contacts"),
      spec("effects", &S::effects, "beam_damping", &EffectsDef::beam_damping, "-", "Kelvin–Voigt damping of the beams"),
      spec("effects", &S::effects, "global_damping", &EffectsDef::global_damping, "-", "global drag on every grain"),
      // [output]
      spec("output", &S::output, "force_every", &OutputDef::force_every, "steps", "steps between rows of force.csv", at_least(1)),
      spec("output", &S::output, "energy_every", &OutputDef::energy_every, "steps", "steps between rows of energy.csv", at_least(1)),
      spec("output", &S::output, "vtu_frames", &OutputDef::vtu_frames, "-", "VTU snapshots spread over the run (0 = none)", at_least(0)),
      spec("output", &S::output, "vtu_every", &OutputDef::vtu_every, "steps", "one VTU snapshot every K steps (0 = use vtu_frames)", at_least(0)),
      spec("output", &S::output, "vtu_layout", &OutputDef::vtu_layout, "-", "inline: base64 binary inside each DataArray (every ParaView reads it); appended: one raw block after the XML (smaller, faster; ParaView 5.11 with Debian 12's patched expat cannot read it, docs/paraview.md)", {}, {"inline", "appended"}),
      spec("output", &S::output, "checkpoint_wall", &OutputDef::checkpoint_wall, "s", "write DIR.partial/checkpoint.bin, the whole state of the run, every this many seconds of wall time (0 = never; SIGINT and SIGTERM always write one); crackle run --resume DIR.partial continues from it bit for bit (docs/model.md #31)", at_least(0)),
      spec("output", &S::output, "checkpoint_every", &OutputDef::checkpoint_every, "τ", "also write a checkpoint every this much simulated time (loading time included under quasi-static driving); 0 = only by wall time", at_least(0)),
      spec("output", &S::output, "vtu_compression", &OutputDef::vtu_compression, "-", "compressor of the VTU data blocks: lz4 is fast; zlib writes 0.73× the bytes in 3× the time (docs/performance.md, \"VTU layout\")", {}, {"lz4", "zlib", "none"}),
      // [render]
      spec("render", &S::render, "enabled", &RenderDef::enabled, "-", "render frames while simulating"),
      spec("render", &S::render, "frames", &RenderDef::frames, "-", "frames spread over the run (when every = 0)", at_least(1)),
      spec("render", &S::render, "every", &RenderDef::every, "steps", "one frame every K steps (0 = use frames)", at_least(0)),
      spec("render", &S::render, "on_breaks", &RenderDef::on_breaks, "-", "also render right after steps in which beams broke"),
      spec("render", &S::render, "width", &RenderDef::width, "px", "frame width (even)", between(64, 8192)),
      spec("render", &S::render, "height", &RenderDef::height, "px", "frame height (even)", between(64, 8192)),
      spec("render", &S::render, "view", &RenderDef::view, "-", "whole bar, close-up on the crack tip, or both", {}, {"bar", "tip", "both"}),
      spec("render", &S::render, "strain_range", &RenderDef::strain_range, "-", "beam colour range ±ε; 0 = automatic", at_least(0)),
      spec("render", &S::render, "tip_window", &RenderDef::tip_window, "l_p", "side of the close-up view", above(0)),
      spec("render", &S::render, "png", &RenderDef::png, "-", "keep PNG frames"),
      spec("render", &S::render, "movie", &RenderDef::movie, "-", "encode movie.mp4 with ffmpeg (H.264)"),
      spec("render", &S::render, "fps", &RenderDef::fps, "1/s", "movie frame rate", between(1, 120)),
      spec("render", &S::render, "crf", &RenderDef::crf, "-", "x264 constant rate factor (lower = better)", between(0, 51)),
      spec("render", &S::render, "draw_cracks", &RenderDef::draw_cracks, "-", "draw the crack along the shared edges of broken beams"),
      // [quasi_static]
      spec("quasi_static", &S::quasi_static, "force_tol", &QuasiStaticDef::force_tol, "E_b t l_p", "equilibrium tolerance: largest force (and torque / l_p) on any grain", between(1e-15, 1e-3)),
      spec("quasi_static", &S::quasi_static, "stall_tol", &QuasiStaticDef::stall_tol, "E_b t l_p", "a solve whose Newton step no longer lowers the residual (the overlap force's normal jumps where a contact's crossing topology changes) is accepted when its residual is below this; counted as stalled in summary.json", between(1e-15, 1e-3)),
      spec("quasi_static", &S::quasi_static, "relax_rounds", &QuasiStaticDef::relax_rounds, "-", "when Newton's method stalls above stall_tol: rounds of damped dynamics (the step's own force laws, plate held, no breaking, clock stopped), each twice as long as the one before and followed by Newton again, before the run stops with an error", between(0, 20)),
      spec("quasi_static", &S::quasi_static, "relax_steps", &QuasiStaticDef::relax_steps, "steps", "time steps of the first damped-dynamics round (doubled every round)", between(1, 100000000)),
      spec("quasi_static", &S::quasi_static, "relax_drag", &QuasiStaticDef::relax_drag, "1/τ", "drag rate γ of the damped-dynamics rounds (-γ m v, -γ I ω)", above(0)),
      spec("quasi_static", &S::quasi_static, "max_newton", &QuasiStaticDef::max_newton, "-", "Newton iterations per equilibrium solve before the run stops with an error", between(1, 10000)),
      spec("quasi_static", &S::quasi_static, "break_tol", &QuasiStaticDef::break_tol, "-", "the plate is advanced until the largest failure index is in [1, 1 + break_tol]", between(1e-10, 0.1)),
      spec("quasi_static", &S::quasi_static, "max_bracket", &QuasiStaticDef::max_bracket, "-", "equilibrium solves per load advance before the run stops with an error", between(2, 10000)),
      spec("quasi_static", &S::quasi_static, "max_failed_solves", &QuasiStaticDef::max_failed_solves, "-", "failed equilibrium solves in one load advance (each costs a damped-dynamics round) after which the advance is taken as unstable: the avalanche starts from the last equilibrium with the plate just past it (counted in unstable_advances)", between(1, 10000)),
      spec("quasi_static", &S::quasi_static, "relax_resumes", &QuasiStaticDef::relax_resumes, "-", "an avalanche whose relaxation finds no equilibrium (after relax_rounds) goes on with its dynamics from where the relaxation stopped, at most this many times, before the run stops with an error (counted as relax_resumes in summary.json)", between(0, 1000)),
      spec("quasi_static", &S::quasi_static, "quiet_time", &QuasiStaticDef::quiet_time, "τ", "an avalanche has died out after this long without a break and with kinetic energy ≤ kinetic_tol × beam energy", above(0)),
      spec("quasi_static", &S::quasi_static, "kinetic_tol", &QuasiStaticDef::kinetic_tol, "-", "kinetic energy, as a fraction of the beams' elastic energy, below which a quiet avalanche has died out", at_least(0)),
      spec("quasi_static", &S::quasi_static, "max_tail", &QuasiStaticDef::max_tail, "τ", "an avalanche has died out after this long without a break, whatever its kinetic energy (≥ quiet_time)", above(0)),
      spec("quasi_static", &S::quasi_static, "max_step", &QuasiStaticDef::max_step, "l_p", "largest move of a grain in one Newton iteration (longer steps are scaled down)", above(0)),
      spec("quasi_static", &S::quasi_static, "max_increment", &QuasiStaticDef::max_increment, "l_p", "largest plate advance from one equilibrium to the next solve; a solve that fails is retried from the last equilibrium with half the advance", above(0)),
      spec("quasi_static", &S::quasi_static, "end_intact", &QuasiStaticDef::end_intact, "beams", "the run ends as failed (not as an error) when the solver can find no equilibrium and at most this many weak-line beams are intact: the halves are wedged together by the last beam(s) under the plate, a mechanism", between(0, 1000)),
      spec("quasi_static", &S::quasi_static, "end_deflection", &QuasiStaticDef::end_deflection, "-", "the run ends as failed (not as an error) when, past the force peak (the analysis.peak_drop and analysis.peak_avalanche rules), the plate would have to go beyond this × the deflection at the peak to break the next beam: the broken halves are jammed between the plates or tied by a beam that cannot break; 0 = never (docs/model.md #34)", at_least(0)),
      spec("quasi_static", &S::quasi_static, "end_past_peak", &QuasiStaticDef::end_past_peak, "-", "past the force peak (the analysis.peak_drop and analysis.peak_avalanche rules, as for end_deflection), a solver that finds no equilibrium ends the run as failed (not as an error): the broken halves, jammed between the plates, have no quasi-static state near the last one; false = stop with an error, as before the peak (docs/model.md #35)"),
      spec("quasi_static", &S::quasi_static, "failed_force", &QuasiStaticDef::failed_force, "-", "the run ends (complete failure) when an avalanche dies out with the plate force, averaged over its quiet tail, below this fraction of the largest force so far: the pieces no longer carry the load and have no unique equilibrium", between(0, 1)),
      spec("quasi_static", &S::quasi_static, "linear_solver", &QuasiStaticDef::linear_solver, "-", "Newton's linear solves: lu factorizes the finite-difference tangent at every iteration (sparse LU); gmres solves with the exact tangent applied matrix-free (a directional difference of the force laws) by GMRES, preconditioned by the last LU factorization, re-factorized only when GMRES needs more than krylov_max iterations (docs/model.md #29)", {}, {"lu", "gmres"}),
      spec("quasi_static", &S::quasi_static, "krylov_tol", &QuasiStaticDef::krylov_tol, "-", "gmres: a linear solve ends when its residual is this fraction of the right-hand side's", between(1e-12, 0.1)),
      spec("quasi_static", &S::quasi_static, "krylov_max", &QuasiStaticDef::krylov_max, "-", "gmres: iterations of one linear solve before the tangent is re-factorized at the current state and the solve is repeated", between(1, 1000)),
      spec("quasi_static", &S::quasi_static, "krylov_refresh", &QuasiStaticDef::krylov_refresh, "-", "gmres: a linear solve that needed more iterations than this has a stale preconditioner; the tangent is factorized anew before the next solve (≤ krylov_max)", between(1, 1000)),
      // [analysis]
      spec("analysis", &S::analysis, "t_corr_steps", &AnalysisDef::t_corr_steps, "Δt", "burst correlation time t_corr in time steps", above(0)),
      spec("analysis", &S::analysis, "t_corr", &AnalysisDef::t_corr, "τ", "burst correlation time in τ; > 0 replaces t_corr_steps × Δt", at_least(0)),
      spec("analysis", &S::analysis, "coherence", &AnalysisDef::coherence, "l_p", "drop bursts with h/Δ above this", above(0)),
      spec("analysis", &S::analysis, "nucl_window_lo", &AnalysisDef::nucl_window_lo, "L_c", "l_nucl sampled while the crack length is above this", between(0, 1)),
      spec("analysis", &S::analysis, "nucl_window_hi", &AnalysisDef::nucl_window_hi, "L_c", "... and below this", between(0, 1)),
      spec("analysis", &S::analysis, "smooth_window", &AnalysisDef::smooth_window, "samples", "moving-average window for the force peak; 0 = automatic", at_least(0)),
      spec("analysis", &S::analysis, "peak_drop", &AnalysisDef::peak_drop, "-", "the force peak (t_peak, F_peak, D at the peak) is the largest force before the force first falls below (1 - peak_drop) × its largest value so far: the paper's peak, where the force drops suddenly; a later rise (the broken halves jammed, or held by one overstretched beam) is not the bar's; 1 = the largest force of the whole run (docs/model.md #32)", Range{0.0, 1.0, true}),
      spec("analysis", &S::analysis, "peak_avalanche", &AnalysisDef::peak_avalanche, "-", "quasi-static runs: the force peak is also before the first avalanche (the breaks one load advance sets off) that breaks at least this fraction of the weak-line beams, the crack running through the bar, even when the broken halves, jammed between the plates, keep the force from falling by peak_drop; 0 = no such end (docs/model.md #33)", between(0, 1)),
  };
  return specs;
}

std::string where(const std::string& file, const toml::source_region& src) {
  if (src.begin.line > 0) return fmt::format("{}:{}", file, src.begin.line);
  return file;
}

std::string value_text(const Value& v) {
  return std::visit(
      [](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, bool>) return x ? "true" : "false";
        else if constexpr (std::is_same_v<T, std::string>) return "\"" + x + "\"";
        else return fmt::format("{}", x);
      },
      v);
}

std::string range_text(const KeySpec& s, const Value& def) {
  if (!s.choices.empty()) {
    std::string r;
    for (const auto& c : s.choices) r += (r.empty() ? "" : " | ") + ("\"" + c + "\"");
    return r;
  }
  if (std::holds_alternative<bool>(def)) return "true | false";
  if (std::holds_alternative<std::string>(def)) return "any text";
  const Range& r = s.range;
  const bool has_lo = std::isfinite(r.lo), has_hi = std::isfinite(r.hi);
  if (has_lo && has_hi) return fmt::format("{}{}, {}]", r.lo_open ? "(" : "[", r.lo, r.hi);
  if (has_lo) return fmt::format("{} {}", r.lo_open ? ">" : "≥", r.lo);
  if (has_hi) return fmt::format("≤ {}", r.hi);
  return "any number";
}

const char* type_name(const Value& v) {
  switch (v.index()) {
    case 0: return "a boolean";
    case 1: return "an integer";
    case 2: return "a number";
    default: return "a string";
  }
}

/// Convert a TOML node to the key's type, check the range, or throw with file:line and key.
Value convert(const KeySpec& s, const toml::node& node, const Value& def, const std::string& at) {
  auto fail = [&](const std::string& got) -> SceneError {
    return SceneError(fmt::format("{}: key '{}': expected {} in {}, got {}", at, s.path(),
                                  type_name(def), range_text(s, def), got));
  };
  auto got_text = [&]() {
    std::ostringstream o;
    node.visit([&](auto&& x) { o << x; });
    return o.str();
  };
  Value v;
  if (std::holds_alternative<bool>(def)) {
    if (!node.is_boolean()) throw fail(got_text());
    v = *node.value<bool>();
  } else if (std::holds_alternative<std::int64_t>(def)) {
    if (!node.is_integer()) throw fail(got_text());
    v = *node.value<std::int64_t>();
  } else if (std::holds_alternative<double>(def)) {
    if (!node.is_number()) throw fail(got_text());
    v = *node.value<double>();
  } else {
    if (!node.is_string()) throw fail(got_text());
    v = *node.value<std::string>();
  }
  if (const auto* x = std::get_if<std::string>(&v)) {
    if (!s.choices.empty() && std::find(s.choices.begin(), s.choices.end(), *x) == s.choices.end())
      throw fail(got_text());
  } else if (!std::holds_alternative<bool>(v)) {
    const double d = std::holds_alternative<double>(v) ? std::get<double>(v)
                                                       : static_cast<double>(std::get<std::int64_t>(v));
    const Range& r = s.range;
    if (!std::isfinite(d) || d < r.lo || d > r.hi || (r.lo_open && d == r.lo)) throw fail(got_text());
  }
  return v;
}

/// Returns the key path it set ("section.key").
std::string apply_override(toml::table& root, const std::string& ov) {
  const auto eq = ov.find('=');
  const std::string origin = "--set " + ov;
  if (eq == std::string::npos || eq == 0)
    throw SceneError(fmt::format("{}: expected section.key=value", origin));
  const std::string path = ov.substr(0, eq), text = ov.substr(eq + 1);
  const auto dot = path.find('.');
  if (dot == std::string::npos || path.find('.', dot + 1) != std::string::npos)
    throw SceneError(fmt::format("{}: key '{}': expected section.key", origin, path));
  const std::string sec = path.substr(0, dot), key = path.substr(dot + 1);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + text, std::string_view{origin});
  } catch (const toml::parse_error&) {
    // A bare word is a string: --set integrator.scheme=verlet
    parsed = toml::parse("v = \"\"", std::string_view{origin});
    parsed.insert_or_assign("v", text);
  }
  auto* table = root[sec].as_table();
  if (!table) {
    root.insert_or_assign(sec, toml::table{});
    table = root[sec].as_table();
  }
  table->insert_or_assign(key, *parsed.get("v"));
  return path;
}

void validate(const SceneDef& d, const std::string& file) {
  auto fail = [&](const std::string& key, const std::string& what) {
    return SceneError(fmt::format("{}: key '{}': {}", file, key, what));
  };
  const auto& sp = d.specimen;
  if (sp.height < 2 * sp.cell_size)
    throw fail("specimen.height", "expected at least two cells (2 × cell_size)");
  if (std::abs(sp.weak_line_offset) > 0.5 * sp.length - 2 * sp.cell_size)
    throw fail("specimen.weak_line_offset", "expected the weak line at least two cells inside the bar");
  const auto& pl = d.plates;
  if (pl.support_inset + 0.5 * pl.side > 0.5 * sp.length + pl.load_offset - 0.5 * pl.side ||
      pl.support_inset > 0.5 * sp.length)
    throw fail("plates.support_inset", "expected the support plates outside the loading plate");
  if (std::abs(pl.load_offset) + 0.5 * pl.side > 0.5 * sp.length)
    throw fail("plates.load_offset", "expected the loading plate above the bar");
  if (d.render.width % 2 != 0) throw fail("render.width", "expected an even number of pixels (H.264)");
  if (d.render.height % 2 != 0) throw fail("render.height", "expected an even number of pixels (H.264)");
  if (d.quasi_static.stall_tol < d.quasi_static.force_tol)
    throw fail("quasi_static.stall_tol", "expected stall_tol ≥ force_tol");
  if (d.quasi_static.krylov_refresh > d.quasi_static.krylov_max)
    throw fail("quasi_static.krylov_refresh", "expected krylov_refresh ≤ krylov_max");
  if (d.quasi_static.max_tail < d.quasi_static.quiet_time)
    throw fail("quasi_static.max_tail", "expected max_tail ≥ quiet_time");
  if (d.plates.driving == "quasi_static" && d.plates.start != "rest")
    throw fail("plates.start", "expected \"rest\" with driving = \"quasi_static\" (first_break is for the dynamic driving)");
  if (d.analysis.nucl_window_lo >= d.analysis.nucl_window_hi)
    throw fail("analysis.nucl_window_lo", "expected nucl_window_lo < nucl_window_hi");
}

SceneDef from_table(toml::table& root, const std::string& file, const std::vector<std::string>& overrides) {
  std::map<std::string, std::string> origin;  // key path -> "--set ..." for messages
  for (const auto& ov : overrides) origin[apply_override(root, ov)] = "--set " + ov;
  SceneDef def;
  const SceneDef defaults;
  def.source = file;
  const auto& specs = key_specs();
  for (auto&& [sec_key, sec_node] : root) {
    const std::string sec{sec_key.str()};
    const bool known_section =
        std::any_of(specs.begin(), specs.end(), [&](const KeySpec& s) { return s.section == sec; });
    if (!known_section)
      throw SceneError(fmt::format("{}: unknown section '{}' (see docs/scenes.md)",
                                   where(file, sec_node.source()), sec));
    auto* table = sec_node.as_table();
    if (!table)
      throw SceneError(fmt::format("{}: key '{}': expected a table [{}]", where(file, sec_node.source()), sec, sec));
    for (auto&& [k, node] : *table) {
      const std::string key{k.str()};
      auto it = std::find_if(specs.begin(), specs.end(),
                             [&](const KeySpec& s) { return s.section == sec && s.key == key; });
      if (it == specs.end())
        throw SceneError(fmt::format("{}: unknown key '{}.{}' (see docs/scenes.md)",
                                     where(file, node.source()), sec, key));
      const auto o = origin.find(it->path());
      const std::string at = o != origin.end() ? o->second : where(file, node.source());
      it->set(def, convert(*it, node, it->get(defaults), at));
    }
  }
  validate(def, file);
  return def;
}

}  // namespace

SceneDef parse_scene(const std::string& text, const std::string& name,
                     const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, std::string_view{name});
  } catch (const toml::parse_error& e) {
    throw SceneError(fmt::format("{}:{}: syntax error: {}", name, e.source().begin.line, e.description()));
  }
  return from_table(root, name, overrides);
}

SceneDef load_scene(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw SceneError(fmt::format("{}: is a folder; expected a scene file (TOML), e.g. scenes/demo.toml", file.string()));
  std::ifstream in(file, std::ios::binary);
  if (!in) throw SceneError(fmt::format("{}: cannot open scene file", file.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scene(ss.str(), file.string(), overrides);
}

std::string to_toml(const SceneDef& def) {
  std::string out = "# crackle resolved scene: every key, defaults filled in.\n";
  if (!def.source.empty()) out += "# from: " + def.source + "\n";
  std::string section;
  for (const auto& s : key_specs()) {
    if (s.section != section) {
      section = s.section;
      out += "\n[" + section + "]\n";
    }
    const Value v = s.get(def);
    std::string text;
    if (const auto* d = std::get_if<double>(&v)) {
      text = fmt::format("{}", *d);  // shortest round-trip form
      if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
    } else if (const auto* str = std::get_if<std::string>(&v)) {
      std::ostringstream o;
      o << toml::value<std::string>(*str);
      text = o.str();
    } else {
      text = value_text(v);
    }
    out += s.key + " = " + text + "\n";
  }
  return out;
}

std::string keys_markdown() {
  const SceneDef defaults;
  std::string out;
  std::string section;
  for (const auto& s : key_specs()) {
    if (s.section != section) {
      section = s.section;
      out += fmt::format("\n### [{}]\n\n| key | default | unit | allowed | meaning |\n|---|---|---|---|---|\n", section);
    }
    const Value v = s.get(defaults);
    out += fmt::format("| `{}` | `{}` | {} | {} | {} |\n", s.key, value_text(v), s.unit,
                       range_text(s, v), s.doc);
  }
  return out;
}

}  // namespace crackle::scene
