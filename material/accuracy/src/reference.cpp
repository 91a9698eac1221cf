#include "microplast/accuracy/reference.hpp"

#include "microplast/support/format.hpp"
#include "microplast/tensor/row_scaled_rank.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace microplast::accuracy {

std::vector<double> uniform_times(const LoadPath& path, int per_segment) {
  std::vector<double> t;
  const int n = path.n_segments() * per_segment;
  t.reserve(n + 1);
  for (int k = 0; k <= n; ++k) t.push_back(static_cast<double>(k) / per_segment);
  return t;
}

namespace {

// y = [sigma / stress_scale (6), eps / strain_scale (6), h / h_scale (n)]
struct System {
  const RateModel* rates;
  const LoadPath* path;
  double stress_scale;
  double strain_scale;
  VectorX h_scale;
  Vector6 c_rate;     // dc/dt on the current segment
  bool plastic = false;
  bool strain_controlled = false;  // A = I, B = 0: e_dot = c_rate (no solve)
  double jacobian_step = 1e-9;     // central-difference step (relative, scaled variables)
  long jacobians = 0;              // Jacobians formed

  int dim() const { return 12 + rates->n_internal(); }

  void unpack(const double* y, Vector6& s, Vector6& e, VectorX& h) const {
    for (int i = 0; i < 6; ++i) {
      s[i] = y[i] * stress_scale;
      e[i] = y[6 + i] * strain_scale;
    }
    h.resize(rates->n_internal());
    for (int i = 0; i < h.size(); ++i) h[i] = y[12 + i] * h_scale[i];
  }
  void pack(const Vector6& s, const Vector6& e, const VectorX& h, double* y) const {
    for (int i = 0; i < 6; ++i) {
      y[i] = s[i] / stress_scale;
      y[6 + i] = e[i] / strain_scale;
    }
    for (int i = 0; i < h.size(); ++i) y[12 + i] = h[i] / h_scale[i];
  }

  /// Rates of sigma, eps, h and lambda_dot in the given regime.
  bool rates_at(const Vector6& s, const VectorX& h, bool plastic_regime, Vector6& s_dot,
                Vector6& e_dot, VectorX& h_dot, double& lambda_dot) const {
    const Matrix6 D = rates->elastic_stiffness(s, h);
    const MatrixX6 Ht = rates->internal_rate_total(s, h);
    Matrix6 Dx = D;
    Vector6 k = Vector6::Zero(), Dm = Vector6::Zero();
    VectorX hp = VectorX::Zero(h.size());
    double den = 1.0;
    if (plastic_regime) {
      const Vector6 a = rates->yield_gradient(s, h);
      const VectorX ah = rates->yield_gradient_internal(s, h);
      const Vector6 m = rates->flow_direction(s, h);
      hp = rates->internal_rate_plastic(s, h);
      Dm = D * m;
      den = a.dot(Dm) - ah.dot(hp);
      k = D.transpose() * a + Ht.transpose() * ah;
      if (!(std::abs(den) > 0.0) || !std::isfinite(den)) return false;
      Dx = D - Dm * k.transpose() / den;
    }
    if (strain_controlled) {
      e_dot = c_rate;
    } else {
      // (independence judged on rows of one scale, and the solve with every nonzero pivot: where
      // J's own rank test found 6, the same solve; stiff states are no longer refused)
      const Matrix6 J = path->A + path->B * Dx;
      if (!rows_independent(J)) return false;
      Eigen::FullPivLU<Matrix6> lu;
      lu.setThreshold(0.0);
      lu.compute(J);
      e_dot = lu.solve(c_rate);
    }
    s_dot = Dx * e_dot;
    lambda_dot = plastic_regime ? k.dot(e_dot) / den : 0.0;
    h_dot = hp * lambda_dot + Ht * e_dot;
    return s_dot.allFinite() && e_dot.allFinite() && h_dot.allFinite();
  }

