#include "microplast/dem/scenario.hpp"

#include <cctype>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <unistd.h>

#include "microplast/dem/output.hpp"
#include "microplast/support/atomic_file.hpp"
#include "microplast/support/csv.hpp"
#include "microplast/support/error.hpp"
#include "microplast/support/format.hpp"
#include "microplast/support/json_keys.hpp"
#include "microplast/support/plot.hpp"

namespace microplast::dem {

using nlohmann::json;
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------
// parsing
// ---------------------------------------------------------------------------

namespace {

std::string fmt(double v) { return format_g(v); }

// A name that goes into file names, the time series' "# stages: 0=prep 1=shear" comment (space
// separated, '=' between number and name) and the checkpoint's '|'-separated signature: letters,
// digits and . _ + -, not starting with '.' (no hidden files, no "." or ".."), and not nan / inf.
bool is_plain_name(const std::string& n) {
  if (n.empty() || n.front() == '.') return false;
  // nor a word the CSV writer takes for a printed non-finite number ("# stages: 0=nan")
  if (!non_finite_token(n).empty()) return false;
  for (const char c : n)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '+' || c == '-')) return false;
  return true;
}

struct Reader {
  const std::string& file;
  void check_keys(const json& j, const std::string& where, const std::set<std::string>& allowed) const {
    if (!j.is_object()) throw InputError(file, where, "must be a JSON object");
    reject_unknown_keys(j, allowed, file, where);
  }
  double num(const json& j, const std::string& where, const std::string& key, double def, double lo,
             double hi, bool lo_open = false) const {
    if (!j.contains(key)) return def;
    const std::string f = where.empty() ? key : where + "." + key;
    if (!j[key].is_number()) throw InputError(file, f, "must be a number in " + range(lo, hi, lo_open));
    const double v = j[key].get<double>();
    if (!std::isfinite(v) || v < lo || v > hi || (lo_open && v <= lo))
      throw InputError(file, f, "value " + fmt(v) + " outside the allowed range " + range(lo, hi, lo_open));
    return v;
  }
  std::int64_t integer(const json& j, const std::string& where, const std::string& key, std::int64_t def,
                       std::int64_t lo, std::int64_t hi) const {
    if (!j.contains(key)) return def;
    const std::string f = where.empty() ? key : where + "." + key;
    const std::string allowed = "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    std::int64_t v = 0;
    if (j[key].is_number_integer()) {
      v = j[key].get<std::int64_t>();
    } else if (j[key].is_number_float()) {
      // a whole number written as a float ("max_steps": 4e6, as docs/dem.md writes the defaults):
      // accepted within the range; 4.5 is not an integer (until session 31 both were refused)
      const double d = j[key].get<double>();
      if (!std::isfinite(d) || d != std::floor(d)) throw InputError(file, f, allowed + " (got " + fmt(d) + ")");
      if (d < static_cast<double>(lo) || d > static_cast<double>(hi))
        throw InputError(file, f, "value " + fmt(d) + " outside the allowed range [" + std::to_string(lo) + ", " +
                                      std::to_string(hi) + "]");
      v = static_cast<std::int64_t>(d);
    } else {
      throw InputError(file, f, allowed);
    }
    if (v < lo || v > hi)
      throw InputError(file, f, "value " + std::to_string(v) + " outside the allowed range [" +
                                    std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }
  bool boolean(const json& j, const std::string& where, const std::string& key, bool def) const {
    if (!j.contains(key)) return def;
    if (!j[key].is_boolean()) throw InputError(file, where + "." + key, "must be true or false");
    return j[key].get<bool>();
  }
  std::string str(const json& j, const std::string& where, const std::string& key, const std::string& def,
                  const std::vector<std::string>& allowed = {}) const {
    if (!j.contains(key)) return def;
    const std::string f = where.empty() ? key : where + "." + key;
    if (!j[key].is_string()) throw InputError(file, f, "must be a string");
    const auto v = j[key].get<std::string>();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) {
          if (!list.empty()) list += ", ";
          list += a;
        }
      throw InputError(file, f, "'" + v + "' is not one of: " + list);
    }
    return v;
  }
  static std::string range(double lo, double hi, bool lo_open) {
    return std::string(lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + "]";
  }
};

}  // namespace

Scenario parse_scenario(const json& j, const std::string& file) {
  Reader r{file};
  Scenario s;
  s.file = file;
  r.check_keys(j, "", {"name", "specimen", "material", "numerics", "output", "stages", "description"});
  s.name = r.str(j, "", "name", "dem");
  // free text, not used by the run, but a string (until session 37 any JSON value passed)
  r.str(j, "", "description", "");
  if (!is_plain_name(s.name))
    throw InputError(file, "name", "must be a non-empty file-name stem of letters, digits and . _ + - (got '" + s.name + "')");
  const json empty = json::object();
  {
    const json& sp = j.contains("specimen") ? j["specimen"] : empty;
    r.check_keys(sp, "specimen", {"packing", "n_particles", "d_small", "d_large", "small_to_large_area", "width",
                                  "height", "generation_solid_fraction", "seed", "boundary"});
    s.packing = r.str(sp, "specimen", "packing", "");
    auto& g = s.generation;
    g.n_particles = r.integer(sp, "specimen", "n_particles", 5651, kMinParticles, kMaxParticles);
    g.d_small = r.num(sp, "specimen", "d_small", 0.005, 0, 1, true);
    g.d_large = r.num(sp, "specimen", "d_large", 0.009, 0, 1, true);
    if (g.d_large < g.d_small) throw InputError(file, "specimen.d_large", "must be >= specimen.d_small");
    g.small_to_large_area = r.num(sp, "specimen", "small_to_large_area", 1.5, 0, 1e6, true);
    g.width = r.num(sp, "specimen", "width", 0.53, 0, 1e3, true);
    g.height = r.num(sp, "specimen", "height", 0.36, 0, 1e3, true);
    g.solid_fraction = r.num(sp, "specimen", "generation_solid_fraction", 0.45, 0.01, 0.5);
    g.seed = static_cast<std::uint64_t>(r.integer(sp, "specimen", "seed", 1, 0, kMaxSeed));
    if (sp.contains("boundary")) {
      s.boundary = r.str(sp, "specimen", "boundary", "walls", {"walls", "periodic"}) == "walls" ? Boundary::walls : Boundary::periodic;
      s.boundary_given = true;
    }
  }
  {
    const json& m = j.contains("material") ? j["material"] : empty;
    r.check_keys(m, "material", {"k_n", "k_s", "eta_n", "eta_s", "friction_angle_deg", "wall_friction_angle_deg",
                                 "density", "damping", "damping_scale", "damping_reference"});
    auto& mat = s.material;
    mat.contact.k_n = r.num(m, "material", "k_n", 9.0e9, 0, 1e15, true);
    mat.contact.k_s = r.num(m, "material", "k_s", 3.0e8, 0, 1e15, true);
    mat.eta_n = r.num(m, "material", "eta_n", 7.9e4, 0, 1e12);
    mat.eta_s = r.num(m, "material", "eta_s", 1.4e4, 0, 1e12);
    s.friction_angle_deg = r.num(m, "material", "friction_angle_deg", 16.0, 0, 89);
    s.wall_friction_angle_deg = r.num(m, "material", "wall_friction_angle_deg", 0.0, 0, 89);
    mat.density = r.num(m, "material", "density", 2700, 0, 1e6, true);
    mat.scheme = r.str(m, "material", "damping", "implicit", {"implicit", "explicit"}) == "implicit"
                     ? DampingScheme::implicit : DampingScheme::explicit_;
    mat.damping_scale = r.num(m, "material", "damping_scale", 1.0, 0, 100);
    mat.reference = r.str(m, "material", "damping_reference", "absolute", {"absolute", "mass_proportional"}) == "absolute"
                        ? DampingReference::absolute : DampingReference::mass_proportional;
    mat.contact.friction = std::tan(s.friction_angle_deg * std::numbers::pi / 180.0);
    mat.wall_friction = std::tan(s.wall_friction_angle_deg * std::numbers::pi / 180.0);
  }
  {
    const json& n = j.contains("numerics") ? j["numerics"] : empty;
    r.check_keys(n, "numerics", {"dt_factor", "dt", "skin_factor", "threads", "servo_gain", "servo_feedforward",
                                 "shear_start_ramp", "servo_max_strain", "stability_contacts", "checkpoint_interval"});
    s.dt_factor = r.num(n, "numerics", "dt_factor", 0.1, 0, 10, true);
    s.dt = r.num(n, "numerics", "dt", 0.0, 0, 1);
    s.skin_factor = r.num(n, "numerics", "skin_factor", 0.15, 0.01, 2);
    s.threads = static_cast<int>(r.integer(n, "numerics", "threads", 1, 1, 64));
    s.servo_gain = r.num(n, "numerics", "servo_gain", 1.0, 0, 100, true);
    s.servo_feedforward = r.boolean(n, "numerics", "servo_feedforward", true);
    s.shear_start_ramp = r.num(n, "numerics", "shear_start_ramp", 10.0, 0, 1000);
    s.servo_max_strain = r.num(n, "numerics", "servo_max_strain", 3e-5, 0, 1);
    s.stability_contacts = static_cast<int>(r.integer(n, "numerics", "stability_contacts", 4, 1, 12));
    s.checkpoint_interval = r.integer(n, "numerics", "checkpoint_interval", 200000, 0, std::int64_t{1} << 40);
  }
  {
    const json& o = j.contains("output") ? j["output"] : empty;
    r.check_keys(o, "output", {"directory", "vtu", "figures", "progress"});
    s.output_directory = r.str(o, "output", "directory", "dem_out");
    if (s.output_directory.empty())
      throw InputError(file, "output.directory", "must be a directory path, not empty (omit it for dem_out)");
    s.vtu = r.boolean(o, "output", "vtu", true);
    s.figures = r.boolean(o, "output", "figures", true);
    s.progress = r.boolean(o, "output", "progress", true);
  }
  if (!j.contains("stages") || !j["stages"].is_array() || j["stages"].empty())
    throw InputError(file, "stages", "must be a non-empty array of stage objects");
  std::set<std::string> names;
  for (std::size_t k = 0; k < j["stages"].size(); ++k) {
    const json& st = j["stages"][k];
    const std::string w = "stages[" + std::to_string(k) + "]";
    StageSpec g;
    if (!st.is_object()) throw InputError(file, w, "must be an object");
    static const std::set<std::string> isotropic_keys = {
        "type", "name", "p", "max_inertial_number", "stress_tolerance", "unbalanced_tolerance",
        "min_steps", "max_steps", "snapshot", "friction_angle_deg", "wall_friction_angle_deg",
        "reset_strain", "output_interval", "servo_gain", "wall_speed", "approach_wall_speed",
        "approach_void_ratio", "max_wall_speed"};
    static const std::set<std::string> shear_keys = {
        "type", "name", "control", "p", "sigma_3", "axial_strain", "inertial_number", "strain_rate",
        "snapshot_interval", "snapshot_strains", "snapshot_stress_ratios", "snapshot_start",
        "snapshot_peak", "peak_window", "max_inertial_number", "servo_gain",
        "friction_angle_deg", "wall_friction_angle_deg", "reset_strain", "output_interval"};
    g.type = r.str(st, w, "type", "", {"isotropic", "shear"});
    if (g.type.empty()) {
      // a misspelt 'type' is named as the unknown key it is, not only as 'type' missing
      std::set<std::string> any = isotropic_keys;
      any.insert(shear_keys.begin(), shear_keys.end());
      r.check_keys(st, w, any);
      throw InputError(file, w + ".type", "missing; one of: isotropic, shear");
    }
    r.check_keys(st, w, g.type == "isotropic" ? isotropic_keys : shear_keys);
    g.name = r.str(st, w, "name", g.type + std::to_string(k));
    if (!is_plain_name(g.name) || !names.insert(g.name).second)
      throw InputError(file, w + ".name",
                       "must be unique, non-empty and of letters, digits and . _ + - (got '" + g.name +
                           "'; it names the output files and the time series' '# stages: k=name' comment)");
    g.p = r.num(st, w, "p", 5.0e3, 0, 1e9, true);
    g.max_inertial_number = r.num(st, w, "max_inertial_number", g.type == "isotropic" ? 1e-3 : 1e-2, 0, 1, true);
    g.wall_speed = r.num(st, w, "wall_speed", 0.0, 0, 100);
    g.approach_wall_speed = r.num(st, w, "approach_wall_speed", 0.0, 0, 100);
    g.approach_void_ratio = r.num(st, w, "approach_void_ratio", 0.35, 0, 10, true);
    g.max_wall_speed = r.num(st, w, "max_wall_speed", 0.0, 0, 100);
    g.stress_tolerance = r.num(st, w, "stress_tolerance", 0.01, 0, 1, true);
    g.unbalanced_tolerance = r.num(st, w, "unbalanced_tolerance", 5e-3, 0, 1, true);
    g.max_steps = r.integer(st, w, "max_steps", 4000000, 1, kMaxStageSteps);
    // a hold ends at max_steps whatever min_steps says: a given min_steps above max_steps is an
    // error, the default 2000 is capped at a smaller max_steps (the stage ran to max_steps with
    // either, so no run changes)
    g.min_steps = r.integer(st, w, "min_steps", std::min<std::int64_t>(2000, g.max_steps), 0, kMaxStageSteps);
    if (g.min_steps > g.max_steps)
      throw InputError(file, w + ".min_steps",
                       "value " + std::to_string(g.min_steps) + " exceeds " + w + ".max_steps = " +
                           std::to_string(g.max_steps) + (st.contains("max_steps") ? "" : " (the default)") +
                           "; allowed: min_steps <= max_steps");
    g.snapshot = r.boolean(st, w, "snapshot", false);
    g.control = r.str(st, w, "control", "constant_p", {"constant_p", "constant_sigma3"});
    g.sigma_3 = r.num(st, w, "sigma_3", 0.0, 0, 1e9);
    g.axial_strain = r.num(st, w, "axial_strain", 0.10, 0, 0.6, true);
    g.inertial_number = r.num(st, w, "inertial_number", 1e-3, 0, 1, true);
    g.strain_rate = r.num(st, w, "strain_rate", 0.0, 0, 1e4);
    g.snapshot_interval = r.num(st, w, "snapshot_interval", 0.01, 0, 1);
    auto num_list = [&](const std::string& key, double lo, double hi) {
      std::vector<double> v;
      if (!st.contains(key)) return v;
      const std::string f = w + "." + key;
      if (!st[key].is_array()) throw InputError(file, f, "must be an array of increasing numbers in (" + fmt(lo) + ", " + fmt(hi) + "]");
      for (std::size_t q = 0; q < st[key].size(); ++q) {
        const json& x = st[key][q];
        const std::string fq = f + "[" + std::to_string(q) + "]";
        if (!x.is_number()) throw InputError(file, fq, "must be a number in (" + fmt(lo) + ", " + fmt(hi) + "]");
        const double d = x.get<double>();
        if (!std::isfinite(d) || d <= lo || d > hi)
          throw InputError(file, fq, "value " + fmt(d) + " outside the allowed range (" + fmt(lo) + ", " + fmt(hi) + "]");
        if (!v.empty() && d <= v.back()) throw InputError(file, fq, "values must be strictly increasing");
        v.push_back(d);
      }
      return v;
    };
    g.snapshot_strains = num_list("snapshot_strains", 0, 0.6);
    g.snapshot_stress_ratios = num_list("snapshot_stress_ratios", 0, 2);
    g.snapshot_start = r.boolean(st, w, "snapshot_start", true);
    g.snapshot_peak = r.boolean(st, w, "snapshot_peak", true);
    g.peak_window = r.num(st, w, "peak_window", 0.005, 0, 0.1);
    if (st.contains("friction_angle_deg")) g.friction_angle_deg = r.num(st, w, "friction_angle_deg", 16, 0, 89);
    if (st.contains("wall_friction_angle_deg"))
      g.wall_friction_angle_deg = r.num(st, w, "wall_friction_angle_deg", 0, 0, 89);
    if (st.contains("servo_gain")) g.servo_gain = r.num(st, w, "servo_gain", 1, 0, 100, true);
    g.reset_strain = r.boolean(st, w, "reset_strain", g.type == "shear");
    g.output_interval = r.integer(st, w, "output_interval", 1000, 1, 100000000);
    if (g.type == "shear" && g.control == "constant_p" && !st.contains("p"))
      throw InputError(file, w + ".p", "constant_p shearing needs the mean stress p (Pa, > 0)");
    s.stages.push_back(g);
  }
  return s;
}

