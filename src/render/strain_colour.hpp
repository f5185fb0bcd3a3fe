// The beam-strain colour code of Timár & Kun (Fig. 2 of the paper): yellow = nearly unstressed,
// red then black = increasingly stretched, green then blue = increasingly compressed. One
// table of colour stops drives both the GLSL colour map (uniform arrays, shaders/) and the
// colour bar's lookup table, so the two cannot drift apart.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace crackle::render {

struct ColourStop {
  float s;                    ///< ε / range in [-1, 1]
  std::array<float, 3> rgb;   ///< linear RGB in [0, 1]
};

/// The stops, ascending in s, from s = -1 (strongest compression) to s = +1.
std::span<const ColourStop> strain_colour_stops();

/// Piecewise-linear colour of s = ε / range, clamped to [-1, 1] (same formula as the shader).
std::array<float, 3> strain_colour(double s);

/// The symmetric colour range for ε: `fixed` when > 0, else the 98th percentile of |ε| over
/// the intact beams (`broken[b] == 0`), with a floor of 1e-9 so that an unloaded specimen
/// stays yellow.
double strain_range(std::span<const float> eps, std::span<const std::uint8_t> broken, double fixed,
                    double percentile = 0.98);

}  // namespace crackle::render
