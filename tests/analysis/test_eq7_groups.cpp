// eq. (7) groups across isotropic runs whose start lists differ in length
// (b39b654: group id = the number of groups of the earlier runs + the start's
// index; 17a4ebc numbered run * p_starts.size() + start, so run 0 with two
// starts and run 1 with the single default start both got group 1, i.e. one
// N_start for two packings).
//
// Campaign: the synthetic one of test_pipeline.cpp without noise (noise_N = 0),
// its isotropic list replaced by two runs that follow eq. (7) exactly,
//   N_x = N_start (1 + a x^n), a = 0.009755, n = 0.6, x = (p_x - p_start)/p_start,
//   run 0: iso_from_20kPa.csv with its own p_starts [5, 20] kPa; it begins at
//          20 kPa (as a run started from another's 20 kPa checkpoint), so the
//          5 kPa start has no state and makes no points, but it counts: the
//          20 kPa start is group 1, N_start,1 = 3.9 (20/50)^0.05 = 3.72535450541;
//   run 1: iso_from_50kPa.csv without p_starts: the default start, its first
//          state (50 kPa), group 2, N_start,2 = 3.9.
// Expected (fits/fig12_eq7_points.csv written by run_calibration):
//   * 61 points of each run (every state from its start to 1 MPa), run_group 1
//     for the 20 kPa start and 2 for the run without p_starts (exact integers);
//   * each group's fitted N_start, N_x / (1 + dNp_over_N) with N_x from its own
//     series, equals that run's N_start above to 1e-7 relative at every point,
//     and dNp_over_N = a x^n to 1e-7 (the exact law is recovered).
// With 17a4ebc's numbering both runs are group 1: one N_start for both, so at
// least one run's implied N_start is off by (3.9 - 3.725)/3.8 ~ 2-5 % and the
// test fails.
//
// ManifestSeed: each isotropic entry carries the seed of its run, and the
// pipeline checks it against the series' '# seed:' comment (what microplast-dem
// writes). Expected: with series of seeds 4 and 7 and the manifest saying 4, 7,
// fits.eq7.isotropic_seeds = [4, 7] (exact); with the manifest saying 5 for the
// seed-7 run, an InputError whose field is "isotropic[1].seed"; an entry without
// "seed" takes the comment's.
// ManifestSeed (packing): a run whose specimen was read from a packing file says
// '# seed: packing:<file>' (no seed of its own). Expected: the manifest's seed for it is
// taken unchecked (seeds [4, 7] exactly, no error); without a manifest seed for it the
// seeds are unknown and fits.eq7.isotropic_seeds is absent. Before session 11 the
// comment was read as an integer: an InputError "not an integer".
// ManifestKeys: a top-level key the pipeline does not know (here the misspelt
// "eq8_normalization" for eq8_normalisation) is an InputError whose field is that key and
// whose message lists the allowed keys; before session 24 it was ignored and the fit ran
// with the default normalisation.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "microplast/analysis/pipeline.hpp"
#include "microplast/analysis/synthetic.hpp"
#include "microplast/support/csv.hpp"
#include "microplast/support/error.hpp"

using namespace microplast::analysis;
namespace fs = std::filesystem;

namespace {
// The noise-free synthetic campaign in <tmp>/<tag>_<pid>/in with the manifest's
// isotropic list replaced by `isotropic`; returns the options of a run on it.
PipelineOptions campaign_with(const std::string& tag, const nlohmann::json& isotropic, SyntheticCampaign& spec) {
  const fs::path dir = fs::temp_directory_path() / (tag + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "in");
  spec.noise_N = 0.0;
  write_synthetic_campaign(spec, dir / "in", 2);
  nlohmann::json m;
  {
    std::ifstream in(dir / "in" / "manifest.json");
    m = nlohmann::json::parse(in);
  }
  m["isotropic"] = isotropic;
  {
    std::ofstream out(dir / "in" / "manifest.json");
    out << m.dump(1) << "\n";
  }
  PipelineOptions o;
  o.manifest = dir / "in" / "manifest.json";
  o.out = dir / "out";
  o.figures = false;
  o.verbose = false;
  return o;
}
}  // namespace

TEST(Eq7Groups, RunsWithStartListsOfDifferentLengthGetOneNStartEach) {
  SyntheticCampaign spec;
  const PipelineOptions o = campaign_with(
      "mp_eq7_groups",
      nlohmann::json::array({{{"series", "iso_from_20kPa.csv"}, {"p_starts", {5e3, 20e3}}}, {{"series", "iso_from_50kPa.csv"}}}),
      spec);
  const fs::path dir = o.manifest.parent_path().parent_path();
  run_calibration(o);

  const double N_start_20 = 3.9 * std::pow(20.0 / 50.0, 0.05);  // 3.72535450541
  const double N_start_50 = 3.9;
  // N_x of each run at its states, from its own series
  std::map<double, std::map<double, double>> Z_of;  // start -> p -> Z
  for (const auto& [start, file] : {std::pair{20e3, "iso_from_20kPa.csv"}, std::pair{50e3, "iso_from_50kPa.csv"}}) {
    const auto t = microplast::CsvTable::read(dir / "in" / file);
    const auto p = t.column("p"), Z = t.column("coordination");
    for (std::size_t i = 0; i < p.size(); ++i) Z_of[start][p[i]] = Z[i];
  }
  const auto pts = microplast::CsvTable::read(dir / "out" / "fits" / "fig12_eq7_points.csv");
  const auto p_start = pts.column("p_start"), p_x = pts.column("p_x"), x = pts.column("x"),
             y = pts.column("dNp_over_N"), group = pts.column("run_group");
  std::map<double, int> count;
  for (std::size_t i = 0; i < p_start.size(); ++i) {
    ASSERT_TRUE(p_start[i] == 20e3 || p_start[i] == 50e3) << "unexpected start " << p_start[i];
    ++count[p_start[i]];
    const bool first_run = p_start[i] == 20e3;
    EXPECT_EQ(group[i], first_run ? 1.0 : 2.0) << "p_start " << p_start[i] << " p_x " << p_x[i];
    const auto& Z = Z_of[p_start[i]];
    const auto it = Z.find(p_x[i]);
    ASSERT_NE(it, Z.end()) << "p_x " << p_x[i] << " not a state of its run";
    const double N_start_fitted = it->second / (1.0 + y[i]);
    const double N_start = first_run ? N_start_20 : N_start_50;
    EXPECT_NEAR(N_start_fitted, N_start, 1e-7 * N_start) << "p_start " << p_start[i] << " p_x " << p_x[i];
    EXPECT_NEAR(y[i], spec.a7 * std::pow(x[i], spec.n7), 1e-7) << "p_start " << p_start[i] << " x " << x[i];
  }
  EXPECT_EQ(count[20e3], 61);
  EXPECT_EQ(count[50e3], 61);
  fs::remove_all(dir);
}

