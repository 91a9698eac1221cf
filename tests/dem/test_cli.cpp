// microplast-dem and microplast-dem-bench as a user runs them (issue 3: "bad scenario files ...
// are rejected with messages that name the field"; the README's bench contract).
// Expected:
//  - the bench on a 500-disk packing exits 0 and prints ns_per_particle_step=<v> as its last
//    line, v > 0 and finite, and the same state checksum on 1 and 2 threads (between walls the
//    2-thread step is the 1-thread step to the last bit, docs/dem.md);
//  - a packing line that is not "x y r", and --lockstep without --independent, exit with 2 and
//    a message naming the file (or "command line") and the field;
//  - a scenario field out of range exits with 2, names the file, the field and the allowed
//    range, and creates no output directory; so do --n-particles, --seed and
//    --stop-after-steps out of the scenario fields' ranges;
//  - --resume refuses, with exit 2 and the checkpoint named, a checkpoint written before
//    material.density was edited and one cut to half its length.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "dem_test_support.hpp"

namespace {
using microplast::dem::test::fresh_tmpdir;
const std::string dem_exe = MICROPLAST_DEM_EXE;
const std::string bench_exe = MICROPLAST_DEM_BENCH_EXE;
const std::string data = MICROPLAST_DEM_TEST_DATA;

// this test's own empty folder (fresh_tmpdir: unique to the test and the process)
std::filesystem::path test_dir() {
  return fresh_tmpdir("cli", ::testing::UnitTest::GetInstance()->current_test_info()->name());
}

struct Outcome {
  int code = -1;
  std::string out, err;
};
Outcome run(const std::string& exe, const std::string& args, const std::filesystem::path& dir) {
  const std::string out = (dir / "stdout.txt").string(), err = (dir / "stderr.txt").string();
  const int rc = std::system((exe + " " + args + " > " + out + " 2> " + err).c_str());
  auto slurp = [](const std::string& f) {
    std::ifstream in(f);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(out), slurp(err)};
}
std::string last_line(const std::string& s) {
  std::string line, last;
  std::istringstream in(s);
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}
std::string value_of(const std::string& s, const std::string& key) {  // "key=value" anywhere in s
  const auto at = s.find(key + "=");
  if (at == std::string::npos) return "";
  const auto b = at + key.size() + 1;
  return s.substr(b, s.find_first_of(" \n", b) - b);
}
}  // namespace

TEST(DemCli, BenchPrintsNsPerParticleStepLastAndTheSameChecksumOnOneAndTwoThreads) {
  const std::filesystem::path dir = test_dir();
  const std::string packing = data + "/packing_500_50kPa.txt";
  const Outcome one = run(bench_exe, packing + " 60 --warmup 20 --threads 1", dir);
  const Outcome two = run(bench_exe, packing + " 60 --warmup 20 --threads 2", dir);
  std::filesystem::remove_all(dir);
  ASSERT_EQ(one.code, 0) << one.err;
  ASSERT_EQ(two.code, 0) << two.err;
  for (const Outcome* r : {&one, &two}) {
    const std::string last = last_line(r->out);
    ASSERT_EQ(last.rfind("ns_per_particle_step=", 0), 0u) << last;
    const double v = std::stod(last.substr(std::string("ns_per_particle_step=").size()));
    EXPECT_TRUE(std::isfinite(v) && v > 0) << last;
  }
  const std::string c1 = value_of(one.out, "checksum"), c2 = value_of(two.out, "checksum");
  ASSERT_EQ(c1.size(), 16u) << one.out;
  EXPECT_EQ(c1, c2);
}

TEST(DemCli, BenchRejectsAMalformedPackingLineWithExitCode2NamingTheFileAndTheLine) {
  const std::filesystem::path dir = test_dir();
  const std::string packing = (dir / "packing.txt").string();
  {
    std::ofstream f(packing);
    f << "# box 0 1 0 1\n0.25 0.25 0.005\n0.5 0.5 abc\n";
  }
  const Outcome r = run(bench_exe, packing + " 10", dir);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(packing), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("field 'line 3'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'x y r'"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("ns_per_particle_step="), std::string::npos) << r.out;
}

TEST(DemCli, BenchRejectsLockstepWithoutIndependentCopiesWithExitCode2) {
  const std::filesystem::path dir = test_dir();
  const Outcome r = run(bench_exe, data + "/packing_500_50kPa.txt 10 --lockstep", dir);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("command line: field '--lockstep'"), std::string::npos) << r.err;
}

