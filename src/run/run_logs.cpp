#include "run/run_logs.hpp"

#include <fmt/format.h>

#include <stdexcept>
#include <string>
#include <system_error>

#include "analysis/events_io.hpp"
#include "io/checkpoint.hpp"

namespace crackle::run {
namespace {

std::string energy_csv_row(const physics::EnergyReport& e) {
  return fmt::format("{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.6g}\n", e.t, e.kinetic,
                     e.beam_elastic, e.contact_elastic, e.plate_work, e.dissipated, e.released, e.residual());
}

}  // namespace

RunLogs::RunLogs(const std::filesystem::path& dir, bool equilibrium_column)
    : dir_(dir), eq_(equilibrium_column), events_(open("events.csv")), force_(open("force.csv")),
      energy_(open("energy.csv")) {
  events_ << analysis::events_csv_header;
  force_ << analysis::force_csv_header(eq_);
  energy_ << "t,kinetic,beam_elastic,contact_elastic,plate_work,dissipated,released,residual\n";
  flush_all();
}

RunLogs::RunLogs(const std::filesystem::path& dir, bool equilibrium_column, const Cursor& at)
    : dir_(dir), eq_(equilibrium_column), events_(reopen("events.csv", at.events_bytes)),
      force_(reopen("force.csv", at.force_bytes)), energy_(reopen("energy.csv", at.energy_bytes)),
      n_events_(at.n_events), n_force_(at.n_force), n_energy_(at.n_energy) {}

RunLogs::Cursor RunLogs::cursor() {
  flush_all();
  Cursor c;
  c.events_bytes = static_cast<std::uint64_t>(events_.tellp());
  c.force_bytes = static_cast<std::uint64_t>(force_.tellp());
  c.energy_bytes = static_cast<std::uint64_t>(energy_.tellp());
  c.n_events = n_events_;
  c.n_force = n_force_;
  c.n_energy = n_energy_;
  return c;
}

void RunLogs::update(const std::vector<model::BreakEvent>& events, const std::vector<model::ForceSample>& force,
                     const std::vector<physics::EnergyReport>& energy) {
  const bool broke = events.size() > n_events_;
  for (; n_events_ < events.size(); ++n_events_) events_ << analysis::events_csv_row(events[n_events_]);
  for (; n_force_ < force.size(); ++n_force_) force_ << analysis::force_csv_row(force[n_force_], eq_);
  for (; n_energy_ < energy.size(); ++n_energy_) energy_ << energy_csv_row(energy[n_energy_]);
  if (broke) flush(events_, "events.csv");
  const auto now = Clock::now();
  if (std::chrono::duration<double>(now - last_flush_).count() >= kFlushSeconds) {
    flush(force_, "force.csv");
    flush(energy_, "energy.csv");
    last_flush_ = now;
  }
}

void RunLogs::close() {
  flush_all();
  for (auto* f : {&events_, &force_, &energy_}) f->close();
}

std::ofstream RunLogs::open(const char* name) {
  std::ofstream f(dir_ / name, std::ios::binary | std::ios::trunc);
  if (!f) throw std::runtime_error(fmt::format("{}: cannot write", (dir_ / name).string()));
  return f;
}

std::ofstream RunLogs::reopen(const char* name, std::uint64_t bytes) {
  const auto path = dir_ / name;
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size < bytes)
    throw io::CheckpointError(fmt::format("{}: {} bytes, but the checkpoint was written when it had {}: the folder "
                                          "is not the one the checkpoint belongs to",
                                          path.string(), ec ? 0 : size, bytes));
  std::filesystem::resize_file(path, bytes);
  std::ofstream f(path, std::ios::binary | std::ios::app);
  if (!f) throw std::runtime_error(fmt::format("{}: cannot write", path.string()));
  return f;
}

void RunLogs::flush(std::ofstream& f, const char* name) {
  f.flush();
  if (!f) throw std::runtime_error(fmt::format("{}: write failed", (dir_ / name).string()));
}

void RunLogs::flush_all() {
  flush(events_, "events.csv");
  flush(force_, "force.csv");
  flush(energy_, "energy.csv");
  last_flush_ = Clock::now();
}

}  // namespace crackle::run
