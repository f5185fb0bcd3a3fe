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

/// Compressor of the binary data blocks (vtkXMLWriterBase::SetCompressorType).
enum class VtuCompression { none, zlib, lz4 };

/// Where the binary data goes (vtkXMLWriter::SetDataMode).
///  - inline: base64 of the (compressed) blocks inside each <DataArray>. Every reader reads it,
///    Debian 12's ParaView 5.11 included (docs/paraview.md, "Which files ParaView reads").
///  - appended: one raw block after the XML (<AppendedData encoding="raw">): a quarter smaller
///    and faster to write, but ParaView 5.11 with Debian 12's expat 2.5.0-1+deb12u2 or later reads
///    nothing past its first parse buffer (VTK 9.1 is patched, Debian bug 1114938).
enum class VtuLayout { inline_binary, appended_raw };

/// Writer settings. Every file has a UInt64 block header (no 4 GiB limit) and Int64
/// connectivity.
struct VtuOptions {
  VtuCompression compression = VtuCompression::lz4;  ///< as fast as raw appended LZ4; zlib: 0.73× the size, 3× the time
  int level = 0;  ///< compression level 1 (fast) .. 9 (small); 0 = VTK's default (5)
  VtuLayout layout = VtuLayout::inline_binary;
};

/// The options of the scene keys output.vtu_layout ("inline" | "appended") and
/// output.vtu_compression ("lz4" | "zlib" | "none"); throws std::invalid_argument on another word.
VtuOptions vtu_options(std::string_view layout, std::string_view compression);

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
