#include "ensemble/plan.hpp"

#include <fmt/format.h>

#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "ensemble/process_pool.hpp"
#include "scene/scene.hpp"

namespace crackle::ensemble {
namespace fs = std::filesystem;
using scene::SceneError;

const char* status_name(Run::Status s) {
  switch (s) {
    case Run::Status::pending: return "pending";
    case Run::Status::complete: return "skipped (complete)";
    case Run::Status::done: return "done";
    case Run::Status::failed: return "failed";
    case Run::Status::interrupted: return "interrupted";
    case Run::Status::running: return "running";
  }
  return "?";
}

namespace {
std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

/// Characters safe in a folder name; everything else becomes '_'. Quotes are dropped.
std::string folder_value(const std::string& v) {
  std::string out;
  for (const char c : v) {
    if (c == '"' || c == '\'') continue;
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                    c == '-' || c == '+' || c == '_';
    out += ok ? c : '_';
  }
  return out.empty() ? std::string("_") : out;
}

}  // namespace

std::vector<std::string> split_values(const std::string& v) {
  std::vector<std::string> out;
  std::string cur;
  int depth = 0;
  char quote = 0;
  for (const char c : v) {
    if (quote) {
      if (c == quote) quote = 0;
      cur += c;
      continue;
    }
    if (c == '"' || c == '\'') quote = c;
    else if (c == '[' || c == '{') ++depth;
    else if (c == ']' || c == '}') --depth;
    if (c == ',' && depth == 0) {
      out.push_back(trim(cur));
      cur.clear();
      continue;
    }
    cur += c;
  }
  out.push_back(trim(cur));
  return out;
}

std::vector<std::int64_t> parse_seeds(const std::string& spec) {
  std::vector<std::int64_t> out;
  auto number = [&](const std::string& s) {
    std::size_t pos = 0;
    long long v = 0;
    try {
      v = std::stoll(s, &pos);
    } catch (const std::exception&) {
      pos = 0;
    }
    if (s.empty() || pos != s.size() || v < 0)
      throw SceneError(fmt::format("--seeds: '{}' is not a non-negative integer (expected e.g. 1..10 or 1,2,5)", s));
    return static_cast<std::int64_t>(v);
  };
  for (const auto& item : split_values(spec)) {
    const auto dots = item.find("..");
    if (dots == std::string::npos) {
      out.push_back(number(item));
      continue;
    }
    const std::int64_t a = number(trim(item.substr(0, dots))), b = number(trim(item.substr(dots + 2)));
    if (b < a) throw SceneError(fmt::format("--seeds: empty range '{}'", item));
    if (b - a > 100000) throw SceneError(fmt::format("--seeds: range '{}' is too long", item));
    for (std::int64_t k = a; k <= b; ++k) out.push_back(k);
  }
  std::set<std::int64_t> seen;
  for (const auto k : out)
    if (!seen.insert(k).second) throw SceneError(fmt::format("--seeds: seed {} given twice", k));
  return out;
}

SweepPlan make_sweep_plan(const SweepRequest& opt) {
  SweepPlan plan;
  std::set<std::string> keys;
  for (const auto& item : opt.set) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw SceneError(fmt::format("--set '{}': expected section.key=value", item));
    const std::string key = trim(item.substr(0, eq));
    if (!keys.insert(key).second) throw SceneError(fmt::format("--set: key {} given twice", key));
    const auto values = split_values(item.substr(eq + 1));
    if (values.size() == 1) {
      plan.fixed.push_back(key + "=" + values[0]);
      continue;
    }
    for (const auto& v : values)
      if (v.empty()) throw SceneError(fmt::format("--set '{}': empty value in the list", item));
    std::set<std::string> seen;
    for (const auto& v : values)
      if (!seen.insert(v).second) throw SceneError(fmt::format("--set {}: value {} given twice", key, v));
    plan.axes.push_back({key, values, {}});
  }
  if (keys.count("breaking.seed"))
    throw SceneError("--set breaking.seed: the sweep sets it from --seeds; use --seeds instead");
  if (opt.redraw && keys.count("specimen.seed"))
    throw SceneError("--set specimen.seed with --redraw-structure: the sweep sets it from --seeds");
  if (opt.reuse && opt.redraw) throw SceneError("--reuse-structure and --redraw-structure exclude each other");
  const bool user_threads = keys.count("run.threads") > 0;

