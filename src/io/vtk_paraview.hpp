// A ParaView Python state script for a run's time series (docs/paraview.md).
#pragma once

#include <array>
#include <filesystem>
#include <vector>

namespace crackle::io {

/// One control point of the beams' strain colour map: s = eps / range in [-1, 1].
struct EpsColour {
  double s = 0.0;
  std::array<double, 3> rgb{0.0, 0.0, 0.0};  ///< in [0, 1]
};

/// The colour code of Timár & Kun (2011), Fig. 2: yellow ≈ unstressed, red → black stretched,
/// green → blue compressed. The same stops as render::strain_colour_stops() (the rendered
/// frames); tests/io/test_vtk_paraview_colours.cpp holds the two together.
std::vector<EpsColour> paper_eps_colours();

struct ParaviewScriptOptions {
  /// Colour range of the beams' strain: eps in [-eps_range, +eps_range]. 0 = the script
  /// takes, over up to 12 frames spread through the series, the largest of the frames'
  /// `eps_range` field values (the 98th percentile of |eps| over intact beams, the rendered
  /// frames' automatic range), so that one range serves the whole series.
  double eps_range = 0.0;
  std::vector<EpsColour> eps_colours = paper_eps_colours();  ///< ascending in s
};

/// Writes dir/open_in_paraview.py (atomically) and returns its path. The script opens
/// every <set>.pvd of io::series_sets that exists in its folder when it runs, so it may be
/// written before the first frame, and finds its folder from its own path (the run folder
/// may have been renamed since). Throws std::invalid_argument for fewer than two colour
/// stops or stops not ascending in s.
std::filesystem::path write_paraview_script(const std::filesystem::path& dir,
                                            const ParaviewScriptOptions& options = {});

}  // namespace crackle::io
