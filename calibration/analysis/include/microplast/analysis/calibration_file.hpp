#pragma once
// The calibration file (docs/calibration_schema.md, schema version 1): writer
// and validating loader of the whole file, fits and provenance included.
// Every violation throws microplast::InputError naming the file and the field
// as a JSON path (e.g. "microstructural.kappa.value") and the allowed range.
#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace microplast::analysis {

constexpr int kCalibrationSchemaVersion = 1;

struct Parameter {
  double value = 0;
  std::string unit;                          ///< "" = not given
  std::optional<std::array<double, 2>> ci95;
  std::optional<double> r2;
  std::string source;
  bool operator==(const Parameter&) const = default;
};

struct Provenance {
  std::string source = "dem";  ///< dem | paper | hand | synthetic | external
  std::string scenario;
  long long seed = 0;
  long long disks = 0;
  std::string software_version;
  std::string date;            ///< ISO 8601 UTC, e.g. 2026-12-13T20:00:00Z
  std::string notes;
  std::vector<std::string> data_files;
  bool operator==(const Provenance&) const = default;
};

struct Calibration {
  int schema_version = kCalibrationSchemaVersion;
  Provenance provenance;
  std::map<std::string, Parameter> reference_state;   ///< p0, e0, N0
  std::string micro_invariants = "plane_2d", micro_flow_rule = "stress_dilatancy";
  std::map<std::string, Parameter> microstructural;
  std::string mcc_invariants = "plane_2d";
  std::map<std::string, Parameter> modified_cam_clay;
  nlohmann::json fits = nlohmann::json::object();     ///< validated: finite numbers, known fit entries
  bool operator==(const Calibration&) const = default;
};

/// Bounds of one named parameter (the schema tables). The model sections are
/// views of the material models' own parameter tables
/// (material/core/src/tables.cpp, models::parameter_specs): the one table of
/// names, units, bounds and defaults. A row with a default there is optional
/// in the file (left out: no entry, the model applies its default).
struct ParameterSpec {
  std::string name;
  std::string unit;
  double low, high;
  bool low_open, high_open;
  std::string meaning;
  bool optional = false;
};
/// Whether v is finite and inside the row's bounds (open or closed as the row says).
bool in_range(const ParameterSpec& s, double v);
/// The row's bounds as the messages print them, e.g. "(0, 1]".
std::string range_text(const ParameterSpec& s);
/// The allowed values of provenance.source (dem, paper, hand, synthetic, external); the manifest's
/// `source` is one of them (it becomes provenance.source).
const std::vector<std::string>& provenance_sources();
/// provenance_sources() as the messages list them: "dem, paper, hand, synthetic, external".
std::string provenance_sources_text();
/// The numeric rows of models::parameter_specs("microstructural") (the option
/// codes invariants and flow_rule are the file's strings, checked apart).
const std::vector<ParameterSpec>& microstructural_specs();
/// The numeric rows of models::parameter_specs("modified_cam_clay").
const std::vector<ParameterSpec>& cam_clay_specs();
/// p0, e0, N0 (the state the calibration was made at): the rows of
/// material's models::reference_state_specs(), which material/io also reads.
const std::vector<ParameterSpec>& reference_state_specs();

nlohmann::json to_json(const Calibration& c);
/// Validates everything; `file` is used in error messages.
Calibration calibration_from_json(const nlohmann::json& j, const std::string& file);
Calibration load_calibration(const std::filesystem::path& path);
/// Validates (through calibration_from_json of its own JSON) then writes atomically.
void save_calibration(const Calibration& c, const std::filesystem::path& path);

/// The warning of a file whose model, sheared, has no critical state: flow rule stress_dilatancy and
/// microstructural.phi_cs_deg at or above flow::StressDilatancy::critical_state_phi_cs_limit()
/// (asin(1/3) = 19.4712 deg; docs/models/stress_dilatancy.md). The text names `file` and the field,
/// "FILE: field 'microstructural.phi_cs_deg': value 25 deg is not below 19.4712 deg, ..." (both
/// numbers with 17 digits where 6 read the same); "" when there is nothing to warn about. The file
/// stays valid: `microplast-calibrate validate` and `run` (for the file it wrote) print it as
/// "warning: " + text on stderr.
std::string critical_state_warning(const Calibration& c, const std::string& file);

/// ISO-8601 UTC now, e.g. "2026-12-13T20:00:00Z".
std::string utc_now();

}  // namespace microplast::analysis
