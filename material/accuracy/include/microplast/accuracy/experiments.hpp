#pragma once
// The experiments of issue 7 at the material point. Each returns a CsvTable
// (docs/accuracy.md explains every column) so that the program, the tests and
// the docs share one definition.
#include <functional>
#include <string>
#include <vector>

#include "microplast/accuracy/load_path.hpp"
#include "microplast/accuracy/point_driver.hpp"
#include "microplast/accuracy/rate_model.hpp"
#include "microplast/accuracy/reference.hpp"
#include "microplast/model.hpp"
#include "microplast/support/csv.hpp"

namespace microplast::accuracy {

/// CPU time of the calling thread, seconds.
double thread_cpu_seconds();

/// One integrator setting of a work-precision or map experiment.
struct IntegratorSetting {
  IntegratorKind kind = IntegratorKind::implicit_backward_euler;
  double substep_tolerance = 1e-6;  ///< STOL (explicit only)
  double step_error_tolerance = 0;  ///< implicit only: > 0 the step error control, the host retrying flagged steps
  std::string label() const;        ///< "implicit", "implicit_tol1e-3", "explicit_stol1e-4", "forward_euler"
  int code() const;                 ///< 0 implicit, 1 explicit, 2 forward Euler, 3 implicit with step error control
  /// The CSVs' `stol` column: STOL (explicit), step_error_tolerance (implicit: 0 without the control)
  double stol_column() const {
    return kind == IntegratorKind::explicit_substepping ? substep_tolerance : step_error_tolerance;
  }
};

struct WorkPrecisionOptions {
  std::vector<int> steps = {5, 10, 20, 50, 100, 200, 500, 1000, 2000};  ///< load steps per segment
  std::vector<double> stols = {1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8};
  std::vector<int> explicit_steps = {10, 100};  ///< load steps at which the STOL curve is drawn
  /// Implicit with the step error control (code 3, the tolerance in the `stol` column), at the first
  /// of explicit_steps load steps; empty: none.
  std::vector<double> step_error_tolerances = {};
  int reference_per_segment = 2000;             ///< every entry of `steps` must divide it
  double min_seconds = 0.02;                    ///< repeat a run until this much CPU time
  int repeats = 3;                              ///< median of this many timings
  /// A timing sample longer than this many CPU seconds is taken alone (no
  /// repeats): its clock noise is small, and explicit runs at tight STOL with
  /// the difference tangent take minutes each.
  double single_sample_seconds = 1.0;
  /// Called after each run (integrator setting and step count) with one line:
  /// setting, CPU per path for both tangents, host iterations, cuts.
  std::function<void(const std::string&)> on_run;
  /// error_integrator replays at most this many accepted sub-increments,
  /// evenly strided (0: all); the replays (GSL) dominate the cost of a chart.
  int max_replays = 0;
  ReferenceOptions reference;
};

/// The path with the reference's internal variables taken from the model's
/// own initial state (same p_x, N, e), so both start from one point.
LoadPath start_from_model(const Model& model, const RateModel& rates, LoadPath path);

/// Columns: integrator (0 implicit, 1 explicit, 2 forward Euler, 3 implicit with
/// the step error control), stol (explicit: STOL; code 3: step_error_tolerance), steps,
/// cpu_s (per path), error (point_driver.hpp: max relative stress/strain error
/// along the path against the continuum reference: integrator + load-step
/// error), error_integrator (largest local error of one load step: the step's
/// straight strain increment replayed from the run's own state with the exact
/// GSL integration; the integrator alone),
/// yield_at_reference (|f_model(sigma_ref_end, state_end)|: how far the final
/// hardened surface of the model sits from the reference's final stress), completed, iterations, host_iterations,
/// step_cuts, unreliable, silent_failures.
CsvTable work_precision(const Model& model, const RateModel& rates, const LoadPath& path,
                        const WorkPrecisionOptions& options, ReferenceSolution* reference_out = nullptr);

/// Start point of an iso-error map: on the yield surface at (p, q).
struct StartPoint {
  std::string name;      ///< "tip", "critical_state", "dry_side", "low_p"
  double p = 50e3;       ///< Pa, compression positive
  double q = 0.0;        ///< Pa
  std::string description;
};

struct MapOptions {
  int n_normal = 21;       ///< grid points along the normal (alpha in [0, extent])
  int n_tangent = 41;      ///< along the tangent (beta in [-extent, extent])
  double extent = 10.0;    ///< in multiples of the elastic strain scale p / K_v
  std::vector<IntegratorSetting> integrators;
  ReferenceOptions reference;
  double drift_tolerance = 1e-6;  ///< |f| beyond which a "converged" plastic result is off the surface
  int max_substeps = 100000;      ///< IntegrationOptions::max_substeps of the explicit integrators
  bool with_reference = true;     ///< false: outcomes only (error_pct = 0, reference_ok = 0), no GSL solve
};

/// The four start points of the maps on the surface through the isotropic
/// point p_x: tip (p = 0.98 p_x), critical_state (zero plastic dilatancy of
/// the flow rule), dry_side (q/p = 1.6), low_p (q/p = 1.96, sigma_3 = 0.02 p).
std::vector<StartPoint> standard_start_points(const RateModel& rates, double p_x);

/// Failure classes of a map point (column `outcome`).
enum class Outcome : int {
  ok = 0,              ///< success, finite, on the surface (or elastic)
  failed_safely = 1,   ///< status not success, stress = stress_n, finite, ratio < 1
  unsafe_failure = 2,  ///< status not success but ratio >= 1 or stress changed / non-finite
  silent_nan = 3,      ///< success with a non-finite result
  silent_negative_p = 4,  ///< success with p < 0
  silent_drift = 5,    ///< status converged, plastic, |f| > drift tolerance
  flagged_unreliable = 6,  ///< converged_unreliable with ratio < 1 (e.g. apex return in tension): safe
};

/// The strain increments of a map around one start point: alpha along the
/// elastic image of the yield normal, beta along the tangent, both in
/// multiples of the elastic strain scale p / K_v.
struct MapGrid {
  struct Point {
    double alpha = 0.0, beta = 0.0;
    Eigen::Vector2d d = Eigen::Vector2d::Zero();  ///< (deps_v, deps_q)
    Vector6 deps = Vector6::Zero();
  };
  Vector6 stress0 = Vector6::Zero();
  StateVector state0;
  VectorX h0;          ///< the reference's internal variables of state0
  double ocr = 1.0;
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();
  double eps_scale = 0.0;
  std::vector<Point> points;  ///< n_normal x n_tangent, beta fastest
};
MapGrid map_grid(const Model& model, const RateModel& rates, const StartPoint& start, const MapOptions& options);

/// Iso-error and failure map around one start point. Columns: alpha, beta
/// (normalised), deps_v, deps_q, integrator, stol, error_pct, status, ratio,
/// iterations, outcome, yield_end, p_end, reference_ok, reference_stepper
/// (0 none, 1 rk8pd, 2 msbdf ...), reference_steps.
CsvTable iso_error_map(const Model& model, const RateModel& rates, const StartPoint& start,
                       const MapOptions& options);

/// The two GSL references on every increment of a map: rk8pd (budget
/// `explicit_budget` steps) and msbdf (options.reference.max_steps), their
/// steps, CPU and the relative difference of the final stresses where both
/// finish. Columns: alpha, beta, deps_v, deps_q, rk8pd_ok, rk8pd_steps,
/// rk8pd_cpu_s, msbdf_ok, msbdf_steps, msbdf_jacobians, msbdf_cpu_s,
/// difference, q_over_p_end.
CsvTable reference_stepper_check(const Model& model, const RateModel& rates, const StartPoint& start,
                                 const MapOptions& options, long explicit_budget);

/// The eq. (10) surface as written, f = q/p - kappa (p_x/p - 1)^n, against the
/// smooth form g/p_x = (p + p^(1-1/n)(q/kappa)^(1/n))/p_x - 1 along p at fixed
/// q/p_x, with |df/dp|: columns p_over_px, q_over_px, f_naive (NaN -> flag),
/// naive_defined, dfdp_naive, g_smooth, dgdp_smooth.
CsvTable naive_versus_smooth(double kappa, double n, const std::vector<double>& q_over_px, int points);

}  // namespace microplast::accuracy
