// microplast-point as a user runs it.
// Expected: the README command (drained triaxial on modified Cam-clay) exits 0
// and writes the core + material-point columns of docs/csv_schema.md, with
// sigma_3 held at p0 = 200 kPa (to 1e-10 relative); a file with an out-of-range
// parameter exits 2 naming the file and the field (the project's programs share the
// codes: 0 done, 1 a run that stopped, 2 bad input); a stress-controlled path that
// asks for more than the critical state q = M p exits 1 and keeps the rows below it,
// none above q = M p; the integrator is the parameter file's unless --integrator
// names one (the CSV's '# integrator:' comment); the comparison mode on a
// DEM-format CSV made from the modified Cam-clay run itself (with an
// isotropic stage before the shearing stage, strains counted from the start
// of the test) reports RMS of sigma_1/sigma_3 and eps_v below 1e-9 for
// modified Cam-clay (same curve, shear stage selected, strains re-zeroed).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <microplast/support/csv.hpp>
#include "microplast_test/text_files.hpp"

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

TEST(DriverCli, OutOfRangeParameterExitsTwoNamingFileAndField) {
  const std::string bad = temp_file("bad_nu.json");
  std::ofstream(bad) << R"({"model": "modified_cam_clay", "parameters": {"lambda": 0.1,
    "kappa": 0.02, "M": 1.0, "nu": 0.7, "e_N": 1.2}, "initial_state": {"p0": 1e5}})";
  std::string log;
  EXPECT_EQ(run("preset drained_triaxial --parameters " + bad + " --out /dev/null --no-png", &log), 2);
  EXPECT_NE(log.find("bad_nu.json"), std::string::npos) << log;
  EXPECT_NE(log.find("parameters.nu"), std::string::npos) << log;
  EXPECT_NE(log.find("[0, 0.5)"), std::string::npos) << log;
}

TEST(DriverCli, StressPathBeyondTheCriticalStateExitsOneAndKeepsTheRowsBelowIt) {
  // mcc_example.json: M = 1.2, p0 = 200 kPa, 3D invariants. With sigma_2 = sigma_3 = 200 kPa held,
  // q = M p is reached at sigma_1 = 600 kPa (sigma_1 - 200 = 1.2 (sigma_1 + 400) / 3); the path asks
  // for 800 kPa in 100 increments of 6 kPa, so it must stop at some sigma_1 < 600 kPa.
  const std::string path = temp_file("beyond_critical.json");
  std::ofstream(path) << R"({"name": "beyond critical state", "geometry": "triaxial", "steps": [
    {"increments": 100, "impose": {"sigma_1": 800e3, "sigma_2": "hold", "sigma_3": "hold"}}]})";
  const std::string out = temp_file("beyond_critical.csv");
  std::string log;
  ASSERT_EQ(run("run --path " + path + " --parameters " + src + "/material/data/mcc_example.json --out " + out +
                    " --no-png --quiet",
                &log),
            1)
      << log;
  EXPECT_NE(log.find("stopped early"), std::string::npos) << log;
  const auto t = microplast::CsvTable::read(out);
  ASSERT_GE(t.n_rows(), 2u);
  EXPECT_EQ(t.comments().count("stopped"), 1u);
  const double M = 1.2;
  for (std::size_t i = 0; i < t.n_rows(); ++i) {
    ASSERT_LT(t.at(i, "q"), M * t.at(i, "p")) << "row " << i;
    ASSERT_NEAR(t.at(i, "sigma_3"), 200e3, 1e-9 * 200e3) << "row " << i;
  }
  // the increments end at 200 + 6k kPa: the last whole one below 600 kPa is 596 kPa (measured:
  // 67 rows, the last at 596 kPa); the next, 602 kPa, cannot be carried and is bisected away
  EXPECT_GT(t.at(t.n_rows() - 1, "sigma_1"), 590e3);
  EXPECT_LT(t.at(t.n_rows() - 1, "sigma_1"), 600e3);
}

TEST(DriverCli, IntegratorIsTheFilesUnlessTheCommandLineNamesOne) {
  // mcc_example.json asks for implicit_backward_euler; the copy asks for explicit_substepping.
  const std::string file = temp_file("mcc_explicit.json");
  microplast_test::copy_with_integrator(src + "/material/data/mcc_example.json", file, "explicit_substepping");
  const std::string out = temp_file("mcc_explicit.csv");
  std::string log;
  const std::string common = "preset drained_triaxial --increments 20 --eps-max 0.01 --no-png --quiet --parameters ";
  ASSERT_EQ(run(common + file + " --out " + out, &log), 0) << log;
  EXPECT_EQ(microplast::CsvTable::read(out).comments().at("integrator"), "explicit_substepping");
  ASSERT_EQ(run(common + file + " --integrator implicit --out " + out, &log), 0) << log;
  EXPECT_EQ(microplast::CsvTable::read(out).comments().at("integrator"), "implicit_backward_euler");
  ASSERT_EQ(run(common + src + "/material/data/mcc_example.json --out " + out, &log), 0) << log;
  EXPECT_EQ(microplast::CsvTable::read(out).comments().at("integrator"), "implicit_backward_euler");
  // compare has no --model (its models are --models): CLI11 refuses the extra argument and names
  // it; like every command-line error it exits 2 (CLI11's own ExtrasError code, 109, until session 31)
  EXPECT_EQ(run("compare -m microstructural --dem " + out + " -f " + file + " -d " + temp_file("cmp"), &log), 2) << log;
  EXPECT_NE(log.find("-m"), std::string::npos) << log;
}

