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
//    material.density was edited and one cut to half its length;
//  - a non-finite number in a time-series row or in the state stops the run (exit 1) naming the
//    step and the number, and the last checkpoint and time series stay as they were;
//  - --redraw refuses a snapshot's '# box:' comment that does not parse (exit 2, file and line);
//  - a specimen that cannot be generated names the scenario file and the specimen field;
//  - the bench refuses a packing with two disks closer than half their radii (exit 2, both lines).
//  - a command line CLI11 cannot parse exits 2 in both programs (CLI11's message; --help 0); an
//    --output or output.directory that is an existing file exits 2 naming the option or field.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "dem_test_support.hpp"
#include "microplast/support/csv.hpp"
#include "microplast/support/plot.hpp"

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

TEST(DemCli, AnEmptyArgumentIsRefusedNamingTheOptionAndWritesNothing) {
  // Since session 38 (a fuzz of the command lines): CLI11 takes an empty value ("--seed ''", or "--seed "$SEED""
  // in a script where SEED is unset) as the option's default without a word: the run went on with the preset's
  // seed, one thread, the scenario's boundary. Expected for microplast-dem (--seed, --threads, --boundary) and
  // microplast-dem-bench (--threads): exit 2, "<option>: an empty value; give a value or leave the option out",
  // no output directory; a positional empty argument is named by its position.
  const std::filesystem::path dir = test_dir();
  const std::string out = (dir / "out").string();
  for (const std::string option : {"--seed", "--threads", "--boundary"}) {
    const Outcome r = run(dem_exe, "--preset demo --output " + out + " --no-progress " + option + " ''", dir);
    EXPECT_EQ(r.code, 2) << option << ": " << r.err;
    EXPECT_NE(r.err.find(option + ": an empty value; give a value or leave the option out"), std::string::npos)
        << option << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << option;
  }
  const Outcome b = run(bench_exe, data + "/packing_500_50kPa.txt 2 --warmup 1 --threads ''", dir);
  EXPECT_EQ(b.code, 2) << b.err;
  EXPECT_NE(b.err.find("--threads: an empty value"), std::string::npos) << b.err;
  const Outcome p = run(bench_exe, "'' 2", dir);
  EXPECT_EQ(p.code, 2) << p.err;
  EXPECT_NE(p.err.find("argument 1: an empty value"), std::string::npos) << p.err;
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

namespace {
std::string bytes_of(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
std::vector<std::string> names_in(const std::filesystem::path& dir) {
  std::vector<std::string> n;
  for (const auto& e : std::filesystem::directory_iterator(dir)) n.push_back(e.path().filename().string());
  std::sort(n.begin(), n.end());
  return n;
}
// offset of the first 8 bytes equal to `v` at or after `from` (npos if none)
std::size_t find_double(const std::string& b, double v, std::size_t from) {
  const std::string pat(reinterpret_cast<const char*>(&v), sizeof v);
  return b.find(pat, from);
}
// An isotropic 50 kPa hold of the 500-disk test packing (walls) named `name`, run for 200 steps
// with a checkpoint: its output folder, checkpoint and time series, and the options of the run.
struct HoldCheckpoint {
  std::filesystem::path out, ck, ts;
  std::string common;
};
void hold_checkpoint_after_200_steps(const std::filesystem::path& dir, const std::string& name, HoldCheckpoint& h) {
  const std::string scenario = (dir / (name + ".json")).string();
  h.out = dir / "out";
  h.ck = h.out / (name + ".checkpoint");
  h.ts = h.out / (name + ".timeseries.csv");
  std::ofstream(scenario) << R"({"name": ")" << name << R"(", "specimen": {"packing": ")" << data
                          << R"(/packing_500_50kPa.txt"}, "stages": [{"type": "isotropic", "name": "h", "p": 5e4, "output_interval": 100}]})";
  h.common = "--scenario " + scenario + " --output " + h.out.string() + " --no-progress --no-vtu --no-figures";
  const Outcome first = run(dem_exe, h.common + " --stop-after-steps 200", dir);
  ASSERT_EQ(first.code, 0) << first.err;
}
}  // namespace

