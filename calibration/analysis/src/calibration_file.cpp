#include "microplast/analysis/calibration_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <limits>
#include <regex>
#include <set>
#include <sstream>

#include "microplast/flow/critical_state_warning.hpp"
#include "microplast/models/tables.hpp"
#include "microplast/support/json_keys.hpp"
#include "microplast/support/atomic_file.hpp"
#include "microplast/support/error.hpp"
#include "microplast/support/format.hpp"

namespace microplast::analysis {

using nlohmann::json;

std::string range_text(const ParameterSpec& s) {
  auto num = [](double v) {
    if (std::isinf(v)) return std::string(v > 0 ? "inf" : "-inf");
    std::ostringstream o;
    o.precision(15);
    o << v;
    return o.str();
  };
  return (s.low_open ? "(" : "[") + num(s.low) + ", " + num(s.high) + (s.high_open ? ")" : "]");
}

const std::vector<std::string>& provenance_sources() {
  static const std::vector<std::string> sources = {"dem", "paper", "hand", "synthetic", "external"};
  return sources;
}
std::string provenance_sources_text() {
  std::string t;
  for (const auto& s : provenance_sources()) t += (t.empty() ? "" : ", ") + s;
  return t;
}

bool in_range(const ParameterSpec& s, double v) {
  if (!std::isfinite(v)) return false;
  if (s.low_open ? !(v > s.low) : !(v >= s.low)) return false;
  if (s.high_open ? !(v < s.high) : !(v <= s.high)) return false;
  return true;
}

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();


/// The numeric rows of a material model's parameter table, bounds as written
/// (open bounds are stored there as the nearest double inside).
std::vector<ParameterSpec> from_material_table(std::span<const models::ParameterSpec> table) {
  std::vector<ParameterSpec> out;
  for (const models::ParameterSpec& m : table) {
    if (m.integer) continue;  // option codes: strings in the calibration file
    ParameterSpec s;
    s.name = m.info.name;
    s.unit = m.info.unit;
    s.low_open = m.lower_open;
    s.high_open = m.upper_open;
    s.low = m.lower_open ? std::nextafter(m.info.lower, -kInf) : m.info.lower;
    s.high = m.upper_open && std::isfinite(m.info.upper) ? std::nextafter(m.info.upper, kInf) : m.info.upper;
    s.meaning = m.info.description;
    s.optional = !std::isnan(m.default_value);
    out.push_back(std::move(s));
  }
  return out;
}

const json& member(const json& j, const std::string& key, const std::string& path, const std::string& file) {
  if (!j.is_object()) throw InputError(file, path, "must be a JSON object");
  auto it = j.find(key);
  if (it == j.end()) throw InputError(file, path.empty() ? key : path + "." + key, "is required but missing");
  return *it;
}

std::string get_string(const json& j, const std::string& key, const std::string& path, const std::string& file) {
  const json& v = member(j, key, path, file);
  const std::string p = path.empty() ? key : path + "." + key;
  if (!v.is_string()) throw InputError(file, p, "must be a string");
  return v.get<std::string>();
}

double finite_number(const json& v, const std::string& path, const std::string& file) {
  if (!v.is_number()) throw InputError(file, path, "must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw InputError(file, path, "must be finite");
  return d;
}

long long integer(const json& v, const std::string& path, const std::string& file, long long low) {
  if (!v.is_number_integer() && !(v.is_number() && std::floor(v.get<double>()) == v.get<double>()))
    throw InputError(file, path, "must be an integer");
  const long long k = v.get<long long>();
  if (k < low) throw InputError(file, path, "must be >= " + std::to_string(low));
  return k;
}

Parameter parse_parameter(const json& v, const ParameterSpec& s, const std::string& path, const std::string& file) {
  Parameter p;
  if (v.is_number()) {
    p.value = finite_number(v, path, file);
  } else if (v.is_object()) {
    reject_unknown_keys(v, {"value", "unit", "ci95", "r2", "source"}, file, path);
    p.value = finite_number(member(v, "value", path, file), path + ".value", file);
    if (!in_range(s, p.value))
      throw InputError(file, path + ".value",
                       format_exact(p.value) + " is outside the allowed range " + range_text(s) + " (" + s.meaning + ")");
    if (v.contains("unit")) {
      if (!v["unit"].is_string()) throw InputError(file, path + ".unit", "must be a string");
      p.unit = v["unit"].get<std::string>();
      if (p.unit != s.unit)
        throw InputError(file, path + ".unit", "is '" + p.unit + "', expected '" + s.unit + "'");
    }
    if (v.contains("ci95")) {
      const json& c = v["ci95"];
      if (!c.is_array() || c.size() != 2) throw InputError(file, path + ".ci95", "must be [low, high]");
      const double lo = finite_number(c[0], path + ".ci95[0]", file), hi = finite_number(c[1], path + ".ci95[1]", file);
      if (!(lo <= hi)) throw InputError(file, path + ".ci95", "low must not exceed high");
      if (!(lo <= p.value && p.value <= hi))
        throw InputError(file, path + ".ci95", "interval does not contain the value");
      p.ci95 = std::array<double, 2>{lo, hi};
    }
    if (v.contains("r2")) {
      const double r2 = finite_number(v["r2"], path + ".r2", file);
      if (r2 > 1.0 + 1e-12) throw InputError(file, path + ".r2", "must be <= 1");
      p.r2 = r2;
    }
    if (v.contains("source")) {
      if (!v["source"].is_string()) throw InputError(file, path + ".source", "must be a string");
      p.source = v["source"].get<std::string>();
    }
  } else {
    throw InputError(file, path, "must be a number or an object with 'value'");
  }
  if (!in_range(s, p.value))
    throw InputError(file, path + (v.is_object() ? ".value" : ""),
                     format_exact(p.value) + " is outside the allowed range " + range_text(s) + " (" + s.meaning + ")");
  return p;
}

std::map<std::string, Parameter> parse_section(const json& j, const std::vector<ParameterSpec>& specs,
                                               const std::string& path, const std::string& file,
                                               const std::set<std::string>& extra_string_keys) {
  if (!j.is_object()) throw InputError(file, path, "must be a JSON object");
  std::map<std::string, Parameter> out;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (extra_string_keys.count(it.key())) continue;
    bool known = false;
    for (const auto& s : specs) known = known || it.key() == s.name;
    if (!known) {
      std::string names;
      for (const auto& s : specs) names += std::string(names.empty() ? "" : ", ") + s.name;
      throw InputError(file, path + "." + it.key(), "unknown parameter (known: " + names + ")");
    }
  }
  for (const auto& s : specs) {
    // An optional parameter the file leaves out stays out of the map: the
    // material model applies its default, and a file written from this
    // map loads back equal.
    if (s.optional && !j.contains(s.name)) continue;
    out[s.name] = parse_parameter(member(j, s.name, path, file), s, path + "." + s.name, file);
  }
  return out;
}

void check_finite_tree(const json& j, const std::string& path, const std::string& file) {
  if (j.is_number()) {
    if (!std::isfinite(j.get<double>())) throw InputError(file, path, "must be finite");
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) check_finite_tree(*it, path + "." + it.key(), file);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) check_finite_tree(j[i], path + "[" + std::to_string(i) + "]", file);
  } else if (j.is_null()) {
    throw InputError(file, path, "must not be null (NaN is never written)");
  }
}