namespace {
// `args` on `file` is refused before anything runs: exit 2, "command line: " + message, no CSV.
void expect_refused_on_the_command_line(const std::string& args, const std::string& file, const std::string& message) {
  const std::string out = temp_file("refused.csv");
  std::string log;
  EXPECT_EQ(run(args + " --parameters " + file + " --out " + out + " --no-png --quiet", &log), 2) << args << ": " << log;
  EXPECT_NE(log.find("command line: " + message), std::string::npos) << args << ": " << log;
  EXPECT_FALSE(std::filesystem::exists(out)) << args;
}
}  // namespace

TEST(DriverCli, PresetOptionsOutOfRangeExitTwoNamingTheOptionAndItsRange) {
  // Each is refused before anything runs (exit 2, "command line", the option, the range).
  const std::string file = src + "/material/data/mcc_example.json";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"preset cyclic --cycles 0", "field '--cycles': allowed range [1, 1000]"},
      {"preset drained_triaxial --eps-max 0", "field '--eps-max': allowed range [-1, 1] without 0"},
      {"preset isotropic --p-max -1e5", "field '--p-max': allowed range (0, inf) Pa"},
      // isotropic loads from p0 (mcc_example.json: 200 kPa) to --p-max and unloads to --p-end
      {"preset isotropic --p-max 2e5",
       "field '--p-max': the isotropic preset loads from p0 = 200000 Pa to --p-max: allowed range (p0, inf) Pa, got 200000"},
      {"preset isotropic --p0 2e6",
       "field '--p-max': the isotropic preset loads from p0 = 2e+06 Pa to --p-max: allowed range (p0, inf) Pa, got "
       "1e+06 (the default)"},
      {"preset isotropic --p-max 4e5 --p-end 5e5",
       "field '--p-end': the isotropic preset unloads from --p-max = 400000 Pa to --p-end: allowed range (0, --p-max] "
       "Pa, or 0 for p0, got 500000"},
      {"preset cyclic --amplitude 0.8", "field '--amplitude': allowed range (0, 0.5]"},
      {"preset drained_triaxial --max-iterations 5000", "field '--max-iterations': allowed range [1, 1000]"},
      {"preset drained_triaxial --step-error-tolerance 2", "field '--step-error-tolerance': allowed range (0, 1]"},
      {"preset drained_triaxial --integrator explicit --step-error-tolerance 1e-3",
       "field '--step-error-tolerance': applies to --integrator implicit only"}};
  for (const auto& [args, message] : cases) expect_refused_on_the_command_line(args, file, message);
}

// A preset option that the chosen preset does not read is refused before anything is read or run
// (exit 2, "command line", the option, the presets it applies to, no output); until session 35
// `preset constant_p --p-max 2e6` ran the constant-p path and exited 0. The same options are taken by
// the presets that read them (exit 0).
TEST(DriverCli, APresetOptionThePresetDoesNotReadExitsTwoNamingThePresetsItAppliesTo) {
  const std::string file = src + "/material/data/mcc_example.json";
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"preset constant_p --p-max 2e6",
       "field '--p-max': the constant_p preset does not read it (it would be ignored); it applies to the isotropic "
       "preset"},
      {"preset drained_triaxial --p-end 1e5", "field '--p-end': the drained_triaxial preset does not read it"},
      {"preset isotropic --eps-max 0.05",
       "field '--eps-max': the isotropic preset does not read it (it would be ignored); it applies to the "
       "constant_p, constant_sigma3, drained_triaxial, undrained_triaxial presets"},
      {"preset cyclic --eps-max 0.05", "field '--eps-max': the cyclic preset does not read it"},
      {"preset undrained_triaxial --amplitude 0.02", "field '--amplitude': the undrained_triaxial preset does not read it"},
      {"preset constant_sigma3 --cycles 2", "field '--cycles': the constant_sigma3 preset does not read it"},
      {"preset constant_p --triaxial",
       "field '--triaxial': the constant_p preset does not read it (it would be ignored); it applies to the cyclic "
       "preset"}};
  for (const auto& [args, message] : refused) expect_refused_on_the_command_line(args, file, message);
  for (const std::string args : {"preset isotropic --p-max 4e5 --p-end 3e5 -n 20",
                                 "preset cyclic --amplitude 0.002 --cycles 1 --triaxial -n 20",
                                 "preset undrained_triaxial --eps-max 0.01 -n 20"}) {
    const std::string out = temp_file("read.csv");
    std::string log;
    EXPECT_EQ(run(args + " --parameters " + file + " --out " + out + " --no-png --quiet", &log), 0) << args << ": " << log;
    EXPECT_TRUE(std::filesystem::exists(out)) << args;
  }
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

