#include "microplast/accuracy/experiments.hpp"

#include "microplast/support/error.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <stdexcept>

namespace microplast::accuracy {

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string IntegratorSetting::label() const {
  switch (kind) {
    case IntegratorKind::implicit_backward_euler: {
      if (!(step_error_tolerance > 0)) return "implicit";
      char buf[32];
      std::snprintf(buf, sizeof buf, "implicit_tol%.0e", step_error_tolerance);
      return buf;
    }
    case IntegratorKind::forward_euler: return "forward_euler";
    case IntegratorKind::explicit_substepping: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "explicit_stol%.0e", substep_tolerance);
      return buf;
    }
  }
  return "unknown";
}

int IntegratorSetting::code() const {
  switch (kind) {
    case IntegratorKind::implicit_backward_euler: return step_error_tolerance > 0 ? 3 : 0;
    case IntegratorKind::explicit_substepping: return 1;
    case IntegratorKind::forward_euler: return 2;
  }
  return -1;
}

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// CPU seconds of one run of `drive`, median over repeats, each repeat long
// enough to be above the clock's resolution.
double time_drive(const Model& model, const LoadPath& path, const DriveOptions& o,
                  const WorkPrecisionOptions& wp) {
  std::vector<double> samples;
  for (int r = 0; r < wp.repeats; ++r) {
    int runs = 0;
    const double t0 = thread_cpu_seconds();
    double t1 = t0;
    do {
      const DriveResult res = drive(model, path, o);
      (void)res;
      ++runs;
      t1 = thread_cpu_seconds();
    } while (t1 - t0 < wp.min_seconds && runs < 100000);
    samples.push_back((t1 - t0) / runs);
    if (samples.back() > wp.single_sample_seconds) break;
  }
  return median(samples);
}

}  // namespace

LoadPath start_from_model(const Model& model, const RateModel& rates, LoadPath path) {
  if (model.state_table().empty()) return path;
  InitialConditions ic;
  ic.stress = path.initial_stress;
  ic.overconsolidation_ratio = path.ocr;
  path.initial_internal = rates.internal_from_state(model.state_table(), model.initial_state(ic));
  return path;
}

