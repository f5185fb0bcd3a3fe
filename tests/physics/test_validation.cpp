// The World against theory and against itself (issue 3, "Tests"): the bending modes of one
// beam between two polygons against the eigenfrequencies of the beam stiffness matrix, a
// cantilever row of polygons against Euler–Bernoulli, geometric similarity of the elastic
// slope, a determinism hash with 1 and 2 threads (with the vector kernels on and off), and a complete small fracture run.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "model/build.hpp"
#include "physics/test_support.hpp"
#include "physics/beam_batch.hpp"
#include "physics/world.hpp"
#include "scene/scene.hpp"
#ifdef _OPENMP
#include <omp.h>
#endif

using namespace crackle;
using geometry::Vec2;
using testing_support::Fnv;
using testing_support::square_row;

namespace {

/// Beams only, no contacts, plates, breaking or damping.
scene::SceneDef beams_only(const std::string& scheme, std::vector<std::string> extra = {}) {
  std::vector<std::string> ov = {"integrator.scheme=" + scheme, "effects.contacts=false",
                                 "effects.bonded_contacts=false", "effects.plates=false",
                                 "effects.breaking=false", "effects.beam_damping=false",
                                 "effects.friction=false", "effects.contact_damping=false",
                                 "run.stop_when_broken=false"};
  ov.insert(ov.end(), extra.begin(), extra.end());
  return scene::parse_scene("", "test", ov);
}

/// The small bar of the world tests: 16 × 6 l_p, plates of side 2.
std::vector<std::string> small_bar_keys() {
  return {"specimen.length=16", "specimen.height=6", "plates.side=2", "plates.support_inset=1",
          "plates.speed=0.02", "specimen.seed=5"};
}

}  // namespace

