#pragma once
// Material-point driver (in the spirit of MFront's MTest): one material point
// driven along a load path with strain, stress or mixed control.
//
// Directions are the soil-mechanics ones of docs/csv_schema.md: 1 axial
// (major, vertical), 3 lateral in-plane, 2 out of plane; compression
// positive. Inside, the model's tension-positive Mandel vector is used with
//   soil 1 -> x1 (Mandel 0), soil 3 -> x2 (Mandel 1), soil 2 -> x3 (Mandel 2),
//   soil 13 -> x1x2 (Mandel 3), soil 12 -> x1x3 (Mandel 4), soil 23 -> x2x3 (Mandel 5),
// so plane strain (eps_2 = 0) is the x1-x2 plane, as in the UMAT.
//
// Each step imposes six linear constraints on the material point,
//   a_i . sigma + b_i . eps = c_i(t),   i = 1..6,
// each either a stress row (b_i = 0) or a strain row (a_i = 0), with c_i
// moving linearly over the step from its value at the step start to the
// step's target. The unknown strain increment solves these by a global
// Newton iteration with the model's consistent tangent,
//   J = A C_t + B,  J d(delta eps) = -r;
// an increment that does not converge, or whose integration fails, is
// halved (up to max_bisections times).
#include <array>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <microplast/model.hpp>
#include <microplast/support/csv.hpp>

