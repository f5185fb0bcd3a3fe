#include "physics/shared_edge.hpp"

#include <immintrin.h>

namespace crackle::physics {

// The shared-edge batch with eight lanes: the source of shared_edge.cpp's scalar form, the same
// operations lane by lane, so the same bits. Compiled for AVX-512 (F, DQ) and only called when
// have_avx512().
#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq")

namespace {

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

}  // namespace

template <bool Damping, bool Friction>
void sliver_batch_avx512(const SliverBatch& b, std::size_t begin, std::size_t end, const ContactParams& p,
                       double min_area, SliverRun& run) {
  const std::size_t e = run_batch<Damping, Friction>(b, begin, end, p, min_area, run);
  sliver_batch_scalar<Damping, Friction>(b, e, end, p, min_area, run);  // the tail: the same operations
}

template void sliver_batch_avx512<false, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void sliver_batch_avx512<true, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void sliver_batch_avx512<false, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void sliver_batch_avx512<true, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);

#pragma GCC pop_options

}  // namespace crackle::physics