TEST(DemCli, NonFiniteStateIsNeverCheckpointedAndTheLastCheckpointIsKept) {
  // A run on the 500-disk test packing (walls, box height L = yhi - ylo) stops after 200 steps
  // with a checkpoint. NaN is then written into two numbers of that checkpoint's runner state (the
  // state after the 16-byte head and the scenario signature; found by value): (a) the strain
  // reference h_ref (= L), which makes the next time-series row's eps_1 NaN, and (b) the next
  // shear snapshot strain next_snapshot (= 0.01, unused in an isotropic hold), which no row shows
  // and only the full state check before a checkpoint finds. A --resume to step 400 must then, for
  // (a) at the row of step 300 and for (b) at the checkpoint of step 400, exit non-zero naming the
  // step and the non-finite number, and leave the checkpoint (the crafted one) and the time series
  // byte for byte as they were, with no other file in the output directory. (Before: the checkpoint
  // was written before the time series refused the NaN, so (b) was saved as a valid checkpoint.)
  // The NaN is injected through the checkpoint because no scenario input makes the stepping blow
  // up: dt, the material and the packing are all range-checked before the run.
  const std::filesystem::path dir = test_dir();
  const std::string packing = data + "/packing_500_50kPa.txt";
  double ylo = 0, yhi = 0;
  {
    std::ifstream in(packing);
    std::string line;
    while (std::getline(in, line))
      if (line.rfind("# box ", 0) == 0) {
        std::istringstream b(line.substr(6));
        double xlo, xhi;
        b >> xlo >> xhi >> ylo >> yhi;
      }
  }
  const double height = yhi - ylo;
  ASSERT_GT(height, 0.0);
  HoldCheckpoint h;
  ASSERT_NO_FATAL_FAILURE(hold_checkpoint_after_200_steps(dir, "nf", h));
  const std::filesystem::path &out = h.out, &ck = h.ck, &ts = h.ts;
  const std::string& common = h.common;
  const std::string good = bytes_of(ck), series = bytes_of(ts);
  ASSERT_GT(good.size(), 16u);
  std::uint64_t sig = 0;
  std::memcpy(&sig, good.data() + 8, sizeof sig);
  const std::size_t state = 16 + sig;
  struct Case {
    double value;
    std::string step, what, before;
  };
  const std::vector<Case> cases = {
      {height, "step 300 (stage 1/1 'h')", "the time-series column 'eps_1' (nan) is not finite", "its time-series row"},
      {0.01, "step 400 (stage 1/1 'h')", "the runner's next_snapshot (nan) is not finite", "the checkpoint"}};
  for (const auto& c : cases) {
    const std::size_t at = find_double(good, c.value, state);
    ASSERT_LT(at, state + 256) << "the runner state no longer holds " << c.value << " near its start";
    std::string bad = good;
    const double nan = std::nan("");
    std::memcpy(bad.data() + at, &nan, sizeof nan);
    std::ofstream(ck, std::ios::binary | std::ios::trunc) << bad;
    const auto files = names_in(out);
    const Outcome r = run(dem_exe, common + " --resume --stop-after-steps 400", dir);
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find(c.step + ": " + c.what + "; the run stops before writing " + c.before), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("the checkpoint " + ck.string() + " of step 200 is kept"), std::string::npos) << r.err;
    EXPECT_TRUE(bytes_of(ck) == bad) << c.what;  // not overwritten
    EXPECT_TRUE(bytes_of(ts) == series) << c.what;
    EXPECT_EQ(names_in(out), files) << c.what;  // no temporary or other file left
  }
  std::filesystem::remove_all(dir);
}