namespace microplast::driver {

/// CSV convention for p and eps_v (docs/csv_schema.md).
enum class Geometry {
  biaxial,  ///< p = (sigma_1 + sigma_3)/2, eps_v = eps_1 + eps_3 (the paper's, plane strain)
  triaxial  ///< p = (sigma_1 + 2 sigma_3)/3, eps_v = eps_1 + 2 eps_3
};

struct Constraint {
  enum class Mode { target, change, hold };
  bool stress = false;                 ///< stress row (a) or strain row (b)
  Vector6 coefficients = Vector6::Zero();  ///< a or b, over the Mandel vector (tension positive)
  Mode mode = Mode::hold;
  double value = 0.0;                  ///< target (absolute) or change over the step
  std::string label;                   ///< e.g. "sigma_3", "(sigma_1+sigma_3)/2"
};

struct Step {
  double duration = 1.0;  ///< pseudo-time of the step
  int increments = 100;
  std::vector<Constraint> constraints;  ///< exactly six, independent
};

struct Path {
  std::string name;
  Geometry geometry = Geometry::biaxial;
  std::vector<Step> steps;
};

/// Coefficient vector of a named soil quantity ("sigma_1", "eps_13", ...),
/// over the Mandel vector, compression positive. Throws std::invalid_argument
/// for an unknown name.
Vector6 quantity_coefficients(const std::string& name, bool* is_stress);
const std::vector<std::string>& quantity_names();

/// Reads a path file (docs/driver.md). Throws InputError naming file and field.
Path load_path(const std::filesystem::path& file);
Path parse_path(const std::string& json_text, const std::string& file_label);

/// Presets (docs/driver.md). Stresses in Pa, compression positive.
struct PresetOptions {
  double p0 = 50e3;          ///< initial isotropic mean stress
  double eps_max = 0.15;     ///< axial strain at the end of shearing
  int increments = 300;      ///< per monotonic stage
  double p_max = 1e6;        ///< isotropic: loading target
  double p_end = 0;          ///< isotropic: unloading target (0: p0)
  double amplitude = 0.01;   ///< cyclic: axial strain amplitude
  int cycles = 3;            ///< cyclic: number of cycles
  Geometry cyclic_geometry = Geometry::biaxial;
};
Path make_preset(const std::string& name, const PresetOptions& options);
const std::vector<std::string>& preset_names();
/// Whether preset `name` reads the PresetOptions field `field` ("eps_max", "increments", "p_max",
/// "p_end", "amplitude", "cycles", "cyclic_geometry"): make_preset ignores the others, so a host that
/// lets a user set them can refuse the ones a preset would ignore (microplast-point does). p0 is not
/// in this list: it is the start of every path (the file's or the host's initial stress).
/// std::invalid_argument for an unknown preset or field.
bool preset_reads(const std::string& name, std::string_view field);
/// The presets that read `field`, in preset_names() order.
std::vector<std::string> presets_reading(std::string_view field);

struct PointState {
  Vector6 stress = Vector6::Zero();  ///< tension positive, Mandel
  Vector6 strain = Vector6::Zero();  ///< from the start of the path, Mandel
  StateVector state{};
  double time = 0.0;
};

/// How an increment that fails (integration failure, global Newton not
/// converged) is retried from the last converged point.
enum class CutRule {
  /// Halve the sub-increment; after an accepted sub-increment it grows back
  /// (x2). The driver's default (microplast-point).
  halve,
  /// Multiply it by the model's suggested_step_ratio (PNEWDT) clamped to
  /// [0.1, 0.5] and keep the cut size for the rest of the increment, as an FE
  /// host does (the accuracy study). (With either rule, after a retry of the
  /// step error control, DriverOptions::retry_step_error, the next
  /// sub-increment grows by 0.9 tol/E of the accepted one, in [1, 2].)
  step_ratio
};

/// One completed increment (load step), reported to DriverOptions::on_increment.
struct IncrementReport {
  std::size_t step = 0;  ///< index into Path::steps
  int increment = 0;     ///< 1 .. Step::increments
  const PointState* state = nullptr;  ///< converged state at the end of the increment
  Status status = Status::converged;  ///< of the last accepted sub-increment
  int iterations = 0;    ///< model iterations of the last accepted sub-increment
  int newton = 0;        ///< global Newton iterations of the accepted sub-increments
  int cuts = 0;          ///< sub-increment cuts inside this increment
};

struct DriverOptions {
  IntegrationOptions integration;
  int max_newton_iterations = 30;
  int max_bisections = 12;  ///< cuts allowed inside one increment
  double stress_tolerance = 1e-11;  ///< relative to |sigma| + 1 kPa
  double strain_tolerance = 1e-13;  ///< absolute
  /// > 0: a stress row has converged when |residual| <= this [Pa] (absolute,
  /// replaces the relative stress_tolerance test).
  double absolute_stress_tolerance = 0.0;
  CutRule cut_rule = CutRule::halve;
  /// Smallest sub-increment as a fraction of the increment; a cut below it
  /// ends the run (0: only max_bisections limits the cuts).
  double min_increment_fraction = 0.0;
  /// true: a converged sub-increment that the implicit step error control flagged (its
  /// local_error_estimate above integration.step_error_tolerance) is retried with the result's
  /// suggested ratio, as a host honouring PNEWDT does; other converged_unreliable results (the
  /// internal cuts, the tension apex) are accepted as without it, since a smaller increment does not
  /// remove them. These cuts do not count against max_bisections (which bounds failures); a
  /// sub-increment below min_increment_fraction (or 1e-6) of the increment ends the run.
  bool retry_step_error = false;
  /// false: no CSV table is built (RunResult::table has only its header);
  /// for timing runs and callers that observe through the callbacks.
  bool record_table = true;
  /// Progress callback (fraction done), may be empty.
  std::function<void(double)> progress;
  /// Every accepted sub-increment: the state at its start, the strain
  /// increment and the model's result (may be empty).
  std::function<void(const PointState& start, const Vector6& strain_increment, const Result& result)>
      on_substep;
  /// Every completed increment (may be empty).
  std::function<void(const IncrementReport&)> on_increment;
};

/// Work and failures counted along a run (the accuracy study's statistics).
struct RunStatistics {
  long integrate_calls = 0;        ///< Model::integrate calls (accepted or not)
  long integrator_iterations = 0;  ///< sum of Result::iterations over those calls
  long newton_iterations = 0;      ///< global (mixed-control) Newton corrections
  long cuts = 0;                   ///< sub-increment cuts (= RunResult::bisections), both kinds
  long step_error_cuts = 0;        ///< of those, retries of a step the step error control flagged (retry_step_error)
  long unreliable = 0;             ///< accepted sub-increments with converged_unreliable
  long silent_failures = 0;        ///< "success" with a non-finite stress (a model defect if > 0)
  Status failure = Status::converged;  ///< model status behind the stop (when not completed)
};

struct RunResult {
  CsvTable table;
  bool completed = true;
  std::string message;  ///< why the path stopped early ("" when completed)
  int increments = 0;
  int bisections = 0;
  /// of those, the step error control's retries (retry_step_error); like bisections, counted over the
  /// completed increments (the CSV's rows), so step_error_retries <= bisections
  int step_error_retries = 0;
  PointState final_state;
  RunStatistics statistics;
};

/// A step of a path that cannot be run as given (not six constraints, increments < 1, duration <= 0, or
/// constraints that are not independent with the model's elastic stiffness at the step's start): thrown by
/// run_path before the step's first increment; `step` is the 0-based index into Path::steps, so that a
/// reader of a path file can name its `steps[step]` (session 38: the CLI's `run` said "step 2: ..." with
/// exit 1, naming neither the file nor the field).
struct PathStepError : std::invalid_argument {
  std::size_t step;
  std::string reason;  ///< what is wrong, without the "step N: " of what()
  PathStepError(std::size_t k, const std::string& why)
      : std::invalid_argument("step " + std::to_string(k + 1) + ": " + why), step(k), reason(why) {}
};

/// Runs `path` on `model` starting from `initial` (state built from it by
/// the model). Initial void ratio e0 for the `e` column: initial.void_ratio
/// if finite, else the model's state if it has "e", else NaN-free fallback 0.
RunResult run_path(const Model& model, const InitialConditions& initial, const Path& path,
                   const DriverOptions& options);

/// Figure (CSV must already be written): stress ratio and eps_v against
/// eps_1, q against p, e against p. Returns false with a message if gnuplot fails.
bool plot_run(const std::filesystem::path& csv, const std::filesystem::path& png,
              const std::string& title, std::string* message);

/// Comparison with a DEM time series (core columns): model curves sampled
/// at the DEM's eps_1 (relative to the DEM's first row).
struct Comparison {
  double rms_stress_ratio = 0;  ///< RMS of (sigma_1/sigma_3)_model - DEM
  double rms_eps_v = 0;         ///< RMS of eps_v model - DEM
  int points = 0;               ///< DEM rows inside the model's eps_1 range
};
Comparison compare_with_dem(const CsvTable& model_run, const CsvTable& dem);

}  // namespace microplast::driver