Scenario read_scenario(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "scenario", "cannot open the file");
  json j;
  try {
    in >> j;
  } catch (const json::parse_error& e) {
    throw InputError(path.string(), "scenario", std::string("not valid JSON: ") + e.what());
  } catch (const json::exception& e) {
    // e.g. a number beyond the range of a double ("p": 1e400, out_of_range.406): until session 31
    // the library's message alone, exit 1
    throw InputError(path.string(), "scenario", std::string("cannot be read: ") + e.what());
  }
  Scenario s;
  try {
    s = parse_scenario(j, path.string());
  } catch (const json::exception& e) {
    throw InputError(path.string(), "scenario", std::string("cannot be read: ") + e.what());
  }
  // a relative packing path is relative to the scenario file
  if (!s.packing.empty() && fs::path(s.packing).is_relative())
    s.packing = (path.parent_path() / s.packing).string();
  return s;
}

std::vector<std::string> preset_names() {
  return {"isotropic", "shear_p50", "shear_p100", "shear_p200", "shear_sigma3", "demo", "shear_p<kPa>",
          "isotropic_dense", "shear_p50_dense", "shear_p<kPa>_dense"};
}

namespace {
// Preparation of the presets (session 5; docs/dem.md, "Preparation that contracts"): the gas is
// compacted to p0 with disks and walls at 30 deg and the approach to jamming at 0.12 m/s (3x the
// session-4 default 3 I sqrt(p/rho) = 0.041 m/s), then Table 1's 16 deg and smooth walls are
// restored from the first hold on, where e0 is measured. Only the preparation differs from Table 1.
// The friction reset collapses part of the packing and the hold's servo re-jams it with a short
// excursion of the wall stress (row means up to 40 kPa at 1500 disks, 308 kPa at 5651 for a 5 kPa
// hold in session 5; 10.2 / 14.1 kPa since the loading-servo fix 3fa613a); capping that hold's walls
// at 0.12 m/s (field max_wall_speed, 0ef8afe) removed the excursion but, on the session-5 servo, let
// the 5651-disk packing creep from 0.228 to e0 0.2209, where it no longer contracts at p = 50 kPa
// (without the cap: e0 0.2242, +0.20 % then -1.06 %), so the hold is not capped (docs/dem.md,
// "Preparation that contracts"; session 6, 1500 disks on the fixed servo: the cap takes the hold
// from 10.2 to 4.94 kPa at the same e0, not rerun at 5651). 1500 disks, seed 1: e0 0.2381 (session-4 preparation at 16 deg: 0.2241), contraction
// +0.35 % then dilation to -0.71 % at p = 50 kPa; 5651 disks: see docs/dem.md.
constexpr double kPrepFrictionDeg = 30.0;
constexpr double kPrepWallFrictionDeg = 30.0;
constexpr double kPrepApproachSpeed = 0.12;  // m/s
constexpr double kWorkingFrictionDeg = 16.0;  // Table 1
constexpr double kPrepPressure = 5e3;  // Pa: the presets' preparation and its hold (iso_5kPa)
// a pressure in a stage name or a description: the kPa value as given, "50kPa", "7.5kPa" (until
// session 31 rounded to whole kPa: shear_p7.5 named its hold iso_8kPa and said "p = 8kPa")
std::string kpa(double p) { return format_g(p / 1000, 12) + "kPa"; }
json prep_stages(double p0) {
  json st = json::array();
  st.push_back({{"type", "isotropic"}, {"name", "prep"}, {"p", p0}, {"max_inertial_number", 1e-2},
                {"stress_tolerance", 0.01}, {"unbalanced_tolerance", 5e-3}, {"output_interval", 2000},
                {"friction_angle_deg", kPrepFrictionDeg}, {"wall_friction_angle_deg", kPrepWallFrictionDeg},
                {"approach_wall_speed", kPrepApproachSpeed}});
  st.push_back({{"type", "isotropic"}, {"name", "iso_" + kpa(p0)},
                {"p", p0}, {"reset_strain", true}, {"snapshot", true}, {"min_steps", 5000},
                {"unbalanced_tolerance", 2e-3}, {"output_interval", 1000},
                {"friction_angle_deg", kWorkingFrictionDeg}, {"wall_friction_angle_deg", 0.0}});
  return st;
}
json iso_stage(double p, const std::string& name, bool snap) {
  return {{"type", "isotropic"}, {"name", name}, {"p", p}, {"snapshot", snap}, {"min_steps", 5000},
          {"max_steps", 400000}, {"unbalanced_tolerance", 2e-3}, {"output_interval", 1000}};
}
json shear_stage(double p, const std::string& control, const std::string& name) {
  // Servo gain 3 in shearing: the lateral wall must follow dilatancy and the stress drops of
  // avalanches (1500 disks, p = 50 kPa, eps1 to 2 %: sd of p over the rows 11.5 kPa at gain 1,
  // 4.5 kPa at gain 3; docs/dem.md).
  // Snapshots for the microstructure analysis: early ones at q/p = 0.1, 0.2, 0.3 (eq. 8
  // from small q/p), every 0.5 % of eps1 up to 4 % (the peak region), then 5, 6, 8, 10 %
  // (the end snapshot), and the peak.
  // Axial rate at I = 7e-4 (session 15; 1e-3 until then): the time series reports the
  // inertial number of the faster axis, max(|eps1'|, |eps3'|), and while the specimen
  // dilates the lateral wall moves faster than the platens - in the 5651-disk set s10
  // (axial I = 1e-3) the rows reached 1.32e-3, 64 % of them above 1e-3. At 7e-4 the
  // reported value stays below 1e-3 throughout (docs/dem.md, "Shear rate of the presets").
  json s = {{"type", "shear"}, {"name", name}, {"control", control}, {"axial_strain", 0.10},
            {"inertial_number", 7e-4}, {"output_interval", 1000}, {"servo_gain", 3.0},
            {"snapshot_stress_ratios", {0.1, 0.2, 0.3}},
            {"snapshot_strains", {0.0025, 0.005, 0.01, 0.015, 0.02, 0.025, 0.03, 0.035, 0.04, 0.05, 0.06, 0.08}}};
  if (control == "constant_p") s["p"] = p;
  else s["sigma_3"] = p;
  return s;
}
}  // namespace