TEST(Validation, BendingModesOfOneBeamMatchTheStiffnessMatrix) {
  // Two unit squares (m = 1, I = 1/6) joined by one beam along x with l = 1, EA = 1,
  // EI = 1/12. Linearised at rest, the standard 2D frame element has, in the dofs
  // q = (x_i, y_i, φ_i, x_j, y_j, φ_j), the stiffness
  //   axial   EA/l [[1, -1], [-1, 1]] on (x_i, x_j),
  //   bending EI/l³ [[12, 6l, -12, 6l], [6l, 4l², -6l, 2l²], [-12, -6l, 12, -6l], [6l, 2l², -6l, 4l²]]
  //           on (y_i, φ_i, y_j, φ_j),
  // and M = diag(m, m, I, m, m, I). The solutions of K v = ω² M v with ω > 0 are the axial mode
  // and two bending modes. Each bending mode is started alone with a small amplitude; the
  // period of its modal coordinate vᵀM(q - q0) must be 2π/ω. Timing: the zero crossings are
  // interpolated linearly, and at ωΔt ≤ 0.05 the integrators' own phase errors are below
  // 1e-4 (Verlet: (ωΔt)²/24), so 1e-3 of the period is a safe bound.
  const double l = 1.0, EA = 1.0, EI = 1.0 / 12.0, m = 1.0, I = 1.0 / 6.0;
  Eigen::Matrix<double, 6, 6> K = Eigen::Matrix<double, 6, 6>::Zero();
  const int x[2] = {0, 3};
  const int b4[4] = {1, 2, 4, 5};
  const double kb[4][4] = {{12, 6 * l, -12, 6 * l}, {6 * l, 4 * l * l, -6 * l, 2 * l * l},
                           {-12, -6 * l, 12, -6 * l}, {6 * l, 2 * l * l, -6 * l, 4 * l * l}};
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) K(x[r], x[c]) = EA / l * (r == c ? 1.0 : -1.0);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) K(b4[r], b4[c]) = EI / (l * l * l) * kb[r][c];
  Eigen::Matrix<double, 6, 6> M = Eigen::Matrix<double, 6, 6>::Zero();
  M.diagonal() << m, m, I, m, m, I;
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(K, M);
  int bending = 0;
  for (int mode = 0; mode < 6; ++mode) {
    const double w2 = es.eigenvalues()(mode);
    const Eigen::Matrix<double, 6, 1> v = es.eigenvectors().col(mode);
    if (w2 < 1e-9 || std::abs(v(0)) + std::abs(v(3)) > 1e-9) continue;  // rigid or axial
    ++bending;
    const double omega = std::sqrt(w2);
    for (const char* scheme : {"gear5", "verlet"}) {
      const auto sp = square_row(2);
      auto def = beams_only(scheme);
      physics::World w(sp, def);
      const double dt_wanted = 0.05 / omega;
      def.integrator.dt = std::min(dt_wanted, 0.05 * w.time_step_info().dt_crit);
      physics::World world(sp, def);
      const double a = 1e-4 / v.norm();
      const Eigen::Matrix<double, 6, 1> q0 = (Eigen::Matrix<double, 6, 1>() << 0.5, 0.5, 0, 1.5, 0.5, 0).finished();
      const Eigen::Matrix<double, 6, 1> q = q0 + a * v;
      world.set_grain_state(0, {q(0), q(1)}, q(2), {0, 0}, 0);
      world.set_grain_state(1, {q(3), q(4)}, q(5), {0, 0}, 0);
      const Eigen::Matrix<double, 6, 1> wv = M * v;
      auto modal = [&]() {
        Eigen::Matrix<double, 6, 1> d;
        for (int k = 0; k < 6; ++k) d(k) = world.positions()[static_cast<std::size_t>(k)] - q0(k);
        return wv.dot(d);
      };
      double prev = modal(), t_prev = 0.0, first = -1.0, last = -1.0;
      int crossings = 0;
      const int periods = 20;
      while (crossings <= periods && world.time() < 100.0 * periods * 2.0 * std::numbers::pi / omega) {
        world.step();
        const double c = modal();
        if (prev > 0.0 && c <= 0.0) {
          const double tc = t_prev + (world.time() - t_prev) * prev / (prev - c);
          if (first < 0) first = tc;
          last = tc;
          ++crossings;
        }
        prev = c;
        t_prev = world.time();
      }
      ASSERT_GT(crossings, periods) << scheme;
      const double period = (last - first) / periods;
      EXPECT_NEAR(period, 2.0 * std::numbers::pi / omega, 1e-3 * period) << scheme << " ω = " << omega;
      // The axial coordinate stays at rest (the modes do not couple at this amplitude).
      EXPECT_NEAR(world.positions()[3] - world.positions()[0], 1.0, 1e-7) << scheme;
    }
  }
  EXPECT_EQ(bending, 2);
}

