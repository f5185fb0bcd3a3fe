#include "physics/shared_edge.hpp"

#include <immintrin.h>

namespace crackle::physics {

// The shared-edge batch with four lanes: the source of shared_edge.cpp's scalar form
// (shared_edge_kernel.inc, shared_edge_batch.inc), the same operations lane by lane, so the same
// bits. Compiled for AVX2 and only called when have_avx2().
#pragma GCC push_options
#pragma GCC target("avx2")

namespace {

using V = __m256d;
using M = __m256d;
constexpr std::size_t kLanes = 4;

inline V loadu(const double* p) { return _mm256_loadu_pd(p); }
inline void store_lanes(double* p, V v) { _mm256_store_pd(p, v); }
inline V splat(double x) { return _mm256_set1_pd(x); }
inline M lt(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
inline M le(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_LE_OQ); }
inline M eq(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_EQ_OQ); }
inline M both(M a, M b) { return _mm256_and_pd(a, b); }
inline M either(M a, M b) { return _mm256_or_pd(a, b); }
inline M but_not(M a, M b) { return _mm256_andnot_pd(b, a); }  // a and not b
inline V sel(M m, V a, V b) { return _mm256_blendv_pd(b, a, m); }
inline V keep(M m, V a) { return _mm256_and_pd(m, a); }  // m ? a : 0
inline V vsqrt(V a) { return _mm256_sqrt_pd(a); }
inline V vabs(V a) { return _mm256_andnot_pd(splat(-0.0), a); }
inline V gather(const double* base, const std::uint32_t* idx) {
  const __m128i at = _mm_loadu_si128(reinterpret_cast<const __m128i*>(idx));
  // (The masked form: the unmasked one starts from an undefined register, which GCC 12 reports.)
  return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), base, at, _mm256_castsi256_pd(_mm256_set1_epi64x(-1)), 8);
}

#include "physics/shared_edge_kernel.inc"
#include "physics/shared_edge_batch.inc"

}  // namespace

template <bool Damping, bool Friction>
void sliver_batch_avx2(const SliverBatch& b, std::size_t begin, std::size_t end, const ContactParams& p,
                       double min_area, SliverRun& run) {
  const std::size_t e = run_batch<Damping, Friction>(b, begin, end, p, min_area, run);
  sliver_batch_scalar<Damping, Friction>(b, e, end, p, min_area, run);  // the tail: the same operations
}

template void sliver_batch_avx2<false, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void sliver_batch_avx2<true, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void sliver_batch_avx2<false, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void sliver_batch_avx2<true, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);

template <bool Damping, bool Friction, bool KV>
void folded_batch_avx2(const SliverBatch& b, std::size_t begin, std::size_t end, const ContactParams& p,
                       double min_area, SliverRun& run) {
  const std::size_t e = run_folded<Damping, Friction, KV>(b, begin, end, p, min_area, run);
  run_folded_tail<Damping, Friction, KV>(b, e, end, p, min_area, run);  // the tail: the same operations
}

template void folded_batch_avx2<false, false, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_avx2<false, false, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_avx2<false, true, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_avx2<false, true, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_avx2<true, false, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_avx2<true, false, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_avx2<true, true, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_avx2<true, true, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);

#pragma GCC pop_options

}  // namespace crackle::physics
