// Maximum-likelihood and least-squares fits of the paper's functional forms
// (docs/statistics.md §3.4–3.5, §6, §8): power law × stretched-exponential cutoff, the crack-tip
// mixture, the gamma distribution, the binomial damage profile and D(m) = B + A m^−μ, plus a
// least-squares fit on log bins "as the paper did" for comparison.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "analysis/histogram.hpp"

namespace crackle::analysis {

/// f(x) = a x^{−τ} e^{−(x/b)^δ}; a = 1/Z for a normalised pmf/pdf.
struct CutoffFit {
  double tau = 0.0, b = 0.0, delta = 0.0, a = 0.0;
  double se_tau = 0.0, se_b = 0.0, se_delta = 0.0;  ///< from the observed information (Hessian)
  double log_likelihood = 0.0;
  std::size_t n = 0;
  bool converged = false;
};

/// ln Z for the integer support {kmin..kmax}: Z = Σ k^{−τ} e^{−(k/b)^δ}. kmax = 0: unbounded,
/// summed until (k/b)^δ > 60 (remaining terms < e^{−60} of the sum for any τ ≥ 0).
double log_norm_cutoff_int(double tau, double b, double delta, std::int64_t kmin, std::int64_t kmax);
/// ln Z for the continuous support [xmin, ∞): Z = (b^{1−τ}/δ) Γ((1−τ)/δ, (xmin/b)^δ)
/// (substitute u = (x/b)^δ); Γ(s, z) for any real s (special.hpp).
double log_norm_cutoff_cont(double tau, double b, double delta, double xmin);

/// L(τ,b,δ) = −n ln Z − τ Σ ln x − Σ (x/b)^δ on the samples inside the support.
double cutoff_loglik_int(const std::vector<std::int64_t>& x, double tau, double b, double delta, std::int64_t kmin,
                         std::int64_t kmax);
double cutoff_loglik_cont(const std::vector<double>& x, double tau, double b, double delta, double xmin);

/// MLE of the paper's f on the integer support {kmin..kmax} (bursts Δ ∈ 1..N, l ∈ 1..N). τ is any
/// real (τ < 1 is normalisable on a bounded support). Optimised over (τ, ln b, ln δ) by multi-start
/// Nelder–Mead; fixed_delta = 1 gives the power law × exponential cutoff (TPL).
CutoffFit fit_cutoff_int(const std::vector<std::int64_t>& x, std::int64_t kmin, std::int64_t kmax,
                         std::optional<double> fixed_delta = std::nullopt);
/// The same on the continuous support [xmin, ∞), xmin > 0 (waiting times T ≥ T_min); Z is finite
/// for every real τ when b, δ > 0.
CutoffFit fit_cutoff_cont(const std::vector<double>& x, double xmin, std::optional<double> fixed_delta = std::nullopt);

/// Crack-tip jumps (paper Eq. ctjdist) as a normalised mixture on {kmin..kmax}:
///   p(l) = w l^{−γ}/H(γ) + (1−w) e^{−l/b}/E(b),  H = Σ l^{−γ}, E = Σ e^{−l/b},
/// so the paper's a = w/H and c = (1−w)/E. MLE over (γ, ln b, logit w), multi-start.
struct MixtureFit {
  double gamma = 0.0, b = 0.0, w = 0.0, a = 0.0, c = 0.0;
  double se_gamma = 0.0, se_b = 0.0, se_w = 0.0;
  double log_likelihood = 0.0;
  std::size_t n = 0;
  bool converged = false;
};
MixtureFit fit_ctj_mixture(const std::vector<std::int64_t>& l, std::int64_t kmax, std::int64_t kmin = 1);

/// Gamma p(x) = x^{k−1} e^{−x/θ}/(θ^k Γ(k)). Untruncated MLE: s = ln x̄ − mean(ln x), Newton on
/// ln k − ψ(k) = s from Minka's k0 = (3 − s + sqrt((s−3)² + 24 s))/(12 s); θ = x̄/k.
/// Truncated at xmin (T ≥ t_corr): L = Σ[(k−1) ln x − x/θ] − n[k ln θ + ln Γ(k) + ln Q(k, xmin/θ)],
/// maximised over (ln k, ln θ) by Nelder–Mead. Errors from the observed information.
struct GammaFit {
  double k = 0.0, theta = 0.0, se_k = 0.0, se_theta = 0.0, log_likelihood = 0.0;
  std::size_t n = 0;
};
GammaFit fit_gamma(const std::vector<double>& x);
GammaFit fit_gamma_truncated(const std::vector<double>& x, double xmin);

/// Damage profile d(r) = A r^{−ρ} e^{−r/r0} (the paper's exp(+r/r0) is a typo for a cutoff), fitted
/// by the binomial likelihood ℓ = Σ_r [k_r ln d(r) + (M_r − k_r) ln(1 − d(r))], d capped to
/// [1e−300, 1 − 1e−12]. Points with M_r = 0 are skipped. Parameters (ln A, ρ, ln r0), multi-start.
struct ProfileFit {
  double A = 0.0, rho = 0.0, r0 = 0.0, se_A = 0.0, se_rho = 0.0, se_r0 = 0.0, log_likelihood = 0.0;
  bool converged = false;
};
ProfileFit fit_damage_profile(const std::vector<double>& r, const std::vector<long>& broken,
                              const std::vector<long>& runs);

/// D(m) = B + A m^{−μ} by weighted least squares, χ² = Σ ((D_i − B − A m_i^{−μ})/σ_i)².
/// For fixed μ the model is linear in (A, B) and solved exactly (variable projection); μ by Brent
/// on [0.01, 10]. Covariance = (JᵀWJ)^{−1} (σ_i taken as absolute); χ²/dof reported.
struct PowerOffsetFit {
  double B = 0.0, A = 0.0, mu = 0.0, se_B = 0.0, se_A = 0.0, se_mu = 0.0, chi2 = 0.0;
  int dof = 0;
};
PowerOffsetFit fit_damage_vs_m(const std::vector<double>& m, const std::vector<double>& D,
                               const std::vector<double>& sigma);

/// "Paper style": weighted least squares of ln p_k on log-binned densities,
///   χ² = Σ_k c_k [ln p_k − ln(a F_k(τ,b,δ))]²,
/// with F_k the bin-averaged model (integer bins: mean of f over the integers of the bin;
/// continuous bins: (1/Δe)∫f dx by Simpson with 32 intervals in ln x). Empty bins are left out. ln a is
/// profiled out (the weighted mean residual). Kept only to compare with the paper's numbers.
/// The result's log_likelihood field holds −χ²; errors treat c_k as inverse variances of ln p_k.
CutoffFit fit_cutoff_logbins(const Histogram& h, std::optional<double> fixed_delta = std::nullopt);

/// The same at arbitrary points (x_k, p_k) with weights w_k (e.g. a collapsed master curve):
/// the model is evaluated at x_k, as a plotted fit would be.
CutoffFit fit_cutoff_points(const std::vector<double>& x, const std::vector<double>& p, const std::vector<double>& w,
                            std::optional<double> fixed_delta = std::nullopt);

}  // namespace crackle::analysis
