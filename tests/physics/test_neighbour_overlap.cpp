// The O(1) overlap of tessellation neighbours (geometry::neighbour_overlap), which the World
// uses for every pair that shared an edge at rest, against the general clipper and against
// CGAL's exact intersection, on the real cells of a specimen moved by random rigid motions.
#include <gtest/gtest.h>


#include <cmath>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "geometry/convex.hpp"
#include "physics/beam_batch.hpp"
#include "physics/contact_law.hpp"
#include "physics/neighbour_batch.hpp"
#include "cgal_exact.hpp"
#include "model/build.hpp"
#include "physics/test_support.hpp"
#include "scene/scene.hpp"

using namespace crackle;
using geometry::Vec2;
using testing_support::certificate;
using testing_support::moved;

namespace {

double exact_area(const std::vector<Vec2>& P, const std::vector<Vec2>& Q) { return crackle::test::exact_intersection_area(P, Q); }


}  // namespace

TEST(NeighbourOverlap, AgreesWithTheClipperAndWithExactAreas) {
  auto def = scene::parse_scene("", "test", {"specimen.length=16", "specimen.height=8", "specimen.seed=4", "plates.side=2", "plates.support_inset=1"});
  const auto sp = model::build_specimen(def);
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int separated = 0, computed = 0, generic = 0, certified = 0, valid = 0;
  double worst_area = 0.0, worst_exact = 0.0;
  for (const auto& b : sp.beams) {
    const auto cert = certificate(sp, b);
    if (cert.i0 < 0) continue;
    ++certified;
    for (int trial = 0; trial < 40; ++trial) {
      // Motions from ~1e-4 to ~0.05 l_p and rad: the range of a fracture run and beyond.
      const double scale = std::pow(10.0, -4.0 + 2.7 * (0.5 + 0.5 * u(rng)));
      const double phi_i = scale * u(rng), phi_j = scale * u(rng);
      const auto Pi = moved(sp, b.i, scale * Vec2(u(rng), u(rng)), phi_i);
      const auto Pj = moved(sp, b.j, scale * Vec2(u(rng), u(rng)), phi_j);
      const Vec2 Ri = sp.grains[b.i].centroid, Rj = sp.grains[b.j].centroid;
      geometry::Overlap fast;
      const auto res = geometry::neighbour_overlap(Pi, Pj, Ri, Rj, phi_i - phi_j, cert, 1e-10, fast);
      const double ex = exact_area(Pi, Pj);
      if (res == geometry::NeighbourResult::separated) {
        ++separated;
        ASSERT_LT(ex, 1e-14) << "certified separated, exact area " << ex;
        continue;
      }
      if (res == geometry::NeighbourResult::generic) {
        ++generic;
        continue;
      }
      ++computed;
      const auto ref = geometry::overlap_from_edge(Pi, Pj, Ri, Rj, 1e-10, static_cast<std::size_t>(cert.j0));
      ASSERT_EQ(fast.valid, ref.valid) << fast.area << " " << ref.area;
      if (!fast.valid) continue;
      ++valid;
      const double tol = 1e-12 * std::max(1.0, Ri.norm() * Ri.norm());
      worst_area = std::max(worst_area, std::abs(fast.area - ref.area));
      worst_exact = std::max(worst_exact, std::abs(fast.area - ex));
      ASSERT_NEAR(fast.area, ref.area, tol);
      ASSERT_NEAR(fast.area, ex, tol);
      ASSERT_LT((fast.centroid - ref.centroid).norm(), 1e-10);
      ASSERT_EQ(fast.n_crossings, ref.n_crossings);
      ASSERT_LT((fast.normal - ref.normal).norm(), 1e-9 + 1e-12 / std::sqrt(fast.area));
    }
  }
  EXPECT_GT(certified, static_cast<int>(sp.beams.size() * 9 / 10)) << "certificates for most neighbours";
  EXPECT_GT(separated, 100);
  EXPECT_GT(valid, 1000);
  RecordProperty("separated", separated);
  RecordProperty("computed", computed);
  RecordProperty("generic", generic);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3e", worst_area);
  RecordProperty("worst_area_vs_clipper", buf);
  std::snprintf(buf, sizeof buf, "%.3e", worst_exact);
  RecordProperty("worst_area_vs_exact", buf);
}

