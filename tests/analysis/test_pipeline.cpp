// The whole calibration on a synthetic campaign with known parameters
// (calibration/analysis/pipeline): 5651 disks, isotropic runs from 5, 20, 50,
// 100, 200 kPa following eq. (7) with a = 0.009755, n = 0.6; N = 3.9 (p/50 kPa)^0.05;
// NCL e = 0.30 - 0.008 ln(p/1 kPa), unloading kappa = 0.002; shearing at
// 25, 50, 100 kPa with contact snapshots whose anisotropy gives eq. (8) with
// b = 0.432 per bin, i.e. b_total = 0.012 and kappa = a/b_total = 0.8129.
//
// Expected: a and n within their 95 % intervals of the truth; kappa (total
// normalisation, adopted because it implies the DEM's peak q/p) = 0.8129 +- 3 %
// (the correlated snapshots of one run make the proportional-fit interval too
// narrow to serve as the tolerance); kappa per bin = kappa total / 36 (exact,
// 1e-9 relative); lambda, e_N, Cam-clay kappa to 1e-6; N_ref, beta to 1e-3
// relative; h_N = beta (1+e_start)/(lambda - kappa) +- 2 %; steady +
// disappearing = contacts of the hydrostatic state (exact); Delta alpha slope
// = 2 deg +- 0.2; the written file loads and equals the returned calibration;
// every figure CSV exists, and with gnuplot every PNG. The rose CSVs of fig06 and fig07 are closed
// outlines: 181 rows, the last equal to the first at its angle + 360 deg (exact; since session 32). The embedded default
// validates and is reproduced from its committed inputs (1e-9 relative), and its manifest is what
// regenerate_default.sh writes from the committed data with the options the manifest records (every
// named file and value equal; session 16).
// Snapshot stress (session 10): the "peak" snapshot of Figs. 6-9 is the sheared snapshot
// with the largest contact (Love-Weber) sigma_1/sigma_3; a header wall spike (sigma_1 = 10
// sigma_3 on an early snapshot of the 50 kPa run, contact stresses untouched) is not picked:
// the picked eps_1 equals that of the largest contact ratio exactly, and with the manifest's
// "snapshot_stress": "walls" (the rule before session 10) the spike's eps_1 is picked exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "microplast/analysis/pipeline.hpp"
#include "microplast/analysis/synthetic.hpp"
#include "microplast/support/csv.hpp"
#include "microplast/support/error.hpp"
#include "microplast/support/plot.hpp"

using namespace microplast::analysis;
namespace fs = std::filesystem;

class Pipeline : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("mp_pipe_" + std::to_string(::getpid()));
    fs::create_directories(dir_ / "in");
    // Seed 2: with seed 1 the 95 % interval of n misses 0.6 by 2e-5, the 5 % event an
    // interval must allow (coverage over 300 seeds is checked in test_fits).
    write_synthetic_campaign(spec_, dir_ / "in", 2);
    PipelineOptions o;
    o.manifest = dir_ / "in" / "manifest.json";
    o.out = dir_ / "out";
    o.figures = microplast::gnuplot_available();
    o.verbose = false;
    result_ = new PipelineResult(run_calibration(o));
  }
  static void TearDownTestSuite() {
    delete result_;
    fs::remove_all(dir_);
  }
  static inline fs::path dir_;
  static inline SyntheticCampaign spec_;
  static inline PipelineResult* result_ = nullptr;
};

TEST_F(Pipeline, Eq7AndEq8AndKappaRecoverTheCampaign) {
  const auto& f = result_->calibration.fits;
  const auto& a = f["eq7"]["a"]["ci95"];
  const auto& n = f["eq7"]["n"]["ci95"];
  EXPECT_LE(a[0].get<double>(), spec_.a7);
  EXPECT_GE(a[1].get<double>(), spec_.a7);
  EXPECT_LE(n[0].get<double>(), spec_.n7);
  EXPECT_GE(n[1].get<double>(), spec_.n7);
  const double kappa_true = spec_.a7 / (spec_.b_bin / 36.0);
  EXPECT_EQ(f["kappa"]["adopted"], "total");
  EXPECT_NEAR(result_->calibration.microstructural.at("kappa").value, kappa_true, 0.03 * kappa_true);
  EXPECT_NEAR(f["kappa"]["per_bin"]["value"].get<double>() * 36.0, f["kappa"]["total"]["value"].get<double>(),
              1e-9 * kappa_true);
  EXPECT_NEAR(f["eq8"]["b_per_bin"]["value"].get<double>(), spec_.b_bin, 0.03 * spec_.b_bin);
}

