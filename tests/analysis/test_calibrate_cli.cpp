// microplast-calibrate as a user runs it (session 31, items of a user audit). Each test states the
// answer it expects:
//  - every command line CLI11 cannot parse exits 2 (the project's input-error code) with CLI11's
//    message; --help exits 0 (until session 31 CLI11's own codes: 105 for a missing file);
//  - `fabric` draws its roses as the pipeline's fig06 does (rose_table, fabric.hpp): the .gp script in
//    polar mode uses no 'steps' style (gnuplot 5.4: "This plot style is not available in polar
//    mode", so no PNG was written until session 31), the CSV is the outline of 5 rows per
//    10-degree bin whose N column holds the bin counts, closed by the first row again at
//    -5 + 360 = 355 deg (181 rows; N, centre and circle equal to the first row's exactly, the
//    Fourier fit to 1e-12), and with gnuplot installed both PNGs are written with no warning;
//  - `fabric`'s rose titles print the snapshot file names literally (gnuplot_literal: \ ^ _ @ & ~ { }
//    get a backslash; "shear_peak" lost "_p" to a subscript until session 32);
//  - `pairs A A` (one state twice) exits 2 naming both files, "no steady contacts changed between
//    the two snapshots (same state?)", and leaves no output folder (until session 31: exit 1
//    "fit_proportional: all x are zero" and an empty folder for a hydrostatic A, exit 0 with a
//    slope of 0 for a sheared one); a hydrostatic later snapshot exits 2 naming it and sigma_1;
//    a real pair (hydrostatic, then 10 % of the shearing) still exits 0 and writes pairs.csv;
//  - `validate` warns (exit 0, the file is valid) when phi_cs is not below asin(1/3) = 19.4712 deg,
//    the existence limit of a critical state with the stress_dilatancy flow rule
//    (docs/models/stress_dilatancy.md), naming the file, the field and both numbers; no warning for
//    the shipped calibration (8.52 deg), for 19.47 deg, or for 25 deg with the associated flow rule.
//  - `run` prints that warning for the calibration.json it wrote (one function with validate,
//    critical_state_warning): a synthetic campaign fitted to phi_cs 24.7457 deg warns, the default one
//    (3.1057 deg) does not.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "microplast/analysis/figure.hpp"
#include "microplast/analysis/synthetic.hpp"
#include "microplast/support/csv.hpp"
#include "microplast/support/format.hpp"
#include "microplast/support/plot.hpp"

namespace fs = std::filesystem;

