#include "analysis/histogram.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace crackle::analysis {
namespace {

/// Fills counts/density/... from edges; `bin_of` maps a sample to a bin index or −1.
template <class T, class BinOf>
void fill(Histogram& h, const std::vector<T>& x, BinOf bin_of) {
  const std::size_t K = h.edges.size() - 1;
  h.counts.assign(K, 0);
  std::vector<double> sum(K, 0.0);
  h.n_total = x.size();
  for (const T v : x) {
    const long k = bin_of(v);
    if (k < 0) continue;
    ++h.counts[static_cast<std::size_t>(k)];
    sum[static_cast<std::size_t>(k)] += static_cast<double>(v);
  }
  const double n = static_cast<double>(h.n_total);
  h.width.resize(K);
  h.density.resize(K);
  h.error.resize(K);
  h.mean.resize(K);
  for (std::size_t k = 0; k < K; ++k) {
    h.width[k] = h.edges[k + 1] - h.edges[k];
    const double c = static_cast<double>(h.counts[k]);
    h.density[k] = n > 0 ? c / (n * h.width[k]) : 0.0;
    h.error[k] = n > 0 ? std::sqrt(c) / (n * h.width[k]) : 0.0;
    h.mean[k] = h.counts[k] ? sum[k] / c : std::numeric_limits<double>::quiet_NaN();
  }
}

long find_bin(const std::vector<double>& edges, double v) {
  if (!(v >= edges.front()) || !(v < edges.back())) return -1;
  const auto it = std::upper_bound(edges.begin(), edges.end(), v);
  return static_cast<long>(it - edges.begin()) - 1;
}

}  // namespace

Histogram log_bins_int(const std::vector<std::int64_t>& x, int bins_per_decade, std::int64_t x_lo, std::int64_t x_sup) {
  if (bins_per_decade <= 0 || x_lo < 1) throw std::invalid_argument("log_bins_int: need b > 0 and x_lo ≥ 1");
  if (x_sup <= 0) x_sup = x.empty() ? x_lo : std::max(x_lo, *std::max_element(x.begin(), x.end()));
  Histogram h;
  h.integer = true;
  const double b = static_cast<double>(bins_per_decade);
  for (int k = 0;; ++k) {
    const double raw = static_cast<double>(x_lo) * std::pow(10.0, static_cast<double>(k) / b);
    const double e = std::ceil(std::round(raw * 1e9) / 1e9);
    if (e > static_cast<double>(x_sup)) break;
    if (h.edges.empty() || e > h.edges.back()) h.edges.push_back(e);
  }
  h.edges.push_back(static_cast<double>(x_sup + 1));
  fill(h, x, [&](std::int64_t v) { return find_bin(h.edges, static_cast<double>(v)); });
  for (std::size_t k = 0; k + 1 < h.edges.size(); ++k) h.center.push_back(std::sqrt(h.edges[k] * (h.edges[k + 1] - 1.0)));
  return h;
}

Histogram log_bins(const std::vector<double>& x, int bins_per_decade, double x_lo) {
  if (bins_per_decade <= 0) throw std::invalid_argument("log_bins: need b > 0");
  if (x.empty()) throw std::invalid_argument("log_bins: no samples");
  const double xmax = *std::max_element(x.begin(), x.end());
  if (x_lo <= 0.0) x_lo = *std::min_element(x.begin(), x.end());
  if (!(x_lo > 0.0)) throw std::invalid_argument("log_bins: needs positive samples");
  Histogram h;
  const double b = static_cast<double>(bins_per_decade);
  for (int k = 0;; ++k) {
    const double e = x_lo * std::pow(10.0, static_cast<double>(k) / b);
    h.edges.push_back(e);
    if (e > xmax) break;
  }
  if (h.edges.size() < 2) h.edges.push_back(x_lo * std::pow(10.0, 1.0 / b));
  fill(h, x, [&](double v) { return find_bin(h.edges, v); });
  for (std::size_t k = 0; k + 1 < h.edges.size(); ++k) h.center.push_back(std::sqrt(h.edges[k] * h.edges[k + 1]));
  return h;
}

Histogram linear_bins(const std::vector<double>& x, std::size_t n_bins, double lo, double hi) {
  if (n_bins == 0) throw std::invalid_argument("linear_bins: n_bins must be > 0");
  if (lo == hi) {
    if (x.empty()) throw std::invalid_argument("linear_bins: no samples to set the range");
    lo = *std::min_element(x.begin(), x.end());
    hi = *std::max_element(x.begin(), x.end());
    if (lo == hi) hi = lo + 1.0;
  }
  Histogram h;
  const double w = (hi - lo) / static_cast<double>(n_bins);
  for (std::size_t k = 0; k <= n_bins; ++k) h.edges.push_back(lo + w * static_cast<double>(k));
  h.edges.back() = hi;
  fill(h, x, [&](double v) -> long {
    if (v == hi) return static_cast<long>(n_bins) - 1;
    return find_bin(h.edges, v);
  });
  for (std::size_t k = 0; k < n_bins; ++k) h.center.push_back(0.5 * (h.edges[k] + h.edges[k + 1]));
  return h;
}

Histogram linear_bins_int(const std::vector<std::int64_t>& x, std::int64_t width, std::int64_t x_lo, std::int64_t x_sup) {
  if (width <= 0) throw std::invalid_argument("linear_bins_int: width must be > 0");
  if (x_sup <= 0) x_sup = x.empty() ? x_lo : std::max(x_lo, *std::max_element(x.begin(), x.end()));
  Histogram h;
  h.integer = true;
  for (std::int64_t e = x_lo; e <= x_sup; e += width) h.edges.push_back(static_cast<double>(e));
  h.edges.push_back(static_cast<double>(x_sup + 1));
  fill(h, x, [&](std::int64_t v) { return find_bin(h.edges, static_cast<double>(v)); });
  for (std::size_t k = 0; k + 1 < h.edges.size(); ++k) h.center.push_back(0.5 * (h.edges[k] + h.edges[k + 1] - 1.0));
  return h;
}

}  // namespace crackle::analysis
