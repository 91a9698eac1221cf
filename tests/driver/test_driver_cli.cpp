// microplast-point as a user runs it.
// Expected: the README command (drained triaxial on modified Cam-clay) exits 0
// and writes the core + material-point columns of docs/csv_schema.md, with
// sigma_3 held at p0 = 200 kPa (to 1e-10 relative); a file with an out-of-range
// parameter exits 1 naming the file and the field; the comparison mode on a
// DEM-format CSV made from the modified Cam-clay run itself (with an
// isotropic stage before the shearing stage, strains counted from the start
// of the test) reports RMS of sigma_1/sigma_3 and eps_v below 1e-9 for
// modified Cam-clay (same curve, shear stage selected, strains re-zeroed).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <microplast/support/csv.hpp>

namespace {
const std::string exe = MICROPLAST_POINT_EXE;
const std::string src = MICROPLAST_SOURCE_DIR;

// A file in TempDir() that no other test or process uses: ctest runs these
// tests as parallel processes that share TempDir() (a shared log file let one
// test read another's output), and two builds' suites may run at once.
// They are removed when the test program ends.
std::vector<std::string>& temp_files() {
  static std::vector<std::string> files;
  return files;
}
struct RemoveTempFiles : ::testing::Environment {
  void TearDown() override {
    std::error_code ec;
    for (const auto& f : temp_files()) std::filesystem::remove_all(f, ec);
  }
};
[[maybe_unused]] const auto* const remove_temp_files = ::testing::AddGlobalTestEnvironment(new RemoveTempFiles);

std::string temp_file(const std::string& name) {
  temp_files().push_back(::testing::TempDir() + "/driver_cli_" +
                         ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
                         std::to_string(::getpid()) + "_" + name);
  return temp_files().back();
}

int run(const std::string& args, std::string* output) {
  const std::string log = temp_file("out.txt");
  const int rc = std::system((exe + " " + args + " > " + log + " 2>&1").c_str());
  std::ifstream in(log);
  std::stringstream s;
  s << in.rdbuf();
  if (output) *output = s.str();
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
}  // namespace

TEST(DriverCli, DrainedTriaxialOnModifiedCamClayWritesTheSchemaColumns) {
  const std::string out = temp_file("mcc_drained.csv");
  std::string log;
  ASSERT_EQ(run("preset drained_triaxial --parameters " + src +
                    "/material/data/mcc_example.json --out " + out + " --no-png",
                &log),
            0)
      << log;
  const auto t = microplast::CsvTable::read(out);
  const std::vector<std::string> expected = {"t", "eps_1", "eps_3", "eps_v", "sigma_1", "sigma_3",
                                             "p", "q", "stress_ratio", "e", "sigma_2", "p_x",
                                             "eps_v_p", "eps_q_p", "status", "iterations"};
  ASSERT_GE(t.columns().size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(t.columns()[i], expected[i]);
  for (std::size_t i = 0; i < t.n_rows(); ++i) ASSERT_NEAR(t.at(i, "sigma_3"), 200e3, 1e-10 * 200e3);
  EXPECT_NEAR(t.at(t.n_rows() - 1, "eps_1"), 0.15, 1e-12);
}

TEST(DriverCli, OutOfRangeParameterExitsOneNamingFileAndField) {
  const std::string bad = temp_file("bad_nu.json");
  std::ofstream(bad) << R"({"model": "modified_cam_clay", "parameters": {"lambda": 0.1,
    "kappa": 0.02, "M": 1.0, "nu": 0.7, "e_N": 1.2}, "initial_state": {"p0": 1e5}})";
  std::string log;
  EXPECT_EQ(run("preset drained_triaxial --parameters " + bad + " --out /dev/null --no-png", &log), 1);
  EXPECT_NE(log.find("bad_nu.json"), std::string::npos) << log;
  EXPECT_NE(log.find("parameters.nu"), std::string::npos) << log;
  EXPECT_NE(log.find("[0, 0.5)"), std::string::npos) << log;
}

TEST(DriverCli, CompareWithSyntheticDemReportsZeroRmsForTheModelThatMadeIt) {
  const std::string dir = temp_file("compare");
  const std::string calib = src + "/material/data/paper_calibration.json";
  const std::string dem = temp_file("synthetic_dem.csv");
  std::string log;
  // "DEM" = modified Cam-clay of the calibration along the constant-p path.
  ASSERT_EQ(run("preset constant_p --parameters " + calib +
                    " --model modified_cam_clay --eps-max 0.1 -n 200 --no-png --out " + dem,
                &log),
            0)
      << log;
  // DEM time series layout: an isotropic stage (0) before the shearing stage (1),
  // a "stage" column and a "# stages: 0=isotropic 1=shear" comment.
  {
    const auto run_table = microplast::CsvTable::read(dem);
    std::vector<std::string> cols = run_table.columns();
    cols.push_back("stage");
    microplast::CsvTable staged(cols);
    staged.set_comment("stages", "0=isotropic 1=shear");
    for (int k = 0; k < 5; ++k) {  // isotropic rows: must be ignored
      std::vector<double> row(cols.size(), 0.0);
      row[run_table.column_index("eps_1")] = -0.01 * k;
      row[run_table.column_index("stress_ratio")] = 1.0;
      row[run_table.column_index("p")] = 10e3 * (k + 1);
      staged.add_row(row);
    }
    for (std::size_t i = 0; i < run_table.n_rows(); ++i) {
      std::vector<double> row = run_table.row(i);
      row[run_table.column_index("eps_1")] += 0.02;  // strains from the start of the test
      row[run_table.column_index("eps_v")] += 0.003;
      row.push_back(1.0);
      staged.add_row(row);
    }
    staged.write(dem);
  }
  ASSERT_EQ(run("compare --parameters " + calib + " --dem " + dem + " -n 200 --no-png -d " + dir, &log), 0)
      << log;
  const auto rms = microplast::CsvTable::read(dir + "/compare_rms.csv");
  ASSERT_EQ(rms.n_rows(), 2u);
  EXPECT_EQ(rms.comments().at("model_1"), "modified_cam_clay");
  EXPECT_LT(rms.at(1, "rms_stress_ratio"), 1e-9);
  EXPECT_LT(rms.at(1, "rms_eps_v"), 1e-9);
  EXPECT_GT(rms.at(0, "rms_stress_ratio"), 1e-3);  // the microstructural model differs
  EXPECT_EQ(rms.at(1, "points"), 201);
}
