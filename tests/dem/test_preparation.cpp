// Preparation and peak criterion (docs/dem.md, "Preparation" and "peak snapshot").
//  - Friction schedule of the preparation: compaction of the same generated gas (150 disks,
//    seed 4) to 20 kPa at phi_mu = 0 deg, then the working 16 deg from the hold on, ends denser
//    than compaction at 16 deg throughout: e(0 deg) < e(16 deg) - 0.01 (measured 1500 disks:
//    0.207 against 0.232 at 5 kPa, docs/dem_studies/prep.csv), and the time series records the
//    friction of every stage (0 during the preparation, 16 after).
//  - Peak snapshot criterion: the `peak` snapshot is chosen on sigma_1/sigma_3 of the stresses
//    averaged over the trailing eps_1 window `peak_window` (0.5 %; none before the stage has
//    covered one window). Checked against an
//    independent recomputation from the time series: its header value equals the trailing
//    mean at its row (1e-12), it is the largest trailing mean up to that row, and the largest
//    one of the whole stage lies at most 0.25 % of eps_1 after it (the refresh interval). The
//    row-ratio maximum of the same run is a fluctuation on another row (1.99 against the
//    smoothed 1.68), so a criterion on the row ratio would fail the test.
//  - peak_window outside [0, 0.1] is rejected naming the field.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <vector>

#include "microplast/dem/scenario.hpp"
#include "dem_test_support.hpp"
#include "microplast/support/csv.hpp"
#include "microplast/support/error.hpp"

using namespace microplast;
using namespace microplast::dem;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {
fs::path tmpdir(const std::string& name) { return test::fresh_tmpdir("prep_test", name); }
json gas(int n, const fs::path& out, double phi_prep) {
  json j;
  j["name"] = "t";
  j["specimen"] = {{"n_particles", n}, {"seed", 4}};
  j["output"] = {{"directory", out.string()}, {"vtu", false}, {"figures", false}, {"progress", false}};
  j["numerics"] = {{"checkpoint_interval", 0}};
  j["stages"] = json::array();
  j["stages"].push_back({{"type", "isotropic"}, {"name", "prep"}, {"p", 20e3}, {"max_inertial_number", 2e-2},
                         {"unbalanced_tolerance", 1e-3}, {"stress_tolerance", 0.005}, {"output_interval", 1000},
                         {"friction_angle_deg", phi_prep}});
  j["stages"].push_back({{"type", "isotropic"}, {"name", "hold"}, {"p", 20e3}, {"min_steps", 5000},
                         {"unbalanced_tolerance", 1e-3}, {"output_interval", 1000}, {"friction_angle_deg", 16.0}});
  return j;
}
}  // namespace

TEST(DemPreparation, FrictionlessCompactionIsDenserThanCompactionAtTheWorkingFriction) {
  double e[2] = {0, 0};
  const double phi[2] = {0.0, 16.0};
  for (int k = 0; k < 2; ++k) {
    const fs::path out = tmpdir("phi" + std::to_string(k));
    Runner r(parse_scenario(gas(150, out, phi[k]), "prep.json"));
    ASSERT_TRUE(r.run(false));
    const CsvTable t = CsvTable::read(out / "t.timeseries.csv");
    for (std::size_t i = 0; i < t.n_rows(); ++i)
      EXPECT_NEAR(t.at(i, "friction_angle_deg"), t.at(i, "stage") == 0 ? phi[k] : 16.0, 1e-9);
    const CsvTable h = CsvTable::read(out / "t.elgp.csv");
    ASSERT_EQ(h.n_rows(), 2u);
    e[k] = h.at(1, "e");
    EXPECT_NEAR(h.at(1, "p"), 20e3, 0.02 * 20e3);
  }
  std::cout << "e at 20 kPa after compaction at 0 deg: " << e[0] << ", at 16 deg: " << e[1] << "\n";
  EXPECT_LT(e[0], e[1] - 0.01);
}

