// The reference state of a calibration file (p0, e0, N0, ocr) has one table of
// units and bounds, models::reference_state_specs() (material/core), and both
// readers follow it: material/io (microplast-point, the UMAT, the accuracy
// study) and, where the calibration module is built, calibration/analysis's
// calibration-file loader (microplast-calibrate).
//
// Expected (exact decisions, no tolerance): material/data/paper_calibration.json
// with reference_state.<row> set to
//   the row's lower bound        -> accepted iff the bound is closed,
//   just below it (-1e-9 |.| - 1e-12) -> rejected,
//   the upper bound (if finite)  -> accepted iff the bound is closed,
//   just above it (+1e-9 |.|)    -> rejected,
//   the file's own value         -> accepted,
// by each reader; a rejection is an InputError naming "reference_state.<row>"
// (or its ".value").
// With the two copies of session 4 (e0 in (0, 10] in material/io, (0, 10) in
// analysis; ocr read by material/io, an unknown key to analysis) the analysis
// reader rejects the paper calibration (its reference_state.ocr) and e0 = 10,
// and the test fails.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include <microplast/io/parameter_file.hpp>
#include <microplast/models/tables.hpp>
#include <microplast/support/error.hpp>

#include "calibration_readers_support.hpp"

using namespace microplast;
using nlohmann::json;
using test::io_rejects;
#ifdef MICROPLAST_TEST_ANALYSIS_READER
using test::analysis_rejects;
#endif

namespace {

json paper_calibration() {
  std::ifstream in(std::string(MICROPLAST_SOURCE_DIR) + "/material/data/paper_calibration.json");
  return json::parse(in);
}

/// "reference_state.<row>" or a part of it ("reference_state.<row>.value").
bool names_the_row(const std::string& field, const std::string& row) {
  const std::string f = "reference_state." + row;
  return field == f || field.rfind(f + ".", 0) == 0;
}

struct Probe {
  double value;
  bool accepted;
  std::string what;
};

}  // namespace

TEST(ReferenceState, BothReadersAcceptAndRejectExactlyTheBoundsOfTheOneTable) {
  const json base = paper_calibration();
  ASSERT_FALSE(io_rejects(base)) << "the paper calibration itself must load";
#ifdef MICROPLAST_TEST_ANALYSIS_READER
  {
    const auto field = analysis_rejects(base);
    ASSERT_FALSE(field) << "the paper calibration itself must load in calibration/analysis; rejected " << *field;
  }
#endif
  const auto table = models::reference_state_specs();
  ASSERT_EQ(table.size(), 4u);
  int checked = 0;
  for (const models::ParameterSpec& row : table) {
    const std::string name(row.info.name);
    ASSERT_TRUE(base["reference_state"].contains(name)) << name;
    // The nominal bounds (an open bound is stored as the nearest double inside).
    const double lo = row.lower_open ? std::nextafter(row.info.lower, -INFINITY) : row.info.lower;
    const double hi = row.upper_open && std::isfinite(row.info.upper) ? std::nextafter(row.info.upper, INFINITY)
                                                                       : row.info.upper;
    std::vector<Probe> probes = {{lo, !row.lower_open, "lower bound"},
                                 {lo - 1e-9 * std::abs(lo) - 1e-12, false, "below the lower bound"}};
    if (std::isfinite(hi)) {
      probes.push_back({hi, !row.upper_open, "upper bound"});
      probes.push_back({hi + 1e-9 * std::abs(hi), false, "above the upper bound"});
    }
    const json& own = base["reference_state"][name];
    probes.push_back({own.is_object() ? own["value"].get<double>() : own.get<double>(), true, "the file's value"});
    for (const Probe& p : probes) {
      json j = base;
      j["reference_state"][name] = {{"value", p.value}, {"unit", std::string(row.info.unit)}};
      const std::string label = name + " = " + std::to_string(p.value) + " (" + p.what + ", table " +
                                models::format_bounds(row) + ")";
      const auto io_field = io_rejects(j);
      EXPECT_EQ(!io_field.has_value(), p.accepted) << "material/io, " << label;
      if (io_field) {
        EXPECT_TRUE(names_the_row(*io_field, name)) << *io_field << ", " << label;
      }
#ifdef MICROPLAST_TEST_ANALYSIS_READER
      const auto an_field = analysis_rejects(j);
      EXPECT_EQ(!an_field.has_value(), p.accepted) << "calibration/analysis, " << label;
      if (an_field) {
        EXPECT_TRUE(names_the_row(*an_field, name)) << *an_field << ", " << label;
      }
#endif
      ++checked;
    }
  }
  EXPECT_EQ(checked, 20);  // p0, e0, N0, ocr: 4 bound probes + own (p0's upper bound 1e10 since session 32)
}

