#pragma once
// A Model (model.hpp) whose integrate() is the GSL reference of the rate
// equations over the increment: an "exact" integrator. It checks the
// accuracy machinery (driver, error norms, maps) independently of the
// project's integrators, and is the yardstick in tests: its work-precision
// error must sit at the reference tolerance for every step size.
#include "microplast/accuracy/rate_model.hpp"
#include "microplast/accuracy/reference.hpp"
#include "microplast/model.hpp"

namespace microplast::accuracy {

class ReferenceModel final : public Model {
 public:
  ReferenceModel(const RateModel& rates, ReferenceOptions options = {}) : rates_(rates), options_(options) {}
  std::string_view name() const override { return "reference"; }
  std::span<const VariableInfo> parameter_table() const override { return {}; }
  std::span<const VariableInfo> state_table() const override { return {}; }
  ParameterSet parameters() const override { return {}; }
  StateVector initial_state(const InitialConditions& ic) const override;
  Result integrate(const Vector6& stress_n, const StateVector& state_n, const Vector6& strain_increment,
                   const IntegrationOptions& options) const override;
  double yield_value(const Vector6& stress, const StateVector& state) const override;
  Matrix6 elastic_tangent(const Vector6& stress, const StateVector& state) const override;

 private:
  VectorX internal(const StateVector& s) const;
  const RateModel& rates_;
  ReferenceOptions options_;
};

}  // namespace microplast::accuracy
