#include "microplast/analysis/pipeline.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include <unistd.h>

#include "microplast/analysis/contacts.hpp"
#include "microplast/analysis/fabric.hpp"
#include "microplast/analysis/laws.hpp"
#include "microplast/analysis/mobilized.hpp"
#include "microplast/analysis/network.hpp"
#include "microplast/support/atomic_file.hpp"
#include "microplast/support/json_keys.hpp"
#include "microplast/support/csv.hpp"
#include "microplast/support/error.hpp"
#include "microplast/support/staging.hpp"
#include "microplast/support/format.hpp"
#include "microplast/support/manifest_entry.hpp"
#include "microplast/analysis/figure.hpp"

namespace microplast::analysis {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kPaperA7 = 0.009755, kPaperN7 = 0.6, kPaperB8 = 0.012, kPaperKappa = 0.813, kPaperM = 0.856;

Parameter param(double v, std::string unit, std::string source) {
  Parameter p;
  p.value = v;
  p.unit = std::move(unit);
  p.source = std::move(source);
  return p;
}
Parameter param_fit(const FitResult& f, std::size_t i, std::string unit, std::string source) {
  Parameter p = param(f.value[i], std::move(unit), std::move(source));
  p.ci95 = std::array<double, 2>{f.ci_low(i), f.ci_high(i)};
  p.r2 = f.r2;
  return p;
}
json pjson(double v, double lo, double hi) { return {{"value", v}, {"ci95", {lo, hi}}}; }
// The mean of v and the half-width of its 95 % interval from the spread of the values (Student t with
// n - 1 degrees of freedom; 0 for fewer than two values): the network's nu, Cam-clay M, h_N and
// lambda - kappa over the shear runs.
struct MeanCi {
  double mean = 0, half = 0;
};
MeanCi mean_ci95(const std::vector<double>& v) {
  MeanCi r;
  for (double x : v) r.mean += x / v.size();
  if (v.size() < 2) return r;
  double var = 0;
  for (double x : v) var += (x - r.mean) * (x - r.mean) / (v.size() - 1);
  r.half = t95(v.size() - 1) * std::sqrt(var / v.size());
  return r;
}
json fit_json(const FitResult& f) {
  json j;
  for (std::size_t i = 0; i < f.names.size(); ++i) j[f.names[i]] = pjson(f.value[i], f.ci_low(i), f.ci_high(i));
  j["r2"] = f.r2;
  j["rms"] = f.rms;
  j["n_points"] = f.n;
  j["converged"] = f.converged;
  return j;
}

// "[lo, hi]", "(lo, hi]": an allowed range as the messages print it
std::string range_text(double lo, double hi, bool lo_open) {
  return (lo_open ? "(" : "[") + format_g(lo) + ", " + format_g(hi) + "]";
}
// A number of the manifest (or of one of its entries): finite and in [lo, hi] ((lo, hi] when lo_open),
// else an InputError naming the manifest, the field and the range (since session 26; p_ref -5e4 ended
// in "fit_line: all x are equal").
// `why`, when not empty, follows the range in the message.
double checked_number(const json& v, const std::string& file, const std::string& field, double lo, double hi,
                      bool lo_open, std::string_view why = {}) {
  const std::string tail = why.empty() ? std::string() : " (" + std::string(why) + ")";
  if (!v.is_number()) throw InputError(file, field, "must be a number in " + range_text(lo, hi, lo_open) + tail);
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < lo || x > hi || (lo_open && x <= lo))
    throw InputError(file, field,
                     "value " + format_g(x) + " outside the allowed range " + range_text(lo, hi, lo_open) + tail);
  return x;
}

// The allowed ranges of the manifest's numbers (docs/calibration.md, "What is checked").
constexpr double kMaxPressure = 1e9;      // Pa: p_ref, iso_p_min, ncl_p_min, p_starts, eq7_adopted_starts
// Pa: the floor of p, p_min, that both written model sections carry. p_ref is written as
// reference_state.p0, which the calibration file's reader refuses at or below it
// (check_p0_above_the_floors_of_p), so p_ref's range starts there: until session 34 a manifest
// p_ref in (0, 1] ran every fit and failed only at the check before writing.
constexpr double kWrittenMeanStressFloor = 1.0;
constexpr double kMaxEq7X = 1e6;          // eq7_x_max, (p_x - p)/p
constexpr double kMaxQOverP = 2.0;        // eq8_early_q_over_p: plane_2d q/p = 2 sin(phi) <= 2
constexpr double kMaxStiffness = 1e15;    // N/m: k_n, k_t
constexpr double kMaxBoundaryLayer = 10;  // m: network_boundary_layer
constexpr long long kMaxDisks = 1000000000;

// The manifest's top-level numbers and their ranges, one table for the up-front check
// (check_manifest_inputs) and for every read (Manifest::num).
struct ManifestNumber {
  std::string_view key;
  double lo, hi;
  bool lo_open;
  std::string_view why = {};  // the reason for a range that is not evident, for the message
};
constexpr ManifestNumber kManifestNumbers[] = {
    {"p_ref", kWrittenMeanStressFloor, kMaxPressure, true,
     "p_ref is the written reference_state.p0, which must lie above the written floor of p, p_min = 1 Pa"},
    {"ncl_p_min", 0, kMaxPressure, false},
    {"iso_p_min", 0, kMaxPressure, false},     {"eq7_x_max", 0, kMaxEq7X, true},
    {"eq8_early_q_over_p", 0, kMaxQOverP, true}, {"k_n", 0, kMaxStiffness, true},
    {"k_t", 0, kMaxStiffness, true},           {"network_boundary_layer", 0, kMaxBoundaryLayer, false}};
static_assert(kWrittenMeanStressFloor == 1.0, "the p_ref reason of kManifestNumbers says p_min = 1 Pa");
const ManifestNumber& manifest_number(std::string_view key) {
  for (const auto& n : kManifestNumbers)
    if (n.key == key) return n;
  throw std::logic_error("manifest number '" + std::string(key) + "' has no range in kManifestNumbers");
}

struct Manifest {
  fs::path dir, file;
  json j;
  std::string str(const char* k, const std::string& def) const {
    if (!j.contains(k)) return def;
    if (!j[k].is_string()) throw InputError(file.string(), k, "must be a string");
    return j[k].get<std::string>();
  }
  // a number of kManifestNumbers: `def` when absent, else range-checked
  double num(std::string_view k, double def) const {
    const std::string key(k);
    if (!j.contains(key)) return def;
    const ManifestNumber& r = manifest_number(k);
    return checked_number(j[key], file.string(), key, r.lo, r.hi, r.lo_open, r.why);
  }
  // A file the manifest names (relative to its folder), which must be readable: an InputError
  // naming the manifest and the entry otherwise (before session 26 the reader said "field '(file)'").
  fs::path input(const std::string& name, const std::string& field) const {
    const fs::path p = dir / name;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec) || !std::ifstream(p))
      throw InputError(file.string(), field, "cannot open '" + p.string() + "' (names are relative to the manifest's folder)");
    return p;
  }
};

// The rows of the stages an entry selects (manifest "stages": names or numbers from the file's
// `stage` column and `# stages:` comment, or "all"). A series whose rows span several stages must
// say which: a DEM shear series also holds its preparation and isotropic holds, and taking them
// as shear (M 0.089 instead of 0.424 on a preset run) or a shear stage as an unloading branch
// (K_ref -17 %) was silent before session 26.
CsvTable select_stages(const std::string& mf, const json& entry, const std::string& field, CsvTable t,
                       const fs::path& p) {
  const bool given = entry.is_object() && entry.contains("stages");
  if (given && entry["stages"].is_string() && entry["stages"].get<std::string>() == "all") return t;
  if (!given) {
    if (!t.has_column("stage")) return t;
    const std::vector<double> st = t.column("stage");
    std::vector<double> present;  // the stages of the rows, in order
    for (double v : st)
      if (std::find(present.begin(), present.end(), v) == present.end()) present.push_back(v);
    if (present.size() <= 1) return t;
    const std::map<std::string, int> ids = stage_names(t, p.string());
    std::string listed, shear, other;  // shear: the stages named *shear*; other: the rest but "prep"
    for (double v : present) {
      std::string name;
      for (const auto& [n, id] : ids)
        if (id == v) name = n;
      if (!listed.empty()) listed += ' ';
      listed += format_g(v);
      if (!name.empty()) listed.append("=").append(name);
      std::string& to = name.find("shear") != std::string::npos ? shear : other;
      if (name.empty() || (&to == &other && name == "prep")) continue;
      if (!to.empty()) to += ", ";
      to.append("\"").append(name).append("\"");
    }
    const bool is_shear = field.starts_with("shear[");
    throw InputError(mf, field + ".stages",
                     "is required: " + p.string() + " holds " + std::to_string(present.size()) + " stages (" + listed +
                         "); say which to fit, e.g. \"stages\": [" +
                         (is_shear ? (shear.empty() ? std::string("\"shear\"") : shear)
                                   : (other.empty() ? std::string("\"iso_5kPa\", ...") : other)) +
                         "], or \"stages\": \"all\" for every row");
  }
  const json& st = entry["stages"];
  if (!st.is_array() || st.empty())
    throw InputError(mf, field + ".stages", "must be a non-empty array of stage names or numbers, or \"all\"");
  if (!t.has_column("stage")) throw InputError(p.string(), "stage", "column is missing (needed by " + field + ".stages)");
  const std::map<std::string, int> ids = stage_names(t, p.string());
  const std::vector<double> rows = t.column("stage");
  std::vector<double> keep;
  for (std::size_t i = 0; i < st.size(); ++i) {
    const json& v = st[i];
    const std::string fi = field + ".stages[" + std::to_string(i) + "]";
    double id = -1;
    if (v.is_number_integer() && v.get<long long>() >= 0) id = static_cast<double>(v.get<long long>());
    else if (v.is_string() && ids.count(v.get<std::string>())) id = ids.at(v.get<std::string>());
    else if (v.is_number()) throw InputError(mf, fi, "value " + v.dump() + " is not a stage number (an integer >= 0)");
    else throw InputError(mf, fi, "unknown stage " + v.dump() + " (the file's '# stages:' comment lists them)");
    if (std::find(rows.begin(), rows.end(), id) == rows.end())
      throw InputError(mf, fi, "stage " + v.dump() + " has no row in " + p.string());
    keep.push_back(id);
  }
  CsvTable f(t.columns());
  for (const auto& [k, v] : t.comments()) f.set_comment(k, v);
  for (std::size_t r = 0; r < t.n_rows(); ++r)
    if (std::find(keep.begin(), keep.end(), rows[r]) != keep.end()) f.add_row(t.row(r));
  return f;
}

// The specimen seed of a run: the entry's "seed" (the DEM run's seed, written by
// regenerate_default.sh from the series' `# seed:` comment), checked against that
// comment when both exist; -1 when neither says. A run whose specimen was read from a
// packing file says `# seed: packing:<file>` (microplast-dem since session 11): it has
// no seed of its own to check, so the entry's seed (e.g. that of the run that made the
// packing) is taken as given.
long long run_seed(const Manifest& m, const json& entry, const std::string& field, const CsvTable& t,
                   const fs::path& p) {
  long long from_file = -1;
  if (t.comments().count("seed") && !t.comments().at("seed").starts_with("packing:")) {
    const std::string& c = t.comments().at("seed");
    char* end = nullptr;
    from_file = std::strtoll(c.c_str(), &end, 10);
    if (end == c.c_str() || *end != '\0' || from_file < 0) throw InputError(p.string(), "seed", "comment '" + c + "' is not an integer >= 0");
  }
  if (!entry.is_object() || !entry.contains("seed")) return from_file;
  const json& v = entry["seed"];
  if (!v.is_number_integer() || v.get<long long>() < 0)
    throw InputError(m.file.string(), field + ".seed", "must be an integer >= 0 (the DEM specimen seed of the run)");
  const long long s = v.get<long long>();
  if (from_file >= 0 && s != from_file)
    throw InputError(m.file.string(), field + ".seed",
                     "is " + std::to_string(s) + " but " + p.string() + " says '# seed: " + std::to_string(from_file) + "'");
  return s;
}

// A series is a file name, or {"series": file, "stages": [names or numbers] | "all"}:
// DEM time series carry a `stage` column and a `# stages: 0=prep 1=iso_5kPa ...`
// comment; only the rows of the listed stages are kept, and a file whose rows span
// several stages needs `stages` (select_stages). `seed` (if given) receives the run's
// specimen seed (run_seed).
Series load_series(const Manifest& m, const json& entry, const std::string& field, long long* seed = nullptr) {
  const std::string name = manifest_entry_series(entry, m.file.string(), field);
  const fs::path p = m.input(name, entry.is_object() ? field + ".series" : field);
  CsvTable t = CsvTable::read(p);
  const long long run_s = run_seed(m, entry, field, t, p);
  if (seed) *seed = run_s;
  t = select_stages(m.file.string(), entry, field, std::move(t), p);
  if (entry.is_object() && entry.contains("reduce")) {
    if (entry["reduce"] != "stage_end") throw InputError(m.file.string(), field + ".reduce", "must be \"stage_end\"");
    if (!t.has_column("stage")) throw InputError(p.string(), "stage", "column is missing (needed by " + field + ".reduce)");
    // one state per stage: its last row (the end of a hold is the equilibrium state)
    CsvTable f(t.columns());
    for (const auto& [k, v] : t.comments()) f.set_comment(k, v);
    const std::size_t c = t.column_index("stage");
    for (std::size_t r = 0; r < t.n_rows(); ++r)
      if (r + 1 == t.n_rows() || t.row(r + 1)[c] != t.row(r)[c]) f.add_row(t.row(r));
    t = std::move(f);
  }
  return series_from_table(t, p.string());
}

// The stages of a shear entry with sigma_1, sigma_3, p, q and stress_ratio
// replaced by their running mean over +- hw of eps_1 (the instantaneous wall
// stresses fluctuate by 10-20 %), in the DEM layout (stage names kept), so the
// material-point driver can compare the models with it.
CsvTable running_mean_table(const Manifest& m, const json& entry, const std::string& field, double hw) {
  const std::string name = manifest_entry_series(entry, m.file.string(), field);
  const fs::path p = m.input(name, entry.is_object() ? field + ".series" : field);
  // the rows load_series keeps (select_stages), with every row of them (no p <= 0 dropped)
  const CsvTable t = select_stages(m.file.string(), entry, field, CsvTable::read(p), p);
  CsvTable f(t.columns());
  for (const auto& [k, v] : t.comments()) f.set_comment(k, v);
  f.set_comment("running_mean", "sigma_1, sigma_3, p, q, stress_ratio: running mean over +-" + format_exact(hw) +
                                    " of eps_1 (microplast-calibrate)");
  for (std::size_t r = 0; r < t.n_rows(); ++r) f.add_row(t.row(r));
  if (f.n_rows() == 0) return f;
  std::vector<double> e1 = f.column("eps_1");
  const std::vector<double> s1 = running_mean(e1, f.column("sigma_1"), hw), s3 = running_mean(e1, f.column("sigma_3"), hw);
  CsvTable g(f.columns());
  for (const auto& [k, v] : f.comments()) g.set_comment(k, v);
  const std::size_t i1 = f.column_index("sigma_1"), i3 = f.column_index("sigma_3"), ip = f.column_index("p"), iq = f.column_index("q");
  const bool has_r = f.has_column("stress_ratio");
  const std::size_t ir = has_r ? f.column_index("stress_ratio") : 0;
  for (std::size_t r = 0; r < f.n_rows(); ++r) {
    std::vector<double> row = f.row(r);
    row[i1] = s1[r];
    row[i3] = s3[r];
    row[ip] = 0.5 * (s1[r] + s3[r]);
    row[iq] = s1[r] - s3[r];
    if (has_r) row[ir] = s3[r] > 0 ? s1[r] / s3[r] : 0.0;
    g.add_row(row);
  }
  return g;
}

// (the file name an entry names, after load_series accepted the entry: the one rule of
// manifest_entry_series)
std::string series_name(const Manifest& m, const json& entry, const std::string& field) {
  return manifest_entry_series(entry, m.file.string(), field);
}

void log(bool v, const std::string& s) {
  if (v) std::cerr << "[calibrate] " << s << std::endl;
}

// (rose_table, the closed rose outline of the polar figures: fabric.hpp, fabric.cpp)
// Void ratio at p_ref on the loading branch (log interpolation).
double e0_ref_guess(const Series& cyc, double p_ref) {
  const auto idx = loading_branch(cyc.p);
  for (std::size_t k = 1; k < idx.size(); ++k)
    if (cyc.p[idx[k]] >= p_ref) {
      const double p0 = cyc.p[idx[k - 1]], p1 = cyc.p[idx[k]];
      const double w = p1 > p0 ? (std::log(p_ref) - std::log(p0)) / (std::log(p1) - std::log(p0)) : 0;
      return cyc.e[idx[k - 1]] + w * (cyc.e[idx[k]] - cyc.e[idx[k - 1]]);
    }
  return cyc.e.front();
}

