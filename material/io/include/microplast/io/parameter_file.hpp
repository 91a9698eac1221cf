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
  FileKind kind = FileKind::model_file;
  std::string source;             ///< provenance.source ("paper", "dem", "hand") or ""
};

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