  /// > 0 once the current regime is no longer valid.
  double switch_value(const double* y) const {
    Vector6 s, e, sd, ed;
    VectorX h, hd;
    unpack(y, s, e, h);
    if (!plastic) return rates->yield(s, h);
    double ld = 0.0;
    if (!rates_at(s, h, true, sd, ed, hd, ld)) return 0.0;
    return -ld;
  }
};

int rhs(double /*t*/, const double y[], double dydt[], void* params) {
  const auto& sys = *static_cast<const System*>(params);
  Vector6 s, e, sd, ed;
  VectorX h, hd;
  sys.unpack(y, s, e, h);
  double ld = 0.0;
  if (!sys.rates_at(s, h, sys.plastic, sd, ed, hd, ld)) return GSL_EBADFUNC;
  for (int i = 0; i < 6; ++i) {
    dydt[i] = sd[i] / sys.stress_scale;
    dydt[6 + i] = ed[i] / sys.strain_scale;
  }
  for (int i = 0; i < hd.size(); ++i) dydt[12 + i] = hd[i] / sys.h_scale[i];
  return GSL_SUCCESS;
}

// Jacobian of the scaled rates by central differences of rhs() (the stiff
// steppers need it; the rates are autonomous on a segment, so df/dt = 0). The
// rates depend on sigma and h only, so the strain columns are zero.
int jacobian(double t, const double y[], double* dfdy, double dfdt[], void* params) {
  auto& sys = *static_cast<System*>(params);
  const std::size_t n = static_cast<std::size_t>(sys.dim());
  std::vector<double> yp(y, y + n), fp(n), fm(n);
  for (std::size_t k = 0; k < n * n; ++k) dfdy[k] = 0.0;
  for (std::size_t i = 0; i < n; ++i) dfdt[i] = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    if (j >= 6 && j < 12) continue;  // strain: no influence on the rates
    const double d = sys.jacobian_step * std::max(1.0, std::abs(y[j]));
    yp[j] = y[j] + d;
    if (rhs(t, yp.data(), fp.data(), params) != GSL_SUCCESS) return GSL_EBADFUNC;
    yp[j] = y[j] - d;
    if (rhs(t, yp.data(), fm.data(), params) != GSL_SUCCESS) return GSL_EBADFUNC;
    yp[j] = y[j];
    for (std::size_t i = 0; i < n; ++i) dfdy[i * n + j] = (fp[i] - fm[i]) / (2.0 * d);
  }
  ++sys.jacobians;
  return GSL_SUCCESS;
}

const gsl_odeiv2_step_type* gsl_type(ReferenceStepper s) {
  switch (s) {
    case ReferenceStepper::msbdf: return gsl_odeiv2_step_msbdf;
    case ReferenceStepper::bsimp: return gsl_odeiv2_step_bsimp;
    case ReferenceStepper::rk4imp: return gsl_odeiv2_step_rk4imp;
    case ReferenceStepper::automatic:
    case ReferenceStepper::rk8pd: break;
  }
  return gsl_odeiv2_step_rk8pd;
}

// A GSL driver object holds the stepper, control and evolve objects: the
// multistep and implicit steppers (msbdf, rk4imp) read the control through it.
struct GslOde {
  gsl_odeiv2_system sys;
  gsl_odeiv2_driver* driver;
  gsl_odeiv2_step* step;
  gsl_odeiv2_control* control;
  gsl_odeiv2_evolve* evolve;
  GslOde(System* s, double tol, ReferenceStepper stepper) {
    sys = {rhs, jacobian, static_cast<std::size_t>(s->dim()), s};
    driver = gsl_odeiv2_driver_alloc_standard_new(&sys, gsl_type(stepper), 1e-6, tol, tol, 1.0, 0.0);
    if (driver == nullptr) throw std::runtime_error("GSL driver allocation failed");
    step = driver->s;
    control = driver->c;
    evolve = driver->e;
  }
  ~GslOde() { gsl_odeiv2_driver_free(driver); }
  GslOde(const GslOde&) = delete;
  GslOde& operator=(const GslOde&) = delete;
  void reset() {
    gsl_odeiv2_evolve_reset(evolve);
    gsl_odeiv2_step_reset(step);
  }
  /// Integrates y from t0 to t1 (same regime), true on success.
  bool integrate_to(double& t, double t1, double& h, std::vector<double>& y, long& steps) {
    while (t < t1) {
      const int st = gsl_odeiv2_evolve_apply(evolve, control, step, &sys, &t, t1, &h, y.data());
      if (st != GSL_SUCCESS) return false;
      ++steps;
    }
    return true;
  }
};

}  // namespace

