// Start of constant-p shearing (docs/dem.md, "Start of shearing at constant p"; session 9).
//
// The dip: at a fixed inertial number the strain rate does not depend on the specimen size, while
// the wave crossing time of the box (the servo filter's time constant) and the servo time grow with
// it, so the strain applied per crossing time grows with the box. With the old start (full rate
// from the first step, affine start velocities, servo time = crossing time / gain) the lowest row
// mean of p in eps_1 <= 0.5 % was 47.8 / 46.3 / 32.8 / 19.1 kPa at 500 / 1500 / 5651 / 20000 disks
// (target 50). The same strain per crossing time is reached on 500 disks by shearing 4x faster
// (I = 4e-3) with rows of 250 steps (a quarter of the rows of the 1x runs, the same strain per row):
// measured on the committed 500-disk packing (tests/dem/data, end of the 50 kPa hold of the RVE
// run shear_p50_500_s1), re-held at 50 kPa, then sheared to eps_1 = 0.5 %:
//   old start (shear_start_ramp 0, servo_max_strain 0): p 30.5 .. 80.0 kPa (0.61 .. 1.60 target)
//   new start (defaults: ramp over 10 crossing times, servo time <= 3e-5 / strain rate):
//                                                        p 46.6 .. 53.6 kPa (0.93 .. 1.07 target)
// Asserted: new start, every row's p within 10 % of the target (the "sigma1 + sigma3 held";
// measured margin 0.03); old start, lowest p below 0.8 target and highest above 1.2 target (so the
// test fails if the new defaults stop acting or the old start is no longer reachable).
// The ramp costs shear_start_ramp / 2 crossing times of strain (at I = 1e-3: 816 steps, 0.3 % of the
// stage's steps to eps_1 = 10 %; 2 % at 20000 disks).
// Also: bad values of the two fields are refused with the file and the field; a run stopped inside the
// ramp (500 steps into the shear stage, the ramp is 10 crossing times = 1632 steps at 500 disks) and
// resumed from its checkpoint ends byte-identical to the uninterrupted run (the ramp is a function of
// the checkpointed stage step count and the box, nothing else).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "dem_test_support.hpp"
#include "microplast/dem/scenario.hpp"
#include "microplast/support/csv.hpp"
#include "microplast/support/error.hpp"

using namespace microplast;
using namespace microplast::dem;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {
constexpr double kTarget = 50e3;

json start_scenario(const fs::path& out, const json& numerics) {
  json j;
  j["name"] = "t";
  j["specimen"] = {{"packing", std::string(MICROPLAST_DEM_TEST_DATA) + "/packing_500_50kPa.txt"}, {"boundary", "walls"}};
  j["numerics"] = numerics;
  j["numerics"]["checkpoint_interval"] = 0;
  j["output"] = {{"directory", out.string()}, {"vtu", false}, {"figures", false}, {"progress", false}};
  j["stages"] = json::array();
  j["stages"].push_back({{"type", "isotropic"}, {"name", "hold"}, {"p", kTarget}, {"min_steps", 5000},
                         {"max_steps", 400000}, {"unbalanced_tolerance", 0.002}, {"reset_strain", true},
                         {"output_interval", 1000}});
  j["stages"].push_back({{"type", "shear"}, {"name", "shear"}, {"control", "constant_p"}, {"p", kTarget},
                         {"axial_strain", 0.005}, {"inertial_number", 4e-3}, {"servo_gain", 3.0},
                         {"output_interval", 250}, {"snapshot_interval", 0.0}, {"snapshot_start", false},
                         {"snapshot_peak", false}});
  return j;
}

struct Range {
  double lo = 1e300, hi = -1e300;
  int rows = 0;
};

Range shear_p_range(const std::string& tag, const json& numerics) {
  const fs::path out = test::fresh_tmpdir("shear_start", tag);
  Runner r(parse_scenario(start_scenario(out, numerics), "start.json"));
  EXPECT_TRUE(r.run(false));
  const CsvTable t = CsvTable::read(out / "t.timeseries.csv");
  Range g;
  for (std::size_t i = 0; i < t.n_rows(); ++i) {
    if (t.at(i, "stage") != 1.0) continue;
    g.lo = std::min(g.lo, t.at(i, "p"));
    g.hi = std::max(g.hi, t.at(i, "p"));
    ++g.rows;
  }
  std::cout << tag << ": " << g.rows << " rows, p " << g.lo << " .. " << g.hi << " Pa\n";
  fs::remove_all(out);
  return g;
}
}  // namespace

TEST(DemShearStart, NewStartHoldsPWithinTenPercentWhereTheOldStartDips) {
  const Range fresh = shear_p_range("new", json::object());
  ASSERT_GT(fresh.rows, 10);
  EXPECT_GE(fresh.lo, 0.9 * kTarget);
  EXPECT_LE(fresh.hi, 1.1 * kTarget);
  const Range old = shear_p_range("old", {{"shear_start_ramp", 0.0}, {"servo_max_strain", 0.0}});
  ASSERT_GT(old.rows, 10);
  EXPECT_LT(old.lo, 0.8 * kTarget);
  EXPECT_GT(old.hi, 1.2 * kTarget);
}

TEST(DemShearStart, RunStoppedInsideTheRampResumesBitIdentical) {
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  const fs::path a = test::fresh_tmpdir("shear_start", "rampA"), b = test::fresh_tmpdir("shear_start", "rampB");
  json ja = start_scenario(a, json::object());
  Runner ra(parse_scenario(ja, "a.json"));
  ASSERT_TRUE(ra.run(false));
  const CsvTable t = CsvTable::read(a / "t.timeseries.csv");
  double hold_end = 0;
  for (std::size_t i = 0; i < t.n_rows(); ++i)
    if (t.at(i, "stage") == 0.0) hold_end = t.at(i, "step");
  ASSERT_GT(hold_end, 0.0);
  const auto stop = static_cast<std::int64_t>(hold_end) + 500;  // inside the 1632-step ramp
  json jb = start_scenario(b, json::object());
  jb["numerics"]["checkpoint_interval"] = 250;
  Runner rb1(parse_scenario(jb, "a.json"));
  EXPECT_FALSE(rb1.run(false, stop));
  EXPECT_EQ(rb1.simulation().steps_done(), stop);
  Runner rb2(parse_scenario(jb, "a.json"));
  ASSERT_TRUE(rb2.run(true));
  EXPECT_EQ(slurp(a / "t.timeseries.csv"), slurp(b / "t.timeseries.csv"));
  EXPECT_EQ(slurp(a / "t.final_packing.txt"), slurp(b / "t.final_packing.txt"));
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(DemShearStart, BadRampAndServoStrainAreRejectedWithFileAndField) {
  for (const auto& [field, value] : {std::pair<std::string, double>{"shear_start_ramp", -1.0},
                                     {"shear_start_ramp", 2000.0}, {"servo_max_strain", -1e-5},
                                     {"servo_max_strain", 2.0}}) {
    json j = start_scenario("unused", {{field, value}});
    try {
      parse_scenario(j, "bad.json");
      ADD_FAILURE() << "no InputError for numerics." << field << " = " << value;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "bad.json");
      EXPECT_EQ(e.field(), "numerics." + field) << e.what();
    }
  }
}