json preset_json(const std::string& name) {
  // "<preset>_dense": the same stages after a frictionless preparation (docs/dem.md,
  // "Preparation"): the gas is compacted at phi_mu = 0 (walls smooth) for at most 600k steps
  // (a frictionless packing does not settle at 5 kPa: sliding contacts have no tangential
  // dashpot), then the working friction of Table 1 (16 deg) is restored from the first hold
  // on. 1500 disks: e0 = 0.193 at 5 kPa, peak sigma1/sigma3 at p = 50 kPa 2.20 (walls, 0.5 %
  // window) at eps1 = 0.8 %, dilation from the start (no contraction).
  const std::string dense = "_dense";
  if (name.size() > dense.size() && name.compare(name.size() - dense.size(), dense.size(), dense) == 0 &&
      (name.rfind("shear_", 0) == 0 || name.rfind("isotropic", 0) == 0)) {
    json j = preset_json(name.substr(0, name.size() - dense.size()));
    j["name"] = name;
    j["output"]["directory"] = "dem_" + name;
    j["description"] = j["description"].get<std::string>() +
                       "; dense preparation: compaction at friction 0 (at most 600k steps), 16 deg from the first hold on";
    j["stages"][0]["friction_angle_deg"] = 0.0;
    j["stages"][0]["wall_friction_angle_deg"] = 0.0;
    j["stages"][0].erase("approach_wall_speed");  // the session-4 default approach, as before session 5
    j["stages"][0]["max_steps"] = 600000;
    j["stages"][1]["friction_angle_deg"] = 16.0;
    j["stages"][1]["wall_friction_angle_deg"] = 0.0;
    return j;
  }
  json j;
  j["name"] = name;
  j["specimen"] = {{"n_particles", 5651}, {"seed", 1}, {"boundary", "walls"}};
  j["material"] = json::object();
  j["numerics"] = {{"dt_factor", 0.1}, {"threads", 1}};
  j["output"] = {{"directory", "dem_" + name}};
  json st = prep_stages(kPrepPressure);
  double shear_p = 0;
  if (name.rfind("shear_p", 0) == 0) {
    try {
      std::size_t used = 0;
      shear_p = std::stod(name.substr(7), &used) * 1e3;
      if (used != name.size() - 7 || !(shear_p >= kPrepPressure && shear_p <= 1e7)) shear_p = 0;
    } catch (const std::exception&) {
      shear_p = 0;
    }
  }
  if (name == "isotropic") {
    j["description"] = "Isotropic compression 5 kPa -> 1 MPa (paper Fig. 2) with holds, snapshots and unload-reload cycles";
    const double ps[] = {10e3, 20e3, 50e3, 100e3, 200e3, 400e3, 700e3, 1000e3};
    for (double p : ps) {
      st.push_back(iso_stage(p, "iso_" + kpa(p), true));
      if (p == 100e3 || p == 400e3 || p == 1000e3) {  // unload-reload cycle to p/2
        st.push_back(iso_stage(0.5 * p, "unload_" + kpa(p) + "_to_" + kpa(0.5 * p), true));
        st.push_back(iso_stage(p, "reload_" + kpa(p), false));
      }
    }
  } else if (shear_p > 0 || name == "shear_sigma3") {
    const double p = shear_p > 0 ? shear_p : 50e3;
    j["description"] = shear_p > 0 ? "Constant p = " + kpa(p) + " shearing to eps1 = 10 %" +
                                         (p == 50e3 ? " (paper Fig. 3)" : "")
                                   : "Constant sigma3 = 50 kPa shearing to eps1 = 10 %";
    for (double q : {20e3, 50e3, 100e3, 200e3, 400e3, 1000e3})
      if (q < p) st.push_back(iso_stage(q, "iso_" + kpa(q), false));
    // the hold at p, unless the preparation's own hold (iso_5kPa, with its snapshot) is already at p:
    // shear_p5 (until session 31 a second stage iso_5kPa, refused as a duplicate name)
    if (p != kPrepPressure) st.push_back(iso_stage(p, "iso_" + kpa(p), true));
    st.push_back(shear_stage(p, shear_p > 0 ? "constant_p" : "constant_sigma3", "shear"));
  } else if (name == "demo") {
    j["description"] = "Quick demo: 300 disks, isotropic 5 -> 50 kPa, constant-p shearing to 4 %";
    j["specimen"]["n_particles"] = 300;
    st.push_back(iso_stage(50e3, "iso_50kPa", true));
    json sh = shear_stage(50e3, "constant_p", "shear");
    sh["axial_strain"] = 0.04;
    // the snapshots up to the stage's 4 % (the shear presets' list goes to 8 %; until session 31 the
    // demo kept it, and 5, 6 and 8 % were never written)
    json strains = json::array();
    for (const auto& e : sh["snapshot_strains"])
      if (e.get<double>() <= 0.04) strains.push_back(e);
    sh["snapshot_strains"] = strains;
    sh["inertial_number"] = 2e-3;
    sh["output_interval"] = 500;
    st.push_back(sh);
  } else {
    std::string list;
    for (const auto& n : preset_names()) {
      if (!list.empty()) list += ", ";
      list += n;
    }
    throw InputError("command line", "preset", "unknown preset '" + name + "'; one of: " + list);
  }
  j["stages"] = st;
  return j;
}

// ---------------------------------------------------------------------------
// runner
// ---------------------------------------------------------------------------

const std::vector<std::string>& timeseries_columns() {
  static const std::vector<std::string> c = {
      "t", "eps_1", "eps_3", "eps_v", "sigma_1", "sigma_3", "p", "q", "stress_ratio", "e",
      "sigma_1_contact", "sigma_3_contact", "p_contact", "q_contact", "coordination", "coordination_nonrattler",
      "contacts", "sliding_fraction", "unbalanced_force_ratio", "inertial_number",
      // extras
      "step", "stage", "sigma_xy_contact", "kinetic_energy", "friction_angle_deg", "width", "height",
      "sigma_1_inst", "sigma_3_inst", "average_samples"};
  return c;
}

Runner::Runner(Scenario sc) : sc_(std::move(sc)) {
  for (const auto& s : sc_.stages) stage_names_.push_back(s.name);
}

fs::path Runner::path(const std::string& suffix) const {
  return fs::path(sc_.output_directory) / (sc_.name + suffix);
}

void Runner::setup_specimen() {
  Packing p;
  if (!sc_.packing.empty()) {
    // a packing that cannot be opened: named with the field or option that gave it (until session
    // 31 "<packing>: field 'packing': cannot open the file", which named neither)
    if (!std::ifstream(sc_.packing))
      throw InputError(sc_.packing_file.empty() ? sc_.file : sc_.packing_file, sc_.packing_field,
                       "cannot open the packing file '" + sc_.packing + "'" +
                           (fs::exists(sc_.packing) ? "" : " (no such file)"));
    // the run's boundary: specimen.boundary (--boundary), else the file's, else walls
    p = read_packing(sc_.packing, {sc_.boundary_given ? std::optional<Boundary>(sc_.boundary) : std::nullopt,
                                   Boundary::walls});
  } else {
    p = generate_specimen(sc_.generation, sc_.file);
  }
  const Boundary b = sc_.boundary_given ? sc_.boundary : p.boundary;  // (a generated specimen: walls)
  double rmin = 1e300, rmax = 0;
  for (double r : p.r) { rmin = std::min(rmin, r); rmax = std::max(rmax, r); }
  Material mat = sc_.material;
  const double dtc = critical_time_step(mat, rmin);
  dt_ = sc_.dt > 0 ? sc_.dt : sc_.dt_factor * dtc;
  const auto lim = stability_limit(mat, rmin, rmax, sc_.stability_contacts);
  if (dt_ > lim.dt_max) {
    std::ostringstream msg;
    msg << "time step " << dt_ << " s (= " << dt_ / dtc << " x dt_c, dt_c = 2 sqrt(m/k_n) = " << dtc
        << " s) exceeds the stability limit " << lim.dt_max << " s of the "
        << (mat.scheme == DampingScheme::implicit ? "implicit" : "explicit") << " dashpot scheme (set by the "
        << lim.governing << "); allowed: dt <= " << lim.dt_max << " s";
    throw InputError(sc_.file, sc_.dt > 0 ? "numerics.dt" : "numerics.dt_factor", msg.str());
  }
  const double skin = sc_.skin_factor * 2 * rmin;
  sim_.init(p.x, p.y, p.r, p.box, b, mat, dt_, skin, sc_.threads);
  st_ = State{};
  st_.h_ref = sim_.box().ly();
  st_.w_ref = sim_.box().lx();
  rows_.clear();
  elgp_.clear();
}

namespace {
// the stress a stage's control holds as the file gives it: a constant-sigma3 shear stage's sigma_3 (0: taken from
// the state when the stage begins), else its p; and that field's name
bool holds_sigma3(const StageSpec& g) { return g.type == "shear" && g.control == "constant_sigma3"; }
double given_stage_stress(const StageSpec& g) { return holds_sigma3(g) ? g.sigma_3 : g.p; }
const char* stage_stress_field(const StageSpec& g) { return holds_sigma3(g) ? "sigma_3" : "p"; }

// a shear stage's axial strain rate: its strain_rate, else from its inertial number
// I = rate d sqrt(rho / p) at the mean stress p_ref (floored at 1 Pa)
double shear_strain_rate(const StageSpec& g, double p_ref, double mean_diameter, double density) {
  return g.strain_rate > 0 ? g.strain_rate : g.inertial_number / (mean_diameter * std::sqrt(density / std::max(p_ref, 1.0)));
}
}  // namespace

void Runner::begin_stage() {
  const StageSpec& g = sc_.stages[static_cast<std::size_t>(st_.stage)];
  if (g.friction_angle_deg) sim_.set_friction(std::tan(*g.friction_angle_deg * std::numbers::pi / 180.0));
  if (g.wall_friction_angle_deg)
    sim_.set_wall_friction(std::tan(*g.wall_friction_angle_deg * std::numbers::pi / 180.0));
  if (g.reset_strain) {
    st_.h_ref = sim_.box().ly();
    st_.w_ref = sim_.box().lx();
    st_.last_e1 = 0;
    st_.last_e3 = 0;
  }
  st_.h_stage = sim_.box().ly();
  st_.w_stage = sim_.box().lx();
  st_.stage_steps = 0;
  st_.hold_ok = 0;
  st_.ix = 0;
  st_.iy = 0;
  st_.crossed = 0;
  st_.best_ratio = 0;
  st_.last_peak_check = -1;
  st_.next_snapshot = g.snapshot_interval;
  st_.next_strain_idx = 0;
  st_.next_qp_idx = 0;
  // a stage that starts without a contact network (Z < 1) compacts a gas: wall-speed caps apply
  st_.compaction = 2.0 * static_cast<double>(sim_.measures().contacts) / static_cast<double>(sim_.size()) < 1.0 ? 0 : 2;
  if (g.type == "shear") {
    const double p_ref = given_stage_stress(g) > 0 ? given_stage_stress(g) : sim_.sigma_xx();
    st_.sigma3_target = holds_sigma3(g) ? p_ref : 0.0;
    st_.strain_rate = shear_strain_rate(g, p_ref, sim_.mean_diameter(), sc_.material.density);
    // (run() checked the stages whose mean stress the file gives; this one may take sigma_3 from the state)
    check_shear_stage_length(static_cast<std::size_t>(st_.stage), st_.strain_rate, p_ref);
    if (g.snapshot_start) write_snapshot("start");
    // the disks start with the affine velocity field of the stage's strain rates (constant p:
    // isochoric, see control_step), so the platens do not hit a specimen at rest; with a start
    // ramp (shear_start_ramp > 0) the field grows with the ramp instead (control_step)
    if (sc_.servo_feedforward && !(sc_.shear_start_ramp > 0))
      sim_.add_affine_velocity(g.control == "constant_p" ? st_.strain_rate : 0.0, -st_.strain_rate);
    // a log line, not progress: printed with --no-progress / output.progress false too (until
    // session 26 it was not); on a terminal it starts a new line after the progress line
    const double t_c = crossing_time();
    std::cerr << (sc_.progress && isatty(2) ? "\n" : "") << "microplast-dem: shear stage '" << g.name << "': strain rate "
              << format_g(st_.strain_rate) << " 1/s, crossing time " << format_g(t_c) << " s (" << format_g(t_c / dt_)
              << " steps), start ramp " << format_g(sc_.shear_start_ramp * t_c / dt_) << " steps\n";
  }
  st_.stage_started = 1;
}

