// Densities for plots and secondary fits: log-binned (integer-aware or continuous) and linear
// histograms with counts and Poisson errors (docs/statistics.md §5).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace crackle::analysis {

/// Bin k is [edges[k], edges[k+1]). For integer bins it holds the integers edges[k]..edges[k+1]−1.
struct Histogram {
  std::vector<double> edges;     ///< K+1 edges
  std::vector<long> counts;      ///< c_k
  std::vector<double> width;     ///< integer bins: number of integers; continuous: e_{k+1} − e_k
  std::vector<double> density;   ///< c_k / (n_total · width_k)
  std::vector<double> error;     ///< Poisson: sqrt(c_k) / (n_total · width_k); σ(ln p_k) = 1/√c_k
  std::vector<double> center;    ///< plot position: geometric (log bins) or arithmetic (linear) centre
  std::vector<double> mean;      ///< mean of the samples inside the bin (NaN if empty)
  std::size_t n_total = 0;       ///< all samples, including those outside the binned range
  bool integer = false;
  [[nodiscard]] std::size_t size() const { return counts.size(); }
};

/// Integer-aware log bins (Milojević's partial logarithmic binning).
/// Edges: e_k = ceil(round(x_lo · 10^{k/b}, 9 digits)), duplicates dropped, while e_k ≤ x_sup;
/// the last edge is x_sup + 1 so the last bin ends at the support maximum (x_sup = 0 → max(x)).
/// Small x automatically get single-integer bins. Width w_k = e_{k+1} − e_k integers;
/// density = c_k/(n_total · w_k) is the bin-averaged pmf, so Σ_k density_k w_k = fraction in range.
/// centre = sqrt(e_k (e_{k+1} − 1)).
Histogram log_bins_int(const std::vector<std::int64_t>& x, int bins_per_decade = 5, std::int64_t x_lo = 1,
                       std::int64_t x_sup = 0);

/// Continuous log bins: e_k = x_lo · 10^{k/b} for k = 0..K with e_K > max(x) (x_lo ≤ 0 → min(x));
/// density = c_k/(n_total (e_{k+1} − e_k)); centre = sqrt(e_k e_{k+1}). Samples < x_lo count in
/// n_total only.
Histogram log_bins(const std::vector<double>& x, int bins_per_decade = 5, double x_lo = 0.0);

/// Linear bins: n_bins equal bins on [lo, hi]; the last bin is closed so hi itself is counted.
/// lo == hi → [min, max] of the data.
Histogram linear_bins(const std::vector<double>& x, std::size_t n_bins, double lo = 0.0, double hi = 0.0);

/// Integer linear bins of `width` integers starting at x_lo (width 1 = the empirical pmf).
Histogram linear_bins_int(const std::vector<std::int64_t>& x, std::int64_t width = 1, std::int64_t x_lo = 1,
                          std::int64_t x_sup = 0);

}  // namespace crackle::analysis