// The summary line with --step-error-tolerance: "B bisections, R of them step error retries", where B
// is the sum of the CSV's per-increment `bisections` column (two counts of the same cuts) and R the
// control's retries (R <= B). The paper calibration's constant-p path to 15 % in 10 increments
// needs exactly 6 retries at 1e-3, the count of the library test
// DriverIntegrators.StepErrorToleranceBounds... (RunStatistics::step_error_cuts there, the CLI's
// per-increment count here: two counts of the same retries), and none without the option, whose
// summary names no retries.
TEST(DriverCli, StepErrorToleranceSummaryCountsTheRetriesAmongTheBisections) {
  const std::string common = "preset constant_p --eps-max 0.15 --increments 10 --no-png --quiet --parameters " + src +
                             "/material/data/paper_calibration.json --out ";
  const std::string controlled = temp_file("controlled.csv"), plain = temp_file("plain.csv");
  std::string log;
  ASSERT_EQ(run(common + controlled + " --step-error-tolerance 1e-3", &log), 0) << log;
  const auto open = log.find(" increments, "), close = log.find(" of them step error retries)");
  ASSERT_NE(open, std::string::npos) << log;
  ASSERT_NE(close, std::string::npos) << log;
  int bisections = -1, retries = -1;
  ASSERT_EQ(std::sscanf(log.c_str() + open, " increments, %d bisections, %d of them", &bisections, &retries), 2) << log;
  const auto t = microplast::CsvTable::read(controlled);
  double column_sum = 0;
  for (std::size_t i = 0; i < t.n_rows(); ++i) column_sum += t.at(i, "bisections");
  EXPECT_EQ(column_sum, bisections);
  EXPECT_EQ(retries, 6);
  EXPECT_LE(retries, bisections);
  ASSERT_EQ(run(common + plain, &log), 0) << log;
  EXPECT_EQ(log.find("step error retries"), std::string::npos) << log;
}