TEST(DemPreparation, PeakSnapshotIsTheMaximumOfTheTrailingWindowMean) {
  const fs::path out = tmpdir("peak");
  json j = gas(150, out, 16.0);
  j["stages"].erase(1);
  const double window = 0.005;
  j["stages"].push_back({{"type", "shear"}, {"name", "sh"}, {"control", "constant_p"}, {"p", 20e3},
                         {"axial_strain", 0.04}, {"inertial_number", 1e-3}, {"snapshot_interval", 0.0},
                         {"snapshot_start", false}, {"snapshot_peak", true}, {"peak_window", window},
                         {"output_interval", 200}});
  Runner r(parse_scenario(j, "peak.json"));
  ASSERT_TRUE(r.run(false));
  const CsvTable t = CsvTable::read(out / "t.timeseries.csv");
  std::vector<double> e1, s1, s3, row_ratio;
  for (std::size_t i = 0; i < t.n_rows(); ++i) {
    if (t.at(i, "stage") != 1) continue;
    e1.push_back(t.at(i, "eps_1"));
    s1.push_back(t.at(i, "sigma_1"));
    s3.push_back(t.at(i, "sigma_3"));
    row_ratio.push_back(t.at(i, "stress_ratio"));
  }
  ASSERT_GT(e1.size(), 50u);
  std::vector<double> trailing(e1.size());
  for (std::size_t i = 0; i < e1.size(); ++i) {
    double a = 0, b = 0;
    bool full = false;  // defined once the stage covers a whole window
    for (std::size_t k = i + 1; k-- > 0;) {
      if (e1[k] < e1[i] - window) { full = true; break; }
      a += s1[k];
      b += s3[k];
    }
    trailing[i] = full ? a / b : 0.0;
  }
  const CsvTable snap = CsvTable::read(out / "t_sh_peak.contacts.csv");
  const double e_snap = std::stod(snap.comments().at("eps_1"));
  const double r_snap = std::stod(snap.comments().at("stress_ratio_window"));
  std::size_t is = 0;
  for (std::size_t i = 0; i < e1.size(); ++i)
    if (std::fabs(e1[i] - e_snap) < std::fabs(e1[is] - e_snap)) is = i;
  ASSERT_LT(std::fabs(e1[is] - e_snap), 1e-12);
  EXPECT_GT(e_snap, window);
  const std::size_t iw = static_cast<std::size_t>(std::max_element(trailing.begin(), trailing.end()) - trailing.begin());
  const std::size_t ir = static_cast<std::size_t>(std::max_element(row_ratio.begin(), row_ratio.end()) - row_ratio.begin());
  std::cout << "peak snapshot at eps_1 " << e_snap << " (trailing mean " << r_snap << "), maximum of the trailing mean "
            << trailing[iw] << " at " << e1[iw] << ", maximum row ratio " << row_ratio[ir] << " at " << e1[ir] << "\n";
  EXPECT_NEAR(r_snap, trailing[is], 1e-12 * trailing[is]);
  EXPECT_DOUBLE_EQ(r_snap, *std::max_element(trailing.begin(), trailing.begin() + static_cast<std::ptrdiff_t>(is) + 1));
  EXPECT_GE(e1[iw], e_snap - 1e-12);
  EXPECT_LE(e1[iw], e_snap + 0.0025 + 1e-9);
  // the row-ratio maximum is a fluctuation well above the smoothed peak, on another row (this run:
  // 1.99 at 0.85 % against 1.68 at 1.02 %): a criterion on the row ratio would have chosen it
  EXPECT_NE(ir, is);
  EXPECT_GT(row_ratio[ir], trailing[iw] + 0.1);
}

TEST(DemPreparation, PeakWindowOutsideItsRangeIsRejectedNamingTheField) {
  for (double bad : {-0.001, 0.2}) {
    json j = gas(50, tmpdir("bad"), 16.0);
    j["stages"].push_back({{"type", "shear"}, {"p", 20e3}, {"peak_window", bad}});
    try {
      parse_scenario(j, "bad.json");
      FAIL() << "no InputError for peak_window " << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "bad.json");
      EXPECT_EQ(e.field(), "stages[2].peak_window") << e.what();
      EXPECT_NE(std::string(e.what()).find("0.1"), std::string::npos) << e.what();
    }
  }
}

// The dense presets (frictionless preparation, docs/dem.md "Preparation") are their base
// preset with only the preparation's friction schedule changed: stage 0 at phi_mu = 0 with at
// most 600k steps, 16 deg from the first hold on; every later stage identical; they parse.
TEST(DemPreparation, DensePresetIsItsBaseWithAFrictionlessPreparation) {
  for (const std::string base : {"shear_p50", "isotropic", "shear_p100"}) {
    const json b = preset_json(base), d = preset_json(base + "_dense");
    ASSERT_EQ(b["stages"].size(), d["stages"].size()) << base;
    EXPECT_EQ(d["stages"][0]["friction_angle_deg"].get<double>(), 0.0);
    EXPECT_EQ(d["stages"][0]["wall_friction_angle_deg"].get<double>(), 0.0);
    EXPECT_EQ(d["stages"][0]["max_steps"].get<std::int64_t>(), 600000);
    EXPECT_EQ(d["stages"][1]["friction_angle_deg"].get<double>(), 16.0);
    for (std::size_t k = 2; k < b["stages"].size(); ++k) EXPECT_EQ(b["stages"][k], d["stages"][k]) << base << " stage " << k;
    const Scenario s = parse_scenario(d, base + "_dense");
    EXPECT_EQ(s.stages.size(), b["stages"].size());
    EXPECT_DOUBLE_EQ(*s.stages[0].friction_angle_deg, 0.0);
    EXPECT_DOUBLE_EQ(*s.stages[1].friction_angle_deg, 16.0);
  }
  try {
    preset_json("demo_dense");
    FAIL() << "demo_dense accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "preset");
  }
}
