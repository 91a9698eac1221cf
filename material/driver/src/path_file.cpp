// Path files (JSON, docs/driver.md) and the preset paths.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include <microplast/driver/point_driver.hpp>
#include <microplast/support/error.hpp>
#include <microplast/support/format.hpp>
#include <microplast/support/json_keys.hpp>

namespace microplast::driver {
namespace {

using nlohmann::json;

struct Named {
  const char* name;
  std::vector<std::pair<const char*, double>> terms;
};
// Named combinations of soil quantities (compression positive).
const std::vector<Named>& combinations() {
  static const std::vector<Named> c = {
      {"p_2d", {{"sigma_1", 0.5}, {"sigma_3", 0.5}}},
      {"p_3d", {{"sigma_1", 1.0 / 3}, {"sigma_2", 1.0 / 3}, {"sigma_3", 1.0 / 3}}},
      {"p_triaxial", {{"sigma_1", 1.0 / 3}, {"sigma_3", 2.0 / 3}}},
      {"q_2d", {{"sigma_1", 1.0}, {"sigma_3", -1.0}}},
      {"sigma_2_minus_sigma_3", {{"sigma_2", 1.0}, {"sigma_3", -1.0}}},
      {"eps_vol", {{"eps_1", 1.0}, {"eps_2", 1.0}, {"eps_3", 1.0}}},
      {"eps_v_2d", {{"eps_1", 1.0}, {"eps_3", 1.0}}},
  };
  return c;
}

Constraint from_terms(const std::vector<std::pair<std::string, double>>& terms,
                      const std::string& label) {
  Constraint c;
  c.label = label;
  bool first = true;
  for (const auto& [name, w] : terms) {
    bool stress = false;
    const Vector6 a = quantity_coefficients(name, &stress);
    if (!first && stress != c.stress)
      throw std::invalid_argument("a combination mixes stresses and strains");
    c.stress = stress;
    first = false;
    c.coefficients += w * a;
  }
  return c;
}

Constraint named_constraint(const std::string& name) {
  for (const auto& n : combinations()) {
    if (name != n.name) continue;
    std::vector<std::pair<std::string, double>> t;
    for (const auto& [q, w] : n.terms) t.emplace_back(q, w);
    return from_terms(t, name);
  }
  return from_terms({{name, 1.0}}, name);
}

void set_mode(Constraint& c, const json& v, const std::string& file, const std::string& field) {
  if (v.is_number()) {
    c.mode = Constraint::Mode::target;
    c.value = v.get<double>();
  } else if (v.is_string() && v.get<std::string>() == "hold") {
    c.mode = Constraint::Mode::hold;
  } else if (v.is_object()) {
    int n = 0;
    for (const auto& [k, x] : v.items()) {
      if (k == "target" || k == "change") {
        if (!x.is_number()) throw InputError(file, field + "." + k, "must be a number");
        c.mode = k == "target" ? Constraint::Mode::target : Constraint::Mode::change;
        c.value = x.get<double>();
        ++n;
      } else if (k == "hold") {
        if (!x.is_boolean() || !x.get<bool>())
          throw InputError(file, field + ".hold", "must be true");
        c.mode = Constraint::Mode::hold;
        ++n;
      } else if (k != "quantity" && k != "combination") {
        throw InputError(file, field + "." + k, "unknown field; allowed: target, change, hold");
      }
    }
    if (n != 1)
      throw InputError(file, field, "give exactly one of target (number), change (number), hold (true)");
  } else {
    throw InputError(file, field,
                     "must be a number (target), \"hold\", or {\"target\"|\"change\": x} / {\"hold\": true}");
  }
  if (!std::isfinite(c.value)) throw InputError(file, field, "must be finite");
}

std::string allowed_quantities() {
  std::string s;
  for (const auto& n : quantity_names()) s += n + ", ";
  for (const auto& n : combinations()) s += std::string(n.name) + ", ";
  return s.substr(0, s.size() - 2);
}

/// Adds the default shear-strain holds and checks that six constraints remain.
void complete_step(Step& step) {
  static const char* shears[3][2] = {
      {"eps_13", "sigma_13"}, {"eps_12", "sigma_12"}, {"eps_23", "sigma_23"}};
  for (int k = 0; k < 3; ++k) {
    const int mandel = 3 + k;
    bool touched = false;
    for (const auto& c : step.constraints) touched = touched || c.coefficients[mandel] != 0.0;
    if (!touched) {
      Constraint c = named_constraint(shears[k][0]);
      c.mode = Constraint::Mode::hold;
      step.constraints.push_back(c);
    }
  }
}

Constraint make(const std::string& name, Constraint::Mode mode, double value = 0) {
  Constraint c = named_constraint(name);
  c.mode = mode;
  c.value = value;
  return c;
}

}  // namespace

Path parse_path(const std::string& text, const std::string& file) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(file, "(syntax)", std::string("not valid JSON: ") + e.what());
  }
  if (!root.is_object()) throw InputError(file, "(top level)", "must be an object");
  Path path;
  reject_unknown_keys(root, {"name", "geometry", "steps", "description", "comment"}, file, "");
  // (free text; until session 38 a number here ended in nlohmann's "type must be string", exit 1)
  for (const char* k : {"name", "description", "comment"})
    if (root.contains(k) && !root.at(k).is_string()) throw InputError(file, k, "must be a string (free text)");
  path.name = root.value("name", std::string("path"));
  if (root.contains("geometry")) {
    const std::string g = root.at("geometry").is_string() ? root.at("geometry").get<std::string>() : "";
    if (g == "biaxial") path.geometry = Geometry::biaxial;
    else if (g == "triaxial") path.geometry = Geometry::triaxial;
    else throw InputError(file, "geometry", "allowed: biaxial, triaxial");
  }
  if (!root.contains("steps") || !root.at("steps").is_array() || root.at("steps").empty())
    throw InputError(file, "steps", "must be a non-empty array of steps");
  int index = 0;
  for (const auto& js : root.at("steps")) {
    const std::string where = "steps[" + std::to_string(index++) + "]";
    if (!js.is_object()) throw InputError(file, where, "must be an object");
    Step step;
    reject_unknown_keys(js, {"duration", "increments", "impose", "comment"}, file, where);
    if (js.contains("duration")) {
      if (!js.at("duration").is_number() || !(js.at("duration").get<double>() > 0))
        throw InputError(file, where + ".duration", "must be a number in (0, inf)");
      step.duration = js.at("duration").get<double>();
    }
    if (js.contains("increments")) {
      if (!js.at("increments").is_number_integer() || js.at("increments").get<long>() < 1 ||
          js.at("increments").get<long>() > 10000000)
        throw InputError(file, where + ".increments", "must be an integer in [1, 1e7]");
      step.increments = js.at("increments").get<int>();
    }
    if (!js.contains("impose")) throw InputError(file, where + ".impose", "missing");
    const json& imp = js.at("impose");
    try {
      if (imp.is_object()) {
        for (const auto& [name, v] : imp.items()) {
          const std::string field = where + ".impose." + name;
          Constraint c;
          try {
            c = named_constraint(name);
          } catch (const std::invalid_argument&) {
            throw InputError(file, field, "unknown quantity; allowed: " + allowed_quantities());
          }
          set_mode(c, v, file, field);
          step.constraints.push_back(c);
        }
      } else if (imp.is_array()) {
        int j = 0;
        for (const auto& item : imp) {
          const std::string field = where + ".impose[" + std::to_string(j++) + "]";
          if (!item.is_object()) throw InputError(file, field, "must be an object");
          Constraint c;
          if (item.contains("quantity") && item.at("quantity").is_string()) {
            const std::string name = item.at("quantity").get<std::string>();
            try {
              c = named_constraint(name);
            } catch (const std::invalid_argument&) {
              throw InputError(file, field + ".quantity",
                               "unknown quantity; allowed: " + allowed_quantities());
            }
          } else if (item.contains("combination") && item.at("combination").is_object()) {
            std::vector<std::pair<std::string, double>> terms;
            std::string label;
            for (const auto& [q, w] : item.at("combination").items()) {
              if (!w.is_number())
                throw InputError(file, field + ".combination." + q, "weight must be a number");
              terms.emplace_back(q, w.get<double>());
              if (!label.empty()) label += '+';
              label += std::to_string(w.get<double>());
              label += '*';
              label += q;
            }
            try {
              c = from_terms(terms, label);
            } catch (const std::invalid_argument& e) {
              throw InputError(file, field + ".combination", e.what());
            }
          } else {
            throw InputError(file, field, "needs \"quantity\": name or \"combination\": {name: weight}");
          }
          set_mode(c, item, file, field);
          step.constraints.push_back(c);
        }
      } else {
        throw InputError(file, where + ".impose", "must be an object or an array");
      }
    } catch (const std::invalid_argument& e) {
      throw InputError(file, where + ".impose", e.what());
    }
    complete_step(step);
    if (step.constraints.size() != 6)
      throw InputError(file, where + ".impose",
                       std::to_string(step.constraints.size()) +
                           " constraints after the default shear-strain holds; exactly 6 needed "
                           "(control each of eps/sigma _1, _2, _3 once)");
    path.steps.push_back(std::move(step));
  }
  return path;
}

