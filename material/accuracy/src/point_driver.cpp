// The accuracy study's host: a LoadPath (A eps + B sigma = c, piecewise
// linear in pseudo-time) run by the project's one material-point driver
// (material/driver, microplast::driver::run_path) with fixed load steps,
// cuts by the model's suggested step ratio (PNEWDT) and per-step statistics.
#include "microplast/accuracy/point_driver.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "microplast/accuracy/reference.hpp"
#include "microplast/driver/point_driver.hpp"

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

driver::Path to_driver_path(const LoadPath& path, int steps_per_segment) {
  driver::Path out;
  out.name = path.name;
  for (int k = 0; k < path.n_segments(); ++k) {
    driver::Step step;
    step.duration = 1.0;
    step.increments = steps_per_segment;
    for (int i = 0; i < 6; ++i) {
      const bool strain_row = path.A.row(i).cwiseAbs().sum() > 0.0;
      const bool stress_row = path.B.row(i).cwiseAbs().sum() > 0.0;
      if (strain_row == stress_row)
        throw std::invalid_argument("load path " + path.name + ", row " + std::to_string(i) +
                                    ": must control either strain or stress");
      driver::Constraint con;
      con.stress = stress_row;
      con.coefficients = (stress_row ? path.B : path.A).row(i).transpose();
      con.mode = driver::Constraint::Mode::target;
      con.value = path.segment_targets[static_cast<std::size_t>(k)][i];
      step.constraints.push_back(con);
    }
    out.steps.push_back(step);
  }
  return out;
}

DriveResult drive(const Model& model, const LoadPath& path, const DriveOptions& o) {
  DriveResult out;
  InitialConditions ic;
  ic.stress = path.initial_stress;
  ic.overconsolidation_ratio = path.ocr;
  out.records.push_back({path.initial_stress, Vector6::Zero(), model.initial_state(ic)});

  driver::DriverOptions d;
  d.integration = o.integration;
  d.max_newton_iterations = std::max(o.max_newton - 1, 0);  // o.max_newton integrate calls
  d.max_bisections = o.allow_cuts ? o.max_cuts : 0;
  const double p0 = std::max(std::abs(path.initial_stress.head<3>().mean()), 1.0);
  d.absolute_stress_tolerance = o.newton_tolerance * p0;
  d.cut_rule = driver::CutRule::step_ratio;
  d.min_increment_fraction = o.min_step_fraction;
  d.retry_step_error = o.retry_step_error;
  d.record_table = false;
  d.on_increment = [&](const driver::IncrementReport& r) {
    out.records.push_back({r.state->stress, r.state->strain, r.state->state});
  };
  if (o.record_substeps)
    d.on_substep = [&](const driver::PointState& start, const Vector6& deps, const Result& res) {
      out.substeps.push_back({start.stress, deps, res.stress, start.state});
    };
  const driver::RunResult run = driver::run_path(model, ic, to_driver_path(path, o.steps_per_segment), d);
  out.completed = run.completed;
  out.message = run.message;
  out.failure = run.completed ? Status::converged : run.statistics.failure;
  out.integrate_calls = run.statistics.integrate_calls;
  out.integrator_iterations = run.statistics.integrator_iterations;
  out.host_iterations = run.statistics.newton_iterations;
  out.step_cuts = run.statistics.cuts;
  out.unreliable = run.statistics.unreliable;
  out.silent_failures = run.statistics.silent_failures;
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
