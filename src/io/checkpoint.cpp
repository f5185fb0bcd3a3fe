#include "io/checkpoint.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "crackle_build_id.hpp"

namespace crackle::io {
namespace fs = std::filesystem;
namespace {

constexpr const char* kMagic = "crackle checkpoint 1";

/// The two text lines of a checkpoint: the header, and the payload's size and checksum.
struct Head {
  CheckpointHeader header;
  std::uint64_t payload_bytes = 0;
  std::string payload_fnv1a;
};

Head read_head(const fs::path& path, std::istream& in) {
  std::string magic, line;
  std::getline(in, magic);
  if (magic != kMagic)
    throw CheckpointError(fmt::format("{}: not a crackle checkpoint (expected a first line '{}')", path.string(), kMagic));
  std::getline(in, line);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(line);
  } catch (const std::exception&) {
    throw CheckpointError(fmt::format("{}: the header line is not JSON: the file is corrupt", path.string()));
  }
  Head h;
  try {
    h.header.build = j.at("build").get<std::string>();
    h.header.scene = j.at("scene").get<std::string>();
    h.header.step = j.at("step").get<std::uint64_t>();
    h.header.t = j.at("t").get<double>();
    h.header.broken = j.at("broken").get<std::uint64_t>();
    h.header.number = j.at("number").get<std::uint64_t>();
    h.header.work_units = j.at("work_units").get<std::uint64_t>();
  } catch (const std::exception& e) {
    throw CheckpointError(fmt::format("{}: header without a key it needs ({}): the file is corrupt", path.string(), e.what()));
  }
  h.payload_bytes = j.value("payload_bytes", std::uint64_t{0});
  h.payload_fnv1a = j.value("payload_fnv1a", std::string{});
  return h;
}

void write_all(int fd, const char* p, std::size_t n, const fs::path& path) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw CheckpointError(fmt::format("{}: cannot write: {}", path.string(), std::strerror(errno)));
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

}  // namespace

std::uint64_t fnv1a(std::string_view bytes, std::uint64_t h) {
  for (const unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

const std::string& build_id() {
  static const std::string id = CRACKLE_BUILD_ID;
  return id;
}

std::string scene_fingerprint(const scene::SceneDef& def) {
  scene::SceneDef d = def;
  const scene::SceneDef defaults;
  d.run.threads = defaults.run.threads;
  d.run.progress_every = defaults.run.progress_every;
  d.output.checkpoint_wall = defaults.output.checkpoint_wall;
  d.output.checkpoint_every = defaults.output.checkpoint_every;
  d.source.clear();
  return fmt::format("{:016x}", fnv1a(scene::to_toml(d)));
}

void write_checkpoint(const fs::path& dir, const CheckpointHeader& h, const std::string& payload,
                      const std::function<void()>& while_writing) {
  const fs::path path = dir / kCheckpointFile;
  fs::path tmp = path;
  tmp += ".tmp";
  const nlohmann::json j = {{"build", h.build},   {"scene", h.scene},   {"step", h.step},
                            {"t", h.t},           {"broken", h.broken}, {"number", h.number}, {"work_units", h.work_units},
                            {"payload_bytes", payload.size()},
                            {"payload_fnv1a", fmt::format("{:016x}", fnv1a(payload))}};
  const std::string head = std::string(kMagic) + "\n" + j.dump() + "\n";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw CheckpointError(fmt::format("{}: cannot create: {}", tmp.string(), std::strerror(errno)));
  try {
    write_all(fd, head.data(), head.size(), tmp);
    const std::size_t half = payload.size() / 2;
    write_all(fd, payload.data(), half, tmp);
    if (while_writing) while_writing();
    write_all(fd, payload.data() + half, payload.size() - half, tmp);
    if (::fsync(fd) != 0) throw CheckpointError(fmt::format("{}: cannot flush to disk: {}", tmp.string(), std::strerror(errno)));
  } catch (...) {
    ::close(fd);
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
  if (::close(fd) != 0) throw CheckpointError(fmt::format("{}: cannot close: {}", tmp.string(), std::strerror(errno)));
  fs::rename(tmp, path);
  // The rename itself reaches the disk with the folder's entry.
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

std::optional<CheckpointHeader> read_checkpoint_header(const fs::path& dir) {
  const fs::path path = dir / kCheckpointFile;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  return read_head(path, in).header;
}

Checkpoint read_checkpoint(const fs::path& dir, const std::string& fingerprint) {
  const fs::path path = dir / kCheckpointFile;
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw CheckpointError(fmt::format("{}: no checkpoint to resume from (the run wrote none before it stopped; "
                                      "output.checkpoint_wall and output.checkpoint_every set how often it writes one)",
                                      path.string()));
  Checkpoint c;
  const Head head = read_head(path, in);
  c.header = head.header;
  if (c.header.build != build_id())
    throw CheckpointError(fmt::format("{}: written by another build ('{}'); this is '{}'. A checkpoint resumes only "
                                      "with the build that wrote it: rerun the run from the start, or resume it "
                                      "with that build",
                                      path.string(), c.header.build, build_id()));
  if (c.header.scene != fingerprint)
    throw CheckpointError(fmt::format("{}: written for another scene (fingerprint {}, this scene's is {}): a run "
                                      "resumes only with its own scene.toml; of the keys only run.threads, "
                                      "run.progress_every and output.checkpoint_* may change",
                                      path.string(), c.header.scene, fingerprint));
  std::stringstream ss;
  ss << in.rdbuf();
  c.payload = ss.str();
  if (c.payload.size() != head.payload_bytes || fmt::format("{:016x}", fnv1a(c.payload)) != head.payload_fnv1a)
    throw CheckpointError(fmt::format("{}: the state is truncated or corrupt ({} bytes of {}, or a wrong checksum)",
                                      path.string(), c.payload.size(), head.payload_bytes));
  return c;
}

}  // namespace crackle::io