TEST(DemCli, ResumeRefusesACheckpointWithANonFiniteRowNamingTheFileAndWritesNothing) {
  // A checkpoint is written only after its state passed the finiteness check, so a NaN in one
  // comes from a damaged file (or a binary before session 25). Expected: the 500-disk hold of the
  // test above stops after 200 steps; NaN written over the first time-series row's p in the
  // checkpoint (found by value: the CSV's 17 digits give the same double) makes --resume exit 2
  // naming the checkpoint file, "time-series row 1" and "not finite", before any step, and the
  // checkpoint and the time series stay as they were.
  const std::filesystem::path dir = test_dir();
  HoldCheckpoint h;
  ASSERT_NO_FATAL_FAILURE(hold_checkpoint_after_200_steps(dir, "nfr", h));
  const std::filesystem::path &ck = h.ck, &ts = h.ts;
  const std::string& common = h.common;
  const microplast::CsvTable series = microplast::CsvTable::read(ts);
  ASSERT_GE(series.n_rows(), 1u);
  const double p_row1 = series.at(0, "p");
  ASSERT_GT(p_row1, 0.0);
  const std::string good = bytes_of(ck), series_bytes = bytes_of(ts);
  std::uint64_t sig = 0;
  std::memcpy(&sig, good.data() + 8, sizeof sig);
  const std::size_t at = find_double(good, p_row1, 16 + sig);
  ASSERT_NE(at, std::string::npos) << "the checkpoint does not hold row 1's p";
  std::string bad = good;
  const double nan = std::nan("");
  std::memcpy(bad.data() + at, &nan, sizeof nan);
  std::ofstream(ck, std::ios::binary | std::ios::trunc) << bad;
  const Outcome r = run(dem_exe, common + " --resume --stop-after-steps 400", dir);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(ck.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("time-series row 1 (nan) is not finite"), std::string::npos) << r.err;
  EXPECT_TRUE(bytes_of(ck) == bad);
  EXPECT_TRUE(bytes_of(ts) == series_bytes);
  std::filesystem::remove_all(dir);
}

TEST(DemCli, RedrawRefusesAnUnparsableBoxCommentNamingTheFileAndLineAndDrawsNothing) {
  // --redraw reads "# box: xlo xhi ylo yhi" from each snapshot's contacts file. Expected: a box
  // that does not parse (or is not xhi > xlo, yhi > ylo) exits 2 naming the contacts file and the
  // line, before any picture is drawn (also the snapshot with a good box: no PNG at all); a
  // --redraw path that is not a directory exits 2 naming the option; a contacts file without the
  // box line exits 2 naming it and the field 'box'.
  const std::filesystem::path dir = test_dir(), snaps = dir / "snaps";
  std::filesystem::create_directories(snaps);
  std::ofstream(snaps / "a.forcechain.csv") << "x0,y0,dx,dy,f_n,width\n0.1,0.1,0.01,0,1,1\n";
  std::ofstream(snaps / "a.contacts.csv") << "# step: 10\n# box: 0 1 0 1\nid_i,id_j\n";
  std::ofstream(snaps / "b.forcechain.csv") << "x0,y0,dx,dy,f_n,width\n0.1,0.1,0.01,0,1,1\n";
  std::ofstream(snaps / "b.contacts.csv") << "# step: 10\n# box: 0 1 zero 1\nid_i,id_j\n";
  std::ofstream(snaps / "c.forcechain.csv") << "x0,y0,dx,dy,f_n,width\n0.1,0.1,0.01,0,1,1\n";
  std::ofstream(snaps / "c.contacts.csv") << "# step: 10\n# label: end\n# box: 0 1 1 0\nid_i,id_j\n";
  const std::string b = (snaps / "b.contacts.csv").string(), c = (snaps / "c.contacts.csv").string();
  const Outcome r1 = run(dem_exe, "--redraw " + snaps.string(), dir);
  std::filesystem::remove(b);
  std::filesystem::remove(snaps / "b.forcechain.csv");
  const Outcome r2 = run(dem_exe, "--redraw " + snaps.string(), dir);
  const Outcome r3 = run(dem_exe, "--redraw " + (dir / "missing").string(), dir);
  // a contacts file with no '# box:' line at all (session 25: it was skipped without a word)
  std::filesystem::remove(c);
  std::ofstream(c) << "# step: 10\nid_i,id_j\n";
  const Outcome r4 = run(dem_exe, "--redraw " + snaps.string(), dir);
  int pngs = 0;
  for (const auto& e : std::filesystem::directory_iterator(snaps)) pngs += e.path().extension() == ".png";
  // the positive control: with gnuplot, the good snapshot alone is drawn (so "no PNG" above means
  // the refusal, not a machine that cannot draw)
  bool control_drawn = false;
  const bool can_draw = microplast::gnuplot_available();
  if (can_draw) {
    std::filesystem::remove(c);
    std::filesystem::remove(snaps / "c.forcechain.csv");
    const Outcome r5 = run(dem_exe, "--redraw " + snaps.string(), dir);
    EXPECT_EQ(r5.code, 0) << r5.err;
    control_drawn = std::filesystem::exists(snaps / "a.forcechain.png");
  }
  std::filesystem::remove_all(dir);
  EXPECT_EQ(r1.code, 2) << r1.err;
  const bool one_of = r1.err.find(b + ": field 'box (line 2)': expected '# box: xlo xhi ylo yhi'") != std::string::npos ||
                      r1.err.find(c + ": field 'box (line 3)'") != std::string::npos;  // (directory order)
  EXPECT_TRUE(one_of) << r1.err;
  EXPECT_EQ(r2.code, 2) << r2.err;
  EXPECT_NE(r2.err.find(c + ": field 'box (line 3)': expected '# box: xlo xhi ylo yhi' (four finite numbers, "
                            "xhi > xlo, yhi > ylo), got '0 1 1 0'"), std::string::npos) << r2.err;
  EXPECT_EQ(r3.code, 2) << r3.err;
  EXPECT_NE(r3.err.find("command line: field '--redraw'"), std::string::npos) << r3.err;
  EXPECT_EQ(r4.code, 2) << r4.err;
  EXPECT_NE(r4.err.find(c + ": field 'box': no '# box: xlo xhi ylo yhi' comment"), std::string::npos) << r4.err;
  EXPECT_EQ(pngs, 0);
  if (can_draw) {
    EXPECT_TRUE(control_drawn);
  }
}

