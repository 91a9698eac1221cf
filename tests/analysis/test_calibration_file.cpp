// The calibration file (calibration/analysis/calibration_file).
//
// Expected: a file written and read back is identical (operator==, every
// field incl. fits and provenance); every malformed or out-of-range file is
// rejected with InputError whose field() is the JSON path of the offending
// entry (exact string); the parameter names and bounds of this loader are
// those of the tables in docs/calibration_schema.md (exact names) and the
// bounds and defaults those of the material models' parameter tables.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <regex>
#include <set>

#include <unistd.h>

#include "microplast/analysis/calibration_file.hpp"
#include "microplast/models/tables.hpp"
#include "microplast/support/error.hpp"

using namespace microplast::analysis;
using nlohmann::json;

namespace {
Calibration sample() {
  Calibration c;
  c.provenance.source = "dem";
  c.provenance.scenario = "paper_constant_p";
  c.provenance.seed = 7;
  c.provenance.disks = 5651;
  c.provenance.software_version = "0.1.0+test";
  c.provenance.date = "2026-12-13T20:00:00Z";
  c.provenance.notes = "test";
  c.provenance.data_files = {"iso.csv", "shear.csv"};
  auto P = [](double v, const char* u) { Parameter p; p.value = v; p.unit = u; return p; };
  c.reference_state = {{"p0", P(50e3, "Pa")}, {"e0", P(0.2685, "1")}, {"N0", P(3.9, "1")}};
  c.microstructural = {{"kappa", P(0.813, "1")}, {"n", P(0.6, "1")},     {"N_ref", P(3.9, "1")},
                       {"p_ref", P(50e3, "Pa")}, {"beta", P(0.05, "1")}, {"h_N", P(2.0, "1")},
                       {"K_ref", P(2e7, "Pa")},  {"m_K", P(0.5, "1")},   {"nu", P(0.2, "1")},
                       {"phi_cs_deg", P(20.0, "deg")}, {"p_min", P(1.0, "Pa")}};
  c.microstructural["kappa"].ci95 = std::array<double, 2>{0.7, 0.9};
  c.microstructural["kappa"].r2 = 0.98;
  c.microstructural["kappa"].source = "eq7 a / eq8 b";
  c.modified_cam_clay = {{"lambda", P(0.01, "1")}, {"kappa", P(0.002, "1")}, {"M", P(0.856, "1")},
                         {"nu", P(0.2, "1")},      {"e_N", P(0.30, "1")},    {"p_min", P(1.0, "Pa")}};
  c.fits = {{"eq7", {{"a", {{"value", 0.009755}, {"ci95", {0.009, 0.010}}}}, {"n", 0.6}, {"r2", 0.99}}},
            {"eq8", {{"b_per_bin", 0.43}, {"b_total", 0.012}}}};
  return c;
}

std::string rejected_field(const json& j) {
  try {
    calibration_from_json(j, "bad.json");
  } catch (const microplast::InputError& e) {
    EXPECT_EQ(e.file(), "bad.json");
    return e.field();
  }
  return "(accepted)";
}
}  // namespace

TEST(CalibrationFile, RoundTripIsExact) {
  const Calibration c = sample();
  const auto path = std::filesystem::temp_directory_path() / ("mp_cal_" + std::to_string(::getpid()) + ".json");
  save_calibration(c, path);
  const Calibration back = load_calibration(path);
  EXPECT_TRUE(back == c);
  EXPECT_EQ(back.microstructural.at("kappa").value, 0.813);
  EXPECT_EQ((*back.microstructural.at("kappa").ci95)[1], 0.9);
  std::filesystem::remove(path);
}

