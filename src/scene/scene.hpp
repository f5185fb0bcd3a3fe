// Scene definition: every input of a run, with defaults and units. Only scene.cpp reads
// TOML; everything else receives a SceneDef. Units are the dimensionless set of
// docs/model.md: l_p = a = 1, ρ = 1, E_b = 1, t = 1, time unit τ = l_p sqrt(ρ/E_b).
// Each key is registered once in scene.cpp (key_specs()), which drives parsing, range
// checks, writing the resolved scene and the reference table in docs/scenes.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace crackle::scene {

struct RunDef {
  std::string name = "run";          ///< label written to summary.json
  double t_max = 0.0;                ///< stop time [τ]; 0 = no limit
  std::int64_t max_steps = 100000000;///< hard step limit
  bool stop_when_broken = true;      ///< stop when every weak-line beam is broken
  std::int64_t threads = 0;          ///< worker threads; 0 = hardware concurrency
  bool simd = true;                  ///< AVX kernels where the processor has them (docs/performance.md)
  std::string simd_isa = "avx512";   ///< widest ISA of the contact kernel: "avx512" | "avx2"
  std::int64_t progress_every = 0;   ///< steps between progress lines; 0 = auto (≈ 1 s)
};

struct SpecimenDef {
  double length = 200.0;             ///< L [l_p]
  double height = 93.0;              ///< L_c [l_p]
  double cell_size = 1.0;            ///< a, the lattice spacing; l_p := a [l_p]
  std::string lattice = "vectorizable";  ///< "vectorizable" | "poisson"
  double disorder = 1.0;             ///< seed range as a fraction of the a×a cell (0..1]
  double edge_margin = 0.3;          ///< seeds kept this far (× a) from the bar outline
  double min_edge = 1e-6;            ///< shared edges shorter than this [l_p] get no beam
  std::int64_t seed = 1;             ///< tessellation seed
  double weak_line_offset = 0.0;     ///< weak line at x = L/2 + offset [l_p]
  double thickness = 1.0;            ///< out-of-plane thickness t
  double density = 1.0;              ///< ρ
};

struct MaterialDef {
  double beam_modulus = 1.0;         ///< E_b
  double particle_modulus = 1.0;     ///< E_p (overlap stiffness)
  double plate_modulus = 20.0;       ///< E_plate (overlap stiffness against the plates)
  double min_contact_length = 0.1;   ///< floor of l_c in F = E t A / l_c [l_p]
};

struct BreakingDef {
  double lambda_eps = 0.05;          ///< Weibull scale of ε_th
  double lambda_theta = 100.0;       ///< Weibull scale of Θ_th, in breaking.theta_unit
  double m = 2.0;                    ///< Weibull exponent for both thresholds
  std::int64_t seed = 1;             ///< threshold seed (separate from the tessellation)
  std::string theta_unit = "degree"; ///< "degree" | "radian"
  bool tension_only = true;          ///< use max(ε, 0) in the rule (compression never breaks)
  std::string disorder = "weibull";  ///< "weibull" | "none" (every threshold at the Weibull mean: a control)
};

struct PlatesDef {
  double side = 5.0;                 ///< S [l_p]
  double max_step_move = 0.01;       ///< the loading plate's largest move per integrated step [l_p]
  double support_inset = 2.5;        ///< support centres at x = inset and L - inset [l_p]
  double load_offset = 0.0;          ///< top plate centre at x = L/2 + offset [l_p]
  double speed = 3e-4;               ///< v0 of the top plate [l_p/τ]
  double ramp_time = 0.0;            ///< the top plate's speed rises as v0 (1 − cos(π t/T_r))/2 over T_r [τ]; 0 = at once
  double friction = 0.3;             ///< μ between plates and grains
  /// "speed": the top plate moves at v0 and every step is integrated; "quasi_static": the
  /// v0 → 0 limit, equilibrium between avalanches and the plate advanced straight to the next
  /// break (docs/model.md #24).
  std::string driving = "speed";
  /// Dynamic driving only. "rest": start from the unloaded bar; "first_break": start from the
  /// equilibrium at start_fraction × the displacement of the first break, with the grains moving
  /// at the quasi-static velocity v0 dq/dδ (the quiet loading before it is not integrated).
  std::string start = "rest";
  double start_fraction = 0.9;       ///< of the first break's displacement, when start = "first_break"
};

