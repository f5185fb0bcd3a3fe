// Pieces of a run's summary.json: the specimen's counts and sizes (also `crackle specimen`'s
// summary) and a hash of the final state.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "model/specimen.hpp"

namespace crackle::physics {
class World;
}

namespace crackle::run {

/// Counts and sizes of a specimen, for summary.json.
nlohmann::json specimen_summary(const model::Specimen& sp);

/// A hash of the final state (positions, velocities, broken beams) for summary.json: two runs
/// that end in the same state have the same hash.
std::string state_hash(const physics::World& w);

}  // namespace crackle::run