Path load_path(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), "(file)", "cannot be opened for reading");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_path(text.str(), file.string());
}

const std::vector<std::string>& preset_names() {
  static const std::vector<std::string> names = {"isotropic",          "constant_p",
                                                 "constant_sigma3",    "drained_triaxial",
                                                 "undrained_triaxial", "cyclic"};
  return names;
}

namespace {
/// The PresetOptions fields each preset reads (p0, the start of every path, is not listed): make_preset
/// below, written down once. Test DriverPresets.EachPresetReadsExactlyTheOptionsItsTableNames changes
/// each field in turn and checks that the path changes exactly for the presets listed here.
struct PresetField {
  std::string_view field;
  std::vector<std::string_view> presets;
};
const std::vector<PresetField>& preset_fields() {
  static const std::vector<PresetField> table = {
      {"eps_max", {"constant_p", "constant_sigma3", "drained_triaxial", "undrained_triaxial"}},
      {"increments",
       {"isotropic", "constant_p", "constant_sigma3", "drained_triaxial", "undrained_triaxial", "cyclic"}},
      {"p_max", {"isotropic"}},
      {"p_end", {"isotropic"}},
      {"amplitude", {"cyclic"}},
      {"cycles", {"cyclic"}},
      {"cyclic_geometry", {"cyclic"}}};
  return table;
}
const PresetField& preset_field(std::string_view field) {
  for (const PresetField& f : preset_fields())
    if (f.field == field) return f;
  throw std::invalid_argument("no preset option '" + std::string(field) + "'");
}
}  // namespace

