// Runner::run(..., start_from): a scenario begins from ANOTHER scenario's checkpoint when both share
// the specimen, numerics, material and every stage up to the checkpoint's (docs/dem.md, "--start-from";
// the 5651-disk calibration set runs its common preparation once).
//  - Expected: scenario B (prep 20 kPa, hold 30 kPa, hold 45 kPa) started from the checkpoint that
//    scenario A (prep 20 kPa, hold 30 kPa, hold 60 kPa; other name) wrote inside the 30 kPa hold ends
//    byte-identical to B run from the gas: same time series (every row, including the shared stages)
//    and the same final packing. Exact equality (0 tolerance): the state is copied, not re-created.
//  - Its log line: "started from <file> (another scenario's checkpoint) at step <A's step>, stage 2/3
//    'h1' (time-series stage 1)", exactly.
//  - It can fail: a scenario C whose 30 kPa hold is at 35 kPa (a stage up to the checkpoint's differs)
//    is refused with an InputError naming --start-from, and B from a checkpoint of other numerics
//    (dt_factor) too.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#include "microplast/dem/scenario.hpp"
#include "microplast/support/csv.hpp"
#include "microplast/support/error.hpp"

using namespace microplast;
using namespace microplast::dem;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {
fs::path fresh(const std::string& name) {
  const fs::path p = fs::temp_directory_path() /
                     ("microplast_dem_start_from_" + name + "_" + std::to_string(static_cast<long>(::getpid())));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
json hold(const std::string& name, double p) {
  return {{"type", "isotropic"}, {"name", name}, {"p", p}, {"min_steps", 3000}, {"unbalanced_tolerance", 2e-3},
          {"output_interval", 500}};
}
json scenario(const std::string& name, double p_hold1, double p_hold2, const fs::path& out) {
  json j;
  j["name"] = name;
  j["specimen"] = {{"n_particles", 120}, {"seed", 4}};
  j["output"] = {{"directory", out.string()}, {"vtu", false}, {"figures", false}, {"progress", false}};
  j["numerics"] = {{"checkpoint_interval", 0}};
  j["stages"] = json::array();
  j["stages"].push_back({{"type", "isotropic"}, {"name", "prep"}, {"p", 20e3}, {"max_inertial_number", 2e-2},
                         {"unbalanced_tolerance", 1e-3}, {"stress_tolerance", 0.005}, {"output_interval", 1000}});
  j["stages"].push_back(hold("h1", p_hold1));
  j["stages"].push_back(hold("h2", p_hold2));
  return j;
}
}  // namespace

TEST(DemStartFrom, OtherScenarioCheckpointInASharedStageGivesTheFromScratchRunExactly) {
  const fs::path db = fresh("b"), da = fresh("a"), dc = fresh("c");
  // B from the gas
  Runner b(parse_scenario(scenario("b", 30e3, 45e3, db), "b.json"));
  ASSERT_TRUE(b.run(false));
  // a step in the middle of B's hold h1 (stage 1)
  const CsvTable t = CsvTable::read(db / "b.timeseries.csv");
  double first = -1, last = -1;
  for (std::size_t i = 0; i < t.n_rows(); ++i)
    if (t.at(i, "stage") == 1.0) {
      if (first < 0) first = t.at(i, "step");
      last = t.at(i, "step");
    }
  ASSERT_GT(last, first);
  const auto stop = static_cast<std::int64_t>(0.5 * (first + last));
  // A (other name, other last stage) stopped inside h1: its checkpoint a.checkpoint
  Runner a(parse_scenario(scenario("a", 30e3, 60e3, da), "a.json"));
  EXPECT_FALSE(a.run(false, stop));
  ASSERT_TRUE(fs::exists(da / "a.checkpoint"));
  // B again, from A's checkpoint, in its own directory; its log line names the checkpoint, its step
  // and the stage both as the progress line counts it (2/3) and as the time series does (1), with
  // the stage's name (session 31's wording; until then "stage 2" alone, read against the CSV's 1)
  const std::int64_t at_step = a.simulation().steps_done();
  Runner b2(parse_scenario(scenario("b", 30e3, 45e3, dc), "b.json"));
  testing::internal::CaptureStderr();
  const bool b2_done = b2.run(false, 0, da / "a.checkpoint");
  const std::string log = testing::internal::GetCapturedStderr();
  ASSERT_TRUE(b2_done) << log;
  EXPECT_NE(log.find("microplast-dem: started from " + (da / "a.checkpoint").string() +
                     " (another scenario's checkpoint) at step " + std::to_string(at_step) +
                     ", stage 2/3 'h1' (time-series stage 1)\n"),
            std::string::npos)
      << log;
  EXPECT_EQ(b2.simulation().steps_done(), b.simulation().steps_done());
  EXPECT_EQ(slurp(db / "b.timeseries.csv"), slurp(dc / "b.timeseries.csv"));
  EXPECT_EQ(slurp(db / "b.final_packing.txt"), slurp(dc / "b.final_packing.txt"));
  EXPECT_EQ(slurp(db / "b.elgp.csv"), slurp(dc / "b.elgp.csv"));
  // a scenario whose h1 differs is refused
  const fs::path dc2 = fresh("c2"), dd = fresh("d");
  Runner c(parse_scenario(scenario("c", 35e3, 45e3, dc2), "c.json"));
  try {
    c.run(false, 0, da / "a.checkpoint");
    FAIL() << "no InputError for a different stage before the checkpoint";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "--start-from") << e.what();
  }
  // other numerics are refused
  json jd = scenario("b", 30e3, 45e3, dd);
  jd["numerics"]["dt_factor"] = 0.05;
  Runner d(parse_scenario(jd, "d.json"));
  EXPECT_THROW(d.run(false, 0, da / "a.checkpoint"), InputError);
  for (const auto& p : {db, da, dc, dc2, dd}) fs::remove_all(p);
}

