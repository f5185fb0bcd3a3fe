#include "run/summary.hpp"

#include <fmt/format.h>

#include <string_view>

#include "io/checkpoint.hpp"
#include "physics/world.hpp"

namespace crackle::run {

nlohmann::json specimen_summary(const model::Specimen& sp) {
  nlohmann::json j;
  j["grains"] = sp.grains.size();
  j["beams"] = sp.beams.size();
  j["breakable_beams"] = sp.breakable.size();
  j["mean_grain_area"] = sp.mean_grain_area();
  j["l_p"] = sp.cell_size;
  j["L"] = sp.length;
  j["L_c"] = sp.height;
  j["weak_line_x"] = sp.weak_line_x;
  j["beams_per_length_on_weak_line"] = static_cast<double>(sp.breakable.size()) / sp.height;
  j["tessellation_seed"] = sp.tessellation_seed;
  j["threshold_seed"] = sp.threshold_seed;
  return j;
}

std::string state_hash(const physics::World& w) {
  auto bytes = [](const auto& v) {
    return std::string_view(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(v[0]));
  };
  std::uint64_t h = io::fnv1a(bytes(w.positions()));
  h = io::fnv1a(bytes(w.velocities()), h);
  for (const auto& e : w.events())
    h = io::fnv1a(std::string_view(reinterpret_cast<const char*>(&e.beam), sizeof e.beam), h);
  return fmt::format("{:016x}", h);
}

}  // namespace crackle::run
