#include "analysis/pipeline/fits.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <thread>

#include "analysis/fit_models.hpp"
#include "analysis/fit_powerlaw.hpp"
#include "analysis/optimize.hpp"
#include "analysis/random.hpp"

namespace crackle::pipeline {

namespace an = crackle::analysis;

std::uint64_t name_hash(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const char c : s) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
  return h;
}

Boot bootstrap(const Strata& strata, const Estimator& est, std::size_t n_params, std::size_t B, std::uint64_t seed,
               unsigned threads) {
  Boot res;
  try {
    res.est = est(strata);
  } catch (const std::exception& e) {
    res.error = e.what();
    return res;
  }
  res.sd.assign(n_params, kNaN);
  // Resampling needs a stratum with two runs at least; otherwise every replicate is the original.
  const bool any = std::any_of(strata.begin(), strata.end(), [](const auto& st) { return st.size() >= 2; });
  if (B == 0 || !any) return res;
  std::vector<std::optional<std::vector<double>>> reps(B);
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t b = next++; b < B; b = next++) {
      an::Rng rng(seed, b);
      Strata s(strata.size());
      for (std::size_t i = 0; i < strata.size(); ++i)
        for (std::size_t k = 0; k < strata[i].size(); ++k) s[i].push_back(strata[i][rng.index(strata[i].size())]);
      try {
        reps[b] = est(s);
      } catch (const std::exception&) {
        reps[b].reset();
      }
    }
  };
  const unsigned nt = std::max(1u, std::min<unsigned>(threads, static_cast<unsigned>(B)));
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < nt; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  for (std::size_t p = 0; p < n_params; ++p) {
    std::vector<double> v;
    for (const auto& r : reps)
      if (r && p < r->size() && std::isfinite((*r)[p])) v.push_back((*r)[p]);
    res.sd[p] = sd_of(v);
  }
  for (const auto& r : reps) (r ? res.ok : res.failed) += 1;
  return res;
}

void flag_degenerate(FitRecord& f) {
  json deg = json::object();
  auto check = [&](const std::string& name, double lo, double hi, const char* why) {
    const double v = f.value(name);
    if (std::isfinite(v) && (v <= lo || v >= hi)) deg[name] = fmt::format("{} = {:.4g} {}", name, v, why);
    if (!std::isfinite(v) && std::find(f.names.begin(), f.names.end(), name) != f.names.end())
      deg[name] = fmt::format("{} is not finite", name);
  };
  const std::string& mo = f.model;
  if (mo == "powerlaw_stretched_cutoff" || mo == "powerlaw_exp_cutoff" || mo == "powerlaw_stretched_cutoff_shared") {
    if (f.observable == "waiting_time" || f.observable == "waiting_load")  // τ ≪ 0 with δ → 0 mimics a hump: not a decaying power law
      check("tau", -5.0, 19.5, "(τ < −5: a hump, not a decaying power law; or at the bound 20)");
    else
      check("tau", -19.5, 19.5, "(at the search bound ±20)");
    if (mo != "powerlaw_exp_cutoff") check("delta", 2e-3, 49.0, "(at the search bound (0.001, 50))");
    check("b", 1e-3, 1e8, "(cutoff beyond any resolvable scale)");
    check("a", 0.0, 1e300, "(normalisation out of range)");
  } else if (mo == "mixture_powerlaw_exp") {
    check("gamma", -9.5, 29.5, "(at the search bound (−10, 30))");
    check("b", 1.1e-3, 1e6, "(at the search bound)");
  } else if (mo == "powerlaw_bounded") {
    check("tau", -19.5, 49.5, "(at the search bound)");
  } else if (mo == "gamma_truncated") {
    check("k", 1e-6, 1e6, "(shape → 0 or ∞)");
  } else if (mo == "offset_powerlaw") {
    check("mu", 0.0101, 9.99, "(at the search bound [0.01, 10])");
    const double A = f.value("A");
    if (std::isfinite(A) && A <= 0.0)
      deg["A"] = fmt::format("A = {:.4g} (D does not fall with m: not the form B + A m^−μ, A > 0)", A);
  } else if (mo == "collapse") {
    check("f_tau", -19.5, 19.5, "(at the search bound ±20)");
    check("f_delta", 2e-3, 49.0, "(at the search bound (0.001, 50))");
    check("f_b", 1e-6, 1e8, "(cutoff beyond any resolvable scale)");
    check("f_a", 0.0, 1e300, "(normalisation out of range)");
    check("alpha", -20.0, 20.0, "(no collapse)");
  }
  if (f.observable == "damage_profile") {
    check("r0", 1e-4, 100.0, "(L_c units: beyond the bar or below one beam)");
    check("rho", -15.0, 15.0, "(runaway exponent)");
  }
  // Fits whose parameters only mean something together: with one at the edge there is no interior
  // optimum, and none of them is a result (D(m) = B + A m^−μ, d(r), and a collapse without an α).
  const bool joint = mo == "offset_powerlaw" || f.observable == "damage_profile" || (mo == "collapse" && deg.contains("alpha"));
  if (joint && !deg.empty()) {
    const std::string why = deg.begin().value().get<std::string>();
    for (const auto& nm : f.names)
      if (!deg.contains(nm)) deg[nm] = "fit degenerate (" + why + ")";
  }
  if (!deg.empty()) f.extra["degenerate"] = deg;
}

