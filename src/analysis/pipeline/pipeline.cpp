// The analysis proper: groups, pools, every fit of the paper's figures with bootstrap errors,
// the collapse, D(m), the validation rows; written to OUT/ atomically.
#include "analysis/pipeline/pipeline.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include "analysis/bootstrap.hpp"
#include "analysis/collapse.hpp"
#include "analysis/fit_models.hpp"
#include "analysis/fit_powerlaw.hpp"
#include "analysis/histogram.hpp"
#include "analysis/optimize.hpp"
#include "analysis/pipeline/fits.hpp"
#include "analysis/pipeline/strata.hpp"
#include "analysis/pipeline/tables.hpp"
#include "scene/scene.hpp"

namespace crackle::pipeline {

namespace fs = std::filesystem;
namespace an = crackle::analysis;
using nlohmann::json;

namespace {

// ------------------------------------------------------------------------------------------
// The analysis proper.

struct Output {
  std::deque<FitRecord> fits;  ///< a deque: references stay valid while fits are added
  Curves curves;
  HistTable burst_size, waiting, ctj, nucl;
  Csv collapse_pts{{"limit", "m", "x", "y", "dy_log", "count"}, {}};
  Csv profile{{"limit", "m", "r", "r_over_Lc", "broken", "runs", "d", "se"}, {}};
  Csv dvm{{"limit", "m", "runs", "D_mean", "D_sd", "D_se", "D_sigma_run"}, {}};
  json limits = json::object();
  std::vector<std::string> warnings;

  const FitRecord* find(const std::string& limit, const std::string& pool, double m, const std::string& obs,
                        const std::string& model, const std::string& method) const {
    for (const auto& f : fits)
      if (f.limit == limit && f.pool == pool && f.observable == obs && f.model == model && f.method == method &&
          (pool != "m" || f.m == m))
        return &f;
    return nullptr;
  }
};

/// The fitted f(x) = a x^−τ e^−(x/b)^δ of a power law × stretched exponential record, times
/// factor (the figure curves of every such fit).
std::function<double(double)> stretched_cutoff(const FitRecord& f, double factor = 1.0) {
  return [t = f.value("tau"), b = f.value("b"), d = f.value("delta"), a = f.value("a"), factor](double x) {
    return factor * a * std::pow(x, -t) * std::exp(-std::pow(x / b, d));
  };
}

/// σ of one run's D for the D(m) fit: the run-to-run standard deviation within its m, floored at
/// one beam (1/N) so a single run or identical runs do not get infinite weight. Fitting the
/// per-run values with this σ gives the same (B, A, μ) as fitting the per-m means with σ/√M, and
/// works with three values of m (the fit needs four points).
double d_sigma(const std::vector<double>& D, double N) {
  const double sd = D.size() >= 2 ? sd_of(D) : kNaN;
  return std::isfinite(sd) ? std::max(sd, 1.0 / N) : 1.0 / N;
}

std::vector<double> d_of_runs(const std::vector<const RunData*>& runs) {
  std::vector<double> D;
  for (const RunData* r : runs)
    if (r->has_peak) D.push_back(r->D);
  return D;
}

struct Analysis {
  Analysis(const PipelineOptions& o, unsigned t) : opt(o), nob(o), threads(t) { nob.bootstrap = 0; }
  const PipelineOptions& opt;
  PipelineOptions nob;  ///< the same without bootstrap (least-squares fits, kept only for comparison)
  unsigned threads;
  std::vector<Group> groups;
  Output out;

  FitRecord& add(FitRecord f) {
    out.fits.push_back(std::move(f));
    return out.fits.back();
  }

  // ---- per group
  void group_fits(const Group& g) {
    const Strata S{g.runs};
    const std::int64_t N = g.support;
    const double scale = g.N_mean;
    const std::string lim = g.limit;
    auto meta = [&](const char* obs, const char* model, const char* method) {
      return FitMeta{lim, "m", g.m, obs, model, method};
    };
    auto cutoff_vec = [](const an::CutoffFit& f) {
      return std::vector<double>{f.tau, f.b, f.delta, f.a, f.se_tau, f.se_b, f.se_delta, kNaN,
                                 static_cast<double>(f.n), f.log_likelihood};
    };
    auto sizes = [](const RunData& r) -> const std::vector<std::int64_t>& { return r.sizes; };
    auto sizes_all = [](const RunData& r) -> const std::vector<std::int64_t>& { return r.sizes_all; };

    // Burst size Δ (coherence-filtered): MLE of f on 1..N; the paper's LSQ on log bins beside it.
    {
      const auto x = pooled<std::int64_t>(S, sizes);
      const auto xa = pooled<std::int64_t>(S, sizes_all);
      if (!x.empty()) out.burst_size.add(lim, "m", g.m, "filtered", an::log_bins_int(x, opt.bins_per_decade, 1, N));
      if (!xa.empty()) out.burst_size.add(lim, "m", g.m, "unfiltered", an::log_bins_int(xa, opt.bins_per_decade, 1, N));
      auto& f = add(make_fit(meta("burst_size", "powerlaw_stretched_cutoff", "mle"), {"tau", "b", "delta", "a"}, S,
                             [=](const Strata& s) { return cutoff_vec(an::fit_cutoff_int(pooled<std::int64_t>(s, sizes), 1, N)); },
                             opt, threads));
      out.curves.add(f, int_grid(1, N), stretched_cutoff(f), 1.0);
      FitRecord l = make_fit(meta("burst_size", "powerlaw_stretched_cutoff", "lsq_logbins"), {"tau", "b", "delta", "a"}, S,
                             [=, this](const Strata& s) {
                               return cutoff_vec(an::fit_cutoff_logbins(an::log_bins_int(pooled<std::int64_t>(s, sizes), opt.bins_per_decade, 1, N)));
                             },
                             nob, threads);
      auto& lr = add(std::move(l));
      out.curves.add(lr, log_grid(1.0, static_cast<double>(N)), stretched_cutoff(lr), 1.0);
    }

    // Quasi-static avalanches (breaks per load advance, no time window, docs/analysis.md): the
    // same MLE of f on 1..N, in quasi-static ensembles only.
    {
      auto aval = [](const RunData& r) -> const std::vector<std::int64_t>& { return r.avalanches; };
      const auto x = pooled<std::int64_t>(S, aval);
      if (!x.empty()) {
        out.burst_size.add(lim, "m", g.m, "avalanche", an::log_bins_int(x, opt.bins_per_decade, 1, N));
        auto& f = add(make_fit(meta("avalanche_size", "powerlaw_stretched_cutoff", "mle"), {"tau", "b", "delta", "a"}, S,
                               [=](const Strata& s) { return cutoff_vec(an::fit_cutoff_int(pooled<std::int64_t>(s, aval), 1, N)); },
                               opt, threads));
        f.extra["single_fraction"] = static_cast<double>(std::count(x.begin(), x.end(), std::int64_t{1})) / static_cast<double>(x.size());
        f.extra["mean_size"] = mean_int(x);
        out.curves.add(f, int_grid(1, N), stretched_cutoff(f), 1.0);
      }
    }

    // Waiting times T (end-to-start on the unfiltered sequence), T ≥ T_min.
    {
      double tmin = 0.0;
      for (const RunData* r : g.runs) tmin = std::max(tmin, r->t_corr);
      tmin *= std::max(1.0, opt.t_min_factor);
      auto wt = [](const RunData& r) -> const std::vector<double>& { return r.waiting; };
      auto wss = [](const RunData& r) -> const std::vector<double>& { return r.waiting_ss; };
      auto wf = [](const RunData& r) -> const std::vector<double>& { return r.waiting_filtered; };
      const auto T = pooled<double>(S, wt);
      if (!T.empty()) out.waiting.add(lim, "m", g.m, "end_to_start", an::log_bins(T, opt.bins_per_decade, tmin));
      if (const auto v = pooled<double>(S, wss); !v.empty())
        out.waiting.add(lim, "m", g.m, "start_to_start", an::log_bins(v, opt.bins_per_decade, tmin));
      if (const auto v = pooled<double>(S, wf); !v.empty())
        out.waiting.add(lim, "m", g.m, "filtered", an::log_bins(v, opt.bins_per_decade, tmin));
      waiting_fits(lim, "m", g.m, S, tmin);
      load_waiting(lim, "m", g.m, S);
    }

    // Crack-tip jumps: the paper's mixture a l^−γ + c e^−l/b, and power law × exponential cutoff.
    {
      auto lj = [](const RunData& r) -> const std::vector<std::int64_t>& { return r.ctj; };
      if (const auto l = pooled<std::int64_t>(S, lj); !l.empty())
        out.ctj.add(lim, "m", g.m, "all", an::log_bins_int(l, opt.bins_per_decade, 1, N), scale);
      length_fits(lim, "m", g.m, S, N, scale, "ctj", lj, true);
    }
    // Nucleation lengths in the window (from the FPZ top; from the tip kept as a variant).
    {
      auto ln = [](const RunData& r) -> const std::vector<std::int64_t>& { return r.nucl; };
      auto lt = [](const RunData& r) -> const std::vector<std::int64_t>& { return r.nucl_tip; };
      if (const auto l = pooled<std::int64_t>(S, ln); !l.empty())
        out.nucl.add(lim, "m", g.m, "from_fpz", an::log_bins_int(l, opt.bins_per_decade, 1, N), scale);
      if (const auto l = pooled<std::int64_t>(S, lt); !l.empty())
        out.nucl.add(lim, "m", g.m, "from_tip", an::log_bins_int(l, opt.bins_per_decade, 1, N), scale);
      length_fits(lim, "m", g.m, S, N, scale, "nucleation", ln, false);
    }
    // Damage profile d(r), r in units of L_c (r/N: beams are spread evenly along the line).
    {
      std::vector<an::DamageSnapshot> snaps;
      for (const RunData* r : g.runs)
        if (r->profile.taken) snaps.push_back(r->profile);
      if (!snaps.empty()) {
        const auto p = an::average_damage_profiles(snaps);
        for (std::size_t i = 0; i < p.r.size(); ++i)
          out.profile.row(lim, g.m, p.r[i], p.r[i] / scale, p.broken[i], p.runs[i], p.d[i], p.se[i]);
      }
      const double mm = g.m;
      auto& f = add(make_fit(meta("damage_profile", "powerlaw_exp_cutoff", "binomial_mle"), {"A", "rho", "r0", "omega"}, S,
                             [=](const Strata& s) {
                               std::vector<an::DamageSnapshot> sn;
                               for (const RunData* r : s[0])
                                 if (r->profile.taken) sn.push_back(r->profile);
                               if (sn.empty()) throw std::invalid_argument("no damage snapshot (crack never reached L_c/2)");
                               const auto p = an::average_damage_profiles(sn);
                               std::vector<double> rr;
                               for (const double v : p.r) rr.push_back(v / scale);
                               const auto q = an::fit_damage_profile(rr, p.broken, p.runs);
                               return std::vector<double>{q.A, q.rho, q.r0, q.rho / mm, q.se_A, q.se_rho, q.se_r0,
                                                          q.se_rho / mm, static_cast<double>(sn.size()), q.log_likelihood};
                             },
                             opt, threads));
      out.curves.add(f, log_grid(1.0 / scale, static_cast<double>(N) / scale),
                     [A = f.value("A"), rho = f.value("rho"), r0 = f.value("r0")](double r) {
                       return std::min(1.0, A * std::pow(r, -rho) * std::exp(-r / r0));
                     },
                     1.0);
    }
  }

