#include "io/output_dir.hpp"

#include <fmt/format.h>

#include <fstream>
#include <stdexcept>

namespace crackle::io {
namespace fs = std::filesystem;

OutputDir::OutputDir(fs::path final_dir) : final_(std::move(final_dir)) {
  if (final_.empty()) throw std::runtime_error("output: empty output folder name");
  if (final_.filename().empty()) final_ = final_.parent_path();
  if (fs::exists(final_) && (!fs::is_directory(final_) ||
                             (!fs::is_empty(final_) && !fs::exists(final_ / "scene.toml"))))
    throw std::runtime_error(fmt::format(
        "{}: exists and is not a crackle output folder (no scene.toml); refusing to replace it",
        final_.string()));
  partial_ = final_;
  partial_ += ".partial";
  fs::remove_all(partial_);
  fs::create_directories(partial_);
}

OutputDir::OutputDir(fs::path final_dir, resume_tag) : final_(std::move(final_dir)) {
  if (final_.filename().empty()) final_ = final_.parent_path();
  partial_ = final_;
  partial_ += ".partial";
  if (!fs::is_directory(partial_)) throw std::runtime_error(fmt::format("{}: no such folder to resume in", partial_.string()));
  kept_ = true;  // until committed, a resumed folder is never removed
}

OutputDir::~OutputDir() {
  if (!committed_ && !kept_) {
    std::error_code ec;
    fs::remove_all(partial_, ec);
  }
}

void OutputDir::commit() {
  if (fs::exists(final_)) fs::remove_all(final_);
  fs::rename(partial_, final_);
  committed_ = true;
}

void write_text_atomic(const fs::path& path, std::string_view text) {
  fs::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (!out) {
      std::error_code ignored;
      fs::remove(tmp, ignored);
      throw std::runtime_error(fmt::format("{}: cannot write", path.string()));
    }
  }
  fs::rename(tmp, path);
}

}  // namespace crackle::io