void Runner::check_shear_stage_length(std::size_t k, double strain_rate, double p_ref) const {
  const StageSpec& g = sc_.stages[k];
  const double cap = static_cast<double>(kMaxStageSteps);
  const double steps = g.axial_strain / (strain_rate * dt_);
  if (steps <= cap) return;
  double r_min = 1e300;
  for (const auto& q : sim_.particles()) r_min = std::min(r_min, q.r);
  const double dtc = critical_time_step(sc_.material, r_min);
  const std::string w = "stages[" + std::to_string(k) + "]";
  std::ostringstream msg;
  msg << "shear stage '" << g.name << "' would need " << format_g(steps) << " steps to reach its axial_strain "
      << format_g(g.axial_strain) << " at the strain rate " << format_g(strain_rate) << " 1/s";
  if (!(g.strain_rate > 0))
    msg << " (inertial_number " << format_g(g.inertial_number) << " at " << stage_stress_field(g)
        << " = " << format_g(std::max(p_ref, 1.0)) << " Pa, mean diameter " << format_g(sim_.mean_diameter()) << " m)";
  msg << " and the time step " << format_g(dt_) << " s (" << format_g(dt_ / dtc) << " dt_c): more than 2^40 = "
      << format_g(cap) << " steps, the most any stage may take; allowed: ";
  std::string field;
  if (g.axial_strain / (strain_rate * 0.1 * dtc) > cap) {
    // too slow even at the default time step: the rate is what makes the stage endless
    const double rate_min = g.axial_strain / (cap * dt_);
    if (g.strain_rate > 0) {
      field = w + ".strain_rate";
      msg << "strain_rate >= " << format_g(rate_min) << " 1/s at this time step";
    } else {
      field = w + ".inertial_number";
      msg << "inertial_number >= "
          << format_g(rate_min * sim_.mean_diameter() * std::sqrt(sc_.material.density / std::max(p_ref, 1.0)))
          << " at this time step";
    }
  } else {
    const double dt_min = g.axial_strain / (cap * strain_rate);
    field = sc_.dt > 0 ? "numerics.dt" : "numerics.dt_factor";
    if (sc_.dt > 0)
      msg << "dt >= " << format_g(dt_min) << " s at this strain rate";
    else
      msg << "dt_factor >= " << format_g(dt_min / dtc) << " at this strain rate (the default is 0.1)";
  }
  throw InputError(sc_.file, field, msg.str());
}

double Runner::crossing_time() const {
  // crossing time of a contact-stiffness wave over the specimen: max(lx, ly) / (d sqrt(k_n / m))
  const double m_mean = sc_.material.density * sim_.solid_area() / static_cast<double>(sim_.size());
  return std::max(sim_.box().lx(), sim_.box().ly()) / (sim_.mean_diameter() * std::sqrt(sc_.material.contact.k_n / m_mean));
}

double Runner::start_ramp(double t_stage, double t_c) const {
  if (!(sc_.shear_start_ramp > 0)) return 1.0;
  return std::clamp(t_stage / (sc_.shear_start_ramp * t_c), 0.0, 1.0);
}

void Runner::control_step(std::int64_t interval_step) {
  const StageSpec& g = sc_.stages[static_cast<std::size_t>(st_.stage)];
  const Measures& m = sim_.measures();
  const double rho = sc_.material.density, d = sim_.mean_diameter();
  const double lx = sim_.box().lx(), ly = sim_.box().ly();
  // Low-pass filtered stresses (time constant = crossing time of a contact-stiffness
  // wave over the specimen): single disk-wall impacts do not steer the walls.
  const double n = static_cast<double>(sim_.size());
  const double tau_f = crossing_time();
  const double a = std::min(1.0, dt_ / tau_f);
  st_.sxx_f += a * (sim_.sigma_xx() - st_.sxx_f);
  st_.syy_f += a * (sim_.sigma_yy() - st_.syy_f);
  const double sxx = st_.sxx_f, syy = st_.syy_f;
  const double z = 2.0 * static_cast<double>(m.contacts) / n;
  const bool network = z >= 1.0;
  // Stress servo, per axis, a PI controller on the filtered stress:
  //   strain rate = (sigma - target)/(K T) + integral,  d(integral)/dt = (sigma - target)/(K T T_i)
  // K = affine stiffness of the contact network along the axis, (1/A) sum k_n l^2 n^4
  // (measured at each output row; it overestimates the modulus, which keeps the loop
  // stable), T = crossing time of an elastic wave over the specimen / servo_gain,
  // T_i = 4 T. Rates are capped by the inertial-number rate (anti-windup on the integral).
  // Without a contact network (z < 1: the generated gas) the box shrinks at the cap.
  auto servo = [&](bool xaxis, double sigma, double target, double cap_rate) {
    const double L = xaxis ? lx : ly;
    const double k = xaxis ? m.stiff_xx : m.stiff_yy;
    double& integ = xaxis ? st_.ix : st_.iy;
    if (!network || !(k > 0)) {
      integ = 0;
      // A periodic cell once the approach has begun (or a stage that began on a network): the rate
      // in proportion to the filtered stress's relative error, capped. The cell strains every
      // contact at once (the affine map), so a packing at jamming opens all of them under a
      // dilation of about p / k_n (1e-6 at 5 kPa); the gas law's full cap rate of either sign then
      // drove a limit cycle of about cap x filter lag (5e-5 of strain at 200 disks), the row's last
      // step found Z between 0 and 0.3 and the preparation never settled (until session 31: 4M
      // steps, e 0.193; with the momentum fix of Simulation::step the demo's preparation on 200
      // disks ends at step 554000, e 0.2275, Z 2.46). In the gas (sigma ~ 0) the rate is the cap,
      // as before; walls unchanged.
      if (sim_.boundary() == Boundary::periodic && st_.compaction >= 1)
        return std::clamp((sigma - target) / target, -1.0, 1.0) * cap_rate * L;
      return (sigma > target ? cap_rate : -cap_rate) * L;
    }
    const double rho_bulk = rho * sim_.solid_area() / (lx * ly);
    double T = std::max(lx, ly) / std::sqrt(k / rho_bulk) / g.servo_gain.value_or(sc_.servo_gain);
    // shearing: at most servo_max_strain of axial strain per servo time. T grows with the box
    // while the strain rate of a fixed inertial number does not, so without the cap the strain
    // over which the servo corrects grows with the specimen (the start-of-shearing dip, docs/dem.md)
    if (g.type == "shear" && sc_.servo_max_strain > 0 && st_.strain_rate > 0)
      T = std::min(T, sc_.servo_max_strain / st_.strain_rate);
    const double p_term = (sigma - target) / (k * T);
    // approach of a compaction: the integral, preloaded with the compaction rate, is dropped as
    // soon as the stress passes the target (else the walls keep compressing a jammed packing
    // while it unwinds: 500 disks, 5 kPa, p rose to 18 kPa after jamming at 7 kPa)
    // (also in a stage with max_wall_speed: the hold after the preparation's friction is reset)
    if ((st_.compaction == 1 || g.max_wall_speed > 0) && sigma > target && integ < 0) integ = 0;
    // loading or unloading step on a contact network: the integral wound up over the step's ramp
    // (it carries the ramp's strain rate) is dropped once per axis, when the stress first passes
    // the target; from then on the PI holds the target (its integral takes up creep). Without
    // this the walls kept straining while the integral unwound over T_i = 4 T: 1500 disks, seed 1,
    // isotropic preset, loading steps 13-17 % above their targets and unloading steps 37-40 % below
    // (50 -> 31.7 kPa); with it 2-5 % and 11-13 % (docs/dem.md, "Loading-step overshoot").
    const int bit = xaxis ? 1 : 2;
    if (g.type == "isotropic" && st_.compaction == 2 && !(st_.crossed & bit) && (sigma - target) * integ < 0) {
      integ = 0;
      st_.crossed |= bit;
    }
    integ = std::clamp(integ + p_term * dt_ / (4 * T), -cap_rate, cap_rate);
    return std::clamp(p_term + integ, -cap_rate, cap_rate) * L;
  };
  auto cap_of = [&](double I, double p) { return I * std::sqrt(std::max(p, 1.0) / rho) / d; };
  if (g.type == "isotropic") {
    const double pm = std::max(g.p, 0.5 * (sxx + syy));
    // Compaction of a loose specimen (docs/dem.md, "Preparation: wall law"). A strain-rate cap
    // alone moves the walls at a speed that grows with the box, and the impact of the moving
    // disks at jamming then grows with it (session 3: overshoot 68 / 57 / 167 / 1458 kPa at
    // 500 / 1500 / 5651 / 20000 disks for a 5 kPa target, limit cycle at 20000). So the speed of
    // each wall is capped in m/s, a particle-scale speed independent of the box:
    //   gas (e > approach_void_ratio): wall_speed, default 0.5 sqrt(p/rho) (the kinetic
    //     pressure of the gas on the walls, ~ rho phi v^2, stays near a tenth of the target);
    //   approach (from the first e <= approach_void_ratio, default 0.35, to the end of the
    //     stage, also if the packing loosens again): approach_wall_speed, default 3 I sqrt(p/rho) with I =
    //     max_inertial_number (0.041 m/s for the preparation to 5 kPa at I = 1e-2), i.e. the wall
    //     moves against its first disk layer at three times the stage's inertial number. The
    //     approach costs steps in proportion to the box (5651 disks: 0.9M steps from e = 0.35);
    //     at 500 disks a 3x slower approach gave a looser specimen (e0 0.2388 at 0.0136 m/s
    //     against 0.2304 at 0.04 m/s, first version of this law; docs/dem.md).
    // A stage that starts on a contact network (every stage after the preparation) is not capped
    // in m/s: its rate is set by the inertial number alone.
    // The trigger is the void ratio, not the coordination: in a large box the walls sweep the gas
    // into dense layers, so Z >= 1 is reached long before jamming (20000 disks: at e = 0.65).
    if (st_.compaction == 0 && sim_.void_ratio() <= g.approach_void_ratio) st_.compaction = 1;
    const double u = std::sqrt(g.p / rho);
    double v_wall = st_.compaction == 0 ? (g.wall_speed > 0 ? g.wall_speed : 0.5 * u)
                  : st_.compaction == 1 ? (g.approach_wall_speed > 0 ? g.approach_wall_speed : 3 * g.max_inertial_number * u)
                                        : 0.0;
    // max_wall_speed: a cap in m/s for the whole stage, also on a contact network (tried on the hold
    // after the 30-deg preparation, where resetting the friction to 16 deg collapses part of the
    // packing and the servo re-jams it, at up to 308 kPa row mean at 5651 disks before 3fa613a,
    // 14.1 kPa since; not used by the presets, see prep_stages)
    if (g.max_wall_speed > 0) v_wall = v_wall > 0 ? std::min(v_wall, g.max_wall_speed) : g.max_wall_speed;
    // strain-rate cap of each axis: the inertial-number rate, and 2 v_wall / L (two walls per axis)
    const double cap_rate = cap_of(g.max_inertial_number, pm);
    const double cap_x = v_wall > 0 ? std::min(cap_rate, 2 * v_wall / lx) : cap_rate;
    const double cap_y = v_wall > 0 ? std::min(cap_rate, 2 * v_wall / ly) : cap_rate;
    // far below the target on both axes in a stage that began without a contact network (loose or
    // unjammed packing, where the affine stiffness grossly overestimates the modulus): compress at
    // the cap. Not on a network (st_.compaction == 2, every stage after the preparation): there the
    // cap rate (I = 1e-2) ran while the low-pass filtered stress lagged the stiff network and the
    // preloaded integral unwound over 4 T, so a 20 -> 50 kPa step reached 1.2 MPa at 5651 disks
    // (first row 705 kPa; session 5, docs/dem.md "Loading-step overshoot").
    if (st_.compaction != 2 && sxx < 0.5 * g.p && syy < 0.5 * g.p) {
      st_.ix = -cap_x;
      st_.iy = -cap_y;
      sim_.set_box_rates(-cap_x * lx, -cap_y * ly);
      return;
    }
    sim_.set_box_rates(servo(true, sxx, g.p, cap_x), servo(false, syy, g.p, cap_y));
  } else {
    const double target3 = g.control == "constant_p" ? std::max(2 * g.p - syy, 0.0) : st_.sigma3_target;
    const double cap = std::max(3 * st_.strain_rate, cap_of(g.max_inertial_number, std::max(0.5 * (sxx + syy), target3)));
    // constant p: feed-forward of the isochoric lateral rate. For any isotropic linear
    // elastic 2D response d(sigma1 + sigma3) = 2(lambda + mu)(d eps1 + d eps3), so
    // eps3_dot = -eps1_dot holds p without a servo error; the servo corrects the rest
    // (contraction, dilatancy). Without it the servo lags the stiff network and p jumps
    // to several times its target in the first 0.05 % of axial strain.
    // Start ramp (shear_start_ramp > 0): the axial rate (and the feed-forward and the disks' affine
    // velocities with it) rises linearly from 0 over shear_start_ramp crossing times, so the
    // specimen and the servo follow the start over several wave crossings (docs/dem.md)
    const double t_stage = static_cast<double>(st_.stage_steps + interval_step) * dt_;
    const double ramp = start_ramp(t_stage, tau_f);
    const double rate1 = ramp * st_.strain_rate;
    if (start_ramp_moves_disks(t_stage, tau_f)) {
      const double d_rate = (ramp - start_ramp(t_stage - dt_, tau_f)) * st_.strain_rate;
      if (d_rate > 0) sim_.add_affine_velocity(g.control == "constant_p" ? d_rate : 0.0, -d_rate);
    }
    const double ff = g.control == "constant_p" && sc_.servo_feedforward ? rate1 * lx : 0.0;
    sim_.set_box_rates(ff + servo(true, sxx, target3, cap), -rate1 * ly);
  }
}