json parameter_json(const Parameter& p) {
  json o;
  o["value"] = p.value;
  if (!p.unit.empty()) o["unit"] = p.unit;
  if (p.ci95) o["ci95"] = {(*p.ci95)[0], (*p.ci95)[1]};
  if (p.r2) o["r2"] = *p.r2;
  if (!p.source.empty()) o["source"] = p.source;
  return o;
}

// Fit entries with a fixed meaning: where present, these members must exist
// and be in range.
void check_fits(const json& fits, const std::string& file, bool required) {
  if (!fits.is_object()) throw InputError(file, "fits", "must be a JSON object");
  check_finite_tree(fits, "fits", file);
  if (required)
    for (const char* k : {"eq7", "eq8"})
      if (!fits.contains(k)) throw InputError(file, std::string("fits.") + k, "is required when provenance.source is 'dem'");
  auto value_of = [&](const json& e, const std::string& path) {
    return e.is_object() ? finite_number(member(e, "value", path, file), path + ".value", file)
                         : finite_number(e, path, file);
  };
  if (fits.contains("eq7")) {
    const json& e = fits["eq7"];
    const double a = value_of(member(e, "a", "fits.eq7", file), "fits.eq7.a");
    const double n = value_of(member(e, "n", "fits.eq7", file), "fits.eq7.n");
    if (!(a > 0)) throw InputError(file, "fits.eq7.a", "must be > 0");
    if (!(n > 0 && n <= 2)) throw InputError(file, "fits.eq7.n", "must be in (0, 2]");
  }
  if (fits.contains("eq8")) {
    const json& e = fits["eq8"];
    for (const char* k : {"b_per_bin", "b_total"}) {
      const double b = value_of(member(e, k, "fits.eq8", file), std::string("fits.eq8.") + k);
      if (!(b > 0)) throw InputError(file, std::string("fits.eq8.") + k, "must be > 0");
    }
  }
  for (auto it = fits.begin(); it != fits.end(); ++it)
    if (it->is_object() && it->contains("r2")) {
      const double r2 = finite_number((*it)["r2"], "fits." + it.key() + ".r2", file);
      if (r2 > 1.0 + 1e-12) throw InputError(file, "fits." + it.key() + ".r2", "must be <= 1");
    }
}
// reference_state.p0 above each model section's floor of p, p_min (the material table's default when
// the file leaves it out): the start of either model cannot lie at or below it, and material/io's
// reader refuses the same file (io::require_initial_mean_stress_above_floor; test
// ReferenceState.BothReadersRefuseAP0AtTheFloorOfPAndTakeOneJustAboveIt).
void check_p0_above_the_floors_of_p(const Calibration& c, const std::string& file) {
  const double p0 = c.reference_state.at("p0").value;
  const std::pair<const char*, const std::map<std::string, Parameter>*> sections[] = {
      {"microstructural", &c.microstructural}, {"modified_cam_clay", &c.modified_cam_clay}};
  for (const auto& [model, params] : sections) {
    const bool given = params->count("p_min") != 0;
    const double floor = models::mean_stress_floor(model, given ? std::optional(params->at("p_min").value) : std::nullopt);
    if (!(p0 > floor))
      throw InputError(file, "reference_state.p0",
                       "value " + format_exact(p0) + " at or below the floor of p of model '" + model +
                           "', p_min = " + format_exact(floor) + " Pa (" + model + ".p_min" +
                           (given ? "" : ", the default") + "); allowed range (" + format_exact(floor) + ", " +
                           format_exact(models::max_reference_mean_stress) + "] Pa");
  }
}
}  // namespace

