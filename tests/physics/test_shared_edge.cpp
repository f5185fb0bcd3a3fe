// The shared-edge overlap model of bonded neighbours (physics/shared_edge.hpp, docs/model.md #36)
// against the exact clipping, on the real cells of a specimen moved by random rigid motions: the
// error of the area, the centroid, the force and the torques falls at least 4× when the relative
// motion halves (second order), and the fallbacks trigger at their bounds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "geometry/convex.hpp"
#include "model/build.hpp"
#include "physics/beam_batch.hpp"
#include "physics/contact_law.hpp"
#include "physics/shared_edge.hpp"
#include "physics/test_support.hpp"
#include "scene/scene.hpp"

using namespace crackle;
using geometry::Vec2;
using testing_support::certificate;
using testing_support::moved;

namespace {


struct Pair {
  const model::Beam* b;
  geometry::SharedEdgeCert cert;
  geometry::ChainIndex chain;
  physics::SharedEdgeRest rest;
};

std::vector<Pair> certified_pairs(const model::Specimen& sp) {
  std::vector<Pair> out;
  for (const auto& b : sp.beams) {
    const auto cert = certificate(sp, b);
    if (cert.i0 < 0) continue;
    const auto Pi = sp.initial_polygon(b.i), Pj = sp.initial_polygon(b.j);
    const auto chain = geometry::chain_index(cert, Pi.size(), Pj.size());
    const auto rest = physics::shared_edge_rest(Pi, Pj, cert, chain);
    if (rest.valid()) out.push_back({&b, cert, chain, rest});
  }
  return out;
}

/// A relative motion of the pair: translations and rotations of both grains, and their
/// velocities (for the damping and friction parts of the force).
struct Motion {
  Vec2 di, dj;
  double phi_i, phi_j;
  physics::ContactBody vi, vj;
};

struct Both {
  geometry::Overlap exact;
  physics::Sliver model;
  physics::ContactForce f_exact, f_model;
};

Both evaluate(const model::Specimen& sp, const Pair& p, const Motion& m, double scale) {
  const auto Pi = moved(sp, p.b->i, scale * m.di, scale * m.phi_i);
  const auto Pj = moved(sp, p.b->j, scale * m.dj, scale * m.phi_j);
  const Vec2 Ri = sp.grains[p.b->i].centroid + scale * m.di, Rj = sp.grains[p.b->j].centroid + scale * m.dj;
  Both r;
  r.exact = geometry::overlap_from_edge(Pi, Pj, Ri, Rj, 1e-300, static_cast<std::size_t>(p.cert.j0));
  r.model = physics::shared_edge_overlap(Pi[p.chain.a[1]], Pi[p.chain.a[2]], Pj[p.chain.b[1]], Pj[p.chain.b[2]],
                                         scale * (m.phi_i - m.phi_j), p.rest, 1e-300);
  physics::ContactBody bi = m.vi, bj = m.vj;
  bi.R = Ri;
  bj.R = Rj;
  const physics::ContactParams cp{1.0, 0.1, 0.1, 0.3, 0.5};
  if (r.exact.valid) r.f_exact = physics::contact_force<true, true>(r.exact, bi, bj, cp);
  if (r.model.status == physics::SliverStatus::contact)
    r.f_model = physics::contact_force<true, true>(r.model.overlap, bi, bj, cp);
  return r;
}

model::Specimen specimen() {
  auto def = scene::parse_scene("", "test", {"specimen.length=16", "specimen.height=8", "specimen.seed=4",
                                             "plates.side=2", "plates.support_inset=1"});
  return model::build_specimen(def);
}

}  // namespace