void Runner::record_row() {
  // Stresses of the row: time averages over the steps of the row interval (one sample per
  // step), of the wall stresses and of the Love-Weber tensor (principal values of the mean
  // tensor); the instantaneous values of the last step follow in the extra columns.
  const Measures& m = sim_.measures();
  const Simulation::MeanStress ms = sim_.mean_stress();
  const bool walls = sim_.boundary() == Boundary::walls;
  const double s1 = walls ? ms.wall_yy : ms.lw_yy, s3 = walls ? ms.wall_xx : ms.lw_xx;
  const double p = 0.5 * (s1 + s3), q = s1 - s3;
  const double ratio = s3 > 1e-9 ? s1 / s3 : 0.0;
  const double c = 0.5 * (ms.lw_xx + ms.lw_yy);
  const double rr = std::sqrt(0.25 * (ms.lw_yy - ms.lw_xx) * (ms.lw_yy - ms.lw_xx) + ms.lw_xy * ms.lw_xy);
  const double s1c = ms.lw_yy >= ms.lw_xx ? c + rr : c - rr;
  const double s3c = ms.lw_yy >= ms.lw_xx ? c - rr : c + rr;
  const double e1 = (st_.h_ref - sim_.box().ly()) / st_.h_ref, e3 = (st_.w_ref - sim_.box().lx()) / st_.w_ref;
  const double n = static_cast<double>(sim_.size());
  const double z = 2.0 * static_cast<double>(m.contacts) / n;
  const double znr = m.nonrattlers > 0 ? static_cast<double>(m.nonrattler_contacts2) / static_cast<double>(m.nonrattlers) : 0.0;
  const double sf = m.contacts > 0 ? static_cast<double>(m.sliding) / static_cast<double>(m.contacts) : 0.0;
  const double ub = m.mean_contact_force > 0 ? m.mean_net_force / m.mean_contact_force : 1.0;
  const double t = sim_.time();
  double inertial = 0;
  if (t > st_.last_t && p > 0) {
    const double rate = std::max(std::fabs(e1 - st_.last_e1), std::fabs(e3 - st_.last_e3)) / (t - st_.last_t);
    inertial = rate * sim_.mean_diameter() * std::sqrt(sc_.material.density / p);
  }
  st_.last_t = t;
  st_.last_e1 = e1;
  st_.last_e3 = e3;
  rows_.push_back({t, e1, e3, e1 + e3, s1, s3, p, q, ratio, sim_.void_ratio(), s1c, s3c, 0.5 * (s1c + s3c), s1c - s3c,
                   z, znr, static_cast<double>(m.contacts), sf, ub, inertial,
                   static_cast<double>(sim_.steps_done()), static_cast<double>(st_.stage), ms.lw_xy, m.kinetic_energy,
                   std::atan(sim_.friction()) * 180.0 / std::numbers::pi, sim_.box().lx(), sim_.box().ly(),
                   sim_.sigma_yy(), sim_.sigma_xx(), static_cast<double>(ms.samples)});
  sim_.reset_stress_average();
}

std::string Runner::due_snapshot() {
  // Checked before every step of a shear stage: the step that follows is a diagnostic
  // one (contact forces stored) and the snapshot is written right after it.
  const StageSpec& g = sc_.stages[static_cast<std::size_t>(st_.stage)];
  char label[48];
  if (static_cast<std::size_t>(st_.next_qp_idx) < g.snapshot_stress_ratios.size()) {
    const double s1 = st_.syy_f, s3 = st_.sxx_f;  // the servo's low-pass filtered wall stresses
    const double qp = s1 + s3 > 0 ? 2 * (s1 - s3) / (s1 + s3) : 0.0;
    const double level = g.snapshot_stress_ratios[static_cast<std::size_t>(st_.next_qp_idx)];
    if (qp >= level) {
      ++st_.next_qp_idx;
      const double e1 = (st_.h_ref - sim_.box().ly()) / st_.h_ref;
      // named eps1_<strain>_qp<level> so that sorting the eps1_* snapshots by name sorts them by strain
      std::snprintf(label, sizeof label, "eps1_%.4f_qp%.2f", std::max(e1, 0.0), level);
      return label;
    }
  }
  const double eps_stage = (st_.h_stage - sim_.box().ly()) / st_.h_stage;
  if (!g.snapshot_strains.empty()) {
    if (static_cast<std::size_t>(st_.next_strain_idx) < g.snapshot_strains.size() &&
        eps_stage >= g.snapshot_strains[static_cast<std::size_t>(st_.next_strain_idx)] - 1e-12) {
      std::snprintf(label, sizeof label, "eps1_%.4f", g.snapshot_strains[static_cast<std::size_t>(st_.next_strain_idx)]);
      ++st_.next_strain_idx;
      return label;
    }
  } else if (g.snapshot_interval > 0 && eps_stage >= st_.next_snapshot - 1e-12) {
    std::snprintf(label, sizeof label, "eps1_%.3f", st_.next_snapshot);
    st_.next_snapshot += g.snapshot_interval;
    return label;
  }
  return "";
}

bool Runner::start_ramp_moves_disks(double t_stage, double t_c) const {
  // the shear stage's start ramp with the feed-forward: control_step adds the affine velocities
  // of the ramp's rate increments to the disks in the ramp's steps and the one after
  const StageSpec& g = sc_.stages[static_cast<std::size_t>(st_.stage)];
  return g.type != "isotropic" && sc_.shear_start_ramp > 0 && sc_.servo_feedforward &&
         t_stage < sc_.shear_start_ramp * t_c + dt_;
}

bool Runner::control_may_move_disks(std::int64_t interval_step) const {
  // whether control_step(interval_step) may add velocities to the disks, asked before the step
  // before it: the crossing time then is that of the box one step earlier, so it is taken twice
  // (it changes slowly with the box)
  const double t_stage = static_cast<double>(st_.stage_steps + interval_step) * dt_;
  return start_ramp_moves_disks(t_stage, 2 * crossing_time());
}

bool Runner::advance_stage() {
  const StageSpec& g = sc_.stages[static_cast<std::size_t>(st_.stage)];
  const bool shear = g.type == "shear";
  for (std::int64_t k = 0; k < g.output_interval; ++k) {
    control_step(k);
    const std::string label = shear ? due_snapshot() : std::string();
    const bool diag = k == g.output_interval - 1 || !label.empty();
    // NextCall::step: until the next step() only the next control_step (box rates, reading the
    // stresses) and due_snapshot(); the 2-thread step between walls may then integrate ahead
    // (!diag: not the interval's last step)
    const bool next_is_step = !diag && !control_may_move_disks(k + 1);
    sim_.step(1, diag, next_is_step ? NextCall::step : NextCall::any);
    if (!label.empty()) write_snapshot(label);
  }
  st_.stage_steps += g.output_interval;
  record_row();
  require_finite("its time-series row", false, false);  // the row's stresses, strains, e, kinetic energy
  const auto& row = rows_.back();
  if (g.type == "isotropic") {
    const double sxx = sim_.sigma_xx(), syy = sim_.sigma_yy();
    const bool ok = std::fabs(sxx - g.p) <= g.stress_tolerance * g.p && std::fabs(syy - g.p) <= g.stress_tolerance * g.p &&
                    row[18] <= g.unbalanced_tolerance;
    if (ok && st_.stage_steps >= g.min_steps) return true;
    if (st_.stage_steps >= g.max_steps) {
      std::cerr << "\nmicroplast-dem: stage '" << g.name << "' reached max_steps=" << g.max_steps
                << " before equilibrium (sigma_xx=" << sxx << ", sigma_yy=" << syy << ", unbalanced="
                << row[18] << "); continuing\n";
      return true;
    }
    return false;
  }
  const double eps_stage = (st_.h_stage - sim_.box().ly()) / st_.h_stage;
  // Peak criterion: sigma_1/sigma_3 of the stresses averaged over the trailing peak_window
  // of eps_1 (mean sigma_1 / mean sigma_3 of this stage's rows with eps_1 >= eps_1,now - window;
  // the rows of a large specimen scatter by +-40 %, so the row ratio alone picks a fluctuation).
  // No peak before the stage has covered one window (the first rows of shearing are transient).
  // peak_window = 0: the row's own time-averaged ratio.
  const double ratio = peak_window_ratio(g.peak_window);
  if (g.snapshot_peak && ratio > st_.best_ratio) {
    st_.best_ratio = ratio;
    if (eps_stage - st_.last_peak_check >= 0.0025) {
      write_snapshot("peak");
      st_.last_peak_check = eps_stage;
    }
  }
  return eps_stage >= g.axial_strain;
}

double Runner::peak_window_ratio(double window) const {
  // rows_: t, eps_1, ..., sigma_1 [4], sigma_3 [5], ..., stress_ratio [8], ..., stage [21]
  const auto& last = rows_.back();
  if (!(window > 0)) return last[8];
  double s1 = 0, s3 = 0;
  bool full = false;  // the stage's rows reach back over the whole window (not at the start of shearing)
  for (auto it = rows_.rbegin(); it != rows_.rend(); ++it) {
    const auto& r = *it;
    if (r[21] != last[21]) break;
    if (r[1] < last[1] - window) { full = true; break; }
    s1 += r[4];
    s3 += r[5];
  }
  return full && s3 > 1e-9 ? s1 / s3 : 0.0;
}

void Runner::write_snapshot(const std::string& label) {
  require_finite("the snapshot '" + label + "'", true, false);
  const StageSpec& g = sc_.stages[static_cast<std::size_t>(st_.stage)];
  const Measures& m = sim_.measures();
  const double c = 0.5 * (m.lw_xx + m.lw_yy);
  const double rr = std::sqrt(0.25 * (m.lw_yy - m.lw_xx) * (m.lw_yy - m.lw_xx) + m.lw_xy * m.lw_xy);
  auto num = [](double v) { std::ostringstream s; s.precision(17); s << v; return s.str(); };
  const Box& b = sim_.box();
  std::map<std::string, std::string> cm = {
      {"step", std::to_string(sim_.steps_done())},
      {"t", num(sim_.time())},
      {"stage", g.name},
      {"label", label},
      {"sigma_1", num(sim_.sigma_yy())},
      {"sigma_3", num(sim_.sigma_xx())},
      {"sigma_1_contact", num(m.lw_yy >= m.lw_xx ? c + rr : c - rr)},
      {"sigma_3_contact", num(m.lw_yy >= m.lw_xx ? c - rr : c + rr)},
      {"sigma_xy_contact", num(m.lw_xy)},
      {"eps_1", num((st_.h_ref - b.ly()) / st_.h_ref)},
      {"eps_3", num((st_.w_ref - b.lx()) / st_.w_ref)},
      {"e", num(sim_.void_ratio())},
      {"n_particles", std::to_string(sim_.size())},
      {"boundary", to_string(sim_.boundary())},
      {"box", num(b.xlo) + " " + num(b.xhi) + " " + num(b.ylo) + " " + num(b.yhi)},
      {"seed", specimen_origin()},
      {"force_shares", std::to_string(sim_.force_shares())},
      {"force_partition", to_string(sim_.force_partition())},
      {"friction_angle_deg", num(std::atan(sim_.friction()) * 180.0 / std::numbers::pi)},
      {"stress_ratio_window", g.type == "shear" && !rows_.empty() && rows_.back()[21] == st_.stage
                                  ? num(peak_window_ratio(g.peak_window)) : num(0.0)},
      {"version", version_string()}};
  const fs::path base = fs::path(sc_.output_directory) / (sc_.name + "_" + g.name + "_" + label);
  write_contact_snapshot(base, sim_, cm);
  if (sc_.vtu) write_vtu(base, sim_);
  if (sc_.figures) {
    std::ostringstream t;
    t.precision(4);
    // (the stage name and the label printed as they are: "iso_5kPa end" lost its "_5" to a subscript
    // until session 32; sigma_1 / sigma_3 are subscripts on purpose)
    t << gnuplot_literal(g.name) << " " << gnuplot_literal(label) << ": sigma_1 = " << sim_.sigma_yy() / 1e3 << " kPa, sigma_3 = " << sim_.sigma_xx() / 1e3
      << " kPa, e = " << sim_.void_ratio();
    write_force_chain_csv(base, sim_, t.str());
    // pictures for the states of the paper's Fig. 5 (the peak one is drawn at the end of the stage)
    if (label == "start" || label == "end") render_force_chain(base, sim_.box());
  }
}