TEST(Validation, CantileverRowDeflectsAsEulerBernoulli) {
  // n unit squares in a row, the first one clamped (World::fix_grain), a transverse load P at
  // the centroid of the last one. Polygons are rigid and the beams join centroids, so the row
  // is exactly a chain of n - 1 Euler–Bernoulli elements of length l0 = 1 between rigid
  // nodes, of section I_eff = I_b = t w³/12 with w = 1 (the row is one polygon high, so I_b is
  // also the second moment of the bar's section). For a point load at a node, cubic elements
  // reproduce the continuum solution exactly: tip deflection P L³/(3 E I), tip rotation
  // P L²/(2 E I), with L = (n - 1) l0 the distance from the clamp to the load. What is left is
  // (i) the co-rotational nonlinearity, of relative order (δ/L)² ≈ 1e-5 at δ/L ≈ 3e-3, and
  // (ii) the residual of the damped approach to equilibrium, driven below 1e-6 here; so
  // 1e-4 is a bound with margin. Overlap contacts are off: between neighbours they add a
  // rotational stiffness of their own (the cells' corners overlap on the compressed side).
  const int n = 8;
  const double L = n - 1.0, E = 1.0, Ib = 1.0 / 12.0, P = 2e-6;
  const auto sp = square_row(n);
  // Critical damping of the lowest mode, ω1 = 1.875² sqrt(EI/(ρ A L⁴)), by global drag; the
  // Kelvin–Voigt beams damp the fast modes. The static state does not depend on the
  // integrator, so the cheap one is used.
  const double w1 = 1.875 * 1.875 * std::sqrt(E * Ib / (L * L * L * L));
  auto def = beams_only("verlet", {"integrator.dt_fraction=0.5", "effects.global_damping=true", "effects.beam_damping=true",
                                  "damping.global=" + std::to_string(2.0 * w1), "damping.beam_eta=0.3"});
  physics::World w(sp, def);
  w.fix_grain(0);
  w.add_external_load(n - 1, {0.0, -P}, 0.0);
  const double y0 = sp.grains[n - 1].centroid.y();
  const double t_settle = 40.0 / w1;
  double last = 0.0;
  while (w.time() < t_settle) {
    w.step();
    if (w.time() > 0.9 * t_settle && last == 0.0) last = w.positions()[3 * (n - 1) + 1] - y0;
  }
  const double delta = -(w.positions()[3 * (n - 1) + 1] - y0);
  const double rot = -w.positions()[3 * (n - 1) + 2];
  const double delta_eb = P * L * L * L / (3.0 * E * Ib), rot_eb = P * L * L / (2.0 * E * Ib);
  EXPECT_NEAR(delta / delta_eb, 1.0, 1e-4) << "δ " << delta << " EB " << delta_eb;
  EXPECT_NEAR(rot / rot_eb, 1.0, 1e-4) << "φ " << rot << " EB " << rot_eb;
  EXPECT_LT(std::abs(-last - delta), 1e-6 * delta) << "not settled";
  EXPECT_EQ(w.positions()[0], sp.grains[0].centroid.x());  // the clamp holds exactly
  EXPECT_EQ(w.positions()[2], 0.0);
  // Energy: the load's work is stored in the beams, dissipated, or still kinetic.
  const auto e = w.energy();
  EXPECT_NEAR(e.beam_elastic, 0.5 * P * delta, 1e-3 * 0.5 * P * delta);
  EXPECT_LT(std::abs(e.residual()), 1e-3 * e.external_work);
}

