// What `microplast-calibrate run` checks in a manifest before it fits, and that a failed run
// writes nothing (session 26, the defects D1-D5 and D9 of a user audit; docs/calibration.md,
// "What is checked"). Each test fails on the code before session 26:
//  - a series whose rows span several stages needs "stages": a synthetic shear series with a
//    preparation and a hold before its shear rows (the layout of a microplast-dem series) is
//    refused naming the manifest and `shear[0].stages`; with "stages": ["shear"] M, h_N and
//    R_peak equal those of the campaign without the extra stages exactly; "stages": "all" (what an
//    entry without "stages" did) gives a different M. The same for a `cycles` series that ends in
//    a shear stage (K_ref);
//  - the first snapshot of a shear run must be hydrostatic (walls within 2 %): a reversed list is
//    refused naming `shear[1].snapshots[0]` and the snapshot that is hydrostatic;
//  - every number of the manifest is range-checked (InputError naming the manifest, the field and
//    the range; exit 2 from the program);
//  - a missing snapshot is an InputError naming `shear[0].snapshots[3]`; a failed run leaves OUT as
//    it was (nothing created, or an earlier run's files untouched); a successful one replaces an
//    earlier run's outputs (no stale fit CSV, variant, figure), other files in OUT are kept;
//  - provenance.data_files are the names the manifest gives (no "" for a manifest in the working
//    folder).
// Later sessions add (each test says what it checks and fails on the code before it): the eq. (7)
// exponent, the isotropic h_N and every other fitted parameter outside its model's table refused where
// they are fitted, naming the manifest entry (sessions 36, 37); the variant checked the same way and
// skipped with a warning (37); the small-specimen warnings for the hardening (35) and for kappa and n (37);
// values that leave a fit without data and the text members refused naming the manifest's field (38).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <numbers>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "microplast/analysis/contacts.hpp"
#include "microplast/analysis/pipeline.hpp"
#include "microplast/analysis/synthetic.hpp"
#include "microplast/support/csv.hpp"
#include "microplast/support/error.hpp"

using namespace microplast;
using namespace microplast::analysis;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

fs::path campaign(const std::string& tag, const SyntheticCampaign& spec = {}) {
  const fs::path dir = fs::temp_directory_path() / ("mp_mcheck_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "in");
  write_synthetic_campaign(spec, dir / "in", 2);
  return dir;
}
json read_json(const fs::path& f) {
  std::ifstream in(f);
  return json::parse(in);
}
void write_json(const json& j, const fs::path& f) { std::ofstream(f) << j.dump(1) << "\n"; }
PipelineResult run(const fs::path& manifest, const fs::path& out) {
  PipelineOptions o;
  o.manifest = manifest;
  o.out = out;
  o.figures = false;
  o.verbose = false;
  return run_calibration(o);
}
// The InputError of a run that must fail (an empty error when it did not fail).
struct Failure {
  bool failed = false;
  std::string file, field, what;
};
Failure run_failing(const fs::path& manifest, const fs::path& out) {
  Failure f;
  try {
    (void)run(manifest, out);
  } catch (const InputError& e) {
    f = {true, e.file(), e.field(), e.what()};
  }
  return f;
}
bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }
// The first of r's warnings that contains `part` ("" if none).
std::string warning_containing(const PipelineResult& r, const std::string& part) {
  for (const auto& w : r.warnings)
    if (contains(w, part)) return w;
  return {};
}
// `manifest` with the campaign's manifest `good` changed by `edit` written to it, run into `out`.
template <class Edit>
PipelineResult run_edited(const json& good, Edit edit, const fs::path& manifest, const fs::path& out) {
  json m = good;
  edit(m);
  write_json(m, manifest);
  return run(manifest, out);
}
// A run that must be refused: an InputError of `file` and `field` whose message contains `part`, and
// OUT not created; the error in *got (when given) for the caller's further checks of its text.
void expect_refused(const fs::path& mf, const fs::path& out, const std::string& file, const std::string& field,
                    const std::string& part, const std::string& if_accepted, Failure* got = nullptr) {
  const Failure f = run_failing(mf, out);
  if (got) *got = f;
  ASSERT_TRUE(f.failed) << if_accepted;
  EXPECT_EQ(f.file, file);
  EXPECT_EQ(f.field, field) << f.what;
  EXPECT_TRUE(contains(f.what, part)) << f.what;
  EXPECT_FALSE(fs::exists(out));
}
// No staging folder is left: ".calibrate-partial-*" / ".calibrate-previous-*" inside `out` (since
// the second session-26 change) or ".<out>.calibrate-partial-*" beside it (the first).
bool no_staging_left(const fs::path& out) {
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    if (e.path().filename().string().starts_with("." + out.filename().string() + ".calibrate-partial")) return false;
  if (fs::is_directory(out))
    for (const auto& e : fs::directory_iterator(out))
      if (e.path().filename().string().starts_with(".calibrate-")) return false;
  return true;
}