std::string Runner::specimen_origin() const {
  // the "# seed:" header of the time series and of every snapshot: the generation seed, or the
  // packing file the specimen was read from (until session 11 the time series of a run from a
  // packing said "seed: 1", the unused default, while its snapshots named the packing)
  return sc_.packing.empty() ? std::to_string(sc_.generation.seed) : "packing:" + sc_.packing;
}

void Runner::write_timeseries() const {
  CsvTable t(timeseries_columns());
  for (const auto& r : rows_) t.add_row(r);
  t.set_comment("program", std::string("microplast-dem ") + version_string());
  t.set_comment("scenario", sc_.file);
  t.set_comment("boundary", to_string(sim_.boundary()));
  t.set_comment("n_particles", std::to_string(sim_.size()));
  // full precision: std::to_string's fixed 6 decimals wrote "0.000000" for dt ~ 1e-6 s
  char dt_text[32];
  std::snprintf(dt_text, sizeof dt_text, "%.17g", dt_);
  t.set_comment("dt", dt_text);
  t.set_comment("seed", specimen_origin());
  // the partition the numbers depend on: shares (1 on one thread, 16 on 3-16 by default;
  // which thread ran a share changes no number, the number of shares does) or two_ranges
  // (2 threads by default: the 1-thread single-range trajectory, Love-Weber sums folded
  // over chunks of rows; docs/dem_speed.md)
  t.set_comment("force_shares", std::to_string(sim_.force_shares()));
  t.set_comment("force_partition", to_string(sim_.force_partition()));
  std::ostringstream names;
  for (std::size_t k = 0; k < stage_names_.size(); ++k) names << (k ? " " : "") << k << "=" << stage_names_[k];
  t.set_comment("stages", names.str());
  t.set_comment("units", "SI (Pa, s, m); compression positive; 1 = vertical (y), 3 = horizontal (x)");
  t.set_comment("stresses", "sigma_1..stress_ratio, *_contact, sigma_xy_contact: time averages over the row interval "
                            "(average_samples steps); sigma_1_inst, sigma_3_inst: instantaneous values at the row's last step");
  t.write(path(".timeseries.csv"));
  CsvTable e({"p", "e", "eps_v", "coordination", "stage", "sigma_1", "sigma_3", "step"});
  for (const auto& r : elgp_) e.add_row(r);
  e.set_comment("meaning", "equilibrium states at the end of each isotropic stage (holds), for the e-lg p curve (Fig. 2)");
  e.write(path(".elgp.csv"));
}

namespace {
// "MPLRUN" + format version: "04" since session 6 (State::crossed, 3fa613a wrote it still as "03"
// with the new State layout); "03" (sessions 4-5) is refused with its own message.
constexpr std::uint64_t kRunnerMagic = 0x4d504c52554e3034ull;
constexpr std::uint64_t kRunnerMagicBefore = 0x4d504c52554e3033ull;
template <class T>
void put(std::ostream& o, const T& v) { o.write(reinterpret_cast<const char*>(&v), sizeof(T)); }
template <class T>
void get(std::istream& in, T& v) {
  in.read(reinterpret_cast<char*>(&v), sizeof(T));
  if (!in) throw std::runtime_error("checkpoint: truncated file");
}
void put_rows(std::ostream& o, const std::vector<std::vector<double>>& rows) {
  put(o, static_cast<std::uint64_t>(rows.size()));
  for (const auto& r : rows) {
    put(o, static_cast<std::uint64_t>(r.size()));
    o.write(reinterpret_cast<const char*>(r.data()), static_cast<std::streamsize>(r.size() * sizeof(double)));
  }
}
void get_rows(std::istream& in, std::vector<std::vector<double>>& rows) {
  std::uint64_t n = 0;
  get(in, n);
  // a corrupt count must not become a huge allocation (the same cap as Simulation's vectors)
  if (n > (1ull << 32)) throw std::runtime_error("checkpoint: corrupt row count");
  rows.resize(n);
  for (auto& r : rows) {
    std::uint64_t m = 0;
    get(in, m);
    if (m > 4096) throw std::runtime_error("checkpoint: corrupt row length");
    r.resize(m);
    in.read(reinterpret_cast<char*>(r.data()), static_cast<std::streamsize>(m * sizeof(double)));
  }
  if (!in) throw std::runtime_error("checkpoint: truncated file");
}
// What a checkpoint records of its scenario, in named parts: the name, the specimen and numerics, the
// material and servo, and one record per stage. str() is the string stored in the checkpoint (the
// layout of sessions 4-6: name | specimen and numerics | stage count | material and servo | stages,
// '|'-separated), parse() reads it back into the same parts; the layout lives only in these two.
struct ScenarioSignature {
  static constexpr std::size_t kSpecimenFields = 6;  // packing, n_particles, seed, dt_factor, dt, threads
  // k_n, eta_n, friction_angle_deg, servo_gain, then (session 24) k_s, eta_s, damping_scale, damping
  // scheme and reference, m_eff_ref, density, wall_friction_angle_deg, skin_factor: a resume with any
  // of them edited would mix the checkpoint's material with the scenario's
  static constexpr std::size_t kMaterialFields = 13;
  std::string name;
  std::vector<std::string> specimen;  // kSpecimenFields
  std::vector<std::string> material;  // kMaterialFields
  std::vector<std::string> stages;    // name:type:p:axial_strain, one per stage

  static ScenarioSignature of(const Scenario& s) {
    auto text = [](const auto& v) {
      std::ostringstream o;
      o.precision(17);
      o << v;
      return o.str();
    };
    ScenarioSignature g;
    g.name = s.name;
    g.specimen = {s.packing, text(s.generation.n_particles), text(s.generation.seed), text(s.dt_factor), text(s.dt), text(s.threads)};
    g.material = {text(s.material.contact.k_n), text(s.material.eta_n), text(s.friction_angle_deg), text(s.servo_gain),
                  text(s.material.contact.k_s), text(s.material.eta_s), text(s.material.damping_scale),
                  text(int(s.material.scheme)), text(int(s.material.reference)), text(s.material.m_eff_ref),
                  text(s.material.density), text(s.wall_friction_angle_deg), text(s.skin_factor)};
    for (const auto& st : s.stages) g.stages.push_back(st.name + ":" + st.type + ":" + text(st.p) + ":" + text(st.axial_strain));
    return g;
  }
  std::string str() const {
    std::string o = name;
    for (const auto& f : specimen) o += "|" + f;
    o += "|" + std::to_string(stages.size());
    for (const auto& f : material) o += "|" + f;
    for (const auto& f : stages) o += "|" + f;
    return o;
  }
  // empty optional: not a signature of this layout
  static std::optional<ScenarioSignature> parse(const std::string& sig) {
    std::vector<std::string> t;
    std::size_t a = 0;
    for (std::size_t b; (b = sig.find('|', a)) != std::string::npos; a = b + 1) t.push_back(sig.substr(a, b - a));
    t.push_back(sig.substr(a));
    // The packing path (the first specimen field) may itself hold '|' (names and stage records
    // cannot: is_plain_name), so it takes k >= 1 tokens. The stage records are the trailing tokens
    // that hold ':' (name:type:p:strain; no number does, and 18 numbers lie between them and the
    // path), so their count fixes k; the stage count after the specimen must then equal it. Until
    // session 27 k was 1, and a checkpoint of such a packing was refused by --start-from as not
    // sharing the scenario's specimen.
    std::size_t n_stages = 0;
    while (n_stages < t.size() && t[t.size() - 1 - n_stages].find(':') != std::string::npos) ++n_stages;
    const std::size_t fixed = 1 + (kSpecimenFields - 1) + 1 + kMaterialFields;  // besides the path
    if (t.size() < fixed + 1 + n_stages) return std::nullopt;
    const std::size_t k = t.size() - n_stages - fixed, head = fixed + k;
    if (t[k + kSpecimenFields] != std::to_string(n_stages)) return std::nullopt;
    ScenarioSignature g;
    g.name = t[0];
    std::string packing = t[1];
    for (std::size_t q = 2; q <= k; ++q) packing += "|" + t[q];
    g.specimen.push_back(packing);
    g.specimen.insert(g.specimen.end(), t.begin() + 1 + k, t.begin() + k + kSpecimenFields);
    g.material.assign(t.begin() + 1 + k + kSpecimenFields, t.begin() + head);
    g.stages.assign(t.begin() + head, t.end());
    return g;
  }
  // The first part in which this (the scenario's) signature differs from `ckpt` (a checkpoint's), for
  // the --resume refusal: "<field>: checkpoint <a>, scenario <b>", the field as the scenario file
  // names it; "" if none. Order: name, specimen and numerics, material and servo, the stages one by
  // one (a stage record's name, type, p, axial_strain), then the stage count.
  std::string first_difference(const ScenarioSignature& ckpt) const {
    auto shown = [](const std::string& a, const std::string& b) {
      // numbers as messages print them (format_g), with 17 digits where 6 do not tell them apart
      auto number = [](const std::string& t, double& v) {
        if (t.empty()) return false;
        char* end = nullptr;
        v = std::strtod(t.c_str(), &end);
        return end == t.c_str() + t.size();
      };
      double x = 0, y = 0;
      if (number(a, x) && number(b, y)) {
        const int digits = format_g(x) == format_g(y) ? 17 : 6;
        return "checkpoint " + format_g(x, digits) + ", scenario " + format_g(y, digits);
      }
      return "checkpoint '" + a + "', scenario '" + b + "'";
    };
    auto differ = [&](const std::string& field, const std::string& theirs, const std::string& ours) {
      return field + ": " + shown(theirs, ours);
    };
    static const char* const specimen_fields[kSpecimenFields] = {
        "specimen.packing", "specimen.n_particles", "specimen.seed", "numerics.dt_factor", "numerics.dt", "numerics.threads"};
    static const char* const material_fields[kMaterialFields] = {
        "material.k_n", "material.eta_n", "material.friction_angle_deg", "numerics.servo_gain", "material.k_s",
        "material.eta_s", "material.damping_scale", "material.damping", "material.damping_reference",
        "the damping's reference mass (m_eff_ref)", "material.density", "material.wall_friction_angle_deg",
        "numerics.skin_factor"};
    if (name != ckpt.name) return differ("name", ckpt.name, name);
    for (std::size_t k = 0; k < kSpecimenFields && k < specimen.size() && k < ckpt.specimen.size(); ++k)
      if (specimen[k] != ckpt.specimen[k]) return differ(specimen_fields[k], ckpt.specimen[k], specimen[k]);
    for (std::size_t k = 0; k < kMaterialFields && k < material.size() && k < ckpt.material.size(); ++k)
      if (material[k] != ckpt.material[k]) {
        if (k == 7 || k == 8) {  // the enums as the scenario file spells them
          auto word = [k](const std::string& t) {
            const bool first = t == std::to_string(k == 7 ? int(DampingScheme::implicit) : int(DampingReference::absolute));
            return k == 7 ? std::string(first ? "implicit" : "explicit") : std::string(first ? "absolute" : "mass_proportional");
          };
          return differ(material_fields[k], word(ckpt.material[k]), word(material[k]));
        }
        return differ(material_fields[k], ckpt.material[k], material[k]);
      }
    // a stage record is name:type:p:axial_strain (a name holds no ':', parse_scenario refuses it)
    auto split = [](const std::string& rec) {
      std::vector<std::string> f;
      std::size_t a = 0;
      for (std::size_t b; (b = rec.find(':', a)) != std::string::npos; a = b + 1) f.push_back(rec.substr(a, b - a));
      f.push_back(rec.substr(a));
      return f;
    };
    static const char* const stage_fields[] = {"name", "type", "p", "axial_strain"};
    for (std::size_t k = 0; k < stages.size() && k < ckpt.stages.size(); ++k) {
      if (stages[k] == ckpt.stages[k]) continue;
      const auto ours = split(stages[k]), theirs = split(ckpt.stages[k]);
      const std::string at = "stages[" + std::to_string(k) + "]";
      if (ours.size() == 4 && theirs.size() == 4)
        for (std::size_t f = 0; f < 4; ++f)
          if (ours[f] != theirs[f]) return differ(at + "." + stage_fields[f], theirs[f], ours[f]);
      return differ(at, ckpt.stages[k], stages[k]);
    }
    if (stages.size() != ckpt.stages.size())
      return "the number of stages: checkpoint " + std::to_string(ckpt.stages.size()) + ", scenario " +
             std::to_string(stages.size());
    return "";
  }
  // a run may continue from `o`'s checkpoint in stage `stage`: same specimen, numerics, material and
  // servo, and the same stages 0..stage (the name and the later stages may differ)
  bool shares_up_to(const ScenarioSignature& o, std::size_t stage) const {
    if (specimen != o.specimen || material != o.material) return false;
    if (stage >= stages.size() || stage >= o.stages.size()) return false;
    return std::equal(stages.begin(), stages.begin() + static_cast<std::ptrdiff_t>(stage) + 1, o.stages.begin());
  }
};
}  // namespace

