// microplast-accuracy fe: the --explicit-set overrides reach fe_demo only in
// the explicit-substepping and forward-Euler runs.
// Expected (exact counts, no tolerance): with a stand-in for fe_demo that
// records its arguments, `fe --steps 10 20 --stols 1e-4 --explicit-set A
// --explicit-set B` runs the implicit reference, 2 implicit, 2 explicit and 2
// forward-Euler cases; each of the 4 explicit / forward-Euler command lines
// carries "--set A" and "--set B" exactly once, after every other --set (so
// they win over the study's own settings), and the 3 implicit command lines
// (reference included) carry neither; the CSV records the overrides in its
// '# explicit_set:' line. An argument without '=' exits 2 naming the option.
// The shear-start error: when the explicit runs' isotropic stage ends 0.001
// further in eps_1 than the reference's and their shear curve is the
// reference's shifted by that offset, error_max_shear = error_final_shear = 0
// (to 1e-12: rounding of the shifted eps_1) while error_max along the total eps_1 is the offset times the
// slope: |1.5 - (1.5 + 0.1 * 0.001 / 0.04)| / 1.5025 = 0.0025 / 1.5025 (to 1e-12).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {
const std::string exe = MICROPLAST_ACCURACY_EXE;

// This test's own folder in TempDir() (ctest runs tests as parallel
// processes, and two builds' suites may run at once), removed at the end.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::path(::testing::TempDir()) / ("accuracy_fe_cli_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines(const fs::path& p) {
  std::vector<std::string> v;
  std::ifstream in(p);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

int exit_code(int rc) { return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1; }

// fe_demo stand-in: one argument per line into <output directory>/args.txt,
// and the two files the study reads (curve.csv, timing.csv). The curve:
// isotropic stage ending at eps_1 = e0, then sigma_1/sigma_3 = 1.5 at
// e0 + 0.01 and 1.6 at e0 + 0.05; e0 = 0, except 0.001 in the runs that get
// a Newton/Residual tolerance (the explicit ones) when `shift_explicit`.
void write_fake_fe_demo(const fs::path& script, bool shift_explicit = false) {
  std::ofstream(script) << "#!/bin/sh\n"
                           "out=''\n"
                           "e0=0\n"
                           "for a in \"$@\"; do case \"$a\" in 'Scene/Output directory='*) out=\"${a#Scene/Output directory=}\";; "
                           "'Newton/Residual tolerance='*) " << (shift_explicit ? "e0=1" : "e0=0") << ";; esac; done\n"
                           "printf '%s\\n' \"$@\" > \"$out/args.txt\"\n"
                           "if [ $e0 = 1 ]; then printf 'stage,eps_1,stress_ratio,newton_iterations,step_cuts\\n1,0.001,1,1,0\\n2,0.011,1.5,2,0\\n2,0.051,1.6,2,0\\n'"
                           " > \"$out/curve.csv\"; else "
                           "printf 'stage,eps_1,stress_ratio,newton_iterations,step_cuts\\n1,0,1,1,0\\n2,0.01,1.5,2,0\\n2,0.05,1.6,2,0\\n'"
                           " > \"$out/curve.csv\"; fi\n"
                           "printf 'step_seconds\\n0.1\\n' > \"$out/timing.csv\"\n";
  fs::permissions(script, fs::perms::owner_all);
}

