#pragma once
// The paper-calibration models, one fixture for microplast-accuracy,
// tests/accuracy and tests/driver: material/data/paper_calibration.json
// (hand-written from the paper's numbers; docs/parameter_files.md) read by
// microplast_io, the project model built from it by make_model, and the
// reference rate equations (rate_model.hpp) given the same numbers.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "microplast/accuracy/rate_model.hpp"
#include "microplast/io/parameter_file.hpp"
#include "microplast/model.hpp"

namespace microplast::accuracy {

struct PaperModel {
  std::string name;              ///< "microstructural" or "mcc"
  io::MaterialSpec spec;         ///< as read from the file (parameters, initial state)
  std::unique_ptr<Model> model;  ///< make_model(spec.model, spec.parameters)
  std::unique_ptr<RateModel> rates;  ///< the same numbers for the reference
};

/// material/data/paper_calibration.json of the source tree.
std::filesystem::path paper_calibration_file();

/// `name`: "microstructural" or "mcc" (= modified_cam_clay). flow_rule >= 0
/// overrides the file's microstructural flow rule (0 associated, 1
/// stress-dilatancy). Throws InputError for a bad file or name.
PaperModel paper_model(const std::string& name, int flow_rule = -1,
                       const std::filesystem::path& file = paper_calibration_file());

/// Both, microstructural first.
std::vector<PaperModel> paper_models(int flow_rule = -1,
                                     const std::filesystem::path& file = paper_calibration_file());

/// Reference parameters from a model's ParameterSet (names of the parameter tables).
MicrostructuralParameters microstructural_rate_parameters(const ParameterSet& p);
CamClayParameters cam_clay_rate_parameters(const ParameterSet& p);

}  // namespace microplast::accuracy
