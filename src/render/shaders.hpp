// GLSL sources of the renderer (shaders/*.glsl), embedded at build time.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace crackle::render {

/// Text of shaders/<name>. Taken from the directory in the environment variable
/// CRACKLE_SHADER_DIR when that is set (for editing shaders without rebuilding), else from
/// the copy embedded at build time. Throws RenderError for an unknown name or unreadable file.
std::string shader_source(std::string_view name);

/// Names of the embedded shader files.
std::vector<std::string> shader_names();

}  // namespace crackle::render