const std::vector<ParameterSpec>& microstructural_specs() {
  static const std::vector<ParameterSpec> s = from_material_table(models::parameter_specs("microstructural"));
  return s;
}

const std::vector<ParameterSpec>& cam_clay_specs() {
  static const std::vector<ParameterSpec> s = from_material_table(models::parameter_specs("modified_cam_clay"));
  return s;
}

// The rows of material's models::reference_state_specs(), the one table that
// material/io's reader also checks (test ReferenceState.BothReaders...).
const std::vector<ParameterSpec>& reference_state_specs() {
  static const std::vector<ParameterSpec> s = from_material_table(models::reference_state_specs());
  return s;
}

json to_json(const Calibration& c) {
  json j;
  j["schema"] = "microplast.calibration";
  j["schema_version"] = c.schema_version;
  const auto& p = c.provenance;
  j["provenance"] = {{"source", p.source}, {"scenario", p.scenario}, {"seed", p.seed}, {"disks", p.disks},
                     {"software_version", p.software_version}, {"date", p.date}, {"notes", p.notes},
                     {"data_files", p.data_files}};
  for (const auto& [k, v] : c.reference_state) j["reference_state"][k] = parameter_json(v);
  j["microstructural"]["invariants"] = c.micro_invariants;
  j["microstructural"]["flow_rule"] = c.micro_flow_rule;
  for (const auto& [k, v] : c.microstructural) j["microstructural"][k] = parameter_json(v);
  j["modified_cam_clay"]["invariants"] = c.mcc_invariants;
  for (const auto& [k, v] : c.modified_cam_clay) j["modified_cam_clay"][k] = parameter_json(v);
  j["fits"] = c.fits;
  return j;
}

