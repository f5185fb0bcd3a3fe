// Build a specimen from a scene (model-brief §2, §6): seeds, Voronoi cells clipped to the
// bar, beams between neighbours, the weak line, Weibull thresholds and the plates.
#pragma once

#include <cstdint>
#include <vector>

#include "model/specimen.hpp"
#include "scene/scene.hpp"

namespace crackle::model {

/// Voronoi seeds of the bar per scene.specimen (vectorizable lattice or Poisson).
std::vector<Vec2> make_seeds(const scene::SpecimenDef& def);

/// The full specimen. Deterministic in (specimen.seed, breaking.seed).
Specimen build_specimen(const scene::SceneDef& scene);

/// Weibull(λ, m) by inversion x = λ(-ln U)^{1/m}, U uniform on (0, 1] from a PCG stream.
/// Portable: the same seed gives the same numbers with every compiler and library.
std::vector<double> weibull_samples(std::uint64_t seed, std::uint64_t stream, double lambda,
                                    double m, std::size_t n);

}  // namespace crackle::model
