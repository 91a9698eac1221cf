#pragma once
// Parameter files -> validated models.
//
// Two shapes are read (docs/parameter_files.md):
//  * a calibration file (docs/calibration_schema.md, "schema":
//    "microplast.calibration"): sections `microstructural`,
//    `modified_cam_clay`, `reference_state`; one file serves several models;
//  * a model file written by hand: {"model": "...", "parameters": {...},
//    "initial_state": {...}, "integration": {...}}.
// A parameter is a bare number or an object with `value` (plus optional
// `unit`, `ci95`, `r2`, `source`, ...). Option strings (`flow_rule`,
// `invariants`) become the numeric codes of the model's parameter table.
// Every field is checked against the model's parameter table (name, unit,
// bounds); errors are microplast::InputError naming the file, the field
// ("section.name") and the allowed range.
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <microplast/model.hpp>
#include <microplast/models/tables.hpp>

namespace microplast::io {

enum class FileKind { calibration, model_file };

/// Everything needed to build and start a material point.
struct MaterialSpec {
  std::string model;              ///< "microstructural", "modified_cam_clay", ...
  ParameterSet parameters;        ///< as given in the file, options as numeric codes
  InitialConditions initial;      ///< stress = -p0 (isotropic, tension positive), OCR, e0
  /// Initial mean stress p0 [Pa], compression positive (NaN: the file gives none).
  double initial_mean_stress = std::numeric_limits<double>::quiet_NaN();
  IntegrationOptions integration; ///< model files may set these ("integration" section)
  std::string file;               ///< file name as given (for messages and provenance)
  std::string section;            ///< the file's section of the parameters ("microstructural", "parameters", ...)
  FileKind kind = FileKind::model_file;
  std::string source;             ///< provenance.source ("paper", "dem", "hand") or ""
};

/// Largest initial mean stress p0 [Pa] of a file (reference_state.p0, initial_state.p0) and of
/// microplast-point's --p0 and compare's DEM median: 10 GPa, beyond any soil. The one bound of p0,
/// the p0 row of models::reference_state_specs() (material/core; calibration/analysis's reader and
/// docs/calibration_schema.md follow that table). Not the driver's limit: its rank tests are
/// scale-free (a path at 1e8 times the stresses gives the same ratios to 1e-14, test
/// DriverScaleInvariance.*), and modified Cam-clay
/// (mcc_example.json) completes drained_triaxial and constant_p up to p0 = 1e100 Pa (not 1e150).
/// The models' own: with calibration/data/default_calibration.json the microstructural model's
/// integration fails (inadmissible_state) on the isotropic preset from p0 = 1e11 Pa (at p ~ 2.5e11 Pa;
/// its p_ref is 50 kPa) and, implicit, on constant_p at p0 = 1e13 Pa (max_iterations); every preset of
/// the three shipped files, each model and integrator, completes at p0 = 1e9 and 1e10 Pa (100
/// increments; measured when this bound was set).
inline constexpr double max_initial_mean_stress = models::max_reference_mean_stress;
/// "(0, 1e+10] Pa": the allowed range of p0 as the messages print it.
std::string initial_mean_stress_range();

/// The model's floor of the mean stress, its parameter p_min [Pa] (the table's default when the
/// file gives none), or 0 for a model without one (linear_elastic). Below it the model reads p as
/// p_min; the UMAT refuses a STRESS with p <= p_min (docs/umat.md).
double mean_stress_floor(const MaterialSpec& spec);

/// Throws InputError(source, field, ...) unless p0 > mean_stress_floor(spec): a start at or below
/// the floor cannot be integrated (below it every preset of the three shipped files stopped at
/// increment 1 with "global Newton did not converge" or "max_iterations"). Called by
/// parse_material for the file's own p0 and by microplast-point for --p0 and a DEM median.
void require_initial_mean_stress_above_floor(const MaterialSpec& spec, double p0, const std::string& source,
                                             const std::string& field);

/// Model names make_model() accepts.
const std::vector<std::string>& known_models();

/// Reads `file` and selects `model` ("" = the model a model file names; for a
/// calibration file "" means "microstructural"). Throws InputError.
MaterialSpec load_material(const std::filesystem::path& file, std::string_view model = {});

/// Same from JSON text; `file_label` is used in messages.
MaterialSpec parse_material(const std::string& json_text, const std::string& file_label,
                            std::string_view model = {});

/// make_model(spec.model, spec.parameters); a std::invalid_argument from the
/// model (e.g. kappa >= lambda) becomes an InputError naming the file.
std::unique_ptr<Model> build_model(const MaterialSpec& spec);

/// Numeric code of an option string, e.g. ("flow_rule", "stress_dilatancy") -> 1.
/// Throws InputError(file, field, "allowed: ...") for an unknown value.
double option_code(std::string_view option, std::string_view value, const std::string& file,
                   const std::string& field);
/// Option names that take strings ("flow_rule", "invariants").
bool is_option(std::string_view name);

/// Integrator from its name: "implicit" | "implicit_backward_euler",
/// "explicit" | "explicit_substepping", "forward_euler".
IntegratorKind integrator_from_string(std::string_view name, const std::string& file,
                                      const std::string& field);

}  // namespace microplast::io
