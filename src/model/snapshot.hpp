// A read-only picture of the world at one instant, handed by the dynamics to the renderer and
// to the VTU time-series writer. Owns copies, so that writing it can never race the solver.
#pragma once

#include <cstdint>
#include <vector>

#include "model/events.hpp"
#include "model/specimen.hpp"

namespace crackle::model {

struct Snapshot {
  const Specimen* specimen = nullptr;  ///< creation geometry (outlives the snapshot)
  std::uint64_t step = 0;
  double t = 0.0;                      ///< [τ]
  double deflection = 0.0;             ///< top-plate displacement [l_p]

  // per grain
  std::vector<Vec2> position;          ///< centre of mass
  std::vector<double> angle;           ///< rotation φ since t = 0 [rad]
  std::vector<Vec2> velocity;
  std::vector<double> omega;
  std::vector<float> damage;           ///< fraction of the grain's beams that are broken

  // per beam (Specimen::beams order)
  std::vector<float> eps, theta1, theta2;  ///< current deformation (0 for broken beams)
  std::vector<float> failure;          ///< failure index (ε/ε_th)² + max|Θ|/Θ_th (0 if unbreakable)
  std::vector<std::uint8_t> broken;
  std::vector<std::int64_t> break_step;///< step of the break, -1 while intact

  // plates (Specimen::plates order): current centres
  std::vector<Vec2> plate_centre;

  // the weak line, in Specimen::breakable order (bottom to top)
  int tip_rank = -1;                   ///< first intact beam from the bottom; -1 if none left
  double tip_y = 0.0;                  ///< its height [l_p] (L_c when all are broken)
  double fpz_top_y = 0.0;              ///< highest broken beam's height (= tip_y if none above)

  // loading history up to now
  std::vector<ForceSample> force;

  /// World-frame vertices of grain g.
  [[nodiscard]] std::vector<Vec2> polygon(std::size_t g) const;
  /// World-frame corners of plate p.
  [[nodiscard]] std::vector<Vec2> plate_polygon(std::size_t p) const;
};

}  // namespace crackle::model