// Expected: a packing whose path holds '|' (the separator of the checkpoint's record of its scenario)
// is read back from that record as one path: scenario B (same packing and preparation, another name)
// starts from scenario A's checkpoint taken in the preparation, and a --resume of A with its
// preparation's p edited is refused naming that p with both values. The run has 2 threads and 1
// stage, and the path 3 tokens: a parse that took the path as 2 tokens would read the threads field
// as the stage count and find it equal (the session-27 review's case). Until session 27 the record
// was split at every '|': B was refused ("does not share this scenario's specimen") and the resume
// refusal said the record was not of this version's layout.
TEST(DemStartFrom, APackingPathWithTheRecordSeparatorIsReadBackAsOnePath) {
  const fs::path dir = fresh("bar"), da = dir / "a", db = dir / "b";
  fs::create_directories(dir / "packs|one");
  const fs::path packing = dir / "packs|one" / "lattice|10x10.txt";
  {
    std::ofstream o(packing);
    o << "# box 0 0.055 0 0.055\n# boundary walls\n";
    for (int i = 0; i < 10; ++i)
      for (int j = 0; j < 10; ++j) o << 0.00275 + 0.0055 * i << " " << 0.00275 + 0.0055 * j << " 0.0025\n";
  }
  auto with_packing = [&](const std::string& name, double p_prep, const fs::path& out) {
    json j = scenario(name, 30e3, 30e3, out);
    j["specimen"] = {{"packing", packing.string()}};
    j["numerics"]["threads"] = 2;
    j["stages"].erase(2);
    j["stages"].erase(1);
    j["stages"][0]["p"] = p_prep;
    return j;
  };
  Runner a(parse_scenario(with_packing("a", 20e3, da), (dir / "a.json").string()));
  EXPECT_FALSE(a.run(false, 400));
  ASSERT_TRUE(fs::exists(da / "a.checkpoint"));
  ASSERT_GE(a.simulation().steps_done(), 400);
  // B, another name: starts from A's checkpoint (stage 1, the preparation, is shared)
  Runner b(parse_scenario(with_packing("b", 20e3, db), (dir / "b.json").string()));
  EXPECT_NO_THROW(EXPECT_FALSE(b.run(false, 800, da / "a.checkpoint")));
  EXPECT_GE(b.simulation().steps_done(), 800);
  // A resumed with its preparation's p edited: the refusal names that p
  Runner a2(parse_scenario(with_packing("a", 25e3, da), (dir / "a.json").string()));
  try {
    a2.run(true);
    FAIL() << "no InputError for a resume with an edited stage";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stages[0].p: checkpoint 20000, scenario 25000"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