// Random relative motions of every certified pair of a real tessellation, each at the scales
// λ, λ/2, λ/4 (the rates too): the model's errors against the exact clipping, summed over the
// pairs, must fall ≥ 4× per halving (second order). The area, force and torques are third order
// (the strip taken level in the end regions: ~ slope × extent², 8× per halving; asserted ≥ 6×,
// which a second-order error, 4×, fails); the centroid is second order (4×).
TEST(SharedEdge, AgreesWithTheClippingToSecondOrder) {
  const auto sp = specimen();
  const auto pairs = certified_pairs(sp);
  ASSERT_GT(pairs.size(), sp.beams.size() * 8 / 10);
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  constexpr int kScales = 3;
  const double lambda[kScales] = {4e-3, 2e-3, 1e-3};
  double e_area[kScales] = {}, e_cent[kScales] = {}, e_force[kScales] = {}, e_torque[kScales] = {};
  double area_sum[kScales] = {};
  int used = 0, skipped = 0;
  for (const Pair& p : pairs) {
    for (int trial = 0; trial < 6; ++trial) {
      Motion m{{u(rng), u(rng)}, {u(rng), u(rng)}, u(rng), u(rng), {}, {}};
      const double vel[6] = {u(rng), u(rng), u(rng), u(rng), u(rng), u(rng)};
      Both r[kScales];
      bool ok = true;
      for (int k = 0; k < kScales; ++k) {
        // The rates of the relative motion scale with it (a vibration of amplitude λ).
        m.vi = {{0.0, 0.0}, {lambda[k] * vel[0], lambda[k] * vel[1]}, lambda[k] * vel[2], 1.0};
        m.vj = {{0.0, 0.0}, {lambda[k] * vel[3], lambda[k] * vel[4]}, lambda[k] * vel[5], 1.2};
        r[k] = evaluate(sp, p, m, lambda[k]);
        // Only motions in overlap at every scale, the model applying at every scale.
        ok = ok && r[k].exact.valid && r[k].model.status == physics::SliverStatus::contact &&
             r[k].exact.area > 1e-3 * lambda[k] * p.rest.w;
      }
      if (!ok) {
        ++skipped;
        continue;
      }
      ++used;
      for (int k = 0; k < kScales; ++k) {
        e_area[k] += std::abs(r[k].model.overlap.area - r[k].exact.area);
        area_sum[k] += r[k].exact.area;
        e_cent[k] += (r[k].model.overlap.centroid - r[k].exact.centroid).norm();
        e_force[k] += (r[k].f_model.f_j - r[k].f_exact.f_j).norm();
        e_torque[k] += std::abs(r[k].f_model.tau_i - r[k].f_exact.tau_i) + std::abs(r[k].f_model.tau_j - r[k].f_exact.tau_j);
      }
    }
  }
  ASSERT_GT(used, 300) << skipped << " skipped";
  for (int k = 0; k + 1 < kScales; ++k) {
    std::printf("lambda %.0e -> %.0e: area %.3g (rel %.2e), centroid %.3g, force %.3g, torque %.3g\n", lambda[k],
                lambda[k + 1], e_area[k] / e_area[k + 1], e_area[k] / area_sum[k], e_cent[k] / e_cent[k + 1],
                e_force[k] / e_force[k + 1], e_torque[k] / e_torque[k + 1]);
    EXPECT_GE(e_area[k] / e_area[k + 1], 6.0);  // third order: 8
    EXPECT_GE(e_cent[k] / e_cent[k + 1], 4.0);
    EXPECT_GE(e_force[k] / e_force[k + 1], 6.0);  // third order: 8
    EXPECT_GE(e_torque[k] / e_torque[k + 1], 6.0);
  }
  std::printf("used %d motions, skipped %d; relative area error at lambda = %g: %.2e\n", used, skipped, lambda[0],
              e_area[0] / area_sum[0]);
}