// `file` with a `stage` column and a `# stages:` comment: `before` rows of an isotropic
// preparation (p from 1 kPa to p0, stage 0 "prep") and a hold at p0 (stage 1 "iso_hold") ahead of
// the file's own rows (stage 2, `name`), or, with `before` = 0, the file's rows as stage 0 `name`
// followed by a shear stage (stage 1 "shear", the rows of `shear_file` from its p).
void add_stages(const fs::path& file, const std::string& name, int before, const fs::path& shear_file = {}) {
  const CsvTable t = CsvTable::read(file);
  std::vector<std::string> cols = t.columns();
  cols.push_back("stage");
  CsvTable out(cols);
  for (const auto& [k, v] : t.comments()) out.set_comment(k, v);
  const std::size_t ip = t.column_index("p"), i1 = t.column_index("sigma_1"), i3 = t.column_index("sigma_3"),
                    iq = t.column_index("q"), ir = t.column_index("stress_ratio"), ie1 = t.column_index("eps_1"),
                    ie3 = t.column_index("eps_3"), iev = t.column_index("eps_v");
  if (before > 0) {
    out.set_comment("stages", "0=prep 1=iso_hold 2=" + name);
    const std::vector<double> first = t.row(0);
    const double p0 = first[ip];
    for (int k = 0; k < 2 * before; ++k) {
      std::vector<double> row = first;
      const double p = k < before ? 1e3 * std::pow(p0 / 1e3, double(k) / before) : p0;
      const double strain = -1e-4 * (2 * before - k);  // compression before the shear's origin
      row[ip] = row[i1] = row[i3] = p;
      row[iq] = 0;
      row[ir] = 1;
      row[ie1] = row[ie3] = strain;
      row[iev] = 2 * strain;
      row.push_back(k < before ? 0 : 1);
      out.add_row(row);
    }
    for (std::size_t r = 0; r < t.n_rows(); ++r) {
      std::vector<double> row = t.row(r);
      row.push_back(2);
      out.add_row(row);
    }
  } else {
    // the file's rows as stages <name>0, <name>1, ...: one per monotonic run of p (loading,
    // unloading, reloading), as microplast-dem numbers its holds and cycles
    std::vector<double> id(t.n_rows(), 0);
    int dir = 0;
    for (std::size_t r = 1; r < t.n_rows(); ++r) {
      const int d = t.row(r)[ip] > t.row(r - 1)[ip] ? 1 : -1;
      id[r] = id[r - 1] + (dir != 0 && d != dir ? 1 : 0);
      dir = d;
    }
    std::string comment;
    for (int k = 0; k <= int(id.back()); ++k) comment += std::to_string(k) + "=" + name + std::to_string(k) + " ";
    out.set_comment("stages", comment + std::to_string(int(id.back()) + 1) + "=shear");
    for (std::size_t r = 0; r < t.n_rows(); ++r) {
      std::vector<double> row = t.row(r);
      row.push_back(id[r]);
      out.add_row(row);
    }
    const double shear_id = id.back() + 1;
    const CsvTable s = CsvTable::read(shear_file);
    const std::vector<double> last = t.row(t.n_rows() - 1);
    for (std::size_t r = 0; r < s.n_rows(); ++r) {
      std::vector<double> row = s.row(r);
      for (const std::size_t c : {ie1, ie3, iev}) row[c] += last[c];
      row[t.column_index("t")] += last[t.column_index("t")] + 0.01;
      row.push_back(shear_id);
      out.add_row(row);
    }
  }
  out.write(file);
}

}  // namespace

// D1: a shear series that also holds its preparation and a hold (as every microplast-dem shear
// series does) needs "stages"; ["shear"] gives exactly the fit of the shear rows alone.
TEST(ManifestStages, ShearSeriesWithSeveralStagesNeedsStagesAndTheShearStageFitsTheShearRowsAlone) {
  const fs::path dir = campaign("shear");
  const fs::path mf = dir / "in" / "manifest.json";
  const PipelineResult base = run(mf, dir / "base");
  json m = read_json(mf);
  const std::string series = m["shear"][0]["series"].get<std::string>();
  add_stages(dir / "in" / series, "shear", 20);
  m["shear"][0] = {{"series", series}, {"snapshots", m["shear"][0]["snapshots"]}};
  write_json(m, mf);
  const Failure f = run_failing(mf, dir / "out");
  ASSERT_TRUE(f.failed) << "a 3-stage shear series without \"stages\" was accepted";
  EXPECT_EQ(f.file, mf.string());
  EXPECT_EQ(f.field, "shear[0].stages");
  EXPECT_TRUE(contains(f.what, series)) << f.what;
  EXPECT_TRUE(contains(f.what, "0=prep 1=iso_hold 2=shear")) << f.what;
  EXPECT_TRUE(contains(f.what, "\"stages\": [\"shear\"]")) << f.what;
  EXPECT_FALSE(fs::exists(dir / "out"));
  EXPECT_TRUE(no_staging_left(dir / "out"));

  m["shear"][0]["stages"] = {"shear"};
  write_json(m, mf);
  const PipelineResult sel = run(mf, dir / "sel");
  const auto& bc = base.calibration;
  const auto& sc = sel.calibration;
  EXPECT_EQ(sc.modified_cam_clay.at("M").value, bc.modified_cam_clay.at("M").value);
  EXPECT_EQ(sc.microstructural.at("h_N").value, bc.microstructural.at("h_N").value);
  EXPECT_EQ(sc.fits["peak"]["R_peak"].get<double>(), bc.fits["peak"]["R_peak"].get<double>());
  EXPECT_EQ(sc.microstructural.at("kappa").value, bc.microstructural.at("kappa").value);

  // "all": every row, what an entry without "stages" took before session 26 — another M
  m["shear"][0]["stages"] = "all";
  write_json(m, mf);
  const PipelineResult all = run(mf, dir / "all");
  EXPECT_NE(all.calibration.fits["shear"][0]["p"].get<double>(), bc.fits["shear"][0]["p"].get<double>());
  std::cout << "shear[0]: stages [shear] p " << sc.fits["shear"][0]["p"] << " R_peak " << sc.fits["shear"][0]["R_peak"]
            << " M " << sc.modified_cam_clay.at("M").value << " h_N " << sc.microstructural.at("h_N").value << "; all: p "
            << all.calibration.fits["shear"][0]["p"] << " R_peak " << all.calibration.fits["shear"][0]["R_peak"] << " M "
            << all.calibration.modified_cam_clay.at("M").value << " h_N " << all.calibration.microstructural.at("h_N").value
            << "\n";

  m["shear"][0]["stages"] = {"shear", 7};
  write_json(m, mf);
  const Failure g = run_failing(mf, dir / "out");
  ASSERT_TRUE(g.failed);
  EXPECT_EQ(g.field, "shear[0].stages[1]");
  EXPECT_TRUE(contains(g.what, "has no row")) << g.what;
  fs::remove_all(dir);
}