CsvTable work_precision(const Model& model, const RateModel& rates, const LoadPath& path_in,
                        const WorkPrecisionOptions& wp, ReferenceSolution* reference_out) {
  const LoadPath path = start_from_model(model, rates, path_in);
  const ReferenceSolution ref =
      solve_reference(rates, path, uniform_times(path, wp.reference_per_segment), wp.reference);
  if (!ref.ok) throw std::runtime_error("reference on path " + path.name + " failed: " + ref.message);
  if (reference_out) *reference_out = ref;

  // The integrator's own error: every accepted load step's straight strain
  // increment replayed from the run's own state with the exact integrator
  // (GSL, reference.hpp); error_integrator is the largest such local error.
  auto local_error = [&](const DriveResult& run) {
    double e = 0.0;
    const std::size_t stride =
        wp.max_replays > 0 ? std::max<std::size_t>(1, (run.substeps.size() + wp.max_replays - 1) / wp.max_replays) : 1;
    for (std::size_t i = 0; i < run.substeps.size(); i += stride) {
      const Substep& st = run.substeps[i];
      LoadPath inc = strain_increment_path(st.stress_n, 1.0, st.strain_increment);
      inc.initial_internal = rates.internal_from_state(model.state_table(), st.state_n);
      const ReferenceSolution one = solve_reference(rates, inc, {1.0}, wp.reference);
      if (!one.ok || one.points.empty()) return 1.0;
      const Vector6& s_ex = one.points.back().stress;
      e = std::max(e, (st.stress - s_ex).norm() / std::max(s_ex.norm(), 1e-300));
    }
    return e;
  };
  CsvTable table({"integrator", "stol", "steps", "cpu_s", "error", "error_integrator",
                  "yield_at_reference", "completed",
                  "iterations", "host_iterations", "step_cuts", "unreliable", "silent_failures",
                  "error_stress", "cpu_s_continuum", "error_continuum", "completed_continuum",
                  "host_iterations_continuum", "step_cuts_continuum", "error_stress_continuum"});
  table.set_comment("tangent", "cpu_s, host_iterations, step_cuts and the errors: the host asks the integrator for TangentRequest::consistent (the UMAT contract, what microplast-point and an FE host ask and pay: explicit and forward Euler return the central-difference derivative of their update, 12 extra updates per plastic call); *_continuum: the same run with TangentRequest::continuum (D_ep at the end state, a quasi-Newton for the stress-controlled rows; implicit returns the same matrix for both requests)");
  table.set_comment("integrator", "0 implicit backward Euler, 1 explicit substepping (stol = STOL), 2 forward Euler + drift correction, 3 implicit with the step error control (stol = step_error_tolerance; the host retries the steps it flags; step_cuts counts those retries and any failure cuts)");
  table.set_comment("error_stress", "max over load steps of |sigma - sigma_ref|/|sigma_ref| alone (without the strain part of `error`, which at the first step of a path from the tip is relative to a tiny strain)");
  table.set_comment("path", path.name + ": " + path.description);
  table.set_comment("model", std::string(model.name()));
  table.set_comment("build", std::string("microplast ") + version_string() + " (git describe at configure time)");
  {
    char b[240];
    std::snprintf(b, sizeof b, "GSL %s (%s), tolerance %g, %ld steps, max yield drift %.3g; replays of error_integrator: %s",
                  stepper_name(ref.stepper_used), stepper_name(wp.reference.stepper), wp.reference.tolerance, ref.steps,
                  ref.max_yield_drift, wp.reference.stepper == ReferenceStepper::automatic ? "rk8pd, msbdf where rk8pd stalls" : stepper_name(wp.reference.stepper));
    table.set_comment("reference", b);
  }
  table.set_comment("error", "max over load steps of max(|sigma - sigma_ref|/|sigma_ref|, |eps - eps_ref|/|eps_ref|) (Mandel norms)");
  table.set_comment("cpu_s", std::string("thread CPU seconds per path, median of ") + std::to_string(wp.repeats) +
                                " (one sample where a run takes more than " + std::to_string(wp.single_sample_seconds).substr(0, 4) + " s)");

  // Max over the load steps of the relative stress error alone.
  auto stress_error = [&](const DriveResult& res, int stride) {
    double e = 0.0;
    for (std::size_t k = 1; k < res.records.size(); ++k) {
      const std::size_t j = k * static_cast<std::size_t>(stride);
      if (j >= ref.points.size()) break;
      const Vector6& s_ref = ref.points[j].stress;
      e = std::max(e, (res.records[k].stress - s_ref).norm() / std::max(s_ref.norm(), 1e-300));
    }
    return e;
  };
  auto run = [&](const IntegratorSetting& setting, int steps) {
    if (wp.reference_per_segment % steps != 0)
      throw std::invalid_argument("work_precision: steps must divide reference_per_segment");
    DriveOptions o;
    o.integration.integrator = setting.kind;
    o.integration.substep_tolerance = setting.substep_tolerance;
    o.integration.step_error_tolerance = setting.step_error_tolerance;
    o.retry_step_error = setting.step_error_tolerance > 0;
    o.integration.tangent = TangentRequest::consistent;
    o.steps_per_segment = steps;
    // The explicit result is not a smooth function of the increment (the
    // substep count jumps): the host converges only to the STOL noise level.
    if (setting.kind == IntegratorKind::explicit_substepping)
      o.newton_tolerance = std::max(1e-10, setting.substep_tolerance);
    o.record_substeps = true;
    const double t_rec = thread_cpu_seconds();
    const DriveResult res = drive(model, path, o);
    const double cpu_recorded = thread_cpu_seconds() - t_rec;
    o.record_substeps = false;
    double err = 1.0, f_ref = 1.0, err_int = 1.0, err_stress = 1.0;
    if (res.completed) {
      err = max_relative_error(res, ref, wp.reference_per_segment, steps);
      const int stride = wp.reference_per_segment / steps;
      err_stress = stress_error(res, stride);
      err_int = local_error(res);
      // The project's state layout is its own; how far its final surface sits
      // from the reference's final stress is |f_model(sigma_ref_end, state_end)|.
      const auto& end = res.records.back();
      f_ref = std::abs(model.yield_value(ref.points.back().stress, end.state));
    }
    // A run longer than single_sample_seconds is its own timing sample (the
    // substep record costs < 1 % of such a run).
    const double cpu = !res.completed                            ? 0.0
                       : cpu_recorded > wp.single_sample_seconds ? cpu_recorded
                                                                 : time_drive(model, path, o, wp);
    // The same run with the continuum tangent: its cost and its error.
    DriveOptions oc = o;
    oc.integration.tangent = TangentRequest::continuum;
    const double t_c = thread_cpu_seconds();
    const DriveResult rc = drive(model, path, oc);
    const double cpu_first_c = thread_cpu_seconds() - t_c;
    const double err_c = rc.completed ? max_relative_error(rc, ref, wp.reference_per_segment, steps) : 1.0;
    const double err_stress_c = rc.completed ? stress_error(rc, wp.reference_per_segment / steps) : 1.0;
    const double cpu_c = !rc.completed                           ? 0.0
                         : cpu_first_c > wp.single_sample_seconds ? cpu_first_c
                                                                  : time_drive(model, path, oc, wp);
    if (wp.on_run) {
      char line[320];
      std::snprintf(line, sizeof line,
                    "%s, %d steps: consistent tangent %.3g s CPU per path, %ld host iterations, %ld cuts%s; "
                    "continuum %.3g s, %ld host iterations, %ld cuts%s",
                    setting.label().c_str(), steps, cpu, static_cast<long>(res.host_iterations),
                    static_cast<long>(res.step_cuts), res.completed ? "" : " (not completed)", cpu_c,
                    static_cast<long>(rc.host_iterations), static_cast<long>(rc.step_cuts),
                    rc.completed ? "" : " (not completed)");
      wp.on_run(line);
    }
    table.add_row({static_cast<double>(setting.code()), setting.stol_column(),
                   static_cast<double>(steps), cpu, std::isfinite(err) ? err : 1.0,
                   std::isfinite(err_int) ? err_int : 1.0,
                   std::isfinite(f_ref) ? f_ref : 1.0, res.completed ? 1.0 : 0.0,
                   static_cast<double>(res.integrator_iterations), static_cast<double>(res.host_iterations),
                   static_cast<double>(res.step_cuts), static_cast<double>(res.unreliable),
                   static_cast<double>(res.silent_failures), std::isfinite(err_stress) ? err_stress : 1.0, cpu_c,
                   std::isfinite(err_c) ? err_c : 1.0, rc.completed ? 1.0 : 0.0,
                   static_cast<double>(rc.host_iterations), static_cast<double>(rc.step_cuts),
                   std::isfinite(err_stress_c) ? err_stress_c : 1.0});
  };
  for (int steps : wp.steps) run({IntegratorKind::implicit_backward_euler, 0.0}, steps);
  for (int steps : wp.steps) run({IntegratorKind::forward_euler, 0.0}, steps);
  for (int steps : wp.explicit_steps)
    for (double stol : wp.stols) run({IntegratorKind::explicit_substepping, stol}, steps);
  if (!wp.explicit_steps.empty())
    for (double tol : wp.step_error_tolerances)
      run({IntegratorKind::implicit_backward_euler, 0.0, tol}, wp.explicit_steps.front());
  return table;
}

