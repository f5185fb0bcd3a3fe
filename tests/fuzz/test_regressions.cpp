// Every input the scene fuzzer has found (tests/fuzz/regressions/), and its seed corpus (the
// shipped scenes, tests/fuzz/corpus/), through the fuzz target's own checks, in the normal build:
// each is refused with a scene::SceneError or round-trips through to_toml; anything else aborts.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace fs = std::filesystem;

TEST(Fuzz, RegressionInputsAreRefusedOrRoundTrip) {
  std::size_t n = 0;
  for (const char* dir : {"/tests/fuzz/regressions", "/tests/fuzz/corpus", "/scenes"}) {
    for (const auto& e : fs::recursive_directory_iterator(std::string(CRACKLE_SOURCE_DIR) + dir)) {
      if (!e.is_regular_file() || e.path().filename().string().starts_with(".")) continue;
      std::ifstream in(e.path(), std::ios::binary);
      std::stringstream ss;
      ss << in.rdbuf();
      const std::string s = ss.str();
      SCOPED_TRACE(e.path().string());
      EXPECT_EQ(LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()), 0);
      ++n;
    }
  }
  EXPECT_GT(n, 25U) << "the shipped scenes at least";
}
