// Bootstrap over independent runs: bursts, jumps and waiting times inside one run are correlated,
// so error bars come from resampling whole runs with replacement (docs/statistics.md §2.7, §3.10).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <vector>

#include "analysis/random.hpp"

namespace crackle::analysis {

struct BootstrapResult {
  std::vector<double> estimate;                  ///< the estimator on the original runs
  std::vector<double> mean, sd;                  ///< over the successful replicates
  std::vector<std::vector<double>> replicates;   ///< one row per successful replicate
  std::size_t failed = 0;                        ///< replicates whose estimator threw
};

/// Concatenates per-run sample vectors.
template <class T>
std::vector<T> pool_runs(const std::vector<std::vector<T>>& runs) {
  std::vector<T> out;
  for (const auto& r : runs) out.insert(out.end(), r.begin(), r.end());
  return out;
}

/// Resamples R runs with replacement B times. `estimator` receives the resampled runs as a
/// vector of per-run vectors and returns a parameter vector (same length every time); replicates
/// where it throws are counted in `failed` and left out. Deterministic for a given seed.
template <class T, class Estimator>
BootstrapResult bootstrap_runs(const std::vector<std::vector<T>>& runs, Estimator&& estimator, std::size_t B,
                               std::uint64_t seed) {
  BootstrapResult res;
  res.estimate = estimator(runs);
  Rng rng(seed);
  std::vector<std::vector<T>> sample(runs.size());
  for (std::size_t b = 0; b < B; ++b) {
    for (auto& s : sample) s = runs[rng.index(runs.size())];
    try {
      res.replicates.push_back(estimator(sample));
    } catch (const std::exception&) {
      ++res.failed;
    }
  }
  const std::size_t p = res.estimate.size();
  res.mean.assign(p, 0.0);
  res.sd.assign(p, 0.0);
  const double nb = static_cast<double>(res.replicates.size());
  for (const auto& r : res.replicates)
    for (std::size_t i = 0; i < p; ++i) res.mean[i] += r[i] / nb;
  for (const auto& r : res.replicates)
    for (std::size_t i = 0; i < p; ++i) res.sd[i] += (r[i] - res.mean[i]) * (r[i] - res.mean[i]);
  for (std::size_t i = 0; i < p; ++i) res.sd[i] = nb > 1 ? std::sqrt(res.sd[i] / (nb - 1.0)) : 0.0;
  return res;
}

}  // namespace crackle::analysis
