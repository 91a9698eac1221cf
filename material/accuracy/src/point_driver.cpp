#include "microplast/accuracy/point_driver.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "microplast/accuracy/reference.hpp"

namespace microplast::accuracy {

const char* status_name(Status s) {
  switch (s) {
    case Status::converged: return "converged";
    case Status::converged_unreliable: return "converged_unreliable";
    case Status::max_iterations: return "max_iterations";
    case Status::non_finite_input: return "non_finite_input";
    case Status::inadmissible_state: return "inadmissible_state";
    case Status::inadmissible_parameters: return "inadmissible_parameters";
  }
  return "unknown";
}

namespace {

struct StepOutcome {
  bool ok = false;
  Status status = Status::converged;
  double ratio = 1.0;
  Vector6 stress, strain;
  StateVector state;
  Matrix6 tangent;
};

}  // namespace

DriveResult drive(const Model& model, const LoadPath& path, const DriveOptions& o) {
  DriveResult out;
  InitialConditions ic;
  ic.stress = path.initial_stress;
  ic.overconsolidation_ratio = path.ocr;
  StateVector state = model.initial_state(ic);
  Vector6 stress = path.initial_stress;
  Vector6 strain = Vector6::Zero();
  const double p0 = std::max(std::abs(path.initial_stress.head<3>().mean()), 1.0);
  const double tol = o.newton_tolerance * p0;
  Matrix6 tangent = model.elastic_tangent(stress, state);
  out.records.push_back({stress, strain, state});
  const bool has_stress_rows = path.B.cwiseAbs().sum() > 0.0;

  // One sub-step from (stress, strain, state) to the target c1.
  auto sub_step = [&](const Vector6& c1) {
    StepOutcome r;
    Matrix6 T = tangent;
    Vector6 rhs = c1 - path.A * strain - path.B * stress;
    Vector6 d_eps = (path.A + path.B * T).fullPivLu().solve(rhs);
    for (int it = 0; it < o.max_newton; ++it) {
      Result res = model.integrate(stress, state, d_eps, o.integration);
      ++out.integrate_calls;
      out.integrator_iterations += res.iterations;
      if (!is_success(res.status)) {
        r.status = res.status;
        r.ratio = res.suggested_step_ratio;
        return r;
      }
      if (!res.stress.allFinite()) {
        ++out.silent_failures;
        r.status = Status::non_finite_input;
        r.ratio = 0.5;
        return r;
      }
      if (res.status == Status::converged_unreliable) r.ratio = std::min(r.ratio, res.suggested_step_ratio);
      const Vector6 resid = path.A * (strain + d_eps) + path.B * res.stress - c1;
      T = res.tangent;
      if (!T.allFinite() || T.norm() == 0.0) T = model.elastic_tangent(res.stress, res.state);
      if (!has_stress_rows || resid.cwiseAbs().maxCoeff() <= tol) {
        r.ok = true;
        r.status = res.status;
        r.stress = res.stress;
        r.strain = strain + d_eps;
        if (o.record_substeps) out.substeps.push_back({stress, d_eps, res.stress, state});
        r.state = res.state;
        r.tangent = T;
        return r;
      }
      ++out.host_iterations;
      d_eps -= (path.A + path.B * T).fullPivLu().solve(resid);
    }
    r.status = Status::max_iterations;
    r.ratio = 0.5;
    return r;
  };

  const int n = path.n_segments() * o.steps_per_segment;
  for (int k = 1; k <= n; ++k) {
    const double t0 = (k - 1.0) / o.steps_per_segment, t1 = static_cast<double>(k) / o.steps_per_segment;
    double t = t0, dt = t1 - t0;
    int cuts = 0;
    while (t < t1 - 1e-15) {
      dt = std::min(dt, t1 - t);
      StepOutcome r = sub_step(path.target(t + dt));
      if (r.ok) {
        if (r.status == Status::converged_unreliable) ++out.unreliable;
        stress = r.stress;
        strain = r.strain;
        state = r.state;
        tangent = r.tangent;
        t += dt;
        continue;
      }
      if (!o.allow_cuts || ++cuts > o.max_cuts) {
        out.completed = false;
        out.failure = r.status;
        out.message = std::string("step ") + std::to_string(k) + ": " + status_name(r.status);
        return out;
      }
      ++out.step_cuts;
      dt *= std::clamp(r.ratio, 0.1, 0.5);
      if (dt < o.min_step_fraction * (t1 - t0)) {
        out.completed = false;
        out.failure = r.status;
        out.message = std::string("step ") + std::to_string(k) + ": step below minimum (" +
                      status_name(r.status) + ")";
        return out;
      }
    }
    out.records.push_back({stress, strain, state});
  }
  return out;
}

double max_relative_error(const DriveResult& run, const ReferenceSolution& ref,
                                 int ref_per_segment, int steps_per_segment) {
  const int stride = ref_per_segment / steps_per_segment;
  double err = 0.0;
  for (std::size_t k = 1; k < run.records.size(); ++k) {
    const std::size_t j = k * stride;
    if (j >= ref.points.size()) break;
    const Vector6& s_ref = ref.points[j].stress;
    const Vector6& e_ref = ref.points[j].strain;
    err = std::max(err, (run.records[k].stress - s_ref).norm() / std::max(s_ref.norm(), 1e-300));
    err = std::max(err, (run.records[k].strain - e_ref).norm() / std::max(e_ref.norm(), 1e-12));
  }
  return err;
}

}  // namespace microplast::accuracy

namespace microplast::accuracy {

double max_relative_error(const DriveResult& run, const DriveResult& exact) {
  double err = 0.0;
  const std::size_t n = std::min(run.records.size(), exact.records.size());
  for (std::size_t k = 1; k < n; ++k) {
    const auto& a = run.records[k];
    const auto& b = exact.records[k];
    err = std::max(err, (a.stress - b.stress).norm() / std::max(b.stress.norm(), 1e-300));
    err = std::max(err, (a.strain - b.strain).norm() / std::max(b.strain.norm(), 1e-12));
  }
  return err;
}

}  // namespace microplast::accuracy