TEST_F(Pipeline, IsotropicLawCamClayAndHardeningAreConsistent) {
  const auto& c = result_->calibration;
  EXPECT_NEAR(c.modified_cam_clay.at("lambda").value, spec_.lambda, 1e-6);
  EXPECT_NEAR(c.modified_cam_clay.at("e_N").value, spec_.e_N, 1e-6);
  EXPECT_NEAR(c.modified_cam_clay.at("kappa").value, spec_.kappa, 1e-6);
  EXPECT_NEAR(c.microstructural.at("N_ref").value, spec_.N_ref, 1e-3 * spec_.N_ref);  // measured 1.9e-5
  EXPECT_NEAR(c.microstructural.at("beta").value, spec_.beta, 1e-3 * spec_.beta);  // measured -1.2e-4 (seed 2)
  RecordProperty("beta_relative_error", std::to_string(c.microstructural.at("beta").value / spec_.beta - 1));
  RecordProperty("N_ref_relative_error", std::to_string(c.microstructural.at("N_ref").value / spec_.N_ref - 1));
  const double e_start = spec_.e_N - spec_.lambda * std::log(5.0);
  const double h = spec_.beta * (1 + e_start) / (spec_.lambda - spec_.kappa);
  // the isotropic route of h_N (fits.hardening; the file's h_N is adopted from
  // shear by default, tested in test_hardening_network.cpp)
  EXPECT_NEAR(c.fits["hardening"]["c1"]["value"].get<double>(), h, 0.02 * h);
  EXPECT_NEAR(c.microstructural.at("m_K").value, 1.0, 0.02);
}

TEST_F(Pipeline, PairAnalysisIsComplete) {
  const auto& fab = result_->calibration.fits["fabric"];
  EXPECT_EQ(fab["steady"].get<double>() + fab["disappearing"].get<double>(), fab["hydrostatic"]["contacts"].get<double>());
  EXPECT_NEAR(fab["delta_alpha_slope_deg"].get<double>(), spec_.delta_alpha_slope_deg, 0.2);
  EXPECT_GT(fab["theta_mean_appearing_deg"].get<double>(), 0.0);     // Fig. 9: appear at theta > 0
  EXPECT_LT(fab["theta_mean_disappearing_deg"].get<double>(), 0.0);  // and disappear at theta < 0
}

TEST_F(Pipeline, WrittenFileLoadsBackAndFiguresExist) {
  const Calibration back = load_calibration(dir_ / "out" / "calibration.json");
  EXPECT_TRUE(back == result_->calibration);
  EXPECT_EQ(back.provenance.source, "synthetic");
  for (const char* f : {"fig06_rose_hydrostatic.csv", "fig06_fit.csv", "fig07_pairs.csv", "fig08_delta_alpha.csv",
                        "fig09_theta.csv", "fig10_mobilized.csv", "fig12_eq7_points.csv", "fig13_eq8_points.csv",
                        "fig14_yield.csv"})
    EXPECT_TRUE(fs::exists(dir_ / "out" / "fits" / f)) << f;
  if (!microplast::gnuplot_available()) GTEST_SKIP() << "gnuplot not installed: PNGs not checked";
  for (const char* f : {"fig06_rose.png", "fig07_pairs.png", "fig08_delta_alpha.png", "fig09_theta.png",
                        "fig10_mobilized.png", "fig12_eq7.png", "fig13_eq8.png", "fig14_yield.png"})
    EXPECT_TRUE(fs::exists(dir_ / "out" / "figures" / f)) << f;
}

