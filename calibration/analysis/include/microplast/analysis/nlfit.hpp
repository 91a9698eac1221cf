#pragma once
// Nonlinear least squares through GSL (gsl_multifit_nlinear, trust region with
// Levenberg-Marquardt steps) with confidence intervals from the covariance.
//
// Without data weights the covariance is scaled by the reduced chi^2 (the
// residual variance is estimated from the data); with weights 1/sigma_i^2 it
// is used as is. 95 % half-widths use Student's t with n - p degrees of freedom.
#include <functional>
#include <string>
#include <vector>

namespace microplast::analysis {

struct FitResult {
  std::vector<std::string> names;
  std::vector<double> value, std_error, ci95_half;  ///< per parameter
  std::vector<std::vector<double>> covariance;
  double r2 = 0;          ///< 1 - SS_res/SS_tot (unweighted)
  double rms = 0;         ///< sqrt(SS_res/n), unweighted
  double chi2_dof = 0;    ///< weighted chi^2/(n - p)
  std::size_t n = 0, dof = 0;
  int iterations = 0;
  bool converged = false;
  std::string status;     ///< GSL's message
  double ci_low(std::size_t i) const { return value[i] - ci95_half[i]; }
  double ci_high(std::size_t i) const { return value[i] + ci95_half[i]; }
  std::size_t index(const std::string& name) const;
  double operator[](const std::string& name) const { return value[index(name)]; }
};

/// y ~ model(x, params). `sigma` empty = unweighted. Throws std::invalid_argument
/// if n <= p or sizes differ; a fit that does not converge is returned with
/// converged = false (callers report it, never hide it).
using ModelFunction = std::function<double(double x, const std::vector<double>& params)>;
FitResult fit_curve(const std::vector<double>& x, const std::vector<double>& y,
                    const std::vector<double>& sigma, const ModelFunction& model,
                    const std::vector<std::string>& names, const std::vector<double>& start,
                    int max_iterations = 200);

/// Several starting points; returns the converged fit with the least SS_res.
FitResult fit_curve_multistart(const std::vector<double>& x, const std::vector<double>& y,
                               const std::vector<double>& sigma, const ModelFunction& model,
                               const std::vector<std::string>& names,
                               const std::vector<std::vector<double>>& starts);

/// Ordinary least squares through the origin y = b x, or y = c0 + c1 x.
FitResult fit_proportional(const std::vector<double>& x, const std::vector<double>& y);
FitResult fit_line(const std::vector<double>& x, const std::vector<double>& y);

/// Two-sided Student t quantile for 95 % with `dof` degrees of freedom.
double t95(std::size_t dof);
/// Coefficient of determination of predictions against data.
double r_squared(const std::vector<double>& y, const std::vector<double>& prediction);
double pearson(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace microplast::analysis