// Everything the manifest names and every number it gives, checked before anything is computed or
// written (since session 26): a missing snapshot used to be found after 8 fit CSVs were written.
void check_manifest_inputs(const Manifest& m) {
  const std::string mf = m.file.string();
  for (const auto& n : kManifestNumbers) (void)m.num(n.key, 0.0);
  for (const auto& [k, hi] : {std::pair<const char*, long long>{"seed", std::numeric_limits<long long>::max()},
                              std::pair<const char*, long long>{"disks", kMaxDisks}})
    if (m.j.contains(k)) {
      const long long lo = std::string(k) == "seed" ? 0 : 1;
      const std::string r = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
      if (!m.j[k].is_number_integer()) throw InputError(mf, k, "must be an integer in " + r);
      const long long v = m.j[k].get<long long>();
      if (v < lo || v > hi) throw InputError(mf, k, "value " + std::to_string(v) + " outside the allowed range " + r);
    }
  // Text members (session 38: a number, null or an array was taken, and a `source` outside provenance.source's
  // values was refused only at the check of the finished file, as provenance.source of OUT/calibration.json).
  if (m.j.contains("source")) {
    const auto& sources = provenance_sources();
    if (!m.j["source"].is_string() ||
        std::find(sources.begin(), sources.end(), m.j["source"].get<std::string>()) == sources.end())
      throw InputError(mf, "source", "is " + m.j["source"].dump() + "; allowed: " + provenance_sources_text() +
                                         " (it becomes provenance.source)");
  }
  for (const char* k : {"scenario", "notes", "description", "comment"})
    if (m.j.contains(k) && !m.j[k].is_string()) throw InputError(mf, k, "must be a string (free text)");
  if (m.j.contains("regenerate_args")) {
    const json& a = m.j["regenerate_args"];
    if (!a.is_array() || !std::all_of(a.begin(), a.end(), [](const json& v) { return v.is_string(); }))
      throw InputError(mf, "regenerate_args",
                       "must be an array of strings (regenerate_default.sh's options, recorded and not read)");
  }
  auto series = [&](const json& e, const std::string& field) {
    const std::string name = manifest_entry_series(e, mf, field);
    (void)m.input(name, e.is_object() ? field + ".series" : field);
  };
  for (const char* k : {"isotropic", "shear"})
    for (std::size_t i = 0; i < m.j[k].size(); ++i) {
      const json& e = m.j[k][i];
      const std::string field = std::string(k) + "[" + std::to_string(i) + "]";
      if (!e.is_object() || !e.contains("series")) throw InputError(mf, field + ".series", "is required");
      series(e, field);
    }
  if (m.j.contains("cycles")) series(m.j["cycles"], "cycles");
  for (std::size_t i = 0; i < m.j["shear"].size(); ++i) {
    const json& e = m.j["shear"][i];
    const std::string field = "shear[" + std::to_string(i) + "]";
    if (!e.contains("snapshots") || !e["snapshots"].is_array() || e["snapshots"].size() < 2)
      throw InputError(mf, field + ".snapshots", "needs at least 2 contact snapshots (hydrostatic reference first)");
    for (std::size_t k = 0; k < e["snapshots"].size(); ++k) {
      const std::string fi = field + ".snapshots[" + std::to_string(k) + "]";
      if (!e["snapshots"][k].is_string()) throw InputError(mf, fi, "must be a file name");
      (void)m.input(e["snapshots"][k].get<std::string>(), fi);
    }
  }
  if (m.j.contains("network") && m.j["network"].is_array())
    for (std::size_t k = 0; k < m.j["network"].size(); ++k) {
      const json& v = m.j["network"][k];
      const std::string fld = "network[" + std::to_string(k) + "]";
      if (v.is_string()) (void)m.input(v.get<std::string>(), fld);
      else if (v.is_object() && v.contains("contacts") && v["contacts"].is_string() && v.contains("packing") &&
               v["packing"].is_string()) {
        (void)m.input(v["contacts"].get<std::string>(), fld + ".contacts");
        (void)m.input(v["packing"].get<std::string>(), fld + ".packing");
      }
    }
}

// The outputs of `run` are written into a staging folder inside OUT (.calibrate-partial-XXXXXX)
// and moved into OUT only when every fit succeeded (since session 26): a failed run leaves OUT as
// it was (a missing snapshot left 8 fit CSVs), and the outputs an earlier run left there
// (calibration.json, paper_comparison.md, fits/*.csv, variants/*.json, figures/*.png and *.gp)
// are replaced as a whole, so no old file survives beside new fits; a failed move puts them back.
// Other files in OUT are not touched.
class Staging {
 public:
  explicit Staging(const fs::path& out) : folder_(checked(out), ".calibrate-partial-") {}
  const fs::path& dir() const { return folder_.dir(); }
  const fs::path& out() const { return folder_.out(); }
  // Moves the outputs of an earlier run (owned(): calibration.json, paper_comparison.md,
  // fits/*.csv, variants/*.json, figures/*.png|gp) aside, then this run's in (StagingFolder::commit);
  // if any move fails, this run's files are taken out again and the earlier ones put back, so OUT is
  // as it was (and the error is rethrown). The earlier outputs are deleted only after every move.
  void commit() {
    const fs::path& out_ = folder_.out();
    const fs::path previous = folder_.unique_dir(".calibrate-previous-");
    std::vector<fs::path> aside;  // relative paths
    try {
      for (const fs::path& rel : owned(out_)) {
        fs::create_directories((previous / rel).parent_path());
        fs::rename(out_ / rel, previous / rel);
        aside.push_back(rel);
      }
      folder_.commit();
    } catch (...) {
      std::error_code ec;
      for (const auto& rel : aside) fs::rename(previous / rel, out_ / rel, ec);
      fs::remove_all(previous, ec);
      throw;
    }
    std::error_code ec;
    fs::remove_all(previous, ec);
  }
  // The files a run owns in `root` (relative paths): calibration.json, paper_comparison.md,
  // fits/*.csv, variants/*.json, figures/*.png, figures/*.gp.
  static std::vector<fs::path> owned(const fs::path& root) {
    std::vector<fs::path> r;
    for (const char* f : {"calibration.json", "paper_comparison.md"})
      if (fs::is_regular_file(root / f)) r.push_back(f);
    for (const auto& [sub, exts] : {std::pair<const char*, std::vector<std::string>>{"fits", {".csv"}},
                                    std::pair<const char*, std::vector<std::string>>{"variants", {".json"}},
                                    std::pair<const char*, std::vector<std::string>>{"figures", {".png", ".gp"}}}) {
      if (!fs::is_directory(root / sub)) continue;
      for (const auto& e : fs::directory_iterator(root / sub))
        if (e.is_regular_file() && std::find(exts.begin(), exts.end(), e.path().extension().string()) != exts.end())
          r.push_back(fs::path(sub) / e.path().filename());
    }
    return r;
  }

 private:
  static const fs::path& checked(const fs::path& out) {
    std::error_code ec;
    if (fs::exists(out, ec) && !fs::is_directory(out, ec))
      throw InputError("command line", "--out", "'" + out.string() + "' exists and is not a directory");
    return out;
  }
  StagingFolder folder_;
};

// The row of a model's parameter table (microstructural_specs(), cam_clay_specs()) named `name` when `value` is
// outside its range, else nullptr (also when the table has no such row); and how the refusals of a fitted value
// say so. Three checks use them: eq. (7)'s n and the isotropic h_N where they are fitted, and every fitted
// parameter before anything is written.
const ParameterSpec* row_outside_range(const std::vector<ParameterSpec>& rows, std::string_view name, double value) {
  const auto it = std::find_if(rows.begin(), rows.end(), [&](const ParameterSpec& r) { return r.name == name; });
  return it != rows.end() && !in_range(*it, value) ? &*it : nullptr;
}
std::string outside_range_phrase(const ParameterSpec& row) {
  return "outside the model's range " + range_text(row) + " of " + row.name;
}
}  // namespace