namespace {

/// The frame of P_i's shared edge now: origin A1, s along A1 → A2, y into P_i.
struct Frame {
  Vec2 o, e, m;
  [[nodiscard]] Vec2 of(const Vec2& x) const { return {e.dot(x - o), m.dot(x - o)}; }
};

/// j moved rigidly against a resting i by u along the edge and h into i (no rotation).
struct Slip {
  std::vector<Vec2> Pi, Pj;
  Frame f;
  physics::Sliver model;
  std::vector<Vec2> exact;  // the overlap polygon by clipping
};

Slip slip(const model::Specimen& sp, const Pair& p, double u, double h) {
  Slip r;
  r.Pi = sp.initial_polygon(p.b->i);
  const Vec2 A1 = r.Pi[p.chain.a[1]], A2 = r.Pi[p.chain.a[2]];
  const Vec2 e = (A2 - A1) / (A2 - A1).norm(), m(-e.y(), e.x());
  r.f = {A1, e, m};
  r.Pj = moved(sp, p.b->j, u * e + h * m, 0.0);
  r.model = physics::shared_edge_overlap(A1, A2, r.Pj[p.chain.b[1]], r.Pj[p.chain.b[2]], 0.0, p.rest, 1e-300);
  std::vector<Vec2> scratch;
  geometry::clip_convex(r.Pi, r.Pj, r.exact, scratch);
  return r;
}

/// The criterion of the extent fallback measured on the exact overlap polygon: each end of the
/// sliver (its vertices in the half nearer that end) within a quarter of the sliver's length of
/// the edge's end point (s = 0 and s = w).
bool ends_within(const Slip& r, double w) {
  double lo = 1e300, hi = -1e300;
  for (const Vec2& v : r.exact) {
    const Vec2 q = r.f.of(v);
    lo = std::min(lo, q.x());
    hi = std::max(hi, q.x());
  }
  // No relative rotation: the sliver spans the whole edge, its length is w.
  const double mid = 0.5 * (lo + hi);
  double e1 = 0.0, e2 = 0.0;
  for (const Vec2& v : r.exact) {
    const Vec2 q = r.f.of(v);
    if (q.x() < mid) e1 = std::max(e1, std::abs(q.x()));
    else e2 = std::max(e2, std::abs(q.x() - w));
  }
  return e1 <= 0.25 * w && e2 <= 0.25 * w;
}

}  // namespace

// Without relative rotation the strip is level and the model has no approximation left: the
// same area and centroid as the clipping to round-off, for any slip and compression it takes.
TEST(SharedEdge, ExactWithoutRelativeRotation) {
  const auto sp = specimen();
  const auto pairs = certified_pairs(sp);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int n = 0;
  for (const Pair& p : pairs) {
    const double w = p.rest.w;
    const Slip r = slip(sp, p, 0.05 * w * u(rng), 0.3 * p.rest.h_max * (1.0 + u(rng)) + 1e-6);
    if (r.model.status != physics::SliverStatus::contact) continue;
    const geometry::Overlap ex = geometry::overlap_from_edge(r.Pi, r.Pj, sp.grains[p.b->i].centroid,
                                                             sp.grains[p.b->j].centroid, 1e-300,
                                                             static_cast<std::size_t>(p.cert.j0));
    ASSERT_TRUE(ex.valid);
    ++n;
    ASSERT_NEAR(r.model.overlap.area, ex.area, 1e-12 * std::max(1.0, ex.area)) << "beam of grains " << p.b->i << ", " << p.b->j;
    ASSERT_LT((r.model.overlap.centroid - ex.centroid).norm(), 1e-9);
  }
  EXPECT_GT(n, static_cast<int>(pairs.size() / 2));
}

