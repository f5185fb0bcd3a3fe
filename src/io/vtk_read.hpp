// Reading a run's VTU time series (written by io::VtuSeries, layout in vtk_series.hpp and
// docs/paraview.md) back into snapshots, for `crackle render DIR`: re-rendering frames and a
// movie without re-simulating. The reader needs the specimen the run was built from
// (model::build_specimen of DIR/scene.toml is deterministic); it checks every file against
// it. Like the other crackle_io headers, this one includes no VTK.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string_view>
#include <vector>

#include "io/vtk_output.hpp"
#include "model/snapshot.hpp"
#include "model/specimen.hpp"

namespace crackle::io {

/// The frames of one set as its index lists them: `run_dir/<set>.vtu.series` (JSON), or
/// `run_dir/<set>.pvd` when there is no series file. Empty when neither exists; throws
/// std::runtime_error naming the file when it cannot be parsed.
std::vector<SeriesEntry> read_series_index(const std::filesystem::path& run_dir,
                                           std::string_view set = "grains");

/// Number of frames of a run's time series: the entries of grains.vtu.series (or
/// grains.pvd). 0 when the run wrote no VTU frames (no index). Throws like read_series_index.
std::size_t count_frames(const std::filesystem::path& run_dir);

/// Frame `frame` (0-based, the order of grains.vtu.series) of the run in `run_dir`, read from
/// vtu/{grains,beams,plates,tip}_<k>.vtu (k as in the index's grains file name; the beams and
/// plates files only if the specimen has beams and plates). Fills every Snapshot member but
/// `force` (not stored in the VTU files; see analysis::read_force_csv); `specimen` is set to
/// &specimen, which must outlive the snapshot.
///  - position: the beams file's points (Float64, point g = grain g: bit-exact). Without beams,
///    the rigid fit below.
///  - angle: the rigid fit of the specimen's local vertices onto the grain's stored polygon
///    (Float64 points): φ = atan2(Σ a×b, Σ a·b) over the vertices about their means, then put
///    on the branch of the stored Float32 `angle`, so that turns beyond ±π survive. Equal to
///    the written angle to Float64 round-off (≈ 1e-15 rad); cos/sin of it, and so the polygon,
///    agree with the live frame's to the last few bits.
///  - velocity, omega (Float32 → double), damage, eps, theta1, theta2, failure (Float32 as
///    stored, i.e. exactly the snapshot's floats), broken, break_step; plate centres (mean
///    of the plate polygon's corners); tip_rank, tip_y, fpz_top_y; step, t (TimeValue),
///    deflection (field data).
/// Throws std::runtime_error naming the file: frame out of range, a missing or unreadable
/// file, a missing array or one of the wrong type or length, cell/point counts that differ
/// from the specimen, a polygon that is not a rigid motion of the specimen's grain (the run
/// was made from another specimen), or files of one frame that disagree on step or time.
model::Snapshot read_snapshot(const std::filesystem::path& run_dir, std::size_t frame,
                              const model::Specimen& specimen);

}  // namespace crackle::io
