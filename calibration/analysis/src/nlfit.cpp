#include "microplast/analysis/nlfit.hpp"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace microplast::analysis {

std::size_t FitResult::index(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return i;
  throw std::out_of_range("FitResult: no parameter '" + name + "'");
}

double t95(std::size_t dof) {
  if (dof == 0) return std::numeric_limits<double>::infinity();
  return gsl_cdf_tdist_Pinv(0.975, static_cast<double>(dof));
}

double r_squared(const std::vector<double>& y, const std::vector<double>& pred) {
  double mean = 0;
  for (double v : y) mean += v;
  mean /= y.size();
  double ss_res = 0, ss_tot = 0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    ss_res += (y[i] - pred[i]) * (y[i] - pred[i]);
    ss_tot += (y[i] - mean) * (y[i] - mean);
  }
  return ss_tot > 0 ? 1.0 - ss_res / ss_tot : 0.0;
}

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) { mx += x[i]; my += y[i]; }
  mx /= n;
  my /= n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return (sxx > 0 && syy > 0) ? sxy / std::sqrt(sxx * syy) : 0.0;
}

namespace {
struct Data {
  const std::vector<double>* x;
  const std::vector<double>* y;
  const ModelFunction* model;
  std::size_t p;
};

int residual(const gsl_vector* params, void* ptr, gsl_vector* f) {
  const Data& d = *static_cast<Data*>(ptr);
  std::vector<double> p(d.p);
  for (std::size_t i = 0; i < d.p; ++i) p[i] = gsl_vector_get(params, i);
  for (std::size_t i = 0; i < d.x->size(); ++i) {
    double v = (*d.model)((*d.x)[i], p) - (*d.y)[i];
    // A trial step into a region where the model is undefined is made
    // expensive, so the trust region rejects it.
    if (!std::isfinite(v)) v = 1e10 * (1.0 + std::fabs((*d.y)[i]));
    gsl_vector_set(f, i, v);
  }
  return GSL_SUCCESS;
}
}  // namespace

FitResult fit_curve(const std::vector<double>& x, const std::vector<double>& y,
                    const std::vector<double>& sigma, const ModelFunction& model,
                    const std::vector<std::string>& names, const std::vector<double>& start,
                    int max_iterations) {
  const std::size_t n = x.size(), p = start.size();
  if (y.size() != n || (!sigma.empty() && sigma.size() != n) || names.size() != p)
    throw std::invalid_argument("fit_curve: sizes of x, y, sigma, names and start differ");
  if (n <= p)
    throw std::invalid_argument("fit_curve: " + std::to_string(n) + " points cannot fit " +
                                std::to_string(p) + " parameters");
  gsl_set_error_handler_off();
  Data data{&x, &y, &model, p};
  gsl_multifit_nlinear_fdf fdf;
  fdf.f = residual;
  fdf.df = nullptr;  // finite-difference Jacobian
  fdf.fvv = nullptr;
  fdf.n = n;
  fdf.p = p;
  fdf.params = &data;
  gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
  params.trs = gsl_multifit_nlinear_trs_lm;
  gsl_multifit_nlinear_workspace* w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, n, p);
  gsl_vector* x0 = gsl_vector_alloc(p);
  for (std::size_t i = 0; i < p; ++i) gsl_vector_set(x0, i, start[i]);
  gsl_vector* wts = gsl_vector_alloc(n);
  for (std::size_t i = 0; i < n; ++i)
    gsl_vector_set(wts, i, sigma.empty() ? 1.0 : 1.0 / (sigma[i] * sigma[i]));
  gsl_multifit_nlinear_winit(x0, wts, &fdf, w);
  int info = 0;
  const int status = gsl_multifit_nlinear_driver(max_iterations, 1e-10, 1e-10, 0.0, nullptr, nullptr, &info, w);

  FitResult r;
  r.names = names;
  r.n = n;
  r.dof = n - p;
  r.iterations = static_cast<int>(gsl_multifit_nlinear_niter(w));
  r.converged = status == GSL_SUCCESS;
  r.status = gsl_strerror(status);
  const gsl_vector* best = gsl_multifit_nlinear_position(w);
  for (std::size_t i = 0; i < p; ++i) r.value.push_back(gsl_vector_get(best, i));
  const gsl_vector* f = gsl_multifit_nlinear_residual(w);  // weighted residuals
  double chi2 = 0;
  gsl_blas_ddot(f, f, &chi2);
  r.chi2_dof = chi2 / r.dof;
  gsl_matrix* covar = gsl_matrix_alloc(p, p);
  gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w), 0.0, covar);
  // Unweighted: residual variance estimated from the data (scale by chi^2/dof).
  const double scale = sigma.empty() ? r.chi2_dof : 1.0;
  const double t = t95(r.dof);
  r.covariance.assign(p, std::vector<double>(p, 0.0));
  for (std::size_t i = 0; i < p; ++i) {
    for (std::size_t j = 0; j < p; ++j) r.covariance[i][j] = scale * gsl_matrix_get(covar, i, j);
    r.std_error.push_back(std::sqrt(std::max(0.0, r.covariance[i][i])));
    r.ci95_half.push_back(t * r.std_error.back());
  }
  std::vector<double> pred(n);
  double ss = 0;
  for (std::size_t i = 0; i < n; ++i) {
    pred[i] = model(x[i], r.value);
    ss += (pred[i] - y[i]) * (pred[i] - y[i]);
  }
  r.r2 = r_squared(y, pred);
  r.rms = std::sqrt(ss / n);
  for (double v : r.value)
    if (!std::isfinite(v)) r.converged = false;
  gsl_matrix_free(covar);
  gsl_vector_free(wts);
  gsl_vector_free(x0);
  gsl_multifit_nlinear_free(w);
  return r;
}

