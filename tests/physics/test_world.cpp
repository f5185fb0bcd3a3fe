// The World against theory: a two-grain beam oscillator, energy conservation and the energy
// balance, determinism across thread counts, effects assembly, and the Δt guard.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>

#include "geometry/convex.hpp"
#include "model/build.hpp"
#include "physics/world.hpp"
#include "scene/scene.hpp"

using namespace crackle;
using geometry::Vec2;

namespace {

/// Two unit squares side by side joined by one beam across their shared edge.
model::Specimen two_squares() {
  model::Specimen sp;
  sp.length = 2;
  sp.height = 1;
  sp.weak_line_x = 1;
  const std::vector<Vec2> local = {{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}};
  for (int g = 0; g < 2; ++g) {
    model::Grain gr;
    gr.centroid = {0.5 + g, 0.5};
    gr.seed = gr.centroid;
    gr.area = 1;
    gr.mass = 1;
    gr.inertia = 1.0 / 6.0;
    gr.first_vertex = static_cast<std::uint32_t>(sp.vertices.size());
    gr.n_vertices = 4;
    sp.vertices.insert(sp.vertices.end(), local.begin(), local.end());
    sp.grains.push_back(gr);
  }
  model::Beam b;
  b.i = 0;
  b.j = 1;
  b.l0 = 1;
  b.width = 1;
  b.area = 1;
  b.second_moment = 1.0 / 12.0;
  b.edge_a = {1, 0};
  b.edge_b = {1, 1};
  sp.beams.push_back(b);
  return sp;
}

scene::SceneDef elastic_only(const std::string& scheme) {
  return scene::parse_scene("", "test", {"integrator.scheme=" + scheme, "effects.contacts=false",
                                         "effects.bonded_contacts=false", "effects.plates=false",
                                         "effects.breaking=false", "effects.beam_damping=false",
                                         "effects.friction=false", "effects.contact_damping=false",
                                         "run.stop_when_broken=false"});
}

scene::SceneDef small_bar(std::vector<std::string> extra = {}) {
  std::vector<std::string> ov = {"specimen.length=16", "specimen.height=6", "plates.side=2",
                                 "plates.support_inset=1", "plates.speed=0.02", "specimen.seed=5"};
  ov.insert(ov.end(), extra.begin(), extra.end());
  return scene::parse_scene("", "test", ov);
}

}  // namespace

TEST(World, AxialBeamOscillatorHasTheoreticalPeriod) {
  // Two masses m joined by a spring k = E_b A / l0: ω = sqrt(2k/m). Start stretched by 1%
  // and measure the time between zero crossings of the stretch velocity over many periods.
  for (const char* scheme : {"gear5", "verlet"}) {
    const auto sp = two_squares();
    auto def = elastic_only(scheme);
    def.integrator.dt_fraction = 0.05;
    physics::World w(sp, def);
    w.set_grain_state(1, {1.51, 0.5}, 0.0, {0, 0}, 0.0);
    const double omega = std::sqrt(2.0 * 1.0 / 1.0);
    double prev = 0.0, first = -1, last = -1;
    int crossings = 0;
    for (int k = 0; k < 200000 && crossings < 41; ++k) {
      w.step();
      const double s = w.positions()[3] - w.positions()[0] - 1.0;
      if (k > 0 && prev > 0 && s <= 0) {
        if (first < 0) first = w.time();
        last = w.time();
        ++crossings;
      }
      prev = s;
    }
    ASSERT_GE(crossings, 41);
    const double period = (last - first) / 40.0;
    // Timing resolution is one step over 40 periods: dt/40 ≪ 1e-3 of the period.
    EXPECT_NEAR(period, 2.0 * std::numbers::pi / omega, 1e-3 * period) << scheme;
  }
}