// The fallbacks at their bounds: the rotation bound |Δ| ≤ κ to the last bits; the extent bound
// where the exact overlap polygon's ends pass a quarter of the sliver's length from the edge's end
// points (a slip, found by bisection in both); the thickness bound at h = h_max.
TEST(SharedEdge, FallsBackExactlyAtItsBounds) {
  const auto sp = specimen();
  const auto pairs = certified_pairs(sp);
  int rot_flips = 0, ext_flips = 0, thick_flips = 0;
  for (const Pair& p : pairs) {
    const auto Pi = sp.initial_polygon(p.b->i), Pj = sp.initial_polygon(p.b->j);
    const Vec2 A1 = Pi[p.chain.a[1]], A2 = Pi[p.chain.a[2]];
    // Rotation: only the flag of the rotation rule, at κ (1 ∓ 1e-12), on the rest geometry.
    for (const double sign : {1.0, -1.0}) {
      const auto below = physics::shared_edge_overlap(A1, A2, Pj[p.chain.b[1]], Pj[p.chain.b[2]],
                                                      sign * p.rest.kappa * (1.0 - 1e-12), p.rest, 1e-300);
      const auto above = physics::shared_edge_overlap(A1, A2, Pj[p.chain.b[1]], Pj[p.chain.b[2]],
                                                      sign * p.rest.kappa * (1.0 + 1e-12), p.rest, 1e-300);
      ASSERT_FALSE(below.rotation);
      ASSERT_NE(below.status, physics::SliverStatus::fallback);
      ASSERT_TRUE(above.rotation);
      ASSERT_EQ(above.status, physics::SliverStatus::fallback);
      ++rot_flips;
    }
    const double w = p.rest.w, h = 0.2 * p.rest.h_max;
    // Extent: slip u in each direction; the model's flip and the exact polygon's flip.
    for (const double dir : {1.0, -1.0}) {
      auto model_ok = [&](double s) { return slip(sp, p, dir * s, h).model.status != physics::SliverStatus::fallback; };
      auto exact_ok = [&](double s) { return ends_within(slip(sp, p, dir * s, h), w); };
      if (!model_ok(0.0) || !exact_ok(0.0) || model_ok(0.9 * w) || exact_ok(0.9 * w)) continue;
      double lo_m = 0.0, hi_m = 0.9 * w, lo_e = 0.0, hi_e = 0.9 * w;
      for (int it = 0; it < 60; ++it) {
        const double mm = 0.5 * (lo_m + hi_m), me = 0.5 * (lo_e + hi_e);
        (model_ok(mm) ? lo_m : hi_m) = mm;
        (exact_ok(me) ? lo_e : hi_e) = me;
      }
      ASSERT_NEAR(lo_m, lo_e, 1e-9 * w) << "slip at which the extent fallback sets in, grains " << p.b->i << ", " << p.b->j;
      ++ext_flips;
    }
    // Thickness: pure compression just below and just above h_max.
    const Slip below = slip(sp, p, 0.0, p.rest.h_max * (1.0 - 1e-9));
    const Slip above = slip(sp, p, 0.0, p.rest.h_max * (1.0 + 1e-9));
    if (below.model.status == physics::SliverStatus::fallback) continue;  // the extent bound came first
    ASSERT_EQ(above.model.status, physics::SliverStatus::fallback);
    ASSERT_FALSE(above.model.rotation);
    ++thick_flips;
  }
  std::printf("flips checked: rotation %d, extent %d, thickness %d of %zu pairs\n", rot_flips, ext_flips, thick_flips,
              pairs.size());
  EXPECT_GT(ext_flips, static_cast<int>(pairs.size()));
  EXPECT_GT(thick_flips, static_cast<int>(pairs.size() / 4));
}

namespace {

/// One random state of all grains of sp, as the batch tests drive it: small rigid motions and
/// velocities (in that order from the seeded stream, per grain), every turn_every-th grain
/// (from grain 0; 0 = none) also turned by a whole turn, and the vertices at that state.
struct GrainState {
  std::vector<double> pos, vel, verts;
  std::vector<std::uint32_t> first;  ///< each grain's first vertex in verts
};
GrainState random_state(const model::Specimen& sp, std::uint64_t seed, std::size_t turn_every = 0) {
  const std::size_t ng = sp.grains.size();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  GrainState st{std::vector<double>(3 * ng), std::vector<double>(3 * ng), {}, std::vector<std::uint32_t>(ng)};
  auto& [pos, vel, verts, first] = st;
  for (std::size_t g = 0; g < ng; ++g) {
    pos[3 * g] = sp.grains[g].centroid.x() + 3e-3 * u(rng);
    pos[3 * g + 1] = sp.grains[g].centroid.y() + 3e-3 * u(rng);
    pos[3 * g + 2] = 3e-3 * u(rng) + (turn_every > 0 && g % turn_every == 0 ? 2.0 * 3.141592653589793 : 0.0);
    for (int k = 0; k < 3; ++k) vel[3 * g + static_cast<std::size_t>(k)] = 1e-2 * u(rng);
  }
  for (std::size_t g = 0; g < ng; ++g) {
    first[g] = static_cast<std::uint32_t>(verts.size() / 2);
    const double c = std::cos(pos[3 * g + 2]), s = std::sin(pos[3 * g + 2]);
    for (const Vec2& l : sp.local_vertices(g)) {
      verts.push_back(pos[3 * g] + c * l.x() - s * l.y());
      verts.push_back(pos[3 * g + 1] + s * l.x() + c * l.y());
    }
  }
  return st;
}

/// Adds pair p as entry k of batch, its four shared-edge vertices taken from st's vertex array.
void add_pair(physics::SliverBatch& batch, std::uint32_t k, const Pair& p, const GrainState& st,
              const model::Specimen& sp, const physics::ContactParams& cp) {
  const auto& first = st.first;
  const std::uint32_t v[4] = {first[p.b->i] + p.chain.a[1], first[p.b->i] + p.chain.a[2], first[p.b->j] + p.chain.b[1],
                              first[p.b->j] + p.chain.b[2]};
  batch.add(k, p.b->i, p.b->j, v, physics::damping_scale(sp.grains[p.b->i].mass, sp.grains[p.b->j].mass, cp), p.rest);
}

}  // namespace