TEST(DemCli, SpecimenGenerationFailureNamesTheScenarioFileAndFieldAndWritesNothing) {
  // 4 equal disks at generation solid fraction 0.5 (the field's upper bound) do not fit by random
  // sequential placement. Expected: exit 2, the scenario file and the field
  // 'specimen.generation_solid_fraction' named (before: file "specimen", field "solid_fraction"),
  // and no output directory.
  const std::filesystem::path dir = test_dir();
  const std::string scenario = (dir / "gen.json").string(), out = (dir / "out").string();
  std::ofstream(scenario) << R"({"name": "g", "specimen": {"n_particles": 4, "d_small": 0.005, "d_large": 0.005,)"
                          << R"( "generation_solid_fraction": 0.5, "seed": 2},)"
                          << R"( "stages": [{"type": "isotropic", "name": "h", "p": 5e3}]})";
  const Outcome r = run(dem_exe, "--scenario " + scenario + " --output " + out + " --no-progress", dir);
  const bool wrote = std::filesystem::exists(out);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(scenario + ": field 'specimen.generation_solid_fraction': random placement of disk"),
            std::string::npos) << r.err;
  EXPECT_NE(r.err.find("use a lower specimen.generation_solid_fraction"), std::string::npos) << r.err;
  EXPECT_FALSE(wrote);
}

TEST(DemCli, BenchRejectsDisksOverlappingByMoreThanHalfNamingBothLinesAndTheDistance) {
  // Expected: exit 2 and the later line named, with the earlier line and the centre distance, for
  // two 5 mm disks 2 mm apart (an overlap of 60 % of a diameter; before, they were accepted and thrown
  // apart at 239 m/s in the first step at 1e-9 m), also when the pair straddles the edge of a
  // periodic cell (1 mm from either side of a unit box).
  const std::filesystem::path dir = test_dir();
  const std::string walls = (dir / "walls.txt").string(), periodic = (dir / "periodic.txt").string();
  std::ofstream(walls) << "# box 0 1 0 1\n# boundary walls\n0.25 0.25 0.0025\n0.5 0.5 0.0025\n0.252 0.25 0.0025\n";
  std::ofstream(periodic) << "# box 0 1 0 1\n# boundary periodic\n0.001 0.5 0.0025\n0.5 0.5 0.0025\n0.999 0.5 0.0025\n";
  const Outcome a = run(bench_exe, walls + " 10", dir);
  const Outcome b = run(bench_exe, periodic + " 10", dir);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(a.code, 2) << a.err;
  EXPECT_NE(a.err.find(walls + ": field 'line 5': the disk overlaps the disk of line 3 by more than half: centre "
                               "distance 0.002 m < (r_i + r_j)/2 = 0.0025 m"), std::string::npos) << a.err;
  EXPECT_EQ(b.code, 2) << b.err;
  EXPECT_NE(b.err.find(periodic + ": field 'line 5': the disk overlaps the disk of line 3 (across the periodic "
                                  "boundary) by more than half: centre distance 0.002 m"), std::string::npos) << b.err;
  EXPECT_EQ(a.out.find("ns_per_particle_step="), std::string::npos);
  EXPECT_EQ(b.out.find("ns_per_particle_step="), std::string::npos);
}

