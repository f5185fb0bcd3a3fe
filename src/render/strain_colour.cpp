#include "render/strain_colour.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace crackle::render {

namespace {
// Keep at most 8 stops (the size of the shader's uniform arrays).
constexpr std::array<ColourStop, 5> kStops{{
    {-1.0F, {0.05F, 0.15F, 0.85F}},   // blue: strongly compressed
    {-0.5F, {0.10F, 0.65F, 0.20F}},   // green: compressed
    {0.0F, {1.00F, 0.88F, 0.10F}},    // yellow: unstressed
    {0.5F, {0.90F, 0.06F, 0.04F}},    // red: stretched
    {1.0F, {0.00F, 0.00F, 0.00F}},    // black: strongly stretched
}};
}  // namespace

std::span<const ColourStop> strain_colour_stops() { return kStops; }

std::array<float, 3> strain_colour(double s_in) {
  const float s = static_cast<float>(std::clamp(s_in, -1.0, 1.0));
  for (std::size_t k = 1; k < kStops.size(); ++k) {
    if (s <= kStops[k].s) {
      const float f = std::clamp((s - kStops[k - 1].s) / (kStops[k].s - kStops[k - 1].s), 0.0F, 1.0F);
      std::array<float, 3> c{};
      for (std::size_t i = 0; i < 3; ++i)
        c[i] = kStops[k - 1].rgb[i] * (1.0F - f) + kStops[k].rgb[i] * f;
      return c;
    }
  }
  return kStops.back().rgb;
}

double strain_range(std::span<const float> eps, std::span<const std::uint8_t> broken, double fixed,
                    double percentile) {
  if (fixed > 0.0) return fixed;
  std::vector<float> mag;
  mag.reserve(eps.size());
  for (std::size_t b = 0; b < eps.size(); ++b)
    if (b >= broken.size() || broken[b] == 0) mag.push_back(std::fabs(eps[b]));
  if (mag.empty()) return 1e-9;
  const auto k = static_cast<std::size_t>(
      std::clamp(std::ceil(percentile * static_cast<double>(mag.size())) - 1.0, 0.0,
                 static_cast<double>(mag.size() - 1)));
  std::nth_element(mag.begin(), mag.begin() + static_cast<std::ptrdiff_t>(k), mag.end());
  return std::max(static_cast<double>(mag[k]), 1e-9);
}

}  // namespace crackle::render