// The two roses of Fig. 6 are drawn at one scale (session 32; until then each panel took its own
// radius and its legend's room, so the hydrostatic rose came out smaller and at another scale).
// Expected, exactly as printed (6 digits): both panels of fig06_rose.gp set rrange [0:R] with R =
// 1.05 x the largest value of the plotted columns (the two roses' N, the circles' and the fits'),
// and x and y ranges [-R:R].
TEST_F(Pipeline, BothRosesOfFig06AreDrawnAtOneScale) {
  if (!microplast::gnuplot_available()) GTEST_SKIP() << "gnuplot not installed: no .gp written";
  const fs::path fits = dir_ / "out" / "fits";
  double m = 0;
  for (const auto& [f, cols] : std::vector<std::pair<const char*, std::vector<std::string>>>{
           {"fig06_rose_hydrostatic.csv", {"N"}},
           {"fig06_rose_peak.csv", {"N"}},
           {"fig06_fit.csv", {"circle_hydrostatic", "fourier_hydrostatic", "circle_peak", "fourier_peak"}}}) {
    const auto t = microplast::CsvTable::read(fits / f);
    for (const auto& c : cols)
      for (const double v : t.column(c)) m = std::max(m, v);
  }
  ASSERT_GT(m, 0.0);
  char r[64];
  std::snprintf(r, sizeof r, "%.6g", 1.05 * m);
  std::ifstream in(dir_ / "out" / "figures" / "fig06_rose.gp");
  std::stringstream gp;
  gp << in.rdbuf();
  const std::string text = gp.str();
  auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("set rrange [0:" + std::string(r) + "]"), 2u) << text;
  EXPECT_EQ(count("set xrange [-" + std::string(r) + ":" + r + "]"), 2u) << text;
  EXPECT_EQ(count("set yrange [-" + std::string(r) + ":" + r + "]"), 2u) << text;
  EXPECT_EQ(count("set rrange"), 2u) << text;  // no other radius
}

// The CSVs behind the polar roses of fig06 and fig07 are closed outlines (session 31's audit: the
// PNGs had a gap at 355 deg, the step from bin 35 back to bin 0 was not drawn). Expected, exactly:
// 36 * 5 + 1 = 181 rows; the last row equals the first but for its angle, first + 360 = 355 deg; the
// row before it is bin 35's upper edge (355 deg, centre 350). The PNGs are drawn from these files.
TEST_F(Pipeline, RoseCsvsOfFig06AndFig07AreClosedOutlines) {
  for (const char* f : {"fig06_rose_hydrostatic.csv", "fig06_rose_peak.csv", "fig07_pairs.csv"}) {
    const auto t = microplast::CsvTable::read(dir_ / "out" / "fits" / f);
    ASSERT_EQ(t.n_rows(), 181u) << f;
    const std::size_t last = t.n_rows() - 1;
    EXPECT_EQ(t.at(0, "angle_deg"), -5.0) << f;
    EXPECT_EQ(t.at(last - 1, "angle_deg"), 355.0) << f;
    EXPECT_EQ(t.at(last - 1, "centre_deg"), 350.0) << f;
    EXPECT_EQ(t.at(last, "angle_deg"), 355.0) << f;
    for (const auto& c : t.columns()) {
      if (c != "angle_deg") {
        EXPECT_EQ(t.at(last, c), t.at(0, c)) << f << " " << c;
      }
    }
  }
}

// The embedded default is reproduced, parameter for parameter (1e-9 relative),
// by running the current code on the inputs committed beside it.
TEST(EmbeddedDefault, IsReproducedFromItsCommittedInputs) {
  const fs::path p = MICROPLAST_DEFAULT_CALIBRATION;
  const fs::path manifest = p.parent_path() / "fits" / "inputs" / "manifest.json";
  if (!fs::exists(p) || !fs::exists(manifest)) GTEST_SKIP() << "no embedded default with inputs";
  const Calibration committed = load_calibration(p);
  PipelineOptions o;
  o.manifest = manifest;
  o.out = fs::temp_directory_path() / ("mp_default_" + std::to_string(::getpid()));
  o.figures = false;
  o.verbose = false;
  const PipelineResult r = run_calibration(o);
  for (const auto& [k, v] : committed.microstructural)
    EXPECT_NEAR(r.calibration.microstructural.at(k).value, v.value, 1e-9 * std::fabs(v.value)) << k;
  for (const auto& [k, v] : committed.modified_cam_clay)
    EXPECT_NEAR(r.calibration.modified_cam_clay.at(k).value, v.value, 1e-9 * std::fabs(v.value)) << k;
  EXPECT_EQ(r.calibration.provenance.disks, committed.provenance.disks);
  fs::remove_all(o.out);
}

namespace {
// Every file a manifest names, resolved against the manifest's folder (weakly canonical), so that two
// manifests written into different folders compare equal when they name the same files.
nlohmann::json resolved(nlohmann::json j, const fs::path& dir) {
  if (j.is_string()) {
    const std::string v = j.get<std::string>();
    if (v.ends_with(".csv") || v.ends_with(".txt")) return fs::weakly_canonical(dir / v).string();
    return j;
  }
  if (j.is_array() || j.is_object())
    for (auto& e : j) e = resolved(e, dir);
  return j;
}
}  // namespace