// Session 31 (user audit, items 1-2): an override given on the command line is checked whatever its
// value -- until then 0 meant "not given", so `--p0 0`, `--e0 0`, `--tolerance 0` and
// `--max-iterations 0` ran the file's values with exit 0, NaN passed every check, and inf / 1e300
// failed later as exit 1 with messages about bisections or "constraints not independent". Each
// case: exit 2, "command line: field '<option>': <range>, got <value>", no CSV written. The
// ranges: --p0 (0, 1e+10] Pa (the files' p0 bound too, io::max_initial_mean_stress), --ocr and --e0
// those of the files' reference_state table ([1, 1e6], (0, 10]), the others as docs/driver.md states.
TEST(DriverCli, GivenOverridesMustBeFiniteAndInRangeEvenWhenZero) {
  const std::string file = src + "/material/data/mcc_example.json";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--p0 0", "field '--p0': allowed range (0, 1e+10] Pa (as the file's p0), got 0"},
      {"--p0 nan", "field '--p0': allowed range (0, 1e+10] Pa (as the file's p0), got nan"},
      {"--p0 inf", "field '--p0': allowed range (0, 1e+10] Pa (as the file's p0), got inf"},
      {"--p0 1e300", "field '--p0': allowed range (0, 1e+10] Pa (as the file's p0), got 1e+300"},
      {"--p0 -5e4", "field '--p0': allowed range (0, 1e+10] Pa (as the file's p0), got -50000"},
      {"--ocr inf", "field '--ocr': allowed range [1, 1000000] (as the file's ocr), got inf"},
      {"--ocr nan", "field '--ocr': allowed range [1, 1000000] (as the file's ocr), got nan"},
      {"--ocr 0.5", "field '--ocr': allowed range [1, 1000000] (as the file's ocr), got 0.5"},
      {"--e0 0", "field '--e0': allowed range (0, 10] (as the file's e0), got 0"},
      {"--e0 nan", "field '--e0': allowed range (0, 10] (as the file's e0), got nan"},
      {"--integrator explicit --tolerance 0", "field '--tolerance': allowed range (0, 0.1), got 0"},
      {"--tolerance nan", "field '--tolerance': allowed range (0, 0.1), got nan"},
      {"--yield-tolerance 0", "field '--yield-tolerance': allowed range (0, 0.01), got 0"},
      {"--step-error-tolerance nan", "field '--step-error-tolerance': allowed range (0, 1], or 0 for off, got nan"},
      {"--max-iterations 0", "field '--max-iterations': allowed range [1, 1000] (as the file's max_iterations), got 0"}};
  for (const auto& [args, message] : cases) {
    const std::string out = temp_file("override.csv");
    std::string log;
    EXPECT_EQ(run("preset drained_triaxial -n 10 " + args + " --parameters " + file + " --out " + out + " --no-png --quiet", &log), 2)
        << args << ": " << log;
    EXPECT_NE(log.find("command line: " + message), std::string::npos) << args << ": " << log;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
  // the bounds themselves are accepted and run: --p0 1e10, --ocr 1e6 with --e0 10 complete the short path
  for (const std::string args : {"--p0 1e10", "--ocr 1e6 --e0 10"}) {
    std::string log;
    EXPECT_EQ(run("preset drained_triaxial -n 10 --eps-max 0.01 " + args + " --parameters " + file + " --out " +
                      temp_file("bounds.csv") + " --no-png --quiet",
                  &log),
              0)
        << args << ": " << log;
  }
}

// Session 31 (item 3): every command-line error CLI11 finds exits 2, the project's input-error code,
// with CLI11's message (a missing --parameters file was 105, an integer that does not parse 104);
// --help stays 0.
TEST(DriverCli, CommandLineParseErrorsExitTwoWithTheMessageOfCli11) {
  std::string log;
  EXPECT_EQ(run("preset drained_triaxial -f " + temp_file("nonexistent.json") + " --no-png", &log), 2) << log;
  EXPECT_NE(log.find("nonexistent.json"), std::string::npos) << log;
  EXPECT_EQ(run("preset drained_triaxial -n abc -f " + src + "/material/data/mcc_example.json --no-png", &log), 2) << log;
  EXPECT_NE(log.find("abc"), std::string::npos) << log;
  EXPECT_EQ(run("preset drained_triaxial --no-such-option -f " + src + "/material/data/mcc_example.json", &log), 2) << log;
  // an empty value is refused, not taken as the default (since session 38: "-n ''" ran 300 increments)
  EXPECT_EQ(run("preset drained_triaxial -n '' -f " + src + "/material/data/mcc_example.json --no-png -o " +
                    temp_file("empty.csv"),
                &log),
            2)
      << log;
  EXPECT_NE(log.find("-n: an empty value; give a value or leave the option out"), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(temp_file("empty.csv")));
  EXPECT_EQ(run("", &log), 2) << log;  // a subcommand is required
  EXPECT_EQ(run("--help", &log), 0) << log;
  EXPECT_EQ(run("compare --help", &log), 0) << log;
}

// Session 31 (item 5): compare loads every model of --models (and checks every option) before it
// writes or prints anything: an unknown model exits 2 naming it and leaves no output folder (until
// then compare_dem_input.csv and the RMS table's header came first). --models takes the
// comma-separated form its --help shows as the default, and gives the same table as the
// space-separated one.
TEST(DriverCli, CompareChecksEveryModelBeforeWritingAndTakesTheCommaSeparatedDefault) {
  const std::string calib = src + "/calibration/data/default_calibration.json";
  const std::string dem = src + "/calibration/data/fits/dem_shear_0_running_mean.timeseries.csv";
  std::string log;
  const std::string bad_dir = temp_file("cmp_bad");
  EXPECT_EQ(run("compare -f " + calib + " --dem " + dem + " --models drucker -n 10 --no-png -d " + bad_dir, &log), 2) << log;
  EXPECT_NE(log.find("drucker"), std::string::npos) << log;
  EXPECT_EQ(log.find("rms("), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(bad_dir));
  EXPECT_EQ(run("compare -f " + calib + " --dem " + dem + " --models microstructural drucker -n 10 --no-png -d " + bad_dir, &log), 2)
      << log;
  EXPECT_FALSE(std::filesystem::exists(bad_dir));
  EXPECT_EQ(run("compare -f " + calib + " --dem " + dem + " --p0 0 -n 10 --no-png -d " + bad_dir, &log), 2) << log;
  EXPECT_NE(log.find("field '--p0'"), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(bad_dir));

  ASSERT_EQ(run("compare --help", &log), 0);
  EXPECT_NE(log.find("[microstructural,modified_cam_clay]"), std::string::npos) << log;
  const std::string comma = temp_file("cmp_comma"), space = temp_file("cmp_space");
  ASSERT_EQ(run("compare -f " + calib + " --dem " + dem + " --models microstructural,modified_cam_clay -n 20 --no-png -q -d " + comma, &log), 0)
      << log;
  ASSERT_EQ(run("compare -f " + calib + " --dem " + dem + " --models microstructural modified_cam_clay -n 20 --no-png -q -d " + space, &log), 0)
      << log;
  const auto a = microplast::CsvTable::read(comma + "/compare_rms.csv"), b = microplast::CsvTable::read(space + "/compare_rms.csv");
  ASSERT_EQ(a.n_rows(), 2u);
  ASSERT_EQ(b.n_rows(), 2u);
  EXPECT_EQ(a.comments().at("model_1"), "modified_cam_clay");
  for (std::size_t i = 0; i < 2; ++i) EXPECT_EQ(a.at(i, "rms_stress_ratio"), b.at(i, "rms_stress_ratio")) << i;
}

// Session 31 (user audit, item 8): --out into folders that do not exist makes them (as mkdir -p,
// kept: the project's programs all make their output folders; docs/driver.md "Output files") and
// writes the CSV atomically (a temporary <name>.tmp.<pid> beside it, renamed): after the run the
// new folder holds the CSV and, with gnuplot, its .gp and .png, and no temporary. A refused
// command line makes no folder.
TEST(DriverCli, OutMakesMissingFoldersWritesAtomicallyAndARefusedRunMakesNone) {
  const std::string root = temp_file("made");
  const std::string out = root + "/x/y/run.csv";
  std::string log;
  ASSERT_EQ(run("preset drained_triaxial -n 10 --eps-max 0.01 --quiet --parameters " + src +
                    "/material/data/mcc_example.json --out " + out,
                &log),
            0)
      << log;
  EXPECT_EQ(microplast::CsvTable::read(out).n_rows(), 11u);
  for (const auto& entry : std::filesystem::directory_iterator(root + "/x/y")) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name == "run.csv" || name == "run.gp" || name == "run.png") << name;
  }
  const std::string refused = temp_file("refused");
  EXPECT_EQ(run("preset drained_triaxial --p0 0 --no-png --parameters " + src + "/material/data/mcc_example.json --out " +
                    refused + "/x/run.csv",
                &log),
            2)
      << log;
  EXPECT_FALSE(std::filesystem::exists(refused));
}