  template <class Member>
  void length_fits(const std::string& lim, const std::string& pool, double m, const Strata& S, std::int64_t N,
                   double scale, const char* obs, Member member, bool mixture) {
    FitMeta base{lim, pool, m, obs, "", ""};
    auto mk = [&](const char* model, const char* method) {
      FitMeta x = base;
      x.model = model;
      x.method = method;
      return x;
    };
    auto& t = add(make_fit(mk("powerlaw_exp_cutoff", "mle"), {"tau", "b", "a"}, S,
                           [=](const Strata& s) {
                             const auto f = an::fit_cutoff_int(pooled<std::int64_t>(s, member), 1, N, 1.0);
                             return std::vector<double>{f.tau, f.b, f.a, f.se_tau, f.se_b, kNaN,
                                                        static_cast<double>(f.n), f.log_likelihood};
                           },
                           opt, threads));
    curves_int(t, N, scale, [tau = t.value("tau"), b = t.value("b"), a = t.value("a")](double k) {
      return a * std::pow(k, -tau) * std::exp(-k / b);
    });
    if (mixture) {
      auto& x = add(make_fit(mk("mixture_powerlaw_exp", "mle"), {"gamma", "b", "w", "a", "c"}, S,
                             [=](const Strata& s) {
                               const auto f = an::fit_ctj_mixture(pooled<std::int64_t>(s, member), N, 1);
                               return std::vector<double>{f.gamma, f.b, f.w, f.a, f.c, f.se_gamma, f.se_b, f.se_w, kNaN,
                                                          kNaN, static_cast<double>(f.n), f.log_likelihood};
                             },
                             opt, threads));
      // The paper's form a l^−γ + c e^−l/b (fit_ctj_mixture defines c for e^{−l/b}).
      curves_int(x, N, scale, [g = x.value("gamma"), b = x.value("b"), a = x.value("a"), c = x.value("c")](double k) {
        return a * std::pow(k, -g) + c * std::exp(-k / b);
      });
    } else {
      auto& p = add(make_fit(mk("powerlaw_bounded", "mle"), {"tau"}, S,
                             [=](const Strata& s) {
                               const auto f = an::fit_bounded_powerlaw(pooled<std::int64_t>(s, member), 1, N);
                               return std::vector<double>{f.alpha, f.sigma, static_cast<double>(f.n_tail),
                                                          f.log_likelihood};
                             },
                             opt, threads));
      double H = 0.0;
      for (std::int64_t k = 1; k <= N; ++k) H += std::pow(static_cast<double>(k), -p.value("tau"));
      curves_int(p, N, scale, [tau = p.value("tau"), H](double k) { return std::pow(k, -tau) / H; });
    }
    auto& l = add(make_fit(mk("powerlaw_exp_cutoff", "lsq_logbins"), {"tau", "b", "a"}, S,
                           [=, this](const Strata& s) {
                             const auto f = an::fit_cutoff_logbins(
                                 an::log_bins_int(pooled<std::int64_t>(s, member), opt.bins_per_decade, 1, N), 1.0);
                             return std::vector<double>{f.tau, f.b, f.a, f.se_tau, f.se_b, kNaN,
                                                        static_cast<double>(f.n), f.log_likelihood};
                           },
                           nob, threads));
    curves_int(l, N, scale, [tau = l.value("tau"), b = l.value("b"), a = l.value("a")](double k) {
      return a * std::pow(k, -tau) * std::exp(-k / b);
    });
  }

  void curves_int(const FitRecord& f, std::int64_t N, double scale, const std::function<double(double)>& y) {
    out.curves.add(f, int_grid(1, N), y, scale);
  }

  /// Quasi-static runs: the loading time Δδ/v0 between consecutive avalanches (variant
  /// "loading" of waiting_time.csv, observable waiting_load), fitted as P(T) from the mode of its
  /// log bins (there is no window below which two avalanches merge).
  void load_waiting(const std::string& lim, const std::string& pool, double m, const Strata& S) {
    auto wl = [](const RunData& r) -> const std::vector<double>& { return r.waiting_load; };
    const auto T = pooled<double>(S, wl);
    if (T.empty()) return;
    const double lo = *std::min_element(T.begin(), T.end());
    out.waiting.add(lim, pool, m, "loading", an::log_bins(T, opt.bins_per_decade, lo));
    waiting_fits(lim, pool, m, S, lo, "waiting_load", &RunData::waiting_load);
  }

