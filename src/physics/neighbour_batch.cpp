#include "physics/neighbour_batch.hpp"

#include <immintrin.h>

namespace crackle::physics {

// Everything here is compiled for AVX2 and only called when have_avx2() (beam_batch.hpp).
#pragma GCC push_options
#pragma GCC target("avx2")

namespace {

// Arithmetic in GCC's vector operators, comparisons and selects in intrinsics: a comparison gives
// a lane mask of all ones or zeros and sel(m, a, b) picks a or b per lane by bit operations.
using V = __m256d;
using M = __m256d;
constexpr std::size_t kLanes = 4;
static_assert(NeighbourLanes::W % kLanes == 0);

inline V load(const double* p) { return _mm256_load_pd(p); }
inline void store(double* p, V v) { _mm256_store_pd(p, v); }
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

inline M no_lanes() { return _mm256_setzero_pd(); }

#include "physics/neighbour_kernel.inc"

}  // namespace

template <bool Damping, bool Friction>
void neighbour_contacts_avx2(NeighbourLanes& L, const ContactParams& p, double min_area) {
  run_lanes<Damping, Friction>(L, p, min_area);
}

template void neighbour_contacts_avx2<false, false>(NeighbourLanes&, const ContactParams&, double);
template void neighbour_contacts_avx2<true, false>(NeighbourLanes&, const ContactParams&, double);
template void neighbour_contacts_avx2<false, true>(NeighbourLanes&, const ContactParams&, double);
template void neighbour_contacts_avx2<true, true>(NeighbourLanes&, const ContactParams&, double);

#pragma GCC pop_options

}  // namespace crackle::physics
