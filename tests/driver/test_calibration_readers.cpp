// The model sections of a calibration file have two readers: material/io
// (microplast-point, the UMAT's PROPS helper, fe_demo, the accuracy study) and,
// where the calibration module is built, calibration/analysis's loader
// (microplast-calibrate validate / run). docs/calibration_schema.md promises
// "a file that passes validate loads everywhere"; both check the one parameter
// table of each model (models::parameter_specs, material/core). These tests
// hold the two to that promise for the model sections, as
// test_reference_state.cpp does for reference_state.
//
// Expected (exact decisions and values, no tolerance):
//  * material/data/paper_calibration.json with microstructural.<row> or
//    modified_cam_clay.<row> set to
//      the row's lower bound        -> accepted iff the bound is closed,
//      just below it                -> rejected,
//      the upper bound (if finite)  -> accepted iff the bound is closed,
//      just above it                -> rejected,
//      the file's own value         -> accepted,
//    by each reader (material/io reading the section's model), a rejection
//    naming "<section>.<row>" (or a part of it). Modified Cam-clay's kappa has
//    one more bound, lambda (kappa < lambda): kappa = lambda (or lambda =
//    kappa) is rejected by both naming modified_cam_clay.kappa, the next double
//    below lambda (above kappa) accepted by both. Before session 36 material/io
//    named only the section ("modified_cam_clay", a model file's "parameters")
//    for that check.
//  * every calibration file the repository ships (schema
//    "microplast.calibration", found under the source tree) that the analysis
//    reader accepts loads in material/io for microstructural and for
//    modified_cam_clay, and every parameter, the two option strings and the
//    reference state come out bit-identical from the two readers.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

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
namespace fs = std::filesystem;

namespace {

const std::string source_dir = MICROPLAST_SOURCE_DIR;

json read_json(const fs::path& file) {
  std::ifstream in(file);
  return json::parse(in);
}

/// "<section>.<row>" or a part of it ("<section>.<row>.value").
bool names_the_row(const std::string& field, const std::string& section, const std::string& row) {
  const std::string f = section + "." + row;
  return field == f || field.rfind(f + ".", 0) == 0;
}

struct Probe {
  double value;
  bool accepted;
  std::string what;
  std::string named = {};  ///< the row a rejection names ("" = the probed row)
};

/// One file, one section's row set to `value`: both readers decide `accepted`, and a rejection names the row.
void expect_both_decide(const json& base, const std::string& section, const std::string& row, const Probe& p,
                        const std::string& unit) {
  json j = base;
  j[section][row] = {{"value", p.value}, {"unit", unit}};
  std::ostringstream label;
  label.precision(17);
  label << section << "." << row << " = " << p.value << " (" << p.what << ")";
  const std::string named = p.named.empty() ? row : p.named;
  const auto io_field = io_rejects(j, section);
  EXPECT_EQ(!io_field.has_value(), p.accepted) << "material/io, " << label.str() << (io_field ? ": " + *io_field : "");
  if (io_field) {
    EXPECT_TRUE(names_the_row(*io_field, section, named)) << *io_field << ", " << label.str();
  }
#ifdef MICROPLAST_TEST_ANALYSIS_READER
  const auto an_field = analysis_rejects(j);
  EXPECT_EQ(!an_field.has_value(), p.accepted) << "calibration/analysis, " << label.str()
                                               << (an_field ? ": " + *an_field : "");
  if (an_field) {
    EXPECT_TRUE(names_the_row(*an_field, section, named)) << *an_field << ", " << label.str();
  }
#endif
}

double value_of(const json& entry) { return entry.is_object() ? entry.at("value").get<double>() : entry.get<double>(); }

}  // namespace