/// Rows of a CSV written by CsvTable (comment lines '#' skipped), by column name.
std::vector<std::map<std::string, double>> csv_rows(const fs::path& p) {
  std::vector<std::map<std::string, double>> out;
  std::vector<std::string> names;
  for (const std::string& l : lines(p)) {
    if (l.empty() || l[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(l);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (names.empty()) {
      names = cells;
      continue;
    }
    std::map<std::string, double> row;
    for (std::size_t i = 0; i < names.size() && i < cells.size(); ++i) row[names[i]] = std::stod(cells[i]);
    out.push_back(row);
  }
  return out;
}

// `fe ARGS` with a program that must never run: exit 2, the output names `option` and contains
// `phrase`, and nothing ran (no fe_runs folder).
void expect_rejected(const std::string& name, const std::string& args, const std::string& option,
                     const std::string& phrase) {
  const TempDir tmp(name);
  const fs::path log = tmp.path / "log.txt";
  const std::string cmd =
      exe + " --out '" + (tmp.path / "out").string() + "' fe --program /bin/false " + args + " > '" + log.string() + "' 2>&1";
  EXPECT_EQ(exit_code(std::system(cmd.c_str())), 2) << args;
  const std::string text = read(log);
  EXPECT_NE(text.find(option), std::string::npos) << text;
  EXPECT_NE(text.find(phrase), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(tmp.path / "out" / "fe_runs")) << "nothing may run before the arguments are checked";
}

// `fe --program <stand-in> ARGS` with the study's output in tmp/out and its log in tmp/log.txt;
// returns the exit code.
int run_with_stand_in(const TempDir& tmp, const std::string& args, bool shift_explicit = false) {
  const fs::path fake = tmp.path / "fake_fe_demo.sh";
  write_fake_fe_demo(fake, shift_explicit);
  const std::string cmd = exe + " --out '" + (tmp.path / "out").string() + "' fe --program '" + fake.string() + "' " +
                          args + " > '" + (tmp.path / "log.txt").string() + "' 2>&1";
  return exit_code(std::system(cmd.c_str()));
}
}  // namespace

TEST(AccuracyFeCli, ExplicitSetReachesOnlyTheExplicitAndForwardEulerRunsAfterTheStudysOwnSettings) {
  const TempDir tmp("explicit_set");
  const fs::path out = tmp.path / "out";
  const std::string a = "Newton/Tangent=perturbation", b = "Newton/Line search steps=4";
  ASSERT_EQ(run_with_stand_in(tmp, "--steps 10 20 --stols 1e-4 --reference-steps 40 --timeout 30 --explicit-set '" + a +
                                       "' --explicit-set '" + b + "'"),
            0)
      << read(tmp.path / "log.txt");
  int implicit_runs = 0, other_runs = 0;
  for (const auto& dir : fs::directory_iterator(out / "fe_runs")) {
    if (!dir.is_directory()) continue;
    const std::string name = dir.path().filename().string();
    const auto args = lines(dir.path() / "args.txt");
    ASSERT_FALSE(args.empty()) << name;
    int n_a = 0, n_b = 0;
    std::size_t last_other_set = 0, first_override = args.size();
    for (std::size_t i = 0; i + 1 < args.size(); ++i) {
      if (args[i] != "--set") continue;
      if (args[i + 1] == a || args[i + 1] == b) {
        (args[i + 1] == a ? n_a : n_b) += 1;
        first_override = std::min(first_override, i);
      } else {
        last_other_set = i;
      }
    }
    const bool implicit = name.find("_int0_") != std::string::npos || name.find("reference_implicit") != std::string::npos;
    if (implicit) {
      ++implicit_runs;
      EXPECT_EQ(n_a, 0) << name;
      EXPECT_EQ(n_b, 0) << name;
    } else {
      ++other_runs;
      EXPECT_EQ(n_a, 1) << name;
      EXPECT_EQ(n_b, 1) << name;
      EXPECT_GT(first_override, last_other_set) << name << ": the overrides must come after the study's own --set";
    }
  }
  EXPECT_EQ(implicit_runs, 3);  // reference + 10 and 20 steps
  EXPECT_EQ(other_runs, 4);     // explicit STOL 1e-4 and forward Euler at 10 and 20 steps
  EXPECT_NE(read(out / "fe_element_steps.csv").find("# explicit_set: explicit and forward Euler runs only: " + a + "; " + b),
            std::string::npos);
}

TEST(AccuracyFeCli, ExplicitSetWithoutAnEqualsSignExitsTwoNamingTheOption) {
  expect_rejected("bad_explicit_set", "--explicit-set Newton", "--explicit-set", "Section/Entry=value");
}

// A command-line error that CLI11 finds (an unknown option, a value that does not convert) exits 2,
// the project's input-error code, with CLI11's message naming the option (session 31; CLI11's own
// 109 / 104 before); --help exits 0.
TEST(AccuracyFeCli, CommandLineParseErrorsExitTwoNamingTheOptionAndHelpExitsZero) {
  expect_rejected("unknown_option", "--no-such-option 1", "--no-such-option", "");
  expect_rejected("not_a_number", "--steps ten", "--steps", "ten");
  EXPECT_EQ(exit_code(std::system((exe + " --help > /dev/null 2>&1").c_str())), 0);
}

// Since session 40: `--out` and `probe --csv` are checked by CLI11 (microplast::output_folder_problem /
// output_file_problem) before any run: a file in the way exits 2 with "--out: <reason>" and stays as it was.
// Before, the study ran and its first write ended with "filesystem error: cannot create directories", exit 1.
TEST(AccuracyFeCli, AnOutputPathThatCannotBeWrittenExitsTwoNamingTheOption) {
  const TempDir tmp("in_the_way");
  const std::string file = (tmp.path / "a_file").string(), folder = (tmp.path / "folder").string();
  fs::create_directories(folder);
  std::ofstream(file) << "keep\n";
  const struct { std::string args, message; } cases[] = {
      {"--out '" + file + "/sub' fe --program /bin/false",
       "--out: '" + file + "/sub' cannot be made a directory: '" + file + "' is an existing file"},
      {"--out '" + folder + "' probe --csv '" + folder + "'", "--csv: '" + folder + "' names a directory, not a file"}};
  for (const auto& c : cases) {
    const fs::path log = tmp.path / "log.txt";
    EXPECT_EQ(exit_code(std::system((exe + " " + c.args + " > '" + log.string() + "' 2>&1").c_str())), 2) << c.args;
    const std::string text = read(log);
    EXPECT_NE(text.find(c.message + "\n"), std::string::npos) << c.args << "\n" << text;
  }
  EXPECT_EQ(read(file), "keep\n");
  EXPECT_TRUE(fs::is_empty(folder));
}

TEST(AccuracyFeCli, ErrorFromTheStartOfShearingRemovesAnIsotropicStageOffset) {
  const TempDir tmp("shear_start");
  const fs::path out = tmp.path / "out";
  ASSERT_EQ(run_with_stand_in(tmp, "--steps 10 --stols 1e-4 --no-forward-euler --reference-steps 40 --timeout 30", true), 0)
      << read(tmp.path / "log.txt");
  const auto rows = csv_rows(out / "fe_element_steps.csv");
  ASSERT_EQ(rows.size(), 2u);  // implicit and explicit at 10 steps
  for (const auto& r : rows) {
    ASSERT_EQ(r.at("completed"), 1.0);
    EXPECT_NEAR(r.at("error_max_shear"), 0.0, 1e-12) << "integrator " << r.at("integrator");
    EXPECT_NEAR(r.at("error_final_shear"), 0.0, 1e-12) << "integrator " << r.at("integrator");
    if (r.at("integrator") == 1.0) {
      EXPECT_NEAR(r.at("error_max"), 0.0025 / 1.5025, 1e-12);
    } else {
      EXPECT_NEAR(r.at("error_max"), 0.0, 1e-15);
    }
  }
}

// --step-error-tolerances: the implicit runs with the step error control pass the tolerance to the
// UMAT as PROPS(P+7) and nothing else differs from a plain implicit run. Expected (exact, no
// tolerance): with the stand-in, `fe --steps 10 --no-explicit --no-forward-euler
// --step-error-tolerances 1e-3 1e-2` runs the reference, one plain implicit and two controlled
// cases; the plain runs' Material/Properties have P + 6 entries, the controlled runs' P + 7, their
// first P + 6 equal to the plain run's and the last the tolerance; the CSV has rows integrator 3 with
// stol 1e-3 and 1e-2. A tolerance outside (0, 1] exits 2 naming the option before anything runs.
namespace {
std::vector<double> properties_of(const fs::path& args_file) {
  const std::string key = "Material/Properties=";
  for (const std::string& a : lines(args_file))
    if (a.rfind(key, 0) == 0) {
      std::vector<double> v;
      std::stringstream ss(a.substr(key.size()));
      for (std::string c; std::getline(ss, c, ',');) v.push_back(std::stod(c));
      return v;
    }
  return {};
}
}  // namespace

TEST(AccuracyFeCli, StepErrorToleranceRunsAreTheImplicitRunsWithPropsEntryP7) {
  const TempDir tmp("step_error");
  const fs::path out = tmp.path / "out";
  ASSERT_EQ(run_with_stand_in(tmp, "--steps 10 --no-explicit --no-forward-euler --step-error-tolerances 1e-3 1e-2"
                                   " --explicit-set 'Newton/Tangent=perturbation' --reference-steps 40 --timeout 30"),
            0)
      << read(tmp.path / "log.txt");
  const std::vector<double> plain = properties_of(out / "fe_runs" / "element_int0_stol1e-04_steps10" / "args.txt");
  ASSERT_GT(plain.size(), 6u);
  const std::size_t P = plain.size() - 6;
  EXPECT_EQ(plain[P], 0.0) << "PROPS(P+1): implicit";
  EXPECT_EQ(properties_of(out / "fe_runs" / "element_reference_implicit_40" / "args.txt").size(), P + 6);
  for (const auto& [dir, tol] : std::vector<std::pair<std::string, double>>{{"element_int3_stol1e-03_steps10", 1e-3},
                                                                            {"element_int3_stol1e-02_steps10", 1e-2}}) {
    const std::vector<double> controlled = properties_of(out / "fe_runs" / dir / "args.txt");
    ASSERT_EQ(controlled.size(), P + 7) << dir;
    for (std::size_t i = 0; i < P + 6; ++i) EXPECT_EQ(controlled[i], plain[i]) << dir << " PROPS(" << i + 1 << ")";
    EXPECT_EQ(controlled[P + 6], tol) << dir;
    for (const std::string& a : lines(out / "fe_runs" / dir / "args.txt"))
      EXPECT_NE(a, "Newton/Tangent=perturbation") << dir << ": --explicit-set reaches explicit and forward Euler only";
  }
  const auto rows = csv_rows(out / "fe_element_steps.csv");
  ASSERT_EQ(rows.size(), 3u);  // implicit, then the two controlled settings, at 10 steps
  EXPECT_EQ(rows[0].at("integrator"), 0.0);
  EXPECT_EQ(rows[1].at("integrator"), 3.0);
  EXPECT_EQ(rows[1].at("stol"), 1e-3);
  EXPECT_EQ(rows[2].at("integrator"), 3.0);
  EXPECT_EQ(rows[2].at("stol"), 1e-2);
}

TEST(AccuracyFeCli, StepErrorToleranceOutsideZeroOneExitsTwoNamingTheOption) {
  expect_rejected("bad_step_error_0", "--step-error-tolerances=0", "--step-error-tolerances", "0 is outside (0, 1]");
  expect_rejected("bad_step_error_1", "--step-error-tolerances=1.5", "--step-error-tolerances", "1.5 is outside (0, 1]");
  expect_rejected("bad_step_error_2", "--step-error-tolerances=-1e-09", "--step-error-tolerances", "-1e-09 is outside (0, 1]");
  // two tolerances that the runs' folder names (one digit) cannot tell apart
  expect_rejected("bad_step_error_3", "--step-error-tolerances 1e-3 1.4e-3", "--step-error-tolerances", "print as 1e-03");
  expect_rejected("bad_stols", "--stols 1e-4 1.2e-4", "--stols", "print as 1e-04");
}

// --set: reaches every run, the reference included, once, after the study's own --set and before
// the --explicit-set overrides. Expected (exact counts): `fe --steps 10 --stols 1e-4 --set S
// --explicit-set E` runs the reference, implicit, explicit and forward Euler (4 runs); each carries
// "--set S" once, after every other --set but E's; the explicit and forward-Euler runs carry E after
// S; the CSV records S in its '# set:' line. A --set without '=' exits 2 naming the option.
TEST(AccuracyFeCli, SetReachesEveryRunAfterTheStudysOwnSettingsAndBeforeTheExplicitOverrides) {
  const TempDir tmp("set");
  const fs::path out = tmp.path / "out";
  const std::string every = "Newton/Line search steps=8", expl = "Newton/Tangent=perturbation";
  ASSERT_EQ(run_with_stand_in(tmp, "--steps 10 --stols 1e-4 --reference-steps 40 --timeout 30 --set '" + every +
                                       "' --explicit-set '" + expl + "'"),
            0)
      << read(tmp.path / "log.txt");
  int runs = 0;
  for (const auto& dir : fs::directory_iterator(out / "fe_runs")) {
    if (!dir.is_directory()) continue;
    ++runs;
    const std::string name = dir.path().filename().string();
    const auto args = lines(dir.path() / "args.txt");
    int n_every = 0, n_expl = 0;
    std::size_t at_every = 0, at_expl = 0, last_own = 0;
    for (std::size_t i = 0; i + 1 < args.size(); ++i) {
      if (args[i] != "--set") continue;
      if (args[i + 1] == every) {
        ++n_every;
        at_every = i;
      } else if (args[i + 1] == expl) {
        ++n_expl;
        at_expl = i;
      } else {
        last_own = i;
      }
    }
    EXPECT_EQ(n_every, 1) << name;
    EXPECT_GT(at_every, last_own) << name << ": --set must come after the study's own settings";
    const bool implicit = name.find("_int0_") != std::string::npos || name.find("reference_implicit") != std::string::npos;
    EXPECT_EQ(n_expl, implicit ? 0 : 1) << name;
    if (!implicit) {
      EXPECT_GT(at_expl, at_every) << name << ": --explicit-set comes last";
    }
  }
  EXPECT_EQ(runs, 4);
  EXPECT_NE(read(out / "fe_element_steps.csv").find("# set: every run, the reference included: " + every), std::string::npos);

  expect_rejected("bad_set", "--set Newton", "--set", "Section/Entry=value");
}

// replot of an FE chart: from a CSV with a '# reference: implicit, 40 shear steps' comment, an
// implicit setting with two completed rows and a code-3 setting with none. Expected (exact): the
// gnuplot script draws both settings in each of the 4 panels, labels the code-3 one "(no run
// completed)" in each (4 times), and leaves the 40-step reference row out of the error panel; a CSV
// without the comment, or with one that gives no step count, exits 2 naming '# reference'.
TEST(AccuracyFeCli, ReplotDrawsTheFeChartFromItsCsvAndSaysWhichSettingNeverCompleted) {
  const TempDir tmp("replot");
  const fs::path csv = tmp.path / "fe_element_steps.csv";
  const std::string header = "integrator,stol,steps,completed,newton_iterations,step_cuts,seconds,final_ratio,"
                             "error_final,error_max,error_final_shear,error_max_shear\n";
  const std::string rows = "0,0,10,1,80,0,0.01,1.6,1e-3,0.05,1e-3,0.05\n"
                           "0,0,40,1,200,0,0.03,1.6,0,0,0,0\n"
                           "3,0.001,10,0,0,0,0,0,1,1,1,1\n";
  std::ofstream(csv) << "# reference: implicit, 40 shear steps; error = |ratio - ratio_ref| / ratio_ref\n" << header << rows;
  const fs::path log = tmp.path / "log.txt";
  ASSERT_EQ(exit_code(std::system((exe + " replot '" + csv.string() + "' > '" + log.string() + "' 2>&1").c_str())), 0)
      << read(log);
  const std::string gp = read(tmp.path / "fe_element_steps.gp");
  auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (auto at = gp.find(what); at != std::string::npos; at = gp.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("implicit, step error tol 1e-03 (no run completed)"), 4u) << gp;
  EXPECT_EQ(count("title 'implicit'"), 4u) << gp;
  EXPECT_EQ(count("column('steps') != 40"), 1u) << gp;  // the error panel only
  EXPECT_TRUE(fs::exists(tmp.path / "fe_element_steps.png"));

  const fs::path bare = tmp.path / "no_reference" / "fe_element_steps.csv";
  fs::create_directories(bare.parent_path());
  std::ofstream(bare) << header << rows;
  EXPECT_EQ(exit_code(std::system((exe + " replot '" + bare.string() + "' > '" + log.string() + "' 2>&1").c_str())), 2);
  EXPECT_NE(read(log).find("# reference"), std::string::npos) << read(log);
  // a comment without the step count ("implicit, " then no number) is refused the same way
  const fs::path no_count = tmp.path / "no_count" / "fe_element_steps.csv";
  fs::create_directories(no_count.parent_path());
  std::ofstream(no_count) << "# reference: implicit, shear steps\n" << header << rows;
  EXPECT_EQ(exit_code(std::system((exe + " replot '" + no_count.string() + "' > '" + log.string() + "' 2>&1").c_str())), 2);
  EXPECT_NE(read(log).find("does not start with \"implicit, N\""), std::string::npos) << read(log);
}

// The FE chart's legend (one line per setting, top right, opaque box) must not hide data. Measured
// on the committed 2 x 2 chart (1300 x 900 px, 7 settings): the box covers 0.29 of a panel's plot
// height. Expected: in every panel the y range's top leaves at least that fraction free above the
// largest completed value, on the log panels counted from the decade below the smallest value
// (gnuplot's autoscaled bottom), on the linear cuts panel from 0. The values below span the
// meshed specimen's (wall time 0.006-72 s: session 31's 30x headroom left 0.23 free there, and
// the legend hid explicit STOL 1e-6's times).
TEST(AccuracyFeCli, ReplotLeavesTheLegendsShareOfEveryPanelFreeOfData) {
  const TempDir tmp("replot_legend");
  const fs::path csv = tmp.path / "fe_specimen_steps.csv";
  std::ofstream(csv) << "# reference: implicit, 2000 shear steps\n"
                     << "integrator,stol,steps,completed,newton_iterations,step_cuts,seconds,final_ratio,"
                        "error_final,error_max,error_final_shear,error_max_shear\n"
                     << "0,0,10,1,90,0,0.0063,1.66,1e-3,0.04,1e-3,0.04\n"
                     << "0,0,400,1,1300,0,0.86,1.66,1e-5,1e-3,1e-5,1e-3\n"
                     << "1,1e-4,10,1,69,0,8.1,1.66,1e-3,0.02,1e-3,0.022\n"
                     << "1,1e-6,400,1,850,0,72,1.66,1e-5,3e-3,1e-5,3.1e-3\n"
                     << "2,0,10,0,0,0,0,0,1,1,1,1\n"
                     << "3,1e-2,10,1,148,6,0.32,1.66,1e-3,0.014,1e-3,0.014\n"
                     << "3,1e-3,10,1,469,39,1.3,1.66,1e-3,0.002,1e-3,0.002\n"
                     << "3,1e-4,50,1,1337,128,2.6,1.66,1e-4,4.2e-4,1e-4,4.2e-4\n";
  const fs::path log = tmp.path / "log.txt";
  ASSERT_EQ(exit_code(std::system((exe + " replot '" + csv.string() + "' > '" + log.string() + "' 2>&1").c_str())), 0)
      << read(log);
  const std::string gp = read(tmp.path / "fe_specimen_steps.gp");
  std::vector<double> tops;
  for (auto at = gp.find("set yrange [*:"); at != std::string::npos; at = gp.find("set yrange [*:", at + 1))
    tops.push_back(std::stod(gp.substr(at + 14)));
  ASSERT_EQ(tops.size(), 4u) << gp;  // Newton iterations, cuts, seconds, error (the panels' order)
  const double legend_share = 0.29;
  auto free_log = [](double top, double largest, double smallest) {
    const double bottom = std::floor(std::log10(smallest));
    return (std::log10(top) - std::log10(largest)) / (std::log10(top) - bottom);
  };
  EXPECT_GE(free_log(tops[0], 1337, 69), legend_share) << gp;
  EXPECT_GE((tops[1] - 128) / tops[1], legend_share) << gp;
  EXPECT_GE(free_log(tops[2], 72, 0.0063), legend_share) << gp;
  EXPECT_GE(free_log(tops[3], 0.04, 4.2e-4), legend_share) << gp;
}