TEST(World, UndampedElasticEnergyIsConserved) {
  // A tessellated bar, beams only, no damping, random initial velocities: K + U stays constant
  // (model-brief §8.2: drift < 1e-4 over 1e5 steps; here 2e4 steps at 0.1 of the limit).
  auto def = elastic_only("gear5");
  def.specimen.length = 12;
  def.specimen.height = 6;
  const auto sp = model::build_specimen(def);
  for (const char* scheme : {"gear5", "verlet"}) {
    def.integrator.scheme = scheme;
    physics::World w(sp, def);
    for (std::size_t g = 0; g < sp.grains.size(); ++g)
      w.set_grain_state(g, sp.grains[g].centroid, 0.0,
                        {0.01 * std::sin(1.3 * static_cast<double>(g)), 0.01 * std::cos(0.7 * static_cast<double>(g))},
                        0.01 * std::sin(static_cast<double>(g)));
    const auto e0 = w.energy();
    const double E0 = e0.kinetic + e0.beam_elastic;
    double worst = 0.0;
    for (int k = 0; k < 20000; ++k) {
      w.step();
      if (k % 500 == 0) {
        const auto e = w.energy();
        worst = std::max(worst, std::abs(e.kinetic + e.beam_elastic - E0) / E0);
      }
    }
    EXPECT_LT(worst, 1e-4) << scheme;
    EXPECT_GT(w.energy().beam_elastic, 0.1 * E0) << "energy must actually move into the beams";
  }
}

TEST(World, EnergyBalanceWithPlatesDampingAndBreaking) {
  // Work done by the plates = kinetic + beam + contact elastic + dissipated + released.
  // The balance is integrated at first order in Δt per step, so allow 1% of the work.
  auto def = small_bar({"run.max_steps=30000"});
  const auto sp = model::build_specimen(def);
  physics::World w(sp, def);
  while (!w.finished()) w.step();
  const auto e = w.energy();
  ASSERT_GT(e.plate_work, 0.0);
  EXPECT_GT(e.dissipated, 0.0);
  EXPECT_LT(std::abs(e.residual()) / e.plate_work, 1e-2) << "residual " << e.residual();
}

TEST(World, SameResultsWhateverTheThreadCount) {
  // Large enough (> 4096 beams and contact pairs) that the parallel loops really split.
  auto run = [](int threads) {
    auto def = small_bar({"run.max_steps=600", "specimen.length=60", "specimen.height=26",
                          "plates.speed=0.2", "run.threads=" + std::to_string(threads)});
    const auto sp = model::build_specimen(def);
    physics::World w(sp, def);
    while (!w.finished()) w.step();
    return std::make_pair(w.positions(), w.events().size());
  };
  const auto a = run(1), b = run(2);
  EXPECT_EQ(a.second, b.second);
  ASSERT_EQ(a.first.size(), b.first.size());
  for (std::size_t k = 0; k < a.first.size(); ++k) ASSERT_EQ(a.first[k], b.first[k]) << "dof " << k;
}

TEST(World, OnlyTheNamedEffectsAreAssembled) {
  const auto sp = two_squares();
  auto def = elastic_only("verlet");
  physics::World w(sp, def);
  const std::vector<std::string> expect = {"predict", "beams", "sum_forces", "correct"};
  EXPECT_EQ(w.phase_names(), expect);
  def.effects.plates = true;
  def.effects.beam_damping = true;
  def.effects.breaking = true;
  auto sp2 = sp;
  sp2.plates = {model::Plate{{0.5, -2.5}, 5, false}, model::Plate{{1.5, -2.5}, 5, false},
                model::Plate{{1.0, 3.5}, 5, true}};
  physics::World w2(sp2, def);
  const std::vector<std::string> expect2 = {"predict", "move_plates", "vertices", "neighbors", "beams",
                                            "sum_forces", "plates", "correct", "breaking"};
  EXPECT_EQ(w2.phase_names(), expect2);
}

// Beams, contacts and the force sums run as one pass over tiles of grains; its time is shared
// among the three phases by what the threads spent in each, so each gets a positive share and
// together they take no more than the step. (No share of the step is asserted: that would be a
// wall-clock ratio, which depends on the machine's load.)
TEST(World, TheForcesPassTimesItsThreePhases) {
  auto def = small_bar();
  const auto sp = model::build_specimen(def);
  physics::World w(sp, def);
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < 200; ++k) w.step();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double all = 0.0;
  for (const auto& p : w.phase_times()) {
    all += p.seconds;
    if (p.name == "beams" || p.name == "contacts" || p.name == "sum_forces") {
      EXPECT_GT(p.seconds, 0.0) << p.name;
    }
  }
  EXPECT_LE(all, wall);
}

