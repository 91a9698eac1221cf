// Scenario layer: rejection of bad input, Love-Weber vs wall stress, seeded
// reproducibility, checkpoint/resume bit-identity, reduced-specimen shearing.
//  - Bad fields: InputError naming the file and the field (and the range); stages[i].min_steps
//    above max_steps names both values; a walls packing run periodic is checked for overlaps
//    across the cell's edges (the packing file and line named, no output directory).
//  - Too large dt: refused with both numbers (dt and the limit) in the message. A shear stage that
//    would need more than 2^40 steps (too slow a rate or too small a time step) is refused naming
//    the field and the smallest value allowed (the threshold a / (2^40 rate dt) to 1e-5).
//  - A stage stress with k_n / p < 100 is warned about with the overlap it gives ((1.0-1.3) p / k_n); the run goes on.
//  - The demo preset's preparation and holds in a periodic cell (200 disks) end by their
//    equilibrium criteria and the cell's mean velocity stays below 1e-9 m/s.
//  - The peak force chain is drawn in the peak snapshot's box; shear_p5 has one 5 kPa hold and
//    shear_p7.5 names its hold iso_7.5kPa; "p": 1e400 and an empty output.directory are input errors.
//  - Love-Weber stress equals the wall stress in equilibrium: |LW - wall| / p < 2 %; the time
//    series header "# dt:" reads back as the simulation's dt exactly (full precision).
//  - Same seed -> byte-identical time series; resume from a checkpoint -> byte-identical
//    time series and final packing.
//  - 300 disks on the shear_p50 preset's path (preparation to 5 kPa, holds at 5, 20, 50 kPa,
//    constant p = 50 kPa to eps_1 = 6 %), seeds 1-5: every seed contracts (eps_v max > 0.2 %), the
//    mean over the seeds of the dilation from the eps_v maximum to the end exceeds 0.15 %, the mean
//    of the five peaks of the 9-row running mean of sigma_1/sigma_3 lies in [1.6, 2.35] (the paper's
//    2.2 +- 0.15 is for 5651 disks, see docs/dem.md), p held within 10 % on average, and the mean
//    reported inertial number between 0.95 x the preset's axial value and 1e-3.
//    Why these numbers (session 6, after the loading-servo fix 3fa613a): before it the 20 -> 50 kPa
//    step overshot (1.2 MPa at 5651 disks) and every specimen was sheared overconsolidated; now the
//    largest p before shearing is 50.0-50.2 kPa and the specimens are normally consolidated, so they
//    contract more and longer and dilate less. Seeds 1-8 measured with 3fa613a (e0 0.239-0.260):
//    all contract, by 0.84 / 0.94 / 0.59 / 0.93 / 0.44 / 1.02 / 0.47 / 0.99 %; seeds 1, 4, 5, 7
//    reach their maximum at eps_1 2.8-3.7 % and dilate by 0.76 / 0.41 / 0.42 / 0.74 %, seeds 2, 3,
//    6, 8 (the loosest but seed 7, e0 0.252-0.260) still contract at 6 % (dilation 0.000-0.001 %);
//    peaks 2.26 / 1.59 / 2.04 / 2.11 / 1.86 / 1.59 / 1.93 / 1.59. Seeds 1-5: mean dilation 0.32 %,
//    mean peak 1.97. The bounds: contraction > 0.2 % is below half the smallest (0.44 %); mean
//    dilation > 0.15 % is half the measured mean (a specimen set that stops dilating gives ~0);
//    the peak band is the mean +- 3 standard errors of a 5-seed mean (sd of the 8 peaks 0.26).
//    Session 9 (the ramped start with the servo-time cap, 9430c74, the default since): seeds 1-5
//    contract by 0.76 / 0.95 / 0.29 / 1.05 / 0.50 %, mean dilation 0.36 %, mean peak 1.97 (the old
//    start: 0.84 / 0.94 / 0.59 / 0.93 / 0.44 %, 0.32 %, 1.97); seed 3's 0.29 % is the closest to the
//    0.2 % bound. Mean p 49.94-50.02 kPa.
//    Session 15 (the presets' axial rate I = 7e-4 instead of 1e-3, docs/dem.md "Shear rate of the
//    presets"): seeds 1-5 contract by 0.91 / 1.12 / 0.37 / 1.06 / 0.35 %, mean dilation 0.51 %, mean
//    peak 1.88; the reported inertial number (max(|eps1'|, |eps3'|), 500-step rows) has a mean of
//    7.1-7.9e-4 per seed (at least the platens' 7e-4, below 1e-3: asserted) and a largest row of
//    0.87-1.05e-3 (the 5651-disk preset run with 1000-step rows: at most 0.95e-3).
//    The session-5 assertion "at least 3 of 5 dilate by > 0.2 %" holds with exactly 3 and was
//    replaced by the mean, which does not hang on one realisation. (Session 5, preloaded: all of
//    seeds 1-8 contracted 0.39-1.02 %, seeds 1, 2, 4, 5, 7 dilated 0.22-1.03 %.)
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "microplast/dem/output.hpp"
#include "microplast/dem/scenario.hpp"
#include "dem_test_support.hpp"
#include "microplast/support/csv.hpp"
#include "microplast/support/error.hpp"

using namespace microplast;
using namespace microplast::dem;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {
fs::path tmpdir(const std::string& name) { return test::fresh_tmpdir("test", name); }
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
json small_scenario(int n, const fs::path& out) {
  json j;
  j["name"] = "t";
  j["specimen"] = {{"n_particles", n}, {"seed", 4}};
  j["output"] = {{"directory", out.string()}, {"vtu", false}, {"figures", false}, {"progress", false}};
  j["numerics"] = {{"checkpoint_interval", 20000}};
  j["stages"] = json::array();
  j["stages"].push_back({{"type", "isotropic"}, {"name", "prep"}, {"p", 20e3}, {"max_inertial_number", 2e-2},
                         {"unbalanced_tolerance", 1e-3}, {"stress_tolerance", 0.005}, {"output_interval", 1000}});
  return j;
}
void expect_input_error(const json& j, const std::string& field) {
  try {
    parse_scenario(j, "bad.json");
    FAIL() << "no InputError for " << field;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "bad.json");
    EXPECT_EQ(e.field(), field) << e.what();
  }
}
}  // namespace

