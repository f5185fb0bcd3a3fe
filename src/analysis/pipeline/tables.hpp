// The pipeline's tidy tables (one observation per row): CSV cells and tables, the fitted model
// curves evaluated on grids, and the histogram tables. Internal to the pipeline.
#pragma once

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/histogram.hpp"
#include "analysis/pipeline/fits.hpp"

namespace crackle::pipeline {

namespace an = crackle::analysis;

// ------------------------------------------------------------------------------------------
// Tidy CSV with text and number cells.

inline std::string cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (const char c : s) q += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}
inline std::string cell(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.10g}", v);
}
template <class I>
  requires std::is_integral_v<I>
std::string cell(I v) {
  return std::to_string(v);
}

struct Csv {
  std::vector<std::string> cols;
  std::vector<std::vector<std::string>> rows;
  template <class... A>
  void row(const A&... a) {
    rows.push_back({cell(a)...});
    if (rows.back().size() != cols.size()) throw std::logic_error("Csv::row: width differs from the header");
  }
  void write(const std::filesystem::path& p) const {
    std::ofstream out(p);
    for (std::size_t i = 0; i < cols.size(); ++i) out << (i ? "," : "") << cols[i];
    out << "\n";
    for (const auto& r : rows) {
      for (std::size_t i = 0; i < r.size(); ++i) out << (i ? "," : "") << r[i];
      out << "\n";
    }
    if (!out) throw std::runtime_error(p.string() + ": write failed");
  }
};


// ------------------------------------------------------------------------------------------
// Model curves (evaluated here so the figure scripts only draw).

struct Curves {
  Csv csv{{"limit", "pool", "m", "observable", "model", "method", "x", "y", "x_frac", "y_frac"}, {}};
  void add(const FitRecord& f, const std::vector<double>& x, const std::function<double(double)>& y, double scale) {
    if (f.status != "ok") return;
    for (const double xi : x) {
      const double yi = y(xi);
      // Subnormal densities are dropped: they are invisible on any axis, and many CSV readers
      // (std::stod among them) reject them as out of range.
      if (!std::isfinite(yi) || (yi != 0.0 && std::abs(yi) < std::numeric_limits<double>::min())) continue;
      csv.row(f.limit, f.pool, f.m, f.observable, f.model, f.method, xi, yi, xi / scale, yi * scale);
    }
  }
};

inline std::vector<double> int_grid(std::int64_t lo, std::int64_t hi) {
  std::vector<double> g;
  for (std::int64_t k = lo; k <= hi; ++k) g.push_back(static_cast<double>(k));
  return g;
}
inline std::vector<double> log_grid(double lo, double hi, std::size_t n = 200) {
  std::vector<double> g;
  if (!(lo > 0.0) || !(hi > lo)) return g;
  for (std::size_t i = 0; i < n; ++i)
    g.push_back(lo * std::pow(hi / lo, static_cast<double>(i) / static_cast<double>(n - 1)));
  return g;
}

// ------------------------------------------------------------------------------------------
// Histograms.

struct HistTable {
  Csv csv{{"limit", "pool", "m", "variant", "bin_lo", "bin_hi", "x", "x_mean", "width", "count", "n_total", "density",
           "error", "x_frac", "density_frac"},
          {}};
  /// `scale` converts lengths in beams to fractions of the cross-section (x/N, density·N).
  void add(const std::string& limit, const std::string& pool, double m, const std::string& variant,
           const an::Histogram& h, double scale = 1.0) {
    for (std::size_t k = 0; k < h.size(); ++k)
      csv.row(limit, pool, m, variant, h.edges[k], h.edges[k + 1], h.center[k], h.mean[k], h.width[k], h.counts[k],
              h.n_total, h.density[k], h.error[k], h.center[k] / scale, h.density[k] * scale);
  }
};

}  // namespace crackle::pipeline
