#include "analysis/fit/dataset.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <set>
#include <thread>

#include "analysis/fit_models.hpp"
#include "analysis/fit_powerlaw.hpp"
#include "analysis/histogram.hpp"
#include "analysis/optimize.hpp"
#include "analysis/random.hpp"
#include "analysis/special.hpp"

namespace crackle::analysis::fit {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Bounded discrete supports up to this many integers use the existing fits (fit_bounded_powerlaw,
/// fit_cutoff_int: direct sums over the support, the estimators of `crackle analyze`, whose weak
/// line has N = 200 beams at the paper's size); longer ones the generic fit with Euler–Maclaurin
/// sums (models.hpp), the same likelihood at a fraction of the cost.
constexpr double kDirectRange = 1000.0;

std::vector<std::int64_t> to_int(const std::vector<double>& x) {
  std::vector<std::int64_t> out;
  out.reserve(x.size());
  for (const double v : x) out.push_back(static_cast<std::int64_t>(v));
  return out;
}

double nll(Family f, const Support& s, const Tail& t, const std::vector<double>& p) {
  const Model m(f, s, p);
  if (!m.valid()) return kInf;
  const double l = m.log_likelihood(t);
  return std::isfinite(l) ? -l : kInf;
}

template <class F>
void parallel_for(std::size_t n, unsigned threads, F&& body) {
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i = next++; i < n; i = next++) body(i);
  };
  const unsigned nt = std::max(1u, threads ? threads : std::thread::hardware_concurrency());
  std::vector<std::thread> pool;
  for (unsigned k = 1; k < std::min<std::size_t>(nt, n); ++k) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
}

bool nested_pair(Family a, Family b) {
  auto is = [&](Family x, Family y) { return (a == x && b == y) || (a == y && b == x); };
  return is(Family::power_law, Family::exp_cutoff) ||
         is(Family::power_law, Family::stretched_cutoff) ||
         is(Family::exp_cutoff, Family::stretched_cutoff) ||
         is(Family::exponential, Family::exp_cutoff) ||
         is(Family::exponential, Family::stretched_cutoff);
}

std::size_t family_index(Family f) {
  return static_cast<std::size_t>(std::find(kFamilies.begin(), kFamilies.end(), f) -
                                  kFamilies.begin());
}

// ---- x_min selection

struct ScanOut {
  double xmin = 0.0;
  std::vector<double> cx, cks;
};

/// Clauset's KS scan of the power law; values > xmax already removed. Throws std::invalid_argument.
ScanOut scan_xmin(const std::vector<double>& x, bool discrete, double xmax, std::size_t min_tail,
                  bool keep_curve) {
  ScanOut out;
  XminScanOptions so;
  so.min_tail = min_tail;
  so.keep_curve = keep_curve;
  if (!(xmax < kInf)) {
    const PowerLawFit f =
        discrete ? fit_discrete_powerlaw_scan(to_int(x), so) : fit_continuous_powerlaw_scan(x, so);
    out.xmin = f.xmin;
    out.cx = f.scan_xmin;
    out.cks = f.scan_ks;
    return out;
  }
  // Bounded support: the truncated power law at every candidate (O(n) per candidate).
  std::vector<double> s;
  for (const double v : x)
    if (v >= (discrete ? 1.0 : std::numeric_limits<double>::min())) s.push_back(v);
  std::sort(s.begin(), s.end());
  double best = kInf;
  for (std::size_t i = 0; i < s.size();) {
    std::size_t j = i;
    while (j < s.size() && s[j] == s[i]) ++j;
    if (j == s.size()) break;
    if (s.size() - i >= min_tail) {
      const Support sup{discrete, s[i], xmax};
      const Tail t = make_tail(s, sup);
      try {
        const Model m = fit_family(Family::power_law, t, sup);
        const double D = ks_distance(m, t);
        if (keep_curve) {
          out.cx.push_back(s[i]);
          out.cks.push_back(D);
        }
        if (D < best) {
          best = D;
          out.xmin = s[i];
        }
      } catch (const std::exception&) {
      }
    }
    i = j;
  }
  if (!std::isfinite(best)) throw std::invalid_argument("no x_min candidate");
  return out;
}