TEST(DemScenario, BadFieldsAreRejectedWithFileAndField) {
  const json good = small_scenario(50, "/tmp/x");
  EXPECT_NO_THROW(parse_scenario(good, "good.json"));
  json j = good;
  j["stages"][0]["p"] = -5.0;
  expect_input_error(j, "stages[0].p");
  j = good;
  j["stages"][0]["type"] = "triaxial";
  expect_input_error(j, "stages[0].type");
  j = good;
  j["stages"][0]["pressure"] = 1.0;
  expect_input_error(j, "stages[0].pressure");
  // a misspelt 'type' is named as the unknown key (before session 26: "'stages[0].type': missing")
  j = good;
  j["stages"][0].erase("type");
  j["stages"][0]["tpye"] = "isotropic";
  expect_input_error(j, "stages[0].tpye");
  j = good;
  j["material"]["friction_angle_deg"] = 95;
  expect_input_error(j, "material.friction_angle_deg");
  j = good;
  j["material"]["damping"] = "magic";
  expect_input_error(j, "material.damping");
  j = good;
  j["numerics"]["threads"] = 0;
  expect_input_error(j, "numerics.threads");
  j = good;
  j["stages"] = json::array();
  expect_input_error(j, "stages");
  j = good;
  j["stages"].push_back({{"type", "shear"}, {"control", "constant_p"}});
  expect_input_error(j, "stages[1].p");
  // names go into file names, the '# stages: k=name' comment and the checkpoint's '|' signature
  for (const std::string bad : {"iso 5kPa", "a=b", "a|b", "a:b", ".hidden", "a/b", "", "nan", "-inf", "infinity"}) {
    j = good;
    j["stages"][0]["name"] = bad;
    expect_input_error(j, "stages[0].name");
    j = good;
    j["name"] = bad;
    expect_input_error(j, "name");
  }
  // the description is free text, but text: a number, null or an array is refused naming it
  for (const json& bad : {json(5), json(nullptr), json::array(), json(true)}) {
    j = good;
    j["description"] = bad;
    expect_input_error(j, "description");
  }
  j = good;
  j["description"] = "any text";
  EXPECT_NO_THROW(parse_scenario(j, "good.json"));
  // the message carries the allowed range
  j = good;
  j["specimen"]["generation_solid_fraction"] = 0.9;
  try {
    parse_scenario(j, "bad.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("[0.01, 0.5]"), std::string::npos) << e.what();
  }
}

TEST(DemScenario, TooLargeTimeStepIsRefusedWithBothNumbers) {
  // Table 1 dashpots treated explicitly at dt = 0.1 dt_c violate the multi-contact limit
  json j = small_scenario(50, tmpdir("dt"));
  j["material"]["damping"] = "explicit";
  Scenario sc = parse_scenario(j, "dt.json");
  Runner r(sc);
  try {
    r.run(false);
    FAIL() << "dt above the explicit limit was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "numerics.dt_factor");
    const std::string msg = e.what();
    EXPECT_NE(msg.find("4.85"), std::string::npos) << msg;          // dt = 4.854e-7 s
    EXPECT_NE(msg.find("stability limit"), std::string::npos) << msg;
  }
  // an explicit dt far above the implicit limit is refused too
  j = small_scenario(50, tmpdir("dt2"));
  j["numerics"]["dt"] = 1e-5;
  Runner r2(parse_scenario(j, "dt2.json"));
  EXPECT_THROW(r2.run(false), InputError);
}

TEST(DemScenario, AShearStageThatWouldNeedMoreThan2To40StepsIsRefusedNamingTheFieldAndTheSmallestValue) {
  // A shear stage ends at its axial strain a, after a / (rate dt) steps. Expected: more than
  // kMaxStageSteps = 2^40 (the ceiling of stages[i].max_steps) is an InputError before anything is
  // run (no output directory), naming
  //  - stages[1].strain_rate when the stage's own rate is too small at the default time step, with
  //    "strain_rate >= a / (2^40 dt)" (relative 1e-5: the message's 6 digits); 0.99 of that value
  //    is refused, 1.01 of it runs (stopped after its first row);
  //  - numerics.dt_factor when only the time step is too small (dt_factor 1e-300, session 36's
  //    fuzz ran that for ever with "ETA 1e291 s"), with "dt_factor >= a / (2^40 rate dt_c)";
  //  - stages[1].inertial_number for I = 1e-300 at constant sigma_3 taken from the state, where
  //    the rate is known only when the stage begins (after the preparation ran).
  const double a = 0.01, cap = std::ldexp(1.0, 40);
  auto scenario = [&](const fs::path& out) {
    json j = small_scenario(50, out);
    j["stages"].push_back({{"type", "shear"}, {"name", "shear"}, {"p", 20e3}, {"axial_strain", a}});
    return j;
  };
  auto allowed_value = [](const std::string& msg, const std::string& what) {
    const auto at = msg.find("allowed: " + what + " >= ");
    EXPECT_NE(at, std::string::npos) << msg;
    return at == std::string::npos ? 0.0 : std::stod(msg.substr(at + what.size() + 13));
  };
  const fs::path root = tmpdir("endless");
  // the time step of this specimen, from a run that passes the check (stopped after one row)
  json j = scenario(root / "ok");
  Runner ok(parse_scenario(j, "ok.json"));
  EXPECT_FALSE(ok.run(false, 1));
  const double dt = ok.simulation().dt(), d = ok.simulation().mean_diameter();
  const double rate_min = a / (cap * dt);
  for (const double f : {0.99, 1.01}) {
    j = scenario(root / ("rate" + std::to_string(f)));
    j["stages"][1]["strain_rate"] = f * rate_min;
    Runner r(parse_scenario(j, "rate.json"));
    if (f > 1) {
      EXPECT_FALSE(r.run(false, 1)) << "a stage of " << a / (f * rate_min * dt) << " steps was refused";
      continue;
    }
    try {
      r.run(false, 1);
      ADD_FAILURE() << "a shear stage of " << a / (f * rate_min * dt) << " steps was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "rate.json");
      EXPECT_EQ(e.field(), "stages[1].strain_rate") << e.what();
      EXPECT_NEAR(allowed_value(e.what(), "strain_rate"), rate_min, 1e-5 * rate_min) << e.what();
      EXPECT_FALSE(fs::exists(root / "rate0.990000")) << "a refused scenario wrote its output directory";
    }
  }
  // only the time step too small: dt_factor named, with the factor that reaches 2^40 steps
  j = scenario(root / "dt");
  j["numerics"]["dt_factor"] = 1e-300;
  Runner rdt(parse_scenario(j, "dt.json"));
  try {
    rdt.run(false, 1);
    ADD_FAILURE() << "dt_factor 1e-300 was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "numerics.dt_factor") << e.what();
    // the stage's rate from I = 1e-3 (the default) at p = 20 kPa: I / (d sqrt(rho / p)); dt_c = dt / 0.1
    const double rate = 1e-3 / (d * std::sqrt(2700.0 / 20e3));
    const double factor_min = a / (cap * rate * (dt / 0.1));
    EXPECT_NEAR(allowed_value(e.what(), "dt_factor"), factor_min, 1e-5 * factor_min) << e.what();
    EXPECT_FALSE(fs::exists(root / "dt"));
  }
  // constant sigma_3 from the state: refused when the stage begins, naming its inertial number
  j = scenario(root / "s3");
  j["stages"][1] = {{"type", "shear"}, {"name", "shear"}, {"control", "constant_sigma3"}, {"axial_strain", a},
                    {"inertial_number", 1e-300}};
  Runner rs3(parse_scenario(j, "s3.json"));
  try {
    rs3.run(false);
    ADD_FAILURE() << "inertial_number 1e-300 was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "stages[1].inertial_number") << e.what();
    EXPECT_NE(std::string(e.what()).find("allowed: inertial_number >= "), std::string::npos) << e.what();
  }
}

TEST(DemScenario, AStageStressBelowAStiffnessNumberOf100IsWarnedAboutWithTheOverlapItGives) {
  // Expected: k_n / p < 100 (Table 1's k_n = 9e9 N/m: p > 9e7 Pa) is a warning naming the stage's field, the
  // stiffness number and the overlap 1.3 p / k_n in % of the diameter; the run goes on. p = 1e8 Pa: k_n / p =
  // 90, overlap (1.0-1.3) x 1e8 / 9e9 = 1.1-1.4 % (2 digits; the coefficient measured from 90 MPa down to
  // 5 kPa, docs/dem.md "Overlaps"); p = 8.9e7 Pa is 101.1: no warning.
  for (const double p : {1e8, 8.9e7}) {
    json j = small_scenario(50, tmpdir("stiffness") / "out");
    j["stages"][0]["p"] = p;
    Runner r(parse_scenario(j, "soft.json"));
    testing::internal::CaptureStderr();
    const bool finished = r.run(false, 1);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_FALSE(finished);  // stopped after its first row, not refused
    const bool warned = err.find("warning: soft.json: stages[0].p = ") != std::string::npos;
    if (p > 9e7) {
      EXPECT_TRUE(warned) << err;
      EXPECT_NE(err.find("stiffness number k_n / p = 90 "), std::string::npos) << err;
      EXPECT_NE(err.find("overlap by about 1.1-1.4 % of their diameter ((1.0-1.3) p / k_n)"), std::string::npos) << err;
    } else {
      EXPECT_FALSE(warned) << err;
    }
  }
}

TEST(DemScenario, LoveWeberStressEqualsWallStressInEquilibrium) {
  const fs::path out = tmpdir("lw");
  Runner r(parse_scenario(small_scenario(150, out), "lw.json"));
  ASSERT_TRUE(r.run(false));
  const auto& sim = r.simulation();
  const auto& m = sim.measures();
  const double p = 0.5 * (m.wall_sigma_xx + m.wall_sigma_yy);
  EXPECT_NEAR(p, 20e3, 0.01 * 20e3);
  EXPECT_NEAR(m.lw_xx, m.wall_sigma_xx, 0.02 * p);
  EXPECT_NEAR(m.lw_yy, m.wall_sigma_yy, 0.02 * p);
  // (lw_xy need not vanish: frictionless walls carry no shear, but an off-centre wall force
  //  distribution is balanced by a couple, which rotates the principal axes)
  // the time series has the core + DEM columns of docs/csv_schema.md, in order
  const CsvTable t = CsvTable::read(out / "t.timeseries.csv");
  const std::vector<std::string> core = {"t", "eps_1", "eps_3", "eps_v", "sigma_1", "sigma_3", "p", "q", "stress_ratio", "e",
                                         "sigma_1_contact", "sigma_3_contact", "p_contact", "q_contact", "coordination",
                                         "coordination_nonrattler", "contacts", "sliding_fraction",
                                         "unbalanced_force_ratio", "inertial_number"};
  ASSERT_GE(t.columns().size(), core.size());
  for (std::size_t k = 0; k < core.size(); ++k) EXPECT_EQ(t.columns()[k], core[k]);
  // the "# dt:" header round-trips the time step exactly (%.17g; session 4 wrote "0.000000")
  ASSERT_TRUE(t.comments().count("dt"));
  EXPECT_EQ(std::stod(t.comments().at("dt")), sim.dt());
  EXPECT_GT(sim.dt(), 0.0);
}

namespace {
json with_shear(json j, double strain) {
  j["stages"].push_back({{"type", "shear"}, {"name", "sh"}, {"control", "constant_p"}, {"p", 20e3},
                         {"axial_strain", strain}, {"inertial_number", 2e-3}, {"snapshot_interval", 0.005},
                         {"output_interval", 500}});
  return j;
}
}  // namespace

TEST(DemScenario, SeedReproducibleAndCheckpointResumeBitIdentical) {
  const fs::path a = tmpdir("ckA"), b = tmpdir("ckB"), c = tmpdir("ckC");
  const json ja = with_shear(small_scenario(120, a), 0.01);
  Runner ra(parse_scenario(ja, "a.json"));
  ASSERT_TRUE(ra.run(false));
  const std::int64_t total = ra.simulation().steps_done();
  // same scenario, same seed, other directory: identical time series
  Runner rb(parse_scenario(with_shear(small_scenario(120, b), 0.01), "a.json"));
  ASSERT_TRUE(rb.run(false));
  EXPECT_EQ(slurp(a / "t.timeseries.csv"), slurp(b / "t.timeseries.csv"));
  // interrupted at about 60 % (inside the shear stage or before), then resumed
  Runner rc1(parse_scenario(with_shear(small_scenario(120, c), 0.01), "a.json"));
  EXPECT_FALSE(rc1.run(false, total * 6 / 10));
  Runner rc2(parse_scenario(with_shear(small_scenario(120, c), 0.01), "a.json"));
  ASSERT_TRUE(rc2.run(true));
  EXPECT_EQ(rc2.simulation().steps_done(), total);
  EXPECT_EQ(slurp(a / "t.timeseries.csv"), slurp(c / "t.timeseries.csv"));
  EXPECT_EQ(slurp(a / "t.final_packing.txt"), slurp(c / "t.final_packing.txt"));
  EXPECT_EQ(slurp(a / "t_sh_end.contacts.csv"), slurp(c / "t_sh_end.contacts.csv"));
  // a different seed gives a different specimen
  json jd = with_shear(small_scenario(120, tmpdir("ckD")), 0.01);
  jd["specimen"]["seed"] = 5;
  jd["stages"].erase(1);
  Runner rd(parse_scenario(jd, "d.json"));
  ASSERT_TRUE(rd.run(false));
  EXPECT_NE(rd.simulation().particles()[0].x, ra.simulation().particles()[0].x);
}

TEST(DemScenario, CheckpointOfTheOlderFormatIsRefusedNamingTheFile) {
  // Session 6 added State::crossed to the checkpointed runner state (3fa613a) and the format tag of
  // the checkpoint went from "MPLRUN03" to "MPLRUN04": a checkpoint with the old tag must be refused
  // (read with the new layout it would be misaligned), naming the file, both on --resume and on
  // --start-from. Expected: InputError, file = the checkpoint's path, field "checkpoint", "older".
  const fs::path d = tmpdir("old_magic");
  Runner r1(parse_scenario(small_scenario(60, d), "a.json"));
  EXPECT_FALSE(r1.run(false, 2000));
  const fs::path ck = d / "t.checkpoint";
  ASSERT_TRUE(fs::exists(ck));
  {
    std::fstream f(ck, std::ios::in | std::ios::out | std::ios::binary);
    const std::uint64_t old_magic = 0x4d504c52554e3033ull;
    f.write(reinterpret_cast<const char*>(&old_magic), sizeof old_magic);
  }
  for (const bool foreign : {false, true}) {
    Runner r2(parse_scenario(small_scenario(60, d), "a.json"));
    try {
      if (foreign) r2.run(false, 0, ck);
      else r2.run(true);
      FAIL() << "old-format checkpoint accepted (foreign " << foreign << ")";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), ck.string());
      EXPECT_EQ(e.field(), "checkpoint");
      EXPECT_NE(std::string(e.what()).find("older"), std::string::npos) << e.what();
    }
  }
  fs::remove_all(d);
}