// Since session 40: an output path that cannot be written is refused on the command line before the run,
// exit 2, CLI11's "<option>: <reason>" (microplast::output_file_problem / output_folder_problem). Before, `-o`
// under a file ran the path and ended with "filesystem error: cannot create directories" and a `-o` naming a
// directory with "cannot rename", both exit 1 after the run. Expected for each: exit 2, the message exactly,
// the file in the way unchanged, nothing written beside it.
TEST(DriverCli, AnOutputPathThatCannotBeWrittenExitsTwoNamingTheOptionBeforeTheRun) {
  const std::string root = temp_file("in_the_way");
  std::filesystem::create_directories(root + "/folder");
  const std::string file = root + "/a_file";
  std::ofstream(file) << "keep\n";
  const std::string model = " --quiet --parameters " + src + "/material/data/mcc_example.json";
  const struct { std::string args, message; } cases[] = {
      {"preset drained_triaxial -n 10" + model + " -o " + file + "/x.csv",
       "--out: '" + file + "/x.csv': '" + file + "' cannot be made a directory: it is an existing file"},
      {"preset drained_triaxial -n 10" + model + " -o " + root + "/folder",
       "--out: '" + root + "/folder' names a directory, not a file"},
      {"preset drained_triaxial -n 10" + model + " -o " + root + "/new/",
       "--out: '" + root + "/new/' names a directory, not a file"},
      {"compare --dem " + file + model + " --out-dir " + file,
       "--out-dir: '" + file + "' cannot be made a directory: it is an existing file"}};
  for (const auto& c : cases) {
    std::string log;
    EXPECT_EQ(run(c.args, &log), 2) << c.args << "\n" << log;
    EXPECT_NE(log.find(c.message + "\n"), std::string::npos) << c.args << "\n" << log;
  }
  std::ifstream in(file);
  std::stringstream kept;
  kept << in.rdbuf();
  EXPECT_EQ(kept.str(), "keep\n");
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(root)) ++entries;
  EXPECT_EQ(entries, 2u) << "written beside the file and the folder in " << root;
  EXPECT_TRUE(std::filesystem::is_empty(root + "/folder"));
}

// Session 31 (user audit, item 9): a microstructural model with the stress_dilatancy flow rule and
// phi_cs not below asin(1/3) = 19.4712 deg has no critical state (docs/models/stress_dilatancy.md,
// "Where dilatancy vanishes"): the driver warns at load time naming the file, the field and both
// numbers, and runs (a warning, not an error). Below the limit, or with the associated flow rule,
// no warning.
TEST(DriverCli, PhiCsWithoutACriticalStateIsWarnedAtLoadTime) {
  auto model_file = [&](double phi, const char* flow_rule) {
    const std::string f = temp_file("phi.json");
    std::ofstream(f) << R"({"model": "microstructural", "parameters": {"kappa": 0.813, "n": 0.6, "N_ref": 3.6,
      "p_ref": 5e4, "beta": 0.0135, "h_N": 2.14, "K_ref": 3.17e7, "m_K": 0.5, "nu": 0.2, "phi_cs_deg": )"
                     << phi << R"(, "flow_rule": ")" << flow_rule << R"("}, "initial_state": {"p0": 5e4}})";
    return f;
  };
  std::string log;
  const std::string f25 = model_file(25, "stress_dilatancy");
  const std::string args = "preset constant_p -n 5 --eps-max 0.001 --no-png --quiet --out " + temp_file("phi.csv") + " -f ";
  ASSERT_EQ(run(args + f25, &log), 0) << log;
  EXPECT_NE(log.find("warning: " + f25 + ": field 'parameters.phi_cs_deg': value 25 deg is not below 19.4712 deg, the largest "
                     "phi_cs for which the stress_dilatancy flow rule has a critical state"),
            std::string::npos)
      << log;
  ASSERT_EQ(run(args + model_file(19.47, "stress_dilatancy"), &log), 0) << log;
  EXPECT_EQ(log.find("warning"), std::string::npos) << log;
  ASSERT_EQ(run(args + model_file(25, "associated"), &log), 0) << log;
  EXPECT_EQ(log.find("warning"), std::string::npos) << log;
  ASSERT_EQ(run(args + src + "/material/data/paper_calibration.json", &log), 0) << log;  // 7.1 deg
  EXPECT_EQ(log.find("warning"), std::string::npos) << log;
}

