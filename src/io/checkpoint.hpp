// Checkpoint files (issue 18): DIR.partial/checkpoint.bin holds the whole state of a run, so that
// `crackle run --resume DIR.partial` continues it bit for bit. The file is one line of text
// ("crackle checkpoint 1"), one line of JSON (the header: build, scene fingerprint, step, clock,
// broken count, payload size and checksum), then the payload (model::StateArchive bytes). It is
// written to checkpoint.bin.tmp, flushed to disk and renamed, so checkpoint.bin is always a whole
// checkpoint: a run killed while writing one keeps the previous.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "scene/scene.hpp"

namespace crackle::io {

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// FNV-1a (64 bit) of `bytes`, continuing from `h`: several buffers chained hash as one.
inline constexpr std::uint64_t kFnv1aOffset = 1469598103934665603ULL;
std::uint64_t fnv1a(std::string_view bytes, std::uint64_t h = kFnv1aOffset);

/// This build: version, git commit of the sources (+dirty) and compiler. A checkpoint is read
/// only by the build that wrote it (the payload is this build's memory layout and arithmetic).
const std::string& build_id();

/// A hash (16 hex digits) of the scene as it runs: to_toml of the scene with the keys that do
/// not change results (run.threads, run.progress_every, the checkpoint cadence) left out.
std::string scene_fingerprint(const scene::SceneDef& def);

struct CheckpointHeader {
  std::string build;        ///< build_id() of the writer
  std::string scene;        ///< scene_fingerprint of the run
  std::uint64_t step = 0;   ///< the World's step count
  double t = 0.0;           ///< its clock [τ]
  std::uint64_t broken = 0; ///< weak-line beams broken
  std::uint64_t number = 0; ///< checkpoints written by the run so far, this one included
  std::uint64_t work_units = 0;  ///< steps and quasi-static equilibria the run loop has done
};

inline constexpr const char* kCheckpointFile = "checkpoint.bin";

/// Writes dir/checkpoint.bin atomically. `while_writing`, when set, is called once half of the
/// payload is in the temporary file (the kill tests stop the process there).
void write_checkpoint(const std::filesystem::path& dir, const CheckpointHeader& header, const std::string& payload,
                      const std::function<void()>& while_writing = {});

struct Checkpoint {
  CheckpointHeader header;
  std::string payload;
};

/// The header of dir/checkpoint.bin, without checking build or scene; none when there is no such
/// file. CheckpointError when it is not a crackle checkpoint or its header is corrupt.
std::optional<CheckpointHeader> read_checkpoint_header(const std::filesystem::path& dir);

/// Reads dir/checkpoint.bin and checks it against this build and the scene's fingerprint.
/// CheckpointError with a message naming the file and what differs: missing, not a checkpoint,
/// truncated or corrupt (checksum), another build, another scene.
Checkpoint read_checkpoint(const std::filesystem::path& dir, const std::string& scene_fingerprint);

}  // namespace crackle::io