namespace {
// The '# seed:' comment of each named series of the campaign, as microplast-dem writes it.
void set_seed_comments(const fs::path& dir, std::initializer_list<std::pair<const char*, const char*>> seeds) {
  for (const auto& [file, seed] : seeds) {
    auto t = microplast::CsvTable::read(dir / "in" / file);
    t.set_comment("seed", seed);
    t.write(dir / "in" / file);
  }
}
// Reads the manifest, lets `edit` change it, writes it back.
template <class Edit>
void edit_manifest(const fs::path& manifest, Edit&& edit) {
  nlohmann::json m;
  {
    std::ifstream in(manifest);
    m = nlohmann::json::parse(in);
  }
  edit(m);
  std::ofstream out(manifest);
  out << m.dump(1) << "\n";
}
}  // namespace

TEST(ManifestSeed, EachIsotropicRunCarriesItsOwnSeedCheckedAgainstItsSeries) {
  SyntheticCampaign spec;
  PipelineOptions o = campaign_with(
      "mp_manifest_seed",
      nlohmann::json::array({{{"series", "iso_from_20kPa.csv"}, {"seed", 4}}, {{"series", "iso_from_50kPa.csv"}}}), spec);
  const fs::path dir = o.manifest.parent_path().parent_path();
  // the runs' own record of their seeds, as microplast-dem writes it
  set_seed_comments(dir, {{"iso_from_20kPa.csv", "4"}, {"iso_from_50kPa.csv", "7"}});
  const PipelineResult r = run_calibration(o);
  EXPECT_EQ(r.calibration.fits["eq7"]["isotropic_seeds"], nlohmann::json::array({4, 7}));
  // a manifest seed that is not the run's
  edit_manifest(o.manifest, [](nlohmann::json& m) { m["isotropic"][1]["seed"] = 5; });
  try {
    run_calibration(o);
    ADD_FAILURE() << "seed 5 for a seed-7 series was accepted";
  } catch (const microplast::InputError& e) {
    EXPECT_EQ(e.field(), "isotropic[1].seed") << e.what();
  }
  fs::remove_all(dir);
}

TEST(ManifestSeed, RunReadFromAPackingHasNoSeedToCheckAndTakesTheManifestsUnchecked) {
  SyntheticCampaign spec;
  PipelineOptions o = campaign_with(
      "mp_manifest_seed_packing",
      nlohmann::json::array({{{"series", "iso_from_20kPa.csv"}, {"seed", 4}}, {{"series", "iso_from_50kPa.csv"}}}), spec);
  const fs::path dir = o.manifest.parent_path().parent_path();
  set_seed_comments(dir, {{"iso_from_20kPa.csv", "packing:pk.txt"}, {"iso_from_50kPa.csv", "7"}});
  const PipelineResult r = run_calibration(o);
  EXPECT_EQ(r.calibration.fits["eq7"]["isotropic_seeds"], nlohmann::json::array({4, 7}));
  // no manifest seed for the packing run: its seed is unknown
  edit_manifest(o.manifest, [](nlohmann::json& m) { m["isotropic"][0].erase("seed"); });
  const PipelineResult r2 = run_calibration(o);
  EXPECT_FALSE(r2.calibration.fits["eq7"].contains("isotropic_seeds")) << r2.calibration.fits["eq7"].dump();
  fs::remove_all(dir);
}

TEST(ManifestKeys, MisspeltTopLevelKeyIsAnInputErrorNamingItAndTheAllowedKeys) {
  SyntheticCampaign spec;
  PipelineOptions o = campaign_with("mp_manifest_keys", nlohmann::json::array({{{"series", "iso_from_50kPa.csv"}}}), spec);
  const fs::path dir = o.manifest.parent_path().parent_path();
  edit_manifest(o.manifest, [](nlohmann::json& m) { m["eq8_normalization"] = "per_bin"; });
  try {
    run_calibration(o);
    ADD_FAILURE() << "the misspelt key eq8_normalization was accepted";
  } catch (const microplast::InputError& e) {
    EXPECT_EQ(e.field(), "eq8_normalization") << e.what();
    EXPECT_NE(std::string(e.what()).find("eq8_normalisation"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(o.manifest.string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(o.out / "calibration.json"));
  fs::remove_all(dir);
}
