// The beams phase's kernels (src/physics/beam_batch.hpp): the scalar batch is the beam law, and
// the AVX2 kernel gives the same pushes, energy and power bit for bit, on beams inside the
// polynomial range of chord_atan2 (all taken by the vector path) and on groups that need the
// library atan2 or an angle wrap (handed to the scalar law).
#include "physics/beam_batch.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <numbers>
#include <random>
#include <vector>

namespace {

using namespace crackle::physics;

struct Beams {
  std::vector<double> pos, vel;
  std::vector<BeamSlot> slots;
  BeamLanes lanes;
};

// n_beams beams on random grain pairs. Each beam's rest chord has a random length and direction;
// the grains are then displaced by up to `strain` of it, rotated by up to `turn`, with random
// velocities. Every `odd`-th beam (0: none) gets a chord turned by ~1 rad (outside the
// polynomial's range) or a grain angle near ±π (outside wrap_angle's identity range).
Beams make(std::size_t n_beams, double strain, double turn, std::size_t odd, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Beams st;
  const std::size_t n = 2 * n_beams;
  st.pos.assign(3 * n, 0.0);
  st.vel.resize(3 * n);
  for (auto& v : st.vel) v = 0.1 * u(rng);
  for (std::size_t b = 0; b < n_beams; ++b) {
    // Grains 2b and 2b + 1, listed in a shuffled order so that loads are not contiguous.
    const auto i = static_cast<std::uint32_t>((7 * b) % n_beams * 2), j = i + 1;
    const double l0 = 0.7 + 0.6 * (0.5 + 0.5 * u(rng));
    const double a0 = std::numbers::pi * u(rng);
    BeamSlot s{i, j, BeamRest{l0, a0, 1.0 + 0.5 * u(rng), 0.05 + 0.02 * u(rng)}, Vec2(std::cos(a0), std::sin(a0))};
    const double xi = 10.0 * u(rng), yi = 10.0 * u(rng);
    double chord = a0 + turn * u(rng);
    double phi_i = turn * u(rng), phi_j = turn * u(rng);
    if (odd != 0 && b % odd == 0) {
      if ((b / odd) % 2 == 0)
        chord = a0 + 1.0 + 0.2 * u(rng);
      else
        phi_i = std::numbers::pi - 1e-3 * (0.5 + 0.5 * u(rng)) + 0.02;  // wraps once β ≈ 0
    }
    const double l = l0 * (1.0 + strain * u(rng));
    st.pos[3 * i] = xi;
    st.pos[3 * i + 1] = yi;
    st.pos[3 * i + 2] = phi_i;
    st.pos[3 * j] = xi + l * std::cos(chord);
    st.pos[3 * j + 1] = yi + l * std::sin(chord);
    st.pos[3 * j + 2] = phi_j;
    st.slots.push_back(s);
  }
  st.lanes.assign(st.slots);
  return st;
}

struct Out {
  std::vector<Push> push;
  double u = 0.0, p = 0.0;
};

template <bool KV>
Out run(const Beams& st, bool avx2) {
  Out o;
  const std::size_t m = st.slots.size();
  o.push.assign(m, Push{1.0, 1.0, {1.0, 1.0}});
  const BeamBatch b{st.slots.data(), &st.lanes, st.pos.data(), st.vel.data(), 0.3, o.push.data()};
  if (avx2)
    beam_batch_avx2<KV>(b, 0, m, o.u, o.p);
  else
    beam_batch_scalar<KV>(b, 0, m, o.u, o.p);
  return o;
}

template <bool KV>
void expect_identical(const Beams& st) {
  const Out s = run<KV>(st, false), v = run<KV>(st, true);
  const std::size_t m = st.slots.size();
  std::size_t differ = 0;
  for (std::size_t q = 0; q < m; ++q)
    differ += std::memcmp(&s.push[q], &v.push[q], sizeof(Push)) != 0;
  EXPECT_EQ(differ, 0u) << "of " << m << " beams";
  EXPECT_EQ(std::memcmp(&s.u, &v.u, sizeof(double)), 0) << s.u << " vs " << v.u;
  EXPECT_EQ(std::memcmp(&s.p, &v.p, sizeof(double)), 0) << s.p << " vs " << v.p;
}

TEST(BeamBatch, ScalarBatchIsTheBeamLaw) {
  const Beams st = make(101, 0.01, 0.05, 5, 1);
  const Out o = run<true>(st, false);
  double u = 0.0, p = 0.0;
  for (std::size_t s = 0; s < st.slots.size(); ++s) {
    const BeamSlot& b = st.slots[s];
    const auto* x = st.pos.data();
    const auto* v = st.vel.data();
    const BeamRates rates{{v[3 * b.i], v[3 * b.i + 1]}, {v[3 * b.j], v[3 * b.j + 1]}, v[3 * b.i + 2], v[3 * b.j + 2], 0.3};
    const BeamResult r = beam_force_e0<true>({x[3 * b.i], x[3 * b.i + 1]}, {x[3 * b.j], x[3 * b.j + 1]}, x[3 * b.i + 2],
                                             x[3 * b.j + 2], b.rest, b.e0, rates);
    EXPECT_EQ(o.push[s].fx, r.f_j.x());
    EXPECT_EQ(o.push[s].fy, r.f_j.y());
    EXPECT_EQ(o.push[s].m[0], r.m_i);
    EXPECT_EQ(o.push[s].m[1], r.m_j);
    // A push holds the force on j only: the World sums -1 × f on i, which must be f_i exactly.
    const Vec2 minus_fj = -r.f_j;
    EXPECT_EQ(std::memcmp(r.f_i.data(), minus_fj.data(), sizeof(minus_fj)), 0);
    u += r.energy;
    p += r.power;
  }
  EXPECT_EQ(o.u, u);
  EXPECT_EQ(o.p, p);
  EXPECT_GT(p, 0.0);
}

TEST(BeamBatch, Avx2KernelMatchesScalarBitForBit) {
  if (!have_avx2()) GTEST_SKIP() << "this processor has no AVX2";
  // Loaded bar: strains and rotations of a bending test, every beam in the vector path
  // (m = 1003: 250 groups of four and a scalar tail of three).
  const Beams small = make(1003, 0.01, 0.05, 0, 2);
  expect_identical<true>(small);
  expect_identical<false>(small);
  // Large deformations near the polynomial's bound (|β| up to 0.4 rad, some lanes over 23.6°).
  const Beams large = make(1003, 0.2, 0.4, 0, 3);
  expect_identical<true>(large);
  expect_identical<false>(large);
  // Every 7th beam needs atan2 or a wrap: its group of four goes to the scalar law.
  const Beams mixed = make(1003, 0.05, 0.1, 7, 4);
  expect_identical<true>(mixed);
  expect_identical<false>(mixed);
}

TEST(BeamBatch, Avx2KernelHandlesRangesThatAreNotAlignedToFour) {
  if (!have_avx2()) GTEST_SKIP() << "this processor has no AVX2";
  const Beams st = make(37, 0.01, 0.05, 0, 5);
  for (std::size_t begin : {0u, 1u, 3u}) {
    Out s, v;
    const std::size_t m = st.slots.size();
    for (Out* o : {&s, &v}) {
      o->push.assign(m, Push{7.0, 7.0, {7.0, 7.0}});
    }
    const BeamBatch bs{st.slots.data(), &st.lanes, st.pos.data(), st.vel.data(), 0.3, s.push.data()};
    const BeamBatch bv{st.slots.data(), &st.lanes, st.pos.data(), st.vel.data(), 0.3, v.push.data()};
    beam_batch_scalar<true>(bs, begin, m - 2, s.u, s.p);
    beam_batch_avx2<true>(bv, begin, m - 2, v.u, v.p);
    EXPECT_EQ(std::memcmp(s.push.data(), v.push.data(), m * sizeof(Push)), 0) << "begin " << begin;
    EXPECT_EQ(s.u, v.u);
    EXPECT_EQ(s.p, v.p);
    // Slots outside the range are left alone.
    EXPECT_EQ(v.push[m - 1].fx, 7.0);
    if (begin > 0) {
      EXPECT_EQ(v.push[0].m[1], 7.0);
    }
  }
}


// The force sums: each code takes one push as the grain's i (−f, m[0]) or its j (f, m[1]). The
// reference sums separate pushes on i (−f stored) and on j in the same order, as the World did
// before pushes were shared; scalar and AVX2 forms must both give its bits.
TEST(SumPushes, SharedPushesSumLikeSeparateOnesInBothForms) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Push> store(500);
  for (Push& q : store) q = Push{u(rng), u(rng), {u(rng), u(rng)}};
  store[7] = Push{0.0, -0.0, {0.0, -0.0}};  // signed zeros: −1 × (+0) is −0, as stored before
  std::vector<std::uint32_t> codes;
  std::vector<std::uint32_t> start{0};
  for (int g = 0; g < 200; ++g) {
    const int k = static_cast<int>(rng() % 17);  // 0 … 16 pushes, empty lists included
    for (int e = 0; e < k; ++e) codes.push_back(static_cast<std::uint32_t>(rng() % (2 * store.size())));
    if (g == 3) codes.push_back(2 * 7), codes.push_back(2 * 7 + 1);
    start.push_back(static_cast<std::uint32_t>(codes.size()));
  }
  int compared = 0;
  for (std::size_t g = 0; g + 1 < start.size(); ++g) {
    double ref[3] = {0.0, 0.0, 0.0};
    for (std::uint32_t e = start[g]; e < start[g + 1]; ++e) {
      const Push& q = store[codes[e] >> 1];
      const bool on_j = (codes[e] & 1u) != 0;
      const double sep[3] = {on_j ? q.fx : -q.fx, on_j ? q.fy : -q.fy, on_j ? q.m[1] : q.m[0]};
      for (int c = 0; c < 3; ++c) ref[c] += sep[c];
    }
    double scalar[3], wide[3];
    sum_pushes(store.data(), codes.data(), start[g], start[g + 1], scalar);
    ASSERT_EQ(std::memcmp(scalar, ref, sizeof ref), 0) << "grain " << g;
    if (have_avx2()) {
      sum_pushes_avx2(store.data(), codes.data(), start[g], start[g + 1], wide);
      ASSERT_EQ(std::memcmp(wide, ref, sizeof ref), 0) << "grain " << g;
    }
    ++compared;
  }
  EXPECT_EQ(compared, 200);
}

}  // namespace