/// The quasi-static driver and its equilibrium solver (docs/model.md #24–#28).
struct QuasiStaticDef {
  double force_tol = 1e-9;           ///< equilibrium: max |F|, |M|/l_p per grain ≤ this × E_b t l_p
  double stall_tol = 1e-7;           ///< a Newton solve that stalls (no descent) is accepted below this residual [E_b t l_p]
  std::int64_t relax_rounds = 6;     ///< damped-dynamics rounds (each twice as long as the last) a stalled solve may take before it stops with an error
  std::int64_t relax_steps = 2000;   ///< steps of one damped-dynamics round
  double relax_drag = 0.1;           ///< drag rate of the damped-dynamics rounds [1/τ]
  std::int64_t max_newton = 60;      ///< Newton iterations per solve before it stops with an error
  double break_tol = 1e-4;           ///< the next break is loaded to a failure index in [1, 1 + break_tol]
  std::int64_t max_bracket = 1000;    ///< equilibrium solves per load advance before it stops with an error
  std::int64_t max_failed_solves = 100;  ///< failed solves in one load advance before the avalanche starts from its last equilibrium
  std::int64_t relax_resumes = 4;    ///< failed relaxations after one avalanche that resume its dynamics before the run stops with an error
  double quiet_time = 20.0;          ///< an avalanche has died out after this long without a break [τ] ...
  double kinetic_tol = 1e-3;         ///< ... and with kinetic energy ≤ this × the beams' elastic energy
  double max_tail = 200.0;           ///< ... or, whatever the kinetic energy, after this long without a break [τ]
  double max_step = 0.05;            ///< largest move of a grain in one Newton iteration [l_p]
  double max_increment = 0.1;        ///< largest plate advance between two equilibrium solves [l_p]
  std::int64_t end_intact = 1;       ///< the bar has failed when no equilibrium can be found with at most this many weak-line beams intact
  double failed_force = 0.02;        ///< the bar has failed when an avalanche ends with the mean plate force below this × the peak
  double end_deflection = 4.0;       ///< the run ends when the plate would pass this × the deflection at the force peak (#33 rules), once the peak is past; 0 = never
  bool end_past_peak = true;         ///< a solver failure past the force peak (#32, #33 rules) ends the run as failed, not as an error (#35)
  std::string linear_solver = "gmres";  ///< Newton's linear solves: "lu" (factorize the tangent every iteration) or "gmres" (Jacobian-free, the last LU as preconditioner)
  double krylov_tol = 1e-6;          ///< gmres: relative residual of one linear solve
  std::int64_t krylov_max = 40;      ///< gmres: iterations before the tangent is re-factorized at the current state
  std::int64_t krylov_refresh = 10;  ///< gmres: a solve that took more iterations than this re-factorizes before the next solve
};

struct ContactDef {
  double damping = 0.1;              ///< γ_n: F_d = -γ_n sqrt(m_eff E t) v_n
  double friction = 0.3;             ///< μ between grains (Coulomb cap)
  double tangential_damping = 0.5;   ///< γ_t: F_t = -sgn(v_t) min(γ_t sqrt(m_eff E t)|v_t|, μ F_n)
  double skin = 0.3;                 ///< neighbour-list skin [l_p]
  std::string bonded_overlap = "exact";  ///< overlap of bonded neighbours: "exact" (clipping) | "shared_edge" (closed form, docs/model.md #36)
};

struct DampingDef {
  double beam_eta = 0.1;             ///< Kelvin–Voigt time η of the beams [τ]
  double global = 0.0;               ///< drag rate γ_g of -γ_g m v, -γ_g I ω [1/τ]
};

struct IntegratorDef {
  std::string scheme = "gear5";      ///< "gear5" (6-value predictor–corrector) | "verlet"
  double dt = 0.0;                   ///< time step [τ]; 0 = dt_fraction × stability limit
  double dt_fraction = 0.1;          ///< Δt / Δt_crit when dt = 0
  bool allow_unstable = false;       ///< accept dt above the estimated limit
  double gear_c0 = 0.15;             ///< Gear corrector c0 (3/20 for velocity-dependent forces)
};

