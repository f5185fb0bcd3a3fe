// The beam force law over many beams at once: the World's beams phase. Two kernels compute the
// same numbers bit for bit (tests/physics/beam_batch_test.cpp checks it): a scalar loop over
// beam_force_e0, and an AVX2 kernel, four beams per instruction, chosen at run time when the
// processor has AVX2. The AVX2 kernel performs, lane by lane, the very IEEE operations of
// beam_force_e0 in the same order (additions, multiplications, divisions and square roots are
// correctly rounded in both; no fused multiply-add, the build sets -ffp-contract=off), and hands
// any group of four that needs a library atan2 or an angle wrap to the scalar law. So the choice
// of kernel never changes a result, and neither does the thread count.
#pragma once

#include "physics/beam_law.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace crackle::physics {

/// What one item (beam or contact pair) exerts on its two grains: the force (fx, fy) on its j
/// (on its i, minus that: the force laws give f_i = -f_j exactly) and the moments on its i and on
/// its j. 32 bytes, one AVX2 store.
struct Push {
  double fx, fy;
  double m[2];  ///< m[0] on i, m[1] on j
};
static_assert(sizeof(Push) == 4 * sizeof(double));

/// One intact beam as the beams phase reads it.
struct BeamSlot {
  std::uint32_t i, j;
  BeamRest rest;
  Vec2 e0;
};

/// The same beams, one array per quantity (the AVX2 kernel's loads are contiguous). k = EI/l0
/// and the energy prefactors are the products beam_force_e0 forms, computed once.
struct BeamLanes {
  std::vector<std::uint32_t> i, j;
  std::vector<double> l0, EA, k, half_EA_l0, EA_l0, e0x, e0y;
  void assign(const std::vector<BeamSlot>& slots);
};

/// Inputs and outputs of a batch: grain positions and velocities (x, y, φ per grain), the
/// Kelvin–Voigt time η, and the push of beam s.
struct BeamBatch {
  const BeamSlot* slot = nullptr;
  const BeamLanes* lanes = nullptr;
  const double* pos = nullptr;
  const double* vel = nullptr;
  double eta = 0.0;
  Push* push = nullptr;
};

/// Beams begin … end - 1: writes their pushes and adds their elastic energies to u and (with
/// Kelvin–Voigt damping) their dissipated powers to p, in slot order.
template <bool KV>
void beam_batch_scalar(const BeamBatch& b, std::size_t begin, std::size_t end, double& u, double& p);

/// The same with AVX2 (bit for bit the same results). Call only when have_avx2().
template <bool KV>
void beam_batch_avx2(const BeamBatch& b, std::size_t begin, std::size_t end, double& u, double& p);

/// The force and moment on one grain from its pushes: for e = begin … end - 1 in order, code
/// c = codes[e] takes store[c >> 1] as the grain's j (c odd: + f, m[1]) or its i (c even:
/// − f, m[0]); out = (Σ fx, Σ fy, Σ m), each a sum from +0 in that order.
void sum_pushes(const Push* store, const std::uint32_t* codes, std::uint32_t begin, std::uint32_t end, double* out);
/// The same with AVX2 (one push per instruction; the same bits). Call only when have_avx2().
void sum_pushes_avx2(const Push* store, const std::uint32_t* codes, std::uint32_t begin, std::uint32_t end,
                     double* out);

/// True when this processor runs the AVX2 kernels.
bool have_avx2();
/// True when this processor runs the AVX-512 kernel of the bonded-neighbour contacts (AVX-512 F
/// and DQ; neighbour_batch.hpp). The beams have no AVX-512 kernel: eight lanes measured no faster
/// than four (docs/performance.md).
bool have_avx512();

}  // namespace crackle::physics