PipelineResult run_calibration(const PipelineOptions& o) {
  PipelineResult res;
  Manifest m;
  m.file = o.manifest;
  m.dir = o.manifest.parent_path();
  {
    std::ifstream in(o.manifest);
    if (!in) throw InputError(o.manifest.string(), "(file)", "cannot open the manifest");
    try {
      m.j = json::parse(in);
    } catch (const json::parse_error& e) {
      throw InputError(o.manifest.string(), "(syntax)", e.what());
    }
  }
  const std::string mf = o.manifest.string();
  if (!m.j.is_object()) throw InputError(mf, "(root)", "must be a JSON object");
  // Every top-level key the pipeline reads (docs/calibration.md, "The manifest"), plus what the
  // writers record and nothing reads (regenerate_default.sh's regenerate_args, the synthetic
  // campaign's truth) and free text. A misspelt option is an error, not a silent default.
  static const std::set<std::string> manifest_keys = {
      "source", "scenario", "disks", "seed", "p_ref", "iso_p_min", "ncl_p_min", "isotropic", "cycles", "shear",
      "eq7_adopted_starts", "eq7_x_max", "eq8_normalisation", "eq8_stress", "eq8_early_q_over_p",
      "hardening_source", "snapshot_stress", "network", "network_boundary_layer", "k_n", "k_t",
      "notes", "description", "comment", "regenerate_args", "truth"};
  reject_unknown_keys(m.j, manifest_keys, mf, "");
  for (const char* k : {"isotropic", "shear"})
    if (!m.j.contains(k) || !m.j[k].is_array() || m.j[k].empty())
      throw InputError(mf, k, "must be a non-empty array");
  check_manifest_inputs(m);
  Staging staging(o.out);  // nothing is written into o.out before every fit succeeded
  const fs::path work = staging.dir();
  const fs::path fits_dir = work / "fits";
  fs::create_directories(fits_dir);
  auto write = [&](const CsvTable& t, const std::string& name) {
    t.write(fits_dir / name);
    res.written.push_back("fits/" + name);
  };
  const double p_ref = m.num("p_ref", 50e3);
  const double ncl_p_min = m.num("ncl_p_min", 100e3);
  const double iso_p_min = m.num("iso_p_min", 5e3);  // below: preparation, not the tested range
  std::vector<std::string> data_files;
  json fits;

  // ---- eq. (7) from isotropic runs --------------------------------------------
  std::vector<Eq7Point> eq7pts;
  std::vector<Series> iso_runs;
  std::size_t eq7_groups = 0;  // groups of the runs so far (each run's starts are its own groups)
  json iso_seeds = json::array();  // specimen seed of each isotropic run (written if every run records one)
  bool seeds_known = true;
  for (std::size_t k = 0; k < m.j["isotropic"].size(); ++k) {
    const json& e = m.j["isotropic"][k];
    const std::string field = "isotropic[" + std::to_string(k) + "]";
    if (!e.is_object() || !e.contains("series")) throw InputError(mf, field + ".series", "is required");
    long long seed = -1;
    Series s = load_series(m, e, field, &seed);
    data_files.push_back(series_name(m, e, field));
    if (seed >= 0) iso_seeds.push_back(seed);
    else seeds_known = false;
    std::vector<double> starts;
    if (e.contains("p_starts")) {
      if (!e["p_starts"].is_array()) throw InputError(mf, field + ".p_starts", "must be an array of Pa");
      for (std::size_t i = 0; i < e["p_starts"].size(); ++i)
        starts.push_back(checked_number(e["p_starts"][i], mf, field + ".p_starts[" + std::to_string(i) + "]", 0,
                                        kMaxPressure, true));
    } else {
      starts.push_back(std::max(s.p.front(), iso_p_min));
    }
    auto pts = eq7_points(s, starts, eq7_groups);
    eq7_groups += starts.size();
    eq7pts.insert(eq7pts.end(), pts.begin(), pts.end());
    iso_runs.push_back(std::move(s));
  }
  log(o.verbose, "eq. (7): " + std::to_string(eq7pts.size()) + " points from " + std::to_string(iso_runs.size()) + " isotropic runs");
  // (fit_eq7 needs 4 points: an iso_p_min or p_starts at or above the runs' loading ended in "fit_eq7: need at
  // least 4 points, got 0", exit 1, until session 38)
  if (eq7pts.size() < 4) {
    double p_top = 0;
    for (const auto& s : iso_runs) p_top = std::max(p_top, *std::max_element(s.p.begin(), s.p.end()));
    bool all_given = true;
    for (const auto& e : m.j["isotropic"]) all_given = all_given && e.contains("p_starts");
    throw InputError(mf, all_given || !m.j.contains("iso_p_min") ? "isotropic" : "iso_p_min",
                     "the isotropic runs give " + std::to_string(eq7pts.size()) +
                         " eq. (7) loading points beyond their starting p (the runs reach p = " + format_g(p_top) +
                         " Pa at most; a run without p_starts starts at max(its first p, iso_p_min = " +
                         format_g(iso_p_min) + " Pa)): the fit needs at least 4; give starts below the runs' last p");
  }
  // Two fits of eq. (7). (i) Every start over its whole range (the previous
  // default, kept for comparison): ΔN_p/N is not a function of x alone when N(p)
  // is not a pure power law, and even for a power law the fitted n depends on
  // the range of x (eq7_implied), so (a, n) change with the starting p.
  // (ii) Adopted: the starts at the pressures of the shear tests (kappa = a/b
  // pairs a with the b measured there) over a common window of x reached from
  // every one of them, so that every group covers the same part of the law.
  const Eq7Fit e7_full = fit_eq7(eq7pts);
  std::vector<double> adopted_starts;
  if (m.j.contains("eq7_adopted_starts")) {
    if (!m.j["eq7_adopted_starts"].is_array() || m.j["eq7_adopted_starts"].empty())
      throw InputError(mf, "eq7_adopted_starts", "must be a non-empty array of starting p (Pa)");
    for (std::size_t i = 0; i < m.j["eq7_adopted_starts"].size(); ++i)
      adopted_starts.push_back(checked_number(m.j["eq7_adopted_starts"][i], mf, "eq7_adopted_starts[" + std::to_string(i) + "]",
                                              0, kMaxPressure, true));
  } else {
    for (const auto& p : eq7pts)
      if (std::find(adopted_starts.begin(), adopted_starts.end(), p.p_nominal) == adopted_starts.end())
        adopted_starts.push_back(p.p_nominal);
  }
  const std::vector<Eq7Point> sel = eq7_select_starts(eq7pts, adopted_starts);
  if (sel.size() < 6) throw InputError(mf, "eq7_adopted_starts", "fewer than 6 isotropic loading points from these starting p");
  const double x_win = m.num("eq7_x_max", eq7_common_x_max(sel));
  if (!(x_win > 0)) throw InputError(mf, "eq7_x_max", "the common window of the adopted starts is empty: give eq7_x_max in " +
                                                          range_text(manifest_number("eq7_x_max").lo, manifest_number("eq7_x_max").hi, true));
  const std::vector<Eq7Point> win = eq7_window(sel, x_win);
  {
    // the pooled fit has a, n and one N_start per start: it needs more points than that (an eq7_x_max of 1e-300
    // kept the starts' own points alone and ended in "fit_curve: 5 points cannot fit 7 parameters", exit 1,
    // until session 38)
    std::set<int> groups;
    for (const auto& p : win) groups.insert(p.group);
    if (win.size() <= 2 + groups.size())
      throw InputError(mf, m.j.contains("eq7_x_max") ? "eq7_x_max" : "eq7_adopted_starts",
                       "the window x = (p_x - p)/p <= " + format_g(x_win) + " of the adopted starts holds " +
                           std::to_string(win.size()) + " points, not more than the " +
                           std::to_string(2 + groups.size()) + " parameters of the eq. (7) fit (a, n and one N_start per " +
                           "start); the common window of these starts is x <= " + format_g(eq7_common_x_max(sel)));
  }
  const Eq7Fit e7 = fit_eq7(win, {0.3, 0.6, 1.0}, 4);
  // The model's n is bounded (its table: (0, 1]); one small specimen's eq. (7) can fall outside (session 36: a
  // 1500-disk seed gave n = 2.29). Said here with what the fit read, and before any file is written; until session
  // 36 only the check of the finished file refused it, naming microstructural.n.value of the output file.
  if (const ParameterSpec* n_row = row_outside_range(microstructural_specs(), "n", e7.pooled["n"])) {
    std::string starts;
    for (double p_start : adopted_starts) starts += (starts.empty() ? "" : ", ") + format_exact(p_start / 1e3);
    throw InputError(mf, "isotropic",
                     "the eq. (7) fit of these isotropic runs gives n = " + format_exact(e7.pooled["n"]) + " (" +
                         std::to_string(win.size()) + " points in the common window of the starts " + starts +
                         " kPa, from " + std::to_string(iso_runs.size()) + " isotropic run(s)), " +
                         outside_range_phrase(*n_row) + ": one small specimen's eq. (7) scatters (docs/dem.md, RVE study); " +
                         "pool more isotropic runs (more \"isotropic\" entries, regenerate_default.sh --extra-isotropic)");
  }
  // The same common window from every start (per-start values in the window).
  const Eq7Fit e7_win_all = fit_eq7(eq7_window(eq7pts, eq7_common_x_max(eq7pts)), {0.3, 0.6, 1.0}, 4);
  // Isotropic laws: what the x range and the shape of N(p) alone do to (a, n).
  std::vector<double> ip, iN;
  {
    std::vector<std::pair<double, double>> pn;
    for (const auto& p : eq7pts) pn.push_back({p.p_x, p.N_x});
    std::sort(pn.begin(), pn.end());
    pn.erase(std::unique(pn.begin(), pn.end(), [](const auto& a, const auto& b) { return a.first == b.first; }), pn.end());
    for (const auto& [pp, nn] : pn) { ip.push_back(pp); iN.push_back(nn); }
  }
  const double p_ref_7 = p_ref;
  const FitResult pow_law = fit_isotropic_law(ip, iN, p_ref_7);
  const FitResult jam_law = fit_jamming_law(ip, iN, p_ref_7);
  {
    // p_start: the nominal start (manifest p_starts); p_start_measured: the start state (origin of x)
    CsvTable t({"p_start", "p_x", "x", "dNp_over_N", "adopted", "p_start_measured", "run_group"});
    for (std::size_t i = 0; i < eq7pts.size(); ++i) {
      const bool in = std::find(adopted_starts.begin(), adopted_starts.end(), eq7pts[i].p_nominal) != adopted_starts.end() &&
                      eq7pts[i].x <= x_win * (1 + 1e-9);
      t.add_row({eq7pts[i].p_nominal, eq7pts[i].p_x, eq7pts[i].x, e7_full.y[i], in ? 1.0 : 0.0, eq7pts[i].p_start,
                 static_cast<double>(eq7pts[i].group)});
    }
    write(t, "fig12_eq7_points.csv");
    // The curves on a log grid over the points' positive x, with the adopted fit's
    // window x_win on the grid: `in_fit_range` marks x <= x_win (where the adopted
    // fit was fitted), `beyond_fit_range` x >= x_win (its extrapolation; both 1 at
    // x_win so that the two pieces join).
    CsvTable c({"x", "fit", "fit_all_starts_full_range", "paper", "in_fit_range", "beyond_fit_range"});
    double xmax = 0, xmin = 0;
    for (const auto& p : eq7pts) {
      xmax = std::max(xmax, p.x);
      if (p.x > 0 && (xmin == 0 || p.x < xmin)) xmin = p.x;
    }
    std::vector<double> xs;
    if (xmax > 0) {
      xmin = std::min(xmin, x_win);
      for (int i = 0; i <= 200; ++i) xs.push_back(xmin * std::pow(xmax / xmin, i / 200.0));
      if (x_win < xmax) xs.push_back(x_win);
      std::sort(xs.begin(), xs.end());
    }
    for (const double x : xs)
      c.add_row({x, e7.pooled["a"] * std::pow(x, e7.pooled["n"]), e7_full.pooled["a"] * std::pow(x, e7_full.pooled["n"]),
                 kPaperA7 * std::pow(x, kPaperN7), x <= x_win ? 1.0 : 0.0, x >= x_win ? 1.0 : 0.0});
    write(c, "fig12_eq7_curve.csv");
    // per start: whole range, common window, and what the isotropic laws imply for the same x
    CsvTable ps({"p_start", "x_max", "a", "a_ci95_half", "n", "n_ci95_half", "r2", "x_window", "a_window", "a_window_ci95_half",
                 "n_window", "n_window_ci95_half", "n_implied_power_law", "a_implied_jamming_law", "n_implied_jamming_law",
                 "n_implied_power_law_window", "a_implied_jamming_law_window", "n_implied_jamming_law_window"});
    const double xw_all = eq7_common_x_max(eq7pts);
    auto powN = [&](double p) { return pow_law["N_ref"] * std::pow(p / p_ref_7, pow_law["beta"]); };
    auto jamN = [&](double p) { return jam_law["N_c"] + jam_law["c"] * std::pow(p / p_ref_7, jam_law["gamma"]); };
    json per = json::array();
    for (std::size_t i = 0; i < e7_full.starts.size(); ++i) {
      const double p0 = e7_full.starts[i];
      std::vector<double> xs, xsw;
      for (const auto& p : eq7pts)
        if (p.p_nominal == p0) { xs.push_back(p.x); if (p.x <= xw_all * (1 + 1e-9)) xsw.push_back(p.x); }
      const auto& f = e7_full.per_start[i];
      std::size_t w = e7_win_all.starts.size();
      for (std::size_t k = 0; k < e7_win_all.starts.size(); ++k)
        if (e7_win_all.starts[k] == p0) w = k;
      const Eq7Implied ipw = eq7_implied(powN, p0, xs), ijm = eq7_implied(jamN, p0, xs);
      const Eq7Implied ipw_w = eq7_implied(powN, p0, xsw), ijm_w = eq7_implied(jamN, p0, xsw);
      const double aw = w < e7_win_all.starts.size() ? e7_win_all.per_start[w].value[0] : 0.0;
      const double awh = w < e7_win_all.starts.size() ? e7_win_all.per_start[w].ci95_half[0] : 0.0;
      const double nw = w < e7_win_all.starts.size() ? e7_win_all.per_start[w].value[1] : 0.0;
      const double nwh = w < e7_win_all.starts.size() ? e7_win_all.per_start[w].ci95_half[1] : 0.0;
      ps.add_row({p0, xs.empty() ? 0.0 : *std::max_element(xs.begin(), xs.end()), f.value[0], f.ci95_half[0], f.value[1],
                  f.ci95_half[1], f.r2, xw_all, aw, awh, nw, nwh, ipw.n, ijm.a, ijm.n, ipw_w.n, ijm_w.a, ijm_w.n});
      per.push_back({{"p_start", p0}, {"a", pjson(f.value[0], f.ci_low(0), f.ci_high(0))}, {"n", pjson(f.value[1], f.ci_low(1), f.ci_high(1))},
                     {"r2", f.r2}, {"n_implied_power_law", ipw.n}, {"a_implied_jamming_law", ijm.a}, {"n_implied_jamming_law", ijm.n},
                     {"window_x_max", xw_all}, {"window_fitted", w < e7_win_all.starts.size()}, {"a_window", aw}, {"n_window", nw}});
    }
    write(ps, "eq7_per_start.csv");
    fits["eq7_per_start"] = per;
  }
  auto eq7_json = [&](const Eq7Fit& f, const std::vector<Eq7Point>& pts) {
    FitResult an = f.pooled;  // report a, n (the N_start of each group are nuisance parameters)
    an.names.resize(2);
    an.value.resize(2);
    an.std_error.resize(2);
    an.ci95_half.resize(2);
    an.covariance.clear();
    json j = fit_json(an);
    std::vector<double> pred, y;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      pred.push_back(f.pooled["a"] * std::pow(pts[i].x, f.pooled["n"]));
      y.push_back(f.y[i]);
    }
    j["r2"] = r_squared(y, pred);  // of Delta N_p / N, not of N
    j["r2_of_N"] = f.pooled.r2;
    j["formula"] = "dN_p/N = a ((p_x - p)/p)^n";
    j["starting_p"] = f.starts;
    if (!f.pooled.converged) res.warnings.push_back("eq. (7) fit did not converge: " + f.pooled.status);
    return j;
  };
  fits["eq7"] = eq7_json(e7, win);
  fits["eq7"]["adopted_starts"] = adopted_starts;
  if (seeds_known) fits["eq7"]["isotropic_seeds"] = iso_seeds;
  fits["eq7"]["x_max"] = x_win;
  fits["eq7"]["choice"] = "starts at the pressures of the shear tests, common window of (p_x - p)/p reached from every one of them";
  fits["eq7"]["data"] = "fits/fig12_eq7_points.csv (adopted = 1), fits/eq7_per_start.csv";
  fits["eq7_all_starts_full_range"] = eq7_json(e7_full, eq7pts);
  fits["eq7_all_starts_common_window"] = eq7_json(e7_win_all, eq7_window(eq7pts, eq7_common_x_max(eq7pts)));
  fits["eq7_all_starts_common_window"]["x_max"] = eq7_common_x_max(eq7pts);
  fits["isotropic_power_law"] = fit_json(pow_law);
  fits["isotropic_jamming_law"] = fit_json(jam_law);
  fits["isotropic_jamming_law"]["formula"] = "N = N_c + c (p/p_ref)^gamma (hold ends on the loading branch)";

  // ---- isotropic law, elasticity, hardening, NCL (cycles run) -----------------
  const Series* cyc = nullptr;
  Series cyc_owned;
  if (m.j.contains("cycles")) {
    cyc_owned = load_series(m, m.j["cycles"], "cycles");
    cyc = &cyc_owned;
    data_files.push_back(series_name(m, m.j["cycles"], "cycles"));
  } else {
    cyc = &*std::max_element(iso_runs.begin(), iso_runs.end(), [](const Series& a, const Series& b) {
      return a.p.back() / a.p.front() < b.p.back() / b.p.front();
    });
    res.warnings.push_back("no 'cycles' run in the manifest: elasticity and Cam-clay kappa cannot be measured from unloading");
  }
  std::vector<double> lp, lN;
  for (auto i : loading_branch(cyc->p))
    if (cyc->p[i] >= iso_p_min * (1 - 1e-9) && (lp.empty() || cyc->p[i] > lp.back())) {
      lp.push_back(cyc->p[i]);
      lN.push_back(cyc->Z[i]);
    }
  if (lp.size() < 4) throw InputError(cyc->file, "p", "fewer than 4 loading points above iso_p_min");
  const FitResult iso_law = fit_isotropic_law(lp, lN, p_ref);
  // Unloading branches need every row: with "reduce", read the file again without it.
  Series cyc_rows;
  const Series* cyc_full = cyc;
  if (m.j.contains("cycles") && m.j["cycles"].is_object() && m.j["cycles"].contains("reduce")) {
    json e = m.j["cycles"];
    e.erase("reduce");
    cyc_rows = load_series(m, e, "cycles");
    cyc_full = &cyc_rows;
  }
  auto branches = unload_branches(*cyc_full);
  branches.erase(std::remove_if(branches.begin(), branches.end(), [](const UnloadBranch& b) { return !(b.K_2d > 0); }),
                 branches.end());
  double K2d_ref = 0, m_K = 0, kappa_mcc = 0;
  FitResult Klaw;
  bool have_K = false;
  {
    // points: the rows each branch's fits used; 2 = measured between its hold ends (UnloadBranch::from_hold_ends)
    CsvTable t({"p_max", "p_min", "p_mean", "K_2d", "kappa_e", "N_max", "eps_v_max", "points"});
    std::size_t from_hold_ends = 0;
    for (const auto& b : branches) {
      t.add_row({b.p_max, b.p_min, b.p_mean, b.K_2d, b.kappa_e, b.N_max, b.eps_v_max, double(b.points)});
      kappa_mcc += b.kappa_e / branches.size();
      from_hold_ends += b.from_hold_ends ? 1 : 0;
    }
    if (!branches.empty()) write(t, "unload_branches.csv");
    if (from_hold_ends > 0)
      res.warnings.push_back(std::to_string(from_hold_ends) + " of " + std::to_string(branches.size()) +
                             " unloading branches measured between their hold ends (the unloading took fewer than 4 "
                             "output rows): secant moduli, no tangents");
  }
  if (branches.size() >= 3) {
    std::vector<double> pm, K;  // one modulus per unloading branch, at its geometric-mean p
    for (const auto& b : branches) {
      pm.push_back(b.p_mean);
      K.push_back(b.K_2d);
    }
    Klaw = fit_isotropic_law(pm, K, p_ref);  // same power-law form
    Klaw.names = {"K2d_ref", "m_K"};
    K2d_ref = Klaw.value[0];
    m_K = std::clamp(Klaw.value[1], 0.0, 1.0);
    have_K = true;
  } else if (branches.size() == 2) {
    m_K = std::clamp(std::log(branches[1].K_2d / branches[0].K_2d) / std::log(branches[1].p_mean / branches[0].p_mean), 0.0, 1.0);
    K2d_ref = branches[0].K_2d * std::pow(p_ref / branches[0].p_mean, m_K);
    res.warnings.push_back("only 2 unloading branches: K_2d(p) through both, no interval");
    have_K = true;
  } else if (branches.size() >= 1) {
    K2d_ref = branches.front().K_2d * std::pow(p_ref / branches.front().p_mean, 0.5);
    m_K = 0.5;
    res.warnings.push_back("fewer than 3 unloading branches: m_K fixed at 0.5, K scaled from one branch");
    have_K = true;
  } else {
    // Loading tangent as an (under-)estimate of the elastic modulus.
    const std::size_t n = lp.size();
    std::vector<double> ev;
    for (auto i : loading_branch(cyc->p)) ev.push_back(cyc->eps_v[i]);
    K2d_ref = p_ref / std::max(1e-12, local_slope(lp, ev, n / 2, lp[n / 2] * 0.5) * p_ref);
    m_K = 0.5;
    res.warnings.push_back("no unloading branch: K_ref from the loading tangent, m_K fixed at 0.5 (not measured)");
  }
  // Plastic volumetric strain along the loading branch and the hardening slope.
  const auto epvp = plastic_volumetric_strain(*cyc, K2d_ref, m_K, p_ref);
  std::vector<double> hx, hy;
  {
    if (cyc->dropped) res.warnings.push_back(std::to_string(cyc->dropped) + " rows with p <= 0 dropped from " + cyc->file);
    CsvTable t({"p", "e", "coordination", "eps_v", "eps_v_p", "loading"});
    const auto idx = loading_branch(cyc->p);
    std::vector<bool> is_loading(cyc->size(), false);
    for (auto i : idx) is_loading[i] = true;
    for (std::size_t i = 0; i < cyc->size(); ++i) {
      t.add_row({cyc->p[i], cyc->e[i], cyc->Z[i], cyc->eps_v_e[i], epvp[i], is_loading[i] ? 1.0 : 0.0});
      if (is_loading[i] && cyc->p[i] >= iso_p_min * (1 - 1e-9)) { hx.push_back(epvp[i]); hy.push_back(std::log(cyc->Z[i])); }
    }
    write(t, "fig02_isotropic.csv");
  }
  const FitResult hard = fit_line(hx, hy);
  const Ncl ncl = fit_ncl(*cyc, ncl_p_min);
  {
    CsvTable t({"p", "N_fit", "e_ncl"});
    for (int i = 0; i <= 100; ++i) {
      const double p = lp.front() * std::pow(lp.back() / lp.front(), i / 100.0);
      t.add_row({p, iso_law[ "N_ref"] * std::pow(p / p_ref, iso_law["beta"]), ncl.e_N - ncl.lambda * std::log(p / 1e3)});
    }
    write(t, "fig02_isotropic_fit.csv");
  }

  // ---- shearing: eq. (8), mobilized plane, peak, stress-dilatancy ---------------
  std::vector<Eq8Point> eq8pts;
  std::vector<ShearSummary> summaries;
  std::vector<double> G_list, G_p;
  CsvTable mob({"p", "eps_1", "q_over_p", "phi_mo_deg", "tau_over_sigma", "theta_bar_deg", "theta_bar_se_deg",
                "phi_c_bar_deg", "delta_deg", "dilatancy", "tan108_phi_c", "tan108_theta"});
  std::vector<double> e2x, e2y, e3x, e3y, deltas;
  std::size_t pair_run = 0;
  double best_dp = 1e300;
  std::vector<std::vector<ContactSnapshot>> shear_snaps;
  std::vector<Series> shear_series;
  // hydrostatic snapshot of each shear run (network moduli): the file and its name in the manifest
  std::vector<std::pair<fs::path, std::string>> net_start_files;
  std::vector<long long> shear_seeds;     // seed of each shear run (-1: not recorded)
  std::vector<bool> shear_pooled;         // "pooled": true (a run of another seed, on purpose)
  std::vector<std::string> shear_names;   // each run's series as the manifest names it (relative to it)
  const std::string eq8_stress = m.str("eq8_stress", "contact");
  if (eq8_stress != "contact" && eq8_stress != "walls") throw InputError(mf, "eq8_stress", "must be \"contact\" or \"walls\"");
  const bool eq8_contact = eq8_stress == "contact";
  // the stress of a sheared snapshot for Figs. 6-10 and eqs. (2), (3): its contact (Love-Weber) stress when the
  // snapshot has it (manifest "snapshot_stress": "contact" | "walls"), else the walls. The header's wall
  // stresses are those of one step and swing with the stick-slip (5651 disks, ramped start: sigma_1/sigma_3
  // 0.86-4.38 over the snapshots of one run, Love-Weber 1.26-1.86), so the largest wall ratio is a spike.
  const std::string snapshot_stress = m.str("snapshot_stress", "contact");
  if (snapshot_stress != "contact" && snapshot_stress != "walls")
    throw InputError(mf, "snapshot_stress", "must be \"contact\" or \"walls\"");
  // (sigma_1, sigma_3) of a snapshot: its contact stress when asked for and present, else the walls
  const auto contact_or_walls = [](const ContactSnapshot& sn, bool contact) {
    if (contact && sn.meta.count("sigma_1_contact") && sn.meta.count("sigma_3_contact"))
      return std::pair<double, double>{sn.number("sigma_1_contact"), sn.number("sigma_3_contact")};
    return std::pair<double, double>{sn.number("sigma_1"), sn.number("sigma_3")};
  };
  const bool snapshot_contact = snapshot_stress == "contact";
  const auto stress_of = [&](const ContactSnapshot& sn) { return contact_or_walls(sn, snapshot_contact); };
  // A snapshot of a compressed specimen: both principal stresses it is analysed with > 0 (a
  // snapshot of a gas or a stage without contacts would give an infinite sigma_1/sigma_3 and
  // tau/sigma_N, which the calibration file then refuses, far from the cause).
  const auto require_compressed = [&](const ContactSnapshot& sn, bool contact) {
    const bool c = contact && sn.meta.count("sigma_1_contact") && sn.meta.count("sigma_3_contact");
    const auto [a1, a3] = contact_or_walls(sn, contact);
    for (const auto& [key, v] : {std::pair<std::string, double>{c ? "sigma_1_contact" : "sigma_1", a1},
                                 std::pair<std::string, double>{c ? "sigma_3_contact" : "sigma_3", a3}})
      if (!(v > 0))
        throw InputError(sn.source, key,
                         "is " + format_g(v) + " Pa: the fabric analysis needs a compressed specimen (both principal stresses > 0)");
  };
  for (std::size_t k = 0; k < m.j["shear"].size(); ++k) {
    const json& e = m.j["shear"][k];
    const std::string field = "shear[" + std::to_string(k) + "]";
    if (!e.is_object() || !e.contains("series")) throw InputError(mf, field + ".series", "is required");
    long long seed = -1;
    Series s = load_series(m, e, field, &seed);
    data_files.push_back(series_name(m, e, field));
    shear_names.push_back(data_files.back());
    // provenance.seed is the manifest's "seed": the seed of the set's shear runs. An entry with
    // "pooled": true is a run of another specimen (seed) pooled into the fits on purpose
    // (regenerate_default.sh --extra-shear): its own seed is recorded in fits.shear[k].seed, no warning.
    bool pooled = false;
    if (e.contains("pooled")) {
      if (!e["pooled"].is_boolean()) throw InputError(mf, field + ".pooled", "must be true or false");
      pooled = e["pooled"].get<bool>();
    }
    if (!pooled && seed >= 0 && m.j.contains("seed") && m.j["seed"].is_number_integer() &&
        m.j["seed"].get<long long>() != seed)
      res.warnings.push_back(mf + ": seed " + m.j["seed"].dump() + " (provenance.seed) but " + field + " is seed " +
                             std::to_string(seed) + " (mark a run of another seed pooled into the fits \"pooled\": true)");
    shear_seeds.push_back(seed);
    shear_pooled.push_back(pooled);
    ShearSummary sum = summarize_shear(s);
    // A shear run shears: an isotropic series given as one (session 38) ended in "fit_line: all x are equal"
    // (exit 1) where its eps_1 - eps_3 never changed, or, from the DEM's isotropic run, in a Cam-clay lambda of
    // 7.7e28 refused as outside its range. Peak q/p below 0.1 (sigma_1/sigma_3 < 1.1): no peak, critical state
    // or fabric change to fit.
    constexpr double kMinShearPeakQOverP = 0.1;
    if (!(sum.q_over_p_peak >= kMinShearPeakQOverP))
      throw InputError(mf, field + ".series",
                       s.file + " does not shear: its peak q/p is " + format_g(sum.q_over_p_peak) + " (sigma_1/sigma_3 " +
                           format_g(sum.R_peak) + "), below " + format_g(kMinShearPeakQOverP) +
                           ": an isotropic series, or the wrong stages (for a microplast-dem shear run, \"stages\": "
                           "[\"shear\"])");
    write(running_mean_table(m, e, field, 0.0025), "dem_shear_" + std::to_string(k) + "_running_mean.timeseries.csv");
    summaries.push_back(sum);
    const double G = initial_shear_modulus(s);
    if (G > 0) { G_list.push_back(G); G_p.push_back(sum.p); }
    {
      CsvTable t({"eps_1", "eps_3", "eps_v", "stress_ratio", "q_over_p"});
      for (std::size_t i = 0; i < s.size(); ++i)
        t.add_row({s.eps_1[i] - s.eps_1[0], s.eps_3[i] - s.eps_3[0], s.eps_v[i] - s.eps_v[0],
                   s.sigma_3[i] > 0 ? s.sigma_1[i] / s.sigma_3[i] : 0.0, s.q[i] / s.p[i]});
      write(t, "fig03_shear_" + std::to_string(k) + ".csv");
    }
    std::vector<ContactSnapshot> snaps;
    if (!e.contains("snapshots") || !e["snapshots"].is_array() || e["snapshots"].size() < 2)
      throw InputError(mf, field + ".snapshots", "needs at least 2 contact snapshots (hydrostatic reference first)");
    for (std::size_t i = 0; i < e["snapshots"].size(); ++i) {
      const json& sn = e["snapshots"][i];
      const std::string fi = field + ".snapshots[" + std::to_string(i) + "]";
      if (!sn.is_string()) throw InputError(mf, fi, "must be a file name");
      snaps.push_back(read_contact_snapshot(m.input(sn.get<std::string>(), fi)));
      require_fabric_contacts(snaps.back());
      if (snaps.size() == 1) net_start_files.push_back({m.dir / sn.get<std::string>(), sn.get<std::string>()});
      data_files.push_back(sn.get<std::string>());
    }
    // The first snapshot is the hydrostatic reference of eq. (8) and Figs. 6-9: its wall stresses
    // (servo-controlled in a hold) must each be within kEq7StartTolerance (2 %, the servo's accuracy)
    // of their mean (since session 26; a reversed list gave kappa 4.08 instead of 1.32). The walls,
    // not the contact stress: in the DEM's holds the Love-Weber principal values differ by 4-6 % of p.
    {
      const auto walls_off = [](const ContactSnapshot& sn) {
        const double a = sn.number("sigma_1"), b = sn.number("sigma_3");
        return std::fabs(a - b) / std::fabs(a + b);
      };
      const double off = walls_off(snaps.front());
      if (!(off <= kEq7StartTolerance)) {
        std::string hint;
        for (std::size_t i = 1; i < snaps.size() && hint.empty(); ++i)
          if (walls_off(snaps[i]) <= kEq7StartTolerance)
            hint = "; snapshots[" + std::to_string(i) + "] ('" + e["snapshots"][i].get<std::string>() + "') is hydrostatic";
        throw InputError(mf, field + ".snapshots[0]",
                         "'" + e["snapshots"][0].get<std::string>() + "' is not a hydrostatic state: its wall stresses sigma_1 = " +
                             format_g(snaps.front().number("sigma_1")) + " Pa and sigma_3 = " +
                             format_g(snaps.front().number("sigma_3")) + " Pa differ from their mean by " +
                             format_g(100 * off, 3) + " % (allowed: " + format_g(100 * kEq7StartTolerance) +
                             " %); the first snapshot of a shear run must be its hydrostatic state (start of shearing)" + hint);
      }
    }
    const auto& ref = snaps.front();
    for (std::size_t i = 0; i < snaps.size(); ++i) {
      const auto& sn = snaps[i];
      require_compressed(sn, snapshot_contact);
      if (i > 0) require_compressed(sn, eq8_contact);
      const auto [s1, s3] = stress_of(sn);
      // eq. (8): q/p of the contact (Love-Weber) stress of the same contacts when the
      // snapshot has it (manifest "eq8_stress": "contact" | "walls"), else the walls
      if (i > 0) {
        const auto [e1, e3] = contact_or_walls(sn, eq8_contact);
        eq8pts.push_back(eq8_point(ref.contacts, sn.contacts, e1, e3));
      }
      const double qp = 2 * (s1 - s3) / (s1 + s3);
      if (i == 0 || qp < 0.05) continue;
      const MobilizedPlaneStats ms = mobilized_plane_stats(sn.contacts, s1, s3);
      // dilatancy at the snapshot from the series: d eps_3 / d eps_1 over +-1.5 % of the test
      const double e1 = sn.number("eps_1");
      std::size_t near = 0;
      for (std::size_t j = 0; j < s.size(); ++j)
        if (std::fabs(s.eps_1[j] - e1) < std::fabs(s.eps_1[near] - e1)) near = j;
      const double hw = 0.1 * (s.eps_1.back() - s.eps_1.front());
      const double d3 = local_slope(s.eps_1, s.eps_3, near, hw);
      const double dil = mobilized_dilatancy(1.0, d3, ms.phi_mo_deg);
      mob.add_row({0.5 * (s1 + s3), e1, qp, ms.phi_mo_deg, ms.stress_ratio, ms.theta_bar_deg, ms.theta_bar_se_deg,
                   ms.phi_c_bar_deg, ms.delta_deg, dil, std::tan(1.08 * ms.phi_c_bar_deg * kDeg),
                   std::tan(1.08 * ms.theta_bar_deg * kDeg)});
      e2x.push_back(ms.phi_c_bar_deg * kDeg);
      e2y.push_back(ms.stress_ratio);
      e3x.push_back(ms.theta_bar_deg * kDeg);
      e3y.push_back(dil);
      deltas.push_back(ms.delta_deg);
    }
    shear_snaps.push_back(std::move(snaps));
    shear_series.push_back(std::move(s));
  }
  // The run of Figs. 6-9: the one closest to pair_analysis_p; among the runs within the servo's
  // accuracy (kEq7StartTolerance, 2 %) of that closest pressure, the first listed. With several seeds
  // at one pressure their mean p differ by noise (0.1-0.3 %), so the nearest alone would pick a seed at
  // random; the first listed is the set's own run (regenerate_default.sh lists the pooled ones after it).
  for (const auto& sm : summaries) best_dp = std::min(best_dp, std::fabs(sm.p - o.pair_analysis_p));
  for (std::size_t k = 0; k < summaries.size(); ++k)
    if (std::fabs(summaries[k].p - o.pair_analysis_p) <= best_dp + kEq7StartTolerance * o.pair_analysis_p) {
      pair_run = k;
      break;
    }
  write(mob, "fig10_mobilized.csv");
  const Eq8Fit e8 = fit_eq8(eq8pts);
  {
    CsvTable t({"p", "q_over_p", "dNq_fourier", "dNq_bins", "N_bin", "N_total", "per_bin", "total", "per_bin_counts", "a"});
    for (const auto& p : eq8pts)
      t.add_row({p.p, p.q_over_p, p.dNq_fourier, p.dNq_bins, p.N_bin, p.N_total, p.dNq_fourier / p.N_bin,
                 p.dNq_fourier / p.N_total, p.dNq_bins / p.N_bin, p.a});
    write(t, "fig13_eq8_points.csv");
    double xmax = 0;
    for (const auto& p : eq8pts) xmax = std::max(xmax, p.q_over_p);
    CsvTable c({"q_over_p", "fit_per_bin", "fit_total", "paper"});
    for (int i = 0; i <= 50; ++i) {
      const double x = xmax * i / 50.0;
      c.add_row({x, e8.per_bin.value[0] * x, e8.total.value[0] * x, kPaperB8 * x});
    }
    write(c, "fig13_eq8_curve.csv");
  }
  const double a7 = e7.pooled["a"], a7_se = e7.pooled.std_error[0], n7 = e7.pooled["n"];
  const Ratio k_bin = ratio_ci(a7, a7_se, e8.per_bin.value[0], e8.per_bin.std_error[0]);
  const Ratio k_tot = ratio_ci(a7, a7_se, e8.total.value[0], e8.total.std_error[0]);
  // Settle the normalisation by the data: eq. (10) with associated flow peaks at
  // q/p = kappa (n/(1-n))^n; compare with the DEM's peak q/p.
  double qp_peak = 0;
  for (const auto& s : summaries) qp_peak += s.q_over_p_peak / summaries.size();
  auto implied = [&](double kappa) { return kappa * std::pow(n7 / (1 - n7), n7); };
  // The normalisation is the total of the rose unless the manifest says
  // otherwise ("eq8_normalisation": "total" | "per_bin"): only it reproduces the
  // paper's b = 0.012 and kappa = 0.813 in size (docs/calibration.md). The
  // implied associated peaks are reported, not used to choose: with n near 1,
  // kappa (n/(1-n))^n grows without bound and says nothing about the data.
  const std::string norm = m.str("eq8_normalisation", "total");
  if (norm != "total" && norm != "per_bin") throw InputError(mf, "eq8_normalisation", "must be \"total\" or \"per_bin\"");
  const bool adopt_total = norm == "total";
  const Ratio k_adopt = adopt_total ? k_tot : k_bin;
  fits["eq8"] = {{"b_per_bin", pjson(e8.per_bin.value[0], e8.per_bin.ci_low(0), e8.per_bin.ci_high(0))},
                 {"b_total", pjson(e8.total.value[0], e8.total.ci_low(0), e8.total.ci_high(0))},
                 {"b_per_bin_raw_counts", pjson(e8.per_bin_counts.value[0], e8.per_bin_counts.ci_low(0), e8.per_bin_counts.ci_high(0))},
                 {"r2", e8.per_bin.r2},
                 {"r2_raw_counts", e8.per_bin_counts.r2},
                 {"n_points", eq8pts.size()},
                 {"stress", eq8_contact ? "q/p of the Love-Weber contact stress of each snapshot" : "q/p of the wall stresses"},
                 {"formula", "dN_q/N = b q/p; dN_q = [N(90)-N_ref(90)] + [N_ref(0)-N(0)] from the 2nd-order Fourier fits"},
                 {"normalisations", "per_bin: N = circle radius N0 (count per 10-degree bin); total: N = sum of the 360-degree rose = 36 N0 = 2 N_c"},
                 {"data", "fits/fig13_eq8_points.csv"}};
  {
    // Is the line through the origin supported? A free intercept, and the
    // early snapshots alone (q/p <= eq8_early_q_over_p, default 0.5).
    std::vector<double> x, yt, xe, yte, yb, ybe;
    const double qe = m.num("eq8_early_q_over_p", 0.5);
    for (const auto& p : eq8pts) {
      x.push_back(p.q_over_p);
      yt.push_back(p.dNq_fourier / p.N_total);
      yb.push_back(p.dNq_fourier / p.N_bin);
      if (p.q_over_p <= qe) { xe.push_back(p.q_over_p); yte.push_back(p.dNq_fourier / p.N_total); ybe.push_back(p.dNq_fourier / p.N_bin); }
    }
    if (x.size() >= 3) {
      const FitResult l = fit_line(x, yt);
      fits["eq8"]["total_with_intercept"] = {{"intercept", pjson(l.value[0], l.ci_low(0), l.ci_high(0))},
                                             {"slope", pjson(l.value[1], l.ci_low(1), l.ci_high(1))}, {"r2", l.r2}};
    }
    fits["eq8"]["early_q_over_p_max"] = qe;
    fits["eq8"]["early_points"] = xe.size();
    if (xe.size() >= 2) {
      const FitResult ft = fit_proportional(xe, yte), fb = fit_proportional(xe, ybe);
      fits["eq8"]["b_total_early"] = pjson(ft.value[0], ft.ci_low(0), ft.ci_high(0));
      fits["eq8"]["b_per_bin_early"] = pjson(fb.value[0], fb.ci_low(0), fb.ci_high(0));
    }
  }
  fits["kappa"] = {{"per_bin", pjson(k_bin.value, k_bin.ci_low, k_bin.ci_high)},
                   {"total", pjson(k_tot.value, k_tot.ci_low, k_tot.ci_high)},
                   {"adopted", adopt_total ? "total" : "per_bin"},
                   {"dem_peak_q_over_p", qp_peak},
                   {"implied_peak_q_over_p_per_bin", implied(k_bin.value)},
                   {"implied_peak_q_over_p_total", implied(k_tot.value)},
                   {"paper", kPaperKappa}};

  // ---- elasticity: K from unloading, G and nu from the contact network ---------
  // The DEM's elastic shear range (gamma ~ 1e-5) is far below the output
  // spacing of the shear runs: their first rows are already plastic (the
  // secant G of the first rows is kept as `G_initial_secant_ref`, a lower
  // bound). G and nu come from the small-strain stiffness of the contact
  // network of the snapshots (network.hpp: affine and relaxed), and the
  // network's K_2d is checked against the unloading K_2d of the DEM.
  double nu = 0.2, G_ref = 0;
  bool nu_measured = false;
  double G_secant_ref = 0;
  for (std::size_t i = 0; i < G_list.size(); ++i) G_secant_ref += G_list[i] * std::pow(p_ref / G_p[i], m_K) / G_list.size();
  NetworkOptions nopt;
  nopt.k_n = m.num("k_n", 9.0e9);
  nopt.k_t = m.num("k_t", 3.0e8);
  nopt.boundary_layer = m.num("network_boundary_layer", 0.0);
  std::vector<std::pair<fs::path, std::string>> net_files = net_start_files;  // (file, its name in the manifest)
  std::map<std::string, fs::path> net_packing;  // contacts file -> DEM packing file (x y r per line, id = line)
  if (m.j.contains("network")) {
    if (!m.j["network"].is_array()) throw InputError(mf, "network", "must be an array of contact snapshot files");
    for (std::size_t k = 0; k < m.j["network"].size(); ++k) {
      const json& v = m.j["network"][k];
      const std::string fld = "network[" + std::to_string(k) + "]";
      if (v.is_string()) {
        net_files.push_back({m.input(v.get<std::string>(), fld), v.get<std::string>()});
      } else if (v.is_object() && v.contains("contacts") && v["contacts"].is_string() && v.contains("packing") &&
                 v["packing"].is_string()) {
        net_files.push_back({m.input(v["contacts"].get<std::string>(), fld + ".contacts"), v["contacts"].get<std::string>()});
        net_packing[net_files.back().first.string()] = m.input(v["packing"].get<std::string>(), fld + ".packing");
      } else {
        throw InputError(mf, fld, "must be a <name>.contacts.csv file name or {\"contacts\": file, \"packing\": file}");
      }
    }
  }
  // A DEM packing file: '#' comments, then "x y r" per line, the line number is the particle id.
  auto read_packing = [&](const fs::path& f) {
    std::ifstream in(f);
    if (!in) throw InputError(f.string(), "(file)", "cannot open the packing");
    std::vector<Particle> ps;
    std::string line;
    std::size_t row = 0;
    while (std::getline(in, line)) {
      ++row;
      if (line.empty() || line[0] == '#') continue;
      std::istringstream ls(line);
      Particle q;
      if (!(ls >> q.x >> q.y >> q.r) || !(q.r > 0))
        throw InputError(f.string(), "line " + std::to_string(row), "expected 'x y r' with r > 0");
      q.id = static_cast<std::int64_t>(ps.size());
      ps.push_back(q);
    }
    return ps;
  };
  std::vector<double> net_p, net_G, net_K, net_nu, net_nu2, net_G2;
  {
    CsvTable t({"p", "K2d_affine", "G_affine", "nu_affine", "K2d_relaxed", "G_relaxed", "nu_relaxed", "K2d_dem_unloading",
                "contacts", "sliding", "free_particles", "boundary_particles", "K2d_relaxed_sliding_free",
                "G_relaxed_sliding_free", "nu_relaxed_sliding_free", "G_relaxed_layer2", "nu_relaxed_layer2"});
    for (const auto& [f, fname] : net_files) {
      std::string pf = f.string();
      const bool from_packing = net_packing.count(f.string()) > 0;
      if (from_packing) {
        pf = net_packing[f.string()].string();
      } else {
        const auto pos = pf.rfind(".contacts.csv");
        if (pos == std::string::npos) throw InputError(mf, "network", f.string() + ": expected a <name>.contacts.csv file");
        pf.replace(pos, std::string(".contacts.csv").size(), ".particles.csv");
      }
      if (!fs::exists(pf)) {
        // the hydrostatic snapshots of the shear runs are tried silently; listed ones must have their particles
        if (std::none_of(net_start_files.begin(), net_start_files.end(), [&](const auto& s) { return s.first == f; }))
          res.warnings.push_back("network moduli: " + pf + " missing, snapshot skipped");
        continue;
      }
      const ContactSnapshot sn = read_contact_snapshot(f);
      const auto parts = from_packing ? read_packing(pf) : read_particles(pf);
      const NetworkModuli nm = network_moduli(sn, parts, nopt);
      // sensitivity to the wall layer held affine: twice as thick
      NetworkOptions o2 = nopt;
      double dmax = 0;
      for (const auto& q : parts) dmax = std::max(dmax, 2 * q.r);
      o2.boundary_layer = 2 * (nopt.boundary_layer > 0 ? nopt.boundary_layer : dmax);
      const NetworkModuli nm2 = network_moduli(sn, parts, o2);
      net_nu2.push_back(nm2.nu);
      net_G2.push_back(nm2.G);
      const double pp = 0.5 * (sn.number("sigma_1") + sn.number("sigma_3"));
      const double Kdem = K2d_ref * std::pow(pp / p_ref, m_K);
      t.add_row({pp, nm.K2d_affine, nm.G_affine, nm.nu_affine, nm.K2d, nm.G, nm.nu, Kdem, double(nm.contacts),
                 double(nm.sliding), double(nm.free_particles), double(nm.boundary_particles), nm.K2d_sliding_free,
                 nm.G_sliding_free, nm.nu_sliding_free, nm2.G, nm2.nu});
      net_p.push_back(pp);
      net_G.push_back(nm.G);
      net_K.push_back(nm.K2d);
      net_nu.push_back(nm.nu);
      // the name as the manifest writes it (fs::relative(f, m.dir) gave "" for a manifest in the working
      // folder, whose m.dir is empty: two "" ended provenance.data_files before session 26), once
      // (a shear run's hydrostatic snapshot is listed already)
      if (std::find(data_files.begin(), data_files.end(), fname) == data_files.end()) data_files.push_back(fname);
    }
    if (!net_p.empty()) write(t, "elastic_network.csv");
  }
  json el = {{"K2d_ref", K2d_ref}, {"m_K", m_K}, {"unload_branches", branches.size()},
             {"G_initial_secant_ref", G_secant_ref},
             {"relation", "K_2d = dp/d eps_v (plane strain, p = (s1+s3)/2) = K_3d + G/3; dq = 2 G d(eps_1 - eps_3); "
                          "nu = (3K - 2G)/(2(3K + G)); K_3d = K_2d 2(1 + nu)/3"}};
  if (!net_nu.empty()) {
    const auto [mean, half] = mean_ci95(net_nu);
    double kr = 0;
    for (std::size_t i = 0; i < net_p.size(); ++i) kr += net_K[i] / (K2d_ref * std::pow(net_p[i] / p_ref, m_K)) / net_p.size();
    double nu2 = 0, G2r = 0;
    for (std::size_t i = 0; i < net_nu2.size(); ++i) {
      nu2 += net_nu2[i] / net_nu2.size();
      G2r += net_G2[i] * std::pow(p_ref / net_p[i], m_K) / net_G2.size();
    }
    // the interval covers the spread over the snapshots and the choice of the affine wall layer
    const double lo = std::min(mean - half, nu2), hi = std::max(mean + half, nu2);
    json g;
    if (net_p.size() >= 3) {
      FitResult gl = fit_isotropic_law(net_p, net_G, p_ref);
      gl.names = {"G_ref", "m_G"};
      g = fit_json(gl);
      G_ref = gl.value[0];
    } else {
      for (std::size_t i = 0; i < net_p.size(); ++i) G_ref += net_G[i] * std::pow(p_ref / net_p[i], m_K) / net_p.size();
    }
    el["network"] = {{"method", "relaxed contact network of the snapshots (free interior, affine wall layer of one diameter), "
                                "k_n, k_t of Table 1 at every contact (elastic reversal, as on unloading)"},
                     {"snapshots", net_p.size()}, {"nu", pjson(mean, lo, hi)}, {"nu_snapshot_spread_ci95", {mean - half, mean + half}},
                     {"nu_wall_layer_2", nu2}, {"G_ref_wall_layer_2", G2r},
                     {"G_relaxed_ref", G_ref}, {"K2d_relaxed_over_dem_unloading", kr}, {"data", "fits/elastic_network.csv"}};
    if (!g.is_null()) el["network"]["G_law"] = g;
    if (mean >= 0 && mean < 0.5) {
      nu = mean;
      nu_measured = true;
      el["nu_ci95"] = {lo, hi};
    } else {
      res.warnings.push_back("nu from the contact network is " + format_g(mean) + ", outside [0, 0.5): nu = 0.2 assumed");
    }
  } else {
    res.warnings.push_back("no contact snapshot with a particle file: G not measured, nu = 0.2 assumed");
  }
  // K_2d = K_3d + G/3 with G = 3 K_3d (1 - 2 nu)/(2 (1 + nu)): K_3d = K_2d 2 (1 + nu)/3.
  const double K3_ref = K2d_ref * 2.0 * (1 + nu) / 3.0;
  el["nu"] = nu;
  el["nu_measured"] = nu_measured;
  el["K3d_ref"] = K3_ref;
  el["G_ref"] = 3 * K3_ref * (1 - 2 * nu) / (2 * (1 + nu));
  fits["elasticity"] = el;
  if (have_K && branches.size() >= 3) fits["elasticity"]["K2d_law"] = fit_json(Klaw);

  // ---- stress-dilatancy (eqs. 2, 3, 6) ---------------------------------------
  double delta_mean = 0;
  for (double d : deltas) delta_mean += d / deltas.size();
  double phi_cs = 1.08 * delta_mean;
  double phi_zero_macro = 0, phi_end = 0;
  int nz = 0;
  for (const auto& s : summaries) {
    if (s.dilates) { phi_zero_macro += s.phi_zero_dilatancy_deg; ++nz; }
    phi_end += s.phi_end_deg / summaries.size();
  }
  if (nz) phi_zero_macro /= nz;
  std::string phi_src = "1.08 delta (eqs. 2, 3, 6), delta averaged over " + std::to_string(deltas.size()) + " sheared snapshots";
  if (!(phi_cs > 0 && phi_cs < 60)) {
    phi_cs = nz ? phi_zero_macro : phi_end;
    phi_src = nz ? "phi_mo at zero dilatancy (macroscopic; 1.08 delta was out of range)"
                 : "phi_mo at the end of shearing (1.08 delta out of range, no dilation)";
    res.warnings.push_back("phi_cs_deg: " + phi_src);
  }
  json sd;
  if (e2x.size() >= 3) {
    const ModelFunction tanm = [](double x, const std::vector<double>& q) { return std::tan(q[0] * x); };
    const FitResult f2 = fit_curve(e2x, e2y, {}, tanm, {"c"}, {1.08});
    const FitResult f3 = fit_curve(e3x, e3y, {}, tanm, {"c"}, {1.08});
    std::vector<double> p2, p3;
    for (double x : e2x) p2.push_back(std::tan(1.08 * x));
    for (double x : e3x) p3.push_back(std::tan(1.08 * x));
    sd["eq2"] = fit_json(f2);
    sd["eq2"]["r2_paper_1.08"] = r_squared(e2y, p2);
    sd["eq2"]["pearson"] = pearson(p2, e2y);
    sd["eq3"] = fit_json(f3);
    sd["eq3"]["r2_paper_1.08"] = r_squared(e3y, p3);
    sd["eq3"]["pearson"] = pearson(p3, e3y);
  } else {
    res.warnings.push_back("fewer than 3 sheared snapshots: eqs. (2), (3) not fitted");
  }
  sd["delta_mean_deg"] = delta_mean;
  sd["phi_cs_deg"] = phi_cs;
  sd["phi_cs_source"] = phi_src;
  sd["phi_zero_dilatancy_macro_deg"] = phi_zero_macro;
  sd["phi_end_deg"] = phi_end;
  sd["data"] = "fits/fig10_mobilized.csv";
  fits["stress_dilatancy"] = sd;

  // ---- peak and critical state; Cam-clay ---------------------------------------
  double phi_peak = 0, R_peak = 0, R_peak_contact = 0;
  std::vector<double> ends;  // q/p at the end of each run: Cam-clay M is their mean
  bool all_contact = !summaries.empty();  // every run has the contact-stress peak
  {
    // R_peak_contact: the same running-mean peak of the Love-Weber stresses (0: no such columns)
    CsvTable t({"p", "R_peak", "phi_peak_deg", "eps_1_peak", "q_over_p_peak", "R_end", "phi_end_deg", "q_over_p_end",
                "phi_zero_dilatancy_deg", "dilates", "R_peak_contact", "eps_1_peak_contact"});
    for (std::size_t k = 0; k < summaries.size(); ++k) {
      const auto& s = summaries[k];
      t.add_row({s.p, s.R_peak, s.phi_peak_deg, s.eps_1_peak, s.q_over_p_peak, s.R_end, s.phi_end_deg, s.q_over_p_end,
                 s.phi_zero_dilatancy_deg, s.dilates ? 1.0 : 0.0, s.R_peak_contact, s.eps_1_peak_contact});
      ends.push_back(s.q_over_p_end);
      phi_peak += s.phi_peak_deg / summaries.size();
      R_peak += s.R_peak / summaries.size();
      R_peak_contact += s.R_peak_contact / summaries.size();
      all_contact = all_contact && s.R_peak_contact > 0;
      json row = {{"p", s.p}, {"R_peak", s.R_peak}, {"phi_peak_deg", s.phi_peak_deg},
                  {"R_end", s.R_end}, {"q_over_p_end", s.q_over_p_end}, {"dilates", s.dilates}};
      if (s.R_peak_contact > 0) row["R_peak_contact"] = s.R_peak_contact;
      if (shear_seeds[k] >= 0) row["seed"] = shear_seeds[k];
      if (shear_pooled[k]) row["pooled"] = true;
      fits["shear"].push_back(row);
    }
    write(t, "shear_summary.csv");
  }
  // M and its 95 % interval from the spread of the runs' ends
  const auto [M, M_half] = mean_ci95(ends);
  const double sphi = std::sin(phi_peak * kDeg);
  const double M_paper_form = 6 * sphi / (3 - sphi);
  fits["isotropic_law"] = fit_json(iso_law);
  fits["isotropic_law"]["p_ref"] = p_ref;
  fits["isotropic_law"]["formula"] = "N = N_ref (p/p_ref)^beta on the loading branch";
  fits["hardening"] = fit_json(hard);
  fits["hardening"]["formula"] = "ln N = c0 + h_N eps_v^p on the loading branch, eps_v^p = eps_v - integral dp/K_2d";
  fits["ncl"] = fit_json(ncl.line);
  fits["ncl"]["lambda"] = ncl.lambda;
  fits["ncl"]["e_N"] = ncl.e_N;
  fits["ncl"]["p_min"] = ncl_p_min;
  fits["ncl"]["kappa_unloading"] = kappa_mcc;
  fits["peak"] = {{"R_peak", R_peak}, {"phi_peak_deg", phi_peak}, {"M_6sin_over_3minus_sin", M_paper_form},
                  {"M_critical_plane_2d", M}, {"paper_R_peak", 2.2}, {"paper_phi_deg", 22.0}, {"paper_M", kPaperM}};
  if (all_contact) fits["peak"]["R_peak_contact"] = R_peak_contact;
  if (summaries.size() > 1) fits["peak"]["M_critical_plane_2d_ci95"] = {M - M_half, M + M_half};

  // ---- Figs. 6-9: hydrostatic state and peak of the run closest to 50 kPa -------
  {
    const auto& snaps = shear_snaps[pair_run];
    // the "peak": the sheared snapshot with the largest sigma_1/sigma_3 of stress_of (contact stress)
    std::size_t ipk = 1;
    const auto ratio = [&](std::size_t i) { const auto [a1, a3] = stress_of(snaps[i]); return a1 / a3; };
    for (std::size_t i = 1; i < snaps.size(); ++i)
      if (ratio(i) > ratio(ipk)) ipk = i;
    const auto& A = snaps.front();
    const auto& B = snaps[ipk];
    const FourierFabric fa = fit_fabric(A.contacts), fb = fit_fabric(B.contacts);
    write(rose_table({"N"}, {rose_counts(A.contacts)}), "fig06_rose_hydrostatic.csv");
    write(rose_table({"N"}, {rose_counts(B.contacts)}), "fig06_rose_peak.csv");
    CsvTable fit6({"angle_deg", "circle_hydrostatic", "fourier_hydrostatic", "circle_peak", "fourier_peak"});
    for (int d = 0; d <= 360; d += 2) fit6.add_row({double(d), fa.N0, fa.evaluate(d), fb.N0, fb.evaluate(d)});
    write(fit6, "fig06_fit.csv");
    auto fab = [](const FourierFabric& f) {
      return json{{"contacts", f.contacts}, {"N0", f.N0}, {"a", pjson(f.a, f.a - 1.96 * f.a_se, f.a + 1.96 * f.a_se)},
                  {"alpha0_deg", pjson(f.alpha0_deg, f.alpha0_deg - 1.96 * f.alpha0_se_deg, f.alpha0_deg + 1.96 * f.alpha0_se_deg)},
                  {"ls_a", pjson(f.ls_a, f.ls_a - f.ls_a_ci, f.ls_a + f.ls_a_ci)}, {"ls_r2", f.ls_r2},
                  {"circle_chi2_dof", f.circle_chi2_dof}, {"fourier_chi2_dof", f.fourier_chi2_dof},
                  {"F11", f.F11}, {"F22", f.F22}, {"F12", f.F12}};
    };
    const PairChange pc = classify_contacts(A, B);
    const auto [s1, s3] = stress_of(B);
    const AngleChangeRose ar = angle_change_rose(pc, s1, s3);
    fits["fabric"] = {{"run", shear_names[pair_run]}, {"hydrostatic", fab(fa)}, {"peak", fab(fb)},
                      {"Z_hydrostatic", A.coordination()}, {"Z_peak", B.coordination()},
                      {"N0_over_Z", fa.N0 / A.coordination()},
                      {"relation", "N0 = 2 N_c / 36 = Z N_p / 36 (count per 10-degree bin of the 360-degree rose)"},
                      {"steady", pc.steady.size()}, {"appearing", pc.appearing.size()}, {"disappearing", pc.disappearing.size()},
                      {"delta_alpha_slope_deg", ar.slope_deg}, {"delta_alpha_slope_se_deg", ar.slope_se_deg},
                      {"delta_alpha_correlation", ar.correlation},
                      {"peak_snapshot_eps_1", B.number("eps_1")}, {"peak_snapshot_stress_ratio", s1 / s3},
                      {"snapshot_stress", snapshot_stress}};
    const auto ns = rose_counts_of(pc.steady_alpha_before), ng = rose_counts_of(pc.appearing_alpha),
               nd = rose_counts_of(pc.disappearing_alpha);
    const CsvTable t7 = rose_table({"N_steady", "N_appearing", "N_disappearing"}, {ns, ng, nd});
    write(t7, "fig07_pairs.csv");
    CsvTable t8({"angle_deg", "delta_alpha_deg", "se_deg", "count", "tau_over_sigma", "fit_deg"});
    for (int b = 0; b < kRoseBins; ++b)
      t8.add_row({rose_bin_centre_deg(b), ar.mean_delta_alpha_deg[b], ar.se_delta_alpha_deg[b], ar.count[b],
                  ar.tau_over_sigma[b], ar.slope_deg * ar.tau_over_sigma[b]});
    write(t8, "fig08_delta_alpha.csv");
    const double phi = mobilized_friction_deg(s1, s3);
    const auto hg = theta_histogram(pc.appearing_alpha, phi), hd = theta_histogram(pc.disappearing_alpha, phi);
    CsvTable t9({"theta_deg", "N_appearing", "N_disappearing"});
    for (int k = 0; k < kThetaBins; ++k) t9.add_row({-85.0 + 10 * k, hg[k], hd[k]});
    write(t9, "fig09_theta.csv");
    double mg = 0, md = 0, sg = 0, sdd = 0;
    for (int k = 0; k < kThetaBins; ++k) { mg += hg[k] * (-85.0 + 10 * k); sg += hg[k]; md += hd[k] * (-85.0 + 10 * k); sdd += hd[k]; }
    fits["fabric"]["theta_mean_appearing_deg"] = sg > 0 ? mg / sg : 0.0;
    fits["fabric"]["theta_mean_disappearing_deg"] = sdd > 0 ? md / sdd : 0.0;
  }

  // ---- Fig. 14 --------------------------------------------------------------------
  const double kappa_ours = k_adopt.value;
  const double M_ours = M_paper_form;
  {
    CsvTable t({"p_over_px", "eq10_paper", "eq10_ours", "occ_paper", "occ_ours", "mcc_paper", "mcc_ours"});
    for (int i = 1; i <= 200; ++i) {
      const double r = i / 200.0;  // p/p_x
      auto eq10 = [&](double kap, double n) { return r * kap * std::pow(std::max(0.0, 1.0 / r - 1), n); };
      auto occ = [&](double Mv) { return r * Mv * std::log(1.0 / r); };
      auto mcc = [&](double Mv) { return Mv * std::sqrt(std::max(0.0, r * (1 - r))); };
      t.add_row({r, eq10(kPaperKappa, kPaperN7), eq10(kappa_ours, n7), occ(kPaperM), occ(M_ours), mcc(kPaperM), mcc(M_ours)});
    }
    write(t, "fig14_yield.csv");
  }

  // ---- hardening from the contraction in shear ---------------------------------------
  // The isotropic branch of these disks is almost elastic (linear springs, no
  // crushing): its plastic volumetric strain is tiny and h_N from it is huge,
  // which makes the model reach its limiting ratio at once. In shear the
  // specimen contracts by ~0.1 % before it dilates; the model's own
  // consistency condition along the DEM path gives h_N from that contraction
  // (laws.hpp, fit_shear_hardening_eq10). Manifest "h_N_source": "shear"
  // (default) or "isotropic".
  const double beta_iso = iso_law["beta"];
  std::vector<double> hs, hs_mcc;
  std::vector<std::string> shear_hardening_failures;  // why a run gave no hardening (for the refusal below)
  {
    CsvTable t({"run", "eps_1", "eps_v_p", "ln_px_over_p_eq10", "ln_pc_over_p_mcc"});
    json runs = json::array();
    for (std::size_t k = 0; k < shear_series.size(); ++k) {
      try {
        const ShearHardening h = fit_shear_hardening_eq10(shear_series[k], kappa_ours, n7);
        const ShearHardening hm = fit_shear_hardening_mcc(shear_series[k], M);
        for (std::size_t i = 0; i < h.eps_v_p.size(); ++i)
          t.add_row({double(k), h.eps_1[i], h.eps_v_p[i], h.ln_px_over_p[i], hm.ln_px_over_p[i]});
        hs.push_back(beta_iso * h.slope);
        const double lk = (1 + e0_ref_guess(*cyc, p_ref)) / hm.slope;  // lambda - kappa
        hs_mcc.push_back(lk);
        runs.push_back({{"run", k}, {"p", summaries[k].p}, {"d_ln_px_d_eps_v_p", pjson(h.slope, h.line.ci_low(1), h.line.ci_high(1))},
                        {"h_N", beta_iso * h.slope}, {"r2", h.line.r2}, {"points", h.eps_v_p.size()},
                        {"eps_v_max", h.eps_v_max}, {"eps_1_at_max", h.eps_1_at_max}, {"q_over_p_at_max", h.q_over_p_at_max},
                        {"mcc_lambda_minus_kappa", lk}});
      } catch (const InputError& e) {
        res.warnings.push_back(std::string("shear hardening: ") + e.what());
        shear_hardening_failures.push_back(e.what());
      }
    }
    write(t, "hardening_shear.csv");
    fits["hardening_shear"] = {{"runs", runs},
                               {"formula", "p_x = p (1 + (q/(kappa p))^(1/n)) on the contracting branch (running mean of q/p over "
                                           "+-0.25 % of eps_1); ln p_x = c + (h_N/beta) eps_v^p, eps_v^p = eps_v - eps_v(0) at constant p"},
                               {"beta", beta_iso}, {"data", "fits/hardening_shear.csv"}};
  }
  double h_shear = 0, h_shear_half = 0, lk_shear = 0, lk_shear_half = 0;
  if (!hs.empty()) {
    const MeanCi h = mean_ci95(hs), lk = mean_ci95(hs_mcc);
    h_shear = h.mean;
    h_shear_half = hs.size() > 1 ? h.half : 0.5 * h_shear;
    lk_shear = lk.mean;
    lk_shear_half = hs_mcc.size() > 1 ? lk.half : 0.5 * lk_shear;
    fits["hardening_shear"]["h_N"] = pjson(h_shear, std::max(1e-9, h_shear - h_shear_half), h_shear + h_shear_half);
    fits["hardening_shear"]["mcc_lambda_minus_kappa"] = lk_shear;
    fits["hardening_shear"]["mcc_lambda_minus_kappa_ci95"] = {lk_shear - lk_shear_half, lk_shear + lk_shear_half};
  }
  // One volumetric hardening modulus per model cannot fit both the isotropic
  // branch and the contraction in shear of these disks; the default follows
  // shear (the path of the driver, the FE demo and the paper) for both models:
  // microstructural h_N and Cam-clay lambda (lambda - kappa from shear).
  const std::string h_src = m.str("hardening_source", "shear");
  if (h_src != "shear" && h_src != "isotropic") throw InputError(mf, "hardening_source", "must be \"shear\" or \"isotropic\"");
  const bool h_from_shear = h_src == "shear" && h_shear > 0 && lk_shear > 0;
  if (h_src == "shear" && !h_from_shear) res.warnings.push_back("hardening from shear not available: isotropic branch used");
  fits["hardening"]["adopted"] = h_from_shear ? "shear" : "isotropic";
  // h_N from the isotropic loading branch must lie in the model's range (0, inf). A specimen that compresses
  // elastically and dilates from the start of shearing has no volumetric hardening to calibrate: the _dense presets'
  // frictionless preparation at 500 disks gave h_N = -3.1e4 (session 37), until then refused only by the check of
  // the finished file, as microstructural.h_N.value of 'OUT/calibration.json (before writing)'. Said here with what
  // the fit read, before any file is written.
  // (With the hardening from shear, the isotropic branch's h_N goes to variants/hardening_isotropic.json alone,
  // checked with the variant below.)
  const ParameterSpec* h_row = h_from_shear ? nullptr : row_outside_range(microstructural_specs(), "h_N", hard.value[1]);
  if (h_row) {
    const auto [lo, hi] = std::minmax_element(hx.begin(), hx.end());
    std::string why_not_shear;
    if (h_src == "isotropic")
      why_not_shear = " (hardening_source \"isotropic\")";
    else if (hs.empty())
      why_not_shear = ", and none of the " + std::to_string(shear_series.size()) +
                      " shear runs gave a hardening to use instead (" +
                      (shear_hardening_failures.empty() ? std::string("no shear run") : shear_hardening_failures.front()) +
                      (shear_hardening_failures.size() > 1
                           ? "; and " + std::to_string(shear_hardening_failures.size() - 1) + " more"
                           : "") +
                      ")";
    else
      why_not_shear = ", and the shear runs' contraction gave none to use instead (h_N " + format_exact(h_shear) +
                      ", Cam-clay lambda - kappa " + format_exact(lk_shear) + ": both must be > 0)";
    throw InputError(mf, m.j.contains("cycles") ? "cycles" : "isotropic",
                     "the hardening fit of the isotropic loading branch of " + cyc->file + " gives h_N = " +
                         format_exact(hard.value[1]) + " (slope of ln N against eps_v^p over " + std::to_string(hx.size()) +
                         " points, eps_v^p from " + format_g(hx.empty() ? 0.0 : *lo) + " to " +
                         format_g(hx.empty() ? 0.0 : *hi) + "), " + outside_range_phrase(*h_row) + why_not_shear +
                         ": a specimen that compresses elastically and does not contract in shear has no volumetric "
                         "hardening to calibrate (as the frictionless preparation of the _dense presets gives, docs/dem.md "
                         "'Preparation: which preparation reproduces Fig. 2 and Fig. 3')");
  }
  // docs/dem.md's RVE study: the contraction at the start of constant-p shearing, which h_N and the Cam-clay
  // lambda are fitted from, is not converged below the paper's specimen (since session 35 a DEM campaign of
  // smaller specimens says so; the 1500 x 3 campaign of the README gave h_N 0.49, lambda 0.031). Session 36 traced
  // it to the interior's void ratio at the start of shearing, not the wall layer (docs/dem_studies/contraction_s36/).
  constexpr long long kContractionConvergedDisks = 5651;
  const long long campaign_disks = m.j.value("disks", 0LL);
  const std::string campaign_source = m.str("source", "dem");  // provenance.source
  if (h_from_shear && campaign_source == "dem" && campaign_disks > 0 && campaign_disks < kContractionConvergedDisks)
    res.warnings.push_back("hardening from the contraction in shear of " + std::to_string(campaign_disks) +
                           "-disk specimens: docs/dem.md's RVE study finds that contraction not converged below 5651 "
                           "disks (0.41-0.71 % at 1500, 0.16 % at 5651), so h_N comes out low and the Cam-clay lambda "
                           "high (1500 disks x 3 seeds: h_N 0.49, lambda 0.031; 5651 x 5: 2.34, 0.0067): the presets "
                           "prepare smaller specimens looser inside, and the contraction follows that density (docs/dem.md, "
                           "'Why 1500 disks contract more')");
  // The same study for kappa and n (eqs. 7, 8): converged in the mean of three 1500-disk seeds or from one 5651-disk
  // specimen; one smaller specimen scatters (500 disks: kappa 0.35-1.09, n 0.35-0.91 over three seeds). Said for a
  // DEM campaign below that, whatever the hardening's source (until session 37 nothing warned a 500-disk campaign
  // whose hardening came from the isotropic branch).
  // (specimens: the isotropic runs' distinct seeds when every run records one, else the runs)
  constexpr long long kFabricConvergedDisks = 1500, kFabricConvergedSeeds = 3;
  std::set<long long> iso_specimens;
  for (const auto& sd : iso_seeds) iso_specimens.insert(sd.get<long long>());
  const long long iso_specimen_count =
      seeds_known ? static_cast<long long>(iso_specimens.size()) : static_cast<long long>(iso_runs.size());
  if (campaign_source == "dem" && campaign_disks > 0 && campaign_disks < kContractionConvergedDisks &&
      (campaign_disks < kFabricConvergedDisks || iso_specimen_count < kFabricConvergedSeeds))
    res.warnings.push_back("kappa and n from " + std::to_string(iso_specimen_count) + " isotropic specimen(s) of " +
                           std::to_string(campaign_disks) + "-disk specimens: docs/dem.md's RVE study finds them converged "
                           "in the mean of three 1500-disk seeds or from one 5651-disk specimen (one specimen of 500 "
                           "disks: kappa 0.35-1.09, n 0.35-0.91; of 1500: 0.43-0.85, 0.52-0.67): pool more isotropic "
                           "runs of at least 1500 disks (regenerate_default.sh --extra-isotropic) or use 5651 disks");

  // ---- the calibration file ---------------------------------------------------------
  Calibration c;
  auto& pv = c.provenance;
  pv.source = campaign_source;
  pv.scenario = m.str("scenario", "");
  pv.seed = m.j.value("seed", 0LL);
  pv.disks = m.j.value("disks", 0LL);
  pv.software_version = version_string();
  pv.date = utc_now();
  pv.notes = m.str("notes", "") + (m.str("notes", "").empty() ? "" : " ") +
             "Fitted by microplast-calibrate from " + o.manifest.filename().string() + ".";
  pv.data_files = data_files;
  // interpolate e at p_ref on the loading branch
  double e0 = cyc->e.front();
  {
    const auto idx = loading_branch(cyc->p);
    for (std::size_t k = 1; k < idx.size(); ++k)
      if (cyc->p[idx[k]] >= p_ref) {
        const double p0 = cyc->p[idx[k - 1]], p1 = cyc->p[idx[k]];
        const double w = p1 > p0 ? (std::log(p_ref) - std::log(p0)) / (std::log(p1) - std::log(p0)) : 0;
        e0 = cyc->e[idx[k - 1]] + w * (cyc->e[idx[k]] - cyc->e[idx[k - 1]]);
        break;
      }
  }
  c.reference_state["p0"] = param(p_ref, "Pa", "p_ref of the manifest");
  c.reference_state["e0"] = param(e0, "1", "isotropic loading branch at p0");
  c.reference_state["N0"] = param(iso_law["N_ref"], "1", "isotropic law at p0 (coordination number Z)");
  auto& ms = c.microstructural;
  Parameter kap = param(kappa_ours, "1", std::string("eq7 a / eq8 b, ") + (adopt_total ? "total" : "per-bin") +
                                             " normalisation of dN_q (see fits.kappa)");
  kap.ci95 = std::array<double, 2>{std::max(1e-9, k_adopt.ci_low), k_adopt.ci_high};
  ms["kappa"] = kap;
  ms["n"] = param_fit(e7.pooled, 1, "1", "eq7 exponent");
  ms["N_ref"] = param_fit(iso_law, 0, "1", "isotropic law at p_ref");
  ms["p_ref"] = param(p_ref, "Pa", "manifest");
  ms["beta"] = param_fit(iso_law, 1, "1", "isotropic law exponent");
  if (h_from_shear) {
    ms["h_N"] = param(h_shear, "1", "beta d ln p_x / d eps_v^p from the contraction at the start of constant-p shearing "
                                    "(fits.hardening_shear; the isotropic branch gives fits.hardening)");
    ms["h_N"].ci95 = std::array<double, 2>{std::max(1e-9, h_shear - h_shear_half), h_shear + h_shear_half};
  } else {
    ms["h_N"] = param_fit(hard, 1, "1", "slope of ln N against eps_v^p on the isotropic loading branch");
  }
  ms["K_ref"] = param(K3_ref, "Pa", "3D bulk modulus at p_ref: K_2d (unloading) 2 (1 + nu)/3");
  ms["m_K"] = have_K && branches.size() >= 3 ? param_fit(Klaw, 1, "1", "K_2d(p) of the unloading branches")
                                             : param(m_K, "1", "assumed (fewer than 3 unloading branches)");
  ms["m_K"].value = m_K;
  if (ms["m_K"].ci95) {
    auto& ci = *ms["m_K"].ci95;
    ci[0] = std::min(ci[0], m_K);
    ci[1] = std::max(ci[1], m_K);
  }
  ms["nu"] = param(nu, "1", nu_measured ? "relaxed contact-network moduli of the snapshots (fits.elasticity.network)" : "assumed");
  if (nu_measured) ms["nu"].ci95 = std::array<double, 2>{std::max(0.0, fits["elasticity"]["nu_ci95"][0].get<double>()),
                                                        std::min(0.4999, fits["elasticity"]["nu_ci95"][1].get<double>())};
  ms["phi_cs_deg"] = param(phi_cs, "deg", phi_src);
  ms["p_min"] = param(kWrittenMeanStressFloor, "Pa", "numerical floor");
  auto& mc = c.modified_cam_clay;
  mc["lambda"] = param(ncl.lambda, "1", "NCL slope, loading branch p >= " + format_exact(ncl_p_min) + " Pa");
  mc["lambda"].ci95 = std::array<double, 2>{-ncl.line.ci_high(1), -ncl.line.ci_low(1)};
  mc["lambda"].r2 = ncl.line.r2;
  const Parameter lambda_ncl = mc["lambda"];
  mc["kappa"] = param(branches.empty() ? ncl.lambda * 0.2 : std::min(kappa_mcc, 0.99 * ncl.lambda), "1",
                      branches.empty() ? "assumed lambda/5 (no unloading)" : "mean unloading slope in e-ln p");
  mc["M"] = param(M, "1", "q/p at the end of shearing (critical state, plane_2d invariants), mean over the shear runs");
  if (M_half > 0) mc["M"].ci95 = std::array<double, 2>{std::max(1e-9, M - M_half), M + M_half};
  mc["nu"] = param(nu, "1", ms["nu"].source);
  mc["e_N"] = param(ncl.e_N, "1", "NCL at p = 1 kPa");
  mc["p_min"] = param(kWrittenMeanStressFloor, "Pa", "numerical floor");
  const Parameter e_N_ncl = mc["e_N"];
  auto shear_lambda = [&](Calibration& cc) {
    const double kap = cc.modified_cam_clay["kappa"].value, lam = kap + lk_shear;
    cc.modified_cam_clay["lambda"] = param(lam, "1", "kappa + (1 + e0)/(d ln p_c / d eps_v^p) from the contraction at the start of "
                                                     "constant-p shearing (fits.hardening_shear), not the isotropic NCL (fits.ncl)");
    if (lk_shear_half > 0 && hs_mcc.size() > 1)
      cc.modified_cam_clay["lambda"].ci95 = std::array<double, 2>{std::max(kap * 1.000001, lam - lk_shear_half), lam + lk_shear_half};
    cc.modified_cam_clay["e_N"] = param(e0 + lam * std::log(p_ref / 1e3), "1", "NCL of slope lambda through e0 at p0");
  };
  if (h_from_shear) shear_lambda(c);
  c.fits = fits;
  // The other source of the hardening of both models, for the comparison with the DEM.
  Calibration v = c;
  std::string variant;
  if (h_from_shear) {
    v.microstructural["h_N"] = param_fit(hard, 1, "1", "slope of ln N against eps_v^p on the isotropic loading branch");
    v.modified_cam_clay["lambda"] = lambda_ncl;
    v.modified_cam_clay["e_N"] = e_N_ncl;
    v.provenance.notes += " VARIANT: hardening of both models from the isotropic branch.";
    variant = "hardening_isotropic.json";
  } else if (h_shear > 0 && lk_shear > 0) {
    v.microstructural["h_N"] = param(h_shear, "1", "from the contraction in shear (fits.hardening_shear)");
    shear_lambda(v);
    v.provenance.notes += " VARIANT: hardening of both models from the contraction in shear.";
    variant = "hardening_shear.json";
  }
  // Every fitted parameter inside its model's range, before any file is written: in calibration.json, else a
  // refusal naming the manifest entry whose runs it is fitted from, the fit (the parameter's own source text) and
  // the range; in the variant, else the variant is not written and a warning says why (until session 37 either
  // failed the whole run at the check of the finished file, naming OUT/calibration.json or the variant). The
  // eq. (7) n and the isotropic h_N are refused earlier with what their fits read; the check of the finished
  // file (save_calibration) stays the last guard.
  struct OutsideRange {
    std::string field, text;  // manifest field (of calibration.json's parameter), what is outside and why
  };
  const auto first_outside_range = [&](const Calibration& cc, bool hardening_from_shear) -> std::optional<OutsideRange> {
    const std::string cycles_field = m.j.contains("cycles") ? "cycles" : "isotropic";
    const auto manifest_field_of = [&](const std::string& section, const std::string& name) -> std::string {
      if (section == "microstructural") {
        if (name == "n") return "isotropic";
        if (name == "kappa" || name == "nu" || name == "phi_cs_deg") return "shear";
        if (name == "h_N") return hardening_from_shear ? "shear" : cycles_field;
        if (name == "N_ref" || name == "beta" || name == "K_ref" || name == "m_K") return cycles_field;
      } else {
        if (name == "M" || name == "nu") return "shear";
        if (name == "lambda" || name == "e_N") return hardening_from_shear ? "shear" : cycles_field;
        if (name == "kappa") return cycles_field;
      }
      return "";  // not fitted from runs (p_ref, p_min, options): the finished file's check names it
    };
    for (const auto& [section, params, specs] :
         {std::tuple<std::string, const std::map<std::string, Parameter>&, const std::vector<ParameterSpec>&>{
              "microstructural", cc.microstructural, microstructural_specs()},
          {"modified_cam_clay", cc.modified_cam_clay, cam_clay_specs()}})
      for (const auto& spec : specs) {
        const auto it = params.find(spec.name);
        const std::string field = manifest_field_of(section, spec.name);
        if (it == params.end() || field.empty() || in_range(spec, it->second.value)) continue;
        return OutsideRange{field, "the fitted " + section + "." + spec.name + " = " + format_exact(it->second.value) +
                                       " (" + it->second.source + ") is " + outside_range_phrase(spec) + " (" +
                                       spec.meaning + ")"};
      }
    return std::nullopt;
  };
  if (const auto bad = first_outside_range(c, h_from_shear))
    throw InputError(mf, bad->field, bad->text + ": these runs do not calibrate it; nothing is written");
  if (!variant.empty())
    if (const auto bad = first_outside_range(v, !h_from_shear)) {
      res.warnings.push_back("variants/" + variant + " (the hardening of both models from the " +
                             (h_from_shear ? "isotropic branch" : "contraction in shear") + ") is not written: " + bad->text);
      variant.clear();
    }
  if (!res.warnings.empty()) c.fits["warnings"] = res.warnings;
  v.fits = c.fits;
  // (a refusal of save_calibration names OUT/calibration.json, not the staging folder)
  const auto save = [&](const Calibration& cc, const fs::path& rel) {
    try {
      save_calibration(cc, work / rel);
    } catch (const InputError& e) {
      const std::string prefix = e.file() + ": field '" + e.field() + "': ";
      std::string file = e.file();
      const std::string staged = (work / rel).string();
      if (file.starts_with(staged)) file = (staging.out() / rel).string() + file.substr(staged.size());
      throw InputError(file, e.field(), std::string(e.what()).substr(prefix.size()));
    }
  };
  save(c, "calibration.json");
  fs::create_directories(work / "variants");
  if (!variant.empty()) {
    save(v, fs::path("variants") / variant);
    res.written.push_back("variants/" + variant);
  }
  {
    // One-page comparison with the paper (docs/paper_comparison.md is this file).
    auto g = [&](const json& j, const char* k) { return j.contains(k) ? j[k]["value"].get<double>() : 0.0; };
    auto f3 = [](double v, int prec = 3) { std::ostringstream s; s.precision(prec); s << v; return s.str(); };
    auto ci = [&](const json& j) {
      return j.contains("ci95") ? " [" + f3(j["ci95"][0].get<double>(), 4) + ", " + f3(j["ci95"][1].get<double>(), 4) + "]" : std::string();
    };
    std::ostringstream md;
    md << "| quantity | paper | ours | note |\n|---|---|---|---|\n";
    md << "| peak σ1/σ3 (R_peak) | 2.2 | " << f3(R_peak) << " | wall stresses; mean over " << summaries.size() << " constant-p run(s) |\n";
    if (all_contact)
      md << "| peak σ1/σ3 of the contact (Love–Weber) stress | – | " << f3(R_peak_contact)
         << " | same running mean and runs; the walls' σ3 mirrors σ1's stick-slip under held p |\n";
    md << "| peak friction φ (deg) | 22 | " << f3(phi_peak) << " | sin φ = (R−1)/(R+1) |\n";
    md << "| M = 6 sin φ/(3 − sin φ) | 0.856 | " << f3(M_paper_form) << " | from the peak φ, as in the paper |\n";
    md << "| M at the end of shearing (plane_2d q/p) | – | " << f3(M) << " | Cam-clay M of the file |\n";
    md << "| e0 | 0.2685 | " << f3(e0, 4) << " | at p_ref on the isotropic loading branch |\n";
    md << "| eq. (7) a | 0.009755 | " << f3(a7, 4) << ci(fits["eq7"]["a"]) << " | N_start free per group |\n";
    md << "| eq. (7) n | 0.6 | " << f3(n7) << ci(fits["eq7"]["n"]) << " | R² = " << f3(fits["eq7"]["r2"].get<double>(), 4) << " |\n";
    md << "| eq. (8) b, N = total rose | 0.012 | " << f3(g(fits["eq8"], "b_total"), 4) << ci(fits["eq8"]["b_total"]) << " | R² = " << f3(e8.total.r2, 4) << " |\n";
    md << "| eq. (8) b, N = per bin (N0) | – | " << f3(g(fits["eq8"], "b_per_bin")) << ci(fits["eq8"]["b_per_bin"]) << " | = 36 b_total |\n";
    md << "| κ = a/b, total | 0.813 | " << f3(k_tot.value) << " [" << f3(k_tot.ci_low) << ", " << f3(k_tot.ci_high) << "] | "
       << (adopt_total ? "adopted" : "not adopted") << " |\n";
    md << "| κ = a/b, per bin | – | " << f3(k_bin.value) << " [" << f3(k_bin.ci_low) << ", " << f3(k_bin.ci_high) << "] | "
       << (adopt_total ? "not adopted" : "adopted") << " |\n";
    md << "| peak q/p implied by κ (associated) | 1.04 (paper κ, n) | " << f3(implied(k_adopt.value)) << " | DEM peak q/p = " << f3(qp_peak) << " |\n";
    if (sd.contains("eq2")) {
      md << "| eq. (2) coefficient c in tan(c φ̄_c) | 1.08 | " << f3(g(sd["eq2"], "c")) << ci(sd["eq2"]["c"]) << " | R² fitted "
         << f3(sd["eq2"]["r2"].get<double>()) << ", R² with 1.08: " << f3(sd["eq2"]["r2_paper_1.08"].get<double>()) << " |\n";
      md << "| eq. (3) coefficient c in tan(c θ̄) | 1.08 | " << f3(g(sd["eq3"], "c")) << ci(sd["eq3"]["c"]) << " | R² fitted "
         << f3(sd["eq3"]["r2"].get<double>()) << ", R² with 1.08: " << f3(sd["eq3"]["r2_paper_1.08"].get<double>()) << " |\n";
    }
    md << "| δ of eq. (6) (deg), mean | \"nearly constant\" | " << f3(delta_mean) << " | over " << deltas.size() << " sheared snapshots |\n";
    md << "| φ_cs (deg) | – | " << f3(phi_cs) << " | " << phi_src << " |\n";
    md << "| φ_mo at zero dilatancy, macroscopic (deg) | – | " << f3(phi_zero_macro) << " | minimum of the volume, mean over dilating runs |\n";
    md << "| φ at the end of shearing (deg) | – | " << f3(phi_end) << " | last 10 % of eps_1 |\n";
    md << "| Δα ∝ τ/σ_N (Fig. 8): slope (deg), correlation | proportional | " << f3(fits["fabric"]["delta_alpha_slope_deg"].get<double>())
       << ", r = " << f3(fits["fabric"]["delta_alpha_correlation"].get<double>()) << " | steady contacts, hydrostatic → peak |\n";
    md << "| anisotropy a at the peak | – | " << f3(fits["fabric"]["peak"]["a"]["value"].get<double>()) << " | fabric tensor, a = 2(F1 − F2) |\n";
    // the file's modified Cam-clay (λ and e_N from shear or from the NCL, row "λ − κ" below), then the NCL fit itself
    md << "| Cam-clay λ, κ, e_N of the file | – | " << f3(c.modified_cam_clay["lambda"].value) << ", "
       << f3(c.modified_cam_clay["kappa"].value) << ", " << f3(c.modified_cam_clay["e_N"].value, 4) << " | λ and e_N from "
       << (h_from_shear ? "the contraction in shear" : "the NCL") << " (row λ − κ) |\n";
    md << "| NCL fit: λ, e_N | – | " << f3(ncl.lambda) << ", " << f3(ncl.e_N, 4) << " | e–ln p, loading branch"
       << (h_from_shear ? " (not adopted)" : "") << " |\n";
    {
      const json& fr = fits["eq7_all_starts_full_range"];
      md << "| eq. (7) a, n: every start, whole range | 0.009755, 0.6 | " << f3(g(fr, "a"), 3) << ci(fr["a"]) << ", " << f3(g(fr, "n"))
         << ci(fr["n"]) << " | biased low by a that grows with the start (docs/calibration.md) |\n";
      const json& jl = fits["isotropic_jamming_law"];
      md << "| N(p) = N_c + c (p/p_ref)^γ: γ | – | " << f3(g(jl, "gamma")) << ci(jl["gamma"]) << " | R² " << f3(jl["r2"].get<double>())
         << " (power law N_ref (p/p_ref)^β: R² " << f3(fits["isotropic_power_law"]["r2"].get<double>()) << ") |\n";
    }
    if (fits["eq8"].contains("total_with_intercept"))
      md << "| eq. (8), N = total: intercept, slope of a free line | 0, 0.012 | "
         << f3(g(fits["eq8"]["total_with_intercept"], "intercept"), 3) << ", " << f3(g(fits["eq8"]["total_with_intercept"], "slope"), 3)
         << " | early snapshots (q/p ≤ " << f3(fits["eq8"]["early_q_over_p_max"].get<double>()) << ", "
         << fits["eq8"]["early_points"].get<std::size_t>() << " points): b_total "
         << (fits["eq8"].contains("b_total_early") ? f3(g(fits["eq8"], "b_total_early"), 3) + ci(fits["eq8"]["b_total_early"]) : std::string("–")) << " |\n";
    if (fits["elasticity"].contains("network")) {
      const json& nw = fits["elasticity"]["network"];
      md << "| Poisson's ratio ν | – (0.2 assumed last session) | " << f3(c.microstructural["nu"].value) << ci(nw["nu"])
         << " | relaxed contact network of " << nw["snapshots"].get<std::size_t>() << " snapshots; interval: spread and wall layer |\n";
      md << "| G at p_ref (MPa) | – | " << f3(nw["G_relaxed_ref"].get<double>() / 1e6) << " (wall layer ×2: "
         << f3(nw["G_ref_wall_layer_2"].get<double>() / 1e6) << ") | network K_2d / DEM unloading K_2d = "
         << f3(nw["K2d_relaxed_over_dem_unloading"].get<double>()) << " |\n";
    }
    md << "| K_2d at p_ref (MPa), m_K | – | " << f3(K2d_ref / 1e6) << ", " << f3(m_K) << " | unloading branches of the DEM |\n";
    md << "| h_N: contraction in shear / isotropic branch | – | " << f3(h_shear) << " / " << f3(hard.value[1]) << " | adopted: "
       << (h_from_shear ? "shear" : "isotropic") << " |\n";
    md << "| Cam-clay λ − κ: shear / NCL | – | " << f3(lk_shear) << " / " << f3(ncl.lambda - kappa_mcc) << " | adopted: "
       << (h_from_shear ? "shear" : "NCL") << " |\n";
    write_text_atomically(work / "paper_comparison.md", md.str());
    res.written.push_back("paper_comparison.md");
  }
  res.written.push_back("calibration.json");
  res.calibration = c;
  staging.commit();
  // drawn from OUT/fits after the move: the .gp scripts kept beside the PNGs name their CSVs by path
  if (o.figures) {
    auto pngs = draw_figures(staging.out() / "fits", staging.out() / "figures", &res.warnings);
    for (auto& p : pngs) res.written.push_back("figures/" + p);
  }
  return res;
}

