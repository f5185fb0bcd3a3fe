// The five candidate laws of `crackle fit` on a support [xmin, xmax] (xmax may be ∞), discrete
// (the integers of the interval) or continuous, each written as an unnormalised log density h(x)
// with an exact normalisation Z (docs/fit.md §Models):
//
//   power_law                   h = −α ln x
//   power_law_exp_cutoff        h = −α ln x − λ x                 (λ > 0)
//   power_law_stretched_cutoff  h = −τ ln x − (x/b)^δ            (b, δ > 0; the paper's f)
//   lognormal                   h = −ln x − (ln x − μ)²/(2σ²)     (σ > 0)
//   exponential                 h = −λ x                          (λ > 0)
//
// Continuous: Z = ∫_xmin^xmax e^h dx in closed form (upper incomplete Γ, erfc). Discrete:
// Z = Σ_{k=xmin}^{xmax} e^{h(k)} — the Hurwitz ζ for the unbounded power law, otherwise a direct
// sum until the terms vary slowly, then Euler–Maclaurin (6 Bernoulli terms) with the exact
// integral of the same h: relative error < 1e−13 (tests/analysis/fit/test_models.cpp compares it
// with long direct sums).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "analysis/random.hpp"

namespace crackle::analysis::fit {

enum class Family { power_law, exp_cutoff, stretched_cutoff, lognormal, exponential };
inline constexpr std::array<Family, 5> kFamilies = {Family::power_law, Family::exp_cutoff,
                                                    Family::stretched_cutoff, Family::lognormal,
                                                    Family::exponential};

const char* family_name(Family f);   ///< "power_law", "power_law_exp_cutoff", ...
const char* family_label(Family f);  ///< "power law", "PL x exp cutoff", ... (for the table)
std::vector<std::string> param_names(Family f);
Family family_from_name(const std::string& name);  ///< throws std::invalid_argument

struct Support {
  bool discrete = false;
  double xmin = 1.0;
  double xmax = std::numeric_limits<double>::infinity();
  [[nodiscard]] bool bounded() const { return xmax < std::numeric_limits<double>::infinity(); }
};

/// The samples inside a support, ties merged: unique values v (increasing) with counts c.
struct Tail {
  std::vector<double> v, c;
  std::vector<double> raw;                               ///< every sample, sorted
  double n = 0.0, s_log = 0.0, s_log2 = 0.0, s_x = 0.0;  ///< Σ ln x, Σ (ln x)², Σ x
};
/// The samples x with xmin ≤ x ≤ xmax.
Tail make_tail(const std::vector<double>& x, const Support& s);

/// One member of a family on a support: parameters in the order of param_names().
class Model {
 public:
  Model(Family f, Support s, std::vector<double> params);
  [[nodiscard]] Family family() const { return f_; }
  [[nodiscard]] const Support& support() const { return s_; }
  [[nodiscard]] const std::vector<double>& params() const { return p_; }
  /// ln Z; +∞ when the law cannot be normalised on the support (e.g. α ≤ 1 unbounded).
  [[nodiscard]] double log_norm() const { return lnz_; }
  [[nodiscard]] bool valid() const { return std::isfinite(lnz_); }
  [[nodiscard]] double h(double x) const;  ///< unnormalised log density
  [[nodiscard]] double log_pdf(double x) const { return h(x) - lnz_; }
  /// P(X ≤ x) for x in the support (discrete: x an integer).
  [[nodiscard]] double cdf(double x) const;
  /// P(X ≥ x) (discrete: x an integer; continuous: 1 − cdf).
  [[nodiscard]] double ccdf(double x) const;
  /// ln ∫_a^b e^h (continuous) or ln Σ_{k=a}^{b} e^{h(k)} (discrete, a and b integers), b may be ∞.
  [[nodiscard]] double log_mass(double a, double b) const;
  /// Σ_i c_i ln p(v_i) over a tail.
  [[nodiscard]] double log_likelihood(const Tail& t) const;

 private:
  double h_deriv(double x, int order) const;               ///< h^{(order)}(x), order 1, 2
  void taylor(double x, std::array<double, 12>& d) const;  ///< h^{(m)}(x)/m!, m = 1..11
  double log_integral(double a, double b) const;           ///< continuous ln ∫_a^b e^h
  double log_upper(double a) const;                        ///< ln ∫_a^∞ e^h
  double log_sum(double a, double b) const;                ///< discrete ln Σ_a^b e^{h(k)}
  Family f_;
  Support s_;
  std::vector<double> p_;
  double lnz_ = 0.0;
};

/// Random variates from a model, for the semi-parametric bootstrap. Exact inversion for the
/// continuous laws (closed form, or safeguarded Newton on ln P(X ≥ x) in ln x); discrete: the
/// Devroye rejection sampler for the unbounded power law, geometric inversion for the exponential,
/// otherwise an inverse-CDF table over the first 2^20 integers of the support and, for the mass
/// beyond them, the continuous law on [K − ½, xmax + ½) rounded to the nearest integer (the
/// relative pmf error there is |h''|/24 ≲ 1e−12).
class Sampler {
 public:
  explicit Sampler(const Model& m);
  double operator()(Rng& rng) const;

 private:
  double continuous_inverse(double a, double b,
                            double u) const;  ///< x in [a,b) with mass(a,x)/mass(a,b) = u
  Model m_;
  std::vector<double> cdf_;      ///< table over xmin, xmin+1, ... (discrete, generic)
  double rest_ = 0.0;            ///< mass beyond the table
  double k_end_ = 0.0;           ///< first integer after the table
  std::unique_ptr<Model> cont_;  ///< the same h on the continuous support, for the rest
};

/// ln erfc(z) for any real z, without underflow for large z.
double log_erfc(double z);

}  // namespace crackle::analysis::fit