FitResult fit_curve_multistart(const std::vector<double>& x, const std::vector<double>& y,
                               const std::vector<double>& sigma, const ModelFunction& model,
                               const std::vector<std::string>& names,
                               const std::vector<std::vector<double>>& starts) {
  FitResult best;
  double best_ss = std::numeric_limits<double>::infinity();
  for (const auto& s : starts) {
    FitResult r = fit_curve(x, y, sigma, model, names, s);
    const double ss = r.rms * r.rms;
    if ((r.converged && (!best.converged || ss < best_ss)) || best.names.empty()) {
      best = r;
      best_ss = ss;
    }
  }
  return best;
}

FitResult fit_proportional(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  if (n < 2 || y.size() != n) throw std::invalid_argument("fit_proportional: need >= 2 points");
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) { sxx += x[i] * x[i]; sxy += x[i] * y[i]; }
  if (!(sxx > 0)) throw std::invalid_argument("fit_proportional: all x are zero");
  FitResult r;
  r.names = {"b"};
  r.n = n;
  r.dof = n - 1;
  const double b = sxy / sxx;
  std::vector<double> pred(n);
  double ss = 0;
  for (std::size_t i = 0; i < n; ++i) { pred[i] = b * x[i]; ss += (pred[i] - y[i]) * (pred[i] - y[i]); }
  const double s2 = ss / r.dof;
  r.value = {b};
  r.covariance = {{s2 / sxx}};
  r.std_error = {std::sqrt(s2 / sxx)};
  r.ci95_half = {t95(r.dof) * r.std_error[0]};
  r.r2 = r_squared(y, pred);
  r.rms = std::sqrt(ss / n);
  r.chi2_dof = s2;
  r.converged = true;
  r.status = "closed form";
  return r;
}

FitResult fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  if (n < 3 || y.size() != n) throw std::invalid_argument("fit_line: need >= 3 points");
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) { mx += x[i]; my += y[i]; }
  mx /= n;
  my /= n;
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) { sxx += (x[i] - mx) * (x[i] - mx); sxy += (x[i] - mx) * (y[i] - my); }
  if (!(sxx > 0)) throw std::invalid_argument("fit_line: all x are equal");
  const double c1 = sxy / sxx, c0 = my - c1 * mx;
  FitResult r;
  r.names = {"c0", "c1"};
  r.n = n;
  r.dof = n - 2;
  std::vector<double> pred(n);
  double ss = 0;
  for (std::size_t i = 0; i < n; ++i) { pred[i] = c0 + c1 * x[i]; ss += (pred[i] - y[i]) * (pred[i] - y[i]); }
  const double s2 = ss / r.dof;
  r.value = {c0, c1};
  const double v1 = s2 / sxx, v0 = s2 * (1.0 / n + mx * mx / sxx), c01 = -mx * s2 / sxx;
  r.covariance = {{v0, c01}, {c01, v1}};
  r.std_error = {std::sqrt(v0), std::sqrt(v1)};
  const double t = t95(r.dof);
  r.ci95_half = {t * r.std_error[0], t * r.std_error[1]};
  r.r2 = r_squared(y, pred);
  r.rms = std::sqrt(ss / n);
  r.chi2_dof = s2;
  r.converged = true;
  r.status = "closed form";
  return r;
}

}  // namespace microplast::analysis