TEST(DemCli, APackingLineWithAFourthValueIsRefusedNamingTheFileAndTheLine) {
  // docs/dem.md: "A line that is not `x y r` ... is an input error". Expected: a line "x y r 7"
  // (or an "id x y r" / "x y z r" file) exits 2 in both programs, naming the file, the line and
  // the stray value, and microplast-dem creates no output directory (until session 26 the fourth
  // value was dropped and the run was byte-identical to the three-column file's); commas still
  // separate like blanks, so "x,y,r" reads and "x,y,r,7" is refused the same way; a trailing
  // "# ..." after r is a comment and reads.
  const std::filesystem::path dir = test_dir();
  const std::string four = (dir / "four.txt").string(), commas = (dir / "commas.txt").string(),
                    commas4 = (dir / "commas4.txt").string(), out = (dir / "out").string(),
                    scenario = (dir / "four.json").string();
  std::ofstream(four) << "# box 0 1 0 1\n# boundary walls\n0.25 0.25 0.005\n0.5 0.5 0.005 7\n";
  std::ofstream(commas) << "# box 0 1 0 1\n# boundary walls\n0.25,0.25,0.005\n0.5, 0.5, 0.005  # a trailing comment\n";
  std::ofstream(commas4) << "# box 0 1 0 1\n0.25,0.25,0.005\n0.5,0.5,0.005,7\n";
  std::ofstream(scenario) << R"({"name": "f", "specimen": {"packing": "four.txt"}, "stages": [{"type": "isotropic", "name": "h", "p": 5e3}]})";
  const Outcome dem = run(dem_exe, "--scenario " + scenario + " --output " + out + " --no-progress --no-vtu --no-figures", dir);
  const bool wrote = std::filesystem::exists(out);
  const Outcome bench = run(bench_exe, four + " 10", dir);
  const Outcome bench_commas = run(bench_exe, commas + " 10", dir);
  const Outcome bench_commas4 = run(bench_exe, commas4 + " 10", dir);
  std::filesystem::remove_all(dir);
  const std::string expected = ": field 'line 4': expected 'x y r' (metres, r > 0), got '0.5 0.5 0.005 7': a value after r "
                               "('7'); a packing line holds exactly three numbers";
  EXPECT_EQ(dem.code, 2) << dem.err;
  EXPECT_EQ(dem.err, "microplast-dem: input error: " + (dir / "four.txt").string() + expected + "\n");
  EXPECT_FALSE(wrote);
  EXPECT_EQ(bench.code, 2) << bench.err;
  EXPECT_NE(bench.err.find(four + expected), std::string::npos) << bench.err;
  EXPECT_EQ(bench_commas.code, 0) << bench_commas.err;
  EXPECT_EQ(bench_commas4.code, 2) << bench_commas4.err;
  EXPECT_NE(bench_commas4.err.find(commas4 + ": field 'line 3': expected 'x y r' (metres, r > 0), got '0.5,0.5,0.005,7': "
                                              "a value after r ('7')"),
            std::string::npos)
      << bench_commas4.err;
}

TEST(DemCli, PresetSpecimenOverridesAreRefusedAsCommandLineOptions) {
  // --n-particles and --seed with --preset are checked as command-line options, as with
  // --scenario (docs/dem.md). Expected: exit 2 and exactly "command line: field '--n-particles':
  // allowed range [2, 2000000]" (until session 26 a preset put them into its JSON and the message
  // read "preset isotropic: field 'specimen.n_particles': ..."), the same for --seed, and no output.
  const std::filesystem::path dir = test_dir();
  const std::string out = (dir / "out").string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--n-particles 1", "command line: field '--n-particles': allowed range [2, 2000000]"},
      {"--n-particles 3000000", "command line: field '--n-particles': allowed range [2, 2000000]"},
      {"--seed -1", "command line: field '--seed': allowed range [0, 2^62]"}};
  for (const std::string preset : {"isotropic", "shear_p50"})
    for (const auto& [option, message] : cases) {
      const Outcome r = run(dem_exe, "--preset " + preset + " --output " + out + " --no-progress " + option, dir);
      EXPECT_EQ(r.code, 2) << preset << " " << option << ": " << r.err;
      EXPECT_EQ(r.err, "microplast-dem: input error: " + message + "\n") << preset << " " << option;
      EXPECT_FALSE(std::filesystem::exists(out)) << preset << " " << option;
    }
  std::filesystem::remove_all(dir);
}

