// Small derivative-free minimisers: Nelder–Mead with restarts and multi-start, a bracketed 1-D
// Brent minimiser, and a central-difference Hessian for asymptotic errors.
#pragma once

#include <functional>
#include <vector>

namespace crackle::analysis {

using Objective = std::function<double(const std::vector<double>&)>;

struct MinResult {
  std::vector<double> x;
  double f = 0.0;
  int evaluations = 0;
  bool converged = false;
};

struct NelderMeadOptions {
  double ftol = 1e-12;    ///< stop when the simplex's f spread < ftol·(|f|+ftol)
  double xtol = 1e-10;    ///< ... and its size < xtol·(|x|+xtol)
  int max_evals = 20000;
  int restarts = 2;       ///< restart from the best vertex (guards against a collapsed simplex)
};

/// Nelder–Mead (standard coefficients 1, 2, ½, ½). `step[i]` is the initial simplex edge along
/// axis i. Non-finite f values are treated as +∞, so a model can reject infeasible parameters.
MinResult nelder_mead(const Objective& f, std::vector<double> x0, const std::vector<double>& step,
                      const NelderMeadOptions& opt = {});

/// Nelder–Mead from each start; the lowest minimum wins (the first one on ties).
MinResult multistart(const Objective& f, const std::vector<std::vector<double>>& starts,
                     const std::vector<double>& step, const NelderMeadOptions& opt = {});

/// Brent's minimisation on [a, b] (golden section + parabolic steps), absolute tolerance tol.
MinResult brent_minimize(const std::function<double(double)>& f, double a, double b, double tol = 1e-10);

/// Central-difference Hessian of f at x with relative steps h_i = eps·max(|x_i|, 1).
std::vector<std::vector<double>> numerical_hessian(const Objective& f, const std::vector<double>& x,
                                                   double eps = 1e-4);

/// Inverse of a symmetric matrix (the covariance from the observed information). Empty if singular.
std::vector<std::vector<double>> invert(const std::vector<std::vector<double>>& a);

}  // namespace crackle::analysis
