#include "physics/shared_edge.hpp"

#include <immintrin.h>

namespace crackle::physics {

// The shared-edge batch with eight lanes: the source of shared_edge.cpp's scalar form, the same
// operations lane by lane, so the same bits. Compiled for AVX-512 (F, DQ) and only called when
// have_avx512().
#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq")

namespace {

// Eight lanes, one register per quantity.
namespace one {
using V = __m512d;
using M = __mmask8;
constexpr std::size_t kLanes = 8;

inline V loadu(const double* p) { return _mm512_loadu_pd(p); }
inline void store_lanes(double* p, V v) { _mm512_store_pd(p, v); }
inline V splat(double x) { return _mm512_set1_pd(x); }
inline M lt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
inline M le(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_LE_OQ); }
inline M eq(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_EQ_OQ); }
inline M both(M a, M b) { return static_cast<M>(a & b); }
inline M either(M a, M b) { return static_cast<M>(a | b); }
inline M but_not(M a, M b) { return static_cast<M>(a & ~b); }
inline V sel(M m, V a, V b) { return _mm512_mask_blend_pd(m, b, a); }
inline V keep(M m, V a) { return _mm512_maskz_mov_pd(m, a); }
// (Masked forms: the unmasked ones start from _mm512_undefined_pd, which GCC 12 reports as
// maybe-uninitialized.)
inline V vsqrt(V a) { return _mm512_maskz_sqrt_pd(0xFF, a); }
inline V vabs(V a) { return _mm512_andnot_pd(splat(-0.0), a); }
inline V gather(const double* base, const std::uint32_t* idx) {
  const __m256i at = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(idx));
  return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), 0xFF, at, base, 8);
}

#include "physics/shared_edge_kernel.inc"
#include "physics/shared_edge_batch.inc"
}  // namespace one

// Sixteen lanes, two registers per quantity: each operation on both halves, so that the
// kernel's long chain of dependent divisions and square roots runs for two groups at once (one
// group of eight is longer than the processor's reorder window: consecutive groups hardly
// overlap). Lane by lane the same operations, so the same bits.
namespace two {
struct V {
  __m512d a, b;
};
struct M {
  __mmask8 a, b;
};
constexpr std::size_t kLanes = 16;
inline V operator+(V x, V y) { return {x.a + y.a, x.b + y.b}; }
inline V operator-(V x, V y) { return {x.a - y.a, x.b - y.b}; }
inline V operator*(V x, V y) { return {x.a * y.a, x.b * y.b}; }
inline V operator/(V x, V y) { return {x.a / y.a, x.b / y.b}; }
inline V& operator+=(V& x, V y) { return x = x + y; }
inline V loadu(const double* p) { return {one::loadu(p), one::loadu(p + 8)}; }
inline void store_lanes(double* p, V v) {
  one::store_lanes(p, v.a);
  one::store_lanes(p + 8, v.b);
}
inline V splat(double x) { return {one::splat(x), one::splat(x)}; }
inline M lt(V x, V y) { return {one::lt(x.a, y.a), one::lt(x.b, y.b)}; }
inline M le(V x, V y) { return {one::le(x.a, y.a), one::le(x.b, y.b)}; }
inline M eq(V x, V y) { return {one::eq(x.a, y.a), one::eq(x.b, y.b)}; }
inline M both(M x, M y) { return {one::both(x.a, y.a), one::both(x.b, y.b)}; }
inline M either(M x, M y) { return {one::either(x.a, y.a), one::either(x.b, y.b)}; }
inline M but_not(M x, M y) { return {one::but_not(x.a, y.a), one::but_not(x.b, y.b)}; }
inline V sel(M m, V x, V y) { return {one::sel(m.a, x.a, y.a), one::sel(m.b, x.b, y.b)}; }
inline V keep(M m, V x) { return {one::keep(m.a, x.a), one::keep(m.b, x.b)}; }
inline V vsqrt(V x) { return {one::vsqrt(x.a), one::vsqrt(x.b)}; }
inline V vabs(V x) { return {one::vabs(x.a), one::vabs(x.b)}; }
inline V gather(const double* base, const std::uint32_t* idx) { return {one::gather(base, idx), one::gather(base, idx + 8)}; }

#include "physics/shared_edge_kernel.inc"
#include "physics/shared_edge_batch.inc"
}  // namespace two

}  // namespace

template <bool Damping, bool Friction>
void sliver_batch_avx512(const SliverBatch& b, std::size_t begin, std::size_t end, const ContactParams& p,
                       double min_area, SliverRun& run) {
  std::size_t e = two::run_batch<Damping, Friction>(b, begin, end, p, min_area, run);
  e = one::run_batch<Damping, Friction>(b, e, end, p, min_area, run);
  sliver_batch_scalar<Damping, Friction>(b, e, end, p, min_area, run);  // the tail: the same operations
}

template void sliver_batch_avx512<false, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void sliver_batch_avx512<true, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void sliver_batch_avx512<false, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void sliver_batch_avx512<true, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);

template <bool Damping, bool Friction, bool KV>
void folded_batch_avx512(const SliverBatch& b, std::size_t begin, std::size_t end, const ContactParams& p,
                         double min_area, SliverRun& run) {
  std::size_t e = two::run_folded<Damping, Friction, KV>(b, begin, end, p, min_area, run);
  e = one::run_folded<Damping, Friction, KV>(b, e, end, p, min_area, run);
  one::run_folded_tail<Damping, Friction, KV>(b, e, end, p, min_area, run);  // the tail: the same operations
}

template void folded_batch_avx512<false, false, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_avx512<false, false, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_avx512<false, true, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_avx512<false, true, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_avx512<true, false, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_avx512<true, false, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_avx512<true, true, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_avx512<true, true, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);

#pragma GCC pop_options

}  // namespace crackle::physics