TEST(DemCli, ResumeRefusalNamesTheFirstPartOfTheScenarioThatDiffers) {
  // A 50-disk run stopped after 100 steps leaves a checkpoint; --resume with a scenario edited in
  // one place must exit 2 naming the checkpoint and that place with both values, as the scenario
  // file names the field (until session 26: "name, specimen, numerics, material or stages differ").
  const std::filesystem::path dir = test_dir();
  const std::string out = (dir / "out").string();
  auto scenario = [&](const std::string& tag, const std::string& specimen, const std::string& material,
                      const std::string& stages) {
    const std::string f = (dir / ("s_" + tag + ".json")).string();
    std::ofstream(f) << R"({"name": "ck", "specimen": {"n_particles": )" << specimen << R"(}, "material": {)" << material
                     << R"(}, "stages": [)" << stages << "]}";
    return f;
  };
  const std::string hold = R"({"type": "isotropic", "name": "h", "p": 5e3})";
  const std::string base = scenario("base", "50", R"("density": 2700)", hold);
  const std::string common = " --output " + out + " --no-progress --no-vtu --no-figures";
  const Outcome first = run(dem_exe, "--scenario " + base + common + " --stop-after-steps 100", dir);
  ASSERT_EQ(first.code, 0) << first.err;
  const std::string ck = (std::filesystem::path(out) / "ck.checkpoint").string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {scenario("np", "60", R"("density": 2700)", hold), "specimen.n_particles: checkpoint 50, scenario 60"},
      {scenario("rho", "50", R"("density": 2600)", hold), "material.density: checkpoint 2700, scenario 2600"},
      {scenario("damp", "50", R"("density": 2700, "damping": "explicit")", hold),
       "material.damping: checkpoint 'implicit', scenario 'explicit'"},
      {scenario("p", "50", R"("density": 2700)", R"({"type": "isotropic", "name": "h", "p": 6e3})"),
       "stages[0].p: checkpoint 5000, scenario 6000"},
      {scenario("p17", "50", R"("density": 2700)", R"({"type": "isotropic", "name": "h", "p": 5000.0000001})"),
       "stages[0].p: checkpoint 5000, scenario 5000.0000000999999"},
      {scenario("more", "50", R"("density": 2700)", hold + R"(, {"type": "isotropic", "name": "h2", "p": 6e3})"),
       "the number of stages: checkpoint 1, scenario 2"}};
  for (const auto& [file, what] : cases) {
    const Outcome r = run(dem_exe, "--scenario " + file + common + " --resume --stop-after-steps 110", dir);
    EXPECT_EQ(r.code, 2) << what << ": " << r.err;
    EXPECT_EQ(r.err, "microplast-dem: input error: " + ck + ": field 'checkpoint': was written for a different scenario: " +
                         what + "; resume with the scenario that wrote it, or run without --resume to start again\n");
  }
  std::filesystem::remove_all(dir);
}

TEST(DemCli, ShearStageLogLineIsPrintedWithAndWithoutTheProgressLine) {
  // The start of a shear stage logs its strain rate, crossing time and start ramp; --resume and
  // --stop-after-steps log a line too. These are log lines, not progress: expected with
  // --no-progress as well (until session 26 they were not printed), with no progress line
  // ("[name] stage ...") then. A 500-disk packing sheared from its first step at a given strain
  // rate (rows of 100 steps: a stop is checked at a row's end), stopped after 100 steps and
  // resumed to 200.
  const std::filesystem::path dir = test_dir();
  const std::string scenario = (dir / "sh.json").string(), out = (dir / "out").string();
  std::ofstream(scenario) << R"({"name": "sh", "specimen": {"packing": ")" << data
                          << R"(/packing_500_50kPa.txt"}, "stages": [{"type": "shear", "name": "s", "control": "constant_p", )"
                          << R"("p": 5e4, "strain_rate": 0.25, "axial_strain": 0.01, "output_interval": 100}]})";
  const std::string common = "--scenario " + scenario + " --output " + out + " --no-vtu --no-figures";
  const Outcome quiet = run(dem_exe, common + " --no-progress --stop-after-steps 100", dir);
  const Outcome resumed = run(dem_exe, common + " --no-progress --resume --stop-after-steps 200", dir);
  std::filesystem::remove_all(out);
  const Outcome loud = run(dem_exe, common + " --stop-after-steps 100", dir);
  std::filesystem::remove_all(dir);
  ASSERT_EQ(quiet.code, 0) << quiet.err;
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  ASSERT_EQ(loud.code, 0) << loud.err;
  const std::string head = "microplast-dem: shear stage 's': strain rate 0.25 1/s, crossing time ";
  for (const Outcome* r : {&quiet, &loud}) {
    const auto at = r->err.find(head);
    ASSERT_NE(at, std::string::npos) << r->err;
    const std::string line = r->err.substr(at, r->err.find('\n', at) - at);
    EXPECT_NE(line.find(" steps), start ramp "), std::string::npos) << line;
    EXPECT_EQ(line.substr(line.size() - 6), " steps") << line;
  }
  EXPECT_EQ(quiet.err.find("[sh] stage"), std::string::npos) << quiet.err;
  EXPECT_NE(loud.err.find("[sh] stage 1/1 s"), std::string::npos) << loud.err;
  EXPECT_NE(quiet.err.find("microplast-dem: stopped after 100 steps (checkpoint written)\n"), std::string::npos) << quiet.err;
  EXPECT_NE(resumed.err.find("microplast-dem: resumed from " + out + "/sh.checkpoint at step 100\n"), std::string::npos)
      << resumed.err;
  EXPECT_NE(resumed.err.find("microplast-dem: stopped after 200 steps (checkpoint written)\n"), std::string::npos) << resumed.err;
}

