// Compaction of the generated gas (docs/dem.md, "Preparation: wall law").
//  - The preset's preparation stage (shear_p50 stage 0: 5 kPa, max_inertial_number 1e-2, the
//    default gas wall speed, the session-5 preparation: 30 deg disks and walls, approach at
//    0.12 m/s) on a reduced specimen (300 disks, seed 2) reaches 5 kPa without
//    overshoot: the largest row mean stress after the contact network formed (Z >= 1) stays
//    below 2 x 5 kPa = 10 kPa, and the stage ends in equilibrium (it ends when the
//    instantaneous wall stresses are within 1 % of 5 kPa; the mean of its last 2000-step row
//    lies within 3 %).
//    Measured on 300 disks: 4.97 kPa (session 4's preparation: 4.94; docs/dem_studies/runs_s4/prep_wall.csv
//    and prep_s5/ for larger specimens).
//  - It can fail: the same gas with the approach switched off (approach_void_ratio = 0.01, never
//    reached: the walls keep the gas speed and the servo integral winds up past the target, the
//    session-3 law but for its network factor) overshoots by more than 2 x the target
//    (measured 317.9 kPa with the session-5 preparation; 146.6 with session 4's).
//  - Bad wall-law fields are rejected naming the field and the allowed range.
//  - stress_ratio (docs/dem.md): sigma_1 / sigma_3 of the row, and 0 where sigma_3 <= 1e-9 Pa: the
//    preset preparation's gas has rows with sigma_3 exactly 0 (no side-wall contact yet), each with
//    stress_ratio 0; every other row has sigma_1 / sigma_3 to 1e-15 relative (17-digit CSV).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "dem_test_support.hpp"
#include "microplast/dem/scenario.hpp"
#include "microplast/support/csv.hpp"
#include "microplast/support/error.hpp"

using namespace microplast;
using namespace microplast::dem;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {
constexpr double kTarget = 5e3;         // Pa, the preset's preparation target
constexpr double kOvershootBound = 2.0; // x target

json prep_only(const fs::path& out) {
  json j = test::reduced_preset("shear_p50", "c", 300, 2, out);
  json st = json::array();
  st.push_back(j["stages"][0]);
  j["stages"] = st;
  return j;
}

struct PrepResult {
  double max_p_after_network = 0;
  double p_end = 0;
  std::size_t zero_sigma3_rows = 0;   // rows with sigma_3 <= 1e-9 Pa
  std::size_t bad_ratio_rows = 0;     // rows whose stress_ratio breaks the documented convention
};

PrepResult run_prep(const json& j, const fs::path& out) {
  Runner r(parse_scenario(j, "compaction.json"));
  EXPECT_TRUE(r.run(false));
  const CsvTable t = CsvTable::read(out / "c.timeseries.csv");
  PrepResult res;
  bool network = false;
  for (std::size_t i = 0; i < t.n_rows(); ++i) {
    network = network || t.at(i, "coordination") >= 1.0;
    if (network) res.max_p_after_network = std::max(res.max_p_after_network, t.at(i, "p"));
    const double s1 = t.at(i, "sigma_1"), s3 = t.at(i, "sigma_3"), ratio = t.at(i, "stress_ratio");
    if (s3 <= 1e-9) {
      ++res.zero_sigma3_rows;
      if (ratio != 0.0) ++res.bad_ratio_rows;
    } else if (!(std::abs(ratio - s1 / s3) <= 1e-15 * std::abs(s1 / s3))) {
      ++res.bad_ratio_rows;
    }
  }
  res.p_end = t.at(t.n_rows() - 1, "p");
  return res;
}
}  // namespace

TEST(DemCompaction, PresetPreparationReachesTheTargetWithoutOvershoot) {
  const fs::path out = test::fresh_tmpdir("compaction", "preset");
  const PrepResult r = run_prep(prep_only(out), out);
  std::cout << "preset preparation, 300 disks: max p after Z >= 1 = " << r.max_p_after_network / 1e3
            << " kPa, p at the end " << r.p_end / 1e3 << " kPa\n";
  EXPECT_LT(r.max_p_after_network, kOvershootBound * kTarget);
  EXPECT_NEAR(r.p_end, kTarget, 0.03 * kTarget);
  EXPECT_GT(r.zero_sigma3_rows, 0u);
  EXPECT_EQ(r.bad_ratio_rows, 0u);
}

TEST(DemCompaction, WithoutTheApproachTheSameGasOvershoots) {
  const fs::path out = test::fresh_tmpdir("compaction", "no_approach");
  json j = prep_only(out);
  j["stages"][0]["approach_void_ratio"] = 0.01;
  const PrepResult r = run_prep(j, out);
  std::cout << "no approach, 300 disks: max p after Z >= 1 = " << r.max_p_after_network / 1e3 << " kPa\n";
  EXPECT_GT(r.max_p_after_network, kOvershootBound * kTarget);
}

TEST(DemCompaction, BadWallLawFieldsAreRejectedNamingTheField) {
  const struct {
    const char* key;
    double value;
    const char* range;
  } bad[] = {{"wall_speed", -0.1, "[0, 100]"},
             {"approach_wall_speed", 150.0, "[0, 100]"},
             {"approach_void_ratio", 0.0, "(0, 10]"},
             {"approach_void_ratio", 11.0, "(0, 10]"}};
  for (const auto& b : bad) {
    json j = prep_only(test::fresh_tmpdir("compaction", "bad"));
    j["stages"][0][b.key] = b.value;
    try {
      parse_scenario(j, "bad.json");
      FAIL() << "no InputError for " << b.key << " = " << b.value;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "bad.json");
      EXPECT_EQ(e.field(), std::string("stages[0].") + b.key) << e.what();
      EXPECT_NE(std::string(e.what()).find(b.range), std::string::npos) << e.what();
    }
  }
}
