// Where the figure scripts (src/figures/*.py) are, and which Python runs them, for every command
// that draws: one lookup (issue 19: moved from src/app).
#pragma once

#include <filesystem>
#include <string>

namespace crackle::figures {

/// The folder that holds `script` (e.g. "common.py", "accuracy.py"), searched in: `given`
/// (--scripts), $CRACKLE_FIGURES_DIR, $CRACKLE_SOURCE_DIR/src/figures, the source tree this file
/// was compiled from, then beside the executable (figures/, ../share/crackle/figures/, or the
/// source tree above a build folder: build/<preset>/src/app/crackle or build/src/app/crackle).
/// Throws std::runtime_error naming every place tried.
std::filesystem::path find_figure_scripts(const std::string& script, const std::string& given = {});

/// The Python that runs the scripts: `given` (--python), else $CRACKLE_PYTHON, else /usr/bin/python3.
std::string python_interpreter(const std::string& given);

}  // namespace crackle::figures
