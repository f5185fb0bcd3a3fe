#include "render/shaders.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "render/embedded_shaders.hpp"
#include "render/render_error.hpp"

namespace crackle::render {

std::string shader_source(std::string_view name) {
  if (const char* dir = std::getenv("CRACKLE_SHADER_DIR"); dir != nullptr && *dir != '\0') {
    const std::filesystem::path file = std::filesystem::path(dir) / std::string(name);
    std::ifstream in(file, std::ios::binary);
    if (!in) throw RenderError("cannot read shader " + file.string() + " (CRACKLE_SHADER_DIR)");
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  }
  for (const auto& f : embedded::kShaders)
    if (f.name == name) return std::string(f.text);
  throw RenderError("no embedded shader named " + std::string(name));
}

std::vector<std::string> shader_names() {
  std::vector<std::string> out;
  for (const auto& f : embedded::kShaders) out.emplace_back(f.name);
  return out;
}

}  // namespace crackle::render