const char* stepper_name(ReferenceStepper s) {
  switch (s) {
    case ReferenceStepper::automatic: return "automatic";
    case ReferenceStepper::rk8pd: return "rk8pd";
    case ReferenceStepper::msbdf: return "msbdf";
    case ReferenceStepper::bsimp: return "bsimp";
    case ReferenceStepper::rk4imp: return "rk4imp";
  }
  return "unknown";
}

namespace {

ReferenceSolution solve_with(const RateModel& rates, const LoadPath& path, const std::vector<double>& output_times,
                             const ReferenceOptions& options, ReferenceStepper stepper, long max_steps) {
  ReferenceSolution sol;
  sol.stepper_used = stepper;
  System sys;
  sys.jacobian_step = options.jacobian_step;
  sys.rates = &rates;
  sys.path = &path;
  sys.strain_controlled = path.A == Matrix6::Identity() && path.B.isZero(0.0);
  const double p0 = std::max(std::abs(rates.mean_stress(path.initial_stress)), 1.0);
  sys.stress_scale = p0;
  sys.strain_scale = 1e-2;
  VectorX h = path.initial_internal.size() == rates.n_internal()
                  ? path.initial_internal
                  : rates.initial_internal(path.initial_stress, path.ocr);
  sys.h_scale = rates.internal_scale(h);
  std::vector<double> y(sys.dim());
  sys.pack(path.initial_stress, Vector6::Zero(), h, y.data());

  GslOde ode(&sys, options.tolerance, stepper);
  double t = 0.0;
  std::size_t next_out = 0;
  auto record = [&](double tt) {
    ReferencePoint pt;
    pt.t = tt;
    sys.unpack(y.data(), pt.stress, pt.strain, pt.internal);
    pt.p_x = rates.p_x(pt.internal);
    pt.plastic = sys.plastic;
    sol.points.push_back(pt);
  };
  while (next_out < output_times.size() && output_times[next_out] <= 0.0) record(output_times[next_out++]);

  for (int seg = 0; seg < path.n_segments(); ++seg) {
    const Vector6 c0 = seg == 0 ? path.initial_target() : path.segment_targets[seg - 1];
    sys.c_rate = path.segment_targets[seg] - c0;
    const double t_end = seg + 1.0;
    // Regime at the segment start: plastic if on the surface and loading.
    {
      Vector6 s, e, sd, ed;
      VectorX hh, hd;
      sys.unpack(y.data(), s, e, hh);
      double ld = 0.0;
      sys.plastic = rates.yield(s, hh) > -options.surface_tolerance &&
                    sys.rates_at(s, hh, true, sd, ed, hd, ld) && ld > 0.0;
    }
    ode.reset();
    double h_step = 1e-6;
    while (t < t_end) {
      const double t_stop =
          next_out < output_times.size() ? std::min(output_times[next_out], t_end) : t_end;
      const std::vector<double> y_prev = y;
      const double t_prev = t;
      const int st = gsl_odeiv2_evolve_apply(ode.evolve, ode.control, ode.step, &ode.sys, &t,
                                             t_stop, &h_step, y.data());
      if (st != GSL_SUCCESS || ++sol.steps > max_steps) {
        sol.ok = false;
        sol.jacobian_evaluations = sys.jacobians;
        {
          Vector6 s, e;
          VectorX hh;
          sys.unpack(y.data(), s, e, hh);
          sol.failed_at_t = t;
          sol.failed_at_mean_stress = rates.mean_stress(s);
          // The strain-controlled rate problem ends where the plastic modulus
          // a.D.m - a_h.h_p vanishes (lambda_dot = k.eps_dot / den -> infinity).
          if (st != GSL_SUCCESS && sys.plastic) {
            const Matrix6 D = rates.elastic_stiffness(s, hh);
            const Vector6 a = rates.yield_gradient(s, hh);
            const double aDa = a.dot(D * a);
            const double den = a.dot(D * rates.flow_direction(s, hh)) -
                               rates.yield_gradient_internal(s, hh).dot(rates.internal_rate_plastic(s, hh));
            sol.plastic_modulus_ratio = aDa > 0.0 ? den / aDa : 0.0;
            sol.ended_at_limit_point = std::abs(sol.plastic_modulus_ratio) < 1e-3;
          }
        }
        sol.message = std::string(stepper_name(stepper)) +
                      (st != GSL_SUCCESS ? std::string(": GSL integration failed at t = ") + format_g(t) + " (" +
                                               std::string(gsl_strerror(st)) + ")"
                                         : std::string(": step budget ") + std::to_string(max_steps) +
                                               " exhausted at t = " + format_g(t)) +
                      (sol.ended_at_limit_point ? " (limit point: the plastic modulus a.D.m - a_h.h_p vanishes)" : "");
        return sol;
      }
      if (sys.switch_value(y.data()) > 0.0) {
        // The regime ended inside (t_prev, t]: bisect on the end time.
        double lo = t_prev, hi = t;
        std::vector<double> y_hi = y;
        for (int it = 0; it < 60 && hi - lo > 1e-15 * std::max(1.0, hi); ++it) {
          const double mid = 0.5 * (lo + hi);
          std::vector<double> ym = y_prev;
          double tm = t_prev, hm = std::min(h_step, mid - t_prev);
          ode.reset();
          long dummy = 0;
          if (hm <= 0.0 || !ode.integrate_to(tm, mid, hm, ym, dummy)) break;
          if (sys.switch_value(ym.data()) > 0.0) {
            hi = mid;
            y_hi = ym;
          } else {
            lo = mid;
          }
        }
        t = hi;
        y = y_hi;
        sys.plastic = !sys.plastic;
        ++sol.switches;
        ode.reset();
        h_step = std::max(1e-9, 1e-3 * (t_stop - t));
        if (sol.switches > 100000) {
          sol.ok = false;
          sol.message = "regime chatter";
          return sol;
        }
      }
      if (sys.plastic) {
        Vector6 s, e;
        VectorX hh;
        sys.unpack(y.data(), s, e, hh);
        sol.max_yield_drift = std::max(sol.max_yield_drift, std::abs(rates.yield(s, hh)));
      }
      while (next_out < output_times.size() && output_times[next_out] <= t + 1e-14) {
        record(output_times[next_out++]);
      }
    }
  }
  sol.jacobian_evaluations = sys.jacobians;
  return sol;
}

}  // namespace

ReferenceSolution solve_reference(const RateModel& rates, const LoadPath& path,
                                  const std::vector<double>& output_times,
                                  const ReferenceOptions& options) {
  gsl_set_error_handler_off();
  if (options.stepper != ReferenceStepper::automatic)
    return solve_with(rates, path, output_times, options, options.stepper, options.max_steps);
  const long budget = std::min(options.explicit_max_steps, options.max_steps);
  ReferenceSolution first = solve_with(rates, path, output_times, options, ReferenceStepper::rk8pd, budget);
  if (first.ok) return first;
  if (first.ended_at_limit_point) return first;  // no stepper continues past it
  ReferenceSolution stiff =
      solve_with(rates, path, output_times, options, ReferenceStepper::msbdf,
                 std::min(options.max_steps, options.stiff_max_steps));
  stiff.explicit_steps_tried = first.steps;
  if (!stiff.ok) stiff.message = first.message + "; then " + stiff.message;
  return stiff;
}

}  // namespace microplast::accuracy
