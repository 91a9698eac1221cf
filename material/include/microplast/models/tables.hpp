#pragma once
// Parameter and state tables of every model: the single source of the
// parameter names, units, bounds and defaults (validation in make_model),
// the STATEV layout, the CSV column names and the docs tables
// (tests/material/test_tables.cpp checks docs/models/*.md against them).
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "microplast/model.hpp"

namespace microplast::models {

/// A parameter row with the openness of its bounds and its default.
/// VariableInfo::lower/upper are inclusive; an open bound is stored there as
/// the nearest double inside the interval, and flagged here for display.
struct ParameterSpec {
  VariableInfo info;
  bool lower_open;
  bool upper_open;
  double default_value;  ///< NaN: required
  bool integer;          ///< numeric option code
};

std::span<const ParameterSpec> parameter_specs(std::string_view model_name);
/// The reference state of a calibration file (p0, e0, N0 and the optional
/// ocr: the state the calibration was made at; docs/calibration_schema.md
/// "reference_state"), with units and bounds. Model-independent; material/io's
/// reader (reference_state, initial_state) and calibration/analysis's loader
/// both check against it. default_value NaN: required in a calibration file.
std::span<const ParameterSpec> reference_state_specs();
/// The upper bound of reference_state_specs()'s p0 [Pa], 10 GPa, beyond any soil; also
/// microplast-point's --p0 and compare's DEM median (io::max_initial_mean_stress). Why this value:
/// material/io/include/microplast/io/parameter_file.hpp (the models' integration, not the driver).
inline constexpr double max_reference_mean_stress = 1e10;
std::span<const VariableInfo> parameter_infos(std::string_view model_name);
std::span<const VariableInfo> state_infos(std::string_view model_name);

/// The model's floor of the mean stress [Pa]: its p_min as a file gives it, else the table's
/// default; 0 for a model without a p_min row (linear_elastic). A start must lie above it: the one
/// rule of material/io's reader (and so microplast-point) and calibration/analysis's reader.
double mean_stress_floor(std::string_view model_name, std::optional<double> given_p_min);

/// "(0, 10]", "[0, 0.5)", "(0, inf)" for a parameter row.
std::string format_bounds(const ParameterSpec& spec);

/// Names accepted by make_model().
std::span<const std::string_view> model_names();

}  // namespace microplast::models
