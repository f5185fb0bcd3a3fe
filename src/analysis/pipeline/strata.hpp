// The pipeline's groups: the runs of one (limit, m) form a stratum; pools are unions of strata
// (one m, high or low disorder, all m). Small statistics on samples. Internal to the pipeline.
#pragma once

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/pipeline/run_data.hpp"

namespace crackle::pipeline {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A JSON number, or null when not finite (JSON has no NaN).
inline nlohmann::json jnum(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

inline double mean_of(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}
inline double sd_of(const std::vector<double>& v) {
  if (v.size() < 2) return kNaN;
  const double mu = mean_of(v);
  double s = 0.0;
  for (const double x : v) s += (x - mu) * (x - mu);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}
template <class T>
double mean_int(const std::vector<T>& v) {
  if (v.empty()) return kNaN;
  double s = 0.0;
  for (const auto x : v) s += static_cast<double>(x);
  return s / static_cast<double>(v.size());
}

inline std::string m_label(double m) { return fmt::format("{:g}", m); }

// ------------------------------------------------------------------------------------------
// Groups, pools, strata.

using Strata = std::vector<std::vector<const RunData*>>;  ///< one stratum per (limit, m) group

struct Group {
  std::string limit;
  double m = 0.0;
  std::vector<const RunData*> runs;
  std::int64_t support = 0;  ///< max N over the runs: the support 1..N of Δ, l_CTJ, l_nucl
  double N_mean = 0.0, L_mean = 0.0, Lc_mean = 0.0;
};

template <class T, class Member>
std::vector<T> pooled(const Strata& s, Member member) {
  std::vector<T> out;
  for (const auto& st : s)
    for (const RunData* r : st) {
      const auto& v = member(*r);
      out.insert(out.end(), v.begin(), v.end());
    }
  return out;
}
inline std::size_t run_count(const Strata& s) {
  std::size_t n = 0;
  for (const auto& st : s) n += st.size();
  return n;
}

}  // namespace crackle::pipeline
