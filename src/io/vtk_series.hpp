// The time series of a run as VTK XML files, one file per set and frame, with ParaView
// indices (.pvd and .vtu.series) rewritten after every frame, so that a run stopped midway
// stays readable. Layout of the files and arrays: docs/paraview.md.
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "io/vtk_output.hpp"
#include "model/snapshot.hpp"
#include "model/state_archive.hpp"
#include "model/specimen.hpp"

namespace crackle::io {

/// Writes frames k = 0, 1, ... of a run. Frame k is, under dir/vtu/ (k zero-padded, 6 digits):
///  - grains_k.vtu: grains at their current placement (VTK_POLYGON); cell data id (Int64),
///    velocity (3 components, z = 0), angle, omega, damage (Float32).
///  - beams_k.vtu: every beam, broken ones included, as a VTK_LINE between the current
///    centroids (point i = grain i); cell data id (Int64), eps, theta1, theta2, failure
///    (Float32), broken, breakable (UInt8), break_step (Int64, -1 while intact); field
///    data eps_range (Float64): the rendered frames' automatic colour range, the 98th
///    percentile of |eps| over the intact beams (render::strain_range).
///  - cracks_k.vtu: one VTK_LINE per broken beam along its shared edge (Beam::edge_a/edge_b
///    carried rigidly with grain i); cell data id, break_step (Int64), y_weak (Float64).
///    Skipped while no beam is broken.
///  - plates_k.vtu: the plates at their current centres (VTK_POLYGON); id (Int64), moving (UInt8).
///  - tip_k.vtu: the crack-tip marker, one VTK_VERTEX at (weak_line_x, tip_y); cell data
///    tip_y, fpz_top_y (Float64), tip_rank (Int32).
/// Every file has field data TimeValue (Float64, = Snapshot::t), step (Int64) and
/// deflection (Float64). Points are Float64 throughout; Float32 only for display arrays.
/// After each frame, dir/<set>.pvd and dir/<set>.vtu.series are rewritten atomically for
/// every set the frame wrote; their file names are relative to dir ("vtu/grains_000000.vtu").
class VtuSeries {
 public:
  /// Creates dir/vtu/ and removes the index files (<set>.pvd, <set>.vtu.series) of an
  /// earlier run in dir; that run's frame files stay until overwritten, but nothing names
  /// them. The specimen must outlive the series.
  VtuSeries(std::filesystem::path dir, const model::Specimen& specimen, VtuOptions options = {});

  /// Writes the next frame. The snapshot's per-grain, per-beam and per-plate arrays must
  /// match the specimen (std::invalid_argument otherwise); std::runtime_error when a file
  /// cannot be written. Snapshot::specimen is not used: the series' specimen is.
  VtuReport write(const model::Snapshot& snapshot);

  [[nodiscard]] std::size_t frames() const { return frames_; }
  /// The frame count and the index entries into or out of a checkpoint; loading rewrites the
  /// indices, so that they name only the frames written before the checkpoint (later frames are
  /// written again, with the same names, by the resumed run).
  void state(model::StateArchive& ar);
  [[nodiscard]] const std::filesystem::path& dir() const { return dir_; }

 private:
  void rewrite_index(std::size_t set) const;

  std::filesystem::path dir_;
  const model::Specimen* specimen_;
  VtuOptions options_;
  std::size_t frames_ = 0;
  std::array<std::vector<SeriesEntry>, series_sets.size()> index_;  ///< per set
};

}  // namespace crackle::io