namespace {
// a number of a non-finite-state message: "nan" whatever its sign bit, "inf", "-inf", else %.17g
std::string state_number(double v) { return format_g(v, 17); }
}  // namespace

std::string Runner::non_finite_state(bool forces, bool runner_state) const {
  auto bad = [](double v) { return !std::isfinite(v); };
  const auto num = state_number;
  const Box& b = sim_.box();
  if (bad(b.xlo) || bad(b.xhi) || bad(b.ylo) || bad(b.yhi))
    return "the box (" + num(b.xlo) + " " + num(b.xhi) + " " + num(b.ylo) + " " + num(b.yhi) + ")";
  if (bad(sim_.lx_dot()) || bad(sim_.ly_dot())) return "the box rates (" + num(sim_.lx_dot()) + ", " + num(sim_.ly_dot()) + ")";
  if (bad(sim_.time())) return "the time (" + num(sim_.time()) + ")";
  if (bad(dt_)) return "the time step (" + num(dt_) + ")";
  const auto parts = sim_.particles();
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const auto& q = parts[i];
    if (bad(q.x) || bad(q.y)) return "the position of disk " + std::to_string(i) + " (" + num(q.x) + ", " + num(q.y) + ")";
    if (bad(q.vx) || bad(q.vy) || bad(q.omega))
      return "the velocity of disk " + std::to_string(i) + " (" + num(q.vx) + ", " + num(q.vy) + ", spin " + num(q.omega) + ")";
  }
  if (forces) {
    const auto f = sim_.particle_forces();
    for (std::size_t i = 0; i < f.size(); ++i)
      if (bad(f[i].fx) || bad(f[i].fy) || bad(f[i].torque))
        return "the force on disk " + std::to_string(i) + " (" + num(f[i].fx) + ", " + num(f[i].fy) + ", torque " +
               num(f[i].torque) + ")";
  }
  if (!runner_state) return "";
  const std::pair<const char*, double> runner[] = {
      {"h_ref", st_.h_ref}, {"w_ref", st_.w_ref}, {"h_stage", st_.h_stage}, {"w_stage", st_.w_stage},
      {"strain_rate", st_.strain_rate}, {"sigma3_target", st_.sigma3_target}, {"next_snapshot", st_.next_snapshot},
      {"best_ratio", st_.best_ratio}, {"last_peak_check", st_.last_peak_check}, {"last_t", st_.last_t},
      {"last_e1", st_.last_e1}, {"last_e3", st_.last_e3}, {"sxx_f", st_.sxx_f}, {"syy_f", st_.syy_f},
      {"ix", st_.ix}, {"iy", st_.iy}};
  for (const auto& [name, v] : runner)
    if (bad(v)) return std::string("the runner's ") + name + " (" + num(v) + ")";
  return "";
}

void Runner::require_finite(const std::string& what, bool full, bool forces) const {
  std::string found;
  if (!rows_.empty()) {
    const auto& row = rows_.back();
    const auto& cols = timeseries_columns();
    for (std::size_t c = 0; c < row.size() && found.empty(); ++c)
      if (!std::isfinite(row[c]))
        found = "the time-series column '" + (c < cols.size() ? cols[c] : std::to_string(c)) + "' (" +
                state_number(row[c]) + ")";
  }
  if (found.empty() && full) found = non_finite_state(forces);
  if (found.empty()) return;
  const auto stage = static_cast<std::size_t>(std::clamp<std::int32_t>(st_.stage, 0, static_cast<std::int32_t>(sc_.stages.size()) - 1));
  std::string msg = "step " + std::to_string(sim_.steps_done()) + " (stage " + std::to_string(stage + 1) + "/" +
                    std::to_string(sc_.stages.size()) + " '" + sc_.stages[stage].name + "'): " + found +
                    " is not finite; the run stops before writing " + what + " (the state has blown up); ";
  msg += last_checkpoint_step_ >= 0
             ? "the checkpoint " + path(".checkpoint").string() + " of step " + std::to_string(last_checkpoint_step_) +
                   " is kept"
             : std::string("this run has written no checkpoint");
  throw std::runtime_error(msg);
}

void Runner::write_checkpoint_and_timeseries() {
  require_finite("the checkpoint", true, true);
  write_timeseries();
  write_checkpoint();
}

void Runner::write_checkpoint() {
  write_file_atomically(path(".checkpoint"), [&](std::ostream& o) {
    put(o, kRunnerMagic);
    const std::string sig = ScenarioSignature::of(sc_).str();
    put(o, static_cast<std::uint64_t>(sig.size()));
    o.write(sig.data(), static_cast<std::streamsize>(sig.size()));
    put(o, st_);
    put(o, dt_);
    put_rows(o, rows_);
    put_rows(o, elgp_);
    sim_.save(o);
  }, true);
  last_checkpoint_step_ = sim_.steps_done();
}

bool Runner::load_checkpoint(const fs::path& from) {
  const bool foreign = !from.empty();
  const fs::path p = foreign ? from : path(".checkpoint");
  if (!fs::exists(p)) {
    if (foreign) throw InputError(p.string(), "--start-from", "no such checkpoint file");
    return false;
  }
  try {
    return read_checkpoint(p, foreign);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    // the readers' own messages ("checkpoint: truncated file", "... corrupt ...") with the file
    throw InputError(p.string(), foreign ? "--start-from" : "checkpoint", e.what());
  }
}

bool Runner::read_checkpoint(const fs::path& p, bool foreign) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw InputError(p.string(), foreign ? "--start-from" : "checkpoint", "cannot open the file");
  std::uint64_t magic = 0, n = 0;
  get(in, magic);
  if (magic == kRunnerMagicBefore)
    throw InputError(p.string(), "checkpoint",
                     "written by an older microplast-dem (checkpoint format 03, before the session-6 servo state); "
                     "resume it with the binary that wrote it or rerun from the start");
  if (magic != kRunnerMagic) throw InputError(p.string(), "checkpoint", "not a microplast-dem checkpoint");
  get(in, n);
  if (n > (1ull << 20)) throw std::runtime_error("checkpoint: corrupt scenario signature length");
  std::string sig(n, '\0');
  in.read(sig.data(), static_cast<std::streamsize>(n));
  const ScenarioSignature mine = ScenarioSignature::of(sc_);
  if (!foreign && sig != mine.str()) {
    // name the first part that differs (until session 26 the message listed the possible parts)
    const auto theirs = ScenarioSignature::parse(sig);
    const std::string what = theirs ? mine.first_difference(*theirs) : "";
    throw InputError(p.string(), "checkpoint",
                     "was written for a different scenario: " +
                         (!what.empty() ? what
                                        : std::string("its record of the scenario is not of this version's layout "
                                                      "(checkpoints before session 24 recorded less of the material and "
                                                      "do not resume)")) +
                         "; resume with the scenario that wrote it, or run without --resume to start again");
  }
  get(in, st_);
  if (foreign) {
    // another scenario's checkpoint: specimen, numerics and material must agree, and every stage up
    // to the one the checkpoint is in must be the same (name, type, p, strain); the name and the
    // later stages may differ. The run then continues exactly as if it had started from the gas.
    const auto theirs = ScenarioSignature::parse(sig);
    if (!theirs || !mine.shares_up_to(*theirs, static_cast<std::size_t>(std::max(st_.stage, 0))))
      throw InputError(p.string(), "--start-from",
                       "checkpoint of scenario '" + (theirs ? theirs->name : std::string("?")) + "' in stage " +
                           std::to_string(st_.stage + 1) + " does not share this scenario's specimen, numerics and stages 1.." +
                           std::to_string(st_.stage + 1));
  }
  get(in, dt_);
  get_rows(in, rows_);
  get_rows(in, elgp_);
  sim_.load(in);
  // A checkpoint is written only after the state passed require_finite; one that holds a
  // non-finite disk, box or row anyway (damaged, or written before session 25) is refused here,
  // before a step builds its neighbour grid from it. The runner's own numbers are checked by the
  // run at its next row and checkpoint (require_finite), which names the step.
  std::string found = non_finite_state(true, false);
  for (const auto* rows : {&rows_, &elgp_})
    for (std::size_t r = 0; r < rows->size() && found.empty(); ++r)
      for (const double v : (*rows)[r])
        if (!std::isfinite(v)) {
          found = std::string(rows == &rows_ ? "time-series" : "e-lg p") + " row " + std::to_string(r + 1) + " (" +
                  state_number(v) + ")";
          break;
        }
  if (!found.empty())
    throw InputError(p.string(), foreign ? "--start-from" : "checkpoint",
                     "holds a non-finite state: " + found + " is not finite; rerun from an earlier checkpoint or the start");
  if (!foreign) last_checkpoint_step_ = sim_.steps_done();
  return true;
}

void Runner::progress(bool force) {
  if (!sc_.progress) return;
  using clock = std::chrono::steady_clock;
  const double now = std::chrono::duration<double>(clock::now().time_since_epoch()).count();
  if (!force && now - last_print_ < 2.0) return;
  last_print_ = now;
  const auto& g = sc_.stages[static_cast<std::size_t>(std::min<std::int32_t>(st_.stage, static_cast<std::int32_t>(sc_.stages.size()) - 1))];
  const double rate = static_cast<double>(sim_.steps_done() - steps_at_start_) / std::max(now - wall_start_, 1e-9);
  std::ostringstream o;
  o.precision(4);
  // (after the last stage st_.stage is the stage count: the line names the last stage, "4/4", not "5/4")
  const auto shown = std::min<std::size_t>(static_cast<std::size_t>(st_.stage) + 1, sc_.stages.size());
  o << "[" << sc_.name << "] stage " << shown << "/" << sc_.stages.size() << " " << g.name << " | step "
    << sim_.steps_done() << " | " << rate / 1000 << " kstep/s | ";
  if (g.type == "shear") {
    const double eps = (st_.h_stage - sim_.box().ly()) / st_.h_stage;
    const double frac = std::clamp(eps / g.axial_strain, 0.0, 1.0);
    const double remaining_steps = (g.axial_strain - eps) / std::max(st_.strain_rate * dt_, 1e-300);
    const int bar = static_cast<int>(frac * 20);
    o << "[" << std::string(static_cast<std::size_t>(bar), '#') << std::string(static_cast<std::size_t>(20 - bar), '.') << "] "
      << 100 * frac << "% eps1 | ETA " << std::max(0.0, remaining_steps / std::max(rate, 1.0)) << " s";
  } else {
    o << "p = " << 0.5 * (sim_.sigma_xx() + sim_.sigma_yy()) / 1e3 << " -> " << g.p / 1e3 << " kPa, e = " << sim_.void_ratio()
      << ", unbalanced = " << (rows_.empty() ? 1.0 : rows_.back()[18]);
  }
  std::cerr << (isatty(2) ? "\r" : "") << o.str() << (isatty(2) ? "   " : "\n") << std::flush;
}

