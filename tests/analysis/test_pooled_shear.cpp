// Shear runs of several seeds pooled into one calibration (session 16):
// regenerate_default.sh --extra-shear appends the shear runs of other specimens
// (seeds) after the set's own, each marked "pooled": true.
//
// Campaign: two synthetic campaigns (test_pipeline.cpp's, seeds 2 and 3, each with
// constant-p runs at 25, 50 and 100 kPa). The manifest is seed 2's, with the three
// shear entries of seed 3 appended (shear[3..5], files in the folder b/). The
// series carry '# seed: 2' / '# seed: 3' as microplast-dem writes them; seed 3's
// 50 kPa series has p and q scaled by 1.003 (the synthetic runs sit exactly at their
// pressure; real seeds differ by 0.1-0.3 %).
// Expected:
//   * without "pooled" a warning names shear[3] and seed 3 (a run of another seed by
//     mistake); with "pooled": true on shear[3..5] no seed warning, and fits.shear[k].seed
//     is 2, 2, 2, 3, 3, 3 (exact) with "pooled" on k >= 3 only;
//   * Cam-clay M is the mean of the six runs' q_over_p_end of shear_summary.csv
//     (1e-12 relative) and its ci95 is M -+ t(0.975, 5) s / sqrt(6), t = 2.570581836
//     (1e-6 relative), s the sample standard deviation of the six ends;
//   * fits.hardening_shear.h_N is the mean of fits.hardening_shear.runs[].h_N (1e-12
//     relative), each run tagged with its index;
//   * the run of Figs. 6-9 (fits.fabric.run) is the first listed of the two 50 kPa runs,
//     in both orders of the two. Their mean p differ (asserted), so in one order the
//     first listed is not the nearest to 50 kPa: the rule before session 16 (the nearest)
//     picks a seed by noise and fails that order;
//   * "pooled": "yes" is an InputError naming shear[3].pooled.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "microplast/analysis/pipeline.hpp"
#include "microplast/analysis/synthetic.hpp"
#include "microplast/support/csv.hpp"
#include "microplast/support/error.hpp"

using namespace microplast::analysis;
namespace fs = std::filesystem;

namespace {
nlohmann::json read_json(const fs::path& f) {
  std::ifstream in(f);
  return nlohmann::json::parse(in);
}
void write_json(const fs::path& f, const nlohmann::json& j) { std::ofstream(f) << j.dump(1) << "\n"; }
void set_seed_comment(const fs::path& series, const std::string& seed) {
  auto t = microplast::CsvTable::read(series);
  t.set_comment("seed", seed);
  t.write(series);
}
// the series with its p and q columns scaled by `factor` (q/p unchanged): another mean pressure
void scale_mean_stress(const fs::path& series, double factor) {
  const auto t = microplast::CsvTable::read(series);
  microplast::CsvTable out(t.columns());
  for (const auto& [k, v] : t.comments()) out.set_comment(k, v);
  const std::size_t ip = t.column_index("p"), iq = t.column_index("q");
  for (std::size_t i = 0; i < t.n_rows(); ++i) {
    auto row = t.row(i);
    row[ip] *= factor;
    row[iq] *= factor;
    out.add_row(row);
  }
  out.write(series);
}
bool has_seed_warning(const PipelineResult& r) {
  for (const auto& w : r.warnings)
    if (w.find("(provenance.seed)") != std::string::npos) return true;
  return false;
}
}  // namespace