// D1, cycles: a cycles series that ends in a shear stage needs "stages"; with the cycles stage
// alone K_ref equals the campaign's.
TEST(ManifestStages, CyclesSeriesEndingInShearNeedsStagesAndTheCyclesStageGivesTheUnloadingFit) {
  const fs::path dir = campaign("cycles");
  const fs::path mf = dir / "in" / "manifest.json";
  const PipelineResult base = run(mf, dir / "base");
  json m = read_json(mf);
  const std::string cycles = m["cycles"].get<std::string>();
  add_stages(dir / "in" / cycles, "cycles", 0, dir / "in" / m["shear"][2]["series"].get<std::string>());
  const Failure f = run_failing(mf, dir / "out");
  ASSERT_TRUE(f.failed) << "a cycles series ending in shear without \"stages\" was accepted";
  EXPECT_EQ(f.file, mf.string());
  EXPECT_EQ(f.field, "cycles.stages");
  EXPECT_TRUE(contains(f.what, "0=cycles0 1=cycles1 2=cycles2")) << f.what;
  EXPECT_TRUE(contains(f.what, "=shear)")) << f.what;
  EXPECT_FALSE(fs::exists(dir / "out"));

  json stages = json::array();
  for (const auto& [n, id] : stage_names(CsvTable::read(dir / "in" / cycles), cycles))
    if (n != "shear") stages.push_back(n);
  m["cycles"] = {{"series", cycles}, {"stages", stages}};
  write_json(m, mf);
  const PipelineResult sel = run(mf, dir / "sel");
  EXPECT_EQ(sel.calibration.microstructural.at("K_ref").value, base.calibration.microstructural.at("K_ref").value);
  EXPECT_EQ(sel.calibration.modified_cam_clay.at("kappa").value, base.calibration.modified_cam_clay.at("kappa").value);
  EXPECT_EQ(sel.calibration.fits["elasticity"]["unload_branches"], base.calibration.fits["elasticity"]["unload_branches"]);
  EXPECT_EQ(base.calibration.fits["elasticity"]["unload_branches"].get<int>(), 5);
  // "all": the shear rows taken as isotropic rows (what an entry without "stages" did)
  m["cycles"]["stages"] = "all";
  write_json(m, mf);
  const PipelineResult all = run(mf, dir / "all");
  EXPECT_NE(all.calibration.microstructural.at("K_ref").value, base.calibration.microstructural.at("K_ref").value);
  std::cout << "K_ref: cycles stages " << sel.calibration.microstructural.at("K_ref").value << ", all "
            << all.calibration.microstructural.at("K_ref").value << "\n";
  fs::remove_all(dir);
}

// D2: the first snapshot of a shear run is its hydrostatic reference; a reversed list is refused.
TEST(ManifestSnapshots, FirstSnapshotOfAShearRunMustBeHydrostatic) {
  const fs::path dir = campaign("order");
  const fs::path mf = dir / "in" / "manifest.json";
  json m = read_json(mf);
  json snaps = m["shear"][1]["snapshots"];
  const std::size_t n = snaps.size();
  json rev = json::array();
  for (std::size_t i = n; i-- > 0;) rev.push_back(snaps[i]);
  m["shear"][1]["snapshots"] = rev;
  write_json(m, mf);
  Failure f;
  expect_refused(mf, dir / "out", mf.string(), "shear[1].snapshots[0]", "is not a hydrostatic state",
                 "a reversed snapshot list was accepted", &f);
  EXPECT_TRUE(contains(f.what, "snapshots[" + std::to_string(n - 1) + "] ('" + snaps[0].get<std::string>() + "') is hydrostatic"))
      << f.what;
  fs::remove_all(dir);
}

