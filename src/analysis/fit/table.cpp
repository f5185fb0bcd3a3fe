// The terminal table of `crackle fit` (issue 19: moved from src/app/cmd_fit.cpp): the same numbers
// as to_json, laid out for reading. The layout is printf's, written into a string.
#include <fmt/format.h>

#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "analysis/fit/dataset.hpp"

namespace crackle::analysis::fit {
namespace {

/// Appends printf(fmt, ...) to `s`.
[[gnu::format(printf, 2, 3)]] void put(std::string& s, const char* format, ...) {
  std::va_list ap, again;
  va_start(ap, format);
  va_copy(again, ap);
  const int n = std::vsnprintf(nullptr, 0, format, ap);
  va_end(ap);
  const std::size_t at = s.size();
  s.resize(at + static_cast<std::size_t>(n) + 1);
  std::vsnprintf(s.data() + at, static_cast<std::size_t>(n) + 1, format, again);
  va_end(again);
  s.resize(at + static_cast<std::size_t>(n));
}

std::string num(double v, int prec = 6) {
  if (!std::isfinite(v)) return "-";
  return fmt::format("{:.{}g}", v, prec);
}

std::string pm(const Estimate& e, int prec = 6) {
  return std::isfinite(e.sd) ? fmt::format("{} +- {}", num(e.value, prec), num(e.sd, 2)) : num(e.value, prec);
}

}  // namespace

std::string to_table(const FitResult& r) {
  std::string t;
  put(t, "crackle fit %s%s: %zu values%s, %s%s\n", r.source.c_str(),
      r.column.empty() ? "" : fmt::format(" [column {}]", r.column).c_str(), r.n,
      r.n_above_xmax ? fmt::format(" ({} above x_max dropped)", r.n_above_xmax).c_str() : "",
      r.discrete ? "discrete" : "continuous",
      r.discrete_auto ? (r.discrete ? " (detected: every value is an integer; --continuous to override)"
                                    : " (detected: not every value is an integer)")
                      : " (as asked)");
  if (r.scale != 1.0) put(t, "values scaled by %s\n", num(r.scale).c_str());
  put(t, "x_min = %s (%s), n_tail = %s, largest value %s%s\n", pm(r.xmin).c_str(),
      r.xmin_auto ? "Clauset's KS scan" : "fixed", pm(r.n_tail).c_str(), num(r.tail_max).c_str(),
      std::isfinite(r.xmax) ? fmt::format(", x_max = {}", num(r.xmax)).c_str() : "");
  put(t,
      "errors: bootstrap over the data, B = %zu%s; p: semi-parametric bootstrap, %zu replicates "
      "per law "
      "(p <= 0.1 rules the law out)\n\n",
      r.bootstrap, r.boot_failed ? fmt::format(" ({} failed)", r.boot_failed).c_str() : "", r.gof);
  put(t, "%-22s %14s %10s %6s  %s\n", "model", "log L", "KS D", "p", "parameters (+- bootstrap sd)");
  for (const auto& m : r.models) {
    if (!m.ok) {
      put(t, "%-22s %s\n", family_label(m.family), ("not fitted: " + m.error).c_str());
      continue;
    }
    std::string ps;
    for (const auto& e : m.params) ps += (ps.empty() ? "" : ", ") + e.name + " = " + pm(e);
    put(t, "%-22s %14.3f %10.5f %6s  %s%s\n", family_label(m.family), m.log_likelihood, m.ks,
        std::isfinite(m.p) ? fmt::format("{:.3f}", m.p).c_str() : "-", ps.c_str(),
        m.note.empty() ? "" : ("  [" + m.note + "]").c_str());
  }
  if (!r.comparisons.empty()) {
    put(t,
        "\nlikelihood ratios on the tail (R > 0 favours the first law; p small: the sign of R is "
        "significant)\n");
    put(t, "%-46s %12s %10s %8s  %s\n", "", "R", "R/(√n σ)", "p", "test");
    for (const auto& c : r.comparisons)
      put(t, "%-46s %12.4f %10.4f %8.4f  %s\n", fmt::format("{} vs {}", family_label(c.a), family_label(c.b)).c_str(),
          c.R, c.normalized, c.p, c.nested ? fmt::format("nested, chi2_{}", c.dof).c_str() : "Vuong");
  }
  return t;
}

}  // namespace crackle::analysis::fit
