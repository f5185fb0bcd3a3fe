// Constants and helpers shared by the World's translation units (world_setup.cpp, world_step.cpp,
// world_diagnostics.cpp and world_statics.cpp). Internal to src/physics.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <limits>
#include <span>

#include "physics/world.hpp"

namespace crackle::physics::world_detail {

inline constexpr double kInfMass = std::numeric_limits<double>::infinity();
// Below kMinOverlapArea l_p² an overlap is no contact (model-brief §4.1); l_p = the cell size, so
// the threshold scales with the specimen (min_area_ = kMinOverlapArea · cell_size²).
inline constexpr double kMinOverlapArea = 1e-10;
// Loops shorter than this run on one thread: a fork/join costs more than it saves.
inline constexpr std::size_t kParallelMin = 512;
// Grains per tile of the forces pass (fixed: the sums per tile do not depend on the thread count).
inline constexpr std::size_t kTileGrains = 128;

using Clock = std::chrono::steady_clock;

inline double radius_of(std::span<const Vec2> local) {
  double r = 0.0;
  for (const Vec2& v : local) r = std::max(r, v.norm());
  return r;
}

}  // namespace crackle::physics::world_detail