// D3: every number of the manifest is range-checked, naming the manifest, the field and the range.
TEST(ManifestNumbers, EveryNumberIsRangeCheckedNamingFieldAndRange) {
  const fs::path dir = campaign("numbers");
  const fs::path mf = dir / "in" / "manifest.json";
  const json good = read_json(mf);
  struct Case {
    std::string pointer, field;
    json value;
    std::string range;
  };
  const std::vector<Case> cases = {
      {"/p_ref", "p_ref", -5e4, "outside the allowed range (1, 1e+09]"},
      {"/p_ref", "p_ref", "50e3", "must be a number in (1, 1e+09]"},
      // at the written floor of p (p_min = 1 Pa): until session 34 every fit ran and the run failed at the
      // check before writing, naming reference_state.p0 of a file the user never wrote
      {"/p_ref", "p_ref", 1.0, "outside the allowed range (1, 1e+09] (p_ref is the written reference_state.p0, which "
                               "must lie above the written floor of p, p_min = 1 Pa)"},
      {"/p_ref", "p_ref", 0.5, "outside the allowed range (1, 1e+09]"},
      {"/iso_p_min", "iso_p_min", -1, "outside the allowed range [0, 1e+09]"},
      {"/ncl_p_min", "ncl_p_min", 2e9, "outside the allowed range [0, 1e+09]"},
      {"/eq7_x_max", "eq7_x_max", 0, "outside the allowed range (0, 1e+06]"},
      {"/eq8_early_q_over_p", "eq8_early_q_over_p", 3, "outside the allowed range (0, 2]"},
      {"/k_n", "k_n", 0, "outside the allowed range (0, 1e+15]"},
      {"/k_t", "k_t", -3e8, "outside the allowed range (0, 1e+15]"},
      {"/network_boundary_layer", "network_boundary_layer", -0.01, "outside the allowed range [0, 10]"},
      {"/disks", "disks", 0, "outside the allowed range [1, 1000000000]"},
      {"/disks", "disks", 56.5, "must be an integer in [1, 1000000000]"},
      {"/seed", "seed", -1, "outside the allowed range [0, "},
      {"/isotropic/1/p_starts", "isotropic[1].p_starts[0]", json::array({-5e3}), "outside the allowed range (0, 1e+09]"},
      {"/eq7_adopted_starts", "eq7_adopted_starts[1]", json::array({50e3, 0}), "outside the allowed range (0, 1e+09]"},
  };
  for (const auto& c : cases) {
    json m = good;
    m[json::json_pointer(c.pointer)] = c.value;
    write_json(m, mf);
    SCOPED_TRACE(c.pointer);
    expect_refused(mf, dir / "out", mf.string(), c.field, c.range, c.pointer + " = " + c.value.dump() + " was accepted");
  }
  // just above the floor the whole run succeeds and writes p_ref as the start (the range ends where
  // the calibration file's reader starts refusing, not before)
  {
    json m = good;
    m["p_ref"] = 1.5;
    write_json(m, mf);
    const PipelineResult r = run(mf, dir / "out_just_above");
    EXPECT_EQ(r.calibration.reference_state.at("p0").value, 1.5);
    EXPECT_TRUE(fs::exists(dir / "out_just_above" / "calibration.json"));
  }
  // the program: exit 2 and the message (before: exit 1, "fit_line: all x are equal")
  json m = good;
  m["p_ref"] = -5e4;
  write_json(m, mf);
  const std::string cmd = std::string("'") + MICROPLAST_CALIBRATE + "' run --manifest '" + mf.string() + "' --out '" +
                          (dir / "out").string() + "' --no-figures --quiet 2> '" + (dir / "err.txt").string() + "'";
  const int st = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(st)) << cmd;
  EXPECT_EQ(WEXITSTATUS(st), 2);
  std::ifstream in(dir / "err.txt");
  std::stringstream err;
  err << in.rdbuf();
  EXPECT_EQ(err.str(), "input error: " + mf.string() + ": field 'p_ref': value -50000 outside the allowed range (1, 1e+09] (p_ref is the "
                       "written reference_state.p0, which must lie above the written floor of p, p_min = 1 Pa)\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

// A DEM campaign of specimens smaller than 5651 disks whose hardening is fitted from the contraction in
// shear is warned about (docs/dem.md's RVE study: that contraction is not converged below 5651 disks).
// Expected: the warning with "1500-disk" for source "dem" and disks 1500; none for disks 5651, none for the
// synthetic campaign's own source at 1500; every fitted number the same in the three runs (a warning only).
TEST(ManifestWarnings, HardeningFromShearOfSpecimensBelow5651DisksIsWarnedAbout) {
  const fs::path dir = campaign("small_specimens");
  const fs::path mf = dir / "in" / "manifest.json";
  const json good = read_json(mf);
  auto run_with = [&](const std::string& source, long long disks, const std::string& tag) {
    return run_edited(
        good,
        [&](json& m) {
          m["source"] = source;
          m["disks"] = disks;
          m["hardening_source"] = "shear";  // the DEM default (the synthetic campaign's manifest asks for "isotropic")
        },
        mf, dir / ("out_" + tag));
  };
  auto warned = [](const PipelineResult& r) { return warning_containing(r, "hardening from the contraction in shear of"); };
  const PipelineResult small = run_with("dem", 1500, "small"), paper = run_with("dem", 5651, "paper"),
                       synthetic = run_with("synthetic", 1500, "synthetic");
  ASSERT_EQ(small.calibration.fits["hardening"]["adopted"], "shear");
  EXPECT_TRUE(contains(warned(small), "of 1500-disk specimens: docs/dem.md's RVE study finds that contraction not "
                                      "converged below 5651 disks"))
      << warned(small);
  EXPECT_EQ(warned(paper), "");
  EXPECT_EQ(warned(synthetic), "");
  EXPECT_EQ(small.calibration.fits["hardening_shear"]["h_N"], paper.calibration.fits["hardening_shear"]["h_N"]);
  EXPECT_EQ(small.calibration.fits["hardening_shear"]["h_N"], synthetic.calibration.fits["hardening_shear"]["h_N"]);
  fs::remove_all(dir);
}

// kappa and n of a DEM campaign below docs/dem.md's RVE for them (the mean of three 1500-disk seeds, or one 5651-disk
// specimen) are warned about whatever the hardening's source (since session 37). The specimens are the isotropic
// runs' distinct seeds (the manifest entries' "seed"), else the runs. Expected, on the synthetic campaign (5
// isotropic runs, hardening from the isotropic branch) with its manifest's source and disks set:
//   dem, 500 disks, no seeds (5 runs)            -> warned, "from 5 isotropic specimen(s) of 500-disk specimens"
//   dem, 1500 disks, every run seed 1            -> warned, "from 1 isotropic specimen(s) of 1500-disk specimens"
//   dem, 1500 disks, seeds 1, 2, 3, 1, 2         -> not warned
//   dem, 5651 disks, every run seed 1            -> not warned
//   synthetic, 500 disks                         -> not warned
// and the same kappa in all five (a warning, nothing else changes).
TEST(ManifestWarnings, KappaAndNFromCampaignsBelowTheirRveAreWarnedAbout) {
  const fs::path dir = campaign("fabric_rve");
  const fs::path mf = dir / "in" / "manifest.json";
  const json good = read_json(mf);
  ASSERT_EQ(good["isotropic"].size(), 5u);
  auto run_with = [&](const std::string& source, long long disks, const std::vector<long long>& seeds, const std::string& tag) {
    return run_edited(
        good,
        [&](json& m) {
          m["source"] = source;
          m["disks"] = disks;
          for (std::size_t k = 0; k < seeds.size(); ++k) m["isotropic"][k]["seed"] = seeds[k];
        },
        mf, dir / ("out_" + tag));
  };
  auto warned = [](const PipelineResult& r) { return warning_containing(r, "kappa and n from "); };
  const PipelineResult r500 = run_with("dem", 500, {}, "500"), r1500_one = run_with("dem", 1500, {1, 1, 1, 1, 1}, "1500a"),
                       r1500_three = run_with("dem", 1500, {1, 2, 3, 1, 2}, "1500b"),
                       r5651 = run_with("dem", 5651, {1, 1, 1, 1, 1}, "5651"), synthetic = run_with("synthetic", 500, {}, "syn");
  EXPECT_TRUE(contains(warned(r500), "kappa and n from 5 isotropic specimen(s) of 500-disk specimens: docs/dem.md's RVE "
                                     "study finds them converged in the mean of three 1500-disk seeds or from one "
                                     "5651-disk specimen"))
      << warned(r500);
  EXPECT_TRUE(contains(warned(r1500_one), "kappa and n from 1 isotropic specimen(s) of 1500-disk specimens"))
      << warned(r1500_one);
  EXPECT_EQ(warned(r1500_three), "");
  EXPECT_EQ(warned(r5651), "");
  EXPECT_EQ(warned(synthetic), "");
  for (const PipelineResult* r : {&r1500_one, &r1500_three, &r5651, &synthetic})
    EXPECT_EQ(r->calibration.microstructural.at("kappa").value, r500.calibration.microstructural.at("kappa").value);
  fs::remove_all(dir);
}

// An eq. (7) exponent outside the model's range of n, (0, 1], is refused where it is fitted, naming the manifest's
// isotropic runs, what the fit read and what to do, and nothing is written (session 36: a single 1500-disk
// specimen gave n = 2.29, refused until then only by the check of the finished file, as microstructural.n.value
// of "<out>/calibration.json (before writing)"). Expected: a synthetic campaign made with n7 = 1.5 (the eq. (7)
// fit's interval contains n7, test_pipeline.cpp) -> InputError(manifest, "isotropic", "... gives n = 1.5...
// outside the model's range (0, 1] of n ...pool more isotropic runs..."); n7 = 0.95, inside -> a calibration
// with n within 0.01 of 0.95.
TEST(ManifestNumbers, AnEq7ExponentOutsideTheModelsRangeIsRefusedNamingTheIsotropicRuns) {
  SyntheticCampaign steep;
  steep.n7 = 1.5;
  const fs::path dir = campaign("eq7_steep", steep);
  const fs::path mf = dir / "in" / "manifest.json";
  const Failure f = run_failing(mf, dir / "out");
  ASSERT_TRUE(f.failed) << "n7 = 1.5 was accepted";
  EXPECT_EQ(f.file, mf.string());
  EXPECT_EQ(f.field, "isotropic");
  EXPECT_TRUE(contains(f.what, "the eq. (7) fit of these isotropic runs gives n = 1.5")) << f.what;
  EXPECT_TRUE(contains(f.what, "outside the model's range (0, 1] of n")) << f.what;
  EXPECT_TRUE(contains(f.what, "pool more isotropic runs")) << f.what;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
  SyntheticCampaign inside;
  inside.n7 = 0.95;
  const fs::path dir1 = campaign("eq7_inside", inside);
  const PipelineResult r = run(dir1 / "in" / "manifest.json", dir1 / "out");
  EXPECT_NEAR(r.calibration.microstructural.at("n").value, 0.95, 0.01);
  fs::remove_all(dir1);
}

// h_N from the isotropic loading branch (hardening_source "isotropic", or no shear run gave one) outside the
// model's range (0, inf) is refused where it is fitted (since session 37: the _dense presets at 500 disks gave
// h_N = -3.1e4, refused until then only by the check of the finished file, as microstructural.h_N.value of
// "<out>/calibration.json (before writing)"). A synthetic campaign whose loading branch is stiffer than its
// unloading (lambda 0.0015 < kappa 0.002: eps_v^p = (lambda - kappa) ln(p/p0) / (1 + e) falls while N grows,
// so the slope of ln N against eps_v^p is negative whatever the noise) gives such an h_N. Expected:
// (The synthetic manifest says hardening_source "isotropic"; the shear cases set "shear", the default.)
//  - shear runs without volume change (shear_contraction 0): InputError(manifest, "cycles", "... gives h_N = -...
//    outside the model's range (0, inf) of h_N, and none of the 3 shear runs gave a hardening ... no contracting
//    branch ..."), no OUT;
//  - the same loading branch with contracting shear runs and hardening_source "isotropic": refused, saying so;
//  - with contracting shear runs and the default hardening_source: h_N from shear, > 0, written; the isotropic
//    branch's h_N is not written as variants/hardening_isotropic.json (nor any other variant), and a warning says
//    so (until session 37 that variant's check failed the whole run).
TEST(ManifestNumbers, AHardeningOutsideTheModelsRangeIsRefusedNamingTheCyclesRunAndWhyShearGaveNone) {
  SyntheticCampaign stiff_loading;
  stiff_loading.lambda = 0.0015;
  stiff_loading.kappa = 0.002;
  SyntheticCampaign no_contraction = stiff_loading;
  no_contraction.shear_contraction = 0;
  {
    const fs::path dir = campaign("hN_flat", no_contraction);
    const fs::path mf = dir / "in" / "manifest.json";
    json m = read_json(mf);
    m["hardening_source"] = "shear";
    write_json(m, mf);
    Failure f;
    expect_refused(mf, dir / "out", mf.string(), "cycles", "the hardening fit of the isotropic loading branch of ",
                   "h_N < 0 with shear runs that do not contract was accepted", &f);
    EXPECT_TRUE(contains(f.what, " gives h_N = -")) << f.what;
    EXPECT_TRUE(contains(f.what, "outside the model's range (0, inf) of h_N")) << f.what;
    EXPECT_TRUE(contains(f.what, "none of the 3 shear runs gave a hardening to use instead")) << f.what;
    EXPECT_TRUE(contains(f.what, "no contracting branch at the start of shearing")) << f.what;
    fs::remove_all(dir);
  }
  {
    const fs::path dir = campaign("hN_iso", stiff_loading);
    const fs::path mf = dir / "in" / "manifest.json";
    ASSERT_EQ(read_json(mf)["hardening_source"], "isotropic");
    Failure f;
    expect_refused(mf, dir / "out", mf.string(), "cycles", "outside the model's range (0, inf) of h_N",
                   "h_N < 0 from hardening_source isotropic was accepted", &f);
    EXPECT_TRUE(contains(f.what, "(hardening_source \"isotropic\")")) << f.what;
    fs::remove_all(dir);
  }
  {
    const fs::path dir = campaign("hN_shear", stiff_loading);
    const fs::path mf = dir / "in" / "manifest.json";
    json m = read_json(mf);
    m["hardening_source"] = "shear";
    write_json(m, mf);
    const PipelineResult r = run(mf, dir / "out");
    EXPECT_GT(r.calibration.microstructural.at("h_N").value, 0.0);
    // the isotropic branch's h_N is not written as a variant, and that is said
    EXPECT_TRUE(fs::exists(dir / "out" / "calibration.json"));
    EXPECT_FALSE(fs::exists(dir / "out" / "variants" / "hardening_isotropic.json"));
    // (nor the shear variant in its place: it would repeat calibration.json)
    EXPECT_FALSE(fs::exists(dir / "out" / "variants" / "hardening_shear.json"));
    EXPECT_EQ(std::count_if(r.warnings.begin(), r.warnings.end(), [](const std::string& w) {
                return contains(w, "variants/hardening_isotropic.json (the hardening of both models from the isotropic "
                                   "branch) is not written: the fitted microstructural.h_N = -") &&
                       contains(w, "is outside the model's range (0, inf) of h_N");
              }),
              1);
    fs::remove_all(dir);
  }
}

// Manifest values that leave a fit without data are refused naming the manifest's field (since session 38;
// found by mutating every member of the synthetic campaign's manifest: each ended in a generic fit error, exit 1,
// naming neither file nor field). Expected, each an InputError of the manifest, no OUT:
//   shear[0].series = the isotropic cycles series   -> field "shear[0].series", "does not shear: its peak q/p is 0"
//                                                      (was "fit_line: all x are equal")
//   eq7_x_max = 1e-300 (the starts' own 5 points)   -> field "eq7_x_max", "holds 5 points, not more than the 7
//                                                      parameters" (was "fit_curve: 5 points cannot fit 7 parameters")
//   iso_p_min = 1e9 Pa (above every run's p)        -> field "iso_p_min", "give 0 eq. (7) loading points"
//                                                      (was "fit_eq7: need at least 4 points, got 0")
// and the untouched manifest still calibrates (the checks refuse nothing the campaign needs).
TEST(ManifestNumbers, ValuesThatLeaveAFitWithoutDataAreRefusedNamingTheFieldNotAGenericFitError) {
  const fs::path dir = campaign("fit_without_data");
  const fs::path mf = dir / "in" / "manifest.json";
  const json good = read_json(mf);
  const auto refused = [&](const std::function<void(json&)>& edit, const std::string& field, const std::string& part) {
    json m = good;
    edit(m);
    write_json(m, mf);
    expect_refused(mf, dir / "out", mf.string(), field, part, "accepted: " + field);
  };
  refused([](json& m) { m["shear"][0]["series"] = m["cycles"]; }, "shear[0].series",
          "iso_cycles.csv does not shear: its peak q/p is 0 (sigma_1/sigma_3 1), below 0.1");
  refused([](json& m) { m["eq7_x_max"] = 1e-300; }, "eq7_x_max",
          "of the adopted starts holds 5 points, not more than the 7 parameters of the eq. (7) fit");
  refused([](json& m) { m["iso_p_min"] = 1e9; }, "iso_p_min",
          "the isotropic runs give 0 eq. (7) loading points beyond their starting p");
  write_json(good, mf);
  EXPECT_NO_THROW((void)run(mf, dir / "out"));
  fs::remove_all(dir);
}

// The manifest's text members (since session 38): `source` one of provenance.source's values (before, "abc"
// was refused only at the check of the finished file, as provenance.source of OUT/calibration.json), scenario,
// notes, description, comment strings, regenerate_args an array of strings (before, any JSON passed). Expected:
// each refused naming the manifest and the member; "hand" and string text accepted.
TEST(ManifestFiles, TextMembersAreStringsAndTheSourceIsAProvenanceSource) {
  const fs::path dir = campaign("text_members");
  const fs::path mf = dir / "in" / "manifest.json";
  const json good = read_json(mf);
  const auto with = [&](const std::string& key, const json& value) {
    json m = good;
    m[key] = value;
    write_json(m, mf);
  };
  with("source", "abc");
  expect_refused(mf, dir / "out", mf.string(), "source",
                 "is \"abc\"; allowed: dem, paper, hand, synthetic, external (it becomes provenance.source)", "source abc");
  with("source", 5);
  expect_refused(mf, dir / "out", mf.string(), "source", "allowed: dem, paper", "source 5");
  for (const char* k : {"scenario", "notes", "description", "comment"}) {
    with(k, 3);
    expect_refused(mf, dir / "out", mf.string(), k, "must be a string (free text)", std::string(k) + " 3");
  }
  for (const json& bad : {json("--disks 500"), json::array({"--disks", 500})}) {
    with("regenerate_args", bad);
    expect_refused(mf, dir / "out", mf.string(), "regenerate_args", "must be an array of strings", bad.dump());
  }
  json m = good;
  m["source"] = "hand";
  m["description"] = "a campaign";
  m["regenerate_args"] = json::array({"--disks", "500"});
  write_json(m, mf);
  const PipelineResult r = run(mf, dir / "out");
  EXPECT_EQ(r.calibration.provenance.source, "hand");
  fs::remove_all(dir);
}

// Every other fitted parameter outside its model's range is refused before anything is written, naming the manifest
// entry whose runs it comes from, the fit and the range (since session 37; until then the check of the finished file
// alone, as 'microstructural.<name>.value' of "<out>/calibration.json (before writing)"). Expected, on synthetic
// campaigns made with the value outside the range:
//  - isotropic law exponent beta = 2.5 (the model's (0, 2]): InputError(manifest, "cycles", "the fitted
//    microstructural.beta = <2.5 to 0.01> ... is outside the model's range (0, 2] of beta"), no OUT (measured
//    2.4999998: the synthetic law has noise 2e-4 on N alone);
//  - eq. (8) b_bin = 0.02 instead of 0.432 (a contact fabric that shear hardly turns: kappa = a / b about 20 times
//    the default campaign's 0.8-1, above the model's (0, 10]; measured 21.2 with the total normalisation):
//    InputError(manifest, "shear", "the fitted microstructural.kappa = <above 10>"), no OUT.
TEST(ManifestNumbers, AFittedParameterOutsideItsModelsRangeIsRefusedNamingTheRunsItComesFrom) {
  // the number the refusal gives after "the fitted <section>.<name> = "
  const auto fitted_value = [](const std::string& what, const std::string& key) {
    const auto at = what.find("the fitted " + key + " = ");
    return at == std::string::npos ? std::nan("") : std::stod(what.substr(at + key.size() + 14));
  };
  {
    SyntheticCampaign steep;
    steep.beta = 2.5;
    const fs::path dir = campaign("beta_steep", steep);
    const fs::path mf = dir / "in" / "manifest.json";
    Failure f;
    expect_refused(mf, dir / "out", mf.string(), "cycles", "the fitted microstructural.beta = ",
                   "beta = 2.5 was accepted", &f);
    EXPECT_NEAR(fitted_value(f.what, "microstructural.beta"), 2.5, 0.01) << f.what;
    EXPECT_TRUE(contains(f.what, "(isotropic law exponent) is outside the model's range (0, 2] of beta")) << f.what;
    fs::remove_all(dir);
  }
  {
    SyntheticCampaign weak_anisotropy;
    weak_anisotropy.b_bin = 0.02;
    const fs::path dir = campaign("kappa_big", weak_anisotropy);
    const fs::path mf = dir / "in" / "manifest.json";
    Failure f;
    expect_refused(mf, dir / "out", mf.string(), "shear", "the fitted microstructural.kappa = ",
                   "kappa above 10 was accepted", &f);
    EXPECT_GT(fitted_value(f.what, "microstructural.kappa"), 10.0) << f.what;
    EXPECT_TRUE(contains(f.what, "is outside the model's range (0, 10] of kappa")) << f.what;
    fs::remove_all(dir);
  }
}

// A shear run's snapshot with fewer contacts than the fabric fits take (10) is an input error naming
// the snapshot's file and '(contacts)', before any fit and with no OUT (until session 34 the run ended
// in "fit_fabric: need at least 10 contacts, got 0", exit 1, naming no file).
TEST(ManifestSnapshots, ASnapshotWithTooFewContactsIsRefusedNamingItsFile) {
  const fs::path dir = campaign("few");
  const fs::path mf = dir / "in" / "manifest.json";
  json m = read_json(mf);
  const fs::path few = dir / "in" / "few.contacts.csv";
  {
    // the header of a sheared snapshot of the campaign, and no contact rows
    const fs::path src = dir / "in" / m["shear"][0]["snapshots"][2].get<std::string>();
    std::ifstream in(src);
    std::ofstream o(few);
    for (std::string line; std::getline(in, line) && line.rfind("id_i", 0) != 0;) o << line << "\n";
    o << "id_i,id_j,alpha_deg,branch_length,f_n,f_t,sliding\n";
  }
  m["shear"][0]["snapshots"][2] = "few.contacts.csv";
  write_json(m, mf);
  expect_refused(mf, dir / "out", few.string(), "(contacts)", "has 0 contacts; the fits of N(alpha) need at least 10",
                 "a snapshot without contacts was accepted");
  fs::remove_all(dir);
}

// D4, D5: a missing file names its manifest entry; a failed run leaves OUT as it was; a successful
// run replaces every output of an earlier one and keeps the other files.
TEST(ManifestFiles, MissingSnapshotNamesItsEntryAndAFailedRunLeavesOutAsItWas) {
  const fs::path dir = campaign("files");
  const fs::path mf = dir / "in" / "manifest.json";
  const json good = read_json(mf);
  json m = good;
  m["shear"][0]["snapshots"][3] = "nosuch.contacts.csv";
  write_json(m, mf);
  const fs::path deep = dir / "a" / "b" / "out";
  const Failure f = run_failing(mf, deep);
  ASSERT_TRUE(f.failed);
  EXPECT_EQ(f.file, mf.string());
  EXPECT_EQ(f.field, "shear[0].snapshots[3]");
  EXPECT_EQ(f.what, mf.string() + ": field 'shear[0].snapshots[3]': cannot open '" + (dir / "in" / "nosuch.contacts.csv").string() +
                        "' (names are relative to the manifest's folder)");
  EXPECT_FALSE(fs::exists(dir / "a")) << "a failed run created the folders of OUT";

  // an earlier run's outputs, a stale one of a run with more shear runs, and a file of the user
  write_json(good, mf);
  const fs::path out = dir / "out";
  (void)run(mf, out);
  std::ofstream(out / "fits" / "fig03_shear_9.csv") << "eps_1\n0\n";
  std::ofstream(out / "variants" / "old_variant.json") << "{}\n";
  fs::create_directories(out / "figures");
  std::ofstream(out / "figures" / "old.png") << "x";
  std::ofstream(out / "notes.txt") << "mine\n";
  std::ofstream(out / "fits" / "README.md") << "mine\n";
  const auto before = fs::last_write_time(out / "calibration.json");
  std::ifstream c0(out / "calibration.json");
  std::stringstream cal_before;
  cal_before << c0.rdbuf();

  write_json(m, mf);  // the missing snapshot again: OUT stays as it was
  const Failure g = run_failing(mf, out);
  ASSERT_TRUE(g.failed);
  EXPECT_EQ(g.field, "shear[0].snapshots[3]");
  EXPECT_EQ(fs::last_write_time(out / "calibration.json"), before);
  EXPECT_TRUE(fs::exists(out / "fits" / "fig03_shear_9.csv"));
  EXPECT_TRUE(no_staging_left(out));

  // a failure after some fits were computed (a reversed snapshot list of the last run): OUT as it was
  json late = good;
  json rev = json::array();
  for (std::size_t i = good["shear"][2]["snapshots"].size(); i-- > 0;) rev.push_back(good["shear"][2]["snapshots"][i]);
  late["shear"][2]["snapshots"] = rev;
  write_json(late, mf);
  const Failure h = run_failing(mf, out);
  ASSERT_TRUE(h.failed);
  EXPECT_EQ(h.field, "shear[2].snapshots[0]");
  std::ifstream c1(out / "calibration.json");
  std::stringstream cal_after;
  cal_after << c1.rdbuf();
  EXPECT_EQ(cal_after.str(), cal_before.str());
  EXPECT_TRUE(no_staging_left(out));

  write_json(good, mf);
  const PipelineResult r = run(mf, out);
  EXPECT_FALSE(fs::exists(out / "fits" / "fig03_shear_9.csv")) << "a stale fit CSV survived";
  EXPECT_FALSE(fs::exists(out / "variants" / "old_variant.json"));
  EXPECT_FALSE(fs::exists(out / "figures" / "old.png"));
  EXPECT_TRUE(fs::exists(out / "notes.txt"));
  EXPECT_TRUE(fs::exists(out / "fits" / "README.md"));
  for (const auto& w : r.written) EXPECT_TRUE(fs::exists(out / w)) << w;
  std::size_t csv = 0;
  for (const auto& e : fs::directory_iterator(out / "fits")) csv += e.path().extension() == ".csv";
  std::size_t listed = 0;
  for (const auto& w : r.written) listed += w.starts_with("fits/");
  EXPECT_EQ(csv, listed);
  EXPECT_TRUE(no_staging_left(out));

  // a move into OUT that fails (OUT/fits is a file, so the new fits/ cannot be made): the earlier
  // run's outputs are put back as they were, nothing of this run stays, and the error is reported
  std::ifstream c2(out / "calibration.json");
  std::stringstream cal_good;
  cal_good << c2.rdbuf();
  fs::remove_all(out / "fits");
  std::ofstream(out / "fits") << "not a folder\n";
  bool threw = false;
  try {
    (void)run(mf, out);
  } catch (const std::exception&) {
    threw = true;
  }
  EXPECT_TRUE(threw) << "a run whose outputs could not be moved into OUT did not fail";
  std::ifstream c3(out / "calibration.json");
  std::stringstream cal_back;
  cal_back << c3.rdbuf();
  EXPECT_EQ(cal_back.str(), cal_good.str()) << "the earlier calibration.json was not put back";
  EXPECT_TRUE(fs::exists(out / "variants")) ;
  EXPECT_TRUE(fs::is_regular_file(out / "fits"));
  EXPECT_TRUE(fs::exists(out / "notes.txt"));
  EXPECT_TRUE(no_staging_left(out));
  fs::remove_all(dir);
}

// D9: provenance.data_files are the names the manifest gives, for a manifest in the working folder
// too (fs::relative(f, "") gave "" for every network snapshot).
TEST(ManifestFiles, DataFilesAreTheManifestsNamesForAManifestInTheWorkingFolder) {
  const fs::path dir = campaign("data_files");
  const fs::path in = dir / "in";
  // a network snapshot with its particles: a hexagonal lattice of 10 x 10 disks, d = 1 mm
  ContactSnapshot snap;
  std::vector<Particle> parts;
  const double d = 1e-3, h = d * std::sqrt(3.0) / 2;
  for (int j = 0; j < 10; ++j)
    for (int i = 0; i < 10; ++i) parts.push_back({j * 10 + i, d * (i + 0.5 * (j % 2)) + d, h * j + d, d / 2, 0, 0, 0});
  for (std::size_t a = 0; a < parts.size(); ++a)
    for (std::size_t b = a + 1; b < parts.size(); ++b) {
      const double dx = parts[b].x - parts[a].x, dy = parts[b].y - parts[a].y;
      if (std::fabs(std::hypot(dx, dy) - d) > 1e-9 * d) continue;
      Contact c;
      double al = std::atan2(dy, dx) * 180 / std::numbers::pi;
      c.id_i = parts[a].id;
      c.id_j = parts[b].id;
      if (al < 0) { al += 180; std::swap(c.id_i, c.id_j); }
      if (al >= 180) al -= 180;
      c.alpha_deg = al;
      c.branch_length = d;
      c.f_n = 1;
      snap.contacts.push_back(c);
    }
  snap.meta["box"] = "0 0.012 0 0.0105";
  snap.meta["n_particles"] = "100";
  snap.meta["sigma_1"] = snap.meta["sigma_3"] = "50000";
  write_contact_snapshot(snap, in / "lattice.contacts.csv");
  write_particles(parts, {}, in / "lattice.particles.csv");
  json m = read_json(in / "manifest.json");
  m["network"] = {"lattice.contacts.csv"};
  write_json(m, in / "manifest.json");
  std::vector<std::string> names;
  for (const auto& e : m["isotropic"]) names.push_back(e["series"].get<std::string>());
  names.push_back(m["cycles"].get<std::string>());
  for (const auto& e : m["shear"]) {
    names.push_back(e["series"].get<std::string>());
    for (const auto& s : e["snapshots"]) names.push_back(s.get<std::string>());
  }
  names.push_back("lattice.contacts.csv");
  const fs::path cwd = fs::current_path();
  fs::current_path(in);
  PipelineResult r;
  try {
    r = run("manifest.json", dir / "out");
  } catch (...) {
    fs::current_path(cwd);
    throw;
  }
  fs::current_path(cwd);
  EXPECT_EQ(r.calibration.provenance.data_files, names);
  EXPECT_EQ(r.calibration.fits["elasticity"]["network"]["snapshots"].get<int>(), 1);
  fs::remove_all(dir);
}
