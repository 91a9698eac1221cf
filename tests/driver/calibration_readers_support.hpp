#pragma once
// The two calibration-file readers' decisions, for the tests that hold them to the same tables
// (test_reference_state.cpp: reference_state; test_calibration_readers.cpp: the model sections):
// the field named by the InputError a reader throws, or nullopt if it accepted the file.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include <microplast/io/parameter_file.hpp>
#include <microplast/support/error.hpp>
#ifdef MICROPLAST_TEST_ANALYSIS_READER
#include <microplast/analysis/calibration_file.hpp>
#endif

namespace microplast::test {

/// material/io reading the file for `model`.
inline std::optional<std::string> io_rejects(const nlohmann::json& j, const std::string& model = "microstructural") {
  try {
    (void)io::parse_material(j.dump(), "case.json", model);
    return std::nullopt;
  } catch (const InputError& e) {
    return e.field();
  }
}

#ifdef MICROPLAST_TEST_ANALYSIS_READER
/// calibration/analysis's loader (microplast-calibrate validate), which checks both model sections.
inline std::optional<std::string> analysis_rejects(const nlohmann::json& j) {
  try {
    (void)analysis::calibration_from_json(j, "case.json");
    return std::nullopt;
  } catch (const InputError& e) {
    return e.field();
  }
}
#endif

}  // namespace microplast::test