TEST(CalibrationReaders, BothReadersAcceptAndRejectExactlyTheBoundsOfEachModelTable) {
  const json base = read_json(source_dir + "/material/data/paper_calibration.json");
  int checked = 0;
  for (const std::string section : {"microstructural", "modified_cam_clay"}) {
    ASSERT_FALSE(io_rejects(base, section)) << "the paper calibration itself must load for " << section;
    for (const models::ParameterSpec& row : models::parameter_specs(section)) {
      if (row.integer) continue;  // option codes: strings in a calibration file (flow_rule, invariants)
      const std::string name(row.info.name);
      // The nominal bounds (an open bound is stored as the nearest double inside).
      const double lo = row.lower_open ? std::nextafter(row.info.lower, -INFINITY) : row.info.lower;
      const double hi =
          row.upper_open && std::isfinite(row.info.upper) ? std::nextafter(row.info.upper, INFINITY) : row.info.upper;
      // Modified Cam-clay's kappa must also stay below lambda: kappa's upper probes and lambda's probe
      // just above 0 are replaced by the pairs at kappa = lambda below.
      const bool kappa_below_lambda = section == "modified_cam_clay" && name == "kappa";
      const bool lambda_above_kappa = section == "modified_cam_clay" && name == "lambda";
      std::vector<Probe> probes = {{lo, !row.lower_open, "lower bound " + models::format_bounds(row)},
                                   {std::nextafter(lo, -INFINITY), false, "the double below the lower bound"}};
      if (!lambda_above_kappa) probes.push_back({std::nextafter(lo, INFINITY), true, "the double above the lower bound"});
      if (std::isfinite(hi) && !kappa_below_lambda) {
        probes.push_back({hi, !row.upper_open, "upper bound " + models::format_bounds(row)});
        probes.push_back({std::nextafter(hi, INFINITY), false, "the double above the upper bound"});
        probes.push_back({std::nextafter(hi, -INFINITY), true, "the double below the upper bound"});
      }
      if (base[section].contains(name)) probes.push_back({value_of(base[section][name]), true, "the file's value"});
      if (kappa_below_lambda) {
        const double lambda = value_of(base[section]["lambda"]);
        probes.push_back({lambda, false, "kappa = lambda", "kappa"});
        probes.push_back({std::nextafter(lambda, -INFINITY), true, "the double below lambda"});
      }
      if (lambda_above_kappa) {
        const double kappa = value_of(base[section]["kappa"]);
        probes.push_back({kappa, false, "lambda = kappa", "kappa"});
        probes.push_back({std::nextafter(kappa, INFINITY), true, "the double above kappa"});
      }
      for (const Probe& p : probes) {
        expect_both_decide(base, section, name, p, std::string(row.info.unit));
        ++checked;
      }
    }
  }
  // 3 probes per row (2 for lambda), 3 more per finite upper bound (none for kappa), 1 per row the paper
  // file gives, 2 more each for kappa and lambda (kappa < lambda).
  int expected = 0;
  for (const std::string section : {"microstructural", "modified_cam_clay"})
    for (const models::ParameterSpec& row : models::parameter_specs(section)) {
      if (row.integer) continue;
      const std::string name(row.info.name);
      const bool kappa_below_lambda = section == "modified_cam_clay" && name == "kappa";
      const bool lambda_above_kappa = section == "modified_cam_clay" && name == "lambda";
      expected += (lambda_above_kappa ? 2 : 3) + (std::isfinite(row.info.upper) && !kappa_below_lambda ? 3 : 0) +
                  (base[section].contains(name) ? 1 : 0) + (kappa_below_lambda || lambda_above_kappa ? 2 : 0);
    }
  EXPECT_EQ(checked, expected);
  EXPECT_GE(checked, 60);  // the tables are not empty
}

#ifdef MICROPLAST_TEST_ANALYSIS_READER
TEST(CalibrationReaders, EveryShippedCalibrationFileGivesBothReadersTheSameParameters) {
  std::vector<fs::path> files;
  for (auto it = fs::recursive_directory_iterator(source_dir); it != fs::recursive_directory_iterator(); ++it) {
    const fs::path& p = it->path();
    const std::string leaf = p.filename().string();
    if (it->is_directory() && (leaf == ".git" || leaf.rfind("build", 0) == 0 || leaf == "results")) {
      it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file() || p.extension() != ".json") continue;
    std::ifstream in(p);
    std::stringstream text;
    text << in.rdbuf();
    if (text.str().find("\"microplast.calibration\"") != std::string::npos) files.push_back(p);
  }
  // material/data (2), calibration/data (default and its variant), the accuracy study's copy, and the
  // DEM studies' fits under docs/
  ASSERT_GE(files.size(), 5u);
  int compared = 0;
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    const std::string rel = fs::relative(file, source_dir).string();
    analysis::Calibration c;
    try {
      c = analysis::load_calibration(file);
    } catch (const InputError& e) {
      ADD_FAILURE() << rel << ": a shipped calibration file fails validate: " << e.what();
      continue;
    }
    const std::pair<std::string, const std::map<std::string, analysis::Parameter>*> sections[] = {
        {"microstructural", &c.microstructural}, {"modified_cam_clay", &c.modified_cam_clay}};
    for (const auto& [model, params] : sections) {
      io::MaterialSpec spec;
      try {
        spec = io::load_material(file, model);
      } catch (const InputError& e) {
        ADD_FAILURE() << rel << " passes validate but material/io refuses it for " << model << ": " << e.what();
        continue;
      }
      // every numeric parameter, both ways (an optional parameter left out is in neither map)
      std::size_t numeric_in_io = 0;
      for (const auto& [name, value] : spec.parameters) {
        if (io::is_option(name)) continue;
        ++numeric_in_io;
        ASSERT_TRUE(params->count(name)) << rel << ": material/io has " << model << "." << name << ", analysis not";
        EXPECT_EQ(value, params->at(name).value) << rel << ": " << model << "." << name;
      }
      EXPECT_EQ(numeric_in_io, params->size()) << rel << ": " << model;
      // the option strings become the table's codes
      const std::string invariants = model == "microstructural" ? c.micro_invariants : c.mcc_invariants;
      EXPECT_EQ(spec.parameters.at("invariants"), io::option_code("invariants", invariants, rel, model))
          << rel << ": " << model << ".invariants";
      if (model == "microstructural") {
        EXPECT_EQ(spec.parameters.at("flow_rule"), io::option_code("flow_rule", c.micro_flow_rule, rel, model))
            << rel << ": microstructural.flow_rule";
      }
      // the reference state the driver starts from
      EXPECT_EQ(spec.initial_mean_stress, c.reference_state.at("p0").value) << rel << ": reference_state.p0";
      EXPECT_EQ(spec.initial.void_ratio, c.reference_state.at("e0").value) << rel << ": reference_state.e0";
      if (c.reference_state.count("ocr")) {
        EXPECT_EQ(spec.initial.overconsolidation_ratio, c.reference_state.at("ocr").value)
            << rel << ": reference_state.ocr";
      }
      EXPECT_EQ(spec.source, c.provenance.source) << rel;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 2 * static_cast<int>(files.size()));
}
#endif