bool preset_reads(const std::string& name, std::string_view field) {
  const auto& names = preset_names();
  if (std::find(names.begin(), names.end(), name) == names.end())
    throw std::invalid_argument("unknown preset '" + name + "'");
  const auto& presets = preset_field(field).presets;
  return std::find(presets.begin(), presets.end(), name) != presets.end();
}

std::vector<std::string> presets_reading(std::string_view field) {
  const auto& presets = preset_field(field).presets;
  std::vector<std::string> out;
  for (const std::string& n : preset_names())
    if (std::find(presets.begin(), presets.end(), n) != presets.end()) out.push_back(n);
  return out;
}

Path make_preset(const std::string& name, const PresetOptions& o) {
  using M = Constraint::Mode;
  Path path;
  path.name = name;
  auto shear = [&](Step& s) { complete_step(s); };
  if (name == "isotropic") {
    path.geometry = Geometry::triaxial;
    const double p_end = o.p_end > 0 ? o.p_end : o.p0;
    // loading from p0 to p_max, then unloading to p_end (microplast-point checks the same with the
    // options' names; until session 34 a p_max at or below p0 gave an unloading and reloading)
    if (!(o.p_max > o.p0) || !(p_end <= o.p_max))
      throw std::invalid_argument("isotropic preset: needs p0 < p_max and p_end <= p_max, got p0 = " + format_exact(o.p0) +
                                  ", p_max = " + format_exact(o.p_max) + ", p_end = " + format_exact(p_end) + " Pa");
    for (double target : {o.p_max, p_end}) {
      Step s;
      s.increments = o.increments;
      for (const char* q : {"sigma_1", "sigma_2", "sigma_3"}) s.constraints.push_back(make(q, M::target, target));
      shear(s);
      path.steps.push_back(s);
    }
  } else if (name == "constant_p") {  // the DEM's path: plane strain, (sigma_1+sigma_3)/2 held
    path.geometry = Geometry::biaxial;
    Step s;
    s.increments = o.increments;
    s.constraints = {make("eps_1", M::change, o.eps_max), make("eps_2", M::hold),
                     make("p_2d", M::hold)};
    shear(s);
    path.steps.push_back(s);
  } else if (name == "constant_sigma3") {
    path.geometry = Geometry::biaxial;
    Step s;
    s.increments = o.increments;
    s.constraints = {make("eps_1", M::change, o.eps_max), make("eps_2", M::hold),
                     make("sigma_3", M::hold)};
    shear(s);
    path.steps.push_back(s);
  } else if (name == "drained_triaxial") {
    path.geometry = Geometry::triaxial;
    Step s;
    s.increments = o.increments;
    s.constraints = {make("eps_1", M::change, o.eps_max), make("sigma_2", M::hold),
                     make("sigma_3", M::hold)};
    shear(s);
    path.steps.push_back(s);
  } else if (name == "undrained_triaxial") {
    path.geometry = Geometry::triaxial;
    Step s;
    s.increments = o.increments;
    s.constraints = {make("eps_1", M::change, o.eps_max), make("sigma_2_minus_sigma_3", M::hold),
                     make("eps_vol", M::hold)};
    shear(s);
    path.steps.push_back(s);
  } else if (name == "cyclic") {  // eps_1 cycles 0 -> +a -> -a -> ... -> 0 at constant sigma_3
    path.geometry = o.cyclic_geometry;
    const char* lateral = o.cyclic_geometry == Geometry::biaxial ? "eps_2" : "sigma_2";
    std::vector<double> targets;
    for (int c = 0; c < o.cycles; ++c) {
      targets.push_back(o.amplitude);
      targets.push_back(-o.amplitude);
    }
    targets.push_back(0.0);
    for (std::size_t k = 0; k < targets.size(); ++k) {
      Step s;
      s.increments = k == 0 || k + 1 == targets.size() ? std::max(1, o.increments / 2) : o.increments;
      s.constraints = {make("eps_1", M::target, targets[k]), make(lateral, M::hold),
                       make("sigma_3", M::hold)};
      shear(s);
      path.steps.push_back(s);
    }
  } else {
    std::string allowed;
    for (const auto& n : preset_names()) allowed += (allowed.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown preset '" + name + "'; allowed: " + allowed);
  }
  return path;
}

}  // namespace microplast::driver