TEST(DemCli, CommandLineParseErrorsExitWith2KeepingCli11sMessageAndHelpExits0) {
  // Expected: an option value CLI11 cannot convert (--n-particles abc: CLI11's code 104 until
  // session 31), an unknown option (was 109) and, for the bench, a packing that does not exist (a
  // CLI11 check, was 105) exit with 2, the input-error code, and CLI11's message; --help exits 0.
  const std::filesystem::path dir = test_dir();
  const Outcome abc = run(dem_exe, "--preset demo --n-particles abc --output " + (dir / "o").string(), dir);
  const Outcome unknown = run(dem_exe, "--preset demo --bogus", dir);
  const Outcome help = run(dem_exe, "--help", dir);
  const Outcome b_unknown = run(bench_exe, data + "/packing_500_50kPa.txt 10 --bogus", dir);
  const Outcome b_missing = run(bench_exe, (dir / "nope.txt").string() + " 10", dir);
  const Outcome b_range = run(bench_exe, data + "/packing_500_50kPa.txt 10 --threads 0", dir);
  const Outcome b_help = run(bench_exe, "--help", dir);
  const bool wrote = std::filesystem::exists(dir / "o");
  std::filesystem::remove_all(dir);
  EXPECT_EQ(abc.code, 2) << abc.err;
  EXPECT_NE(abc.err.find("Could not convert: --n-particles = abc"), std::string::npos) << abc.err;
  EXPECT_FALSE(wrote);
  EXPECT_EQ(unknown.code, 2) << unknown.err;
  EXPECT_NE(unknown.err.find("--bogus"), std::string::npos) << unknown.err;
  EXPECT_EQ(help.code, 0) << help.err;
  EXPECT_NE(help.out.find("--n-particles"), std::string::npos);
  EXPECT_EQ(b_unknown.code, 2) << b_unknown.err;
  EXPECT_NE(b_unknown.err.find("--bogus"), std::string::npos) << b_unknown.err;
  EXPECT_EQ(b_missing.code, 2) << b_missing.err;
  EXPECT_NE(b_missing.err.find("nope.txt"), std::string::npos) << b_missing.err;
  EXPECT_EQ(b_range.code, 2) << b_range.err;
  EXPECT_EQ(b_help.code, 0) << b_help.err;
}