namespace {

// q on the yield surface at p for the surface through the isotropic point p_x.
double surface_q(const RateModel& rates, double p, double p_x) {
  const VectorX h = rates.initial_internal(stress_from_components(p_x, p_x, p_x), 1.0);
  auto f = [&](double q) {
    return rates.yield(stress_from_components(p - q / 2, p + q / 2, p), h);
  };
  double lo = 0.0, hi = 4.0 * p_x;
  if (f(lo) > 0) return 0.0;
  for (int i = 0; i < 200 && hi - lo > 1e-13 * p_x; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

// p/p_x on the surface where q/p = eta (bisection; the ratio grows as p falls).
double p_at_ratio(const RateModel& rates, double eta, double p_x) {
  double lo = 1e-4 * p_x, hi = 0.9999 * p_x;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (surface_q(rates, mid, p_x) / mid > eta ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// p on the surface where the flow direction has no volumetric part.
double p_zero_dilatancy(const RateModel& rates, double p_x) {
  const VectorX h = rates.initial_internal(stress_from_components(p_x, p_x, p_x), 1.0);
  auto mv = [&](double p) {
    const double q = surface_q(rates, p, p_x);
    const Vector6 m = rates.flow_direction(stress_from_components(p - q / 2, p + q / 2, p), h);
    return -(m[0] + m[1]);  // compression-positive plastic volumetric rate
  };
  double lo = 0.2 * p_x, hi = 0.98 * p_x;  // dilatant (< 0) at lo, contractant at hi
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (mv(mid) > 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

std::vector<StartPoint> standard_start_points(const RateModel& rates, double p_x) {
  std::vector<StartPoint> s;
  auto add = [&](const std::string& name, double p, const std::string& d) {
    s.push_back({name, p, surface_q(rates, p, p_x), d});
  };
  add("tip", 0.98 * p_x, "near the tip, p = 0.98 p_x");
  add("critical_state", p_zero_dilatancy(rates, p_x), "zero plastic dilatancy (critical state of the flow rule)");
  add("dry_side", p_at_ratio(rates, 1.6, p_x), "dry side, q/p = 1.6 (softening under associated flow)");
  add("low_p", p_at_ratio(rates, 1.96, p_x), "q/p = 1.96: sigma_3 = 0.02 p, p -> 0 along sigma_3");
  return s;
}

MapGrid map_grid(const Model& model, const RateModel& rates, const StartPoint& start, const MapOptions& mo) {
  MapGrid g;
  // Start stress: plane-strain invariants with sigma_1 (axial, index 1) the
  // major; out of plane sigma_33 = p (the isotropic preparation keeps it near p).
  const double s1 = start.p + start.q / 2.0, s3 = start.p - start.q / 2.0;
  g.stress0 = stress_from_components(s3, s1, start.p);
  g.ocr = rates.ocr_on_surface(start.p, start.q);
  InitialConditions ic;
  ic.stress = g.stress0;
  ic.overconsolidation_ratio = g.ocr;
  g.state0 = model.initial_state(ic);

  // In-plane strain directions (unit in the Mandel norm): u_v compresses
  // both in-plane axes, u_q compresses the axial and extends the lateral one.
  Vector6 u_v = Vector6::Zero(), u_q = Vector6::Zero();
  u_v[0] = u_v[1] = -1.0 / std::sqrt(2.0);
  u_q[0] = 1.0 / std::sqrt(2.0);
  u_q[1] = -1.0 / std::sqrt(2.0);
  // Normal: the yield gradient of the reference model, in (u_v, u_q) coordinates
  // mapped through the elastic stiffness (direction of strain that loads
  // straight outward); tangent: perpendicular, positive toward larger q.
  g.h0 = model.state_table().empty() ? rates.initial_internal(g.stress0, g.ocr)
                                     : rates.internal_from_state(model.state_table(), g.state0);
  const Matrix6 D = rates.elastic_stiffness(g.stress0, g.h0);
  const Vector6 a = rates.yield_gradient(g.stress0, g.h0);
  // Strain direction e such that D e is parallel to a: e = D^-1 a.
  const Vector6 e_dir = D.fullPivLu().solve(a);
  g.normal = Eigen::Vector2d(u_v.dot(e_dir), u_q.dot(e_dir));
  g.normal.normalize();
  const Eigen::Vector2d tng(-g.normal[1], g.normal[0]);
  const double k_v = u_v.dot(D * u_v);
  g.eps_scale = start.p / k_v;
  for (int i = 0; i < mo.n_normal; ++i) {
    const double alpha = mo.n_normal > 1 ? mo.extent * i / (mo.n_normal - 1.0) : 0.0;
    for (int j = 0; j < mo.n_tangent; ++j) {
      const double beta = mo.n_tangent > 1 ? -mo.extent + 2.0 * mo.extent * j / (mo.n_tangent - 1.0) : 0.0;
      MapGrid::Point pt;
      pt.alpha = alpha;
      pt.beta = beta;
      pt.d = g.eps_scale * (alpha * g.normal + beta * tng);
      pt.deps = pt.d[0] * u_v + pt.d[1] * u_q;
      g.points.push_back(pt);
    }
  }
  return g;
}

CsvTable iso_error_map(const Model& model, const RateModel& rates, const StartPoint& start,
                       const MapOptions& mo) {
  const MapGrid grid = map_grid(model, rates, start, mo);
  const Vector6& stress0 = grid.stress0;
  const StateVector& state0 = grid.state0;
  const Eigen::Vector2d& nrm = grid.normal;
  const double eps_scale = grid.eps_scale;
  CsvTable table({"alpha", "beta", "deps_v", "deps_q", "integrator", "stol", "error_pct", "status",
                  "ratio", "iterations", "outcome", "yield_end", "p_end", "reference_ok",
                  "reference_stepper", "reference_steps"});
  table.set_comment("reference_stepper", "GSL stepper of the point's reference: -1 none, the increment reaches a limit point of the rate equations (plastic modulus 0, lambda_dot unbounded; no solution beyond), 0 none (not finished or not asked), 1 rk8pd, 2 msbdf (stiff fallback), 3 bsimp, 4 rk4imp");
  {
    char b[200];
    std::snprintf(b, sizeof b, "GSL, tolerance %g, stepper %s (rk8pd budget %ld steps, then msbdf), step budget %ld",
                  mo.reference.tolerance, stepper_name(mo.reference.stepper), mo.reference.explicit_max_steps,
                  mo.reference.max_steps);
    table.set_comment("reference", b);
  }
  table.set_comment("start", start.name + std::string(": p = ") + std::to_string(start.p) + " Pa, q = " +
                                 std::to_string(start.q) + " Pa, " + start.description);
  table.set_comment("model", std::string(model.name()));
  table.set_comment("build", std::string("microplast ") + version_string() + " (git describe at configure time)");
  table.set_comment("strain_scale", std::to_string(eps_scale) + " (= p / K_v, K_v = u_v.D.u_v)");
  table.set_comment("normal", std::string("(") + std::to_string(nrm[0]) + std::string(", ") + std::to_string(nrm[1]) +
                                  ") in (deps_v, deps_q) unit directions");
  table.set_comment("outcome", "0 ok, 1 failed safely, 2 unsafe failure, 3 silent NaN, 4 silent p<0, 5 silent drift, 6 flagged unreliable (ratio < 1)");

  {
    for (const MapGrid::Point& gp : grid.points) {
      const double alpha = gp.alpha, beta = gp.beta;
      const Eigen::Vector2d& d = gp.d;
      const Vector6& deps = gp.deps;
      LoadPath path = strain_increment_path(stress0, grid.ocr, deps);
      path.initial_internal = grid.h0;
      const ReferenceSolution ref =
          mo.with_reference ? solve_reference(rates, path, {1.0}, mo.reference) : ReferenceSolution{};
      const bool ref_ok = mo.with_reference && ref.ok && !ref.points.empty();
      const Vector6 s_ref = ref_ok ? ref.points.back().stress : stress0;
      for (const auto& setting : mo.integrators) {
        IntegrationOptions io;
        io.integrator = setting.kind;
        io.substep_tolerance = setting.substep_tolerance;
        io.step_error_tolerance = setting.step_error_tolerance;  // code 3: a flagged step is outcome 6
        // The maps read the stress, status, step ratio, iterations and state,
        // never the tangent. `continuum` returns exactly what `consistent`
        // returns in all of those (since 945f0ea the explicit and forward-Euler
        // consistent tangent is a central-difference derivative computed after
        // the update, which replaces only Result::tangent; implicit returns
        // the same matrix for both requests) and keeps the integrators'
        // finiteness check of the tangent, so the classification is the
        // host's; it skips the 12 extra updates per plastic explicit call.
        io.tangent = TangentRequest::continuum;
        io.max_substeps = mo.max_substeps;
        const Result res = model.integrate(stress0, state0, deps, io);
        const bool finite = res.stress.allFinite();
        const double p_end = finite ? rates.mean_stress(res.stress) : 0.0;
        const double f_end = finite ? model.yield_value(res.stress, res.state) : 0.0;
        Outcome out = Outcome::ok;
        if (!is_success(res.status)) {
          const bool unchanged = finite && (res.stress - stress0).norm() <= 1e-12 * stress0.norm();
          out = (unchanged && res.suggested_step_ratio < 1.0) ? Outcome::failed_safely : Outcome::unsafe_failure;
        } else if (res.status == Status::converged_unreliable && res.suggested_step_ratio < 1.0 && finite) {
          out = Outcome::flagged_unreliable;  // usable, but the caller is told to cut: safe
        } else if (!finite || !std::isfinite(f_end)) {
          out = Outcome::silent_nan;
        } else if (p_end < 0.0) {
          out = Outcome::silent_negative_p;
        } else if (res.plastic && std::abs(f_end) > mo.drift_tolerance) {
          out = Outcome::silent_drift;
        }
        double err = 0.0;
        if (is_success(res.status) && finite && ref_ok)
          err = 100.0 * (res.stress - s_ref).norm() / std::max(s_ref.norm(), 1e-300);
        table.add_row({alpha, beta, d[0], d[1], static_cast<double>(setting.code()),
                       setting.kind == IntegratorKind::explicit_substepping ? setting.substep_tolerance
                                                                         : setting.step_error_tolerance,
                       std::isfinite(err) ? err : 1e3, static_cast<double>(static_cast<int>(res.status)),
                       std::isfinite(res.suggested_step_ratio) ? res.suggested_step_ratio : -1.0,
                       static_cast<double>(res.iterations), static_cast<double>(static_cast<int>(out)),
                       std::isfinite(f_end) ? f_end : 1e3, std::isfinite(p_end) ? p_end : 0.0,
                       ref_ok ? 1.0 : 0.0, ref_ok ? static_cast<double>(static_cast<int>(ref.stepper_used)) : (ref.ended_at_limit_point ? -1.0 : 0.0),
                       static_cast<double>(ref.steps)});
      }
    }
  }
  return table;
}

CsvTable reference_stepper_check(const Model& model, const RateModel& rates, const StartPoint& start,
                                 const MapOptions& mo, long explicit_budget) {
  const MapGrid grid = map_grid(model, rates, start, mo);
  CsvTable table({"alpha", "beta", "deps_v", "deps_q", "rk8pd_ok", "rk8pd_steps", "rk8pd_cpu_s", "msbdf_ok",
                  "msbdf_steps", "msbdf_jacobians", "msbdf_cpu_s", "difference", "q_over_p_end", "limit_t",
                  "failed_p_over_p0"});
  table.set_comment("limit_t", "msbdf stopped at a limit point of the rate equations (plastic modulus a.D.m - a_h.h_p = 0, lambda_dot unbounded) at this fraction of the increment; -1 otherwise");
  table.set_comment("start", start.name + std::string(": p = ") + std::to_string(start.p) + " Pa, q = " +
                                 std::to_string(start.q) + " Pa");
  table.set_comment("model", std::string(model.name()));
  table.set_comment("build", std::string("microplast ") + version_string() + " (git describe at configure time)");
  table.set_comment("difference", "|sigma_rk8pd - sigma_msbdf| / |sigma_msbdf| at the end of the increment (both finished; else -1)");
  {
    char b[240];
    std::snprintf(b, sizeof b,
                  "tolerance %g, rk8pd budget %ld steps, msbdf budget %ld steps, Jacobian by central differences (relative step %g)",
                  mo.reference.tolerance, explicit_budget, mo.reference.max_steps, mo.reference.jacobian_step);
    table.set_comment("reference", b);
  }
  for (const MapGrid::Point& gp : grid.points) {
    LoadPath path = strain_increment_path(grid.stress0, grid.ocr, gp.deps);
    path.initial_internal = grid.h0;
    ReferenceOptions ro = mo.reference;
    ro.stepper = ReferenceStepper::rk8pd;
    ro.max_steps = explicit_budget;
    double t0 = thread_cpu_seconds();
    const ReferenceSolution a = solve_reference(rates, path, {1.0}, ro);
    const double cpu_a = thread_cpu_seconds() - t0;
    ro = mo.reference;
    ro.stepper = ReferenceStepper::msbdf;
    t0 = thread_cpu_seconds();
    const ReferenceSolution b = solve_reference(rates, path, {1.0}, ro);
    const double cpu_b = thread_cpu_seconds() - t0;
    const bool ok_a = a.ok && !a.points.empty(), ok_b = b.ok && !b.points.empty();
    double diff = -1.0, eta = -1.0;
    if (ok_a && ok_b) {
      const Vector6& sb = b.points.back().stress;
      diff = (a.points.back().stress - sb).norm() / std::max(sb.norm(), 1e-300);
    }
    if (ok_b) {
      const Vector6& sb = b.points.back().stress;
      eta = rates.deviator(sb) / std::max(rates.mean_stress(sb), 1e-300);
    }
    table.add_row({gp.alpha, gp.beta, gp.d[0], gp.d[1], ok_a ? 1.0 : 0.0, static_cast<double>(a.steps), cpu_a,
                   ok_b ? 1.0 : 0.0, static_cast<double>(b.steps), static_cast<double>(b.jacobian_evaluations), cpu_b,
                   std::isfinite(diff) ? diff : -1.0, std::isfinite(eta) ? eta : -1.0,
                   b.ended_at_limit_point ? b.failed_at_t : -1.0,
                   ok_b ? 0.0 : b.failed_at_mean_stress / std::max(start.p, 1.0)});
  }
  return table;
}

CsvTable naive_versus_smooth(double kappa, double n, const std::vector<double>& q_over_px, int points) {
  CsvTable table({"p_over_px", "q_over_px", "f_naive", "naive_defined", "dfdp_naive", "g_smooth",
                  "dgdp_smooth"});
  table.set_comment("f_naive", "eq. (10) as written: q/p - kappa (p_x/p - 1)^n (p_x = 1)");
  table.set_comment("g_smooth", "smooth form: (p + p^(1-1/n) (q/kappa)^(1/n)) / p_x - 1");
  table.set_comment("naive_defined", "0 where eq. (10) as written is undefined or infinite (value written as 0)");
  for (double qn : q_over_px) {
    // p / p_x in (0, 1.3], uniform plus a cluster toward the tip 1 - 10^-k.
    std::vector<double> ps;
    for (int i = 1; i <= points; ++i) ps.push_back(1.3 * i / points);
    for (int k = 2; k <= 9; ++k) ps.push_back(1.0 - std::pow(10.0, -k));
    std::sort(ps.begin(), ps.end());
    for (double p : ps) {
      const double base = 1.0 / p - 1.0;
      double f = 0.0, dfdp = 0.0;
      bool defined = base >= 0.0;
      if (defined) {
        f = qn / p - kappa * std::pow(base, n);
        // df/dp = -q/p^2 + kappa n (1/p - 1)^(n-1) / p^2
        dfdp = -qn / (p * p) + (base > 0.0 ? kappa * n * std::pow(base, n - 1.0) / (p * p) : INFINITY);
        defined = std::isfinite(f) && std::isfinite(dfdp);
      }
      const double t = qn > 0.0 ? std::pow(p, 1.0 - 1.0 / n) * std::pow(qn / kappa, 1.0 / n) : 0.0;
      const double g = p + t - 1.0;
      const double dgdp = 1.0 + (1.0 - 1.0 / n) * t / p;
      table.add_row({p, qn, defined ? f : 0.0, defined ? 1.0 : 0.0, defined ? dfdp : 0.0, g, dgdp});
    }
  }
  return table;
}

}  // namespace microplast::accuracy