TEST(DemCli, SimulatorRejectsAnOutOfRangeScenarioFieldAndWritesNothing) {
  const std::filesystem::path dir = test_dir();
  const std::string scenario = (dir / "scenario.json").string(), out = (dir / "out").string();
  {
    std::ofstream f(scenario);
    f << R"({"specimen": {"n_particles": 0}})";
  }
  const Outcome r = run(dem_exe, "--scenario " + scenario + " --output " + out + " --no-progress", dir);
  const bool wrote_output = std::filesystem::exists(out);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(scenario), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("field 'specimen.n_particles'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("[2, 2000000]"), std::string::npos) << r.err;
  EXPECT_FALSE(wrote_output);
}

TEST(DemCli, CommandLineSpecimenOptionsHaveTheScenarioFieldsRangesAndWriteNothing) {
  // --n-particles, --seed and --stop-after-steps override a scenario after it is read, so the
  // program checks them itself: the ranges of specimen.n_particles [2, 2000000] and specimen.seed
  // [0, 2^62], and a stop after at least one step. Expected: exit 2, "command line", the option
  // and its range named, no output directory.
  const std::filesystem::path dir = test_dir();
  const std::string out = (dir / "out").string(), scenario = (dir / "scenario.json").string();
  {
    std::ofstream f(scenario);  // valid: the options are checked after it is read
    f << R"({"specimen": {"n_particles": 50}, "stages": [{"type": "isotropic", "name": "h", "p": 5e3}]})";
  }
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--n-particles 3000000", "field '--n-particles': allowed range [2, 2000000]"},
      {"--seed -1", "field '--seed': allowed range [0, 2^62]"},
      {"--stop-after-steps 0", "field '--stop-after-steps': allowed range [1, inf)"}};
  for (const auto& [option, message] : cases) {
    const Outcome r = run(dem_exe, "--scenario " + scenario + " --output " + out + " --no-progress " + option, dir);
    EXPECT_EQ(r.code, 2) << option << ": " << r.err;
    EXPECT_NE(r.err.find("command line: " + message), std::string::npos) << option << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << option;
  }
  std::filesystem::remove_all(dir);
}

TEST(DemCli, ResumeRefusesACheckpointOfAnotherMaterialAndATruncatedOneNamingTheFile) {
  // A 50-disk run stopped after 200 steps leaves <output>/<name>.checkpoint. Expected, each with
  // exit 2 and the checkpoint's path in the message: --resume after material.density was edited
  // is refused as "a different scenario" (before session 24 the signature held only k_n, eta_n,
  // the friction and the servo gain, and the run resumed with the checkpoint's density in the
  // disks and the new one in the servo); the same checkpoint cut to half its length is refused as
  // truncated (before: "checkpoint: truncated file" without the file, exit 1).
  const std::filesystem::path dir = test_dir();
  const std::string out = (dir / "out").string();
  auto scenario = [&](double density) {
    const std::string f = (dir / ("scenario_" + std::to_string(int(density)) + ".json")).string();
    std::ofstream(f) << R"({"name": "ck", "specimen": {"n_particles": 50}, "material": {"density": )" << density
                     << R"(}, "stages": [{"type": "isotropic", "name": "h", "p": 5e3}]})";
    return f;
  };
  const std::string base = scenario(2700), edited = scenario(2600);
  const std::string common = " --output " + out + " --no-progress --no-vtu --no-figures";
  const Outcome first = run(dem_exe, "--scenario " + base + common + " --stop-after-steps 200", dir);
  ASSERT_EQ(first.code, 0) << first.err;
  const std::filesystem::path checkpoint = std::filesystem::path(out) / "ck.checkpoint";
  ASSERT_TRUE(std::filesystem::exists(checkpoint));
  const Outcome other = run(dem_exe, "--scenario " + edited + common + " --resume --stop-after-steps 10", dir);
  EXPECT_EQ(other.code, 2) << other.err;
  EXPECT_NE(other.err.find(checkpoint.string()), std::string::npos) << other.err;
  EXPECT_NE(other.err.find("different scenario"), std::string::npos) << other.err;
  std::filesystem::resize_file(checkpoint, std::filesystem::file_size(checkpoint) / 2);
  const Outcome cut = run(dem_exe, "--scenario " + base + common + " --resume --stop-after-steps 10", dir);
  EXPECT_EQ(cut.code, 2) << cut.err;
  EXPECT_NE(cut.err.find(checkpoint.string()), std::string::npos) << cut.err;
  EXPECT_NE(cut.err.find("truncated"), std::string::npos) << cut.err;
  std::filesystem::remove_all(dir);
}

TEST(DemCli, BenchRejectsCoincidentCentresAndAWallsDiskOutsideItsBoxNamingTheLines) {
  // Expected: exit 2; two disks at the same centre name the later line and the earlier one (before
  // session 24 the force law divided by their zero distance, and the run died with NaN at its
  // first output); with '# boundary walls', a centre outside '# box' names its line.
  const std::filesystem::path dir = test_dir();
  const std::string twin = (dir / "twin.txt").string(), outside = (dir / "outside.txt").string();
  std::ofstream(twin) << "# box 0 1 0 1\n# boundary walls\n0.25 0.25 0.005\n0.5 0.5 0.005\n0.25 0.25 0.0045\n";
  std::ofstream(outside) << "# box 0 1 0 1\n# boundary walls\n0.25 0.25 0.005\n1.5 0.5 0.005\n";
  const Outcome a = run(bench_exe, twin + " 10", dir);
  const Outcome b = run(bench_exe, outside + " 10", dir);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(a.code, 2) << a.err;
  EXPECT_NE(a.err.find(twin + ": field 'line 5': a disk at the same centre as line 3"), std::string::npos) << a.err;
  EXPECT_EQ(b.code, 2) << b.err;
  EXPECT_NE(b.err.find(outside + ": field 'line 4': the centre lies outside"), std::string::npos) << b.err;
}
