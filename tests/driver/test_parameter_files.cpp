// Parameter files (material/io): the shipped files load with the paper's
// numbers; malformed and out-of-range files are rejected with an InputError
// naming the file, the field ("section.name") and the allowed range.
//
// Expected values: paper_calibration.json carries kappa = 0.813, n = 0.6,
// M = 0.856, p0 = 50 kPa, e0 = 0.2685 exactly (paper, DESIGN.md);
// mcc_example.json: lambda = 0.077, p0 = 200 kPa (given in kPa, converted),
// e0 = v0 - 1 = 0.788, OCR = p_c0/p0 = 1.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <microplast/io/parameter_file.hpp>
#include <microplast/models/tables.hpp>
#include <microplast/support/error.hpp>

using namespace microplast;

namespace {
const std::string source_dir = MICROPLAST_SOURCE_DIR;

void expect_input_error(const std::string& text, const std::string& field,
                        const std::string& message_part, std::string_view model = {}) {
  try {
    (void)io::parse_material(text, "case.json", model);
    ADD_FAILURE() << "accepted: " << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "case.json");
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(message_part), std::string::npos) << e.what();
  }
}

const char* mcc_ok = R"({"model": "modified_cam_clay",
  "parameters": {"lambda": 0.1, "kappa": 0.02, "M": 1.0, "nu": 0.3, "e_N": 1.2}})";

std::string mcc_with(const std::string& extra) {
  return R"({"model": "modified_cam_clay", "parameters": {"lambda": 0.1, "kappa": 0.02, "M": 1.0,
    "nu": 0.3, "e_N": 1.2)" + extra + "}}";
}
}  // namespace

TEST(ParameterFiles, PaperCalibrationCarriesThePapersNumbersForBothModels) {
  const std::string file = source_dir + "/material/data/paper_calibration.json";
  const io::MaterialSpec micro = io::load_material(file);
  EXPECT_EQ(micro.model, "microstructural");
  EXPECT_EQ(micro.kind, io::FileKind::calibration);
  EXPECT_EQ(micro.source, "paper");
  EXPECT_DOUBLE_EQ(micro.parameters.at("kappa"), 0.813);
  EXPECT_DOUBLE_EQ(micro.parameters.at("n"), 0.6);
  EXPECT_DOUBLE_EQ(micro.parameters.at("flow_rule"), 1.0);   // stress_dilatancy
  EXPECT_DOUBLE_EQ(micro.parameters.at("invariants"), 0.0);  // plane_2d
  EXPECT_DOUBLE_EQ(micro.initial_mean_stress, 50e3);
  EXPECT_DOUBLE_EQ(micro.initial.void_ratio, 0.2685);
  EXPECT_DOUBLE_EQ(micro.initial.stress[0], -50e3);
  const io::MaterialSpec mcc = io::load_material(file, "modified_cam_clay");
  EXPECT_DOUBLE_EQ(mcc.parameters.at("M"), 0.856);
  EXPECT_NO_THROW((void)io::build_model(mcc));
  EXPECT_NO_THROW((void)io::build_model(micro));
}

TEST(ParameterFiles, MccExampleConvertsUnitsAndInitialState) {
  const io::MaterialSpec s = io::load_material(source_dir + "/material/data/mcc_example.json");
  EXPECT_EQ(s.model, "modified_cam_clay");
  EXPECT_DOUBLE_EQ(s.parameters.at("lambda"), 0.077);
  EXPECT_DOUBLE_EQ(s.initial_mean_stress, 200e3);
  EXPECT_NEAR(s.initial.void_ratio, 0.788, 1e-12);
  EXPECT_DOUBLE_EQ(s.initial.overconsolidation_ratio, 1.0);
  EXPECT_DOUBLE_EQ(s.parameters.at("invariants"), 1.0);
  EXPECT_EQ(s.integration.integrator, IntegratorKind::implicit_backward_euler);
}

