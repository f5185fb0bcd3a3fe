// Coverage of the bootstrap errors of `crackle fit` (issue 22): synthetic samples with known
// exponents, discrete and continuous, with and without a cutoff; in each of 100 replicates the
// fit with B bootstrap replicates must lie within 2 bootstrap standard deviations of the truth.
// For a normal estimator that happens with probability 0.954, so ≥ 90 of 100 fails by chance with
// probability ≈ 0.01 (binomial; fixed seeds make the outcome itself deterministic).
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/fit/dataset.hpp"

using namespace crackle::analysis;
using namespace crackle::analysis::fit;

namespace {

struct Case {
  Family family;
  bool discrete;
  std::optional<double> xmin;  ///< fixed x_min (the support of the generator), or the KS scan
  std::vector<double> truth;
  std::size_t n, B;
};

/// Number of replicates (of 100) whose every parameter lies within 2 sd of the truth, per
/// parameter.
std::vector<int> coverage(const Case& c, std::uint64_t seed) {
  const Model gen(c.family,
                  {c.discrete, c.xmin.value_or(1.0), std::numeric_limits<double>::infinity()},
                  c.truth);
  const Sampler s(gen);
  std::vector<int> hits(c.truth.size(), 0);
  for (std::uint64_t rep = 0; rep < 100; ++rep) {
    Rng rng(seed, rep);
    Sample smp;
    smp.source = "synthetic";
    smp.x.resize(c.n);
    for (auto& v : smp.x) v = s(rng);
    FitOptions o;
    o.discrete = c.discrete;
    o.xmin = c.xmin;
    o.bootstrap = c.B;
    o.gof = 0;
    o.seed = seed + 1000 + rep;
    o.threads = 1;
    o.models = {c.family};
    const FitResult r = fit_dataset(smp, o);
    const ModelResult* m = nullptr;
    for (const auto& mm : r.models)
      if (mm.family == c.family) m = &mm;
    if (!m || !m->ok) continue;
    for (std::size_t i = 0; i < c.truth.size(); ++i)
      if (std::abs(m->params[i].value - c.truth[i]) <= 2.0 * m->params[i].sd) ++hits[i];
  }
  return hits;
}

}  // namespace

TEST(FitCoverage, DiscretePowerLawWithKsXmin) {
  for (const int h : coverage({Family::power_law, true, std::nullopt, {2.5}, 600, 40}, 1))
    EXPECT_GE(h, 90) << "replicates of 100 within 2 bootstrap sd";
}

TEST(FitCoverage, ContinuousPowerLawWithKsXmin) {
  for (const int h : coverage({Family::power_law, false, std::nullopt, {2.2}, 600, 40}, 2))
    EXPECT_GE(h, 90) << "replicates of 100 within 2 bootstrap sd";
}

TEST(FitCoverage, DiscretePowerLawWithExponentialCutoff) {
  for (const int h : coverage({Family::exp_cutoff, true, 1.0, {1.5, 0.01}, 1500, 30}, 3))
    EXPECT_GE(h, 90) << "replicates of 100 within 2 bootstrap sd";
}

TEST(FitCoverage, ContinuousPowerLawWithExponentialCutoff) {
  for (const int h : coverage({Family::exp_cutoff, false, 1.0, {1.6, 0.02}, 1500, 30}, 4))
    EXPECT_GE(h, 90) << "replicates of 100 within 2 bootstrap sd";
}