// A triangle's chain around its shared edge is the whole triangle (ip = in): the O(1) path
// must take it when the far vertex lies outside j's line, also when the shared edge's end i1
// has crossed into P_j (neighbour_overlap once tested i1 instead and sent this case to the
// generic path).
TEST(NeighbourOverlap, TriangleNeighbourTakesTheFastPath) {
  const std::vector<Vec2> Pi0{{1.0, 0.0}, {0.0, 0.0}, {0.5, -0.8}};               // shared edge 0 → 1
  const std::vector<Vec2> Pj0{{0.0, 0.0}, {1.0, 0.0}, {1.1, 0.9}, {-0.1, 0.8}};  // shared edge 0 → 1
  const auto cert = geometry::shared_edge_certificate(Pi0, Pj0, 0, 0);
  ASSERT_GE(cert.i0, 0);
  ASSERT_GT(cert.kappa, 0.01);
  for (const double delta : {0.001, 0.005, 0.01}) {
    // Turn the triangle clockwise about its vertex (1, 0): (0, 0) rises into P_j.
    const double c = std::cos(-delta), s = std::sin(-delta);
    std::vector<Vec2> Pi;
    for (const Vec2& v : Pi0) {
      const Vec2 r = v - Vec2(1.0, 0.0);
      Pi.push_back(Vec2(1.0, 0.0) + Vec2(c * r.x() - s * r.y(), s * r.x() + c * r.y()));
    }
    const Vec2 Ri(0.5, -0.27), Rj(0.5, 0.43);
    geometry::Overlap fast;
    const auto res = geometry::neighbour_overlap(Pi, Pj0, Ri, Rj, -delta, cert, 1e-12, fast);
    ASSERT_EQ(res, geometry::NeighbourResult::computed) << "delta " << delta;
    const auto ref = geometry::overlap_from_edge(Pi, Pj0, Ri, Rj, 1e-12, 0);
    ASSERT_TRUE(fast.valid);
    EXPECT_NEAR(fast.area, ref.area, 1e-15);
    EXPECT_NEAR(fast.area, exact_area(Pi, Pj0), 1e-15);
    // O is the triangle above y = 0 under the turned shared edge, closed by the triangle's
    // other edge from i1 (inside P_j: x > 0 > -y/8, P_j's left side): base from that edge's
    // crossing x_c of y = 0 to (1, 0), height y(i1).
    const Vec2 a = Pi[1], b = Pi[2];
    const double xc = a.x() + (b.x() - a.x()) * a.y() / (a.y() - b.y());
    EXPECT_NEAR(fast.area, 0.5 * (1.0 - xc) * a.y(), 1e-15);
  }
}

