// Options and reports shared by the VTK XML writers: the specimen export (vtk_specimen.hpp),
// the per-frame time series (vtk_series.hpp) and the ParaView script (vtk_paraview.hpp).
// The headers of crackle_io include no VTK: VTK stays an implementation detail of src/io.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace crackle::io {

/// Compressor of the appended raw binary blocks (vtkXMLWriterBase::SetCompressorType).
enum class VtuCompression { none, zlib, lz4 };

/// Writer settings. Every file is appended raw binary (no base64) with a UInt64 block
/// header (no 4 GiB limit) and Int64 connectivity.
struct VtuOptions {
  VtuCompression compression = VtuCompression::lz4;  ///< LZ4 is fast; zlib ~ 20% smaller
  int level = 0;  ///< compression level 1 (fast) .. 9 (small); 0 = VTK's default (5)
};

/// What one call wrote. A set with zero cells is never written as a file (readers of
/// zero-cell pieces are fragile): it is listed in `skipped` instead.
struct VtuReport {
  std::vector<std::filesystem::path> written;  ///< files now in place (after the rename)
  std::vector<std::string> skipped;            ///< names of the sets left out: "cracks", ...

  [[nodiscard]] bool wrote(std::string_view set) const {
    for (const auto& p : written)
      if (p.stem().string().starts_with(set)) return true;
    return false;
  }
};

/// One frame of one set in a time-series index.
struct SeriesEntry {
  double time = 0.0;  ///< Snapshot::t [τ]
  std::string file;   ///< relative to the index file's folder, e.g. "vtu/grains_000003.vtu"
};

/// The sets of a time series, in writing order. Each has its frames dir/vtu/<set>_<k>.vtu
/// and two indices in dir: <set>.pvd and <set>.vtu.series.
inline constexpr std::array<std::string_view, 5> series_sets{"grains", "beams", "cracks", "plates",
                                                             "tip"};

}  // namespace crackle::io