TEST(ParameterFiles, MalformedAndOutOfRangeFilesNameTheField) {
  expect_input_error("{\"model\": ", "(syntax)", "not valid JSON");
  expect_input_error("[1, 2]", "(top level)", "object");
  expect_input_error(R"({"parameters": {}})", "model", "missing");
  expect_input_error(R"({"model": "drucker_prager", "parameters": {}})", "model", "allowed");
  expect_input_error(mcc_with(R"(, "lamda": 0.1)"), "parameters.lamda", "allowed: lambda");
  expect_input_error(R"({"model": "modified_cam_clay", "parameters": {"lambda": 1.5, "kappa": 0.02,
    "M": 1.0, "nu": 0.3, "e_N": 1.2}})", "parameters.lambda", "(0, 1)");
  expect_input_error(mcc_with(R"(, "p_min": -1)"), "parameters.p_min", "outside the allowed range");
  expect_input_error(mcc_with(R"(, "invariants": "4d")"), "parameters.invariants", "plane_2d, 3d");
  expect_input_error(R"({"model": "modified_cam_clay", "parameters": {"lambda": 0.1,
    "kappa": {"value": 0.02, "unit": "Pa"}, "M": 1.0, "nu": 0.3, "e_N": 1.2}})",
                     "parameters.kappa.unit", "does not match");
  expect_input_error(R"({"model": "modified_cam_clay", "parameters": {"lambda": 0.1,
    "kappa": {"unit": "1"}, "M": 1.0, "nu": 0.3, "e_N": 1.2}})", "parameters.kappa", "value");
  expect_input_error(R"({"model": "modified_cam_clay", "parameters": {"lambda": 0.1,
    "kappa": "small", "M": 1.0, "nu": 0.3, "e_N": 1.2}})", "parameters.kappa", "number");
  expect_input_error(R"({"model": "modified_cam_clay", "parameters": {"lambda": 0.1, "kappa": 0.02,
    "nu": 0.3, "e_N": 1.2}})", "parameters.M", "missing");
  // The model's own cross-check (kappa < lambda) is reported with the file and the field (session 36:
  // the section alone before).
  expect_input_error(R"({"model": "modified_cam_clay", "parameters": {"lambda": 0.1, "kappa": 0.2,
    "M": 1.0, "nu": 0.3, "e_N": 1.2}})", "parameters.kappa", "kappa");
  // Initial state.
  expect_input_error(std::string(mcc_ok).insert(std::string(mcc_ok).size() - 1,
                                                R"(, "initial_state": {"p0": 1e5, "ocr": 0.5})"),
                     "initial_state.ocr", "[1, 1000000]");
  expect_input_error(std::string(mcc_ok).insert(std::string(mcc_ok).size() - 1,
                                                R"(, "initial_state": {"p0": 1e5, "p_c0": 5e4})"),
                     "initial_state.p_c0", "below p0");
  expect_input_error(std::string(mcc_ok).insert(std::string(mcc_ok).size() - 1,
                                                R"(, "initial_state": {"p0": -5})"),
                     "initial_state.p0", "value -5 outside the allowed range (0, 1e+10] Pa");
  // p0's upper bound is io::max_initial_mean_stress (1e10 Pa), --p0's too: 1e10 is accepted, the next
  // double above refused (with the 17 digits that tell it from the bound)
  EXPECT_NO_THROW((void)io::parse_material(std::string(mcc_ok).insert(std::string(mcc_ok).size() - 1,
                                                                      R"(, "initial_state": {"p0": 1e10})"),
                                           "case.json"));
  expect_input_error(std::string(mcc_ok).insert(std::string(mcc_ok).size() - 1,
                                                R"(, "initial_state": {"p0": 10000000000.000002})"),
                     "initial_state.p0", "value 10000000000.000002 outside the allowed range (0, 1e+10] Pa");
  expect_input_error(std::string(mcc_ok).insert(std::string(mcc_ok).size() - 1,
                                                R"(, "integration": {"integrator": "rk4"})"),
                     "integration.integrator", "forward_euler");
  expect_input_error(std::string(mcc_ok).insert(std::string(mcc_ok).size() - 1, R"(, "colour": 1)"),
                     "colour", "unknown field");
  // Calibration files.
  expect_input_error(R"({"schema": "microplast.calibration", "schema_version": 2})", "schema_version",
                     "version 1");
  expect_input_error(R"({"schema": "microplast.calibration", "schema_version": 1,
    "modified_cam_clay": {"lambda": 0.1, "kappa": 0.02, "M": 1, "nu": 0.3, "e_N": 1}})",
                     "microstructural", "missing");
  expect_input_error(R"({"schema": "microplast.calibration", "microstructural": {"kappa": 0.813,
    "n": 1.6}})", "microstructural.n", "(0, 1]");
  expect_input_error(R"({"schema": "microplast.calibration", "reference_state": {"q0": 1},
    "modified_cam_clay": {"lambda": 0.1, "kappa": 0.02, "M": 1, "nu": 0.3, "e_N": 1}})",
                     "reference_state.q0", "unknown field", "modified_cam_clay");
  expect_input_error(mcc_ok, "model", "requested", "microstructural");
}

TEST(ParameterFiles, OptionStringsAndKpaUnitsMapToTheModelsCodes) {
  const auto s = io::parse_material(R"({"model": "microstructural", "parameters": {
      "kappa": 0.813, "n": 0.6, "N_ref": 3.6, "p_ref": {"value": 50, "unit": "kPa"}, "beta": 0.0135,
      "h_N": 2.14, "K_ref": {"value": 31.7, "unit": "MPa"}, "m_K": 0.5, "nu": 0.2, "phi_cs_deg": 16,
      "flow_rule": "associated", "invariants": "3d"}})", "ok.json");
  EXPECT_DOUBLE_EQ(s.parameters.at("flow_rule"), 0.0);
  EXPECT_DOUBLE_EQ(s.parameters.at("invariants"), 1.0);
  EXPECT_DOUBLE_EQ(s.parameters.at("p_ref"), 50e3);
  EXPECT_DOUBLE_EQ(s.parameters.at("K_ref"), 31.7e6);
}