Calibration calibration_from_json(const json& j, const std::string& file) {
  if (!j.is_object()) throw InputError(file, "(root)", "must be a JSON object");
  Calibration c;
  if (get_string(j, "schema", "", file) != "microplast.calibration")
    throw InputError(file, "schema", "must be \"microplast.calibration\"");
  const json& ver = member(j, "schema_version", "", file);
  c.schema_version = static_cast<int>(integer(ver, "schema_version", file, 1));
  if (c.schema_version != kCalibrationSchemaVersion)
    throw InputError(file, "schema_version", "is " + std::to_string(c.schema_version) +
                                                 "; this build reads version " + std::to_string(kCalibrationSchemaVersion));
  static const std::set<std::string> top = {"schema", "schema_version", "provenance", "reference_state",
                                            "microstructural", "modified_cam_clay", "fits"};
  reject_unknown_keys(j, top, file, "");

  const json& pv = member(j, "provenance", "", file);
  auto& p = c.provenance;
  p.source = get_string(pv, "source", "provenance", file);
  const auto& sources = provenance_sources();
  if (std::find(sources.begin(), sources.end(), p.source) == sources.end())
    throw InputError(file, "provenance.source", "is '" + p.source + "'; allowed: " + provenance_sources_text());
  p.software_version = get_string(pv, "software_version", "provenance", file);
  p.date = get_string(pv, "date", "provenance", file);
  static const std::regex iso(R"(\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}(\.\d+)?Z)");
  if (!std::regex_match(p.date, iso))
    throw InputError(file, "provenance.date", "'" + p.date + "' is not ISO 8601 UTC (YYYY-MM-DDThh:mm:ssZ)");
  if (pv.contains("scenario")) p.scenario = get_string(pv, "scenario", "provenance", file);
  if (pv.contains("notes")) p.notes = get_string(pv, "notes", "provenance", file);
  if (pv.contains("seed")) p.seed = integer(pv["seed"], "provenance.seed", file, 0);
  if (pv.contains("disks")) p.disks = integer(pv["disks"], "provenance.disks", file, 0);
  if (p.source == "dem" && p.disks < 1) throw InputError(file, "provenance.disks", "must be >= 1 for source 'dem'");
  if (pv.contains("data_files")) {
    const json& d = pv["data_files"];
    if (!d.is_array()) throw InputError(file, "provenance.data_files", "must be an array of strings");
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (!d[i].is_string()) throw InputError(file, "provenance.data_files[" + std::to_string(i) + "]", "must be a string");
      p.data_files.push_back(d[i].get<std::string>());
    }
  }

  c.reference_state = parse_section(member(j, "reference_state", "", file), reference_state_specs(),
                                    "reference_state", file, {});
  const json& ms = member(j, "microstructural", "", file);
  c.micro_invariants = get_string(ms, "invariants", "microstructural", file);
  if (c.micro_invariants != "plane_2d" && c.micro_invariants != "3d")
    throw InputError(file, "microstructural.invariants", "must be 'plane_2d' or '3d'");
  c.micro_flow_rule = get_string(ms, "flow_rule", "microstructural", file);
  if (c.micro_flow_rule != "associated" && c.micro_flow_rule != "stress_dilatancy")
    throw InputError(file, "microstructural.flow_rule", "must be 'associated' or 'stress_dilatancy'");
  c.microstructural = parse_section(ms, microstructural_specs(), "microstructural", file, {"invariants", "flow_rule"});

  const json& mc = member(j, "modified_cam_clay", "", file);
  c.mcc_invariants = get_string(mc, "invariants", "modified_cam_clay", file);
  if (c.mcc_invariants != "plane_2d" && c.mcc_invariants != "3d")
    throw InputError(file, "modified_cam_clay.invariants", "must be 'plane_2d' or '3d'");
  c.modified_cam_clay = parse_section(mc, cam_clay_specs(), "modified_cam_clay", file, {"invariants"});
  if (!(c.modified_cam_clay["kappa"].value < c.modified_cam_clay["lambda"].value))
    throw InputError(file, "modified_cam_clay.kappa", "must be below lambda (" +
                                                          format_exact(c.modified_cam_clay["lambda"].value) + ")");
  check_p0_above_the_floors_of_p(c, file);
  if (j.contains("fits")) {
    check_fits(j["fits"], file, p.source == "dem");
    c.fits = j["fits"];
  } else if (p.source == "dem") {
    throw InputError(file, "fits", "is required when provenance.source is 'dem'");
  }
  return c;
}

Calibration load_calibration(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw InputError(file, "(file)", "cannot open for reading");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError(file, "(syntax)", std::string("not valid JSON: ") + e.what());
  }
  return calibration_from_json(j, file);
}

void save_calibration(const Calibration& c, const std::filesystem::path& path) {
  const json j = to_json(c);
  calibration_from_json(j, path.string() + " (before writing)");
  write_text_atomically(path, j.dump(2) + "\n");
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// (the text: flow::critical_state_warning, shared with microplast-point)
std::string critical_state_warning(const Calibration& c, const std::string& file) {
  const auto it = c.microstructural.find("phi_cs_deg");
  if (c.micro_flow_rule != "stress_dilatancy" || it == c.microstructural.end()) return "";
  return flow::critical_state_warning(file, "microstructural.phi_cs_deg", it->second.value);
}

}  // namespace microplast::analysis