TEST(CalibrationFile, MalformedAndOutOfRangeFilesNameTheField) {
  const json good = to_json(sample());
  EXPECT_EQ(rejected_field(good), "(accepted)");
  const std::vector<std::pair<std::string, std::function<void(json&)>>> cases = {
      {"microstructural.kappa.value", [](json& j) { j["microstructural"]["kappa"]["value"] = 20.0; }},
      {"microstructural.kappa.value", [](json& j) { j["microstructural"]["kappa"]["value"] = 0.0; }},
      {"microstructural.nu.value", [](json& j) { j["microstructural"]["nu"]["value"] = 0.5; }},
      {"microstructural.m_K.value", [](json& j) { j["microstructural"]["m_K"]["value"] = -0.1; }},
      {"microstructural.n", [](json& j) { j["microstructural"]["n"] = 1.5; }},
      {"microstructural.h_N", [](json& j) { j["microstructural"].erase("h_N"); }},
      {"microstructural.kapa", [](json& j) { j["microstructural"]["kapa"] = 1.0; }},
      {"microstructural.K_ref.unit", [](json& j) { j["microstructural"]["K_ref"]["unit"] = "kPa"; }},
      {"microstructural.kappa.ci95", [](json& j) { j["microstructural"]["kappa"]["ci95"] = {0.9, 1.0}; }},
      {"microstructural.kappa.r2", [](json& j) { j["microstructural"]["kappa"]["r2"] = 1.5; }},
      {"microstructural.flow_rule", [](json& j) { j["microstructural"]["flow_rule"] = "plastic"; }},
      {"microstructural.kappa.value", [](json& j) { j["microstructural"]["kappa"]["value"] = "0.8"; }},
      {"modified_cam_clay.kappa", [](json& j) { j["modified_cam_clay"]["kappa"]["value"] = 0.02; }},
      {"modified_cam_clay.M.value", [](json& j) { j["modified_cam_clay"]["M"]["value"] = 3.5; }},
      {"reference_state.e0.value", [](json& j) { j["reference_state"]["e0"]["value"] = -1.0; }},
      {"provenance.date", [](json& j) { j["provenance"]["date"] = "13 Dec 2026"; }},
      {"provenance.source", [](json& j) { j["provenance"]["source"] = "guess"; }},
      {"provenance.disks", [](json& j) { j["provenance"]["disks"] = 0; }},
      {"provenance.software_version", [](json& j) { j["provenance"].erase("software_version"); }},
      {"schema_version", [](json& j) { j["schema_version"] = 2; }},
      {"schema", [](json& j) { j["schema"] = "other"; }},
      {"fits.eq7", [](json& j) { j["fits"].erase("eq7"); }},
      {"fits.eq8.b_total", [](json& j) { j["fits"]["eq8"]["b_total"] = -0.01; }},
      {"fits.eq7.n", [](json& j) { j["fits"]["eq7"]["n"] = 0.0; }},
      {"fits.extra.x", [](json& j) { j["fits"]["extra"] = {{"x", nullptr}}; }},
      {"surprise", [](json& j) { j["surprise"] = 1; }},
      // the optional tip fade: bounds (0, 0.1]
      {"microstructural.eta_fade.value", [](json& j) { j["microstructural"]["eta_fade"]["value"] = 0.0; }},
      {"microstructural.eta_fade.value", [](json& j) { j["microstructural"]["eta_fade"]["value"] = 0.2; }},
  };
  for (const auto& [field, mutate] : cases) {
    json j = good;
    mutate(j);
    EXPECT_EQ(rejected_field(j), field) << j.dump().substr(0, 200);
  }
}

// Expected: microstructural.eta_fade is optional (docs/calibration_schema.md):
// a file without it loads with no entry (the material model applies its
// default), a file with 0.1 (the upper bound, closed) loads that value exactly.
TEST(CalibrationFile, OptionalTipFadeIsAcceptedWhenGivenAndAbsentWhenLeftOut) {
  json j = to_json(sample());
  EXPECT_EQ(calibration_from_json(j, "a.json").microstructural.count("eta_fade"), 0u);
  j["microstructural"]["eta_fade"] = {{"value", 0.1}, {"unit", "1"}};
  EXPECT_EQ(calibration_from_json(j, "b.json").microstructural.at("eta_fade").value, 0.1);
}

