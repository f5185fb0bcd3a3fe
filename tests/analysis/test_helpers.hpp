// Shared helpers for the analysis tests: reference data paths and event builders.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "analysis/events_io.hpp"
#include "model/events.hpp"

namespace crackle::analysis::test {

inline std::string ref_path(const std::string& rel) {
  return std::string(CRACKLE_SOURCE_DIR) + "/tests/data/statistics_reference/" + rel;
}

inline std::vector<double> load_scaled(const std::string& rel, double factor = 1.0) {
  auto v = read_numbers(ref_path(rel));
  for (double& x : v) x *= factor;
  return v;
}

inline std::vector<std::int64_t> load_int(const std::string& rel, std::int64_t min_value = 1) {
  std::vector<std::int64_t> out;
  for (const double x : read_numbers(ref_path(rel)))
    if (x >= static_cast<double>(min_value)) out.push_back(static_cast<std::int64_t>(x));
  return out;
}

inline model::BreakEvent ev(std::uint64_t step, double t, std::uint32_t rank, double y = 0.0) {
  model::BreakEvent e;
  e.step = step;
  e.t = t;
  e.rank = rank;
  e.beam = rank + 1000;
  e.y = y;
  return e;
}

}  // namespace crackle::analysis::test
