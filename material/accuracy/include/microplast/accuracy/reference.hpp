#pragma once
// Reference solution of the continuum rate equations (rate_model.hpp) along
// a mixed-control load path (load_path.hpp), integrated by GSL at a tight
// tolerance: Runge-Kutta Prince-Dormand 8(9) (gsl_odeiv2_step_rk8pd) where
// the equations are not stiff, and a stiff stepper (gsl_odeiv2_step_msbdf,
// variable-order BDF, or bsimp / rk4imp) where rk8pd stalls: near the vertex
// q = 0 of the stress-dilatancy flow the faded deviatoric flow
// m_q = eta / sqrt(eta^2 + eta_fade^2) pulls q to ~eta_fade p at a rate
// ~ 2G lambda_dot / (eta_fade p), a stiffness ratio ~ 1/eta_fade that an
// explicit method pays for in step count. The stiff steppers get the Jacobian
// by central differences of the same rate function (the rates depend on the
// stress and the internal variables only; the strain columns are zero).
// Elastic-plastic switches are located by bisection to round-off (the rates
// jump there), segment ends are hard breakpoints, and the drift off the yield
// surface of the plastic part is reported (no projection: the drift measures
// the reference's own accuracy).
#include <string>
#include <vector>

#include "microplast/accuracy/load_path.hpp"
#include "microplast/accuracy/rate_model.hpp"

namespace microplast::accuracy {

/// GSL stepper of the reference. `automatic`: rk8pd with a budget of
/// `explicit_max_steps` accepted steps, and if it does not finish within it
/// (or GSL gives up), the whole path again from the start with msbdf.
enum class ReferenceStepper { automatic = 0, rk8pd = 1, msbdf = 2, bsimp = 3, rk4imp = 4 };
const char* stepper_name(ReferenceStepper s);

struct ReferenceOptions {
  double tolerance = 1e-11;           ///< GSL epsabs = epsrel on scaled variables
  double surface_tolerance = 1e-9;    ///< |f| below which a segment starts on the surface
  long max_steps = 2'000'000;         ///< accepted-step budget of the (final) stepper
  ReferenceStepper stepper = ReferenceStepper::automatic;
  long explicit_max_steps = 20'000;   ///< rk8pd budget before the stiff fallback (automatic)
  /// msbdf budget of the fallback (automatic; min with max_steps): it needs
  /// <= 1 300 steps on every map increment, so more means a start the rate
  /// equations cannot follow (e.g. a replay from forward Euler's state off
  /// the surface) -- fail fast instead of grinding.
  long stiff_max_steps = 50'000;
  /// Central-difference step of the Jacobian, relative to max(1, |y_i|) of the
  /// scaled variables (stress / p0, h / h0): well below eta_fade = 1e-6, where
  /// the flow's curvature sits.
  double jacobian_step = 1e-9;
};

struct ReferencePoint {
  double t = 0.0;
  Vector6 stress = Vector6::Zero();
  Vector6 strain = Vector6::Zero();
  VectorX internal;
  double p_x = 0.0;
  bool plastic = false;
};

struct ReferenceSolution {
  std::vector<ReferencePoint> points;  ///< at the requested output times
  double max_yield_drift = 0.0;        ///< max |f| over accepted plastic steps
  long steps = 0;                      ///< accepted GSL steps (of the stepper that produced it)
  long explicit_steps_tried = 0;       ///< automatic: rk8pd steps spent before the fallback (0: none)
  long jacobian_evaluations = 0;       ///< stiff steppers: Jacobians formed
  ReferenceStepper stepper_used = ReferenceStepper::rk8pd;
  /// Not ok: time and mean stress of the last accepted state, and there
  /// (plastic) the plastic modulus den = a.D.m - a_h.h_p over a.D.a. A GSL
  /// failure with |den / a.D.a| < 1e-3 is a limit point of the strain-driven
  /// rate problem (lambda_dot = k.eps_dot / den grows without bound: with the
  /// strongly dilatant stress-dilatancy flow at large q/p, a.D.m < 0 and the
  /// hardening term cancels it); no stepper continues past it.
  double failed_at_t = -1.0;
  double failed_at_mean_stress = 0.0;
  double plastic_modulus_ratio = 0.0;
  bool ended_at_limit_point = false;
  int switches = 0;                    ///< elastic <-> plastic transitions located
  bool ok = true;
  std::string message;
};

/// Integrates `rates` along `path`, reporting the state at `output_times`
/// (sorted, within [0, path.n_segments()]).
ReferenceSolution solve_reference(const RateModel& rates, const LoadPath& path,
                                  const std::vector<double>& output_times,
                                  const ReferenceOptions& options = {});

/// Output times k / per_segment for k = 0 .. n_segments * per_segment.
std::vector<double> uniform_times(const LoadPath& path, int per_segment);

}  // namespace microplast::accuracy