TEST(DemCli, AnOutputThatIsAnExistingFileIsRefusedWithExit2NamingTheOptionAndThePath) {
  // Expected: --output FILE and --output FILE/sub (FILE an existing file) exit 2 with "command line:
  // field '--output'" and the path, the scenario's output.directory naming the scenario file and
  // field (until session 31 "filesystem error: cannot create directories", exit 1), before any step.
  const std::filesystem::path dir = test_dir();
  const std::string file = (dir / "afile").string(), scenario = (dir / "s.json").string();
  std::ofstream(file) << "not a directory\n";
  std::ofstream(scenario) << R"({"output": {"directory": ")" << file << R"("}, "specimen": {"n_particles": 20},
                               "stages": [{"type": "isotropic"}]})";
  const Outcome a = run(dem_exe, "--preset demo --no-progress --output " + file, dir);
  const Outcome b = run(dem_exe, "--preset demo --no-progress --output " + file + "/sub", dir);
  const Outcome c = run(dem_exe, "--scenario " + scenario + " --no-progress", dir);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(a.code, 2) << a.err;
  EXPECT_NE(a.err.find("command line: field '--output': '" + file + "' cannot be made a directory: it is an existing file"),
            std::string::npos) << a.err;
  EXPECT_EQ(b.code, 2) << b.err;
  EXPECT_NE(b.err.find("command line: field '--output'"), std::string::npos) << b.err;
  EXPECT_NE(b.err.find("'" + file + "' is an existing file"), std::string::npos) << b.err;
  EXPECT_EQ(c.code, 2) << c.err;
  EXPECT_NE(c.err.find(scenario + ": field 'output.directory'"), std::string::npos) << c.err;
}

TEST(DemCli, MissingPackingOptionSnapshotStrainWarningAndTheLastProgressLine) {
  // Expected: (a) --packing FILE that does not exist exits 2 with "command line: field '--packing':
  // cannot open the packing file"; (b) a shear stage whose snapshot_strains go beyond its
  // axial_strain prints a warning naming the scenario file and the entry; (c) a two-stage run to its
  // end with the progress line: the last progress line says "stage 2/2" (until session 31
  // "stage 3/2"), no "3/2" anywhere; (d) --n-particles with a packing prints that it is ignored.
  const std::filesystem::path dir = test_dir();
  const std::string scenario = (dir / "s.json").string(), out = (dir / "out").string();
  std::ofstream(scenario) << R"({"specimen": {"n_particles": 20, "seed": 1},
    "numerics": {"checkpoint_interval": 0}, "output": {"vtu": false, "figures": false},
    "stages": [{"type": "isotropic", "name": "a", "p": 5000, "max_steps": 1000, "min_steps": 0},
               {"type": "shear", "name": "b", "p": 5000, "axial_strain": 0.001, "snapshot_strains": [0.0005, 0.002],
                "output_interval": 1000}]})";
  const Outcome a = run(dem_exe, "--preset demo --packing " + (dir / "nope.txt").string() + " --output " + out, dir);
  const Outcome b = run(dem_exe, "--scenario " + scenario + " --output " + out + " --stop-after-steps 1 --no-progress", dir);
  std::ofstream(dir / "two.json") << R"({"specimen": {"n_particles": 20, "seed": 1},
    "numerics": {"checkpoint_interval": 0}, "output": {"vtu": false, "figures": false},
    "stages": [{"type": "isotropic", "name": "a", "p": 5000, "max_steps": 1000, "min_steps": 0},
               {"type": "isotropic", "name": "c", "p": 5000, "max_steps": 1000, "min_steps": 0}]})";
  const Outcome c = run(dem_exe, "--scenario " + (dir / "two.json").string() + " --output " + out + "2", dir);
  const Outcome d = run(dem_exe, "--preset demo --packing " + data + "/packing_500_50kPa.txt --n-particles 40 --output " +
                                     out + "3 --stop-after-steps 1 --no-progress --no-vtu --no-figures", dir);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(a.code, 2) << a.err;
  EXPECT_NE(a.err.find("command line: field '--packing': cannot open the packing file"), std::string::npos) << a.err;
  EXPECT_EQ(b.code, 0) << b.err;
  EXPECT_NE(b.err.find("warning: " + scenario + ": stages[1].snapshot_strains[1] = 0.002 (and any later) exceeds the "
                       "stage's axial_strain 0.001"), std::string::npos) << b.err;
  EXPECT_EQ(c.code, 0) << c.err;
  std::string last_progress;
  {
    std::istringstream in(c.err);
    for (std::string line; std::getline(in, line);)
      if (line.find("] stage ") != std::string::npos) last_progress = line;
  }
  EXPECT_NE(last_progress.find("stage 2/2 c"), std::string::npos) << c.err;
  EXPECT_EQ(c.err.find("3/2"), std::string::npos) << c.err;
  EXPECT_EQ(d.code, 0) << d.err;
  EXPECT_NE(d.err.find("--n-particles ignored: the specimen is read from"), std::string::npos) << d.err;
}