namespace {

// A folder of this test alone (ctest runs the tests as parallel processes).
fs::path scratch(const std::string& tag) {
  const fs::path dir = fs::temp_directory_path() /
                       ("mp_calcli_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Runs microplast-calibrate with `args`; stdout and stderr in *output; the exit code.
int calibrate(const std::string& args, const fs::path& dir, std::string* output) {
  const fs::path log = dir / "log.txt";
  const std::string cmd = std::string("'") + MICROPLAST_CALIBRATE + "' " + args + " > '" + log.string() + "' 2>&1";
  const int st = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream s;
  s << in.rdbuf();
  if (output) *output = s.str();
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string read_text(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A small synthetic campaign (1000 disks) in dir/in: its contact snapshots shear_p100_<k>.contacts.csv.
fs::path campaign(const fs::path& dir) {
  microplast::analysis::SyntheticCampaign spec;
  spec.n_particles = 1000;
  microplast::analysis::write_synthetic_campaign(spec, dir / "in", 2);
  return dir / "in";
}

}  // namespace

TEST(CalibrateCli, CommandLineParseErrorsExitTwoWithTheMessageOfCli11) {
  const fs::path dir = scratch("parse");
  std::string log;
  EXPECT_EQ(calibrate("fabric '" + (dir / "nonexistent.contacts.csv").string() + "' --out '" + (dir / "f").string() + "'", dir, &log), 2)
      << log;
  EXPECT_NE(log.find("nonexistent.contacts.csv"), std::string::npos) << log;
  EXPECT_EQ(calibrate("synthetic --out '" + (dir / "s").string() + "' --disks abc", dir, &log), 2) << log;
  EXPECT_NE(log.find("abc"), std::string::npos) << log;
  EXPECT_EQ(calibrate("synthetic --out '" + (dir / "s").string() + "' --disks 5", dir, &log), 2) << log;  // CLI::Range
  EXPECT_EQ(calibrate("validate", dir, &log), 2) << log;  // the file is required
  EXPECT_EQ(calibrate("", dir, &log), 2) << log;          // a subcommand is required
  EXPECT_FALSE(fs::exists(dir / "f"));
  EXPECT_FALSE(fs::exists(dir / "s"));
  EXPECT_EQ(calibrate("--help", dir, &log), 0) << log;
  EXPECT_EQ(calibrate("pairs --help", dir, &log), 0) << log;
  fs::remove_all(dir);
}

// Since session 40: every output path of every subcommand is checked by CLI11 before any work
// (microplast::output_folder_problem / output_file_problem), exit 2 with "<option>: <reason>". Before, a
// file in the way of `fabric`, `pairs`, `synthetic`, `figures` or `run` (below the folder) ended with
// "filesystem error: cannot create directories", exit 1, `validate --copy-to DIR` with "cannot rename".
// Expected for each: exit 2, the message exactly, the file in the way unchanged, nothing made beside it.
TEST(CalibrateCli, AnOutputPathThatCannotBeWrittenExitsTwoNamingTheOptionBeforeAnyWork) {
  const fs::path dir = scratch("in_the_way");
  const std::string file = (dir / "a_file").string(), sub = file + "/sub", folder = (dir / "folder").string();
  fs::create_directories(folder);
  std::ofstream(file) << "keep\n";
  const std::string q = "'";
  const std::string under = "' cannot be made a directory: '" + file + "' is an existing file";
  const struct { std::string args, message; } cases[] = {
      {"run --manifest " + q + file + q + " --out " + q + sub + q, "--out: '" + sub + under},
      {"figures --fits " + q + folder + q + " --out " + q + file + q,
       "--out: '" + file + "' cannot be made a directory: it is an existing file"},
      {"validate " + q + file + q + " --copy-to " + q + folder + q, "--copy-to: '" + folder + "' names a directory, not a file"},
      {"validate " + q + file + q + " --copy-to " + q + sub + "/c.json" + q, "--copy-to: '" + sub + "/c.json': '" + sub + under},
      {"fabric " + q + file + q + " --out " + q + sub + q, "--out: '" + sub + under},
      {"pairs " + q + file + q + " " + q + file + q + " --out " + q + sub + q, "--out: '" + sub + under},
      {"import-lammps --local " + q + file + q + " --particles " + q + file + q + " --out " + q + sub + "/x" + q,
       "--out: '" + sub + "/x.contacts.csv': '" + sub + under},
      {"synthetic --out " + q + sub + q, "--out: '" + sub + under}};
  for (const auto& c : cases) {
    std::string log;
    EXPECT_EQ(calibrate(c.args, dir, &log), 2) << c.args << "\n" << log;
    EXPECT_NE(log.find(c.message + "\n"), std::string::npos) << c.args << "\n" << log;
  }
  EXPECT_EQ(read_text(file), "keep\n");
  EXPECT_TRUE(fs::is_empty(folder));
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.path().filename() == "log.txt" ? 0 : 1;
  EXPECT_EQ(entries, 2u) << "written beside the file and the folder in " << dir;
  fs::remove_all(dir);
}

TEST(CalibrateCli, FabricRosesAreDrawnAsPolarOutlinesWithoutSteps) {
  const fs::path dir = scratch("fabric");
  const fs::path in = campaign(dir), out = dir / "fab";
  std::string log;
  ASSERT_EQ(calibrate("fabric '" + (in / "shear_p100_0.contacts.csv").string() + "' '" +
                          (in / "shear_p100_10.contacts.csv").string() + "' --out '" + out.string() + "'",
                      dir, &log),
            0)
      << log;
  for (const char* k : {"0", "1"}) {
    const std::string gp = read_text(out / ("rose_" + std::string(k) + ".gp"));
    EXPECT_NE(gp.find("set polar"), std::string::npos) << gp;
    EXPECT_EQ(gp.find("with steps"), std::string::npos) << gp;
    EXPECT_NE(gp.find("(column('N')) with lines"), std::string::npos) << gp;
    const auto t = microplast::CsvTable::read(out / ("rose_" + std::string(k) + ".csv"));
    ASSERT_EQ(t.n_rows(), 181u);
    EXPECT_EQ(t.at(0, "angle_deg"), -5.0);
    EXPECT_EQ(t.at(179, "angle_deg"), 355.0);
    EXPECT_EQ(t.at(0, "N"), t.at(4, "N"));  // one bin's five rows
    // closed (session 31's audit: a gap at 355 deg): the first row again at -5 + 360 = 355 deg
    EXPECT_EQ(t.at(180, "angle_deg"), 355.0);
    EXPECT_EQ(t.at(180, "centre_deg"), t.at(0, "centre_deg"));
    EXPECT_EQ(t.at(180, "N"), t.at(0, "N"));
    EXPECT_EQ(t.at(180, "circle"), t.at(0, "circle"));
    EXPECT_NEAR(t.at(180, "fourier"), t.at(0, "fourier"), 1e-12 * t.at(0, "fourier"));  // the fit at 355 = at -5
    double total = 0;
    for (std::size_t r = 0; r < 180; r += 5) total += t.at(r, "N");
    EXPECT_GT(total, 0.0);
  }
  if (!microplast::gnuplot_available()) GTEST_SKIP() << "gnuplot not installed: PNGs not checked";
  EXPECT_TRUE(fs::exists(out / "rose_0.png"));
  EXPECT_TRUE(fs::exists(out / "rose_1.png"));
  EXPECT_EQ(log.find("warning"), std::string::npos) << log;
  fs::remove_all(dir);
}

// Names a user gives are printed as they are in the figures of microplast-calibrate (session 31's
// audit: gnuplot's enhanced text turned "shear_peak" into "shear" with a subscript "p"). Expected,
// exactly: gnuplot_literal (support/plot.hpp since session 32) puts a backslash before each of \ ^ _ @ & ~ { } and leaves every other
// character; `fabric`'s title of each rose is "N(alpha): " and the snapshot's file name in that form
// (the only title or legend of this program built from a user's name: the pipeline's titles are its
// own text, "run <k>" for the runs).
TEST(CalibrateCli, FabricTitlesPrintTheSnapshotFileNamesLiterally) {
  EXPECT_EQ(microplast::gnuplot_literal("shear_peak"), "shear\\_peak");
  EXPECT_EQ(microplast::gnuplot_literal("a\\b^c_d@e&f~g{h}i j.k'l"), "a\\\\b\\^c\\_d\\@e\\&f\\~g\\{h\\}i j.k'l");
  const fs::path dir = scratch("titles");
  const fs::path in = campaign(dir), out = dir / "fab";
  const fs::path peak = dir / "shear_peak_{p}^2@x&y~z.contacts.csv", start = dir / "iso_start.contacts.csv";
  fs::copy_file(in / "shear_p100_10.contacts.csv", peak);
  fs::copy_file(in / "shear_p100_0.contacts.csv", start);
  std::string log;
  ASSERT_EQ(calibrate("fabric '" + peak.string() + "' '" + start.string() + "' --out '" + out.string() + "'", dir, &log), 0) << log;
  const std::string gp0 = read_text(out / "rose_0.gp"), gp1 = read_text(out / "rose_1.gp");
  EXPECT_NE(gp0.find("set title 'N(alpha): shear\\_peak\\_\\{p\\}\\^2\\@x\\&y\\~z.contacts.csv'\n"), std::string::npos) << gp0;
  EXPECT_EQ(gp0.find("shear_peak"), std::string::npos) << gp0;  // the unescaped form of the old title
  EXPECT_NE(gp1.find("set title 'N(alpha): iso\\_start.contacts.csv'\n"), std::string::npos) << gp1;
  if (!microplast::gnuplot_available()) GTEST_SKIP() << "gnuplot not installed: PNGs not checked";
  EXPECT_TRUE(fs::exists(out / "rose_0.png"));
  EXPECT_TRUE(fs::exists(out / "rose_1.png"));
  EXPECT_EQ(log.find("warning"), std::string::npos) << log;
  fs::remove_all(dir);
}

TEST(CalibrateCli, PairsOfOneStateTwiceAreRefusedNamingBothFilesAndLeaveNothing) {
  const fs::path dir = scratch("pairs");
  const fs::path in = campaign(dir);
  const std::string hydro = (in / "shear_p100_0.contacts.csv").string(), sheared = (in / "shear_p100_10.contacts.csv").string();
  for (const std::string& a : {hydro, sheared}) {
    const fs::path out = dir / "same";
    std::string log;
    EXPECT_EQ(calibrate("pairs '" + a + "' '" + a + "' --out '" + out.string() + "'", dir, &log), 2) << log;
    EXPECT_NE(log.find("no steady contacts changed between the two snapshots (same state?): " + a + " and " + a),
              std::string::npos)
        << log;
    EXPECT_FALSE(fs::exists(out)) << a;
  }
  std::string log;
  EXPECT_EQ(calibrate("pairs '" + sheared + "' '" + hydro + "' --out '" + (dir / "reversed").string() + "'", dir, &log), 2) << log;
  EXPECT_NE(log.find(hydro + ": field 'sigma_1': equals sigma_3"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "reversed"));
  ASSERT_EQ(calibrate("pairs '" + hydro + "' '" + sheared + "' --out '" + (dir / "ok").string() + "'", dir, &log), 0) << log;
  EXPECT_TRUE(fs::exists(dir / "ok" / "pairs.csv"));
  EXPECT_TRUE(fs::exists(dir / "ok" / "theta.csv"));
  fs::remove_all(dir);
}

// A snapshot with fewer contacts than the fit of N(alpha) takes (10) is an input error naming the
// file: exit 2, no output folder, with the snapshot that has enough contacts listed first (until
// session 34: "error: fit_fabric: need at least 10 contacts, got 0", exit 1, and the folder made).
TEST(CalibrateCli, FabricOfASnapshotWithTooFewContactsExitsTwoNamingTheFileAndLeavesNothing) {
  const fs::path dir = scratch("few");
  const fs::path in = campaign(dir);
  const std::string good = (in / "shear_p100_0.contacts.csv").string();
  for (int n : {0, 9}) {
    const fs::path few = dir / ("few_" + std::to_string(n) + ".contacts.csv");
    {
      std::ofstream o(few);
      o << "# n_particles: 20\nid_i,id_j,alpha_deg,branch_length,f_n,f_t,sliding\n";
      for (int k = 0; k < n; ++k) o << k << "," << k + 1 << "," << 10 * k << ",0.007,1.5,0.1,0\n";
    }
    const fs::path out = dir / ("out_" + std::to_string(n));
    std::string log;
    EXPECT_EQ(calibrate("fabric '" + good + "' '" + few.string() + "' --out '" + out.string() + "'", dir, &log), 2) << log;
    EXPECT_NE(log.find(few.string() + ": field '(contacts)': has " + std::to_string(n) +
                       " contacts; the fits of N(alpha) need at least 10"),
              std::string::npos)
        << log;
    EXPECT_FALSE(fs::exists(out)) << n;
  }
  fs::remove_all(dir);
}

// The header numbers of every snapshot that `fabric` reads are checked before the output folder is made (since
// session 38, a fuzz of a snapshot's lines: '# sigma_1: nan' in the second snapshot was refused at its summary
// row, after the first snapshot's rose had been written into OUT; '# n_particles: 1e300' passed the integer test
// and ended in "refusing to write .../fabric_summary.csv: column 'Z' row 0 is not finite", exit 1). Expected: exit
// 2 naming the file and the field, no OUT, for both; the good snapshot alone writes fabric_summary.csv.
TEST(CalibrateCli, FabricChecksEverySnapshotsHeaderNumbersBeforeWritingAnything) {
  const fs::path dir = scratch("headers");
  const fs::path in = campaign(dir);
  const std::string good = (in / "shear_p100_0.contacts.csv").string();
  struct Case {
    std::string header, field, part;
  };
  for (const Case& c : {Case{"# n_particles: 20\n# sigma_1: nan\n", "sigma_1", "'nan' is not a finite number"},
                        Case{"# n_particles: 1e300\n", "n_particles", "must be a positive integer, at most 1e9 (got 1e+300)"}}) {
    const fs::path bad = dir / ("bad_" + c.field + ".contacts.csv");
    {
      std::ofstream o(bad);
      o << c.header << "id_i,id_j,alpha_deg,branch_length,f_n,f_t,sliding\n";
      for (int k = 0; k < 12; ++k) o << k << "," << k + 1 << "," << 10 * k << ",0.007,1.5,0.1,0\n";
    }
    const fs::path out = dir / ("out_" + c.field);
    std::string log;
    EXPECT_EQ(calibrate("fabric '" + good + "' '" + bad.string() + "' --out '" + out.string() + "'", dir, &log), 2) << log;
    EXPECT_NE(log.find(bad.string() + ": field '" + c.field + "': " + c.part), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(out)) << c.field;
  }
  std::string log;
  ASSERT_EQ(calibrate("fabric '" + good + "' --out '" + (dir / "ok").string() + "'", dir, &log), 0) << log;
  EXPECT_TRUE(fs::exists(dir / "ok" / "fabric_summary.csv"));
  fs::remove_all(dir);
}

TEST(CalibrateCli, ValidateWarnsWhenPhiCsAllowsNoCriticalState) {
  const fs::path dir = scratch("phi");
  nlohmann::json j;
  {
    std::ifstream in(std::string(MICROPLAST_SOURCE_DIR) + "/calibration/data/default_calibration.json");
    j = nlohmann::json::parse(in);
  }
  auto validate = [&](double phi, const std::string& flow_rule, std::string* log) {
    nlohmann::json k = j;
    k["microstructural"]["phi_cs_deg"]["value"] = phi;
    k["microstructural"]["flow_rule"] = flow_rule;
    const fs::path f = dir / "phi.json";
    std::ofstream(f) << k.dump(1);
    return calibrate("validate '" + f.string() + "'", dir, log);
  };
  const std::string warning = "warning: " + (dir / "phi.json").string() +
                              ": field 'microstructural.phi_cs_deg': value 25 deg is not below 19.4712 deg, the largest "
                              "phi_cs for which the stress_dilatancy flow rule has a critical state";
  std::string log;
  ASSERT_EQ(validate(25.0, "stress_dilatancy", &log), 0) << log;
  EXPECT_NE(log.find(warning), std::string::npos) << log;
  EXPECT_NE(log.find("valid calibration file"), std::string::npos) << log;
  ASSERT_EQ(validate(19.47, "stress_dilatancy", &log), 0) << log;
  EXPECT_EQ(log.find("warning"), std::string::npos) << log;
  // asin(1/3) in degrees is 19.47122063449069...; 19.4712206344907 is above it, and where 6 digits
  // read the same both numbers are printed with 17
  ASSERT_EQ(validate(19.4712206344907, "stress_dilatancy", &log), 0) << log;
  EXPECT_NE(log.find("field 'microstructural.phi_cs_deg': value 19.47122063449069"), std::string::npos) << log;
  EXPECT_NE(log.find("deg is not below 19.47122063449069"), std::string::npos) << log;
  ASSERT_EQ(validate(25.0, "associated", &log), 0) << log;
  EXPECT_EQ(log.find("warning"), std::string::npos) << log;
  ASSERT_EQ(calibrate("validate '" + std::string(MICROPLAST_SOURCE_DIR) + "/calibration/data/default_calibration.json'", dir, &log), 0)
      << log;
  EXPECT_EQ(log.find("warning"), std::string::npos) << log;
  fs::remove_all(dir);
}

// `run` warns for the file it wrote as `validate` does (session 31's audit: run wrote a phi_cs above
// the critical-state limit without a word). A synthetic campaign (1000 disks, seed 2) whose contact
// tangential forces have the other sign and are 4 times larger (f_at = -0.6 instead of 0.15; the
// force inclination enters phi_c of eq. 2) gives, measured, phi_cs = 1.08 delta = 24.7457 deg (delta
// 22.91 deg over 21 sheared snapshots, the fit's main route), above asin(1/3) = 19.4712 deg.
// Expected: exit 0, and the output holds exactly the line validate prints for that file, "warning:
// OUT/calibration.json: field 'microstructural.phi_cs_deg': value <phi_cs, 6 digits> deg is not below
// 19.4712 deg, ..." (validate of that file prints the same line); the default campaign (f_at 0.15,
// phi_cs 3.1057 deg, measured) gives no such warning. phi_cs to 1e-4 deg of the measured values.
TEST(CalibrateCli, RunWarnsWhenTheFittedPhiCsAllowsNoCriticalState) {
  const fs::path dir = scratch("runphi");
  for (const double f_at : {-0.6, 0.15}) {
    microplast::analysis::SyntheticCampaign spec;
    spec.n_particles = 1000;
    spec.f_at = f_at;
    const fs::path in = dir / "in", out = dir / "out";
    fs::remove_all(in);
    fs::remove_all(out);
    microplast::analysis::write_synthetic_campaign(spec, in, 2);
    std::string log;
    ASSERT_EQ(calibrate("run --manifest '" + (in / "manifest.json").string() + "' --out '" + out.string() + "' --no-figures --quiet",
                        dir, &log),
              0)
        << log;
    nlohmann::json c;
    {
      std::ifstream f(out / "calibration.json");
      c = nlohmann::json::parse(f);
    }
    const double phi = c["microstructural"]["phi_cs_deg"]["value"].get<double>();
    const std::string line = "warning: " + (out / "calibration.json").string() +
                             ": field 'microstructural.phi_cs_deg': value " + microplast::format_g(phi) +
                             " deg is not below 19.4712 deg, the largest phi_cs for which the stress_dilatancy "
                             "flow rule has a critical state";
    if (f_at != 0.15) {
      EXPECT_NEAR(phi, 24.7457, 1e-4) << log;  // measured, the route 1.08 delta
      EXPECT_GT(phi, 19.4712206344907) << log;
      EXPECT_NE(log.find(line), std::string::npos) << log;
      std::string vlog;
      ASSERT_EQ(calibrate("validate '" + (out / "calibration.json").string() + "'", dir, &vlog), 0) << vlog;
      EXPECT_NE(vlog.find(line), std::string::npos) << vlog;  // the same line
    } else {
      EXPECT_NEAR(phi, 3.1057, 1e-4) << log;
      EXPECT_EQ(log.find("phi_cs_deg"), std::string::npos) << log;
    }
  }
  fs::remove_all(dir);
}
