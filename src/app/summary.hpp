#pragma once

#include <nlohmann/json.hpp>

#include "model/specimen.hpp"

namespace crackle::app {

/// Counts and sizes of a specimen, for summary.json.
inline nlohmann::json specimen_summary(const model::Specimen& sp) {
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

}  // namespace crackle::app