  // Folder labels: the last component of the key unless two axes (or "seed") would collide.
  std::map<std::string, int> uses;
  for (const auto& a : plan.axes) ++uses[a.key.substr(a.key.rfind('.') + 1)];
  for (auto& a : plan.axes) {
    const std::string shortk = a.key.substr(a.key.rfind('.') + 1);
    a.label = (uses[shortk] > 1 || shortk == "seed") ? a.key : shortk;
  }
  plan.seeds = parse_seeds(opt.seeds);

  // Product of the axes (first axis outermost, last fastest), then the seeds innermost.
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const unsigned threads = std::max(1u, cores / std::max(1u, opt.concurrent));
  std::size_t points = 1;
  for (const auto& a : plan.axes) points *= a.values.size();
  for (std::size_t p = 0; p < points; ++p) {
    std::vector<std::size_t> idx(plan.axes.size(), 0);
    std::size_t rest = p;
    for (std::size_t a = plan.axes.size(); a-- > 0;) {
      idx[a] = rest % plan.axes[a].values.size();
      rest /= plan.axes[a].values.size();
    }
    for (const auto seed : plan.seeds) {
      Run r;
      r.seed = seed;
      r.scene = opt.scene;
      std::string rel;
      r.overrides = plan.fixed;
      for (std::size_t a = 0; a < plan.axes.size(); ++a) {
        const auto& ax = plan.axes[a];
        const std::string& v = ax.values[idx[a]];
        r.point.emplace_back(ax.key, v);
        r.overrides.push_back(ax.key + "=" + v);
        rel += ax.label + "=" + folder_value(v) + "/";
      }
      rel += fmt::format("seed={}", seed);
      r.rel = rel;
      r.overrides.push_back(fmt::format("breaking.seed={}", seed));
      if (opt.redraw) r.overrides.push_back(fmt::format("specimen.seed={}", seed));
      if (!user_threads) r.overrides.push_back(fmt::format("run.threads={}", threads));
      plan.runs.push_back(std::move(r));
    }
  }
  std::set<std::string> rels;
  for (const auto& r : plan.runs)
    if (!rels.insert(r.rel).second)
      throw SceneError(fmt::format("sweep: two runs would share the folder {} (values that differ only in "
                                   "characters replaced by '_')", r.rel));
  return plan;
}

nlohmann::json sweep_manifest(const SweepRequest& opt, const SweepPlan& plan) {
  nlohmann::json j;
  j["scene"] = opt.scene;
  j["structure"] = opt.redraw ? "redraw" : "reuse";
  j["fixed"] = plan.fixed;
  j["jobs"] = opt.jobs;
  nlohmann::json axes = nlohmann::json::array();
  for (const auto& a : plan.axes) axes.push_back({{"key", a.key}, {"values", a.values}, {"folder_label", a.label}});
  j["axes"] = axes;
  j["seeds"] = plan.seeds;
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& r : plan.runs) {
    nlohmann::json point = nlohmann::json::object();
    for (const auto& [k, v] : r.point) point[k] = v;
    nlohmann::json jr = {{"dir", r.rel}, {"seed", r.seed}, {"point", point}, {"overrides", r.overrides},
                         {"status", status_name(r.status)}};
    if (r.status == Run::Status::done || r.status == Run::Status::failed) {
      jr["exit_code"] = r.exit_code;
      jr["wall_s"] = r.wall_s;
    }
    if (r.status == Run::Status::failed) jr["log"] = r.rel + ".log";
    if (r.rank > 0) jr["mpi_rank"] = r.rank;
    runs.push_back(jr);
  }
  j["runs"] = runs;
  return j;
}

void check_manifest(const fs::path& path, const nlohmann::json& now) {
  if (!fs::exists(path)) return;
  std::ifstream in(path);
  nlohmann::json old;
  try {
    in >> old;
  } catch (const std::exception&) {
    old = nlohmann::json::object();
  }
  if (old.value("scene", std::string()) != now["scene"].get<std::string>() || old.value("fixed", nlohmann::json()) != now["fixed"] ||
      old.value("structure", std::string()) != now["structure"].get<std::string>())
    throw SceneError(fmt::format(
        "{}: holds a sweep of another scene, fixed --set values or structure mode; resuming would mix "
        "ensembles (use another -o, or --force)",
        path.string()));
}

std::size_t mark_complete(std::vector<Run>& runs, const fs::path& root) {
  std::size_t n = 0;
  for (auto& r : runs)
    if (run_complete(root / r.rel)) {
      r.status = Run::Status::complete;
      ++n;
    }
  return n;
}

}  // namespace crackle::ensemble