// Expected: the model sections are checked against the material models' own
// parameter tables (material/core tables.cpp), not a copy: for every numeric
// row of models::parameter_specs("microstructural") and ("modified_cam_clay"),
// the nearest double outside each finite bound is rejected with the field
// "<section>.<name>.value", a closed bound itself is accepted, and a row with
// a default (p_min, eta_fade) may be left out (no entry: the model applies
// its default) while a row without one may not ("<section>.<name>").
TEST(CalibrationFile, ModelSectionsFollowTheMaterialParameterTables) {
  const json good = to_json(sample());
  int checked = 0;
  for (const auto& [section, model] : {std::pair<std::string, std::string>{"microstructural", "microstructural"},
                                       {"modified_cam_clay", "modified_cam_clay"}}) {
    for (const microplast::models::ParameterSpec& row : microplast::models::parameter_specs(model)) {
      if (row.integer) continue;  // option codes are strings in the file
      const std::string name(row.info.name), field = section + "." + name;
      const double inf = std::numeric_limits<double>::infinity();
      // bounds as written (open bounds are stored as the nearest double inside)
      const double lo = row.lower_open ? std::nextafter(row.info.lower, -inf) : row.info.lower;
      const double hi = row.upper_open && std::isfinite(row.info.upper) ? std::nextafter(row.info.upper, inf)
                                                                          : row.info.upper;
      auto with = [&](double v) {
        json j = good;
        j[section][name] = {{"value", v}, {"unit", std::string(row.info.unit)}};
        return j;
      };
      EXPECT_EQ(rejected_field(with(row.lower_open ? lo : std::nextafter(lo, -inf))), field + ".value") << name;
      ++checked;
      if (std::isfinite(hi)) {
        EXPECT_EQ(rejected_field(with(row.upper_open ? hi : std::nextafter(hi, inf))), field + ".value") << name;
        ++checked;
      }
      const bool cross_checked = section == "modified_cam_clay" && (name == "kappa" || name == "lambda");
      if (!cross_checked) {
        if (!row.lower_open) {
          EXPECT_EQ(rejected_field(with(lo)), "(accepted)") << name << " = " << lo;
        }
        if (std::isfinite(hi) && !row.upper_open) {
          EXPECT_EQ(rejected_field(with(hi)), "(accepted)") << name << " = " << hi;
        }
      }
      json without = good;
      without[section].erase(name);
      if (std::isnan(row.default_value)) {
        EXPECT_EQ(rejected_field(without), field) << name << " is required";
      } else {
        EXPECT_EQ(rejected_field(without), "(accepted)") << name << " has a default";
        const Calibration c = calibration_from_json(without, "w.json");
        EXPECT_EQ((section == "microstructural" ? c.microstructural : c.modified_cam_clay).count(name), 0u);
      }
    }
  }
  EXPECT_GE(checked, 25) << "every numeric row of both tables, lower and finite upper bounds";
}

TEST(CalibrationFile, SyntaxErrorAndMissingFileAreInputErrors) {
  const auto path = std::filesystem::temp_directory_path() / ("mp_bad_" + std::to_string(::getpid()) + ".json");
  std::ofstream(path) << "{ \"schema\": ";
  EXPECT_THROW(load_calibration(path), microplast::InputError);
  std::filesystem::remove(path);
  EXPECT_THROW(load_calibration(path), microplast::InputError);
}

TEST(CalibrationFile, ParameterNamesAreThoseOfTheSchemaPage) {
  std::ifstream in(MICROPLAST_SCHEMA_DOC);
  ASSERT_TRUE(in) << MICROPLAST_SCHEMA_DOC;
  // Rows of the two tables: | `name` | unit | bounds | meaning |
  std::set<std::string> micro, mcc;
  std::string line;
  int table = 0;
  const std::regex row(R"(^\| `([A-Za-z_0-9]+)` \| ([^|]+) \|)");
  while (std::getline(in, line)) {
    if (line.find("## Meaning of the microstructural") == 0) table = 1;
    if (line.find("## Modified Cam-clay") == 0) table = 2;
    std::smatch m;
    if (table && std::regex_search(line, m, row)) {
      const std::string name = m[1], unit = m[2];
      if (unit.find("–") != std::string::npos) continue;  // string-valued options
      (table == 1 ? micro : mcc).insert(name);
    }
  }
  std::set<std::string> ours_micro, ours_mcc;
  for (const auto& s : microstructural_specs()) ours_micro.insert(s.name);
  for (const auto& s : cam_clay_specs()) ours_mcc.insert(s.name);
  EXPECT_EQ(micro, ours_micro);
  EXPECT_EQ(mcc, ours_mcc);
}