// ---- figures ------------------------------------------------------------------------
namespace {

// A polar panel drawn to radius r_max (> 0), so that the panels of one figure share their scale
// and their size: until session 32 each panel took its own radius and 'set key outside bottom'
// took room of the panel, so the hydrostatic rose of Fig. 6 (the longer legend) was drawn smaller
// than the peak's and at another scale (its 400 ring at 0.8 of the peak's). The legend sits
// below the panel, outside the square, in a fixed bottom margin; `legend` false: none (Fig. 7's
// panels have one series each and their titles say what it is).
PlotPanel polar_panel(const std::string& title, double r_max, bool legend = true) {
  PlotPanel p;
  p.title = title;
  const std::string r = format_g(r_max, 6);
  p.commands = {"set polar", "set angles degrees", "set size square", "unset xtics", "unset ytics",
                "set border 0", "set grid polar 30", "set rtics", "set rrange [0:" + r + "]",
                "set xrange [-" + r + ":" + r + "]", "set yrange [-" + r + ":" + r + "]"};
  if (legend) {
    p.commands.push_back("set bmargin 7");
    p.commands.push_back("set key at graph 0.5, graph -0.04 center top box opaque");
  } else {
    p.commands.push_back("set key off");
  }
  return p;
}

// The largest value of the given columns of the given CSVs, times 1.05 (the outer ring of a
// figure's polar panels); 1 if there is none.
double polar_radius(const std::vector<std::pair<fs::path, std::vector<std::string>>>& columns) {
  double m = 0;
  for (const auto& [file, names] : columns) {
    const CsvTable t = CsvTable::read(file);
    for (const auto& name : names)
      for (const double v : t.column(name))
        if (std::isfinite(v)) m = std::max(m, v);
  }
  return m > 0 ? 1.05 * m : 1.0;
}
}  // namespace