// The forces pass sums a grain's force once every item with a smaller first grain is done, so a
// beam must name its smaller grain first; a specimen that does not is refused, not mis-summed.
TEST(World, ABeamWithItsGrainsSwappedIsRefused) {
  auto sp = two_squares();
  std::swap(sp.beams[0].i, sp.beams[0].j);
  const auto def = elastic_only("verlet");
  try {
    physics::World w(sp, def);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected i < j"), std::string::npos) << e.what();
  }
}

// The neighbour list keeps a pair whose bounding circles come within the skin only when the gap
// between the outlines (geometry::separation_gap) is at most the skin: the list at rest must be
// exactly the pairs a brute-force search finds by that rule, fewer than by the circles alone.
TEST(World, TheNeighbourListKeepsOnlyPairsWithinTheSkin) {
  auto def = small_bar({"effects.contacts=true", "effects.bonded_contacts=true"});
  const auto sp = model::build_specimen(def);
  physics::World w(sp, def);
  w.step();  // builds the list; nothing has moved yet
  const double skin = def.contact.skin;
  std::size_t by_circles = 0, by_gap = 0;
  for (std::size_t i = 0; i < sp.grains.size(); ++i)
    for (std::size_t j = i + 1; j < sp.grains.size(); ++j) {
      double ri = 0.0, rj = 0.0;
      for (const auto& v : sp.local_vertices(i)) ri = std::max(ri, v.norm());
      for (const auto& v : sp.local_vertices(j)) rj = std::max(rj, v.norm());
      if ((sp.grains[i].centroid - sp.grains[j].centroid).norm() > ri + rj + skin) continue;
      ++by_circles;
      by_gap += geometry::separation_gap(sp.initial_polygon(i), sp.initial_polygon(j)) <= skin;
    }
  EXPECT_EQ(w.contact_stats().pairs, by_gap);
  EXPECT_LT(by_gap, by_circles);
  EXPECT_GT(by_gap, w.contact_stats().neighbour_pairs) << "some unbonded pairs are within the skin";
}

TEST(World, TimeStepAboveTheLimitIsRefused) {
  auto def = small_bar();
  const auto sp = model::build_specimen(def);
  const auto ts = physics::estimate_time_step(sp, def);
  def.integrator.dt = 1.2 * ts.dt_crit;
  try {
    physics::World w(sp, def);
    FAIL() << "accepted an unstable dt";
  } catch (const scene::SceneError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("integrator.dt"), std::string::npos) << msg;
    EXPECT_NE(msg.find("stability limit"), std::string::npos) << msg;
  }
  def.integrator.dt = 0.9 * ts.dt_crit;
  EXPECT_NO_THROW(physics::World(sp, def));
}

TEST(World, ForcedUnstableStepStopsWithADiagnostic) {
  auto def = small_bar({"effects.beam_damping=false", "effects.contact_damping=false", "run.max_steps=20000"});
  const auto sp = model::build_specimen(def);
  const auto ts = physics::estimate_time_step(sp, def);
  // Far above the (conservative) bound, so that the true limit is exceeded as well.
  def.integrator.dt = 50.0 * ts.dt_crit;
  def.integrator.allow_unstable = true;
  physics::World w(sp, def);
  while (!w.finished()) w.step();
  EXPECT_TRUE(w.unstable());
  EXPECT_NE(w.reason().find("unstable"), std::string::npos) << w.reason() << " dt " << w.dt() << " limit " << ts.dt_crit << " steps " << w.step_count() << " KE " << w.energy().kinetic;
}

TEST(World, FreeRigidMotionFeelsNoForce) {
  const auto sp = two_squares();
  auto def = elastic_only("gear5");
  physics::World w(sp, def);
  for (int g = 0; g < 2; ++g) w.set_grain_state(g, sp.grains[g].centroid, 0.0, {0.3, -0.2}, 0.0);
  for (int k = 0; k < 1000; ++k) w.step();
  EXPECT_NEAR(w.positions()[0], 0.5 + 0.3 * w.time(), 1e-12);
  EXPECT_NEAR(w.positions()[4], 0.5 - 0.2 * w.time(), 1e-12);
  EXPECT_NEAR(w.energy().beam_elastic, 0.0, 1e-24);
}

