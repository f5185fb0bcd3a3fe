#include "physics/beam_batch.hpp"

#include <immintrin.h>

#include <numbers>

namespace crackle::physics {

void BeamLanes::assign(const std::vector<BeamSlot>& slots) {
  const std::size_t m = slots.size();
  for (auto* v : {&i, &j}) v->resize(m);
  for (auto* v : {&l0, &EA, &k, &half_EA_l0, &EA_l0, &e0x, &e0y}) v->resize(m);
  for (std::size_t s = 0; s < m; ++s) {
    const BeamSlot& b = slots[s];
    i[s] = b.i;
    j[s] = b.j;
    l0[s] = b.rest.l0;
    EA[s] = b.rest.EA;
    // The products beam_force_e0 forms first in its expressions, so the same bits.
    k[s] = b.rest.EI / b.rest.l0;
    half_EA_l0[s] = 0.5 * b.rest.EA * b.rest.l0;
    EA_l0[s] = b.rest.EA * b.rest.l0;
    e0x[s] = b.e0.x();
    e0y[s] = b.e0.y();
  }
}

template <bool KV>
void beam_batch_scalar(const BeamBatch& b, std::size_t begin, std::size_t end, double& u, double& p) {
  const double* pos = b.pos;
  const double* vel = b.vel;
  for (std::size_t s = begin; s < end; ++s) {
    const BeamSlot& bs = b.slot[s];
    const std::uint32_t i = bs.i, j = bs.j;
    const Vec2 xi{pos[3 * i], pos[3 * i + 1]}, xj{pos[3 * j], pos[3 * j + 1]};
    BeamResult r;
    if constexpr (KV) {
      const BeamRates rates{{vel[3 * i], vel[3 * i + 1]}, {vel[3 * j], vel[3 * j + 1]}, vel[3 * i + 2], vel[3 * j + 2],
                            b.eta};
      r = beam_force_e0<true>(xi, xj, pos[3 * i + 2], pos[3 * j + 2], bs.rest, bs.e0, rates);
    } else {
      r = beam_force_e0<false>(xi, xj, pos[3 * i + 2], pos[3 * j + 2], bs.rest, bs.e0);
    }
    b.push[s] = Push{r.f_j.x(), r.f_j.y(), {r.m_i, r.m_j}};
    u += r.energy;
    p += r.power;
  }
}

template void beam_batch_scalar<true>(const BeamBatch&, std::size_t, std::size_t, double&, double&);
template void beam_batch_scalar<false>(const BeamBatch&, std::size_t, std::size_t, double&, double&);

void sum_pushes(const Push* store, const std::uint32_t* codes, std::uint32_t begin, std::uint32_t end, double* out) {
  static constexpr double kSide[2] = {-1.0, 1.0};  // on i: −f; on j: f
  double fx = 0.0, fy = 0.0, m = 0.0;
  for (std::uint32_t e = begin; e < end; ++e) {
    const std::uint32_t code = codes[e], side = code & 1u;
    const Push& q = store[code >> 1];
    fx += kSide[side] * q.fx;
    fy += kSide[side] * q.fy;
    m += q.m[side];
  }
  out[0] = fx;
  out[1] = fy;
  out[2] = m;
}

bool have_avx2() { return __builtin_cpu_supports("avx2") != 0; }
bool have_avx512() {
  return __builtin_cpu_supports("avx512f") != 0 && __builtin_cpu_supports("avx512dq") != 0;
}

// Everything below is compiled for AVX2 (lambdas included, which a function attribute would not
// reach) and is only called when have_avx2().
#pragma GCC push_options
#pragma GCC target("avx2")

namespace {

// (Helpers as functions, not lambdas: a lambda does not inherit the target pragma.)
inline __m256d c(double v) { return _mm256_set1_pd(v); }
inline __m256d mul(__m256d a, __m256d b) { return _mm256_mul_pd(a, b); }
inline __m256d add(__m256d a, __m256d b) { return _mm256_add_pd(a, b); }
inline __m256d sub(__m256d a, __m256d b) { return _mm256_sub_pd(a, b); }
/// Component `comp` of grains g0 … g3 in an array with 3 values per grain.
inline __m256d gather(const double* a, std::size_t comp, std::uint32_t g0, std::uint32_t g1, std::uint32_t g2,
                      std::uint32_t g3) {
  return _mm256_setr_pd(a[3 * g0 + comp], a[3 * g1 + comp], a[3 * g2 + comp], a[3 * g3 + comp]);
}

// Lane by lane the operations of beam_force_e0 (and of chord_atan2's polynomial), in its order.
template <bool KV>
bool beam_group_avx2(const BeamBatch& b, std::size_t s, double* e_out, double* p_out) {
  const BeamLanes& L = *b.lanes;
  const double* pos = b.pos;
  const std::uint32_t i0 = L.i[s], i1 = L.i[s + 1], i2 = L.i[s + 2], i3 = L.i[s + 3];
  const std::uint32_t j0 = L.j[s], j1 = L.j[s + 1], j2 = L.j[s + 2], j3 = L.j[s + 3];
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256d dx = _mm256_sub_pd(gather(pos, 0, j0, j1, j2, j3), gather(pos, 0, i0, i1, i2, i3));
  const __m256d dy = _mm256_sub_pd(gather(pos, 1, j0, j1, j2, j3), gather(pos, 1, i0, i1, i2, i3));
  const __m256d l = _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)));
  const __m256d il = _mm256_div_pd(_mm256_set1_pd(1.0), l);
  const __m256d ex = _mm256_mul_pd(dx, il), ey = _mm256_mul_pd(dy, il);
  const __m256d e0x = _mm256_loadu_pd(L.e0x.data() + s), e0y = _mm256_loadu_pd(L.e0y.data() + s);
  const __m256d cy = _mm256_sub_pd(_mm256_mul_pd(e0x, dy), _mm256_mul_pd(e0y, dx));
  const __m256d cx = _mm256_add_pd(_mm256_mul_pd(e0x, dx), _mm256_mul_pd(e0y, dy));
  // chord_atan2's polynomial branch: x > 0 and |y| < 0.4375 x.
  __m256d ok = _mm256_and_pd(_mm256_cmp_pd(cx, _mm256_setzero_pd(), _CMP_GT_OQ),
                             _mm256_cmp_pd(_mm256_andnot_pd(sign, cy), _mm256_mul_pd(_mm256_set1_pd(0.4375), cx),
                                           _CMP_LT_OQ));
  const __m256d t = _mm256_div_pd(cy, cx);
  const __m256d z = _mm256_mul_pd(t, t), w = _mm256_mul_pd(z, z);
  // s1 = z (aT0 + w (aT2 + w (aT4 + w (aT6 + w (aT8 + w aT10))))),
  // s2 = w (aT1 + w (aT3 + w (aT5 + w (aT7 + w aT9)))), evaluated from the inside out.
  __m256d q1 = mul(w, c(1.62858201153657823623e-02));
  q1 = mul(w, add(c(4.97687799461593236017e-02), q1));
  q1 = mul(w, add(c(6.66107313738753120669e-02), q1));
  q1 = mul(w, add(c(9.09088713343650656196e-02), q1));
  q1 = mul(w, add(c(1.42857142725034663711e-01), q1));
  const __m256d s1 = mul(z, add(c(3.33333333333329318027e-01), q1));
  __m256d q2 = mul(w, c(-3.65315727442169155270e-02));
  q2 = mul(w, add(c(-5.83357013379057348645e-02), q2));
  q2 = mul(w, add(c(-7.69187620504482999495e-02), q2));
  q2 = mul(w, add(c(-1.11111104054623557880e-01), q2));
  const __m256d s2 = mul(w, add(c(-1.99999999998764832476e-01), q2));
  const __m256d beta = sub(t, mul(t, add(s1, s2)));
  const __m256d l0 = _mm256_loadu_pd(L.l0.data() + s);
  const __m256d eps = _mm256_div_pd(sub(l, l0), l0);
  __m256d t1 = sub(gather(pos, 2, i0, i1, i2, i3), beta);
  __m256d t2 = sub(gather(pos, 2, j0, j1, j2, j3), beta);
  // wrap_angle leaves a in (-π, π] unchanged.
  const __m256d pi = c(std::numbers::pi), mpi = c(-std::numbers::pi);
  ok = _mm256_and_pd(ok, _mm256_and_pd(_mm256_cmp_pd(t1, pi, _CMP_LE_OQ), _mm256_cmp_pd(t1, mpi, _CMP_GT_OQ)));
  ok = _mm256_and_pd(ok, _mm256_and_pd(_mm256_cmp_pd(t2, pi, _CMP_LE_OQ), _mm256_cmp_pd(t2, mpi, _CMP_GT_OQ)));
  if (_mm256_movemask_pd(ok) != 0xF) return false;
  const __m256d k = _mm256_loadu_pd(L.k.data() + s);
  const __m256d energy =
      add(mul(mul(_mm256_loadu_pd(L.half_EA_l0.data() + s), eps), eps),
          mul(mul(c(2.0), k), add(add(mul(t1, t1), mul(t1, t2)), mul(t2, t2))));
  __m256d e = eps;
  if constexpr (KV) {
    const double* vel = b.vel;
    const __m256d dvx = sub(gather(vel, 0, j0, j1, j2, j3), gather(vel, 0, i0, i1, i2, i3));
    const __m256d dvy = sub(gather(vel, 1, j0, j1, j2, j3), gather(vel, 1, i0, i1, i2, i3));
    const __m256d eps_dot = _mm256_div_pd(add(mul(ex, dvx), mul(ey, dvy)), l0);
    const __m256d beta_dot = mul(sub(mul(ex, dvy), mul(ey, dvx)), il);
    const __m256d t1_dot = sub(gather(vel, 2, i0, i1, i2, i3), beta_dot);
    const __m256d t2_dot = sub(gather(vel, 2, j0, j1, j2, j3), beta_dot);
    const __m256d eta = c(b.eta);
    e = add(e, mul(eta, eps_dot));
    t1 = add(t1, mul(eta, t1_dot));
    t2 = add(t2, mul(eta, t2_dot));
    const __m256d power =
        mul(eta, add(mul(mul(_mm256_loadu_pd(L.EA_l0.data() + s), eps_dot), eps_dot),
                     mul(mul(c(4.0), k), add(add(mul(t1_dot, t1_dot), mul(t1_dot, t2_dot)), mul(t2_dot, t2_dot)))));
    _mm256_storeu_pd(p_out, power);
  }
  const __m256d N = mul(_mm256_loadu_pd(L.EA.data() + s), e);
  const __m256d Q = mul(mul(mul(c(6.0), k), add(t1, t2)), il);
  const __m256d mk = _mm256_xor_pd(k, sign);
  const __m256d mi = mul(mk, add(mul(c(4.0), t1), mul(c(2.0), t2)));
  const __m256d mj = mul(mk, add(mul(c(2.0), t1), mul(c(4.0), t2)));
  const __m256d fjx = sub(mul(_mm256_xor_pd(Q, sign), ey), mul(N, ex));
  const __m256d fjy = sub(mul(Q, ex), mul(N, ey));
  // The four pushes (fx, fy, m_i, m_j) by a 4 × 4 transpose, one store each.
  const __m256d f02 = _mm256_unpacklo_pd(fjx, fjy), f13 = _mm256_unpackhi_pd(fjx, fjy);  // lanes 0, 2 / 1, 3
  const __m256d m02 = _mm256_unpacklo_pd(mi, mj), m13 = _mm256_unpackhi_pd(mi, mj);
  double* out = &b.push[s].fx;
  _mm256_storeu_pd(out, _mm256_permute2f128_pd(f02, m02, 0x20));
  _mm256_storeu_pd(out + 4, _mm256_permute2f128_pd(f13, m13, 0x20));
  _mm256_storeu_pd(out + 8, _mm256_permute2f128_pd(f02, m02, 0x31));
  _mm256_storeu_pd(out + 12, _mm256_permute2f128_pd(f13, m13, 0x31));
  _mm256_storeu_pd(e_out, energy);
  return true;
}

}  // namespace

