// Records the dynamics writes and the analysis reads: one per beam break, one per force sample.
#pragma once

#include <cstdint>
#include <vector>

namespace crackle::model {

/// Which term of the breaking rule (ε/ε_th)² + max|Θ|/Θ_th dominated at the break.
enum class BreakMode : std::uint8_t { stretching = 0, bending = 1 };

/// One beam break (events.csv row). Units: τ for time, l_p for lengths, rad for angles.
struct BreakEvent {
  std::uint64_t step = 0;
  double t = 0.0;
  std::uint32_t beam = 0;     ///< beam id (Specimen::beams index)
  std::uint32_t rank = 0;     ///< index along the weak line from the bottom (0 = lowest)
  double y = 0.0;             ///< height on the weak line [l_p]
  double eps = 0.0, theta1 = 0.0, theta2 = 0.0;
  BreakMode mode = BreakMode::stretching;
  double energy = 0.0;        ///< elastic energy the beam held when it broke
};

/// One sample of the loading response (force.csv row).
struct ForceSample {
  std::uint64_t step = 0;
  double t = 0.0;
  double deflection = 0.0;    ///< top-plate displacement v0 t [l_p]
  double f_elastic = 0.0;     ///< vertical elastic contact force on the top plate (upward > 0)
  double f_damping = 0.0;     ///< vertical damping part
  bool equilibrium = false;   ///< quasi-static driving: the bar at equilibrium (column `equilibrium` of force.csv)
};

}  // namespace crackle::model
