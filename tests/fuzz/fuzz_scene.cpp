// libFuzzer target (issue 18): the scene parser and the --set overrides.
// Input: lines "--set KEY=VALUE" (overrides, any number, first), then the scene's TOML text.
// Contract checked:
//  - bad input throws scene::SceneError (one clear message) and nothing else: no crash, no hang,
//    no other exception, no sanitizer report;
//  - a scene that parses round-trips: to_toml(def) parses again to the same to_toml text.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "scene/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> overrides;
  while (text.rfind("--set ", 0) == 0) {
    const std::size_t nl = text.find('\n');
    overrides.push_back(text.substr(6, nl == std::string::npos ? std::string::npos : nl - 6));
    text = nl == std::string::npos ? std::string() : text.substr(nl + 1);
  }
  crackle::scene::SceneDef def;
  try {
    def = crackle::scene::parse_scene(text, "fuzz.toml", overrides);
  } catch (const crackle::scene::SceneError&) {
    return 0;  // refused with a message: the contract
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_scene: not a SceneError: %s\n", e.what());
    std::abort();
  }
  const std::string once = crackle::scene::to_toml(def);
  try {
    const std::string twice = crackle::scene::to_toml(crackle::scene::parse_scene(once, "fuzz.toml"));
    if (twice != once) {
      std::fprintf(stderr, "fuzz_scene: to_toml does not round-trip\n--- once\n%s\n--- twice\n%s\n", once.c_str(),
                   twice.c_str());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_scene: the resolved scene does not parse again: %s\n%s\n", e.what(), once.c_str());
    std::abort();
  }
  return 0;
}
