// The stability suite (issue 6): each scene of scenes/hard/ runs to its end through the World
// API, and the run must stay physical — or stop itself with a clear diagnostic:
//  - no NaN or Inf in any position or velocity (checked every 64 steps and at the end);
//  - kinetic energy never above the work put in (plates, plus the initial energy), with
//    2 % for the integration error of the energy bookkeeping itself;
//  - the largest plate–polygon overlap below 20 % of the mean polygon area (model-brief §4.6);
//  - the largest polygon–polygon overlap below 25 % of the mean polygon area. The contact
//    geometry is meant for shallow overlaps (model-brief §4.1 item 5; convex_test shows the
//    normal rule can invert in deep ones), and a numerical blow-up shows as overlaps of order
//    one. The cases reach 4–12 % under ordinary loading and 21 % in fast_v0 (v0 = 0.1 l_p/τ,
//    330× the paper scenes' speed), where crack faces and the crushed column under the
//    loading plate meet at ~0.1 l_p/τ: an impact at speed v into a contact of frequency
//    ω ≈ 1/τ overlaps by ≈ v/ω ≈ 0.1 l_p over an edge of ≈ 1–2 l_p, which is the physics of the
//    overlap law at that speed, not a failure of the integration;
//  - the run ends for the reason its scene asks for (every weak-line beam broken, or t_max),
//    or — only where the case allows it — is refused or stopped with a message that names the
//    time step and its limit.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "model/build.hpp"
#include "physics/quasi_static.hpp"
#include "physics/world.hpp"
#include "scene/scene.hpp"

using namespace crackle;

namespace {

enum class Expect {
  broken,       ///< ends with every weak-line beam broken
  t_max,        ///< runs on to t_max (stop_when_broken = false)
  refused,      ///< the World refuses the scene's Δt (SceneError naming the limit)
  end_or_stop,  ///< either ends normally or stops itself as unstable with a diagnostic
  stopped,      ///< must stop itself as unstable with a diagnostic
  failed,       ///< quasi-static: ends as "the bar failed" (the load dropped to ~0 in an avalanche)
};

struct Case {
  const char* name;
  Expect expect;
  double dt_over_limit = 0.0;  ///< > 0: the test sets integrator.dt to this × the estimate
  std::size_t min_avalanches = 0;  ///< quasi-static: at least this many avalanches that broke beams and arrested
};

std::string scene_path(const char* name) {
  return std::string(CRACKLE_SOURCE_DIR) + "/scenes/hard/" + name + ".toml";
}

struct Report {
  std::string reason;
  bool unstable = false;
  double max_kinetic_over_work = 0.0;
  double plate_overlap = 0.0, pair_overlap = 0.0;  // / mean polygon area
  std::size_t steps = 0, broken = 0, breakable = 0;
};

// Each case with both overlap models of bonded neighbours (contact.bonded_overlap, docs/model.md #36).
class Hard : public ::testing::TestWithParam<std::tuple<Case, const char*>> {};

TEST_P(Hard, StaysPhysicalOrStopsWithADiagnostic) {
  const Case c = std::get<0>(GetParam());
  scene::SceneDef def = scene::load_scene(scene_path(c.name));
  def.contact.bonded_overlap = std::get<1>(GetParam());
  const model::Specimen sp = model::build_specimen(def);
  if (c.dt_over_limit > 0.0) def.integrator.dt = c.dt_over_limit * physics::estimate_time_step(sp, def).dt_crit;
  if (c.expect == Expect::refused) {
    try {
      physics::World w(sp, def);
      FAIL() << c.name << ": a time step above the limit was accepted";
    } catch (const scene::SceneError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("integrator.dt"), std::string::npos) << msg;
      EXPECT_NE(msg.find("stability limit"), std::string::npos) << msg;
      EXPECT_NE(msg.find("allow_unstable"), std::string::npos) << msg;
    }
    return;
  }
  physics::World w(sp, def);
  const double mean_area = sp.mean_grain_area();
  const auto e0 = w.energy();
  const double initial = e0.kinetic + e0.beam_elastic;
  Report r;
  auto finite_state = [&] {
    for (double q : w.positions())
      if (!std::isfinite(q)) return false;
    for (double q : w.velocities())
      if (!std::isfinite(q)) return false;
    return true;
  };
  bool finite = true;
  // Quasi-static scenes run through the driver: integrated avalanche steps and equilibria.
  std::unique_ptr<physics::QuasiStaticDriver> drv;
  if (def.plates.driving == "quasi_static") drv = std::make_unique<physics::QuasiStaticDriver>(w, def);
  std::size_t arrests = 0, broken_before = 0;
  while (!w.finished()) {
    const bool eq = drv && drv->advance() == physics::QuasiStaticDriver::Did::equilibrium;
    if (!drv) w.step();
    if (eq && !drv->in_avalanche() && !w.finished()) {  // an avalanche has arrested in an equilibrium
      arrests += w.broken_count() > broken_before;
      broken_before = w.broken_count();
    }
    if ((w.step_count() & 63) == 0 || w.finished() || eq) {
      finite = finite_state();
      if (!finite) break;
      const auto e = w.energy();
      const double work = e.plate_work + initial;
      if (work > 0.0) r.max_kinetic_over_work = std::max(r.max_kinetic_over_work, e.kinetic / work);
    }
  }
  r.reason = w.reason();
  r.unstable = w.unstable();
  r.steps = w.step_count();
  r.broken = w.broken_count();
  r.breakable = w.breakable_count();
  r.plate_overlap = w.contact_stats().max_plate_overlap / mean_area;
  r.pair_overlap = w.contact_stats().max_pair_overlap / mean_area;
  RecordProperty("reason", r.reason);
  if (def.contact.bonded_overlap == "shared_edge") {
    const auto& cs = w.contact_stats();
    RecordProperty("shared_edge_fallbacks", std::to_string(cs.shared_edge_fallbacks) + " of " + std::to_string(cs.shared_edge));
    if (def.effects.bonded_contacts) {
      EXPECT_GT(cs.shared_edge, 0u) << c.name << ": the model was not used";
    }
  }
  RecordProperty("steps", std::to_string(r.steps));
  RecordProperty("kinetic_over_work", std::to_string(r.max_kinetic_over_work));
  RecordProperty("plate_overlap_over_mean_area", std::to_string(r.plate_overlap));
  RecordProperty("pair_overlap_over_mean_area", std::to_string(r.pair_overlap));

