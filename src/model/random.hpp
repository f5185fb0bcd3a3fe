// Portable random numbers: PCG engines and hand-written distributions. std:: distributions
// are implementation-defined ([rand.dist.general]/3) and would break reproducibility.
#pragma once

#include <cstdint>
#include <pcg_random.hpp>

namespace crackle::model {

/// Uniform double on (0, 1]: 53 random bits, never 0 (safe for log).
inline double uniform_open0(pcg64& rng) {
  return (static_cast<double>(rng() >> 11) + 1.0) * 0x1.0p-53;
}
/// Uniform double on [0, 1).
inline double uniform01(pcg64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace crackle::model