// The committed manifest is what calibration/analysis/regenerate_default.sh writes from the committed DEM
// data with the options recorded in it ("regenerate_args", written by the script since session 16):
// re-run with --manifest-only into a temporary folder, the two manifests name the same files and carry the
// same values (every path resolved; "scenario" names folders relative to the data and is compared as text).
TEST(EmbeddedDefault, ManifestIsWhatRegenerateDefaultWritesFromTheCommittedData) {
  const fs::path p = MICROPLAST_DEFAULT_CALIBRATION;
  const fs::path manifest = p.parent_path() / "fits" / "inputs" / "manifest.json";
  if (!fs::exists(manifest)) GTEST_SKIP() << "no embedded default with inputs";
  // The committed manifest exists, so the script must be able to run: python3 and bash are
  // installed by scripts/install_deps.sh, and a missing one is a failure, not a skip.
  ASSERT_EQ(std::system("command -v bash > /dev/null 2>&1 && command -v python3 > /dev/null 2>&1"), 0)
      << "bash or python3 not available (scripts/install_deps.sh installs both)";
  nlohmann::json committed;
  {
    std::ifstream in(manifest);
    committed = nlohmann::json::parse(in);
  }
  ASSERT_TRUE(committed.contains("regenerate_args")) << manifest << " has no regenerate_args (installed before session 16)";
  const fs::path root = p.parent_path().parent_path().parent_path();
  const fs::path work = fs::temp_directory_path() / ("mp_regen_" + std::to_string(::getpid()));
  fs::remove_all(work);
  std::string cmd = "cd '" + root.string() + "' && bash calibration/analysis/regenerate_default.sh --manifest-only --work '" +
                    work.string() + "'";
  for (const auto& a : committed["regenerate_args"]) cmd += " '" + a.get<std::string>() + "'";
  cmd += " > '" + (work.string() + ".log") + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  nlohmann::json fresh;
  {
    std::ifstream in(work / "inputs" / "manifest.json");
    fresh = nlohmann::json::parse(in);
  }
  EXPECT_EQ(resolved(fresh, work / "inputs"), resolved(committed, manifest.parent_path()));
  EXPECT_EQ(fresh["shear"].size(), committed["shear"].size());
  fs::remove_all(work);
  fs::remove(work.string() + ".log");
}

TEST(EmbeddedDefault, ValidatesIfPresent) {
  const fs::path p = MICROPLAST_DEFAULT_CALIBRATION;
  if (!fs::exists(p)) GTEST_SKIP() << p << " does not exist yet";
  const Calibration c = load_calibration(p);
  EXPECT_GT(c.microstructural.at("kappa").value, 0.0);
}

namespace {
// the value of a '# key: value' header line of a snapshot file
double header_value(const fs::path& f, const std::string& key) {
  std::ifstream in(f);
  for (std::string l; std::getline(in, l) && l.rfind("#", 0) == 0;)
    if (l.rfind("# " + key + ":", 0) == 0) return std::stod(l.substr(key.size() + 3));
  return std::nan("");
}
// replaces the '# key: value' header line of a snapshot file
void set_header_value(const fs::path& f, const std::string& key, double v) {
  std::ifstream in(f);
  std::stringstream out;
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("# " + key + ":", 0) == 0) {
      std::ostringstream num;
      num.precision(17);
      num << v;
      l = "# " + key + ": " + num.str();
    }
    out << l << "\n";
  }
  in.close();
  std::ofstream(f) << out.str();
}
// a fresh synthetic campaign (seed 2) in dir/in; returns its manifest
fs::path fresh_synthetic_campaign(const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir / "in");
  write_synthetic_campaign(SyntheticCampaign{}, dir / "in", 2);
  return dir / "in" / "manifest.json";
}
nlohmann::json read_json(const fs::path& f) {
  std::ifstream in(f);
  return nlohmann::json::parse(in);
}
}  // namespace