TEST(ParameterFiles, CalibrationSchemaDocNamesEveryTableParameter) {
  // docs/calibration_schema.md: "The models' own parameter tables are the
  // authority; this page must agree with them (a test checks the names)."
  std::ifstream in(source_dir + "/docs/calibration_schema.md");
  ASSERT_TRUE(in);
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  for (const char* m : {"microstructural", "modified_cam_clay"})
    for (const auto& info : models::parameter_infos(m))
      EXPECT_NE(doc.find("| `" + std::string(info.name) + "` |"), std::string::npos)
          << m << " parameter " << info.name << " is not in docs/calibration_schema.md";
}

// Session 31 (user audit, item 6): the models' own messages print a value as given (the shortest
// %g that reads back as it; std::to_string printed kappa = -1e-7 as "-0.000000" and
// 0.0100000001 as "0.010000", equal to lambda). Expected texts exactly as below.
TEST(ParameterFiles, ModelMessagesPrintTheValueAsGiven) {
  auto message = [](std::string_view model, const ParameterSet& p) -> std::string {
    try {
      (void)make_model(model, p);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(accepted)";
  };
  const ParameterSet mcc = {{"lambda", 0.01}, {"kappa", 0.0100000001}, {"M", 1.0}, {"nu", 0.3}, {"e_N", 1.2}};
  EXPECT_EQ(message("modified_cam_clay", mcc), "parameter 'kappa' = 0.0100000001 must be smaller than 'lambda' = 0.01");
  ParameterSet bad = mcc;
  bad["kappa"] = -1e-7;
  EXPECT_EQ(message("modified_cam_clay", bad).rfind("model 'modified_cam_clay': parameter 'kappa' = -1e-07 outside its range (0, 1)", 0), 0u)
      << message("modified_cam_clay", bad);
}

// A value just outside its range is printed as given (io's format_number is format_exact, the
// shortest %g that reads back as the value): with 6 digits "nu": 0.5000001 was refused as "value 0.5
// outside the allowed range [0, 0.5)", and p_c0 = 99999.9999 as "value 100000 below p0 = 100000".
// Expected texts exactly as below (the bounds are the constants printed before).
TEST(ParameterFiles, ValuesJustOutsideTheirRangeArePrintedAsGivenNotAsTheBound) {
  expect_input_error(R"({"model": "modified_cam_clay", "parameters": {"lambda": 0.1, "kappa": 0.02, "M": 1.0,
    "nu": 0.5000001, "e_N": 1.2}})",
                     "parameters.nu", "value 0.5000001 outside the allowed range [0, 0.5) 1");
  auto with = [](const std::string& extra) {
    return std::string(mcc_ok).insert(std::string(mcc_ok).size() - 1, extra);
  };
  expect_input_error(with(R"(, "initial_state": {"p0": 1e5, "e0": 10.0000001})"), "initial_state.e0",
                     "value 10.0000001 outside the allowed range (0, 10] 1");
  expect_input_error(with(R"(, "initial_state": {"p0": 1e5, "v0": 11.0000001})"), "initial_state.v0",
                     "value 11.0000001 outside the allowed range 1 + e0, e0 in (0, 10] 1");
  expect_input_error(with(R"(, "initial_state": {"p0": 1e5, "p_c0": 99999.9999})"), "initial_state.p_c0",
                     "value 99999.9999 below p0 = 100000 Pa");
  expect_input_error(with(R"(, "integration": {"yield_tolerance": 0.0100000001})"), "integration.yield_tolerance",
                     "value 0.0100000001 outside the allowed range (0, 0.01] 1");
}

// A calibration file may give original Cam-clay its own section (parse_material reads
// "original_cam_clay" when the file has it, else "modified_cam_clay"). The model's cross-check
// (kappa < lambda) names the section the numbers came from. Expected: kappa 0.2 > lambda 0.1 in an
// original_cam_clay section -> InputError on field "original_cam_clay.kappa" (until session 33 build_model
// named "modified_cam_clay", a section this file does not have; until session 36 the section alone).
TEST(ParameterFiles, ModelCrossCheckNamesTheCalibrationSectionTheParametersCameFrom) {
  const std::string text = R"({"schema": "microplast.calibration",
    "original_cam_clay": {"lambda": 0.1, "kappa": 0.2, "M": 1.0, "nu": 0.3, "e_N": 1.2, "invariants": "3d"}})";
  expect_input_error(text, "original_cam_clay.kappa", "kappa", "original_cam_clay");
}