// Session 31: with --integrator explicit the global Newton judges its stress rows relative to
// 0.1 STOL (was 1e-11): explicit substepping's stress is accurate to about STOL and not a smooth
// function of the increment below that. Expected on the embedded DEM calibration's constant-p
// preset (300 increments, STOL 1e-4; its critical state excites the stiff dilatancy mode): the
// explicit run completes (with 1e-11 it stopped at increment 112 once the UMAT audit's tangent fix
// made DDSDDE the update's derivative) with at most the implicit run's 3 bisections + 2, and its
// sigma_1/sigma_3 stays within 1 % of the implicit run's at every increment (measured 0.37 %).
TEST(DriverCli, ExplicitRunsJudgeTheGlobalNewtonAtTheSubstepToleranceAndCompleteOnTheDemCalibration) {
  const std::string calib = src + "/calibration/data/default_calibration.json";
  const std::string imp = temp_file("dem_implicit.csv"), exp = temp_file("dem_explicit.csv");
  auto bisections = [](const std::string& log) { // from "wrote <file> (301 rows, 300 increments, B bisections)"
    const auto end = log.find(" bisections)");
    const auto start = log.rfind(", ", end);
    return end == std::string::npos || start == std::string::npos ? -1 : std::stoi(log.substr(start + 2, end - start - 2));
  };
  std::string ilog, log;
  ASSERT_EQ(run("preset constant_p --no-png --quiet -f " + calib + " --out " + imp, &ilog), 0) << ilog;
  ASSERT_EQ(run("preset constant_p --no-png --quiet --integrator explicit -f " + calib + " --out " + exp, &log), 0) << log;
  ASSERT_GE(bisections(ilog), 0) << ilog;
  ASSERT_GE(bisections(log), 0) << log;
  EXPECT_LE(bisections(log), bisections(ilog) + 2) << log;
  const auto a = microplast::CsvTable::read(imp), b = microplast::CsvTable::read(exp);
  ASSERT_EQ(a.n_rows(), 301u);
  ASSERT_EQ(b.n_rows(), a.n_rows());
  double worst = 0;
  for (std::size_t i = 0; i < a.n_rows(); ++i)
    worst = std::max(worst, std::abs(b.at(i, "stress_ratio") / a.at(i, "stress_ratio") - 1));
  EXPECT_LT(worst, 1e-2);
  EXPECT_NE(log.find("300 increments"), std::string::npos) << log;
}