TEST(SnapshotStress, FabricPeakIsTheLargestContactStressRatioNotAWallSpike) {
  const fs::path dir = fs::temp_directory_path() / ("mp_snapstress_" + std::to_string(::getpid()));
  const fs::path mf = fresh_synthetic_campaign(dir);
  nlohmann::json m = read_json(mf);
  // the run of Figs. 6-9: the one closest to p_ref = 50 kPa (its start snapshot's mean wall stress)
  std::size_t run = 0;
  double best = 1e300;
  for (std::size_t k = 0; k < m["shear"].size(); ++k) {
    const fs::path f0 = dir / "in" / m["shear"][k]["snapshots"][0].get<std::string>();
    const double dp = std::fabs(0.5 * (header_value(f0, "sigma_1") + header_value(f0, "sigma_3")) - 50e3);
    if (dp < best) best = dp, run = k;
  }
  const auto& snaps = m["shear"][run]["snapshots"];
  ASSERT_GE(snaps.size(), 4u);
  std::size_t ic = 1;  // largest contact ratio among the sheared snapshots
  for (std::size_t i = 1; i < snaps.size(); ++i) {
    const fs::path f = dir / "in" / snaps[i].get<std::string>(), g = dir / "in" / snaps[ic].get<std::string>();
    if (header_value(f, "sigma_1_contact") / header_value(f, "sigma_3_contact") >
        header_value(g, "sigma_1_contact") / header_value(g, "sigma_3_contact"))
      ic = i;
  }
  const std::size_t is = ic == 1 ? 2 : 1;  // an early snapshot that is not the contact peak: the wall spike
  const fs::path spike = dir / "in" / snaps[is].get<std::string>();
  set_header_value(spike, "sigma_1", 10 * header_value(spike, "sigma_3"));
  const double eps_contact_peak = header_value(dir / "in" / snaps[ic].get<std::string>(), "eps_1");
  const double eps_spike = header_value(spike, "eps_1");
  ASSERT_NE(eps_contact_peak, eps_spike);
  PipelineOptions o;
  o.manifest = mf;
  o.out = dir / "out";
  o.figures = false;
  o.verbose = false;
  const PipelineResult r = run_calibration(o);
  EXPECT_EQ(r.calibration.fits["fabric"]["snapshot_stress"], "contact");
  EXPECT_EQ(r.calibration.fits["fabric"]["peak_snapshot_eps_1"].get<double>(), eps_contact_peak);
  m["snapshot_stress"] = "walls";  // the rule before session 10: the header's wall stresses
  std::ofstream(mf) << m.dump(1) << "\n";
  o.out = dir / "out_walls";
  const PipelineResult w = run_calibration(o);
  EXPECT_EQ(w.calibration.fits["fabric"]["peak_snapshot_eps_1"].get<double>(), eps_spike);
  m["snapshot_stress"] = "both";
  std::ofstream(mf) << m.dump(1) << "\n";
  try {
    (void)run_calibration(o);
    ADD_FAILURE() << "snapshot_stress \"both\" was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("snapshot_stress"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// A sheared snapshot whose sigma_3 is 0 (a specimen without contacts, e.g. a gas stage) is an
// input error naming that snapshot file and the stress it is analysed with: sigma_3_contact
// with the default "snapshot_stress": "contact", sigma_3 with "walls". Nothing is written
// (before, sigma_1/sigma_3 = inf reached the fits and save_calibration refused the file).
TEST(SnapshotStress, ASnapshotWithZeroSigma3IsAnInputErrorNamingItsFileAndNoCalibrationIsWritten) {
  const fs::path dir = fs::temp_directory_path() / ("mp_snapzero_" + std::to_string(::getpid()));
  const fs::path mf = fresh_synthetic_campaign(dir);
  nlohmann::json m = read_json(mf);
  const std::string name = m["shear"][0]["snapshots"][2].get<std::string>();
  const fs::path bad = dir / "in" / name;
  for (const auto& [stress, field] : {std::pair<std::string, std::string>{"contact", "sigma_3_contact"},
                                      std::pair<std::string, std::string>{"walls", "sigma_3"}}) {
    set_header_value(bad, field, 0.0);
    m["snapshot_stress"] = stress;
    std::ofstream(mf) << m.dump(1) << "\n";
    PipelineOptions o;
    o.manifest = mf;
    o.out = dir / ("out_" + stress);
    o.figures = false;
    o.verbose = false;
    try {
      (void)run_calibration(o);
      ADD_FAILURE() << field << " = 0 was accepted";
    } catch (const microplast::InputError& e) {
      EXPECT_EQ(e.field(), field);
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("compressed specimen"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(o.out / "calibration.json"));
  }
  fs::remove_all(dir);
}