std::vector<std::string> draw_figures(const fs::path& fits, const fs::path& out, std::vector<std::string>* warnings) {
  fs::create_directories(out);
  std::vector<std::string> written;
  auto has = [&](const char* f) { return fs::exists(fits / f); };
  auto F = [&](const char* f) { return fs::absolute(fits / f); };
  // Every figure puts its panels side by side, 650 px wide each (at most
  // 1600 px), so the blocks below only say what is drawn.
  auto render = [&](Figure fig, const std::string& name) {
    if (fig.panels.size() > 1) {
      fig.cols = int(fig.panels.size());
      fig.width_px = std::min(1600, 650 * fig.cols);
      fig.height_px = 600;
    }
    std::string msg;
    if (microplast::render_png(fig, out / name, &msg)) written.push_back(name);
    else if (warnings) warnings->push_back(name + ": " + msg);
  };
  if (has("fig06_rose_hydrostatic.csv") && has("fig06_fit.csv")) {
    Figure f;
    f.title = "Fig. 6: N(alpha), 10-degree bins over 360 degrees";
    const double r6 = polar_radius({{F("fig06_rose_hydrostatic.csv"), {"N"}},
                                    {F("fig06_rose_peak.csv"), {"N"}},
                                    {F("fig06_fit.csv"), {"circle_hydrostatic", "fourier_hydrostatic", "circle_peak", "fourier_peak"}}});
    auto a = polar_panel("hydrostatic (start of shear)", r6);
    a.series = {S(F("fig06_rose_hydrostatic.csv"), "angle_deg", "N", "N(alpha)", "lines", "lc rgb '#1f77b4'"),
                S(F("fig06_fit.csv"), "angle_deg", "circle_hydrostatic", "circle N0", "lines", "dt 2 lc rgb '#444444'"),
                S(F("fig06_fit.csv"), "angle_deg", "fourier_hydrostatic", "N0(1+a cos 2(alpha-alpha0))", "lines", "lc rgb '#d62728'")};
    auto b = polar_panel("peak", r6);
    b.series = {S(F("fig06_rose_peak.csv"), "angle_deg", "N", "N(alpha)", "lines", "lc rgb '#1f77b4'"),
                S(F("fig06_fit.csv"), "angle_deg", "circle_peak", "circle N0", "lines", "dt 2 lc rgb '#444444'"),
                S(F("fig06_fit.csv"), "angle_deg", "fourier_peak", "Fourier fit", "lines", "lc rgb '#d62728'")};
    f.panels = {a, b};
    render(f, "fig06_rose.png");
  }
  if (has("fig07_pairs.csv")) {
    Figure f;
    f.title = "Fig. 7: steady, appearing and disappearing contacts (hydrostatic to peak)";
    const char* cols[3] = {"N_steady", "N_appearing", "N_disappearing"};
    const char* titles[3] = {"(a) steady N_s", "(b) appearing N_g", "(c) disappearing N_d"};
    // (a) at its own scale, (b) and (c) at one (appearing against disappearing is the comparison)
    const double r_steady = polar_radius({{F("fig07_pairs.csv"), {cols[0]}}}),
                 r_changes = polar_radius({{F("fig07_pairs.csv"), {cols[1], cols[2]}}});
    for (int i = 0; i < 3; ++i) {
      auto p = polar_panel(titles[i], i == 0 ? r_steady : r_changes, false);
      p.series = {S(F("fig07_pairs.csv"), "angle_deg", cols[i], "", "lines", "lc rgb '#1f77b4'")};
      f.panels.push_back(p);
    }
    render(f, "fig07_pairs.png");
  }
  if (has("fig08_delta_alpha.csv")) {
    Figure f;
    f.title = "Fig. 8: mean change of contact angle of steady contacts";
    PlotPanel p;
    p.xlabel = "alpha [deg]";
    p.ylabel = "Delta alpha [deg]";
    p.commands = {"set xrange [0:360]", "set xtics 30"};
    p.series = {S(F("fig08_delta_alpha.csv"), "angle_deg", "delta_alpha_deg", "DEM (bin mean)", "linespoints", "pt 7"),
                S(F("fig08_delta_alpha.csv"), "angle_deg", "fit_deg", "c * tau/sigma_N (eq. 1)", "lines", "dt 2 lw 2")};
    f.panels = {p};
    render(f, "fig08_delta_alpha.png");
  }
  if (has("fig09_theta.csv")) {
    Figure f;
    f.title = "Fig. 9: appearing and disappearing contacts on the mobilized plane";
    PlotPanel p;
    p.xlabel = "theta [deg]";
    p.ylabel = "number of contacts (both mobilized planes)";
    p.commands = {"set xrange [-90:90]", "set xtics 30"};
    p.series = {S(F("fig09_theta.csv"), "theta_deg", "N_appearing", "appearing", "linespoints", "pt 7"),
                S(F("fig09_theta.csv"), "theta_deg", "N_disappearing", "disappearing", "linespoints", "pt 5")};
    f.panels = {p};
    render(f, "fig09_theta.png");
  }
  if (has("fig10_mobilized.csv")) {
    Figure f;
    f.title = "Fig. 10: macroscopic stress and dilatancy against the fabric on the mobilized plane";
    PlotPanel a, b;
    a.title = "eq. (2)";
    a.xlabel = "tan(1.08 phi_c)";
    a.ylabel = "tau/sigma_N";
    a.series = {S(F("fig10_mobilized.csv"), "tan108_phi_c", "tau_over_sigma", "DEM snapshots", "points", "pt 7"),
                S(F("fig10_mobilized.csv"), "tan108_phi_c", "tan108_phi_c", "eq. (2)", "lines", "dt 2")};
    b.title = "eq. (3)";
    b.xlabel = "tan(1.08 theta)";
    b.ylabel = "-d eps_N / d gamma";
    b.series = {S(F("fig10_mobilized.csv"), "tan108_theta", "dilatancy", "DEM snapshots", "points", "pt 7"),
                S(F("fig10_mobilized.csv"), "tan108_theta", "tan108_theta", "eq. (3)", "lines", "dt 2")};
    f.panels = {a, b};
    render(f, "fig10_mobilized.png");
  }
  if (has("fig12_eq7_points.csv")) {
    Figure f;
    f.title = "Fig. 12: isotropic compression, eq. (7)";
    PlotPanel p;
    p.xlabel = "(p_x - p)/p";
    p.ylabel = "Delta N_p / N";
    p.logx = true;
    p.logy = true;
    p.commands = {"set yrange [1e-4:*]"};
    p.series = {S(F("fig12_eq7_points.csv"), "x", "dNp_over_N", "DEM, every start", "points", "pt 6 ps 0.8 lc rgb '#888888'"),
                S(F("fig12_eq7_points.csv"), "x", "(column('adopted')>0?column('dNp_over_N'):NaN)",
                  "DEM, adopted (shear-test starts, common x window)", "points", "pt 7 ps 0.8 lc rgb '#d62728'"),
                S(F("fig12_eq7_curve.csv"), "x", "(column('in_fit_range')>0?column('fit'):NaN)",
                  "adopted fit, over its fitted window", "lines", "lw 2 lc rgb '#d62728'"),
                S(F("fig12_eq7_curve.csv"), "x", "(column('beyond_fit_range')>0?column('fit'):NaN)",
                  "adopted fit, extrapolated beyond its window", "lines", "lw 1 dt 4 lc rgb '#d62728'"),
                S(F("fig12_eq7_curve.csv"), "x", "fit_all_starts_full_range", "one fit to every start, whole range", "lines", "dt 3 lc rgb '#444444'"),
                S(F("fig12_eq7_curve.csv"), "x", "paper", "paper 0.009755 x^{0.6}", "lines", "dt 2 lc rgb '#1f77b4'")};
    f.panels = {p};
    render(f, "fig12_eq7.png");
  }
  if (has("hardening_shear.csv")) {
    Figure f;
    f.title = "Hardening from the contraction in shear: p_x on the yield surface against eps_v^p";
    PlotPanel a, b;
    a.title = "eq. (10): p_x = p (1 + (q/(kappa p))^(1/n))";
    a.xlabel = "eps_v^p [%] (contracting branch, constant p)";
    a.ylabel = "ln(p_x/p)";
    b.title = "modified Cam-clay: p_c = p + q^2/(M^2 p)";
    b.xlabel = a.xlabel;
    b.ylabel = "ln(p_c/p)";
    const auto d = F("hardening_shear.csv");
    for (int k = 0; k < 3; ++k) {
      const std::string sel = "(column('run')==" + std::to_string(k) + "?column('%s'):NaN)";
      char ya[160], yb[160];
      std::snprintf(ya, sizeof ya, sel.c_str(), "ln_px_over_p_eq10");
      std::snprintf(yb, sizeof yb, sel.c_str(), "ln_pc_over_p_mcc");
      a.series.push_back(S(d, "(100*column('eps_v_p'))", ya, "run " + std::to_string(k), "points", "pt 7 ps 0.6"));
      b.series.push_back(S(d, "(100*column('eps_v_p'))", yb, "run " + std::to_string(k), "points", "pt 7 ps 0.6"));
    }
    f.panels = {a, b};
    render(f, "hardening_shear.png");
  }
  if (has("elastic_network.csv")) {
    Figure f;
    f.title = "Small-strain moduli of the contact network (affine and relaxed) against the DEM unloading K_2d";
    PlotPanel p;
    p.xlabel = "p [kPa]";
    p.ylabel = "modulus [MPa]";
    p.logx = true;
    const auto d = F("elastic_network.csv");
    p.series = {S(d, "(column('p')/1000)", "(column('K2d_affine')/1e6)", "K_2d affine", "points", "pt 6"),
                S(d, "(column('p')/1000)", "(column('G_affine')/1e6)", "G affine", "points", "pt 4"),
                S(d, "(column('p')/1000)", "(column('K2d_relaxed')/1e6)", "K_2d relaxed", "points", "pt 7"),
                S(d, "(column('p')/1000)", "(column('G_relaxed')/1e6)", "G relaxed", "points", "pt 5"),
                S(d, "(column('p')/1000)", "(column('K2d_dem_unloading')/1e6)", "K_2d of the DEM unloading (fit)", "lines", "dt 2")};
    f.panels = {p};
    render(f, "elastic_network.png");
  }
  if (has("fig13_eq8_points.csv")) {
    Figure f;
    f.title = "Fig. 13: shearing at constant p, eq. (8)";
    PlotPanel a, b;
    a.title = "N = total of the rose (36 N0)";
    a.xlabel = "q/p";
    a.ylabel = "Delta N_q / N";
    a.series = {S(F("fig13_eq8_points.csv"), "q_over_p", "total", "DEM", "points", "pt 7"),
                S(F("fig13_eq8_curve.csv"), "q_over_p", "fit_total", "fit", "lines", "lw 2"),
                S(F("fig13_eq8_curve.csv"), "q_over_p", "paper", "paper 0.012 q/p", "lines", "dt 2")};
    b.title = "N = circle radius N0 (per 10-degree bin)";
    b.xlabel = "q/p";
    b.ylabel = "Delta N_q / N0";
    b.series = {S(F("fig13_eq8_points.csv"), "q_over_p", "per_bin", "DEM (Fourier)", "points", "pt 7"),
                S(F("fig13_eq8_points.csv"), "q_over_p", "per_bin_counts", "DEM (raw bins)", "points", "pt 6"),
                S(F("fig13_eq8_curve.csv"), "q_over_p", "fit_per_bin", "fit", "lines", "lw 2")};
    f.panels = {a, b};
    render(f, "fig13_eq8.png");
  }
  if (has("fig14_yield.csv")) {
    Figure f;
    f.title = "Fig. 14: yield surfaces";
    PlotPanel p;
    p.xlabel = "p/p_x";
    p.ylabel = "q/p_x";
    // the legend below the plot (inside, top left, it hid the paper's eq. (10) near its peak)
    p.commands = {"set xrange [0:1]", "set yrange [0:*]", "set key below box maxrows 3"};
    const auto d = F("fig14_yield.csv");
    p.series = {S(d, "p_over_px", "eq10_paper", "eq. (10), paper kappa=0.813, n=0.6", "lines", "lw 2 lc rgb '#d62728'"),
                S(d, "p_over_px", "eq10_ours", "eq. (10), fitted kappa, n", "lines", "lw 2 dt 2 lc rgb '#d62728'"),
                S(d, "p_over_px", "occ_paper", "original Cam-clay, M=0.856", "lines", "lc rgb '#1f77b4'"),
                S(d, "p_over_px", "occ_ours", "original Cam-clay, M from fitted phi", "lines", "dt 2 lc rgb '#1f77b4'"),
                S(d, "p_over_px", "mcc_paper", "modified Cam-clay, M=0.856", "lines", "lc rgb '#2ca02c'"),
                S(d, "p_over_px", "mcc_ours", "modified Cam-clay, M from fitted phi", "lines", "dt 2 lc rgb '#2ca02c'")};
    f.panels = {p};
    render(f, "fig14_yield.png");
  }
  if (has("fig02_isotropic.csv")) {
    Figure f;
    f.title = "Isotropic compression (Fig. 2) and N(p)";
    PlotPanel a, b;
    a.xlabel = "p [kPa]";
    a.ylabel = "e";
    a.logx = true;
    a.series = {S(F("fig02_isotropic.csv"), "(column('p')/1000)", "e", "DEM", "linespoints", "pt 7 ps 0.5"),
                S(F("fig02_isotropic_fit.csv"), "(column('p')/1000)", "e_ncl", "NCL fit", "lines", "dt 2")};
    b.xlabel = "p [kPa]";
    b.ylabel = "coordination number N = Z";
    b.logx = true;
    b.series = {S(F("fig02_isotropic.csv"), "(column('p')/1000)", "coordination", "DEM", "linespoints", "pt 7 ps 0.5"),
                S(F("fig02_isotropic_fit.csv"), "(column('p')/1000)", "N_fit", "N_ref (p/p_ref)^beta", "lines", "dt 2")};
    f.panels = {a, b};
    render(f, "fig02_isotropic.png");
  }
  for (int k = 0; k < 10; ++k) {
    const std::string name = "fig03_shear_" + std::to_string(k) + ".csv";
    if (!fs::exists(fits / name)) break;
    Figure f;
    f.title = "Shearing at constant p (Fig. 3), run " + std::to_string(k);
    PlotPanel p;
    p.xlabel = "eps_1 [%]";
    p.ylabel = "sigma_1/sigma_3";
    p.y2label = "eps_v, eps_3 [%]";
    const auto d = fs::absolute(fits / name);
    p.series = {S(d, "(100*column('eps_1'))", "stress_ratio", "sigma_1/sigma_3", "lines", "lw 2"),
                S(d, "(100*column('eps_1'))", "(100*column('eps_v'))", "eps_v", "lines", "dt 2", true),
                S(d, "(100*column('eps_1'))", "(100*column('eps_3'))", "eps_3", "lines", "dt 3", true)};
    f.panels = {p};
    render(f, "fig03_shear_" + std::to_string(k) + ".png");
  }
  return written;
}

}  // namespace microplast::analysis