  /// Fits of P(T) on T ≥ T_min. `tlo` = factor · t_corr (T ≥ t_corr by construction); with
  /// t_min_at_mode the fit starts at the lower edge of the modal log bin of the pooled sample
  /// when that lies higher: the paper's f decreases monotonically, and the rise below the mode
  /// (the time the stress takes to reach the next beam) is not part of it. T_min is fixed from
  /// the original runs and kept in every bootstrap replicate.
  void waiting_fits(const std::string& lim, const std::string& pool, double m, const Strata& S, double tlo,
                    const char* obs = "waiting_time", std::vector<double> RunData::*mem = &RunData::waiting) {
    auto wt = [mem](const RunData& r) -> const std::vector<double>& { return r.*mem; };
    double tmin = tlo;
    if (opt.t_min_at_mode) {
      const auto all = pooled<double>(S, wt);
      if (!all.empty()) {
        const auto h = an::log_bins(all, opt.bins_per_decade, tlo);
        std::size_t best = 0;
        for (std::size_t k = 1; k < h.size(); ++k)
          if (h.density[k] > h.density[best]) best = k;
        if (h.size() > 0) tmin = std::max(tlo, h.edges[best]);
      }
    }
    FitMeta base{lim, pool, m, obs, "", ""};
    auto mk = [&](const char* model, const char* method) {
      FitMeta x = base;
      x.model = model;
      x.method = method;
      return x;
    };
    const auto T = pooled<double>(S, wt);
    const double frac = T.empty() ? kNaN
                                  : static_cast<double>(std::count_if(T.begin(), T.end(), [&](double v) { return v >= tmin; })) /
                                        static_cast<double>(T.size());
    double tmax = tmin;
    for (const double v : T) tmax = std::max(tmax, v);
    // Bootstrap replicates start from the original optimum (set by the first, synchronous call,
    // before the replicate threads start).
    auto warm = std::make_shared<std::vector<double>>();
    auto& f = add(make_fit(mk("powerlaw_stretched_cutoff", "mle"), {"tau", "b", "delta", "a"}, S,
                           [=](const Strata& s) {
                             const auto c = fit_cutoff_cont_quad(pooled<double>(s, wt), tmin, std::nullopt,
                                                                 warm->empty() ? nullptr : warm.get());
                             if (warm->empty()) *warm = {c.tau, std::log(c.b), std::log(c.delta)};
                             return std::vector<double>{c.tau, c.b, c.delta, c.a, c.se_tau, c.se_b, c.se_delta, kNaN,
                                                        static_cast<double>(c.n), c.log_likelihood};
                           },
                           opt, threads));
    f.extra["T_min"] = tmin;
    f.extra["T_lo"] = tlo;
    f.extra["fraction_above_T_min"] = jnum(frac);
    // The pdf is normalised on T ≥ T_min; the histograms on all T: scale by the fraction above.
    out.curves.add(f, log_grid(tmin, tmax), stretched_cutoff(f, frac), 1.0);
    auto& g = add(make_fit(mk("gamma_truncated", "mle"), {"k", "theta"}, S,
                           [=](const Strata& s) {
                             const auto c = an::fit_gamma_truncated(pooled<double>(s, wt), tmin);
                             return std::vector<double>{c.k, c.theta, c.se_k, c.se_theta, static_cast<double>(c.n),
                                                        c.log_likelihood};
                           },
                           opt, threads));
    g.extra["T_min"] = tmin;
    {
      // Gamma above T_min: p = x^{k−1} e^{−x/θ} / (θ^k Γ(k) Q(k, T_min/θ)); the normaliser by Simpson on ln x
      // over [T_min, far tail] (a display curve only; the fit itself is exact).
      const double k = g.value("k"), th = g.value("theta");
      double Z = kNaN;
      if (std::isfinite(k) && std::isfinite(th) && th > 0) {
        const double hi = std::max(tmax, tmin) * 10.0 + 50.0 * th;
        const int n = 4000;
        const double a = std::log(tmin), b = std::log(hi), h = (b - a) / n;
        double s = 0.0;
        for (int i = 0; i <= n; ++i) {
          const double u = a + h * i, x = std::exp(u);
          const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
          s += w * std::exp((k - 1.0) * u - x / th) * x;
        }
        Z = s * h / 3.0;
      }
      out.curves.add(g, log_grid(tmin, tmax), [k, th, Z, frac](double x) {
        return frac * std::exp((k - 1.0) * std::log(x) - x / th) / Z;
      }, 1.0);
    }
    // Power law × exponential cutoff (δ = 1), the alternative statistics.md §8 names; also the
    // fallback of the validation table when the stretched form fails.
    auto warm1 = std::make_shared<std::vector<double>>();
    auto& e = add(make_fit(mk("powerlaw_exp_cutoff", "mle"), {"tau", "b", "a"}, S,
                           [=](const Strata& s) {
                             const auto c = fit_cutoff_cont_quad(pooled<double>(s, wt), tmin, 1.0,
                                                                 warm1->empty() ? nullptr : warm1.get());
                             if (warm1->empty()) *warm1 = {c.tau, std::log(c.b)};
                             return std::vector<double>{c.tau, c.b, c.a, c.se_tau, c.se_b, kNaN,
                                                        static_cast<double>(c.n), c.log_likelihood};
                           },
                           opt, threads));
    e.extra["T_min"] = tmin;
    out.curves.add(e, log_grid(tmin, tmax), [t = e.value("tau"), b = e.value("b"), a = e.value("a"), frac](double x) {
      return frac * a * std::pow(x, -t) * std::exp(-x / b);
    }, 1.0);
    // The paper-style least squares on log bins only for the pooled curves (it is the slowest fit
    // of all, Simpson-integrated bins, and kept only for comparison).
    if (pool == "m") return;
    auto& l = add(make_fit(mk("powerlaw_stretched_cutoff", "lsq_logbins"), {"tau", "b", "delta", "a"}, S,
                           [=, this](const Strata& s) {
                             const auto c = an::fit_cutoff_logbins(an::log_bins(pooled<double>(s, wt), opt.bins_per_decade, tmin));
                             return std::vector<double>{c.tau, c.b, c.delta, c.a, c.se_tau, c.se_b, c.se_delta, kNaN,
                                                        static_cast<double>(c.n), c.log_likelihood};
                           },
                           nob, threads));
    out.curves.add(l, log_grid(tmin, tmax), stretched_cutoff(l), 1.0);
  }