void Runner::check_output_directory() const {
  const std::string file = sc_.output_directory_file.empty() ? sc_.file : sc_.output_directory_file;
  // the directory, or its nearest existing parent, must be a directory (until session 31 a file
  // there gave the library's "filesystem error: cannot create directories", exit 1)
  const std::string problem = output_folder_problem(sc_.output_directory);
  if (!problem.empty()) throw InputError(file, sc_.output_directory_field, problem);
}

bool Runner::run(bool resume, std::int64_t stop_after_steps, const fs::path& start_from) {
  check_output_directory();
  // a snapshot strain beyond its stage's axial strain is never reached: said, not dropped silently
  for (std::size_t k = 0; k < sc_.stages.size(); ++k) {
    const StageSpec& g = sc_.stages[k];
    if (g.type != "shear") continue;
    for (std::size_t q = 0; q < g.snapshot_strains.size(); ++q)
      if (g.snapshot_strains[q] > g.axial_strain + 1e-12) {
        std::cerr << "microplast-dem: warning: " << sc_.file << ": stages[" << k << "].snapshot_strains[" << q
                  << "] = " << format_g(g.snapshot_strains[q]) << " (and any later) exceeds the stage's axial_strain "
                  << format_g(g.axial_strain) << ": no snapshot is written there\n";
        break;
      }
  }
  // Table 1's linear contact stands for stiff grains: the contacts overlap by about 1.3 p / k_n of the contact's
  // diameter (r_i + r_j): the 5651-disk isotropic run of calibration/data/dem/isotropic_5651_s6 gives 1.34, 1.30,
  // 1.28, 1.24 at 5, 50, 200, 1000 kPa (mean over 7785-8462 contacts; docs/dem.md). A stage whose stress makes
  // the stiffness number k_n / p smaller than 100 (overlaps above ~1 %) is said, not refused (soft contacts can
  // be studied on purpose).
  for (std::size_t k = 0; k < sc_.stages.size(); ++k) {
    const StageSpec& g = sc_.stages[k];
    const double stress = given_stage_stress(g);
    const char* field = stage_stress_field(g);
    // (the coefficient falls to 0.97 at k_n / p = 100: 300 disks held at 1-90 MPa, docs/dem.md "Overlaps")
    constexpr double kMinStiffnessNumber = 100, kOverlapPerStress = 1.3, kOverlapPerStressHigh = 1.0;
    if (stress > 0 && sc_.material.contact.k_n / stress < kMinStiffnessNumber)
      std::cerr << "microplast-dem: warning: " << sc_.file << ": stages[" << k << "]." << field << " = "
                << format_g(stress) << " Pa gives the stiffness number k_n / " << field << " = "
                << format_g(sc_.material.contact.k_n / stress) << " (material.k_n = " << format_g(sc_.material.contact.k_n)
                << " N/m), below " << format_g(kMinStiffnessNumber) << ": the contacts will overlap by about "
                << format_g(100 * kOverlapPerStressHigh * stress / sc_.material.contact.k_n, 2) << "-"
                << format_g(100 * kOverlapPerStress * stress / sc_.material.contact.k_n, 2)
                << " % of their diameter ((1.0-1.3) " << field
                << " / k_n), where the linear contact of stiff grains no longer holds\n";
  }
  // The log lines (resumed / started from, a shear stage's rate and crossing time, stopped) are
  // printed whatever output.progress says; --no-progress turns off the progress line alone.
  if (resume && load_checkpoint({})) {
    std::cerr << "microplast-dem: resumed from " << path(".checkpoint").string() << " at step " << sim_.steps_done() << "\n";
  } else if (!start_from.empty()) {
    load_checkpoint(start_from);
    // the stage as the progress line counts it (1-based, of the stage count) and by name, with the
    // time series' 0-based 'stage' column (until session 31 "stage 2" alone, read against the
    // CSV's stage 1)
    const auto k = static_cast<std::size_t>(std::clamp<std::int32_t>(st_.stage, 0, static_cast<std::int32_t>(sc_.stages.size()) - 1));
    std::cerr << "microplast-dem: started from " << start_from.string() << " (another scenario's checkpoint) at step "
              << sim_.steps_done() << ", stage " << k + 1 << "/" << sc_.stages.size() << " '" << sc_.stages[k].name
              << "' (time-series stage " << k << ")\n";
  } else {
    setup_specimen();
  }
  // a shear stage still to run whose strain rate is known from the file (its strain_rate, or its
  // inertial number at its p or sigma_3) is checked for its length here, before anything is run;
  // one that takes sigma_3 from the state is checked when it begins
  for (std::size_t k = static_cast<std::size_t>(std::max<std::int32_t>(st_.stage, 0)); k < sc_.stages.size(); ++k) {
    const StageSpec& g = sc_.stages[k];
    if (g.type != "shear" || (static_cast<std::int32_t>(k) == st_.stage && st_.stage_started)) continue;
    const double p_ref = given_stage_stress(g);
    if (!(g.strain_rate > 0) && !(p_ref > 0)) continue;
    check_shear_stage_length(k, shear_strain_rate(g, p_ref, sim_.mean_diameter(), sc_.material.density), p_ref);
  }
  // (after the specimen: a bad packing, generation or time step writes nothing)
  try {
    fs::create_directories(sc_.output_directory);
  } catch (const fs::filesystem_error& e) {
    throw InputError(sc_.output_directory_file.empty() ? sc_.file : sc_.output_directory_file, sc_.output_directory_field,
                     "cannot create the directory '" + sc_.output_directory + "': " + e.code().message());
  }
  wall_start_ = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  steps_at_start_ = sim_.steps_done();
  std::int64_t next_ckpt = sc_.checkpoint_interval > 0 ? (sim_.steps_done() / sc_.checkpoint_interval + 1) * sc_.checkpoint_interval : -1;
  while (st_.stage < static_cast<std::int32_t>(sc_.stages.size())) {
    if (!st_.stage_started) begin_stage();
    const bool done = advance_stage();
    progress(false);
    if (done) {
      const StageSpec& g = sc_.stages[static_cast<std::size_t>(st_.stage)];
      if (g.type == "isotropic") {
        const auto& r = rows_.back();
        elgp_.push_back({r[6], r[9], r[3], r[14], static_cast<double>(st_.stage), r[4], r[5], r[20]});
        if (g.snapshot) write_snapshot("end");
      } else {
        write_snapshot("end");
        // the peak picture with the box of the peak snapshot (its contacts file's '# box:', the
        // box it was written in; until session 31 the box at the end of the stage, so the picture
        // and a --redraw of it differed)
        const fs::path peak = fs::path(sc_.output_directory) / (sc_.name + "_" + g.name + "_peak");
        fs::path peak_contacts = peak;
        peak_contacts += ".contacts.csv";
        if (sc_.figures && g.snapshot_peak && fs::exists(peak_contacts)) render_force_chain(peak, snapshot_box(peak_contacts));
      }
      st_.stage++;
      st_.stage_started = 0;
      write_timeseries();
    }
    if (next_ckpt > 0 && sim_.steps_done() >= next_ckpt) {
      write_checkpoint_and_timeseries();
      next_ckpt += sc_.checkpoint_interval;
    }
    if (stop_after_steps > 0 && sim_.steps_done() >= stop_after_steps &&
        st_.stage < static_cast<std::int32_t>(sc_.stages.size())) {
      write_checkpoint_and_timeseries();
      std::cerr << (sc_.progress ? "\n" : "") << "microplast-dem: stopped after " << sim_.steps_done()
                << " steps (checkpoint written)\n";
      return false;
    }
  }
  progress(true);
  if (sc_.progress) std::cerr << "\n";
  require_finite("the final packing", true, true);
  write_timeseries();
  write_packing(path(".final_packing.txt"), sim_, {"written by microplast-dem at the end of scenario " + sc_.name});
  if (sc_.figures) write_figures();
  return true;
}

void Runner::write_figures() const {
  // Fig. 2: e - lg p (continuous isotropic path after the preparation, and the hold points)
  std::size_t first_hold = 0;
  for (std::size_t k = 0; k < sc_.stages.size(); ++k)
    if (sc_.stages[k].type == "isotropic" && k > 0) { first_hold = k; break; }
  {
    CsvTable t({"p_kPa", "e", "stage"});
    for (const auto& r : rows_) {
      const auto stage = static_cast<std::size_t>(r[21]);
      if (stage >= first_hold && stage < sc_.stages.size() && sc_.stages[stage].type == "isotropic" && r[6] > 0)
        t.add_row({r[6] / 1e3, r[9], r[21]});
    }
    CsvTable pts({"p_kPa", "e", "stage"});
    for (const auto& r : elgp_)
      if (static_cast<std::size_t>(r[4]) >= first_hold && r[0] > 0) pts.add_row({r[0] / 1e3, r[1], r[4]});
    if (t.n_rows() > 1 && pts.n_rows() > 1) {
      t.write(path(".fig2_elgp_path.csv"));
      pts.write(path(".fig2_elgp_points.csv"));
      Figure f;
      f.title = "Isotropic compression: e - lg p (paper Fig. 2)";
      auto& pn = f.panels.emplace_back();
      pn.xlabel = "p [kPa]";
      pn.ylabel = "void ratio e";
      pn.logx = true;
      pn.series.push_back({path(".fig2_elgp_path.csv"), "p_kPa", "e", "path", "lines", "lc rgb '#777777'"});
      pn.series.push_back({path(".fig2_elgp_points.csv"), "p_kPa", "e", "equilibrium holds", "points", "pt 7 ps 1.2 lc rgb '#cc0000'"});
      render_png(f, path(".fig2_elgp.png"));
    }
  }
  // Fig. 3: stress ratio, strains, volumetric strain against eps1, per shear stage
  for (std::size_t k = 0; k < sc_.stages.size(); ++k) {
    if (sc_.stages[k].type != "shear") continue;
    CsvTable t({"eps_1_pct", "stress_ratio", "eps_3_pct", "eps_v_pct", "p_kPa", "q_kPa", "e", "coordination"});
    double e10 = 0, e30 = 0;
    bool first = true;
    for (const auto& r : rows_) {
      if (static_cast<std::size_t>(r[21]) != k) continue;
      if (first) { e10 = r[1]; e30 = r[2]; first = false; }
      (void)e10; (void)e30;
      t.add_row({100 * r[1], r[8], 100 * r[2], 100 * r[3], r[6] / 1e3, r[7] / 1e3, r[9], r[14]});
    }
    if (t.n_rows() < 2) continue;
    const fs::path csv = path("_" + sc_.stages[k].name + ".fig3.csv");
    t.write(csv);
    Figure f;
    // (the control printed as it is: gnuplot's enhanced text made "constant_p" a subscript p)
    f.title = "Biaxial shearing (" + gnuplot_literal(sc_.stages[k].control) + "), paper Fig. 3";
    f.rows = 2;
    f.height_px = 900;
    auto& a = f.panels.emplace_back();
    a.title = "stress ratio";
    a.xlabel = "eps_1 [%]";
    a.ylabel = "sigma_1/sigma_3";
    a.series.push_back({csv, "eps_1_pct", "stress_ratio", "DEM", "lines", "lw 2"});
    auto& b = f.panels.emplace_back();
    b.title = "strains";
    b.xlabel = "eps_1 [%]";
    b.ylabel = "strain [%] (compression positive)";
    b.series.push_back({csv, "eps_1_pct", "eps_3_pct", "eps_3", "lines", "lw 2"});
    b.series.push_back({csv, "eps_1_pct", "eps_v_pct", "eps_v = eps_1 + eps_3", "lines", "lw 2"});
    render_png(f, path("_" + sc_.stages[k].name + ".fig3.png"));
  }
}

}  // namespace microplast::dem