namespace {

/// Elastic slope F/δ of the small bar (breaking off) fitted by least squares over δ in
/// [0.3, 1] × δ_end, at length scale `s` (every length ×s: cell, bar, plates, l_c floor,
/// min_edge, skin) and Kelvin–Voigt time η ×s, so that the damping ratios are unchanged.
double elastic_slope(double s, bool scale_dt, double dt1 = 0.0) {
  auto keys = small_bar_keys();
  auto num = [](double v) { return std::to_string(v); };
  std::vector<std::string> ov = {"specimen.length=" + num(16 * s), "specimen.height=" + num(6 * s),
                                 "specimen.cell_size=" + num(s), "plates.side=" + num(2 * s),
                                 "plates.support_inset=" + num(1 * s), "plates.speed=0.002",
                                 "specimen.seed=5", "material.min_contact_length=" + num(0.1 * s),
                                 "specimen.min_edge=" + num(1e-6 * s), "contact.skin=" + num(0.3 * s),
                                 "damping.beam_eta=" + num(0.1 * s), "effects.breaking=false",
                                 "run.stop_when_broken=false", "integrator.scheme=verlet",
                                 "integrator.dt_fraction=0.5"};
  auto def = scene::parse_scene("", "test", ov);
  if (scale_dt) def.integrator.dt = dt1 * s;
  const auto sp = model::build_specimen(def);
  physics::World w(sp, def);
  const double t_end = 60.0 * s;  // δ_end = v0 t_end = 0.12 s: the same strain at both scales
  std::vector<double> d, f;
  while (w.time() < t_end) {
    w.step();
    if (w.step_count() % 10 == 0) {
      const auto fs = w.force_sample();
      d.push_back(fs.deflection);
      f.push_back(fs.f_elastic + fs.f_damping);
    }
  }
  const double dmax = d.back();
  double sx = 0, sy = 0, sxx = 0, sxy = 0, n = 0;
  for (std::size_t k = 0; k < d.size(); ++k) {
    if (d[k] < 0.3 * dmax) continue;
    sx += d[k];
    sy += f[k];
    sxx += d[k] * d[k];
    sxy += d[k] * f[k];
    n += 1;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace

TEST(Validation, GeometricSimilarityKeepsTheElasticSlope) {
  // In 2D with unit thickness F/δ has the units of E t and no length: with every length ×2,
  // beams keep EA/l0 and EI/l0³ (w, l0 ×2), overlap contacts keep E t A/(l_c δ) (A ×4, l_c ×2,
  // δ ×2), masses grow ×4 and all times ×2. With Δt ×2 as well, the scaled run is the same
  // computation with every length, time and mass multiplied by powers of two, which floating
  // point represents exactly, so the slopes agree bit for bit (measured: exactly; 1e-12
  // allowed). (This test found that the "no contact" area 1e-10 l_p² was not scaled with l_p.) With each run's own Δt estimate (the
  // Gershgorin bound is not scale invariant: it adds stiffnesses of different dimensions),
  // the difference is the integration error of the dynamic response at the two Δt (velocity
  // Verlet at half its limit here, as in the demo; measured 2.0e-3, 1.2e-4 with Gear at 0.1):
  // 5e-3 allowed.
  auto keys = small_bar_keys();
  keys.insert(keys.end(), {"integrator.scheme=verlet", "integrator.dt_fraction=0.5"});
  auto def = scene::parse_scene("", "test", keys);
  const double dt1 = physics::estimate_time_step(model::build_specimen(def), def).dt;
  const double k1 = elastic_slope(1.0, true, dt1), k2 = elastic_slope(2.0, true, dt1);
  ASSERT_GT(k1, 0.0);
  EXPECT_NEAR(k2 / k1, 1.0, 1e-12) << "k1 " << k1 << " k2 " << k2;
  const double a1 = elastic_slope(1.0, false), a2 = elastic_slope(2.0, false);
  EXPECT_NEAR(a2 / a1, 1.0, 5e-3) << "own Δt: k1 " << a1 << " k2 " << a2;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3e", k2 / k1 - 1.0);
  RecordProperty("slope_ratio_same_dt_minus_1", buf);
  std::snprintf(buf, sizeof buf, "%.3e", a2 / a1 - 1.0);
  RecordProperty("slope_ratio_own_dt_minus_1", buf);
}

TEST(Validation, EventLogAndFinalStateHashIsTheSameOnOneAndTwoThreads) {
  // A bar of 100 × 45 polygons (4500 grains, ~13000 beams, ~23000 candidate pairs): every
  // parallel loop of the step splits (they run serially below 512 items). Weak thresholds
  // and a fast plate make beams break within the run. The hash covers every break record
  // and the final positions and velocities, bit for bit. It is printed, not stored: a stored
  // value would pin the libm of one platform (the large-angle fallbacks of fast_math.hpp).
  // simd: "avx512" (the default: AVX-512 where the processor has it, else AVX2), "avx2", "off".
  // bonded: contact.bonded_overlap (docs/model.md #36).
  auto run = [](int threads, bool nested = false, const std::string& simd = "avx512", const std::string& bonded = "exact") {
    auto def = scene::parse_scene(
        "", "test",
        {"specimen.length=100", "specimen.height=45", "specimen.seed=11", "breaking.seed=3", "plates.side=4",
         "plates.support_inset=2", "plates.speed=0.5", "breaking.lambda_eps=100", "breaking.lambda_theta=0.02",
         "breaking.m=2", "run.max_steps=300", "run.threads=" + std::to_string(threads),
         std::string("run.simd=") + (simd == "off" ? "false" : "true"),
         "run.simd_isa=" + (simd == "off" ? std::string("avx2") : simd), "contact.bonded_overlap=" + bonded});
    const auto sp = model::build_specimen(def);
    std::uint64_t hash = 0;
    std::size_t events = 0;
    auto body = [&] {
      physics::World w(sp, def);
      // Small seeded velocities (rotations beyond the 0.02° thresholds within a few steps).
      for (std::size_t g = 0; g < sp.grains.size(); ++g) {
        const double u = std::sin(12.9898 * static_cast<double>(g)) * 43758.5453;
        const double r = u - std::floor(u) - 0.5;
        w.set_grain_state(g, sp.grains[g].centroid, 0.0, {3e-3 * r, -3e-3 * r}, 6e-3 * r);
      }
      while (!w.finished()) w.step();
      Fnv h;
      for (const auto& e : w.events()) {
        h.add(e.step);
        h.add(e.beam);
        h.add(e.eps);
        h.add(e.theta1);
        h.add(e.theta2);
        h.add(e.energy);
      }
      for (double q : w.positions()) h.add(q);
      for (double q : w.velocities()) h.add(q);
      const auto e = w.energy();
      h.add(e.plate_work);
      h.add(e.dissipated);
      hash = h.h;
      events = w.events().size();
    };
    if (nested) {
#ifdef _OPENMP
      // Inside a parallel region with nesting off the runtime gives every region of the World
      // one thread although two are asked for: the contacts phase must still do all its work.
      const int levels = omp_get_max_active_levels();
      omp_set_max_active_levels(1);
#pragma omp parallel num_threads(2)
#pragma omp single
      body();
      omp_set_max_active_levels(levels);
#else
      body();
#endif
    } else {
      body();
    }
    return std::make_tuple(hash, events, sp.grains.size());
  };
  const auto [h1, n1, g1] = run(1);
  const auto [h2, n2, g2] = run(2);
  const auto [h3, n3, g3] = run(2, true);
  const auto [h4, n4, g4] = run(1, false, "off");
  const auto [h5, n5, g5] = run(2, false, "off");
  const auto [h6, n6, g6] = run(1, false, "avx2");
  const auto [h7, n7, g7] = run(2, false, "avx2");
  EXPECT_GT(g1, 4096u);
  EXPECT_GT(n1, 0u) << "the run must break beams for the event log to be tested";
  EXPECT_EQ(n1, n2);
  EXPECT_EQ(h1, h2);
  EXPECT_EQ(n1, n3) << "fewer threads than asked for (nested region)";
  EXPECT_EQ(h1, h3) << "fewer threads than asked for (nested region)";
  // The scalar kernels (run.simd = false) are deterministic too. (The AVX2 contact kernel sums
  // the overlap over its contour, the clipper over its polygon: the same to round-off, not bit
  // for bit, so the two hashes differ; the event count is the same.)
  EXPECT_EQ(n4, n5) << "run.simd = false";
  EXPECT_EQ(h4, h5) << "run.simd = false";
  EXPECT_EQ(n1, n4) << "run.simd = false against true";
  // The four-lane contact kernel gives the eight-lane kernel's bits.
  EXPECT_EQ(h1, h6) << "run.simd_isa = avx2 against avx512";
  EXPECT_EQ(h1, h7) << "run.simd_isa = avx2 against avx512, two threads";
  // The shared-edge model of the bonded overlaps: the same bits on 1 and 2 threads, and with four
  // and eight lanes (the batch's forms perform the same operations).
  const auto [s1, m1, q1] = run(1, false, "avx512", "shared_edge");
  const auto [s2, m2, q2] = run(2, false, "avx512", "shared_edge");
  const auto [s3, m3, q3] = run(2, false, "avx2", "shared_edge");
  const auto [s4, m4, q4] = run(1, false, "off", "shared_edge");
  const auto [s5, m5, q5] = run(2, false, "off", "shared_edge");
  EXPECT_GT(m1, 0u);
  EXPECT_EQ(m1, m2);
  EXPECT_EQ(s1, s2) << "shared_edge, 1 against 2 threads";
  EXPECT_EQ(s1, s3) << "shared_edge, avx2 against avx512";
  EXPECT_EQ(s4, s5) << "shared_edge, run.simd = false, 1 against 2 threads";
  EXPECT_NE(s1, h1) << "the model must change the run (else it was not used)";
  RecordProperty("avx512", physics::have_avx512() ? "yes" : "not on this processor");
  RecordProperty("hash", std::to_string(h1));
  RecordProperty("events", std::to_string(n1));
}

TEST(Validation, SmallBarBreaksThroughWithPeakAndSoftening) {
  // A demo-like run of a small bar to complete failure (the demo's integrator settings):
  // every weak-line beam breaks, and the load F(t) on the top plate rises to a peak and then
  // falls along a softening branch.
  auto keys = small_bar_keys();
  keys.insert(keys.end(), {"integrator.scheme=verlet", "integrator.dt_fraction=0.5"});
  auto def = scene::parse_scene("", "test", keys);
  const auto sp = model::build_specimen(def);
  physics::World w(sp, def);
  std::vector<double> t, f;
  while (!w.finished()) {
    w.step();
    if (w.step_count() % 20 == 0) {
      const auto s = w.force_sample();
      t.push_back(s.t);
      f.push_back(s.f_elastic);
    }
  }
  EXPECT_EQ(w.reason(), "all weak-line beams broken");
  EXPECT_FALSE(w.unstable());
  EXPECT_EQ(w.broken_count(), w.breakable_count());
  EXPECT_GT(w.breakable_count(), 5u);
  // Smooth over ~2 % of the samples (start-up waves), then find the peak.
  const std::size_t half = std::max<std::size_t>(1, f.size() / 100);
  std::vector<double> fs(f.size(), 0.0);
  for (std::size_t k = 0; k < f.size(); ++k) {
    const std::size_t a = k > half ? k - half : 0, b = std::min(f.size() - 1, k + half);
    double s = 0;
    for (std::size_t q = a; q <= b; ++q) s += f[q];
    fs[k] = s / static_cast<double>(b - a + 1);
  }
  const auto peak = static_cast<std::size_t>(std::max_element(fs.begin(), fs.end()) - fs.begin());
  const double fmax = fs[peak];
  ASSERT_GT(fmax, 0.0);
  // The peak is inside the run, preceded by a rising branch…
  EXPECT_GT(peak, fs.size() / 10);
  EXPECT_LT(peak, fs.size() - fs.size() / 20);
  EXPECT_LT(fs[peak / 4], 0.6 * fmax);
  // …and followed by softening: the load at the end is well below the peak, and the branch
  // after the peak does not climb back to it.
  EXPECT_LT(fs.back(), 0.5 * fmax);
  for (std::size_t k = peak + fs.size() / 20; k < fs.size(); ++k) ASSERT_LT(fs[k], fmax) << k;
  // The first break happens before the peak (damage accumulates on the rising branch or at
  // the peak), the last one after it.
  const double t_peak = t[peak];
  EXPECT_LE(w.events().front().t, t_peak + 1e-9);
  EXPECT_GT(w.events().back().t, t_peak);
}

namespace {

/// RMS residual of the small bar's plate force F(δ) about its own least-squares line over
/// δ in [δ_end/2, δ_end], relative to the mean force there; loading at v0 with the ramp T_r.
/// An oscillation about the quasi-static response shows as residual; a straight F(δ) has none.
double transient_rms(double v0, double ramp, double d_end) {
  auto keys = small_bar_keys();
  keys.insert(keys.end(), {"plates.speed=" + std::to_string(v0), "plates.ramp_time=" + std::to_string(ramp),
                           "effects.breaking=false", "run.stop_when_broken=false", "integrator.scheme=verlet",
                           "integrator.dt_fraction=0.5"});
  auto def = scene::parse_scene("", "test", keys);
  const auto sp = model::build_specimen(def);
  physics::World w(sp, def);
  std::vector<double> d, f;
  while (w.deflection() < d_end) {
    w.step();
    const auto fs = w.force_sample();
    if (fs.deflection < 0.5 * d_end) continue;
    d.push_back(fs.deflection);
    f.push_back(fs.f_elastic + fs.f_damping);
  }
  const double n = static_cast<double>(d.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < d.size(); ++k) {
    sx += d[k];
    sy += f[k];
    sxx += d[k] * d[k];
    sxy += d[k] * f[k];
  }
  const double b = (n * sxy - sx * sy) / (n * sxx - sx * sx), a = (sy - b * sx) / n;
  double s2 = 0.0;
  for (std::size_t k = 0; k < d.size(); ++k) s2 += (f[k] - a - b * d[k]) * (f[k] - a - b * d[k]);
  return std::sqrt(s2 / n) / (sy / n);
}

}  // namespace

TEST(Validation, PlateSpeedRampIsSmoothAndItsDisplacementIsItsIntegral) {
  scene::PlatesDef p;
  p.speed = 0.003;
  p.ramp_time = 50.0;
  // Trapezoid rule on a fine grid: error ~ h² v'' T/12 ≈ 1e-10 l_p here.
  const int n = 100000;
  const double h = 80.0 / n;
  double x = 0.0, worst = 0.0;
  for (int k = 0; k < n; ++k) {
    const double t = k * h;
    x += 0.5 * h * (physics::plate_velocity(p, t) + physics::plate_velocity(p, t + h));
    worst = std::max(worst, std::abs(x - physics::plate_displacement(p, t + h)));
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_DOUBLE_EQ(physics::plate_velocity(p, 0.0), 0.0);
  EXPECT_NEAR(physics::plate_velocity(p, 25.0), 0.0015, 1e-15);
  EXPECT_DOUBLE_EQ(physics::plate_velocity(p, 50.0), 0.003);
  EXPECT_NEAR(physics::plate_displacement(p, 50.0), 0.003 * 25.0, 1e-15);
  p.ramp_time = 0.0;
  EXPECT_DOUBLE_EQ(physics::plate_velocity(p, 0.0), 0.003);
  EXPECT_DOUBLE_EQ(physics::plate_displacement(p, 10.0), 0.03);
}

TEST(Validation, SmoothPlateStartFollowsTheQuasiStaticSlope) {
  // Starting the plate at once at v0 rings the bar's slow bending modes: F(δ) oscillates about
  // the quasi-static line (the paper-size bar: ±25 % before any beam breaks, which a force-peak
  // detector can take for the peak). A (1 − cos) ramp over about two periods of the
  // fundamental mode (≈ 30 τ for this 16 × 6 bar) removes most of it. Measured: 3.1 % of the
  // mean force without the ramp, 0.21 % with it (×14); a factor 4 is required.
  const double v0 = 0.002, d_end = 0.3;
  const double abrupt = transient_rms(v0, 0.0, d_end);
  const double ramped = transient_rms(v0, 60.0, d_end);
  RecordProperty("rms_abrupt", std::to_string(abrupt));
  RecordProperty("rms_ramped", std::to_string(ramped));
  std::printf("relative RMS of F about its line: abrupt %.5f, ramped %.5f\n", abrupt, ramped);
  EXPECT_GT(abrupt, 0.0);
  EXPECT_LT(ramped, 0.25 * abrupt);
}
