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
#ifdef MICROPLAST_TEST_ANALYSIS_READER
#include <microplast/analysis/calibration_file.hpp>
#endif

using namespace microplast;
using nlohmann::json;

namespace {

json paper_calibration() {
  std::ifstream in(std::string(MICROPLAST_SOURCE_DIR) + "/material/data/paper_calibration.json");
  return json::parse(in);
}

/// The field named by the reader's InputError, or nullopt if it accepted the file.
std::optional<std::string> io_rejects(const json& j) {
  try {
    (void)io::parse_material(j.dump(), "case.json", "microstructural");
    return std::nullopt;
  } catch (const InputError& e) {
    return e.field();
  }
}

#ifdef MICROPLAST_TEST_ANALYSIS_READER
std::optional<std::string> analysis_rejects(const json& j) {
  try {
    (void)analysis::calibration_from_json(j, "case.json");
    return std::nullopt;
  } catch (const InputError& e) {
    return e.field();
  }
}
#endif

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
