#pragma once
// Drives a project Model (model.hpp) along a mixed-control load path the way
// an FE host would: fixed load steps, a global Newton on the unknown strain
// components with the model's tangent, and step cutting when the model
// reports failure (status + suggested_step_ratio, i.e. PNEWDT). The work is
// done by the project's material-point driver (microplast::driver::run_path,
// material/driver) with CutRule::step_ratio; this adapter turns a LoadPath
// into driver steps and collects the records and statistics.
#include <string>
#include <vector>

#include "microplast/accuracy/load_path.hpp"
#include "microplast/model.hpp"

namespace microplast::driver {
struct Path;
}

namespace microplast::accuracy {

struct DriveOptions {
  IntegrationOptions integration;
  int steps_per_segment = 100;
  int max_newton = 25;               ///< model calls of the host Newton per (sub-)step
  double newton_tolerance = 1e-10;   ///< on the stress rows, relative to p0
  int max_cuts = 20;                 ///< step cuts allowed per load step
  double min_step_fraction = 1e-4;   ///< of the load step
  bool allow_cuts = true;            ///< false: the first failure ends the run
  bool record_substeps = false;      ///< keep every accepted (sub-)increment (DriveResult::substeps)
  bool retry_step_error = false;     ///< retry the steps the step error control flags (driver::DriverOptions)
};

/// One accepted call of the final host iteration: start state, increment, result.
struct Substep {
  Vector6 stress_n, strain_increment, stress;
  StateVector state_n;
};

struct DriveRecord {
  Vector6 stress = Vector6::Zero();
  Vector6 strain = Vector6::Zero();
  StateVector state{};
};

struct DriveResult {
  std::vector<DriveRecord> records;  ///< at t = k / steps_per_segment (k = 0 ...)
  bool completed = true;
  Status failure = Status::converged;  ///< first status that ended the run
  std::string message;
  long integrate_calls = 0;
  long integrator_iterations = 0;  ///< sum of Result::iterations
  long host_iterations = 0;        ///< mixed-control Newton iterations
  long step_cuts = 0;
  long unreliable = 0;             ///< steps with converged_unreliable
  long silent_failures = 0;        ///< "success" with non-finite output (a defect if > 0)
  std::vector<Substep> substeps;   ///< if DriveOptions::record_substeps
};

/// Status name (same words as microplast::to_string, without needing the core library).
const char* status_name(Status s);

DriveResult drive(const Model& model, const LoadPath& path, const DriveOptions& options);

/// The load path as driver steps: one step per segment, `steps_per_segment`
/// increments each, every row a target (a row must be a strain or a stress row).
driver::Path to_driver_path(const LoadPath& path, int steps_per_segment);

/// Relative error of the response along the path: max over load steps of
/// max(|sigma_k - sigma_ref,k| / |sigma_ref,k|, |eps_k - eps_ref,k| / |eps_ref,k|)
/// (Mandel norms); the strain part measures stress-controlled components.
struct ReferenceSolution;
double max_relative_error(const DriveResult& run, const ReferenceSolution& ref,
                                 int ref_per_segment, int steps_per_segment);
/// The same measure between two runs with the same load steps.
double max_relative_error(const DriveResult& run, const DriveResult& exact);

}  // namespace microplast::accuracy
