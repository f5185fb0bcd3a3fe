// Where the figure scripts (src/figures/*.py) are, for every command that draws: one lookup.
#pragma once

#include <filesystem>
#include <string>

namespace crackle::app {

/// The folder that holds `script` (e.g. "common.py", "accuracy.py"), searched in: `given`
/// (--scripts), $CRACKLE_FIGURES_DIR, $CRACKLE_SOURCE_DIR/src/figures, the source tree this file
/// was compiled from, then beside the executable (figures/, ../share/crackle/figures/, or the
/// source tree above a build folder: build/<preset>/src/app/crackle or build/src/app/crackle).
/// Throws std::runtime_error naming every place tried.
std::filesystem::path find_figure_scripts(const std::string& script, const std::string& given = {});

}  // namespace crackle::app