// A file's p0 has the bound of --p0, io::max_initial_mean_stress = 1e10 Pa (set by the models: the
// microstructural model of default_calibration.json fails its isotropic preset from p0 = 1e11 Pa).
// Until then a file's p0 was allowed up to inf, and mcc_example.json with p0 = 1e13 Pa was refused
// with exit 1 as "step 1: the six constraints are not independent". Expected: p0 = 1e13 in a model
// file and in a calibration file exits 2 with "<file>: field '<section>.p0': value 1e+13 outside the
// allowed range (0, 1e+10] Pa" and writes no CSV; p0 = 1e10 in the model file completes (exit 0).
TEST(DriverCli, AFilesP0AboveTheBoundOfP0ExitsTwoNamingTheFileTheFieldAndTheRange) {
  auto with_p0 = [](const std::string& source, const std::string& name, const std::string& section, double p0) {
    std::ifstream in(src + source);
    std::stringstream text;
    text << in.rdbuf();
    std::string j = text.str();
    // the shipped files give p0 as {"value": ..., "unit": ...}: replace that object
    const std::size_t at = j.find("\"p0\"", j.find("\"" + section + "\""));
    const std::size_t end = j.find('}', at);
    EXPECT_NE(at, std::string::npos);
    std::ostringstream value;
    value.precision(17);
    value << "\"p0\": {\"value\": " << p0 << ", \"unit\": \"Pa\"";
    j.replace(at, end - at, value.str());
    // mcc_example.json starts on its yield surface: p_c0 = p0
    const std::size_t pc = j.find("\"p_c0\"");
    if (pc != std::string::npos) {
      const std::size_t pc_end = j.find('}', pc);
      std::ostringstream pcv;
      pcv.precision(17);
      pcv << "\"p_c0\": {\"value\": " << p0 << ", \"unit\": \"Pa\"";
      j.replace(pc, pc_end - pc, pcv.str());
    }
    const std::string file = temp_file(name);
    std::ofstream(file) << j;
    return file;
  };
  const std::vector<std::tuple<std::string, std::string, std::string>> files = {
      {"/material/data/mcc_example.json", "mcc_p0.json", "initial_state"},
      {"/calibration/data/default_calibration.json", "default_p0.json", "reference_state"}};
  for (const auto& [source, name, section] : files) {
    const std::string file = with_p0(source, name, section, 1e13), out = temp_file("p0.csv");
    std::string log;
    EXPECT_EQ(run("preset drained_triaxial -n 10 -f " + file + " --out " + out + " --no-png --quiet", &log), 2) << log;
    EXPECT_NE(log.find(file + ": field '" + section + ".p0': value 1e+13 outside the allowed range (0, 1e+10] Pa"),
              std::string::npos)
        << log;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
  const std::string at_bound = with_p0("/material/data/mcc_example.json", "mcc_p0_bound.json", "initial_state", 1e10);
  std::string log;
  EXPECT_EQ(run("preset drained_triaxial -n 10 -f " + at_bound + " --out " + temp_file("bound.csv") + " --no-png --quiet", &log), 0)
      << log;
}

// p0 at or below the model's floor of p (p_min = 1 Pa in default_calibration.json, both sections)
// is refused before anything is written, naming where p0 came from: --p0, the file's own p0, or
// compare's DEM median. Until then such a start ran and stopped at increment 1 with exit 1
// ("global Newton did not converge in 30 iterations after 12 bisections" at p0 = 0.01 and 0.1 Pa on
// every preset of the three shipped files; at p0 = 1 Pa most presets). Expected: exit 2 and
//   "command line: field '--p0': value 1 at or below the floor of p of model 'microstructural',
//    p_min = 1 Pa", the same for modified_cam_clay at --p0 0.5, the file's reference_state.p0 = 1,
//   and the DEM stage's median p = 0.5 (field "p (the stage's median)"), no CSV written;
// and from 3 p_min on every preset of the three files completes with the implicit integrator
// (measured at p0 = 3 Pa; at 1.01 Pa 2-5 of the six presets per file stop, at 1.5 Pa 1-3, cyclic on
// every file: its p falls towards the floor): here constant_p at p0 = 3 Pa exits 0 with its 301 rows.
TEST(DriverCli, AP0AtOrBelowTheModelsFloorOfPExitsTwoNamingWhereItCameFrom) {
  const std::string calib = src + "/calibration/data/default_calibration.json";
  const std::string out = temp_file("floor.csv");
  std::string log;
  EXPECT_EQ(run("preset constant_p -f " + calib + " --p0 1 --out " + out + " --no-png --quiet", &log), 2) << log;
  EXPECT_NE(log.find("command line: field '--p0': value 1 at or below the floor of p of model 'microstructural', "
                     "p_min = 1 Pa (microstructural.p_min of " + calib + "); allowed range (1, 1e+10] Pa"),
            std::string::npos)
      << log;
  EXPECT_EQ(run("preset constant_p -f " + calib + " -m modified_cam_clay --p0 0.5 --out " + out + " --no-png --quiet", &log),
            2)
      << log;
  EXPECT_NE(log.find("field '--p0': value 0.5 at or below the floor of p of model 'modified_cam_clay', p_min = 1 Pa"),
            std::string::npos)
      << log;
  EXPECT_FALSE(std::filesystem::exists(out));

  // the file's own p0 at the floor
  std::ifstream in(calib);
  std::stringstream text;
  text << in.rdbuf();
  std::string j = text.str();
  const std::size_t at = j.find("\"value\"", j.find("\"p0\"", j.find("\"reference_state\"")));
  ASSERT_NE(at, std::string::npos);
  j.replace(at, j.find_first_of(",}", at) - at, "\"value\": 1.0");
  const std::string at_floor = temp_file("p0_at_floor.json");
  std::ofstream(at_floor) << j;
  EXPECT_EQ(run("preset constant_p -f " + at_floor + " --out " + out + " --no-png --quiet", &log), 2) << log;
  EXPECT_NE(log.find(at_floor + ": field 'reference_state.p0': value 1 at or below the floor of p"), std::string::npos)
      << log;
  EXPECT_FALSE(std::filesystem::exists(out));

  // compare's p0 from the DEM stage's median p
  const std::string dem = temp_file("dem_low_p.csv");
  std::ofstream(dem) << "eps_1,eps_v,stress_ratio,p\n0,0,1,0.5\n0.01,0,1.5,0.5\n0.02,0,1.6,0.5\n";
  const std::string dir = temp_file("cmp_floor");
  EXPECT_EQ(run("compare -f " + calib + " --dem " + dem + " -n 10 --no-png -d " + dir, &log), 2) << log;
  EXPECT_NE(log.find(dem + ": field 'p (the stage's median)': value 0.5 at or below the floor of p"), std::string::npos)
      << log;
  EXPECT_FALSE(std::filesystem::exists(dir + "/compare_dem_input.csv"));

  const std::string above = temp_file("above.csv");
  EXPECT_EQ(run("preset constant_p -f " + calib + " --p0 3 --out " + above + " --no-png --quiet", &log), 0) << log;
  EXPECT_EQ(microplast::CsvTable::read(above).n_rows(), 301u);
}

// Session 38 (a fuzz of the path file: every member set to numbers, strings, null, arrays, objects): a path
// file whose step cannot be run, or whose free text is not text, exits 2 naming the file and the field and
// writes no CSV. Before, a step controlling eps_1 twice exited 1 with "step 2: the six constraints are not
// independent ..." (no file, no field) and "name": 3 exited 1 with nlohmann's "type must be string, but is
// number". Expected: field 'steps[1].impose' and 'name', exit 2, no output; the same file with eps_2 in place
// of the second eps_1 and a string name runs (exit 0, 1 + 10 + 10 rows).
TEST(DriverCli, APathFileStepThatCannotBeRunAndANonStringNameExitTwoNamingTheField) {
  const auto path_text = [](const std::string& name, const std::string& second) {
    return R"({"name": )" + name + R"(, "steps": [
      {"increments": 10, "impose": {"sigma_1": 100e3, "sigma_2": 100e3, "sigma_3": 100e3}},
      {"increments": 10, "impose": [{"quantity": "eps_1", "change": 0.001}, {"quantity": ")" + second +
           R"(", "hold": true}, {"combination": {"sigma_1": 0.5, "sigma_3": 0.5}, "hold": true}]}]})";
  };
  const std::string params = src + "/material/data/mcc_example.json";
  struct Case {
    std::string name, second, field;
  };
  for (const Case& c : {Case{"\"dependent\"", "eps_1", "field 'steps[1].impose': the six constraints are not independent"},
                        Case{"3", "eps_2", "field 'name': must be a string (free text)"}}) {
    const std::string path = temp_file("path.json"), out = temp_file("refused.csv");
    std::ofstream(path) << path_text(c.name, c.second);
    std::string log;
    EXPECT_EQ(run("run -p " + path + " -f " + params + " --quiet --no-png -o " + out, &log), 2) << log;
    EXPECT_NE(log.find("error: " + path + ": " + c.field), std::string::npos) << log;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
  const std::string path = temp_file("good.json"), out = temp_file("good.csv");
  std::ofstream(path) << path_text("\"good\"", "eps_2");
  std::string log;
  ASSERT_EQ(run("run -p " + path + " -f " + params + " --quiet --no-png -o " + out, &log), 0) << log;
  EXPECT_EQ(microplast::CsvTable::read(out).n_rows(), 21u);
}