/// x_min (scan or fixed), the tail and the fits of `want` (with the fits they start from).
struct Core {
  double xmin = 0.0;
  Support sup;
  Tail tail;
  std::array<std::optional<Model>, 5> fits;
  std::array<std::string, 5> errors;
};

/// fixed_xmin NaN: Clauset's KS scan.
Core run_core(const std::vector<double>& x, bool discrete, double fixed_xmin, double xmax,
              std::size_t min_tail, const std::array<bool, 5>& want, ScanOut* scan = nullptr) {
  Core c;
  if (!std::isnan(fixed_xmin)) {
    c.xmin = fixed_xmin;
  } else {
    ScanOut so = scan_xmin(x, discrete, xmax, min_tail, scan != nullptr);
    c.xmin = so.xmin;
    if (scan) *scan = std::move(so);
  }
  c.sup = Support{discrete, c.xmin, xmax};
  c.tail = make_tail(x, c.sup);
  std::array<bool, 5> need = want;
  const auto PL = family_index(Family::power_law), TPL = family_index(Family::exp_cutoff),
             STR = family_index(Family::stretched_cutoff);
  if (need[STR]) need[TPL] = true;
  if (need[TPL]) need[PL] = true;
  for (std::size_t k = 0; k < kFamilies.size(); ++k) {
    if (!need[k]) continue;
    std::vector<const Model*> start;
    if (c.fits[PL]) start.push_back(&*c.fits[PL]);
    if (k == STR && c.fits[TPL]) start.push_back(&*c.fits[TPL]);
    try {
      c.fits[k] = fit_family(kFamilies[k], c.tail, c.sup, start);
    } catch (const std::exception& e) {
      c.errors[k] = e.what();
    }
  }
  return c;
}

