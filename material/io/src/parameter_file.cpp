// Parameter files -> validated models (see parameter_file.hpp and
// docs/parameter_files.md).
#include "microplast/io/parameter_file.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include <microplast/models/tables.hpp>
#include <microplast/support/error.hpp>
#include <microplast/support/format.hpp>
#include <microplast/support/json_keys.hpp>

namespace microplast::io {
namespace {

using nlohmann::json;

/// A number in a message: the shortest %g that reads back as v (format_exact), so that a value just
/// outside its range does not print as the bound ("nu" = 0.5000001 printed "value 0.5 outside the
/// allowed range [0, 0.5)" with 6 digits). The bounds printed here are constants (0, 1e-2, 0.1, 1,
/// 1000, 1e7, inf, the shift 1) and read the same with either.
std::string format_number(double v) { return format_exact(v); }

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

struct OptionChoice {
  std::string_view option, value;
  double code;
};
constexpr OptionChoice option_choices[] = {
    {"flow_rule", "associated", 0.0},
    {"flow_rule", "stress_dilatancy", 1.0},
    {"invariants", "plane_2d", 0.0},
    {"invariants", "3d", 1.0},
};

/// Value of a parameter entry: a bare number or {"value": x, "unit": ...}.
/// `unit` is the table's unit; kPa and MPa are converted to Pa.
double read_value(const json& entry, const std::string& file, const std::string& field,
                  std::string_view unit, bool check_unit = true) {
  const json* v = &entry;
  double scale = 1.0;
  if (entry.is_object()) {
    if (!entry.contains("value"))
      throw InputError(file, field, "an object parameter needs a numeric 'value'");
    v = &entry.at("value");
    if (entry.contains("unit")) {
      if (!entry.at("unit").is_string())
        throw InputError(file, field + ".unit", "must be a string");
      const std::string u = entry.at("unit").get<std::string>();
      const bool dimensionless = (u == "1" || u == "-" || u.empty());
      if ((unit == "Pa" || !check_unit) && u == "kPa") scale = 1e3;
      else if ((unit == "Pa" || !check_unit) && u == "MPa") scale = 1e6;
      else if (check_unit && !(u == unit || ((unit == "1" || unit == "-") && dimensionless)))
        throw InputError(file, field + ".unit",
                         "unit '" + u + "' does not match the model's unit '" + std::string(unit) +
                             "'" + (unit == "Pa" ? " (Pa, kPa or MPa accepted)" : ""));
    }
    if (entry.contains("ci95")) {
      const json& ci = entry.at("ci95");
      if (!ci.is_array() || ci.size() != 2 || !ci[0].is_number() || !ci[1].is_number())
        throw InputError(file, field + ".ci95", "must be [low, high] (two numbers)");
    }
    if (entry.contains("r2") && !entry.at("r2").is_number())
      throw InputError(file, field + ".r2", "must be a number");
    if (entry.contains("source") && !entry.at("source").is_string())
      throw InputError(file, field + ".source", "must be a string");
  }
  if (!v->is_number())
    throw InputError(file, field, "must be a number or an object with a numeric 'value'");
  const double x = v->get<double>() * scale;
  if (!std::isfinite(x)) throw InputError(file, field, "must be finite");
  return x;
}

const models::ParameterSpec* find_spec(std::span<const models::ParameterSpec> table,
                                      std::string_view name) {
  for (const auto& spec : table)
    if (spec.info.name == name) return &spec;
  return nullptr;
}

/// Reads one parameter section ({"lambda": 0.1, "invariants": "3d", ...}) and
/// checks it against the model's table.
ParameterSet read_parameter_section(const json& section, const std::string& model,
                                    const std::string& file, const std::string& section_name) {
  if (!section.is_object())
    throw InputError(file, section_name, "must be an object of parameters");
  // First pass: values without bounds (to build the table if needed).
  ParameterSet raw;
  for (const auto& [key, entry] : section.items()) {
    const std::string field = section_name + "." + key;
    if (is_option(key) && (entry.is_string() ||
                           (entry.is_object() && entry.contains("value") &&
                            entry.at("value").is_string()))) {
      const std::string s = entry.is_string() ? entry.get<std::string>()
                                              : entry.at("value").get<std::string>();
      raw[key] = option_code(key, s, file, field);
    } else if (entry.is_number() || entry.is_object()) {
      raw[key] = read_value(entry, file, field, "", false);  // unit checked below
    } else {
      throw InputError(file, field, "must be a number, an object with 'value', or an option string");
    }
  }
  const auto table = models::parameter_specs(model);
  std::vector<std::string> allowed;
  for (const auto& spec : table) allowed.emplace_back(spec.info.name);

  ParameterSet out;
  for (const auto& [key, entry] : section.items()) {
    const std::string field = section_name + "." + key;
    const models::ParameterSpec* spec = find_spec(table, key);
    if (!spec)
      throw InputError(file, field,
                       "unknown parameter of model '" + model + "'; allowed: " + join(allowed));
    const VariableInfo& info = spec->info;
    double value = raw.at(key);
    if (!is_option(key)) value = read_value(entry, file, field, info.unit);
    if (!(value >= info.lower && value <= info.upper))
      throw InputError(file, field,
                       "value " + format_number(value) + " outside the allowed range " +
                           models::format_bounds(*spec) + " " + std::string(info.unit) + " (" +
                           std::string(info.description) + ")");
    if (spec->integer && value != std::floor(value))
      throw InputError(file, field, "must be an integer option code (" + std::string(info.description) + ")");
    out[key] = value;
  }
  for (const auto& spec : table) {
    if (std::isnan(spec.default_value) && !out.count(spec.info.name))
      throw InputError(file, section_name + "." + std::string(spec.info.name),
                       "missing: required parameter of model '" + model + "', allowed range " +
                           models::format_bounds(spec) + " " + std::string(spec.info.unit) + " (" +
                           std::string(spec.info.description) + ")");
  }
  return out;
}

void check_keys(const json& object, std::initializer_list<std::string_view> allowed,
                const std::string& file, const std::string& where) {
  reject_unknown_keys(object, allowed, file, where);
}

double read_plain(const json& object, const char* key, const std::string& file,
                  const std::string& where, std::string_view unit, double lower, double upper,
                  bool lower_open) {
  const std::string field = where + "." + key;
  const double v = read_value(object.at(key), file, field, unit);
  const bool below = lower_open ? !(v > lower) : !(v >= lower);
  if (below || !(v <= upper))
    throw InputError(file, field,
                     "value " + format_number(v) + " outside the allowed range " +
                         (lower_open ? "(" : "[") + format_number(lower) + ", " +
                         format_number(upper) + (std::isinf(upper) ? ") " : "] ") +
                         std::string(unit));
  return v;
}

constexpr double inf = std::numeric_limits<double>::infinity();

/// p0, e0, N0 or ocr of reference_state / initial_state, checked against
/// models::reference_state_specs() -- the one table of their units and bounds,
/// which calibration/analysis's calibration-file reader also reads.
/// `shift`: the row bounds v - shift (v0 = 1 + e0 is checked as v0 - 1 against e0's row).
double read_reference_state(const json& object, std::string_view key, const std::string& file,
                            const std::string& where, std::string_view row, double shift = 0.0) {
  const models::ParameterSpec* s = find_spec(models::reference_state_specs(), row);
  if (!s) throw std::logic_error("models::reference_state_specs() has no row " + std::string(row));
  const std::string field = where + "." + std::string(key);
  const double v = read_value(object.at(std::string(key)), file, field, s->info.unit);
  if (!(v - shift >= s->info.lower && v - shift <= s->info.upper))
    throw InputError(file, field,
                     "value " + format_number(v) + " outside the allowed range " +
                         (shift != 0.0 ? format_number(shift) + " + " + std::string(row) + ", " + std::string(row) + " in " : "") +
                         models::format_bounds(*s) + " " + std::string(s->info.unit) + " (" +
                         std::string(s->info.description) + ")");
  return v;
}

/// p0 of reference_state / initial_state: the table's row (its unit and its range (0, 1e10], whose
/// upper bound is max_initial_mean_stress, the bound microplast-point's --p0 has too).
double read_initial_mean_stress(const json& object, const std::string& file, const std::string& where) {
  const models::ParameterSpec* s = find_spec(models::reference_state_specs(), "p0");
  if (!s) throw std::logic_error("models::reference_state_specs() has no row p0");
  const std::string field = where + ".p0";
  const double v = read_value(object.at("p0"), file, field, s->info.unit);
  if (!(v >= s->info.lower && v <= s->info.upper))  // (the upper bound: max_initial_mean_stress)
    throw InputError(file, field,
                     "value " + format_number(v) + " outside the allowed range " + initial_mean_stress_range() +
                         " (" + std::string(s->info.description) + ")");
  return v;
}

/// reference_state (calibration) or initial_state (model file) -> initial conditions.
void read_initial_state(const json& object, const std::string& file, const std::string& where,
                        bool calibration, MaterialSpec& spec) {
  if (!object.is_object()) throw InputError(file, where, "must be an object");
  if (calibration)
    check_keys(object, {"p0", "e0", "N0", "ocr", "notes", "comment"}, file, where);
  else
    check_keys(object, {"p0", "e0", "v0", "ocr", "p_c0", "p_x0", "notes", "comment"}, file,
               where);
  if (object.contains("p0")) {
    spec.initial_mean_stress = read_initial_mean_stress(object, file, where);
    const double p0 = spec.initial_mean_stress;
    spec.initial.stress << -p0, -p0, -p0, 0, 0, 0;
  }
  if (object.contains("e0") && object.contains("v0"))
    throw InputError(file, where + ".v0", "give either e0 or v0 (= 1 + e0), not both");
  if (object.contains("e0"))
    spec.initial.void_ratio = read_reference_state(object, "e0", file, where, "e0");
  if (object.contains("v0"))
    spec.initial.void_ratio = read_reference_state(object, "v0", file, where, "e0", 1.0) - 1.0;
  if (object.contains("N0"))  // recorded in the file for provenance; N follows from p0 and OCR
    (void)read_reference_state(object, "N0", file, where, "N0");
  const int pc_keys = int(object.contains("p_c0")) + int(object.contains("p_x0"));
  if (pc_keys + int(object.contains("ocr")) > 1)
    throw InputError(file, where + ".ocr", "give one of ocr, p_c0, p_x0");
  if (object.contains("ocr"))
    spec.initial.overconsolidation_ratio = read_reference_state(object, "ocr", file, where, "ocr");
  for (const char* key : {"p_c0", "p_x0"}) {
    if (!object.contains(key)) continue;
    if (!object.contains("p0"))
      throw InputError(file, where + "." + key, "needs p0 (the OCR is " + std::string(key) + "/p0)");
    const double pc = read_plain(object, key, file, where, "Pa", 0.0, inf, true);
    if (pc < spec.initial_mean_stress)
      throw InputError(file, where + "." + key,
                       "value " + format_number(pc) + " below p0 = " +
                           format_number(spec.initial_mean_stress) +
                           " Pa: the initial state must lie inside the yield surface (allowed "
                           "range [p0, inf) Pa)");
    spec.initial.overconsolidation_ratio = pc / spec.initial_mean_stress;
  }
}

void read_integration(const json& object, const std::string& file, MaterialSpec& spec) {
  const std::string where = "integration";
  if (!object.is_object()) throw InputError(file, where, "must be an object");
  check_keys(object, {"integrator", "yield_tolerance", "substep_tolerance", "max_iterations",
                      "max_substeps"},
             file, where);
  auto& o = spec.integration;
  if (object.contains("integrator")) {
    if (!object.at("integrator").is_string())
      throw InputError(file, where + ".integrator", "must be a string");
    o.integrator = integrator_from_string(object.at("integrator").get<std::string>(), file,
                                          where + ".integrator");
  }
  if (object.contains("yield_tolerance"))
    o.yield_tolerance = read_plain(object, "yield_tolerance", file, where, "1", 0.0, 1e-2, true);
  if (object.contains("substep_tolerance"))
    o.substep_tolerance =
        read_plain(object, "substep_tolerance", file, where, "1", 0.0, 1e-1, true);
  if (object.contains("max_iterations"))
    o.max_iterations = int(read_plain(object, "max_iterations", file, where, "1", 1, 1000, false));
  if (object.contains("max_substeps"))
    o.max_substeps = int(read_plain(object, "max_substeps", file, where, "1", 1, 1e7, false));
}

std::string section_for(const std::string& model, const json& root) {
  if (model == "microstructural") return "microstructural";
  if (model == "original_cam_clay" && root.contains("original_cam_clay"))
    return "original_cam_clay";
  if (model == "modified_cam_clay" || model == "original_cam_clay") return "modified_cam_clay";
  return model;  // "linear_elastic": a section of that name
}

void check_model_name(const std::string& model, const std::string& file, const std::string& field) {
  for (const auto& m : known_models())
    if (m == model) return;
  throw InputError(file, field, "unknown model '" + model + "'; allowed: " + join(known_models()));
}

}  // namespace

std::string initial_mean_stress_range() { return "(0, " + format_exact(max_initial_mean_stress) + "] Pa"; }

double mean_stress_floor(const MaterialSpec& spec) {
  const auto it = spec.parameters.find("p_min");
  return models::mean_stress_floor(spec.model, it != spec.parameters.end() ? std::optional(it->second) : std::nullopt);
}

void require_initial_mean_stress_above_floor(const MaterialSpec& spec, double p0, const std::string& source,
                                             const std::string& field) {
  const double floor = mean_stress_floor(spec);
  if (p0 > floor) return;
  const std::string section = spec.section.empty() ? std::string("parameters") : spec.section;
  throw InputError(source, field,
                   "value " + format_number(p0) + " at or below the floor of p of model '" + spec.model +
                       "', p_min = " + format_number(floor) + " Pa (" + section + ".p_min of " + spec.file +
                       (spec.parameters.count("p_min") ? "" : ", the default") + "); allowed range (" +
                       format_number(floor) + ", " + format_exact(max_initial_mean_stress) + "] Pa");
}

const std::vector<std::string>& known_models() {
  static const std::vector<std::string> names = {"microstructural", "modified_cam_clay",
                                                 "original_cam_clay", "linear_elastic"};
  return names;
}

bool is_option(std::string_view name) { return name == "flow_rule" || name == "invariants"; }

double option_code(std::string_view option, std::string_view value, const std::string& file,
                   const std::string& field) {
  std::vector<std::string> allowed;
  for (const auto& c : option_choices) {
    if (c.option != option) continue;
    if (c.value == value) return c.code;
    allowed.emplace_back(c.value);
  }
  throw InputError(file, field, "unknown value '" + std::string(value) + "'; allowed: " + join(allowed));
}

IntegratorKind integrator_from_string(std::string_view name, const std::string& file,
                                      const std::string& field) {
  if (name == "implicit" || name == "implicit_backward_euler")
    return IntegratorKind::implicit_backward_euler;
  if (name == "explicit" || name == "explicit_substepping")
    return IntegratorKind::explicit_substepping;
  if (name == "forward_euler") return IntegratorKind::forward_euler;
  throw InputError(file, field,
                   "unknown integrator '" + std::string(name) +
                       "'; allowed: implicit (implicit_backward_euler), explicit "
                       "(explicit_substepping), forward_euler");
}

MaterialSpec parse_material(const std::string& json_text, const std::string& file,
                            std::string_view model_arg) {
  json root;
  try {
    root = json::parse(json_text);
  } catch (const json::parse_error& e) {
    throw InputError(file, "(syntax)", std::string("not valid JSON: ") + e.what());
  }
  if (!root.is_object()) throw InputError(file, "(top level)", "must be a JSON object");
  MaterialSpec spec;
  spec.file = file;
  spec.initial.stress.setZero();

  const bool calibration =
      root.contains("schema") && root.at("schema").is_string() &&
      root.at("schema").get<std::string>() == "microplast.calibration";
  if (root.contains("schema") && !calibration &&
      !(root.at("schema").is_string() && root.at("schema").get<std::string>() == "microplast.model"))
    throw InputError(file, "schema", "allowed: microplast.calibration, microplast.model");
  if (root.contains("schema_version")) {
    const json& v = root.at("schema_version");
    if (!v.is_number_integer() || v.get<int>() != 1)
      throw InputError(file, "schema_version", "this build reads version 1 only");
  }
  if (root.contains("provenance")) {
    const json& prov = root.at("provenance");
    if (!prov.is_object()) throw InputError(file, "provenance", "must be an object");
    if (prov.contains("source")) {
      if (!prov.at("source").is_string())
        throw InputError(file, "provenance.source", "must be a string (dem | paper | hand)");
      spec.source = prov.at("source").get<std::string>();
    }
  }

  if (calibration) {
    spec.kind = FileKind::calibration;
    spec.model = model_arg.empty() ? "microstructural" : std::string(model_arg);
    check_model_name(spec.model, file, "(model requested)");
    const std::string section = section_for(spec.model, root);
    spec.section = section;
    if (!root.contains(section))
      throw InputError(file, section,
                       "missing: the calibration file has no section for model '" + spec.model + "'");
    spec.parameters = read_parameter_section(root.at(section), spec.model, file, section);
    if (root.contains("reference_state"))
      read_initial_state(root.at("reference_state"), file, "reference_state", true, spec);
  } else {
    spec.kind = FileKind::model_file;
    check_keys(root, {"schema", "schema_version", "model", "description", "notes", "comment",
                      "provenance", "parameters", "initial_state", "integration"},
               file, "");
    if (!root.contains("model") || !root.at("model").is_string())
      throw InputError(file, "model",
                       "missing: a model file names its model (" + join(known_models()) +
                           "), or use a calibration file with \"schema\": \"microplast.calibration\"");
    spec.model = root.at("model").get<std::string>();
    check_model_name(spec.model, file, "model");
    if (!model_arg.empty() && model_arg != spec.model)
      throw InputError(file, "model",
                       "the file defines '" + spec.model + "' but '" + std::string(model_arg) +
                           "' was requested");
    if (!root.contains("parameters")) throw InputError(file, "parameters", "missing");
    spec.section = "parameters";
    spec.parameters = read_parameter_section(root.at("parameters"), spec.model, file, "parameters");
    if (root.contains("initial_state"))
      read_initial_state(root.at("initial_state"), file, "initial_state", false, spec);
    if (root.contains("integration")) read_integration(root.at("integration"), file, spec);
  }
  // The whole set, with the model's own cross-checks (e.g. kappa < lambda).
  (void)build_model(spec);
  if (std::isfinite(spec.initial_mean_stress))  // the file's own p0 above the model's floor of p
    require_initial_mean_stress_above_floor(spec, spec.initial_mean_stress, file,
                                            (calibration ? "reference_state" : "initial_state") + std::string(".p0"));
  return spec;
}

MaterialSpec load_material(const std::filesystem::path& file, std::string_view model) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), "(file)", "cannot be opened for reading");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_material(text.str(), file.string(), model);
}

namespace {
/// The file's section of a spec's parameters, for messages: the one it was read from, or for a spec
/// built by hand the one a file of its kind would hold them in (a calibration file's original_cam_clay
/// section, when it has one, was named modified_cam_clay here before session 33).
std::string section_of(const MaterialSpec& spec) {
  if (!spec.section.empty()) return spec.section;
  if (spec.kind == FileKind::model_file) return "parameters";
  if (spec.model == "microstructural" || spec.model == "linear_elastic") return spec.model;
  return "modified_cam_clay";
}
}  // namespace

std::unique_ptr<Model> build_model(const MaterialSpec& spec) {
  const std::string section = section_of(spec);
  try {
    return microplast::make_model(spec.model, spec.parameters);
  } catch (const ParameterError& e) {  // one parameter named (a bound, or kappa < lambda): its field
    throw InputError(spec.file, section + "." + e.parameter(), e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError(spec.file, section, e.what());
  }
}

}  // namespace microplast::io
