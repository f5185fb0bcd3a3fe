// Export of the specimen as built (creation geometry, t = 0) to VTK XML unstructured grids,
// for ParaView and for checking a tessellation by eye. Layout of the files: docs/paraview.md.
#pragma once

#include <filesystem>

#include "io/vtk_output.hpp"
#include "model/specimen.hpp"

namespace crackle::io {

/// Writes into `dir` (created if missing), each file atomically (name.tmp, then rename):
///  - grains.vtu: one VTK_POLYGON per grain at its initial placement, z = 0, points Float64;
///    cell data id (Int64), area, mass, inertia (Float64), boundary (UInt8);
///    field data length, height, cell_size, thickness, density, weak_line_x (Float64),
///    tessellation_seed, threshold_seed (UInt64).
///  - beams.vtu: one VTK_LINE per beam between the two grain centroids (the points are the
///    centroids, point i = grain i); cell data id, grain_i, grain_j (Int64), l0, width,
///    eps_th, theta_th, y_weak (Float64), breakable (UInt8).
///  - plates.vtu: the loading plates as VTK_POLYGON squares; cell data id (Int64), moving (UInt8).
/// A set with no cells is skipped (no file) and named in the report.
/// Throws std::invalid_argument for an inconsistent specimen (a vertex range or a beam end
/// out of bounds) and std::runtime_error when a file cannot be written.
VtuReport write_specimen_vtu(const model::Specimen& specimen, const std::filesystem::path& dir,
                             const VtuOptions& options = {});

}  // namespace crackle::io