// The AVX kernels of the World's bonded-neighbour contacts (physics/neighbour_batch.hpp:
// certificate tests, overlap, chord normal and force law in one vector pass) on the same kind of
// motions, with random velocities: its certificate decisions are neighbour_overlap's, the lanes it
// computes agree with neighbour_overlap + contact_force_scaled and
// with CGAL's exact area to round-off; the lanes it hands back are only those the scalar rules
// must decide (other than two crossings, or a degenerate chord).
// Where the processor has AVX-512, the eight-lane kernel runs on the same lanes and must give the
// AVX2 kernel's outputs bit for bit (one source, the same operations lane by lane).
TEST(NeighbourOverlap, AvxContactKernelsAgreeWithTheScalarPath) {
  if (!physics::have_avx2()) GTEST_SKIP() << "this processor has no AVX2";
  auto def = scene::parse_scene("", "test", {"specimen.length=16", "specimen.height=8", "specimen.seed=4", "plates.side=2", "plates.support_inset=1"});
  const auto sp = model::build_specimen(def);
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const physics::ContactParams params{1.0, 0.1, 0.3, 0.3, 0.2};
  constexpr double kMinArea = 1e-10;
  struct Case {
    std::vector<Vec2> Pi, Pj;
    physics::ContactBody bi, bj;
    double damp;
    geometry::NeighbourResult res;
    geometry::Overlap ref;
    bool skipped;  // physics::separated_under_certificate: the World does not send it to the lanes
  };
  std::vector<Case> batch;
  static physics::NeighbourLanes lanes;
  lanes.n = 0;
  int compared = 0, contacts = 0, none = 0, handed_back = 0, separated = 0, generic = 0, skipped = 0;
  double worst_area = 0.0, worst_force = 0.0, worst_torque = 0.0, worst_power = 0.0;
  const bool avx512 = physics::have_avx512();
  static physics::NeighbourLanes wide;
  int wide_compared = 0;
  auto check_batch = [&] {
    if (avx512) {
      wide = lanes;
      physics::neighbour_contacts_avx512<true, true>(wide, params, kMinArea);
    }
    physics::neighbour_contacts_avx2<true, true>(lanes, params, kMinArea);
    if (avx512) {
      const double* const narrow_out[] = {lanes.status, lanes.fjx, lanes.fjy, lanes.tau_i, lanes.tau_j, lanes.p_el, lanes.p_dis, lanes.area};
      const double* const wide_out[] = {wide.status, wide.fjx, wide.fjy, wide.tau_i, wide.tau_j, wide.p_el, wide.p_dis, wide.area};
      for (std::size_t q = 0; q < std::size(narrow_out); ++q)
        ASSERT_EQ(std::memcmp(narrow_out[q], wide_out[q], lanes.n * sizeof(double)), 0) << "output " << q;
      wide_compared += static_cast<int>(lanes.n);
    }
    for (std::size_t k = 0; k < batch.size(); ++k) {
      const Case& cs = batch[k];
      ++compared;
      const double status = lanes.status[k];
      // A pair the World skips must be one the kernel would give no force, to the bit.
      if (cs.skipped) {
        ++skipped;
        ASSERT_EQ(status, physics::NeighbourLanes::kNone);
        for (const double* out : {lanes.fjx, lanes.fjy, lanes.tau_i, lanes.tau_j, lanes.p_el, lanes.p_dis, lanes.area})
          ASSERT_EQ(out[k], 0.0);
      }
      // The certificate tests: the same decisions as neighbour_overlap's.
      if (cs.res == geometry::NeighbourResult::generic) {
        ++generic;
        ASSERT_EQ(status, physics::NeighbourLanes::kGeneric);
        continue;
      }
      ASSERT_NE(status, physics::NeighbourLanes::kGeneric);
      if (cs.res == geometry::NeighbourResult::separated) {
        ++separated;
        ASSERT_EQ(status, physics::NeighbourLanes::kNone);
        continue;
      }
      if (status == physics::NeighbourLanes::kHandBack) {
        ++handed_back;
        ASSERT_TRUE(cs.ref.valid) << "a lane with no contact handed back";
        ASSERT_NE(cs.ref.n_crossings, 2) << "a two-crossing overlap handed back";
        continue;
      }
      ASSERT_EQ(status == physics::NeighbourLanes::kContact, cs.ref.valid) << lanes.area[k] << " " << cs.ref.area;
      if (!cs.ref.valid) {
        ++none;
        continue;
      }
      ++contacts;
      ASSERT_EQ(cs.ref.n_crossings, 2);
      const double ex = exact_area(cs.Pi, cs.Pj);
      const double tol = 1e-12 * std::max(1.0, cs.bi.R.norm() * cs.bi.R.norm());
      worst_area = std::max(worst_area, std::abs(lanes.area[k] - ex));
      ASSERT_NEAR(lanes.area[k], cs.ref.area, tol);
      ASSERT_NEAR(lanes.area[k], ex, tol);
      const auto f = physics::contact_force_scaled<true, true>(cs.ref, cs.bi, cs.bj, params, cs.damp);
      // The kernel and the clipper round differently: the area by ≈ 1e-16 l_p², the crossings by
      // ≈ 1e-16 l_p, so the normal of a chord of length s by ≈ 1e-16/s and the centroid of a
      // sliver of area A by ≈ 1e-16 l_p³/A. Forces scale with F = E t A/l_c, torques with F l_p;
      // the bounds below are those (the worst case here reaches about a fifth of them).
      // F: the elastic force (the total can be 0 when damping cancels it).
      const double F = f.fn_elastic + std::hypot(f.f_j.x(), f.f_j.y());
      const double chord = (cs.ref.s2 - cs.ref.s1).norm();
      const double df = std::hypot(lanes.fjx[k] - f.f_j.x(), lanes.fjy[k] - f.f_j.y());
      const double dt = std::max(std::abs(lanes.tau_i[k] - f.tau_i), std::abs(lanes.tau_j[k] - f.tau_j));
      const double dp = std::max(std::abs(lanes.p_el[k] - (-f.fn_elastic * f.vn)),
                                 std::abs(lanes.p_dis[k] - (-(f.fn_damping * f.vn + f.ft * f.vt))));
      const double rel = 1e-12 + 1e-14 / chord + 1e-14 / lanes.area[k];
      worst_force = std::max(worst_force, df / (F * rel));
      worst_torque = std::max(worst_torque, dt / (F * rel));
      worst_power = std::max(worst_power, dp / (F * rel));
      ASSERT_LE(df, F * rel) << "area " << lanes.area[k] << " chord " << chord;
      ASSERT_LE(dt, F * rel);
      ASSERT_LE(dp, F * rel);
    }
    batch.clear();
    lanes.n = 0;
  };
  for (const auto& b : sp.beams) {
    const auto cert = certificate(sp, b);
    if (cert.i0 < 0) continue;
    for (int trial = 0; trial < 40; ++trial) {
      const double scale = std::pow(10.0, -4.0 + 2.7 * (0.5 + 0.5 * u(rng)));
      const double phi_i = scale * u(rng), phi_j = scale * u(rng);
      const Vec2 di = scale * Vec2(u(rng), u(rng)), dj = scale * Vec2(u(rng), u(rng));
      Case c{moved(sp, b.i, di, phi_i), moved(sp, b.j, dj, phi_j),
             {sp.grains[b.i].centroid + di, 0.01 * Vec2(u(rng), u(rng)), 0.01 * u(rng), 1.0 + 0.3 * u(rng)},
             {sp.grains[b.j].centroid + dj, 0.01 * Vec2(u(rng), u(rng)), 0.01 * u(rng), 1.0 + 0.3 * u(rng)},
             0.5 + 0.2 * u(rng),
             geometry::NeighbourResult::generic,
             {},
             false};
      c.res = geometry::neighbour_overlap(c.Pi, c.Pj, c.bi.R, c.bj.R, phi_i - phi_j, cert, kMinArea, c.ref);
      const auto chain = geometry::chain_index(cert, c.Pi.size(), c.Pj.size());
      c.skipped = physics::separated_under_certificate(c.Pi, c.Pj, chain, cert, phi_i - phi_j);
      const double xi[3] = {c.bi.R.x(), c.bi.R.y(), phi_i}, xj[3] = {c.bj.R.x(), c.bj.R.y(), phi_j};
      const double vi[3] = {c.bi.v.x(), c.bi.v.y(), c.bi.omega}, vj[3] = {c.bj.v.x(), c.bj.v.y(), c.bj.omega};
      const bool kept = lanes.put(c.Pi.data(), c.Pj.data(), chain, cert, xi, xj, vi, vj, c.damp,
                                  static_cast<std::uint32_t>(batch.size()));
      // put keeps the lane exactly when the World's skip test does not skip the pair; here every
      // lane is kept, so that the kernel's result on the skipped ones is checked below.
      EXPECT_EQ(kept, !c.skipped);
      lanes.n += !kept;
      const bool full = lanes.n == physics::NeighbourLanes::W;
      batch.push_back(std::move(c));
      // Batches of every length up to full, so that the padding lanes are exercised.
      if (full || batch.size() == static_cast<std::size_t>(5 + trial % 7)) check_batch();
    }
  }
  check_batch();
  EXPECT_GT(contacts, 1000);
  EXPECT_GT(none, 10);
  EXPECT_GT(separated, 100);
  EXPECT_GT(skipped, 100);
  EXPECT_LE(skipped, separated + none) << "only pairs without force are skipped";
  EXPECT_GT(generic, 10);
  EXPECT_LT(handed_back, compared / 50) << "the kernel computes nearly every overlap itself";
  if (avx512) {
    EXPECT_EQ(wide_compared, compared);
  }
  RecordProperty("avx512_compared", avx512 ? std::to_string(wide_compared) : std::string("no AVX-512 here"));
  RecordProperty("compared", compared);
  RecordProperty("handed_back", handed_back);
  RecordProperty("separated", separated);
  RecordProperty("skipped", skipped);
  RecordProperty("generic", generic);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3e", worst_area);
  RecordProperty("worst_area_vs_exact", buf);
  std::snprintf(buf, sizeof buf, "%.3e / %.3e / %.3e", worst_force, worst_torque, worst_power);
  RecordProperty("worst_force_torque_power_over_bound", buf);
}