template <bool KV>
void beam_batch_avx2(const BeamBatch& b, std::size_t begin, std::size_t end, double& u, double& p) {
  std::size_t s = begin;
  for (; s + 4 <= end; s += 4) {
    double e[4], pw[4] = {0.0, 0.0, 0.0, 0.0};
    if (!beam_group_avx2<KV>(b, s, e, pw)) {
      beam_batch_scalar<KV>(b, s, s + 4, u, p);
      continue;
    }
    // In slot order, as the scalar loop adds them (p += 0 without damping, as it does).
    for (std::size_t q = 0; q < 4; ++q) {
      u += e[q];
      p += pw[q];
    }
  }
  beam_batch_scalar<KV>(b, s, end, u, p);
}

void sum_pushes_avx2(const Push* store, const std::uint32_t* codes, std::uint32_t begin, std::uint32_t end,
                     double* out) {
  // Lanes (fx, fy, m, ·): as the grain's i the push times (−1, −1, 1, 0); as its j, with its
  // moments swapped, times (1, 1, 1, 0). ±1 × x is ±x exactly, so each lane is the scalar sum.
  alignas(32) static constexpr double kScale[2][4] = {{-1.0, -1.0, 1.0, 0.0}, {1.0, 1.0, 1.0, 0.0}};
  // vpermilpd picks within each 128-bit half by bit 1: (0, 2, 0, 2) keeps, (0, 2, 2, 0) swaps the upper pair.
  const __m256i swap[2] = {_mm256_setr_epi64x(0, 2, 0, 2), _mm256_setr_epi64x(0, 2, 2, 0)};
  __m256d acc = _mm256_setzero_pd();
  for (std::uint32_t e = begin; e < end; ++e) {
    const std::uint32_t code = codes[e], side = code & 1u;
    const __m256d q = _mm256_loadu_pd(&store[code >> 1].fx);
    acc = add(acc, mul(_mm256_permutevar_pd(q, swap[side]), _mm256_load_pd(kScale[side])));
  }
  alignas(32) double r[4];
  _mm256_store_pd(r, acc);
  out[0] = r[0];
  out[1] = r[1];
  out[2] = r[2];
}

template void beam_batch_avx2<true>(const BeamBatch&, std::size_t, std::size_t, double&, double&);
template void beam_batch_avx2<false>(const BeamBatch&, std::size_t, std::size_t, double&, double&);

#pragma GCC pop_options

}  // namespace crackle::physics