TEST(PooledShear, RunsOfAnotherSeedPoolIntoMAndHardeningAndTheFabricRunIsTheFirstListed) {
  constexpr double kT95Dof5 = 2.570581836;  // Student t, 0.975 quantile, 5 degrees of freedom
  const fs::path dir = fs::temp_directory_path() / ("mp_pooled_shear_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  SyntheticCampaign spec;
  write_synthetic_campaign(spec, dir / "in", 2);
  write_synthetic_campaign(spec, dir / "in" / "b", 3);
  const fs::path mf = dir / "in" / "manifest.json";
  nlohmann::json m = read_json(mf);
  const nlohmann::json mb = read_json(dir / "in" / "b" / "manifest.json");
  ASSERT_EQ(m["shear"].size(), 3u);
  ASSERT_EQ(m["seed"], 2);
  for (auto e : mb["shear"]) {
    set_seed_comment(dir / "in" / "b" / e["series"].get<std::string>(), "3");
    // seed 3's 50 kPa run 0.3 % above seed 2's (the servo's scatter between seeds; the synthetic runs are exact)
    if (e["series"] == "shear_p50.csv") scale_mean_stress(dir / "in" / "b" / "shear_p50.csv", 1.003);
    e["series"] = "b/" + e["series"].get<std::string>();
    for (auto& s : e["snapshots"]) s = "b/" + s.get<std::string>();
    m["shear"].push_back(e);
  }
  for (std::size_t k = 0; k < 3; ++k) set_seed_comment(dir / "in" / m["shear"][k]["series"].get<std::string>(), "2");
  write_json(mf, m);
  PipelineOptions o;
  o.manifest = mf;
  o.out = dir / "out_unmarked";
  o.figures = false;
  o.verbose = false;
  {
    const PipelineResult r = run_calibration(o);
    bool named = false;
    for (const auto& w : r.warnings)
      named = named || (w.find("shear[3] is seed 3") != std::string::npos);
    EXPECT_TRUE(named) << "no warning names shear[3], seed 3";
  }
  for (std::size_t k = 3; k < 6; ++k) m["shear"][k]["pooled"] = true;
  write_json(mf, m);
  o.out = dir / "out";
  const PipelineResult r = run_calibration(o);
  EXPECT_FALSE(has_seed_warning(r));
  const auto& fits = r.calibration.fits;
  ASSERT_EQ(fits["shear"].size(), 6u);
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(fits["shear"][k]["seed"], k < 3 ? 2 : 3) << k;
    EXPECT_EQ(fits["shear"][k].contains("pooled"), k >= 3) << k;
  }
  // M and its interval from the six ends
  const auto sum = microplast::CsvTable::read(o.out / "fits" / "shear_summary.csv");
  const auto ends = sum.column("q_over_p_end"), ps = sum.column("p");
  ASSERT_EQ(ends.size(), 6u);
  double mean = 0, var = 0;
  for (double v : ends) mean += v / 6;
  for (double v : ends) var += (v - mean) * (v - mean) / 5;
  const double half = kT95Dof5 * std::sqrt(var / 6);
  const auto& M = r.calibration.modified_cam_clay.at("M");
  EXPECT_NEAR(M.value, mean, 1e-12 * mean);
  ASSERT_TRUE(M.ci95.has_value());
  EXPECT_NEAR((*M.ci95)[0], mean - half, 1e-6 * mean);
  EXPECT_NEAR((*M.ci95)[1], mean + half, 1e-6 * mean);
  // h_N from shear: the mean over the runs (adopted or not: the synthetic isotropic branch is plastic enough)
  const auto& runs = fits["hardening_shear"]["runs"];
  ASSERT_EQ(runs.size(), 6u);
  double h = 0;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    EXPECT_EQ(runs[k]["run"], k);
    h += runs[k]["h_N"].get<double>() / runs.size();
  }
  EXPECT_NEAR(fits["hardening_shear"]["h_N"]["value"].get<double>(), h, 1e-12 * h);
  // the fabric run: the first listed 50 kPa run, in both orders
  std::size_t a50 = 6, b50 = 6;
  for (std::size_t k = 0; k < 6; ++k)
    if (std::fabs(ps[k] - 50e3) < 0.02 * 50e3) (k < 3 ? a50 : b50) = k;
  ASSERT_LT(a50, 3u);
  ASSERT_LT(b50, 6u);
  ASSERT_NE(ps[a50], ps[b50]) << "the two 50 kPa runs have the same mean p: the order test says nothing";
  // fits.fabric.run names the series as the manifest does (relative to it; until session 16 the absolute
  // path of the machine that fitted, which the committed default carried)
  const auto path_of = [&](std::size_t k) { return m["shear"][k]["series"].get<std::string>(); };
  EXPECT_EQ(fits["fabric"]["run"], path_of(a50));
  std::swap(m["shear"][a50], m["shear"][b50]);
  write_json(mf, m);
  o.out = dir / "out_swapped";
  const PipelineResult s = run_calibration(o);
  EXPECT_EQ(s.calibration.fits["fabric"]["run"], path_of(a50));  // now seed 3's
  EXPECT_NE(s.calibration.fits["fabric"]["run"], r.calibration.fits["fabric"]["run"]);
  // a malformed flag
  m["shear"][3]["pooled"] = "yes";
  write_json(mf, m);
  try {
    (void)run_calibration(o);
    ADD_FAILURE() << "\"pooled\": \"yes\" was accepted";
  } catch (const microplast::InputError& e) {
    EXPECT_EQ(e.field(), "shear[3].pooled") << e.what();
  }
  fs::remove_all(dir);
}