namespace {
// `# key:` of the time series t.timeseries.csv and of every contact snapshot in dir, each
// expected to be `expected`; returns how many snapshots were checked
int expect_header_everywhere(const fs::path& dir, const std::string& key, const std::string& expected) {
  EXPECT_EQ(CsvTable::read(dir / "t.timeseries.csv").comments().at(key), expected) << dir;
  int snapshots = 0;
  for (const auto& f : fs::directory_iterator(dir))
    if (f.path().string().ends_with(".contacts.csv")) {
      EXPECT_EQ(CsvTable::read(f.path()).comments().at(key), expected) << f.path();
      ++snapshots;
    }
  return snapshots;
}
}  // namespace

TEST(DemScenario, SpecimenOriginInEveryHeaderIsTheSeedOrThePackingFile) {
  // The "# seed:" header says where the specimen came from, the same in the time series and in
  // every contact snapshot: the generation seed ("4"), or for a specimen read from a packing file
  // "packing:<file>" (until session 11 the time series of a run from a packing said "1", the unused
  // default seed, while its snapshots named the packing). Exact string equality.
  const fs::path a = tmpdir("origin_gen"), b = tmpdir("origin_pack");
  // (a short shear stage: it writes the start and end snapshots)
  Runner ra(parse_scenario(with_shear(small_scenario(60, a), 0.002), "a.json"));
  ASSERT_TRUE(ra.run(false));
  const fs::path packing = a / "t.final_packing.txt";
  ASSERT_TRUE(fs::exists(packing));
  json jb = with_shear(small_scenario(60, b), 0.002);
  jb["specimen"] = {{"packing", packing.string()}};
  Runner rb(parse_scenario(jb, "b.json"));
  ASSERT_TRUE(rb.run(false));
  for (const auto& [dir, expected] : {std::pair{a, std::string("4")}, std::pair{b, "packing:" + packing.string()}})
    EXPECT_GE(expect_header_everywhere(dir, "seed", expected), 1) << dir;
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(DemScenario, HeadersNameTheForceSharesTheNumbersDependOn) {
  // A multi-thread run's numbers depend on its force partition (Simulation::set_force_shares,
  // set_force_partition), not on the thread count: the time series and every contact snapshot
  // say "# force_shares:" (session 12) and "# force_partition:" (session 18). Expected "1" and
  // "shares" on 1 thread, "1" and "two_ranges" on 2 (the default there: the 1-thread
  // trajectory), kDefaultForceShares ("16") and "shares" on 3.
  for (const int threads : {1, 2, 3}) {
    const fs::path d = tmpdir("shares" + std::to_string(threads));
    json j = with_shear(small_scenario(60, d), 0.002);
    j["numerics"]["threads"] = threads;
    Runner r(parse_scenario(j, "s.json"));
    ASSERT_TRUE(r.run(false));
    const std::string shares = threads == 3 ? std::to_string(kDefaultForceShares) : "1";
    const std::string partition = threads == 2 ? "two_ranges" : "shares";
    EXPECT_GE(expect_header_everywhere(d, "force_shares", shares), 1) << threads;
    EXPECT_GE(expect_header_everywhere(d, "force_partition", partition), 1) << threads;
    fs::remove_all(d);
  }
}

// Session 18: on 2 threads (the two-range partition) a run between walls is the 1-thread run
// to the last bit. Expected, for a 200-disk specimen prepared to 20 kPa and sheared at
// constant p to 1 % (the servo reads the contact stiffness, the stages the unbalanced force
// ratio, both 1-thread sums on the diagnostic steps): every column of the time series but
// the five contact-stress ones equal as doubles (`==`), those (time averages of Love-Weber
// sums folded over chunks on the other steps) to 1e-12 of the row's |p_contact|; every
// contact snapshot's rows equal (`==` on every field).
TEST(DemScenario, TwoThreadsGiveTheOneThreadRunButTheContactStressesBitForBit) {
  std::vector<fs::path> dirs;
  for (const int threads : {1, 2}) {
    const fs::path d = tmpdir("two_ranges" + std::to_string(threads));
    json j = with_shear(small_scenario(200, d), 0.01);
    j["numerics"]["threads"] = threads;
    Runner r(parse_scenario(j, "s.json"));
    ASSERT_TRUE(r.run(false));
    // (session 22: the 2-thread run integrates ahead between its steps, NextCall::step)
    if (threads == 2) {
      EXPECT_GT(r.simulation().steps_integrated_ahead(), 1000);
    }
    dirs.push_back(d);
  }
  const CsvTable a = CsvTable::read(dirs[0] / "t.timeseries.csv"), b = CsvTable::read(dirs[1] / "t.timeseries.csv");
  ASSERT_EQ(a.columns(), b.columns());
  ASSERT_EQ(a.n_rows(), b.n_rows());
  ASSERT_GT(a.n_rows(), 20u);
  const std::set<std::string> contact = {"sigma_1_contact", "sigma_3_contact", "p_contact", "q_contact", "sigma_xy_contact"};
  const std::size_t ip = a.column_index("p_contact");
  std::size_t differing = 0, compared = 0;
  for (std::size_t i = 0; i < a.n_rows(); ++i)
    for (std::size_t c = 0; c < a.n_columns(); ++c) {
      const double u = a.row(i)[c], v = b.row(i)[c];
      if (contact.count(a.columns()[c])) {
        EXPECT_LE(std::fabs(u - v), 1e-12 * std::fabs(a.row(i)[ip])) << a.columns()[c] << ", row " << i;
        differing += u == v ? 0u : 1u;
      } else {
        EXPECT_EQ(u, v) << a.columns()[c] << ", row " << i;
        ++compared;
      }
    }
  std::cout << compared << " values equal, " << differing << " contact-stress values differ in the last bits\n";
  int snapshots = 0;
  for (const auto& f : fs::directory_iterator(dirs[0])) {
    const std::string name = f.path().filename().string();
    if (name.size() < 13 || name.compare(name.size() - 13, 13, ".contacts.csv") != 0) continue;
    const CsvTable sa = CsvTable::read(f.path()), sb = CsvTable::read(dirs[1] / f.path().filename());
    ASSERT_EQ(sa.n_rows(), sb.n_rows()) << f.path();
    for (std::size_t i = 0; i < sa.n_rows(); ++i) EXPECT_EQ(sa.row(i), sb.row(i)) << f.path() << ", row " << i;
    ++snapshots;
  }
  EXPECT_GE(snapshots, 2);
  for (const auto& d : dirs) fs::remove_all(d);
}

TEST(DemScenario, ReducedSpecimenContractsThenDilatesAtConstantP) {
  // the shear_p50 preset's path on 300 disks, seeds 1-5: preparation to 5 kPa with the preset's
  // preparation (30 deg, approach 0.12 m/s), holds at 5, 20 and 50 kPa, constant p = 50 kPa to
  // eps_1 = 6 % (numbers of the scan in the header of this file)
  struct Seed {
    double ev_max = -1, e1_at_max = 0, ev_end = 0, peak = 0, p_mean = 0, inertial_max = 0, inertial_mean = 0;
  };
  std::vector<Seed> seeds;
  // the preset's axial rate as an inertial number
  const double axial_inertial = preset_json("shear_p50")["stages"].back().at("inertial_number").get<double>();
  for (int seed = 1; seed <= 5; ++seed) {
    const fs::path out = tmpdir("shear" + std::to_string(seed));
    json j = test::reduced_preset("shear_p50", "t", 300, seed, out);
    json& sh = j["stages"].back();
    sh["axial_strain"] = 0.06;
    sh["output_interval"] = 500;
    sh["snapshot_peak"] = false;
    sh["snapshot_start"] = false;
    sh.erase("snapshot_strains");
    sh.erase("snapshot_stress_ratios");
    sh["snapshot_interval"] = 0.0;
    const std::size_t shear_stage = j["stages"].size() - 1;
    Runner r(parse_scenario(j, "shear.json"));
    ASSERT_TRUE(r.run(false));
    const CsvTable t = CsvTable::read(out / "t.timeseries.csv");
    Seed s;
    double p_sum = 0;
    int n = 0;
    std::vector<double> ratio;
    for (std::size_t i = 0; i < t.n_rows(); ++i) {
      if (t.at(i, "stage") != static_cast<double>(shear_stage)) continue;
      const double e1 = t.at(i, "eps_1"), ev = t.at(i, "eps_v");
      if (ev > s.ev_max) { s.ev_max = ev; s.e1_at_max = e1; }
      ratio.push_back(t.at(i, "stress_ratio"));
      s.inertial_max = std::max(s.inertial_max, t.at(i, "inertial_number"));
      s.inertial_mean += t.at(i, "inertial_number");
      p_sum += t.at(i, "p");
      s.ev_end = ev;
      ++n;
    }
    ASSERT_GT(n, 10);
    s.p_mean = p_sum / n;
    s.inertial_mean /= n;
    // peak of the running mean over 9 rows (0.3 % strain): the instantaneous wall stresses of
    // a 300-disk specimen fluctuate by +-20 %
    for (std::size_t i = 0; i < ratio.size(); ++i) {
      const std::size_t a = i >= 4 ? i - 4 : 0, b = std::min(ratio.size(), i + 5);
      double sum = 0;
      for (std::size_t k = a; k < b; ++k) sum += ratio[k];
      s.peak = std::max(s.peak, sum / static_cast<double>(b - a));
    }
    std::cout << "seed " << seed << ": eps_v max " << s.ev_max << " at eps_1 " << s.e1_at_max << ", eps_v end " << s.ev_end
              << ", peak ratio " << s.peak << ", mean p " << s.p_mean << ", row inertial number mean "
              << s.inertial_mean << " max " << s.inertial_max << "\n";
    seeds.push_back(s);
    fs::remove_all(out);
  }
  double dilation_mean = 0, peak_mean = 0;
  for (const auto& s : seeds) {
    EXPECT_GT(s.ev_max, 2e-3);  // every realisation contracts (strains reset at the start of shearing)
    EXPECT_NEAR(s.p_mean, 50e3, 0.1 * 50e3);
    // the reported inertial number (of the faster axis) is at least the platens' (p within a
    // few % of its target: I ~ 1/sqrt(p)), and the preset's rate keeps it below the
    // quasi-static bound 1e-3 that issue 3 asks for
    EXPECT_GT(s.inertial_mean, 0.95 * axial_inertial);
    EXPECT_LT(s.inertial_mean, 1e-3);
    dilation_mean += (s.ev_max - s.ev_end) / static_cast<double>(seeds.size());
    peak_mean += s.peak / static_cast<double>(seeds.size());
  }
  std::cout << "mean dilation from the eps_v maximum " << dilation_mean << ", mean peak ratio " << peak_mean << "\n";
  EXPECT_GT(dilation_mean, 1.5e-3);  // then dilates
  EXPECT_GT(peak_mean, 1.6);
  EXPECT_LT(peak_mean, 2.35);
}

namespace {
// The state of a 150-disk specimen held at 20 kPa by the servo (the LW test's scenario),
// re-initialised in a bare Simulation with `threads` threads and compressed slowly.
Simulation held_specimen(int threads, Boundary boundary = Boundary::walls) {
  static std::vector<Simulation::ParticleRow> parts;
  static Box box;
  if (parts.empty()) {
    Runner r(parse_scenario(small_scenario(150, tmpdir("held")), "held.json"));
    EXPECT_TRUE(r.run(false));
    parts = r.simulation().particles();
    box = r.simulation().box();
  }
  std::vector<double> x, y, rad;
  for (const auto& q : parts) { x.push_back(q.x); y.push_back(q.y); rad.push_back(q.r); }
  Simulation sim;
  sim.init(x, y, rad, box, boundary, Material{}, 0.1 * critical_time_step(Material{}, 0.0025), 0.00075, threads);
  sim.set_box_rates(-0.05 * box.lx(), -0.05 * box.ly());
  return sim;
}
}  // namespace

// The time-averaged stresses of a row (Simulation::mean_stress) are the arithmetic mean of
// the per-step samples: checked against the instantaneous values read after every step
// of a slow compression, to 1e-12 relative; a reset gives the current state, 0 samples.
TEST(DemStress, TimeAverageEqualsMeanOfInstantaneousSamples) {
  Simulation sim = held_specimen(1);
  sim.step(100);
  sim.reset_stress_average();
  double sxx = 0, syy = 0, lxx = 0, lyy = 0, lxy = 0;
  const int n = 777;
  for (int k = 0; k < n; ++k) {
    sim.step(1);
    const auto& m = sim.measures();
    sxx += m.wall_sigma_xx;
    syy += m.wall_sigma_yy;
    lxx += m.lw_xx;
    lyy += m.lw_yy;
    lxy += m.lw_xy;
  }
  const auto a = sim.mean_stress();
  ASSERT_EQ(a.samples, n);
  ASSERT_GT(syy / n, 1e4);  // the specimen is loaded (about 20 kPa), so the check is not 0 == 0
  EXPECT_NEAR(a.wall_xx, sxx / n, 1e-12 * std::fabs(sxx / n));
  EXPECT_NEAR(a.wall_yy, syy / n, 1e-12 * std::fabs(syy / n));
  EXPECT_NEAR(a.lw_xx, lxx / n, 1e-12 * std::fabs(lxx / n));
  EXPECT_NEAR(a.lw_yy, lyy / n, 1e-12 * std::fabs(lyy / n));
  EXPECT_NEAR(a.lw_xy, lxy / n, 1e-12 * (std::fabs(lxx / n) + std::fabs(lxy / n)));
  // the mean differs from the last sample (the stresses change during the compression)
  EXPECT_GT(std::fabs(a.wall_yy - sim.measures().wall_sigma_yy), 1e-9 * std::fabs(a.wall_yy));
  sim.reset_stress_average();
  const auto b = sim.mean_stress();
  EXPECT_EQ(b.samples, 0);
  EXPECT_EQ(b.wall_yy, sim.measures().wall_sigma_yy);
}

// 1 and 2 OpenMP threads: the per-thread force buffers are summed in a fixed order, so the
// forces of the same state differ only by rounding (sums in another order): every contact
// force and the stresses agree to 1e-12 of the mean contact force / of p after the same
// 300 steps (walls) or 30 steps (periodic cell) started from the same state.
TEST(DemThreads, OneAndTwoThreadsGiveTheSameContactForcesToRounding) {
  // walls, and the same disks in a periodic cell (pairs across the wrap: the second
  // thread's buffer then also holds the first disks, see fill_scratch_ranges); without its
  // walls the specimen relaxes within a few hundred steps, so the periodic case runs 30
  for (const Boundary b : {Boundary::walls, Boundary::periodic}) {
    Simulation s1 = held_specimen(1, b), s2 = held_specimen(2, b);
    const int steps = b == Boundary::walls ? 300 : 30;
    s1.step(steps, true);
    s2.step(steps, true);
    const auto c1 = s1.contacts(), c2 = s2.contacts();
    ASSERT_GT(c1.size(), 150u);
    ASSERT_EQ(c1.size(), c2.size());
    double fmean = 0;
    for (const auto& c : c1) fmean += c.f_n / static_cast<double>(c1.size());
    ASSERT_GT(fmean, 0);
    double worst = 0;
    for (std::size_t k = 0; k < c1.size(); ++k) {
      ASSERT_EQ(c1[k].id_i, c2[k].id_i);
      ASSERT_EQ(c1[k].id_j, c2[k].id_j);
      worst = std::max({worst, std::fabs(c1[k].f_n - c2[k].f_n), std::fabs(c1[k].f_t - c2[k].f_t)});
    }
    std::cout << to_string(b) << ": contacts " << c1.size() << ", max |f(1 thread) - f(2 threads)| / mean f_n = "
              << worst / fmean << "\n";
    EXPECT_LT(worst, 1e-12 * fmean);
    const double p = std::fabs(s1.measures().lw_xx) + std::fabs(s1.measures().lw_yy);
    EXPECT_NEAR(s2.measures().lw_yy, s1.measures().lw_yy, 1e-12 * p);
    EXPECT_NEAR(s2.measures().lw_xx, s1.measures().lw_xx, 1e-12 * p);
    EXPECT_NEAR(s2.measures().wall_sigma_yy, s1.measures().wall_sigma_yy, 1e-12 * p);
  }
}

TEST(DemScenario, MinStepsAboveMaxStepsIsRejectedNamingTheFieldAndBothValues) {
  // A hold ends at max_steps whatever min_steps says. Expected: stages[i].min_steps above
  // stages[i].max_steps is an InputError naming the file, the field stages[i].min_steps and both
  // values (also against the default max_steps 4e6); the default min_steps (2000) is capped at a
  // smaller given max_steps (the stage ran to max_steps with 2000 as well), and equal values pass.
  json j = small_scenario(50, "/tmp/x");
  j["stages"].push_back({{"type", "isotropic"}, {"name", "hold"}, {"p", 20e3}, {"min_steps", 5000}, {"max_steps", 1000}});
  try {
    parse_scenario(j, "bad.json");
    FAIL() << "min_steps 5000 > max_steps 1000 was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "bad.json");
    EXPECT_EQ(e.field(), "stages[1].min_steps");
    EXPECT_NE(std::string(e.what()).find("value 5000 exceeds stages[1].max_steps = 1000; allowed: min_steps <= max_steps"),
              std::string::npos) << e.what();
  }
  j["stages"][1].erase("max_steps");
  j["stages"][1]["min_steps"] = 5000000;
  try {
    parse_scenario(j, "bad.json");
    FAIL() << "min_steps 5e6 > the default max_steps 4e6 was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "stages[1].min_steps");
    EXPECT_NE(std::string(e.what()).find("value 5000000 exceeds stages[1].max_steps = 4000000 (the default)"),
              std::string::npos) << e.what();
  }
  j["stages"][1].erase("min_steps");
  j["stages"][1]["max_steps"] = 1000;
  EXPECT_EQ(parse_scenario(j, "ok.json").stages[1].min_steps, 1000);
  j["stages"][1]["min_steps"] = 1000;
  EXPECT_EQ(parse_scenario(j, "ok.json").stages[1].min_steps, 1000);
  j["stages"][1].erase("max_steps");
  j["stages"][1].erase("min_steps");
  EXPECT_EQ(parse_scenario(j, "ok.json").stages[1].min_steps, 2000);
}

TEST(DemScenario, WallsPackingRunPeriodicIsCheckedAcrossTheCellEdgesAndWritesNothing) {
  // A '# boundary walls' packing is checked without periodic images when run between walls; a
  // scenario that runs it periodic (specimen.boundary) must check the pairs across the cell's edges
  // (read_packing is given the run's boundary). Expected: two disks
  // 1 mm inside opposite edges of a unit box (2 mm apart through the edge, radii 2.5 mm) are refused
  // by Runner::run naming the packing file and the later line, and no output directory is made
  // (between walls the same packing passed the reader until session 31; now its wall check refuses it).
  const fs::path dir = tmpdir("walls_as_periodic"), packing = dir / "edge.txt", out = dir / "out";
  std::ofstream(packing) << "# box 0 1 0 1\n# boundary walls\n0.001 0.5 0.0025\n0.5 0.5 0.0025\n0.999 0.5 0.0025\n";
  // (between walls the reader refuses it since session 31 too, for the disk 0.4 r from the left wall)
  EXPECT_THROW(read_packing(packing), InputError);
  json j = small_scenario(50, out);
  j["specimen"] = {{"packing", packing.string()}, {"boundary", "periodic"}};
  Runner r(parse_scenario(j, "edge.json"));
  try {
    r.run(false);
    FAIL() << "a pair 2 mm apart across the periodic edge was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), packing.string());
    EXPECT_EQ(e.field(), "line 5");
    EXPECT_NE(std::string(e.what()).find("line 3 (across the periodic boundary) by more than half"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST(DemScenario, PeakForceChainIsDrawnInTheBoxOfThePeakSnapshot) {
  // The peak snapshot is written during the shear stage, its picture at the end of the stage.
  // Expected: the xrange/yrange of <name>_shear_peak.forcechain.gp are the '# box:' of the peak
  // snapshot's contacts file, printed as the picture prints them (10 digits; exact text), and a
  // --redraw would draw the same; the end snapshot's box differs from it (else the check could not
  // tell them apart). Until session 31 the picture had the box at the end of the stage.
  // 100 disks of the demo preset sheared to 1.2 %, figures on (the .gp script is written also
  // without gnuplot).
  const fs::path dir = tmpdir("peak_box");
  json j = test::reduced_preset("demo", "pk", 100, 1, dir);
  j["output"]["figures"] = true;
  json& sh = j["stages"][j["stages"].size() - 1];
  sh["axial_strain"] = 0.012;
  sh["snapshot_strains"] = json::array();
  sh["snapshot_stress_ratios"] = json::array();
  sh["snapshot_interval"] = 0;
  Runner r(parse_scenario(j, "peak.json"));
  ASSERT_TRUE(r.run(false));
  const fs::path peak = dir / "pk_shear_peak.contacts.csv", end = dir / "pk_shear_end.contacts.csv";
  ASSERT_TRUE(fs::exists(peak));
  const Box bp = snapshot_box(peak), be = snapshot_box(end);
  EXPECT_NE(bp.yhi, be.yhi) << "the peak and end boxes coincide: the test cannot tell them apart";
  std::ostringstream want;
  want << std::setprecision(10) << "set xrange [" << bp.xlo << ":" << bp.xhi << "]\nset yrange [" << bp.ylo << ":"
       << bp.yhi << "]";
  const std::string gp = slurp(dir / "pk_shear_peak.forcechain.gp");
  EXPECT_NE(gp.find(want.str()), std::string::npos) << "want:\n" << want.str() << "\ngot:\n" << gp;
  // the Fig. 3 title names the control with its underscore escaped for gnuplot's enhanced text
  // (until session 31 "constant_p" printed as "constant" with a subscript p)
  const std::string fig3 = slurp(dir / "pk_shear.fig3.gp");
  EXPECT_NE(fig3.find("Biaxial shearing (constant\\_p), paper Fig. 3"), std::string::npos) << fig3.substr(0, 400);
  // the isotropic holds' force chains (stage names iso_<p>kPa) print the stage name as it is: the
  // title is "iso\_<p>kPa end: sigma\_1 ..." minus the escape on sigma_1, whose subscript is meant
  // (until session 32 "iso_5kPa" printed "iso" with a subscript 5)
  int iso_pictures = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    if (f.rfind("pk_iso_", 0) != 0 || f.find("_end.forcechain.gp") == std::string::npos) continue;
    ++iso_pictures;
    const std::string stage = f.substr(3, f.size() - 3 - std::string("_end.forcechain.gp").size());
    const std::string title = "'" + std::string("iso\\_") + stage.substr(4) + " end: sigma_1 = ";
    EXPECT_NE(slurp(e.path()).find(title), std::string::npos) << f << ": no " << title;
  }
  EXPECT_GE(iso_pictures, 1);
  fs::remove_all(dir);
}

TEST(DemScenario, ShearPresetAtThePreparationPressureHasOneHoldAndStagesNameTheExactPressure) {
  // shear_p5 shears at the preparation's pressure: expected stages prep, iso_5kPa (the preparation's
  // hold, with its snapshot), shear, and a valid scenario (until session 31 a second hold iso_5kPa
  // was refused as a duplicate stage name, exit 2). shear_p7.5: the hold iso_7.5kPa and the
  // description "p = 7.5kPa" (were iso_8kPa and "p = 8kPa", kPa rounded).
  auto names = [](const Scenario& s) {
    std::vector<std::string> v;
    for (const auto& g : s.stages) v.push_back(g.name);
    return v;
  };
  Scenario s5;
  ASSERT_NO_THROW(s5 = parse_scenario(preset_json("shear_p5"), "preset shear_p5"));
  EXPECT_EQ(names(s5), (std::vector<std::string>{"prep", "iso_5kPa", "shear"}));
  EXPECT_DOUBLE_EQ(s5.stages[2].p, 5e3);
  EXPECT_TRUE(s5.stages[1].snapshot);
  const json j75 = preset_json("shear_p7.5");
  const Scenario s75 = parse_scenario(j75, "preset shear_p7.5");
  EXPECT_EQ(names(s75), (std::vector<std::string>{"prep", "iso_5kPa", "iso_7.5kPa", "shear"}));
  EXPECT_NE(j75["description"].get<std::string>().find("p = 7.5kPa"), std::string::npos) << j75["description"];
  // whole kPa are named as before
  EXPECT_EQ(names(parse_scenario(preset_json("shear_p50"), "p50")),
            (std::vector<std::string>{"prep", "iso_5kPa", "iso_20kPa", "iso_50kPa", "shear"}));
}

TEST(DemScenario, ANumberBeyondADoubleAndAnEmptyOutputDirectoryAreInputErrorsNamingTheFile) {
  // Expected: "p": 1e400 (nlohmann's out_of_range.406 while parsing) is an InputError naming the
  // scenario file (until session 31 the library's exception, exit 1); "output": {"directory": ""}
  // an InputError naming the file and the field output.directory (was the filesystem's "cannot
  // create directories", exit 1).
  const fs::path dir = tmpdir("overflow"), f = dir / "big.json", g = dir / "empty_out.json";
  std::ofstream(f) << R"({"stages": [{"type": "isotropic", "p": 1e400}]})";
  std::ofstream(g) << R"({"output": {"directory": ""}, "stages": [{"type": "isotropic"}]})";
  try {
    read_scenario(f);
    ADD_FAILURE() << "1e400 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), f.string());
    EXPECT_NE(std::string(e.what()).find("number overflow"), std::string::npos) << e.what();
  }
  try {
    read_scenario(g);
    ADD_FAILURE() << "an empty output.directory accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), g.string());
    EXPECT_EQ(e.field(), "output.directory");
  }
  fs::remove_all(dir);
}

TEST(DemScenario, PeriodicDemoPreparationReachesEquilibriumAndTheCellKeepsZeroMomentum) {
  // The demo preset's preparation and holds in a periodic cell, 200 disks, seed 1 (the gas at rest:
  // total momentum 0). Expected: (a) the preparation ends by its equilibrium criterion (|sigma -
  // 5 kPa| <= 1 % on both axes and unbalanced ratio <= 5e-3 at its last row) before max_steps =
  // 4e6 (measured: step 554000, e 0.2275, Z 2.46); so do the holds; (b) the mass-weighted mean
  // velocity of the disks at the end is below 1e-9 m/s on each axis (measured ~1e-15, rounding).
  // Until session 31: the preparation ran to max_steps (instantaneous p 0-22 kPa, Z 0-0.3 at
  // e 0.193: the gas law's full-rate servo in a cell that opens every contact at once), and the
  // implicit dashpots pumped momentum into the cell: mean velocity (0.180, 0.159) m/s.
  const fs::path dir = tmpdir("periodic_prep");
  json j = test::reduced_preset("demo", "per", 200, 1, dir);
  j["specimen"]["boundary"] = "periodic";
  j["stages"].erase(j["stages"].size() - 1);  // the shear stage: not needed here
  const Scenario sc = parse_scenario(j, "periodic.json");
  Runner r(sc);
  ASSERT_TRUE(r.run(false));
  const CsvTable ts = CsvTable::read(dir / "per.timeseries.csv");
  const auto& stage = ts.column("stage");
  const auto& step = ts.column("step");
  double stage_start = 0;  // the step at which stage k began (the previous stage's last row)
  for (std::size_t k = 0; k < sc.stages.size(); ++k) {
    std::size_t last = ts.n_rows();  // the stage's last row
    for (std::size_t q = 0; q < ts.n_rows(); ++q)
      if (stage[q] == static_cast<double>(k)) last = q;
    ASSERT_LT(last, ts.n_rows()) << "stage " << k << " has no row";
    const StageSpec& g = sc.stages[k];
    EXPECT_LT(step[last] - stage_start, static_cast<double>(g.max_steps)) << g.name << " ran to max_steps";
    stage_start = step[last];
    EXPECT_LE(ts.column("unbalanced_force_ratio")[last], g.unbalanced_tolerance) << g.name;
    EXPECT_NEAR(ts.column("sigma_1_inst")[last], g.p, g.stress_tolerance * g.p) << g.name;
    EXPECT_NEAR(ts.column("sigma_3_inst")[last], g.p, g.stress_tolerance * g.p) << g.name;
  }
  double px = 0, py = 0, m = 0;
  for (const auto& q : r.simulation().particles()) {
    const double mq = q.r * q.r;  // (the density and pi cancel)
    px += mq * q.vx;
    py += mq * q.vy;
    m += mq;
  }
  EXPECT_LT(std::fabs(px / m), 1e-9) << "mean vx " << px / m << " m/s";
  EXPECT_LT(std::fabs(py / m), 1e-9) << "mean vy " << py / m << " m/s";
  fs::remove_all(dir);
}

TEST(DemScenario, WholeValuedFloatsAreAcceptedForIntegerFieldsAndFractionsAreNot) {
  // docs/dem.md writes defaults as 4e6. Expected: "max_steps": 4e6 -> 4000000, "threads": 2.0 -> 2,
  // "seed": 1e3 -> 1000; 4.5 and 1e20 (beyond 2^40) refused naming the field (until session 31
  // every float was refused, "must be an integer").
  json j = small_scenario(50, "/tmp/x");
  j["stages"][0]["max_steps"] = 4e6;
  j["numerics"]["threads"] = 2.0;
  j["specimen"]["seed"] = 1e3;
  const Scenario s = parse_scenario(j, "f.json");
  EXPECT_EQ(s.stages[0].max_steps, 4000000);
  EXPECT_EQ(s.threads, 2);
  EXPECT_EQ(s.generation.seed, 1000u);
  j["stages"][0]["max_steps"] = 4.5;
  expect_input_error(j, "stages[0].max_steps");
  j["stages"][0]["max_steps"] = 1e20;
  expect_input_error(j, "stages[0].max_steps");
  j["stages"][0]["max_steps"] = 1000;
  j["stages"][0]["output_interval"] = 0.5;
  expect_input_error(j, "stages[0].output_interval");
}

TEST(DemScenario, APackingThatCannotBeOpenedNamesTheScenarioFileAndSpecimenPacking) {
  // Expected: Runner::run of a scenario whose specimen.packing does not exist throws an InputError
  // naming the scenario file, the field specimen.packing and the packing's path, and writes no output
  // (until session 31 "<packing>: field 'packing': cannot open the file", naming neither).
  const fs::path dir = tmpdir("missing_packing"), scenario = dir / "s.json", out = dir / "out";
  std::ofstream(scenario) << R"({"specimen": {"packing": "nope.txt"}, "output": {"directory": ")" << out.string()
                          << R"(", "progress": false}, "stages": [{"type": "isotropic"}]})";
  Runner r(read_scenario(scenario));
  try {
    r.run(false);
    ADD_FAILURE() << "a missing packing was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), scenario.string());
    EXPECT_EQ(e.field(), "specimen.packing");
    EXPECT_NE(std::string(e.what()).find("cannot open the packing file '" + (dir / "nope.txt").string() + "' (no such file)"),
              std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST(DemScenario, TheDemoPresetsSnapshotStrainsEndAtItsAxialStrain) {
  // Expected: every snapshot strain of the demo's shear stage <= its axial strain 0.04 (until
  // session 31 the list went to 0.08 and 0.05, 0.06, 0.08 were never written); the shear presets'
  // list (to 0.08 at axial strain 0.10) unchanged.
  const Scenario d = parse_scenario(preset_json("demo"), "demo");
  const StageSpec& sh = d.stages.back();
  ASSERT_FALSE(sh.snapshot_strains.empty());
  EXPECT_LE(sh.snapshot_strains.back(), sh.axial_strain);
  EXPECT_DOUBLE_EQ(sh.snapshot_strains.back(), 0.04);
  EXPECT_DOUBLE_EQ(parse_scenario(preset_json("shear_p50"), "p50").stages.back().snapshot_strains.back(), 0.08);
}