// Session 38 (a fuzz of the DEM time series `compare` reads): a value of the compared stage that is not finite,
// an axial strain rising by more than 1 (the range of --eps-max) or a |sigma_1/sigma_3| above 1e6 exits 2
// naming the DEM file, the column and the row, and writes nothing. Before, nan / inf in eps_1, eps_v or
// stress_ratio ran the models and was refused only by the writer of compare_dem_input.csv or compare_rms.csv
// (exit 1; a nan p passed the median), and eps_1 = 1e300 ran the models to it (exit 1 at their first increment).
// Expected, on the constant-p preset's own CSV (the stage compared is the whole file): the five edits refused
// as stated, the unedited file compared (exit 0).
TEST(DriverCli, CompareRefusesADemValueThatIsNotFiniteOrOutOfRangeNamingColumnAndRow) {
  const std::string calib = src + "/material/data/paper_calibration.json";
  const std::string dem = temp_file("dem.csv");
  std::string log;
  ASSERT_EQ(run("preset constant_p --parameters " + calib + " --model modified_cam_clay --eps-max 0.02 -n 20 --no-png --out " +
                    dem,
                &log),
            0)
      << log;
  const auto table = microplast::CsvTable::read(dem);
  const auto cell = [](double v) {
    if (std::isnan(v)) return std::string("nan");
    if (std::isinf(v)) return std::string(v > 0 ? "inf" : "-inf");
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
  };
  struct Case {
    std::string column;
    double value;
    std::string part;
  };
  for (const Case& c : {Case{"eps_1", std::nan(""), "field 'eps_1': row 11 of the stage compared: nan is not a finite number"},
                        Case{"eps_v", INFINITY, "field 'eps_v': row 11 of the stage compared: inf is not a finite number"},
                        Case{"p", std::nan(""), "field 'p': row 11 of the stage compared: nan is not a finite number"},
                        Case{"eps_1", 1e300, "field 'eps_1': rises by 1e+300 over the stage compared: allowed at most 1"},
                        Case{"stress_ratio", 1e300, "field 'stress_ratio': row 11 of the stage compared: 1e+300, beyond"}}) {
    microplast::CsvTable edited(table.columns());
    for (std::size_t i = 0; i < table.n_rows(); ++i) {
      std::vector<double> row = table.row(i);
      if (i == 10) row[table.column_index(c.column)] = c.value;
      edited.add_row(row);
    }
    const std::string bad = temp_file("bad.csv");
    {
      // (the CSV writer refuses non-finite values: written by hand)
      std::ofstream o(bad);
      const auto cols = edited.columns();
      for (std::size_t k = 0; k < cols.size(); ++k) o << (k ? "," : "") << cols[k];
      o << "\n";
      for (std::size_t i = 0; i < edited.n_rows(); ++i) {
        const auto row = edited.row(i);
        for (std::size_t k = 0; k < row.size(); ++k) o << (k ? "," : "") << cell(row[k]);
        o << "\n";
      }
    }
    const std::string out = temp_file("out_" + c.column);
    EXPECT_EQ(run("compare --parameters " + calib + " --dem " + bad + " -n 20 --no-png -q -d " + out, &log), 2) << log;
    EXPECT_NE(log.find("error: " + bad + ": " + c.part), std::string::npos) << log;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.column;
  }
  const std::string out = temp_file("out_ok");
  EXPECT_EQ(run("compare --parameters " + calib + " --dem " + dem + " -n 20 --no-png -q -d " + out, &log), 0) << log;
}