// The World's batch (physics/shared_edge_batch.inc) against the scalar function the tests above
// check: on random motions of every certified pair, the scalar, AVX2 and AVX-512 forms give the
// same bits (pushes, statuses, sums), and their pushes are contact_force's at shared_edge_overlap's
// sliver to round-off (the two evaluate the same force law in a different order of operations).
TEST(SharedEdge, TheBatchFormsAgreeBitForBitAndWithTheScalarModel) {
  const auto sp = specimen();
  const auto pairs = certified_pairs(sp);
  const GrainState st = random_state(sp, 99);
  const auto& [pos, vel, verts, first] = st;
  const physics::ContactParams cp{1.0, 0.1, 0.1, 0.3, 0.5};
  physics::SliverBatch batch;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const Pair& p = pairs[k];
    add_pair(batch, static_cast<std::uint32_t>(k), p, st, sp, cp);
  }
  batch.pack();
  const std::size_t n = batch.size();
  struct Out {
    std::vector<physics::Push> push;
    std::vector<std::uint8_t> status;
    physics::SliverRun run;
  };
  auto run = [&](int form) {
    Out o{std::vector<physics::Push>(n, physics::Push{7.0, 7.0, {7.0, 7.0}}), std::vector<std::uint8_t>(n, 9), {}};
    o.run = physics::SliverRun{pos.data(), vel.data(), verts.data(), o.push.data(), o.status.data()};
    // Two calls, as the World makes one per tile: the sums go on in entry order.
    const std::size_t mid = n / 3;
    for (const auto& [b, e] : {std::pair{std::size_t{0}, mid}, std::pair{mid, n}}) {
      if (form == 0) physics::sliver_batch_scalar<true, true>(batch, b, e, cp, 1e-10, o.run);
      if (form == 1) physics::sliver_batch_avx2<true, true>(batch, b, e, cp, 1e-10, o.run);
      if (form == 2) physics::sliver_batch_avx512<true, true>(batch, b, e, cp, 1e-10, o.run);
    }
    return o;
  };
  const Out ref = run(0);
  int contacts = 0, fallbacks = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Pair& p = pairs[k];
    const auto* V = reinterpret_cast<const Vec2*>(verts.data());
    const physics::Sliver sl = physics::shared_edge_overlap(V[first[p.b->i] + p.chain.a[1]], V[first[p.b->i] + p.chain.a[2]],
                                                            V[first[p.b->j] + p.chain.b[1]], V[first[p.b->j] + p.chain.b[2]],
                                                            pos[3 * p.b->i + 2] - pos[3 * p.b->j + 2], p.rest, 1e-10);
    const auto code = ref.status[k];
    ASSERT_EQ(code == physics::kSliverContact, sl.status == physics::SliverStatus::contact) << k;
    ASSERT_EQ(code >= physics::kSliverFallback, sl.status == physics::SliverStatus::fallback) << k;
    if (code >= physics::kSliverFallback) ++fallbacks;
    if (code != physics::kSliverContact) {
      ASSERT_EQ(ref.push[k].fx, 0.0);
      ASSERT_EQ(ref.push[k].m[1], 0.0);
      continue;
    }
    ++contacts;
    const std::uint32_t i = p.b->i, j = p.b->j;
    const physics::ContactBody bi{{pos[3 * i], pos[3 * i + 1]}, {vel[3 * i], vel[3 * i + 1]}, vel[3 * i + 2], sp.grains[i].mass};
    const physics::ContactBody bj{{pos[3 * j], pos[3 * j + 1]}, {vel[3 * j], vel[3 * j + 1]}, vel[3 * j + 2], sp.grains[j].mass};
    const auto f = physics::contact_force<true, true>(sl.overlap, bi, bj, cp);
    const double scale = 1e-12 * (f.f_j.norm() + 1e-300);
    ASSERT_NEAR(ref.push[k].fx, f.f_j.x(), scale) << k;
    ASSERT_NEAR(ref.push[k].fy, f.f_j.y(), scale) << k;
    ASSERT_NEAR(ref.push[k].m[0], f.tau_i, 1e2 * scale) << k;
    ASSERT_NEAR(ref.push[k].m[1], f.tau_j, 1e2 * scale) << k;
  }
  EXPECT_GT(contacts, static_cast<int>(n / 4));
  EXPECT_EQ(ref.run.contacts, static_cast<std::uint64_t>(contacts));
  std::printf("%zu pairs: %d in contact, %d fallbacks\n", n, contacts, fallbacks);
  for (const int form : {1, 2}) {
    if (form == 1 && !physics::have_avx2()) continue;
    if (form == 2 && !physics::have_avx512()) continue;
    const Out o = run(form);
    for (std::size_t k = 0; k < n; ++k) {
      ASSERT_EQ(o.status[k], ref.status[k]) << "form " << form << " entry " << k;
      ASSERT_EQ(std::memcmp(&o.push[k], &ref.push[k], sizeof(physics::Push)), 0) << "form " << form << " entry " << k;
    }
    ASSERT_EQ(std::memcmp(&o.run.pe, &ref.run.pe, sizeof(double)), 0) << form;
    ASSERT_EQ(std::memcmp(&o.run.pd, &ref.run.pd, sizeof(double)), 0) << form;
    ASSERT_EQ(o.run.max_area, ref.run.max_area) << form;
    ASSERT_EQ(o.run.contacts, ref.run.contacts) << form;
  }
}

