// A run's output folder is built under a temporary name and renamed when complete, so that a
// folder with the final name is never half-written.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace crackle::io {

class OutputDir {
 public:
  /// Prepares `final_dir.partial/` (removing a stale one). Throws if `final_dir` exists and
  /// is not a crackle output folder (no scene.toml in it), so user files are never deleted.
  explicit OutputDir(std::filesystem::path final_dir);
  struct resume_tag {};
  /// Continues in an existing `final_dir.partial/` (crackle run --resume): nothing is removed.
  OutputDir(std::filesystem::path final_dir, resume_tag);
  ~OutputDir();  ///< removes the partial folder unless commit() succeeded
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  [[nodiscard]] const std::filesystem::path& path() const { return partial_; }
  [[nodiscard]] const std::filesystem::path& final_path() const { return final_; }
  /// Replace any previous output folder with the completed one.
  void commit();
  /// Leave `final_dir.partial/` as it is (an interrupted or failed run): neither renamed nor removed.
  void keep() { kept_ = true; }

 private:
  std::filesystem::path final_, partial_;
  bool committed_ = false;
  bool kept_ = false;
};

/// Write text to `path` atomically (temporary file, then rename).
void write_text_atomic(const std::filesystem::path& path, std::string_view text);

}  // namespace crackle::io
