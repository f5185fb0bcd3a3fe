#include "physics/neighbour_batch.hpp"

#include <immintrin.h>

namespace crackle::physics {

// The kernel of neighbour_batch.cpp with eight lanes: the same source (neighbour_kernel.inc), the
// same operations lane by lane, so the same bits as the AVX2 kernel. Compiled for AVX-512 (F, DQ)
// and only called when have_avx512().
#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq")

namespace {

// Comparisons give a bit mask per lane; sel and keep are masked moves.
using V = __m512d;
using M = __mmask8;
constexpr std::size_t kLanes = 8;
static_assert(NeighbourLanes::W % kLanes == 0);

inline V load(const double* p) { return _mm512_load_pd(p); }
inline void store(double* p, V v) { _mm512_store_pd(p, v); }
inline V splat(double x) { return _mm512_set1_pd(x); }
inline M lt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
inline M le(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_LE_OQ); }
inline M eq(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_EQ_OQ); }
inline M both(M a, M b) { return static_cast<M>(a & b); }
inline M either(M a, M b) { return static_cast<M>(a | b); }
inline M but_not(M a, M b) { return static_cast<M>(a & ~b); }  // a and not b
inline V sel(M m, V a, V b) { return _mm512_mask_blend_pd(m, b, a); }
inline V keep(M m, V a) { return _mm512_maskz_mov_pd(m, a); }  // m ? a : 0
// (Masked forms: the unmasked ones start from _mm512_undefined_pd, which GCC 12 reports as
// maybe-uninitialized.)
inline V vsqrt(V a) { return _mm512_maskz_sqrt_pd(0xFF, a); }
inline V vabs(V a) { return _mm512_andnot_pd(splat(-0.0), a); }
inline M no_lanes() { return 0; }

#include "physics/neighbour_kernel.inc"

}  // namespace

template <bool Damping, bool Friction>
void neighbour_contacts_avx512(NeighbourLanes& L, const ContactParams& p, double min_area) {
  run_lanes<Damping, Friction>(L, p, min_area);
}

template void neighbour_contacts_avx512<false, false>(NeighbourLanes&, const ContactParams&, double);
template void neighbour_contacts_avx512<true, false>(NeighbourLanes&, const ContactParams&, double);
template void neighbour_contacts_avx512<false, true>(NeighbourLanes&, const ContactParams&, double);
template void neighbour_contacts_avx512<true, true>(NeighbourLanes&, const ContactParams&, double);

#pragma GCC pop_options

}  // namespace crackle::physics