// A two-grain oscillator held by its beam and, in compression, by the overlap force of the bonded
// pair, undamped, started at its rest shape with grain 1 moving in with a slip and a spin, so that
// the sliver is not symmetric (docs/model.md #36). K + U_beam + U_contact is conserved with both
// overlap models to the error of the energy account, which integrates the contact's power by the
// rectangle rule: first order in Δt (the drift must halve with Δt, ≤ 0.6× asserted). The two models
// give the same motion to the shared-edge model's accuracy (third order in the overlap, whose depth
// here is ~1 % of the edge: ≲ 10⁻⁵ relative; asserted below 10⁻⁴ of the amplitude), and leave
// the same energy in the contact account when the grains are apart (the overlap law is not a
// potential force; docs/model.md, known limitations).
TEST(World, TwoGrainOscillatorConservesEnergyWithBothOverlapModels) {
  struct Result {
    double drift = 0.0, left = 0.0, max_contact = 0.0;
    int apart_phases = 0;
    std::vector<double> q;
    physics::ContactStats stats;
  };
  auto run = [](const std::string& model, double dt_fraction) {
    const auto sp = two_squares();
    auto def = scene::parse_scene("", "test", {"integrator.scheme=gear5", "integrator.dt_fraction=" + std::to_string(dt_fraction),
                                               "effects.plates=false", "effects.breaking=false",
                                               "effects.beam_damping=false", "effects.friction=false",
                                               "effects.contact_damping=false", "run.stop_when_broken=false",
                                               "contact.bonded_overlap=" + model});
    physics::World w(sp, def);
    w.set_grain_state(1, {1.5, 0.5}, 0.0, {-0.01, 0.001}, 0.004);
    const auto e0 = w.energy();
    const double E0 = e0.kinetic + e0.beam_elastic + e0.contact_elastic;
    Result r;
    bool was_apart = false;
    const double t_end = 20000.0 * w.dt() * 0.05 / dt_fraction;  // 20000 steps at dt_fraction 0.05
    while (w.time() < t_end) {
      w.step();
      const auto e = w.energy();
      r.drift = std::max(r.drift, std::abs(e.kinetic + e.beam_elastic + e.contact_elastic - E0) / E0);
      r.max_contact = std::max(r.max_contact, e.contact_elastic);
      // Apart: the gap between the edge copies exceeds what the relative rotation lets a corner reach.
      const auto& q = w.positions();
      const bool apart = q[3] - q[0] - 1.0 > 0.6 * std::abs(q[5] - q[2]) + 1e-4;
      if (apart) r.left = std::max(r.left, std::abs(e.contact_elastic));
      r.apart_phases += apart && !was_apart;
      was_apart = apart;
    }
    r.left /= r.max_contact;
    r.max_contact /= E0;
    r.q = w.positions();
    r.stats = w.contact_stats();
    return r;
  };
  const Result ex = run("exact", 0.05), ex2 = run("exact", 0.025);
  const Result se = run("shared_edge", 0.05), se2 = run("shared_edge", 0.025);
  std::printf("energy drift: exact %.3e (dt/2: %.3e), shared_edge %.3e (dt/2: %.3e); contact energy left when apart "
              "%.3e / %.3e of its largest; %d phases apart\n",
              ex.drift, ex2.drift, se.drift, se2.drift, ex.left, se.left, ex.apart_phases);
  for (const Result* r : {&ex, &se}) {
    EXPECT_GT(r->apart_phases, 10);
    EXPECT_GT(r->max_contact, 0.1) << "the contact must take part";
    EXPECT_LT(r->drift, 1e-3);
  }
  EXPECT_LT(ex2.drift, 0.6 * ex.drift);
  EXPECT_LT(se2.drift, 0.6 * se.drift);
  EXPECT_NEAR(se.drift, ex.drift, 0.05 * ex.drift);
  EXPECT_NEAR(se.left, ex.left, 0.05 * ex.left);
  double dq = 0.0;
  for (std::size_t k = 0; k < ex.q.size(); ++k) dq = std::max(dq, std::abs(ex.q[k] - se.q[k]));
  std::printf("largest difference of the final positions: %.3e (amplitude 0.01)\n", dq);
  EXPECT_LT(dq, 1e-4 * 0.01);
  EXPECT_GT(se.stats.shared_edge, 1000u);
  // (A few at the onsets of contact, where the sliver is shorter than 4× its ends' reach.)
  EXPECT_LT(se.stats.shared_edge_fallbacks, se.stats.shared_edge / 1000);
  EXPECT_EQ(ex.stats.shared_edge, 0u);
}