// A start at or below a model's floor of p (its p_min) cannot be integrated: before this check
// every preset of the three shipped files stopped at increment 1 ("global Newton did not converge"
// or "max_iterations after 12 bisections") at p0 = 0.01, 0.1 and, for most presets, 1 Pa = p_min.
// Expected (exact decisions): paper_calibration.json (p_min = 1 Pa in both model sections) with
//   p0 = p_min                        -> rejected by both readers, naming reference_state.p0,
//   p0 = 0.5 p_min                    -> rejected,
//   p0 = the next double above p_min  -> accepted by both,
//   microstructural.p_min left out    -> the table's default is the floor: p0 = default rejected
//                                        (modified_cam_clay.p_min set to half of it: accepted there),
//   modified_cam_clay.p_min = 100 Pa, p0 = 50 Pa -> material/io rejects it for modified_cam_clay,
//                                        accepts it for microstructural; the analysis reader, which
//                                        validates the file for both models, rejects it.
TEST(ReferenceState, BothReadersRefuseAP0AtTheFloorOfPAndTakeOneJustAboveIt) {
  const json base = paper_calibration();
  const double p_min = base["microstructural"]["p_min"]["value"].get<double>();
  ASSERT_EQ(p_min, 1.0);
  ASSERT_EQ(base["modified_cam_clay"]["p_min"]["value"].get<double>(), 1.0);
  auto with_p0 = [&](json j, double p0) {
    j["reference_state"]["p0"] = {{"value", p0}, {"unit", "Pa"}};
    return j;
  };
  struct Case {
    json file;
    bool io_micro, io_mcc, analysis;  // accepted?
    std::string what;
  };
  json no_pmin = base;
  no_pmin["microstructural"].erase("p_min");
  double table_default = NAN;
  for (const models::ParameterSpec& s : models::parameter_specs("microstructural"))
    if (s.info.name == "p_min") table_default = s.default_value;
  ASSERT_TRUE(std::isfinite(table_default));
  no_pmin["modified_cam_clay"]["p_min"] = {{"value", 0.5 * table_default}, {"unit", "Pa"}};  // below p0 there
  json mcc_floor = base;
  mcc_floor["modified_cam_clay"]["p_min"] = {{"value", 100.0}, {"unit", "Pa"}};
  const std::vector<Case> cases = {
      {with_p0(base, p_min), false, false, false, "p0 = p_min"},
      {with_p0(base, 0.5 * p_min), false, false, false, "p0 = 0.5 p_min"},
      {with_p0(base, std::nextafter(p_min, INFINITY)), true, true, true, "p0 just above p_min"},
      {with_p0(no_pmin, table_default), false, true, false, "p0 = the table's default p_min, p_min left out"},
      {with_p0(mcc_floor, 50.0), true, false, false, "p0 = 50 Pa below modified_cam_clay.p_min = 100 Pa"}};
  for (const Case& c : cases) {
    const auto micro = io_rejects(c.file, "microstructural"), mcc = io_rejects(c.file, "modified_cam_clay");
    EXPECT_EQ(!micro.has_value(), c.io_micro) << "material/io, microstructural, " << c.what;
    EXPECT_EQ(!mcc.has_value(), c.io_mcc) << "material/io, modified_cam_clay, " << c.what;
    if (micro) {
      EXPECT_EQ(*micro, "reference_state.p0") << c.what;
    }
    if (mcc) {
      EXPECT_EQ(*mcc, "reference_state.p0") << c.what;
    }
#ifdef MICROPLAST_TEST_ANALYSIS_READER
    const auto an = analysis_rejects(c.file);
    EXPECT_EQ(!an.has_value(), c.analysis) << "calibration/analysis, " << c.what;
    if (an) {
      EXPECT_EQ(*an, "reference_state.p0") << c.what;
    }
#endif
  }
}