  if (r.unstable) {
    // Only a forced run may blow up, and then it must say what happened and why.
    ASSERT_TRUE(c.expect == Expect::end_or_stop || c.expect == Expect::stopped) << c.name << ": " << r.reason;
    EXPECT_NE(r.reason.find("unstable"), std::string::npos) << r.reason;
    EXPECT_NE(r.reason.find("time step"), std::string::npos) << r.reason;
    EXPECT_NE(r.reason.find("limit"), std::string::npos) << r.reason;
    return;
  }
  ASSERT_NE(c.expect, Expect::stopped) << c.name << ": far above the limit, yet not stopped: " << r.reason;
  ASSERT_TRUE(finite) << c.name << ": non-finite state at step " << w.step_count() << " not caught by the World";
  EXPECT_LE(r.max_kinetic_over_work, 1.02) << c.name;
  EXPECT_LT(r.plate_overlap, 0.2) << c.name;
  EXPECT_LT(r.pair_overlap, 0.25) << c.name;
  if (drv) {
    EXPECT_LT(drv->stats().max_residual, def.quasi_static.stall_tol) << c.name;
    EXPECT_GE(drv->stats().avalanches, c.min_avalanches) << c.name;
    EXPECT_GE(arrests + 1, c.min_avalanches) << c.name << ": " << arrests << " avalanches broke beams and arrested";
    RecordProperty("avalanches", std::to_string(drv->stats().avalanches));
  }
  switch (c.expect) {
    case Expect::failed:
      EXPECT_EQ(r.reason.rfind("the bar failed", 0), 0u) << c.name << ": " << r.reason;
      EXPECT_LT(r.broken, r.breakable) << c.name;
      break;
    case Expect::broken:
    case Expect::end_or_stop:
      EXPECT_EQ(r.reason, "all weak-line beams broken") << c.name;
      EXPECT_EQ(r.broken, r.breakable) << c.name;
      break;
    case Expect::t_max:
      EXPECT_EQ(r.reason, "t_max reached") << c.name;
      EXPECT_EQ(r.broken, r.breakable) << c.name << ": the bar should have broken through before t_max";
      break;
    case Expect::refused:
    case Expect::stopped:
      break;
  }
}

const Case kCases[] = {
    {"m1_stretching", Expect::broken},       {"m1_bending", Expect::broken},
    {"m50_stretching", Expect::broken},      {"m50_bending", Expect::broken},
    {"slivers_at_outline", Expect::broken},  {"near_square_lattice", Expect::broken},
    {"stiff_plates", Expect::broken},        {"fast_v0", Expect::broken},
    {"undamped", Expect::broken},            {"dt_0.9_gear", Expect::broken},
    {"dt_0.9_verlet", Expect::broken},       {"dt_1.2_refused", Expect::refused, 1.2},
    {"dt_1.2_forced", Expect::end_or_stop, 1.2}, {"dt_3_forced", Expect::stopped, 3.0},
    {"square_lattice_vertex", Expect::broken},
    {"square_lattice_edge", Expect::broken}, {"broken_collide", Expect::t_max},
    {"qs_m1_stretching", Expect::broken},    {"qs_m1_bending", Expect::broken},
    {"qs_m50_stretching", Expect::broken},   {"qs_m50_bending", Expect::broken},
    {"qs_arrest_restart", Expect::broken, 0.0, 6}, {"qs_snap_back", Expect::failed},
};

std::string case_name(const ::testing::TestParamInfo<std::tuple<Case, const char*>>& info) {
  std::string n = std::string(std::get<0>(info.param).name) + "_" + std::get<1>(info.param);
  for (char& ch : n)
    if (ch == '.') ch = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Scenes, Hard, ::testing::Combine(::testing::ValuesIn(kCases), ::testing::Values("exact", "shared_edge")),
                         case_name);

TEST(HardScenes, EveryHardSceneHasACase) {
  // A scene added to scenes/hard/ without a case here would never run.
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(CRACKLE_SOURCE_DIR) + "/scenes/hard"))
    if (e.path().extension() == ".toml") {
      ++files;
      bool found = false;
      for (const auto& c : kCases) found = found || e.path().stem() == c.name;
      EXPECT_TRUE(found) << e.path();
    }
  EXPECT_EQ(files, std::size(kCases));
}

}  // namespace