FitRecord make_fit(const FitMeta& meta, const std::vector<std::string>& names, const Strata& strata,
                   const Estimator& est, const PipelineOptions& opt, unsigned threads) {
  FitRecord f;
  f.limit = meta.limit;
  f.pool = meta.pool;
  f.m = meta.m;
  f.observable = meta.observable;
  f.model = meta.model;
  f.method = meta.method;
  f.names = names;
  f.runs = run_count(strata);
  const std::size_t k = names.size();
  const std::uint64_t seed =
      opt.seed ^ name_hash(meta.limit + "|" + meta.pool + "|" + m_label(meta.m) + "|" + meta.observable + "|" +
                           meta.model + "|" + meta.method);
  const Boot b = bootstrap(strata, est, k, opt.bootstrap, seed, threads);
  f.values.assign(k, kNaN);
  f.se_fit.assign(k, kNaN);
  f.se_boot.assign(k, kNaN);
  if (!b.error.empty()) {
    f.status = "failed: " + b.error;
    return f;
  }
  for (std::size_t i = 0; i < k; ++i) {
    f.values[i] = b.est[i];
    if (b.est.size() >= 2 * k) f.se_fit[i] = b.est[k + i];
    f.se_boot[i] = b.sd[i];
  }
  if (b.est.size() >= 2 * k + 2) {
    f.n = b.est[2 * k];
    f.log_likelihood = b.est[2 * k + 1];
  }
  f.boot_ok = b.ok;
  f.boot_failed = b.failed;
  flag_degenerate(f);
  return f;
}

json fit_json(const FitRecord& f) {
  json params = json::object();
  for (std::size_t i = 0; i < f.names.size(); ++i)
    params[f.names[i]] = {{"value", jnum(f.values[i])}, {"se_fit", jnum(f.se_fit[i])}, {"se_boot", jnum(f.se_boot[i])}};
  json j = {{"limit", f.limit}, {"pool", f.pool}, {"m", jnum(f.m)}, {"observable", f.observable},
            {"model", f.model}, {"method", f.method}, {"params", params}, {"n", jnum(f.n)},
            {"log_likelihood", jnum(f.log_likelihood)}, {"runs", f.runs}, {"bootstrap_ok", f.boot_ok},
            {"bootstrap_failed", f.boot_failed}, {"status", f.status}};
  if (!f.extra.empty()) j["extra"] = f.extra;
  return j;
}

JointFit fit_joint_cutoff(const std::vector<std::vector<std::int64_t>>& samples, const std::vector<std::int64_t>& support,
                          const std::vector<double>& tau0, const std::vector<double>& delta0,
                          const std::vector<double>& b0) {
  const std::size_t M = samples.size();
  struct Counts {
    std::vector<double> c;
    double n = 0, s1 = 0, mean = 0;
  };
  std::vector<Counts> cs(M);
  for (std::size_t i = 0; i < M; ++i) {
    cs[i].c.assign(static_cast<std::size_t>(support[i]) + 1, 0.0);
    for (const auto v : samples[i])
      if (v >= 1 && v <= support[i]) {
        cs[i].c[static_cast<std::size_t>(v)] += 1.0;
        cs[i].n += 1.0;
        cs[i].s1 += std::log(static_cast<double>(v));
        cs[i].mean += static_cast<double>(v);
      }
    if (cs[i].n < 3) throw std::invalid_argument("joint fit: < 3 bursts at one m");
    cs[i].mean /= cs[i].n;
  }
  const an::Objective nll = [&](const std::vector<double>& p) {
    const double tau = p[0], d = std::exp(p[1]);
    if (!(tau > -20.0 && tau < 20.0) || !(d > 1e-3 && d < 50.0)) return std::numeric_limits<double>::infinity();
    double s = 0.0;
    for (std::size_t i = 0; i < M; ++i) {
      const double b = std::exp(p[2 + i]);
      double t = 0.0;
      for (std::size_t k = 1; k < cs[i].c.size(); ++k)
        if (cs[i].c[k] > 0.0) t += cs[i].c[k] * std::pow(static_cast<double>(k) / b, d);
      s += cs[i].n * an::log_norm_cutoff_int(tau, b, d, 1, support[i]) + tau * cs[i].s1 + t;
    }
    return s;
  };
  std::vector<std::vector<double>> starts;
  const double tm = mean_of(tau0), dm = std::isfinite(mean_of(delta0)) ? mean_of(delta0) : 1.0;
  for (const double dt : {0.0, -0.3, 0.3}) {
    std::vector<double> s{std::isfinite(tm) ? tm + dt : 1.0 + dt, std::log(std::clamp(dm, 0.05, 20.0))};
    for (std::size_t i = 0; i < M; ++i) {
      const double b = (i < b0.size() && std::isfinite(b0[i]) && b0[i] > 0) ? b0[i] : cs[i].mean;
      s.push_back(std::log(std::clamp(b, 1e-3, 1e7)));
    }
    starts.push_back(s);
  }
  std::vector<double> step(2 + M, 0.3);
  step[0] = 0.2;
  an::NelderMeadOptions nm;
  nm.max_evals = 40000;
  const an::MinResult r = an::multistart(nll, starts, step, nm);
  JointFit j;
  j.tau = r.x[0];
  j.delta = std::exp(r.x[1]);
  j.ll = -r.f;
  for (std::size_t i = 0; i < M; ++i) j.b.push_back(std::exp(r.x[2 + i]));
  if (M >= 2) {
    std::vector<double> X, Y;
    for (std::size_t i = 0; i < M; ++i) {
      X.push_back(std::log(cs[i].mean));
      Y.push_back(std::log(j.b[i]));
    }
    const double mx = mean_of(X), my = mean_of(Y);
    double sxy = 0.0, sxx = 0.0;
    for (std::size_t i = 0; i < M; ++i) {
      sxy += (X[i] - mx) * (Y[i] - my);
      sxx += (X[i] - mx) * (X[i] - mx);
    }
    j.alpha_b = sxx > 0 ? sxy / sxx : kNaN;
  }
  return j;
}

}  // namespace crackle::pipeline
