// The run list of an ensemble (issues 18 and 19): which `crackle run`s an ensemble is made of,
// each with its folder and scene overrides, and the sweep manifest DIR/sweep.json that records
// them. `crackle sweep` builds its list from --set axes and --seeds (make_sweep_plan);
// `crackle accuracy` from its settings × seeds. Both hand the list to ensemble::execute.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace crackle::ensemble {

/// One run of an ensemble: `crackle run SCENE -o ROOT/REL --set OVERRIDES...`.
struct Run {
  std::string rel;                     ///< folder relative to the ensemble's root
  std::string scene;                   ///< the scene file given to crackle run (absolute)
  std::vector<std::string> overrides;  ///< every --set given to the child
  // What the sweep manifest says of it.
  std::vector<std::pair<std::string, std::string>> point;  ///< axis key → value
  std::int64_t seed = 0;
  // Its outcome.
  enum class Status { pending, complete, done, failed, interrupted, running } status = Status::pending;
  int rank = 0;  ///< the MPI rank that ran it (0 without MPI)
  int exit_code = 0;
  double wall_s = 0.0;
};
const char* status_name(Run::Status s);

/// A sweep axis: a --set key with a comma list of values.
struct Axis {
  std::string key;
  std::vector<std::string> values;
  std::string label;  ///< folder label: the last key component, or the full key if ambiguous
};

/// What `crackle sweep` is asked for.
struct SweepRequest {
  std::string scene;              ///< absolute path of the scene file
  std::vector<std::string> set;   ///< --set items; a comma list is an axis
  std::string seeds = "1";        ///< --seeds
  bool reuse = false, redraw = false;
  unsigned jobs = 1;              ///< runs at once per process
  unsigned concurrent = 1;        ///< runs at once on the node (jobs × local MPI ranks): threads per run
};

struct SweepPlan {
  std::vector<std::string> fixed;  ///< --set items without a comma list
  std::vector<Axis> axes;
  std::vector<std::int64_t> seeds;
  std::vector<Run> runs;  ///< the product of the axes (first outermost), the seeds innermost
};

/// "1..5", "1,3,7", "1..3,10": non-negative integers, no duplicates, in the given order.
/// Throws scene::SceneError naming --seeds.
std::vector<std::int64_t> parse_seeds(const std::string& spec);
/// Splits a TOML value at top-level commas (not inside [...], {...} or quotes).
std::vector<std::string> split_values(const std::string& v);

/// The runs of a sweep. Throws scene::SceneError for a malformed --set or --seeds.
SweepPlan make_sweep_plan(const SweepRequest& req);

/// DIR/sweep.json: the sweep's scene, settings and every run with its status.
nlohmann::json sweep_manifest(const SweepRequest& req, const SweepPlan& plan);
/// Throws scene::SceneError when `path` holds the manifest of another sweep (scene, fixed --set
/// values or structure mode differ): resuming there would mix ensembles.
void check_manifest(const std::filesystem::path& path, const nlohmann::json& now);

/// Marks the runs whose folder under `root` is complete (run_complete) as Status::complete and
/// returns how many are.
std::size_t mark_complete(std::vector<Run>& runs, const std::filesystem::path& root);

}  // namespace crackle::ensemble