/// Which effects the world assembles. An effect left out costs nothing.
struct EffectsDef {
  bool beams = true;
  bool breaking = true;
  bool contacts = true;              ///< overlap force between unbonded grains
  bool bonded_contacts = true;       ///< overlap force also between bonded neighbours
  bool plates = true;
  bool friction = true;
  bool contact_damping = true;
  bool beam_damping = true;
  bool global_damping = false;
};

struct OutputDef {
  std::int64_t force_every = 20;     ///< steps between force.csv rows
  std::int64_t energy_every = 1000;  ///< steps between energy.csv rows
  std::int64_t vtu_frames = 0;       ///< VTU snapshots spread over the run (0 = none)
  std::int64_t vtu_every = 0;        ///< or: one VTU snapshot every K steps (0 = off)
  std::string vtu_layout = "inline";  ///< "inline" binary (every reader) | "appended" raw
  std::string vtu_compression = "lz4";  ///< "lz4" | "zlib" | "none"
  double checkpoint_wall = 300.0;    ///< a checkpoint every this many seconds of wall time (0 = off)
  double checkpoint_every = 0.0;     ///< and/or every this much simulated time [τ] (0 = off)
};

struct RenderDef {
  bool enabled = false;              ///< render frames while simulating
  std::int64_t frames = 100;         ///< frames spread over the run (ignored if every > 0)
  std::int64_t every = 0;            ///< one frame every K steps (0 = use frames)
  bool on_breaks = true;             ///< also render right after steps with breaks
  std::int64_t width = 1280;         ///< frame width [px] (even)
  std::int64_t height = 720;         ///< frame height [px] (even)
  std::string view = "both";         ///< "bar" | "tip" | "both"
  double strain_range = 0.0;         ///< colour range ±ε for beams; 0 = auto
  double tip_window = 20.0;          ///< side of the close-up view [l_p]
  bool png = true;                   ///< keep PNG frames
  bool movie = true;                 ///< encode movie.mp4 with ffmpeg (libx264)
  std::int64_t fps = 25;
  std::int64_t crf = 20;
  bool draw_cracks = true;           ///< draw crack segments along broken beams' shared edges
};

struct AnalysisDef {
  double t_corr_steps = 10.0;        ///< burst correlation time in units of Δt
  double t_corr = 0.0;               ///< burst correlation time [τ]; > 0 replaces t_corr_steps Δt
  double coherence = 2.0;            ///< drop bursts with h/Δ above this [l_p]
  double nucl_window_lo = 0.4;       ///< l_nucl sampled at crack length in [lo, hi] × L_c
  double nucl_window_hi = 0.6;
  std::int64_t smooth_window = 0;    ///< force samples in the peak-smoothing window; 0 = auto
  double peak_drop = 0.5;            ///< the force peak is the largest force before the force first falls below (1 - this) × its maximum so far
  double peak_avalanche = 0.2;       ///< ... and before the first avalanche that breaks at least this fraction of the weak line (quasi-static; 0 = no such end)
};

struct SceneDef {
  RunDef run;
  SpecimenDef specimen;
  MaterialDef material;
  BreakingDef breaking;
  PlatesDef plates;
  ContactDef contact;
  DampingDef damping;
  IntegratorDef integrator;
  EffectsDef effects;
  OutputDef output;
  RenderDef render;
  AnalysisDef analysis;
  QuasiStaticDef quasi_static;
  std::string source;                ///< the file this came from (for messages)
};

/// Bad input: message names the file, the line where known, the key and what was expected.
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Read a scene file and apply `key=value` overrides (values in TOML syntax; bare words are
/// taken as strings). Throws SceneError.
SceneDef load_scene(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});

/// Parse from a string (tests); `name` stands for the file in messages.
SceneDef parse_scene(const std::string& text, const std::string& name,
                     const std::vector<std::string>& overrides = {});

/// The fully resolved scene as TOML (every key, defaults filled in).
std::string to_toml(const SceneDef& def);

/// Markdown reference of every key: meaning, unit, default, range (docs/scenes.md).
std::string keys_markdown();

}  // namespace crackle::scene