// Session 31 (user audit, item 6): an out-of-range value is printed as given, the shortest %g that
// reads back as it (std::to_string's %f printed kappa = -1e-7 as "-0.000000" and 0.5000000001 as
// "0.500000", both read as in range or as zero). Expected messages, exactly as below.
TEST(CalibrationFile, OutOfRangeMessagesPrintTheValueAsGiven) {
  const json good = to_json(sample());
  auto message = [](const json& j) -> std::string {
    try {
      calibration_from_json(j, "bad.json");
    } catch (const microplast::InputError& e) {
      return e.what();
    }
    return "(accepted)";
  };
  json j = good;
  j["microstructural"]["kappa"]["value"] = -1e-7;
  EXPECT_EQ(message(j), "bad.json: field 'microstructural.kappa.value': -1e-07 is outside the allowed range (0, 10] "
                        "(kappa of eq. (10) (= a/b of eqs. 7 and 8))");
  j = good;
  j["microstructural"]["kappa"] = -1e-7;  // a bare number: the other message of parse_parameter
  EXPECT_EQ(message(j), "bad.json: field 'microstructural.kappa': -1e-07 is outside the allowed range (0, 10] "
                        "(kappa of eq. (10) (= a/b of eqs. 7 and 8))");
  j = good;
  j["microstructural"]["nu"]["value"] = 0.5000000001;
  EXPECT_NE(message(j).find("'microstructural.nu.value': 0.5000000001 is outside the allowed range [0, 0.5)"),
            std::string::npos)
      << message(j);
  j = good;
  j["modified_cam_clay"]["lambda"]["value"] = 0.0123456789;
  j["modified_cam_clay"]["kappa"]["value"] = 0.02;
  EXPECT_EQ(message(j), "bad.json: field 'modified_cam_clay.kappa': must be below lambda (0.0123456789)");
}

// critical_state_warning, the one text of `validate` and `run` (session 31's audit: run wrote such a
// file without a word). Expected: with the stress_dilatancy flow rule, a phi_cs at or above
// asin(1/3) = 19.471220634490692 deg warns with exactly this text, naming the file and the field,
// both numbers with 6 digits, or with 17 where 6 read the same; just below (limit - 1e-9 deg, and
// 19.4712 + 1e-9 deg, which is still 2.06e-5 deg below the limit) and with the associated flow rule
// nothing ("").
TEST(CriticalStateWarning, NamesTheFileAndFieldWhenPhiCsIsAtOrAboveAsinOneThird) {
  const double limit = std::asin(1.0 / 3.0) * 180.0 / std::numbers::pi;
  Calibration c = sample();
  ASSERT_EQ(c.micro_flow_rule, "stress_dilatancy");
  const std::string tail =
      " deg, the largest phi_cs for which the stress_dilatancy flow rule has a critical state "
      "(docs/models/stress_dilatancy.md, 'Where dilatancy vanishes'): sheared, the model contracts without end";
  auto warning = [&](double phi) {
    c.microstructural["phi_cs_deg"].value = phi;
    return critical_state_warning(c, "out/calibration.json");
  };
  EXPECT_EQ(warning(25.0), "out/calibration.json: field 'microstructural.phi_cs_deg': value 25 deg is not below 19.4712" + tail);
  EXPECT_EQ(warning(limit + 1e-9),
            "out/calibration.json: field 'microstructural.phi_cs_deg': value 19.471220635490692 deg is not below 19.471220634490692" + tail);
  EXPECT_EQ(warning(limit), "out/calibration.json: field 'microstructural.phi_cs_deg': value 19.471220634490692 deg is not below 19.471220634490692" + tail);
  EXPECT_EQ(warning(limit - 1e-9), "");
  EXPECT_EQ(warning(19.4712 + 1e-9), "");
  EXPECT_EQ(warning(8.52), "");
  c.micro_flow_rule = "associated";
  EXPECT_EQ(warning(25.0), "");
}
