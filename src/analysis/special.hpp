// Special functions the fits need, written here (GSL is not used; Boost rejects Γ(s,x) with s ≤ 0).
#pragma once

namespace crackle::analysis {

/// Hurwitz zeta ζ(s, q) = Σ_{k≥0} (k+q)^{−s}, s > 1, q > 0, by Euler–Maclaurin:
///   ζ(s,q) = Σ_{k<M} (q+k)^{−s} + a^{1−s}/(s−1) + a^{−s}/2 + Σ_{j=1}^{10} B_{2j}/(2j)! · s(s+1)…(s+2j−2) a^{−s−2j+1},
/// with a = q + M ≥ 20. The remainder is below ((s+20)/(2πa))^{20}: < 1e−13 relative for s ≤ 6.
double hurwitz_zeta(double s, double q);
/// ∂ζ(s,q)/∂s, the same expansion differentiated term by term.
double hurwitz_zeta_ds(double s, double q);
/// ∂²ζ(s,q)/∂s², term by term as well.
double hurwitz_zeta_ds2(double s, double q);

double digamma(double x);   ///< ψ(x), x > 0: recurrence to x ≥ 12, then the asymptotic series
double trigamma(double x);  ///< ψ'(x), x > 0

/// Regularised upper incomplete gamma Q(a, x) = Γ(a,x)/Γ(a), a > 0, x ≥ 0 (series / Lentz CF).
double gamma_q(double a, double x);
/// Non-regularised upper incomplete gamma Γ(s, x) for any real s and x > 0. For s ≤ 0 it uses
/// the Legendre continued fraction when x > 1 and the downward recurrence
/// Γ(s,x) = (Γ(s+1,x) − x^s e^{−x})/s from (0,1] (or from Γ(0,x) = E1(x)) when x ≤ 1.
double upper_gamma(double s, double x);
/// ln Γ(s, x) (same algorithm; avoids under/overflow of the prefactor).
double log_upper_gamma(double s, double x);

}  // namespace crackle::analysis
