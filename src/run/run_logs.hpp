// The logs of a run, written as the run goes (issue 18: nothing lost when a run is killed):
// events.csv gets every break and is flushed after each step that broke a beam; force.csv and
// energy.csv get their rows as they are sampled and are flushed at least every `kFlushSeconds`
// of wall time. The bytes are those of analysis::write_events_csv and write_force_csv on the
// whole run.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <vector>

#include "model/events.hpp"
#include "physics/world.hpp"

namespace crackle::run {

class RunLogs {
 public:
  static constexpr double kFlushSeconds = 2.0;

  /// Where the logs stood at a checkpoint: bytes in each file and rows taken from each vector.
  struct Cursor {
    std::uint64_t events_bytes = 0, force_bytes = 0, energy_bytes = 0;
    std::uint64_t n_events = 0, n_force = 0, n_energy = 0;
  };

  /// New logs in `dir`; force.csv has the equilibrium column iff `equilibrium_column`.
  RunLogs(const std::filesystem::path& dir, bool equilibrium_column);
  /// Resuming: each log cut back to its length at the checkpoint (what the killed run wrote
  /// after it is written again, the same bytes) and appended to from there.
  RunLogs(const std::filesystem::path& dir, bool equilibrium_column, const Cursor& at);

  /// Flushes every log and says where they stand (for a checkpoint).
  Cursor cursor();
  /// Appends what is new in the run's vectors since the last call.
  void update(const std::vector<model::BreakEvent>& events, const std::vector<model::ForceSample>& force,
              const std::vector<physics::EnergyReport>& energy);
  void close();

 private:
  using Clock = std::chrono::steady_clock;

  std::ofstream open(const char* name);
  std::ofstream reopen(const char* name, std::uint64_t bytes);
  void flush(std::ofstream& f, const char* name);
  void flush_all();

  std::filesystem::path dir_;
  bool eq_;
  std::ofstream events_, force_, energy_;
  std::size_t n_events_ = 0, n_force_ = 0, n_energy_ = 0;
  Clock::time_point last_flush_ = Clock::now();
};

}  // namespace crackle::run