  // ---- across the m of one limit
  void limit_fits(const std::string& lim) {
    std::vector<const Group*> gs;
    for (const auto& g : groups)
      if (g.limit == lim) gs.push_back(&g);
    if (gs.empty()) return;
    json L = json::object();
    Strata all;
    std::vector<double> ms;
    std::vector<std::int64_t> support;
    double Nmax = 0.0;
    for (const Group* g : gs) {
      all.push_back(g->runs);
      ms.push_back(g->m);
      support.push_back(g->support);
      Nmax = std::max(Nmax, g->N_mean);
    }
    L["m"] = ms;

    // D(m) = B + A m^−μ.
    for (const Group* g : gs) {
      const auto D = d_of_runs(g->runs);
      out.dvm.row(lim, g->m, D.size(), mean_of(D), sd_of(D),
                  D.size() >= 2 ? sd_of(D) / std::sqrt(static_cast<double>(D.size())) : kNaN, d_sigma(D, g->N_mean));
    }
    {
      std::vector<double> Ns;
      for (const Group* g : gs) Ns.push_back(g->N_mean);
      auto& f = add(make_fit(FitMeta{lim, "limit", kNaN, "damage_vs_m", "offset_powerlaw", "wlsq"}, {"B", "A", "mu"}, all,
                             [=](const Strata& s) {
                               std::vector<double> mv, Dv, sv;
                               std::set<double> distinct;
                               for (std::size_t i = 0; i < s.size(); ++i) {
                                 const auto D = d_of_runs(s[i]);
                                 const double sig = d_sigma(D, Ns[i]);
                                 for (const double v : D) {
                                   mv.push_back(ms[i]);
                                   Dv.push_back(v);
                                   sv.push_back(sig);
                                   distinct.insert(ms[i]);
                                 }
                               }
                               if (distinct.size() < 3) throw std::invalid_argument("D(m) fit needs ≥ 3 values of m");
                               const auto p = an::fit_damage_vs_m(mv, Dv, sv);
                               return std::vector<double>{p.B, p.A, p.mu, p.se_B, p.se_A, p.se_mu,
                                                          static_cast<double>(mv.size()), -p.chi2};
                             },
                             opt, threads));
      if (f.status == "ok") f.extra["chi2"] = -f.log_likelihood;
      const double mlo = *std::min_element(ms.begin(), ms.end()), mhi = *std::max_element(ms.begin(), ms.end());
      out.curves.add(f, log_grid(mlo * 0.8, mhi * 1.25), [B = f.value("B"), A = f.value("A"), mu = f.value("mu")](double m) {
        return B + A * std::pow(m, -mu);
      }, 1.0);
    }

    // Burst size across m: joint MLE (shared τ, δ) and the data collapse; the same joint MLE for
    // the quasi-static avalanches.
    auto sizes = [](const RunData& r) -> const std::vector<std::int64_t>& { return r.sizes; };
    auto joint = [&](const char* obs, auto of) -> FitRecord& {
      std::vector<double> tau0, delta0, b0;
      for (const Group* g : gs) {
        const FitRecord* f = out.find(lim, "m", g->m, obs, "powerlaw_stretched_cutoff", "mle");
        tau0.push_back(f ? f->value("tau") : kNaN);
        delta0.push_back(f ? f->value("delta") : kNaN);
        b0.push_back(f ? f->value("b") : kNaN);
      }
      std::vector<std::string> names{"tau", "delta", "alpha_from_b"};
      for (const Group* g : gs) names.push_back("b_m=" + m_label(g->m));
      const std::size_t k = names.size();
      return add(make_fit(FitMeta{lim, "all", kNaN, obs, "powerlaw_stretched_cutoff_shared", "mle"}, names, all,
                           [=](const Strata& s) {
                             std::vector<std::vector<std::int64_t>> xs;
                             for (const auto& st : s) xs.push_back(pooled<std::int64_t>(Strata{st}, of));
                             const JointFit jf = fit_joint_cutoff(xs, support, tau0, delta0, b0);
                             std::vector<double> v{jf.tau, jf.delta, jf.alpha_b};
                             v.insert(v.end(), jf.b.begin(), jf.b.end());
                             v.resize(2 * k, kNaN);
                             double n = 0.0;
                             for (const auto& x : xs) n += static_cast<double>(x.size());
                             v.push_back(n);
                             v.push_back(jf.ll);
                             return v;
                           },
                           opt, threads));
    };
    const bool quasi_static = std::all_of(gs.begin(), gs.end(), [&](const Group* g) {
      return out.find(lim, "m", g->m, "avalanche_size", "powerlaw_stretched_cutoff", "mle") != nullptr;
    });
    if (gs.size() >= 2 && quasi_static)
      joint("avalanche_size", [](const RunData& r) -> const std::vector<std::int64_t>& { return r.avalanches; });
    if (gs.size() >= 2) {
      auto& j = joint("burst_size", sizes);
      if (j.status == "ok" && j.value("tau") < 2.0) {
        const auto c = an::collapse_constraint(j.value("tau"));
        j.extra["collapse_constraint_alpha"] = c[0];
        j.extra["collapse_constraint_beta"] = c[1];
      }
      // Collapse P_m(Δ) = Δ̄_m^β f(Δ/Δ̄_m^α) (Houdayer–Hartmann) and f fitted to the collapsed points.
      const int bpd = opt.bins_per_decade;
      auto collapse_inputs = [=](const Strata& s) {
        std::vector<an::CollapseInput> in;
        for (std::size_t i = 0; i < s.size(); ++i) {
          const auto x = pooled<std::int64_t>(Strata{s[i]}, sizes);
          if (x.empty()) throw std::invalid_argument("collapse: an m without bursts");
          in.push_back({an::log_bins_int(x, bpd, 1, support[i]), mean_int(x)});
        }
        return in;
      };
      auto collapse_est = [=](const Strata& s) {
        const auto in = collapse_inputs(s);
        const auto c = an::fit_collapse(in);
        std::vector<double> X, P, W;
        for (const auto& ci : in)
          for (std::size_t q = 0; q < ci.hist.size(); ++q)
            if (ci.hist.counts[q] >= 5 && ci.hist.density[q] > 0) {
              X.push_back(ci.hist.center[q] / std::pow(ci.scale, c.alpha));
              P.push_back(ci.hist.density[q] / std::pow(ci.scale, c.beta));
              W.push_back(static_cast<double>(ci.hist.counts[q]));
            }
        const auto f = an::fit_cutoff_points(X, P, W);
        double bursts = 0.0;
        for (const auto& ci : in) bursts += static_cast<double>(ci.hist.n_total);
        return std::vector<double>{c.alpha, c.beta, c.S, f.a, f.tau, f.b, f.delta,
                                   (c.alpha_hi - c.alpha_lo) / 2, (c.beta_hi - c.beta_lo) / 2, kNaN, kNaN,
                                   f.se_tau, f.se_b, f.se_delta, bursts, -c.S};
      };
      auto& c = add(make_fit(FitMeta{lim, "all", kNaN, "burst_size", "collapse", "houdayer_hartmann"},
                             {"alpha", "beta", "S", "f_a", "f_tau", "f_b", "f_delta"}, all, collapse_est, opt, threads));
      c.extra["convention"] = "P_m(Δ) = Δ̄_m^β f(Δ/Δ̄_m^α), P normalised, Δ̄ = mean filtered burst size; the paper quotes |β|";
      c.extra["se_fit_note"] = "se_fit of alpha, beta: half-width of the S_min + 1 interval";
      if (c.status == "ok") {
        try {
          const auto in = collapse_inputs(all);
          const double a = c.value("alpha"), b = c.value("beta");
          double xlo = std::numeric_limits<double>::infinity(), xhi = 0.0;
          for (std::size_t i = 0; i < in.size(); ++i)
            for (std::size_t q = 0; q < in[i].hist.size(); ++q) {
              if (in[i].hist.counts[q] < 1 || !(in[i].hist.density[q] > 0)) continue;
              const double x = in[i].hist.center[q] / std::pow(in[i].scale, a);
              out.collapse_pts.row(lim, gs[i]->m, x, in[i].hist.density[q] / std::pow(in[i].scale, b),
                                   1.0 / std::sqrt(static_cast<double>(in[i].hist.counts[q])), in[i].hist.counts[q]);
              xlo = std::min(xlo, x);
              xhi = std::max(xhi, x);
            }
          FitRecord view = c;  // the master curve f on the collapsed axes
          view.model = "f_on_collapse";
          out.curves.add(view, log_grid(xlo, xhi), [fa = c.value("f_a"), ft = c.value("f_tau"), fb = c.value("f_b"), fd = c.value("f_delta")](double x) {
            return fa * std::pow(x, -ft) * std::exp(-std::pow(x / fb, fd));
          }, 1.0);
          std::vector<double> means;
          for (const auto& ci : in) means.push_back(ci.scale);
          c.extra["mean_size"] = means;
        } catch (const std::exception& e) {
          out.warnings.push_back(fmt::format("{}: collapse points: {}", lim, e.what()));
        }
      }
    }

    // Pools by disorder: high (m ≤ m_h), low (m > m_h), all.
    for (const std::string pool : {"high", "low", "all"}) {
      Strata S;
      std::int64_t N = 0;
      double Nm = 0.0, tmin = 0.0;
      for (const Group* g : gs) {
        const bool in = pool == "all" || (pool == "high" ? g->m <= opt.high_disorder_m : g->m > opt.high_disorder_m);
        if (!in) continue;
        S.push_back(g->runs);
        N = std::max(N, g->support);
        Nm = std::max(Nm, g->N_mean);
        for (const RunData* r : g->runs) tmin = std::max(tmin, r->t_corr);
      }
      if (S.empty()) continue;
      tmin *= std::max(1.0, opt.t_min_factor);
      auto wt = [](const RunData& r) -> const std::vector<double>& { return r.waiting; };
      if (const auto T = pooled<double>(S, wt); !T.empty())
        out.waiting.add(lim, pool, kNaN, "end_to_start", an::log_bins(T, opt.bins_per_decade, tmin));
      waiting_fits(lim, pool, kNaN, S, tmin);
      load_waiting(lim, pool, kNaN, S);
      auto lj = [](const RunData& r) -> const std::vector<std::int64_t>& { return r.ctj; };
      auto ln = [](const RunData& r) -> const std::vector<std::int64_t>& { return r.nucl; };
      if (const auto l = pooled<std::int64_t>(S, lj); !l.empty())
        out.ctj.add(lim, pool, kNaN, "all", an::log_bins_int(l, opt.bins_per_decade, 1, N), Nm);
      length_fits(lim, pool, kNaN, S, N, Nm, "ctj", lj, true);
      if (const auto l = pooled<std::int64_t>(S, ln); !l.empty())
        out.nucl.add(lim, pool, kNaN, "from_fpz", an::log_bins_int(l, opt.bins_per_decade, 1, N), Nm);
      length_fits(lim, pool, kNaN, S, N, Nm, "nucleation", ln, false);
    }
    out.limits[lim] = L;
  }
};

// ------------------------------------------------------------------------------------------
// Validation rows (model-brief §9 V2–V16).

struct Row {
  std::string id, quantity, paper;
  double value = kNaN, error = kNaN;
  std::string limit, method, system, note;
  std::size_t runs = 0;
  double n = kNaN;      ///< samples behind the number (runs for run-level quantities)
  bool usable = true;   ///< a result: the fit succeeded and the parameter is not degenerate
};

}  // namespace

json run_pipeline(const std::vector<RunData>& runs, const PipelineOptions& opt, const fs::path& outdir) {
  if (runs.empty()) throw std::runtime_error("analyze: no complete runs");
  const unsigned threads = opt.threads > 0 ? opt.threads : std::max(1u, std::thread::hardware_concurrency());
  Analysis A(opt, threads);

  // Groups by (limit, m): stretching first, then bending; m ascending.
  std::map<std::pair<int, double>, Group> gm;
  for (const auto& r : runs) {
    auto& g = gm[{r.limit == "stretching" ? 0 : 1, r.m}];
    g.limit = r.limit;
    g.m = r.m;
    g.runs.push_back(&r);
  }
  for (auto& [key, g] : gm) {
    std::sort(g.runs.begin(), g.runs.end(), [](const RunData* a, const RunData* b) {
      return a->seed != b->seed ? a->seed < b->seed : a->rel < b->rel;
    });
    std::set<std::string> sigs;
    for (const RunData* r : g.runs) {
      g.support = std::max<std::int64_t>(g.support, static_cast<std::int64_t>(r->N));
      g.N_mean += static_cast<double>(r->N) / static_cast<double>(g.runs.size());
      g.L_mean += r->L / static_cast<double>(g.runs.size());
      g.Lc_mean += r->L_c / static_cast<double>(g.runs.size());
      sigs.insert(r->signature);
    }
    if (sigs.size() > 1)
      A.out.warnings.push_back(fmt::format(
          "{} m={}: the {} runs differ in scene keys other than seeds and m; they are pooled anyway", g.limit,
          m_label(g.m), g.runs.size()));
    A.groups.push_back(g);
  }

  std::size_t done = 0;
  for (const auto& g : A.groups) {
    if (!opt.quiet)
      std::fprintf(stderr, "crackle analyze: [%zu/%zu] %s m=%s (%zu runs)\n", ++done, A.groups.size(), g.limit.c_str(),
                   m_label(g.m).c_str(), g.runs.size());
    A.group_fits(g);
  }
  for (const std::string lim : {"stretching", "bending"}) {
    if (!opt.quiet) std::fprintf(stderr, "crackle analyze: %s across m\n", lim.c_str());
    A.limit_fits(lim);
  }
  auto& O = A.out;

  // ---- tables that need no fits
  Csv runs_csv{{"run", "limit", "m", "seed", "specimen_seed", "N", "L", "L_c", "v0", "scheme", "dt", "t_corr", "steps",
                "breaks", "break_steps", "multi_break_steps", "multi_break_steps_summary", "breaks_in_multi_steps",
                "bursts", "bursts_removed", "filter_fraction", "delta_max", "t_peak", "F_peak", "D", "t_tot",
                "fpz_at_profile", "profile_taken"},
               {}};
  for (const auto& r : runs)
    runs_csv.row(r.rel, r.limit, r.m, r.seed, r.specimen_seed, r.N, r.L, r.L_c, r.v0, r.scheme, r.dt, r.t_corr, r.steps,
                 r.breaks, r.break_steps, r.multi_break_steps, r.multi_break_steps_summary, r.breaks_in_multi_steps,
                 r.bursts, r.bursts_removed,
                 r.bursts ? static_cast<double>(r.bursts_removed) / static_cast<double>(r.bursts) : kNaN,
                 r.sizes.empty() ? std::int64_t{0} : *std::max_element(r.sizes.begin(), r.sizes.end()),
                 r.has_peak ? r.t_peak : kNaN, r.has_peak ? r.F_peak : kNaN, r.has_peak ? r.D : kNaN, r.t_tot,
                 r.fpz_at_profile, r.profile.taken ? 1 : 0);

  Csv groups_csv{{"limit", "m", "runs", "N_mean", "support", "L", "L_c", "breaks", "bursts", "bursts_kept",
                  "filter_fraction", "mean_size", "mean_size_unfiltered", "D_mean", "D_sd", "break_steps",
                  "multi_break_steps", "multi_break_fraction", "waiting_times", "ctj", "nucleations", "profiles",
                  "fpz_mean", "fpz_mean_over_Lc", "t_tot_over_t_corr"},
                 {}};
  Csv force_csv{{"limit", "m", "run", "t", "F_over_Fmax", "F_smooth_over_Fmax"}, {}};
  Csv series_csv{{"limit", "m", "run", "t_start", "size", "kept"}, {}};
  json groups_json = json::array();
  for (const auto& g : A.groups) {
    std::size_t breaks = 0, bursts = 0, removed = 0, wt = 0, ctj = 0, nucl = 0, prof = 0;
    long bsteps = 0, multi = 0;
    std::vector<double> fpz, ttc;
    std::vector<std::int64_t> sz, sza;
    for (const RunData* r : g.runs) {
      breaks += r->breaks;
      bursts += r->bursts;
      removed += r->bursts_removed;
      bsteps += r->break_steps;
      multi += r->multi_break_steps;
      wt += r->waiting.size();
      ctj += r->ctj.size();
      nucl += r->nucl.size();
      if (r->profile.taken) {
        ++prof;
        fpz.push_back(r->fpz_at_profile);
      }
      if (r->t_corr > 0) ttc.push_back(r->t_tot / r->t_corr);
      sz.insert(sz.end(), r->sizes.begin(), r->sizes.end());
      sza.insert(sza.end(), r->sizes_all.begin(), r->sizes_all.end());
    }
    const auto D = d_of_runs(g.runs);
    const double ff = bursts ? static_cast<double>(removed) / static_cast<double>(bursts) : kNaN;
    groups_csv.row(g.limit, g.m, g.runs.size(), g.N_mean, g.support, g.L_mean, g.Lc_mean, breaks, bursts, bursts - removed,
                   ff, mean_int(sz), mean_int(sza), mean_of(D), sd_of(D), bsteps, multi,
                   bsteps ? static_cast<double>(multi) / static_cast<double>(bsteps) : kNaN, wt, ctj, nucl, prof,
                   mean_of(fpz), mean_of(fpz) / g.N_mean, mean_of(ttc));
    // Representative run: the first by seed.
    const RunData& rep = *g.runs.front();
    const double fmax = rep.F_max_raw;
    for (std::size_t i = 0; i < rep.force_t.size(); ++i)
      force_csv.row(g.limit, g.m, rep.rel, rep.force_t[i], rep.force_f[i] / fmax, rep.force_smooth[i] / fmax);
    for (const auto& p : rep.series) series_csv.row(g.limit, g.m, rep.rel, p.t_start, p.size, p.kept ? 1 : 0);
    groups_json.push_back({{"limit", g.limit}, {"m", g.m}, {"runs", g.runs.size()}, {"N_mean", g.N_mean},
                           {"support", g.support}, {"L", g.L_mean}, {"L_c", g.Lc_mean}, {"bursts", bursts},
                           {"bursts_removed", removed}, {"filter_fraction", jnum(ff)},
                           {"multi_break_steps", multi}, {"break_steps", bsteps},
                           {"representative_run", rep.rel}, {"t_peak", jnum(rep.has_peak ? rep.t_peak : kNaN)},
                           {"t_tot", rep.t_tot}, {"F_max", jnum(fmax)},
                           {"run_dirs", [&] {
                              json a = json::array();
                              for (const RunData* r : g.runs) a.push_back(r->rel);
                              return a;
                            }()}});
  }

  // ---- per-limit summaries used by the validation table
  auto limit_info = [&](const std::string& lim) {
    json j;
    std::size_t n = 0, bursts = 0, removed = 0;
    long bsteps = 0, multi = 0;
    double Nsum = 0, L = 0, Lc = 0;
    std::set<std::string> v0s, schemes;
    std::vector<double> fpz;
    for (const auto& r : runs) {
      if (r.limit != lim) continue;
      ++n;
      bursts += r.bursts;
      removed += r.bursts_removed;
      bsteps += r.break_steps;
      multi += r.multi_break_steps;
      Nsum += static_cast<double>(r.N);
      L += r.L;
      Lc += r.L_c;
      // Quasi-static runs have v0 → 0; their plates.speed only sets the loading clock.
      v0s.insert(r.driving == "quasi_static" ? fmt::format("0 (quasi-static, clock {:g})", r.v0) : fmt::format("{:g}", r.v0));
      schemes.insert(r.scheme);
      if (r.profile.taken) fpz.push_back(r.fpz_at_profile / static_cast<double>(r.N));
    }
    if (n == 0) return json();
    const double dn = static_cast<double>(n);
    std::string v0, sc;
    for (const auto& s : v0s) v0 += (v0.empty() ? "" : ",") + s;
    for (const auto& s : schemes) sc += (sc.empty() ? "" : ",") + s;
    j["runs"] = n;
    j["N_mean"] = Nsum / dn;
    j["L"] = L / dn;
    j["L_c"] = Lc / dn;
    j["system"] = fmt::format("{:g}×{:g} l_p, N≈{:.0f}, v0={}, {}", L / dn, Lc / dn, Nsum / dn, v0, sc);
    j["filter_fraction"] = jnum(bursts ? static_cast<double>(removed) / static_cast<double>(bursts) : kNaN);
    j["multi_break_fraction"] = jnum(bsteps ? static_cast<double>(multi) / static_cast<double>(bsteps) : kNaN);
    j["multi_break_steps"] = multi;
    j["break_steps"] = bsteps;
    j["fpz_over_Lc_mean"] = jnum(mean_of(fpz));
    j["fpz_over_Lc_se"] = jnum(fpz.size() >= 2 ? sd_of(fpz) / std::sqrt(static_cast<double>(fpz.size())) : kNaN);
    return j;
  };
  for (const std::string lim : {"stretching", "bending"}) {
    const json li = limit_info(lim);
    if (li.is_null()) continue;
    for (auto it = li.begin(); it != li.end(); ++it) O.limits[lim][it.key()] = it.value();
  }

  // ---- validation rows
  std::vector<Row> rows;
  auto sys = [&](const std::string& lim) { return O.limits.contains(lim) ? O.limits[lim].value("system", std::string()) : std::string(); };
  auto nruns = [&](const std::string& lim) { return O.limits.contains(lim) ? O.limits[lim].value("runs", std::size_t{0}) : std::size_t{0}; };
  auto group_runs = [&](const std::string& lim, double m) {
    for (const auto& g : A.groups)
      if (g.limit == lim && g.m == m) return g.runs.size();
    return std::size_t{0};
  };
  auto pool_runs = [&](const std::string& lim, const std::string& pool) {
    std::size_t n = 0;
    for (const auto& g : A.groups)
      if (g.limit == lim && (pool == "all" || (pool == "high" ? g.m <= opt.high_disorder_m : g.m > opt.high_disorder_m)))
        n += g.runs.size();
    return n;
  };
  auto pool_ms = [&](const std::string& lim, const std::string& pool) {
    std::string s;
    for (const auto& g : A.groups)
      if (g.limit == lim && (pool == "all" || (pool == "high" ? g.m <= opt.high_disorder_m : g.m > opt.high_disorder_m)))
        s += (s.empty() ? "m=" : ",") + m_label(g.m);
    return s;
  };
  auto fit_row = [&](const std::string& id, const std::string& q, const std::string& paper, const std::string& lim,
                     const std::string& pool, double m, const std::string& obs, const std::string& model,
                     const std::string& method, const std::string& param, double sign, const std::string& note) {
    Row r{id, q, paper, kNaN, kNaN, lim, model + " (" + method + ")", sys(lim), note, 0};
    const FitRecord* f = O.find(lim, pool, m, obs, model, method);
    auto add_note = [&](const std::string& x) { r.note = x + (r.note.empty() ? "" : "; " + r.note); };
    if (f) {
      r.value = sign * f->value(param);
      r.error = f->boot(param);
      r.runs = f->runs;
      r.n = f->n;
      if (f->status != "ok") {
        add_note(f->status);
        r.usable = false;
      } else if (f->extra.contains("degenerate") && f->extra["degenerate"].contains(param)) {
        add_note("degenerate: " + f->extra["degenerate"][param].get<std::string>());
        r.usable = false;
      }
      if (!std::isfinite(r.value)) r.usable = false;
    } else {
      add_note("not computed (too few m or samples)");
      r.usable = false;
      r.runs = pool == "m" ? group_runs(lim, m) : (pool == "high" || pool == "low" ? pool_runs(lim, pool) : nruns(lim));
    }
    rows.push_back(r);
  };
  /// The paper's stretched form for P(T), or the power law × exponential cutoff when it failed.
  auto wait_row = [&](const std::string& id, const std::string& q, const std::string& paper, const std::string& lim,
                      const std::string& pool, const std::string& note) {
    fit_row(id, q, paper, lim, pool, kNaN, "waiting_time", "powerlaw_stretched_cutoff", "mle", "tau", 1, note);
    if (rows.back().usable) return;
    const std::string why = rows.back().note;
    rows.pop_back();
    fit_row(id, q, paper, lim, pool, kNaN, "waiting_time", "powerlaw_exp_cutoff", "mle", "tau", 1,
            "stretched form unusable (" + why + "), δ = 1 instead");
  };
  auto ms_of = [&](const std::string& lim) {
    std::vector<double> v;
    for (const auto& g : A.groups)
      if (g.limit == lim) v.push_back(g.m);
    return v;
  };

  fit_row("V2", "μ^s of D(m) = B + A m^−μ", "1.9 ± 0.1", "stretching", "limit", kNaN, "damage_vs_m", "offset_powerlaw", "wlsq", "mu", 1, pool_ms("stretching", "all"));
  fit_row("V2", "μ^b of D(m) = B + A m^−μ", "1.5 ± 0.1", "bending", "limit", kNaN, "damage_vs_m", "offset_powerlaw", "wlsq", "mu", 1, pool_ms("bending", "all"));
  fit_row("V2", "B^s (D at m → ∞)", "> 0", "stretching", "limit", kNaN, "damage_vs_m", "offset_powerlaw", "wlsq", "B", 1, "");
  fit_row("V2", "B^b (D at m → ∞)", "> 0", "bending", "limit", kNaN, "damage_vs_m", "offset_powerlaw", "wlsq", "B", 1, "");
  for (const std::string lim : {"stretching", "bending"}) {
    if (!O.limits.contains(lim)) continue;
    const json& li = O.limits[lim];
    rows.push_back({"V4", std::string("steps with > 1 break / steps with breaks, ") + lim, "≈ 0 (≤ 1 break per step)",
                    li["multi_break_fraction"].is_null() ? kNaN : li["multi_break_fraction"].get<double>(), kNaN, lim,
                    "events.csv", sys(lim),
                    fmt::format("{} of {} steps", li["multi_break_steps"].get<long>(), li["break_steps"].get<long>()),
                    nruns(lim)});
    rows.push_back({"V5", std::string("fraction of bursts removed by h/Δ > 2 l_p, ") + lim,
                    lim == "stretching" ? "≈ 0" : "≈ 0.10",
                    li["filter_fraction"].is_null() ? kNaN : li["filter_fraction"].get<double>(), kNaN, lim,
                    "coherence filter", sys(lim), "pooled over all m", nruns(lim)});
  }
  for (const std::string lim : {"stretching", "bending"}) {
    const char s = lim == "stretching" ? 's' : 'b';
    const std::string id6 = lim == "stretching" ? "V6" : "V7";
    fit_row(id6, fmt::format("α^{} (collapse)", s), "1.4 ± 0.5", lim, "all", kNaN, "burst_size", "collapse", "houdayer_hartmann", "alpha", 1, pool_ms(lim, "all"));
    fit_row(id6, fmt::format("|β^{}| (collapse)", s), "1.8 ± 1", lim, "all", kNaN, "burst_size", "collapse", "houdayer_hartmann", "beta", -1, "our β < 0 (normalised P); |β| shown");
    const FitRecord* j = O.find(lim, "all", kNaN, "burst_size", "powerlaw_stretched_cutoff_shared", "mle");
    std::string cnote;
    if (j && j->extra.contains("collapse_constraint_alpha"))
      cnote = fmt::format("exact constraint from τ: α = {:.3g}, β = {:.3g}", j->extra["collapse_constraint_alpha"].get<double>(),
                          j->extra["collapse_constraint_beta"].get<double>());
    if (!cnote.empty()) rows.back().note += "; " + cnote;
    fit_row(id6 + "a", fmt::format("τ_Δ^{} (f, shared over m)", s), lim == "stretching" ? "1.3 ± 0.2" : "0.8 ± 0.1 (caption ± 0.3)",
            lim, "all", kNaN, "burst_size", "powerlaw_stretched_cutoff_shared", "mle", "tau", 1, "bounded support 1..N");
    fit_row(id6 + "a", fmt::format("δ_Δ^{} (f, shared over m)", s), lim == "stretching" ? "1.5 ± 0.3" : "1.3 ± 0.3",
            lim, "all", kNaN, "burst_size", "powerlaw_stretched_cutoff_shared", "mle", "delta", 1, "");
    fit_row(id6 + "a", fmt::format("τ_Δ^{} (f on the collapsed curve, LSQ)", s), lim == "stretching" ? "1.3 ± 0.2" : "0.8 ± 0.1",
            lim, "all", kNaN, "burst_size", "collapse", "houdayer_hartmann", "f_tau", 1, "paper's method");
    fit_row(id6 + "a", fmt::format("a_Δ^{} (f on the collapsed curve)", s), lim == "stretching" ? "0.55" : "0.85",
            lim, "all", kNaN, "burst_size", "collapse", "houdayer_hartmann", "f_a", 1, "");
    fit_row(id6 + "a", fmt::format("b_Δ^{} (f on the collapsed curve)", s), lim == "stretching" ? "2.2" : "1.4",
            lim, "all", kNaN, "burst_size", "collapse", "houdayer_hartmann", "f_b", 1, "");
    fit_row(id6 + "a", fmt::format("δ_Δ^{} (f on the collapsed curve)", s), lim == "stretching" ? "1.5 ± 0.3" : "1.3 ± 0.3",
            lim, "all", kNaN, "burst_size", "collapse", "houdayer_hartmann", "f_delta", 1, "");
  }
  wait_row("V8", "τ_T^s, low disorder", "1.9 ± 0.15", "stretching", "low", pool_ms("stretching", "low"));
  wait_row("V8", "τ_T^s, high disorder", "1.5 ± 0.1", "stretching", "high", pool_ms("stretching", "high"));
  wait_row("V9", "τ_T^b, all m", "1.8 ± 0.15", "bending", "all", pool_ms("bending", "all"));
  wait_row("V9", "τ_T^b, low disorder", "1.8 ± 0.15", "bending", "low", pool_ms("bending", "low"));
  wait_row("V9", "τ_T^b, high disorder", "1.8 ± 0.15", "bending", "high", pool_ms("bending", "high"));
  // The v0 → 0 limit of T: the loading time Δδ/v0 between avalanches (quasi-static ensembles only).
  if (O.find("stretching", "all", kNaN, "waiting_load", "powerlaw_stretched_cutoff", "mle") ||
      O.find("bending", "all", kNaN, "waiting_load", "powerlaw_stretched_cutoff", "mle")) {
    // The power law × exponential cutoff: the stretched form fits the flat density below the
    // cutoff as a hump (τ < 0, δ ≪ 1) and says nothing about a power law.
    const char* lt = " (loading time Δδ/v0 between avalanches, δ = 1)";
    auto load_row = [&](const char* id, const std::string& q, const char* paper, const char* lim, const char* pool) {
      fit_row(id, q + lt, paper, lim, pool, kNaN, "waiting_load", "powerlaw_exp_cutoff", "mle", "tau", 1, pool_ms(lim, pool));
    };
    load_row("V8", "τ_T^s, low disorder", "1.9 ± 0.15", "stretching", "low");
    load_row("V8", "τ_T^s, high disorder", "1.5 ± 0.1", "stretching", "high");
    load_row("V9", "τ_T^b, all m", "1.8 ± 0.15", "bending", "all");
    load_row("V9", "τ_T^b, low disorder", "1.8 ± 0.15", "bending", "low");
    load_row("V9", "τ_T^b, high disorder", "1.8 ± 0.15", "bending", "high");
  }
  for (const std::string lim : {"stretching", "bending"}) {
    if (!O.limits.contains(lim)) continue;
    const json& li = O.limits[lim];
    rows.push_back({"V10", std::string("mean FPZ length at crack = L_c/2, / L_c, ") + lim, "bending > stretching",
                    li["fpz_over_Lc_mean"].is_null() ? kNaN : li["fpz_over_Lc_mean"].get<double>(),
                    li["fpz_over_Lc_se"].is_null() ? kNaN : li["fpz_over_Lc_se"].get<double>(), lim,
                    "damage snapshot", sys(lim), "error: standard error over runs", nruns(lim)});
  }
  {
    const auto mb = ms_of("bending");
    if (!mb.empty()) {
      fit_row("V11", fmt::format("γ^b, highest disorder (m = {})", m_label(mb.front())), "1.8 ± 0.1", "bending", "m", mb.front(), "ctj", "mixture_powerlaw_exp", "mle", "gamma", 1, "");
      fit_row("V11", fmt::format("γ^b, lowest disorder (m = {})", m_label(mb.back())), "4 ± 0.2", "bending", "m", mb.back(), "ctj", "mixture_powerlaw_exp", "mle", "gamma", 1, "");
    }
    fit_row("V12", "γ^s, all m (power law × exp cutoff)", "2.2 ± 0.1", "stretching", "all", kNaN, "ctj", "powerlaw_exp_cutoff", "mle", "tau", 1, pool_ms("stretching", "all"));
    for (const double m : ms_of("stretching"))
      fit_row("V12", fmt::format("γ^s, m = {}", m_label(m)), "2.2 ± 0.1", "stretching", "m", m, "ctj", "powerlaw_exp_cutoff", "mle", "tau", 1, "");
    fit_row("V13", "κ^b, all m (power law × exp cutoff)", "1.8 ± 0.15", "bending", "all", kNaN, "nucleation", "powerlaw_exp_cutoff", "mle", "tau", 1, pool_ms("bending", "all"));
    fit_row("V13", "κ^b, all m (bounded power law)", "1.8 ± 0.15", "bending", "all", kNaN, "nucleation", "powerlaw_bounded", "mle", "tau", 1, "");
  }
  {
    const auto msr = ms_of("stretching");
    for (const double m : {msr.empty() ? kNaN : msr.front(), msr.empty() ? kNaN : msr.back()}) {
      if (!std::isfinite(m)) continue;
      double mx = kNaN;
      std::vector<double> per_run;
      for (const auto& g : A.groups)
        if (g.limit == "stretching" && g.m == m)
          for (const RunData* r : g.runs) {
            double x = 0.0;
            for (const auto v : r->nucl) x = std::max(x, static_cast<double>(v) / static_cast<double>(r->N));
            if (!r->nucl.empty()) per_run.push_back(x);
            mx = std::isfinite(mx) ? std::max(mx, x) : x;
          }
      rows.push_back({"V14", fmt::format("max l_nucl / L_c, stretching, m = {}", m_label(m)),
                      m == msr.front() ? "up to ≈ 0.4 (high disorder)" : "≈ 0.01–0.02 (low disorder)", mx,
                      per_run.size() >= 2 ? sd_of(per_run) / std::sqrt(static_cast<double>(per_run.size())) : kNaN,
                      "stretching", "nucleation samples", sys("stretching"),
                      fmt::format("mean of the per-run maxima {:.3g}; error: its standard error", mean_of(per_run)),
                      group_runs("stretching", m)});
    }
    std::vector<double> want{2, 4, 6};
    std::vector<double> use;
    for (const double m : want)
      if (std::find(msr.begin(), msr.end(), m) != msr.end()) use.push_back(m);
    const bool paper_m = !use.empty();
    if (!paper_m) use = msr;
    const std::map<double, std::pair<const char*, const char*>> pv{{2, {"0.5", "0.05"}}, {4, {"1.0", "0.035"}}, {6, {"1.5", "0.033"}}};
    for (const double m : use) {
      const auto it = pv.find(m);
      const std::string note = paper_m ? "" : "the paper has m = 2, 4, 6 only";
      fit_row("V15", fmt::format("ρ of d(r), stretching, m = {}", m_label(m)), it != pv.end() ? it->second.first : "—", "stretching", "m", m, "damage_profile", "powerlaw_exp_cutoff", "binomial_mle", "rho", 1, note);
      fit_row("V15", fmt::format("r0 / L_c of d(r), stretching, m = {}", m_label(m)), it != pv.end() ? it->second.second : "—", "stretching", "m", m, "damage_profile", "powerlaw_exp_cutoff", "binomial_mle", "r0", 1, note);
      fit_row("V15", fmt::format("ω = ρ/m, stretching, m = {}", m_label(m)), "≈ 0.25", "stretching", "m", m, "damage_profile", "powerlaw_exp_cutoff", "binomial_mle", "omega", 1, note);
    }
  }
  for (const std::string lim : {"stretching", "bending"}) {
    std::vector<double> v;
    for (const auto& r : runs)
      if (r.limit == lim && r.t_corr > 0) v.push_back(r.t_tot / r.t_corr);
    if (v.empty()) continue;
    rows.push_back({"V16", std::string("t_tot / t_corr, ") + lim, "> 10^5", mean_of(v),
                    v.size() >= 2 ? sd_of(v) / std::sqrt(static_cast<double>(v.size())) : kNaN, lim, "events.csv",
                    sys(lim), "mean over runs; t_corr = 10 Δt", v.size()});
  }
  for (auto& r : rows) {
    if (!std::isfinite(r.n)) r.n = static_cast<double>(r.runs);
    if (!std::isfinite(r.value)) r.usable = false;
  }
  json validation = json::array();
  for (const auto& r : rows)
    validation.push_back({{"id", r.id}, {"quantity", r.quantity}, {"paper", r.paper}, {"value", jnum(r.value)},
                          {"error", jnum(r.error)}, {"limit", r.limit}, {"method", r.method}, {"system", r.system},
                          {"runs", r.runs}, {"n", jnum(r.n)}, {"usable", r.usable}, {"note", r.note}});

  // ---- write everything into a fresh folder, then swap it in
  fs::path tmp = outdir;
  tmp += ".tmp";
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  runs_csv.write(tmp / "runs.csv");
  groups_csv.write(tmp / "groups.csv");
  O.burst_size.csv.write(tmp / "burst_size.csv");
  O.collapse_pts.write(tmp / "burst_size_collapse.csv");
  O.waiting.csv.write(tmp / "waiting_time.csv");
  O.ctj.csv.write(tmp / "ctj.csv");
  O.nucl.csv.write(tmp / "nucleation.csv");
  O.profile.write(tmp / "damage_profile.csv");
  O.dvm.write(tmp / "damage_vs_m.csv");
  force_csv.write(tmp / "force.csv");
  series_csv.write(tmp / "burst_series.csv");
  O.curves.csv.write(tmp / "curves.csv");
  Csv fits_csv{{"limit", "pool", "m", "observable", "model", "method", "param", "value", "se_fit", "se_boot", "n", "runs",
                "status", "degenerate"},
               {}};
  json fits_json = json::array();
  for (const auto& f : O.fits) {
    for (std::size_t i = 0; i < f.names.size(); ++i) {
      const bool deg = f.extra.contains("degenerate") && f.extra["degenerate"].contains(f.names[i]);
      fits_csv.row(f.limit, f.pool, f.m, f.observable, f.model, f.method, f.names[i], f.values[i], f.se_fit[i],
                   f.se_boot[i], f.n, f.runs, f.status, deg ? 1 : 0);
    }
    fits_json.push_back(fit_json(f));
  }
  fits_csv.write(tmp / "fits.csv");

  json j;
  j["format"] = "crackle-analysis-1";
  j["runs"] = runs.size();
  j["options"] = {{"bootstrap", opt.bootstrap}, {"seed", opt.seed}, {"bins_per_decade", opt.bins_per_decade},
                  {"high_disorder_m", opt.high_disorder_m}, {"t_min_factor", opt.t_min_factor},
                  {"t_min_at_mode", opt.t_min_at_mode}, {"peak_drop", opt.peak_drop},
                  {"peak_avalanche", opt.peak_avalanche}};
  j["definitions"] = {
      {"burst", "consecutive breaks with t_{i+1} - t_i < t_corr (t_corr = analysis.t_corr [τ] if set, else analysis.t_corr_steps Δt)"},
      {"coherence_filter", "bursts with h/Δ > analysis.coherence l_p removed; singletons always kept"},
      {"force_peak", fmt::format("the largest force (equilibria when quasi-static, else the smoothed curve) before the force first "
                                 "falls below (1 - peak_drop) × its maximum so far (options.peak_drop, 0 = each run's "
                                 "analysis.peak_drop, default {:g}) and, when quasi-static, before the first avalanche that "
                                 "breaks at least peak_avalanche of the weak-line beams (options.peak_avalanche, < 0 = each "
                                 "run's analysis.peak_avalanche, default {:g}; 0 = no such end)",
                                 scene::AnalysisDef{}.peak_drop, scene::AnalysisDef{}.peak_avalanche)},
      {"waiting_time", "end of one burst to the start of the next, on the unfiltered sequence; fits on T ≥ T_min"},
      {"avalanche", "quasi-static runs: the breaks of one load advance, from its break point to the next (no time window)"},
      {"waiting_load", "quasi-static runs: the loading time (δ_{k+1} − δ_k)/v0 between the break points of consecutive "
                       "avalanches, v0 = plates.speed (the loading clock); fits from the modal log bin"},
      {"limit", "stretching when breaking.lambda_eps < 1, otherwise bending"},
      {"disorder_pools", fmt::format("high: m ≤ {:g}; low: m > {:g}; all", opt.high_disorder_m, opt.high_disorder_m)},
      {"lengths", "l_CTJ and l_nucl in beams (ranks on the weak line); *_frac columns divide by the mean N (≈ / L_c)"},
      {"damage_profile", "r in beams ahead of the tip when the crack first spans L_c/2; r_over_Lc = r / N"},
      {"errors", "se_boot: standard deviation over bootstrap replicates that resample whole runs within each m; "
                 "se_fit: from the observed information (MLE) or the weights (LSQ)"}};
  j["groups"] = groups_json;
  j["limits"] = O.limits;
  j["fits"] = fits_json;
  j["validation"] = validation;
  j["warnings"] = O.warnings;
  j["files"] = {"runs.csv", "groups.csv", "burst_size.csv", "burst_size_collapse.csv", "waiting_time.csv", "ctj.csv",
                "nucleation.csv", "damage_profile.csv", "damage_vs_m.csv", "force.csv", "burst_series.csv",
                "curves.csv", "fits.csv"};
  {
    std::ofstream o(tmp / "analysis.json");
    o << j.dump(2) << "\n";
    if (!o) throw std::runtime_error((tmp / "analysis.json").string() + ": write failed");
  }
  if (fs::exists(outdir)) {
    if (!fs::is_directory(outdir) || (!fs::is_empty(outdir) && !fs::exists(outdir / "analysis.json")))
      throw std::runtime_error(outdir.string() + ": exists and is not an analysis folder; refusing to replace it");
    fs::remove_all(outdir);
  }
  fs::rename(tmp, outdir);
  return j;
}

}  // namespace crackle::pipeline