double sd_of(const std::vector<double>& v) {
  if (v.size() < 2) return kNaN;
  double m = 0.0;
  for (const double x : v) m += x;
  m /= static_cast<double>(v.size());
  double s = 0.0;
  for (const double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

/// The optimiser's box (fit_family): a maximum on its edge means the law degenerates there.
std::string bound_note(Family f, const std::vector<double>& p) {
  switch (f) {
    case Family::exp_cutoff:
      if (std::abs(p[0]) > 19.9) return "alpha at its bound |alpha| = 20";
      if (p[1] < 1e-80) return "lambda -> 0: the power law";
      break;
    case Family::stretched_cutoff:
      if (p[2] > 49.0) return "delta at its bound 50: a sharp cutoff at b";
      if (p[2] < 1.1e-3) return "delta at its bound 0.001";
      if (std::abs(p[0]) > 19.9) return "tau at its bound |tau| = 20";
      break;
    case Family::lognormal:
      if (std::abs(p[0]) > 9990.0 || p[1] > 2.1e4 || p[1] < 1e-6)
        return "mu, sigma at their bounds: the lognormal degenerates (toward a power law when mu "
               "-> -inf)";
      break;
    default:
      break;
  }
  return "";
}

/// The q-quantile (linear interpolation between order statistics); NaN for fewer than 2 values.
double quantile(std::vector<double> v, double q) {
  if (v.size() < 2) return kNaN;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v[i];
}

void set_spread(Estimate& e, const std::vector<double>& v) {
  e.sd = sd_of(v);
  e.p16 = quantile(v, 0.16);
  e.p84 = quantile(v, 0.84);
}

nlohmann::json jnum(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

}  // namespace

// ---- single fits

double ks_distance(const Model& m, const Tail& t) {
  double D = 0.0, cum = 0.0;
  const bool disc = m.support().discrete;
  for (std::size_t j = 0; j < t.v.size(); ++j) {
    const double v = t.v[j];
    if (disc) {
      const double Fb = m.cdf(v - 1.0), Fa = m.cdf(v);
      const double Sb = cum / t.n;
      cum += t.c[j];
      D = std::max({D, std::abs(Fb - Sb), std::abs(Fa - cum / t.n)});
    } else {
      const double F = m.cdf(v);
      D = std::max({D, std::abs(F - cum / t.n), std::abs(F - (cum + t.c[j] - 1.0) / t.n)});
      cum += t.c[j];
    }
  }
  return D;
}

Comparison compare_models(const Model& a, const Model& b, const Tail& t, bool nested) {
  Comparison c;
  c.a = a.family();
  c.b = b.family();
  c.nested = nested;
  std::vector<double> d(t.v.size());
  double R = 0.0;
  for (std::size_t j = 0; j < t.v.size(); ++j) {
    d[j] = a.log_pdf(t.v[j]) - b.log_pdf(t.v[j]);
    R += t.c[j] * d[j];
  }
  const double mean = R / t.n;
  double var = 0.0;
  for (std::size_t j = 0; j < t.v.size(); ++j) var += t.c[j] * (d[j] - mean) * (d[j] - mean);
  var /= t.n;
  c.R = R;
  c.normalized = var > 0.0 ? R / std::sqrt(t.n * var) : 0.0;
  if (nested) {
    // 2|R| ~ χ²_k, k = the difference in the number of parameters: p = Q(k/2, |R|) (k = 1: erfc
    // √|R|).
    const double k =
        std::abs(static_cast<double>(a.params().size()) - static_cast<double>(b.params().size()));
    c.dof = static_cast<int>(std::max(k, 1.0));
    c.p = gamma_q(0.5 * c.dof, std::abs(R));
  } else
    c.p = var > 0.0 ? std::erfc(std::abs(R) / std::sqrt(2.0 * t.n * var)) : 1.0;
  return c;
}

Model fit_family(Family f, const Tail& t, const Support& s,
                 const std::vector<const Model*>& start) {
  if (t.v.size() < 2) throw std::invalid_argument("fewer than 2 distinct values at or above x_min");
  const double n = t.n, xmin = s.xmin, vmax = t.v.back();
  const double range = s.xmax - s.xmin;
  const NelderMeadOptions nmo{};
  auto objective = [&](auto&& map) {
    return Objective([&, map](const std::vector<double>& q) { return nll(f, s, t, map(q)); });
  };
  auto pl_alpha = [&]() -> double {
    for (const Model* m : start)
      if (m->family() == Family::power_law) return m->params()[0];
    return fit_family(Family::power_law, t, s).params()[0];
  };
  switch (f) {
    case Family::power_law: {
      double a = 0.0;
      if (!s.discrete && !s.bounded()) {
        a = 1.0 + n / (t.s_log - n * std::log(xmin));
      } else if (s.discrete && !s.bounded()) {
        a = fit_discrete_powerlaw(to_int(t.raw), static_cast<std::int64_t>(xmin)).alpha;
      } else if (s.discrete && range <= kDirectRange) {
        a = fit_bounded_powerlaw(to_int(t.raw), static_cast<std::int64_t>(xmin),
                                 static_cast<std::int64_t>(s.xmax))
                .alpha;
      } else if (!s.discrete) {
        a = fit_truncated_continuous_powerlaw(t.raw, xmin, s.xmax).alpha;
      } else {
        a = brent_minimize([&](double al) { return nll(f, s, t, {al}); }, -10.0, 20.0, 1e-12).x[0];
      }
      return Model(f, s, {a});
    }
    case Family::exponential: {
      const double m = t.s_x / n - xmin;
      if (!(m > 0.0)) throw std::invalid_argument("exponential: every value equals x_min");
      const double l0 = s.discrete ? std::log1p(1.0 / m) : 1.0 / m;
      if (!s.bounded()) return Model(f, s, {l0});
      const MinResult r = brent_minimize([&](double ll) { return nll(f, s, t, {std::exp(ll)}); },
                                         std::log(l0) - 20.0, std::log(l0) + 5.0, 1e-12);
      return Model(f, s, {std::exp(r.x[0])});
    }
    case Family::lognormal: {
      const double m = t.s_log / n;
      const double sd = std::sqrt(std::max(t.s_log2 / n - m * m, 1e-12));
      const auto obj = objective([](const std::vector<double>& q) {
        if (!(std::abs(q[0]) < 1e4) || !(q[1] > -14.0 && q[1] < 10.0))
          return std::vector<double>{kNaN, kNaN};
        return std::vector<double>{q[0], std::exp(q[1])};
      });
      const MinResult r = multistart(obj,
                                     {{m, std::log(sd)},
                                      {m - sd, std::log(1.5 * sd)},
                                      {m - 3.0 * sd, std::log(2.0 * sd)},
                                      {std::log(xmin) - 5.0 * sd, std::log(3.0 * sd)}},
                                     {0.5 * sd + 0.1, 0.3}, nmo);
      if (!std::isfinite(r.f)) throw std::invalid_argument("lognormal: no finite likelihood");
      return Model(f, s, {r.x[0], std::exp(r.x[1])});
    }
    case Family::exp_cutoff: {
      if (s.discrete && s.bounded() && range <= kDirectRange) {
        const CutoffFit c = fit_cutoff_int(to_int(t.raw), static_cast<std::int64_t>(xmin),
                                           static_cast<std::int64_t>(s.xmax), 1.0);
        return Model(f, s, {c.tau, 1.0 / c.b});
      }
      const double a0 = pl_alpha(), mean = t.s_x / n;
      const auto obj = objective([](const std::vector<double>& q) {
        if (!(q[0] > -20.0 && q[0] < 20.0) || !(std::abs(q[1]) < 200.0))
          return std::vector<double>{kNaN, kNaN};
        return std::vector<double>{q[0], std::exp(q[1])};
      });
      std::vector<std::vector<double>> starts;
      for (const double a : {a0, std::max(a0 - 1.0, 0.5)})
        for (const double lam : {0.1 / vmax, 1.0 / std::sqrt(mean * vmax), 1.0 / mean})
          starts.push_back({a, std::log(lam)});
      const MinResult r = multistart(obj, starts, {0.3, 1.0}, nmo);
      if (!std::isfinite(r.f))
        throw std::invalid_argument("power law with exponential cutoff: no finite likelihood");
      return Model(f, s, {r.x[0], std::exp(r.x[1])});
    }
    case Family::stretched_cutoff: {
      if (s.discrete && s.bounded() && range <= kDirectRange) {
        const CutoffFit c = fit_cutoff_int(to_int(t.raw), static_cast<std::int64_t>(xmin),
                                           static_cast<std::int64_t>(s.xmax));
        return Model(f, s, {c.tau, c.b, c.delta});
      }
      const double a0 = pl_alpha();
      double at = a0, bt = 10.0 * vmax;
      for (const Model* m : start)
        if (m->family() == Family::exp_cutoff) {
          at = m->params()[0];
          bt = 1.0 / m->params()[1];
        }
      const double lv = std::log(vmax);
      const auto obj = objective([lv](const std::vector<double>& q) {
        if (!(q[0] > -20.0 && q[0] < 20.0) || !(std::abs(q[1] - lv) < 80.0) ||
            !(q[2] > std::log(1e-3) && q[2] < std::log(50.0)))
          return std::vector<double>{kNaN, kNaN, kNaN};
        return std::vector<double>{q[0], std::exp(q[1]), std::exp(q[2])};
      });
      const MinResult r = multistart(obj,
                                     {{at, std::log(bt), 0.0},
                                      {at, std::log(bt), std::log(0.5)},
                                      {at, std::log(bt), std::log(2.0)},
                                      {a0, std::log(vmax), std::log(0.5)}},
                                     {0.3, 0.5, 0.3}, nmo);
      if (!std::isfinite(r.f))
        throw std::invalid_argument("power law with stretched cutoff: no finite likelihood");
      return Model(f, s, {r.x[0], std::exp(r.x[1]), std::exp(r.x[2])});
    }
  }
  throw std::invalid_argument("unknown family");
}

// ---- the whole analysis

FitResult fit_dataset(const Sample& sample, const FitOptions& opt) {
  FitResult r;
  r.source = sample.source;
  r.column = sample.column;
  r.n_read = sample.x.size();
  r.scale = opt.scale;
  r.seed = opt.seed;
  const std::string where = sample.source;
  if (!(opt.scale > 0.0) || !std::isfinite(opt.scale))
    throw InputError(fmt::format("--scale {}: expected a positive number", opt.scale));
  if (opt.min_tail < 2) throw InputError("min_tail must be at least 2");
  std::vector<double> x;
  x.reserve(sample.x.size());
  const double xmax = opt.xmax ? *opt.xmax : kInf;
  for (std::size_t i = 0; i < sample.x.size(); ++i) {
    const double v = sample.x[i] * opt.scale;
    const std::size_t ln = i < sample.line.size() ? sample.line[i] : i + 1;
    if (v < 0.0)
      throw InputError(
          fmt::format("{}:{}: negative value {} (a power law, like every law here, lives on x > 0)",
                      where, ln, sample.x[i]));
    if (v > xmax) {
      ++r.n_above_xmax;
      continue;
    }
    x.push_back(v);
  }
  if (x.empty()) throw InputError(fmt::format("{}: no value at or below --xmax {}", where, xmax));
  bool integers = true;
  for (const double v : x) integers = integers && v == std::floor(v) && v < 9.0e15;
  r.discrete_auto = !opt.discrete.has_value();
  r.discrete = opt.discrete.value_or(integers);
  if (r.discrete && !integers) {
    for (std::size_t i = 0; i < sample.x.size(); ++i) {
      const double v = sample.x[i] * opt.scale;
      if (v <= xmax && !(v == std::floor(v) && v < 9.0e15))
        throw InputError(
            fmt::format("{}:{}: --discrete, but the value {} (scaled: {}) is not an integer", where,
                        i < sample.line.size() ? sample.line[i] : i + 1, sample.x[i], v));
    }
  }
  const auto [mn, mx] = std::minmax_element(x.begin(), x.end());
  if (*mn == *mx)
    throw InputError(fmt::format("{}: all {} values equal {}: there is no distribution to fit",
                                 where, x.size(), *mn));
  r.n = x.size();
  r.xmax = xmax;
  r.xmin_auto = !opt.xmin.has_value();
  if (opt.xmin) {
    if (!(*opt.xmin > 0.0))
      throw InputError(fmt::format("--xmin {}: expected a positive number or 'auto'", *opt.xmin));
    if (r.discrete && *opt.xmin != std::floor(*opt.xmin))
      throw InputError(
          fmt::format("--xmin {}: the data are discrete, x_min must be an integer", *opt.xmin));
    if (*opt.xmin >= xmax)
      throw InputError(fmt::format("--xmin {} is not below --xmax {}", *opt.xmin, xmax));
    const Tail t = make_tail(x, Support{r.discrete, *opt.xmin, xmax});
    if (t.n < static_cast<double>(opt.min_tail) || t.v.size() < 2)
      throw InputError(
          fmt::format("{}: too few points above x_min = {}: {} values ({} distinct), at least {} "
                      "(and 2 distinct) needed",
                      where, *opt.xmin, t.n, t.v.size(), opt.min_tail));
  }

  std::array<bool, 5> want{};
  for (const Family f : opt.models) want[family_index(f)] = true;
  ScanOut scan;
  Core core;
  try {
    core = run_core(x, r.discrete, opt.xmin.value_or(kNaN), xmax, opt.min_tail, want,
                    r.xmin_auto ? &scan : nullptr);
  } catch (const std::invalid_argument& e) {
    throw InputError(fmt::format(
        "{}: too few points for an x_min: no candidate keeps {} values above it ({} values, {})",
        where, opt.min_tail, x.size(), e.what()));
  }
  r.scan_xmin = std::move(scan.cx);
  r.scan_ks = std::move(scan.cks);
  r.xmin = {"xmin", core.xmin, kNaN, kNaN, kNaN};
  r.n_tail = {"n_tail", core.tail.n, kNaN, kNaN, kNaN};
  r.tail_max = core.tail.v.empty() ? kNaN : core.tail.v.back();

  for (std::size_t k = 0; k < kFamilies.size(); ++k) {
    if (!want[k]) continue;
    ModelResult m;
    m.family = kFamilies[k];
    m.p = kNaN;
    if (core.fits[k]) {
      m.ok = true;
      const auto names = param_names(m.family);
      for (std::size_t i = 0; i < names.size(); ++i)
        m.params.push_back({names[i], core.fits[k]->params()[i], kNaN, kNaN, kNaN});
      m.log_likelihood = core.fits[k]->log_likelihood(core.tail);
      m.ks = ks_distance(*core.fits[k], core.tail);
      m.note = bound_note(m.family, core.fits[k]->params());
    } else {
      m.error = core.errors[k];
    }
    r.models.push_back(std::move(m));
  }

  // ---- bootstrap errors: resample the data, redo x_min and every fit
  r.bootstrap = opt.bootstrap;
  if (opt.bootstrap > 0) {
    struct Rep {
      bool ok = false;
      double xmin = 0.0, n_tail = 0.0;
      std::array<std::optional<std::vector<double>>, 5> p;
    };
    std::vector<Rep> reps(opt.bootstrap);
    parallel_for(opt.bootstrap, opt.threads, [&](std::size_t b) {
      Rng rng(opt.seed, (std::uint64_t{1} << 32) + b);
      std::vector<double> y(x.size());
      for (auto& v : y) v = x[rng.index(x.size())];
      try {
        const Core c = run_core(y, r.discrete, opt.xmin.value_or(kNaN), xmax, opt.min_tail, want);
        Rep& rp = reps[b];
        rp.ok = true;
        rp.xmin = c.xmin;
        rp.n_tail = c.tail.n;
        for (std::size_t k = 0; k < 5; ++k)
          if (c.fits[k]) rp.p[k] = c.fits[k]->params();
      } catch (const std::exception&) {
      }
    });
    std::vector<double> xm, nt;
    for (const auto& rp : reps)
      if (rp.ok) {
        xm.push_back(rp.xmin);
        nt.push_back(rp.n_tail);
      } else {
        ++r.boot_failed;
      }
    if (r.xmin_auto) set_spread(r.xmin, xm);
    set_spread(r.n_tail, nt);
    for (auto& m : r.models) {
      const std::size_t k = family_index(m.family);
      for (std::size_t i = 0; i < m.params.size(); ++i) {
        std::vector<double> v;
        for (const auto& rp : reps)
          if (rp.ok && rp.p[k]) v.push_back((*rp.p[k])[i]);
        set_spread(m.params[i], v);
      }
      for (const auto& rp : reps)
        if (!rp.ok || !rp.p[k]) ++m.boot_failed;
    }
  }

  // ---- goodness of fit: Clauset's semi-parametric bootstrap for every law
  r.gof = opt.gof;
  if (opt.gof > 0) {
    std::vector<double> below;
    for (const double v : x)
      if (v < core.xmin) below.push_back(v);
    const double q = core.tail.n / static_cast<double>(x.size());
    for (auto& m : r.models) {
      if (!m.ok) continue;
      const std::size_t k = family_index(m.family);
      const Model& model = *core.fits[k];
      std::optional<Sampler> sampler;
      try {
        sampler.emplace(model);
      } catch (const std::exception&) {
        m.p_failed = opt.gof;
        continue;
      }
      std::array<bool, 5> only{};
      only[k] = true;
      std::vector<double> D(opt.gof, kNaN);
      parallel_for(opt.gof, opt.threads, [&](std::size_t b) {
        Rng rng(opt.seed, (std::uint64_t{2 + k} << 32) + b);
        std::vector<double> y;
        // The power law: Clauset's semi-parametric bootstrap (x_min re-chosen by the KS scan).
        // Every other law is judged on the tail that the power law's x_min defines, so its
        // replicates keep that x_min (plfit's fixed-x_min branch): n_tail draws, parameters
        // re-fitted.
        if (opt.xmin || m.family != Family::power_law) {
          y.resize(static_cast<std::size_t>(core.tail.n));
          for (auto& v : y) v = (*sampler)(rng);
        } else {
          y.resize(x.size());
          for (auto& v : y)
            v = (below.empty() || rng.uniform() < q) ? (*sampler)(rng)
                                                     : below[rng.index(below.size())];
        }
        try {
          const double fixed = (opt.xmin || m.family != Family::power_law) ? core.xmin : kNaN;
          const Core c = run_core(y, r.discrete, fixed, xmax, opt.min_tail, only);
          if (c.fits[k]) D[b] = ks_distance(*c.fits[k], c.tail);
        } catch (const std::exception&) {
        }
      });
      std::size_t ge = 0;
      for (const double d : D) {
        if (!std::isfinite(d)) {
          ++m.p_failed;
          continue;
        }
        ++m.p_replicates;
        if (d >= m.ks) ++ge;
      }
      m.p = m.p_replicates ? static_cast<double>(ge) / static_cast<double>(m.p_replicates) : kNaN;
    }
  }

  // ---- likelihood ratios on the common tail
  for (std::size_t i = 0; i < r.models.size(); ++i)
    for (std::size_t j = i + 1; j < r.models.size(); ++j) {
      if (!r.models[i].ok || !r.models[j].ok) continue;
      const auto& a = *core.fits[family_index(r.models[i].family)];
      const auto& b = *core.fits[family_index(r.models[j].family)];
      r.comparisons.push_back(compare_models(a, b, core.tail, nested_pair(a.family(), b.family())));
    }
  return r;
}

Model fitted_model(const FitResult& r, const ModelResult& m) {
  std::vector<double> p;
  for (const auto& e : m.params) p.push_back(e.value);
  return Model(m.family, Support{r.discrete, r.xmin.value, r.xmax}, p);
}

nlohmann::json to_json(const FitResult& r) {
  using nlohmann::json;
  json j;
  j["file"] = r.source;
  j["column"] = r.column.empty() ? json(nullptr) : json(r.column);
  j["n_read"] = r.n_read;
  j["n"] = r.n;
  j["n_above_xmax"] = r.n_above_xmax;
  j["scale"] = r.scale;
  j["discrete"] = r.discrete;
  j["discrete_detected"] = r.discrete_auto;
  auto est = [](const Estimate& e) {
    return json{{"value", e.value}, {"sd", jnum(e.sd)}, {"p16", jnum(e.p16)}, {"p84", jnum(e.p84)}};
  };
  j["xmin"] = est(r.xmin);
  j["xmin"]["method"] = r.xmin_auto ? "ks_scan" : "fixed";
  j["n_tail"] = est(r.n_tail);
  j["xmax"] = jnum(r.xmax);
  j["tail_max"] = jnum(r.tail_max);
  j["bootstrap"] = {{"B", r.bootstrap}, {"failed", r.boot_failed}};
  j["gof"] = {{"B", r.gof}};
  j["seed"] = r.seed;
  json models = json::array();
  for (const auto& m : r.models) {
    json mj;
    mj["model"] = family_name(m.family);
    mj["ok"] = m.ok;
    if (!m.ok) mj["error"] = m.error;
    if (!m.note.empty()) mj["note"] = m.note;
    json p = json::object();
    for (const auto& e : m.params) p[e.name] = est(e);
    mj["params"] = p;
    mj["log_likelihood"] = m.ok ? jnum(m.log_likelihood) : json(nullptr);
    mj["ks"] = m.ok ? jnum(m.ks) : json(nullptr);
    mj["p"] = jnum(m.p);
    mj["p_replicates"] = m.p_replicates;
    mj["p_failed"] = m.p_failed;
    mj["bootstrap_failed"] = m.boot_failed;
    models.push_back(mj);
  }
  j["models"] = models;
  json comps = json::array();
  for (const auto& c : r.comparisons)
    comps.push_back({{"model1", family_name(c.a)},
                     {"model2", family_name(c.b)},
                     {"R", c.R},
                     {"normalized_R", jnum(c.normalized)},
                     {"p", jnum(c.p)},
                     {"test", c.nested ? "nested_chi2" : "vuong"},
                     {"dof", c.dof}});
  j["comparisons"] = comps;
  j["ks_scan"] = {{"xmin", r.scan_xmin}, {"ks", r.scan_ks}};
  return j;
}

nlohmann::json plot_json(const Sample& sample, const FitResult& r, int bins_per_decade) {
  using nlohmann::json;
  std::vector<double> x;
  for (const double v : sample.x) {
    const double s = v * r.scale;
    if (s <= r.xmax) x.push_back(s);
  }
  std::sort(x.begin(), x.end());
  const double N = static_cast<double>(x.size());
  json j;
  j["title"] = r.source + (r.column.empty() ? "" : " [" + r.column + "]");
  j["discrete"] = r.discrete;
  j["xmin"] = r.xmin.value;
  // Empirical CCDF P(X ≥ x) at the unique positive values (thinned to ≤ 2000 points, log-spaced).
  std::vector<double> ux, up;
  for (std::size_t i = 0; i < x.size();) {
    std::size_t k = i;
    while (k < x.size() && x[k] == x[i]) ++k;
    if (x[i] > 0.0) {
      ux.push_back(x[i]);
      up.push_back(static_cast<double>(x.size() - i) / N);
    }
    i = k;
  }
  if (ux.size() > 2000) {
    std::vector<double> tx, tp;
    const double l0 = std::log(ux.front()), l1 = std::log(ux.back());
    double next = l0;
    for (std::size_t i = 0; i < ux.size(); ++i)
      if (std::log(ux[i]) >= next || i + 1 == ux.size()) {
        tx.push_back(ux[i]);
        tp.push_back(up[i]);
        next = std::log(ux[i]) + (l1 - l0) / 1500.0;
      }
    ux.swap(tx);
    up.swap(tp);
  }
  j["ccdf"] = {{"x", ux}, {"p", up}};
  // Log-binned density of every positive value (integer-aware for discrete data), normalised by N.
  Histogram h;
  std::vector<double> pos;
  for (const double v : x)
    if (v > 0.0) pos.push_back(v);
  if (r.discrete) {
    std::vector<std::int64_t> xi;
    for (const double v : pos) xi.push_back(static_cast<std::int64_t>(v));
    h = log_bins_int(xi, bins_per_decade, std::max<std::int64_t>(1, xi.empty() ? 1 : xi.front()),
                     0);
  } else {
    h = log_bins(pos, bins_per_decade, pos.empty() ? 0.0 : pos.front());
  }
  const double frac_pos = N > 0 ? static_cast<double>(pos.size()) / N : 0.0;
  std::vector<double> bc, bd, be;
  for (std::size_t k = 0; k < h.size(); ++k) {
    bc.push_back(h.center[k]);
    bd.push_back(h.density[k] * frac_pos);
    be.push_back(h.edges[k]);
  }
  if (!h.edges.empty()) be.push_back(h.edges.back());
  j["density"] = {{"x", bc}, {"p", bd}, {"edges", be}};
  const double w = r.n_tail.value / N;
  const double hi = r.tail_max;
  json models = json::array();
  for (const auto& m : r.models) {
    if (!m.ok) continue;
    const Model mod = fitted_model(r, m);
    std::vector<double> gx, gp;
    const int G = 200;
    for (int i = 0; i <= G; ++i) {
      double v = r.xmin.value * std::pow(hi / r.xmin.value, static_cast<double>(i) / G);
      if (r.discrete) v = std::round(v);
      if (!gx.empty() && v <= gx.back()) continue;
      gx.push_back(v);
      gp.push_back(w * mod.ccdf(v));
    }
    std::vector<double> dx, dp;
    for (std::size_t k = 0; k < h.size(); ++k) {
      const double e0 = h.edges[k], e1 = h.edges[k + 1];
      if (e1 <= r.xmin.value || e0 > hi) continue;
      double mass;
      if (r.discrete) {
        mass = mod.cdf(e1 - 1.0) - mod.cdf(std::max(e0, r.xmin.value) - 1.0);
      } else {
        mass = mod.cdf(std::min(e1, r.xmax)) - mod.cdf(std::max(e0, r.xmin.value));
      }
      dx.push_back(h.center[k]);
      dp.push_back(w * mass / h.width[k]);
    }
    models.push_back({{"model", family_name(m.family)},
                      {"label", family_label(m.family)},
                      {"ccdf", {{"x", gx}, {"p", gp}}},
                      {"density", {{"x", dx}, {"p", dp}}}});
  }
  j["models"] = models;
  return j;
}

}  // namespace crackle::analysis::fit