// The folded form (the pair's beam and sliver from one gather, one push to the beam's place):
// scalar, AVX2 and AVX-512 give the same bits, and each push is the beam law's (beam_force_e0)
// plus the unfolded batch's sliver push, the statuses and contact sums the unfolded batch's.
// Every fifth grain is turned by a whole turn: its beams need the angle wrap (the lanes that take
// the scalar law) and its slivers fall back by the rotation bound.
TEST(SharedEdge, TheFoldedFormsAgreeBitForBitAndWithBeamPlusSliver) {
  const auto sp = specimen();
  const auto pairs = certified_pairs(sp);
  const GrainState st = random_state(sp, 7, 5);
  const auto& [pos, vel, verts, first] = st;
  const physics::ContactParams cp{1.0, 0.1, 0.1, 0.3, 0.5};
  physics::SliverBatch batch;
  const std::size_t n = pairs.size();
  // The beams in reverse entry order, so that the entry → beam place map is not the identity.
  std::vector<physics::BeamSlot> beams(n);
  std::vector<std::uint32_t> place(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Pair& p = pairs[k];
    add_pair(batch, static_cast<std::uint32_t>(k), p, st, sp, cp);
    place[k] = static_cast<std::uint32_t>(n - 1 - k);
    const double w = p.b->width;
    beams[place[k]] = physics::BeamSlot{p.b->i, p.b->j, physics::BeamRest{p.b->l0, p.b->angle0, 50.0 * w, 50.0 * w * w * w / 12.0},
                                        Vec2(std::cos(p.b->angle0), std::sin(p.b->angle0))};
  }
  batch.pack();
  physics::BeamLanes lanes;
  lanes.assign(beams);
  struct Out {
    std::vector<physics::Push> push, beam_push;
    std::vector<std::uint8_t> status;
    physics::SliverRun run;
  };
  const double eta = 0.7;
  auto run = [&](int form, bool folded) {
    Out o{std::vector<physics::Push>(n, physics::Push{7.0, 7.0, {7.0, 7.0}}), std::vector<physics::Push>(n, physics::Push{7.0, 7.0, {7.0, 7.0}}),
          std::vector<std::uint8_t>(n, 9), {}};
    o.run = physics::SliverRun{pos.data(), vel.data(), verts.data(), o.push.data(), o.status.data()};
    o.run.beams = beams.data();
    o.run.beam_push = o.beam_push.data();
    o.run.eta = eta;
    if (folded) batch.fold(place, lanes); else batch.unfold();
    const std::size_t mid = n / 3;
    for (const auto& [b, e] : {std::pair{std::size_t{0}, mid}, std::pair{mid, n}}) {
      if (!folded) physics::sliver_batch_scalar<true, true>(batch, b, e, cp, 1e-10, o.run);
      else if (form == 0) physics::folded_batch_scalar<true, true, true>(batch, b, e, cp, 1e-10, o.run);
      else if (form == 1) physics::folded_batch_avx2<true, true, true>(batch, b, e, cp, 1e-10, o.run);
      else physics::folded_batch_avx512<true, true, true>(batch, b, e, cp, 1e-10, o.run);
    }
    return o;
  };
  const Out apart = run(0, false), ref = run(0, true);
  ASSERT_TRUE(batch.folded());
  double usum = 0.0, psum = 0.0;
  int wrapped = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const physics::BeamSlot& bs = beams[place[k]];
    const std::uint32_t i = bs.i, j = bs.j;
    const physics::BeamRates rates{{vel[3 * i], vel[3 * i + 1]}, {vel[3 * j], vel[3 * j + 1]}, vel[3 * i + 2], vel[3 * j + 2], eta};
    const physics::BeamResult r = physics::beam_force_e0<true>({pos[3 * i], pos[3 * i + 1]}, {pos[3 * j], pos[3 * j + 1]},
                                                               pos[3 * i + 2], pos[3 * j + 2], bs.rest, bs.e0, rates);
    wrapped += std::abs(pos[3 * i + 2] - r.theta1) > 1.0 || std::abs(pos[3 * j + 2] - r.theta2) > 1.0;
    usum += r.energy;
    psum += r.power;
    const physics::Push& q = ref.beam_push[place[k]];
    const physics::Push& s = apart.push[k];
    ASSERT_EQ(ref.status[k], apart.status[k]) << k;
    ASSERT_EQ(q.fx, r.f_j.x() + s.fx) << k;
    ASSERT_EQ(q.fy, r.f_j.y() + s.fy) << k;
    ASSERT_EQ(q.m[0], r.m_i + s.m[0]) << k;
    ASSERT_EQ(q.m[1], r.m_j + s.m[1]) << k;
    ASSERT_EQ(ref.push[k].fx, 7.0) << k << ": the folded form writes no pair push";
  }
  EXPECT_GT(wrapped, static_cast<int>(n / 10));
  EXPECT_EQ(ref.run.u, usum);
  EXPECT_EQ(ref.run.pb, psum);
  EXPECT_GT(ref.run.pb, 0.0);
  ASSERT_EQ(std::memcmp(&ref.run.pe, &apart.run.pe, sizeof(double)), 0);
  ASSERT_EQ(std::memcmp(&ref.run.pd, &apart.run.pd, sizeof(double)), 0);
  EXPECT_EQ(ref.run.contacts, apart.run.contacts);
  EXPECT_GT(ref.run.contacts, n / 4);
  for (const int form : {1, 2}) {
    if (form == 1 && !physics::have_avx2()) continue;
    if (form == 2 && !physics::have_avx512()) continue;
    const Out o = run(form, true);
    for (std::size_t k = 0; k < n; ++k) {
      ASSERT_EQ(o.status[k], ref.status[k]) << "form " << form << " entry " << k;
      ASSERT_EQ(std::memcmp(&o.beam_push[k], &ref.beam_push[k], sizeof(physics::Push)), 0) << "form " << form << " place " << k;
    }
    for (const auto& [a, b] : {std::pair{&o.run.pe, &ref.run.pe}, std::pair{&o.run.pd, &ref.run.pd},
                              std::pair{&o.run.u, &ref.run.u}, std::pair{&o.run.pb, &ref.run.pb}})
      ASSERT_EQ(std::memcmp(a, b, sizeof(double)), 0) << form;
    ASSERT_EQ(o.run.max_area, ref.run.max_area) << form;
    ASSERT_EQ(o.run.contacts, ref.run.contacts) << form;
  }
}
