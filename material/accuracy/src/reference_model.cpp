#include "microplast/accuracy/reference_model.hpp"

#include <Eigen/LU>

namespace microplast::accuracy {

VectorX ReferenceModel::internal(const StateVector& s) const {
  VectorX h(rates_.n_internal());
  for (int i = 0; i < h.size(); ++i) h[i] = s[i];
  return h;
}

StateVector ReferenceModel::initial_state(const InitialConditions& ic) const {
  StateVector s{};
  const VectorX h = rates_.initial_internal(ic.stress, ic.overconsolidation_ratio);
  for (int i = 0; i < h.size(); ++i) s[i] = h[i];
  return s;
}

Result ReferenceModel::integrate(const Vector6& stress_n, const StateVector& state_n,
                                 const Vector6& strain_increment, const IntegrationOptions& options) const {
  (void)options;
  Result r;
  r.stress = stress_n;
  r.state = state_n;
  LoadPath path = strain_increment_path(stress_n, 1.0, strain_increment);
  path.initial_internal = internal(state_n);
  const ReferenceSolution sol = solve_reference(rates_, path, {1.0}, options_);
  if (!sol.ok || sol.points.empty()) {
    r.status = Status::max_iterations;
    r.suggested_step_ratio = 0.5;
    return r;
  }
  const auto& end = sol.points.back();
  r.stress = end.stress;
  for (int i = 0; i < end.internal.size(); ++i) r.state[i] = end.internal[i];
  r.iterations = static_cast<int>(sol.steps);
  r.plastic = end.plastic || sol.switches > 0;
  // Continuum tangent at the end of the step.
  const VectorX h = end.internal;
  const Matrix6 D = rates_.elastic_stiffness(end.stress, h);
  r.tangent = D;
  if (end.plastic) {
    const Vector6 a = rates_.yield_gradient(end.stress, h);
    const VectorX ah = rates_.yield_gradient_internal(end.stress, h);
    const Vector6 m = rates_.flow_direction(end.stress, h);
    const VectorX hp = rates_.internal_rate_plastic(end.stress, h);
    const MatrixX6 Ht = rates_.internal_rate_total(end.stress, h);
    const Vector6 Dm = D * m;
    const double den = a.dot(Dm) - ah.dot(hp);
    const Vector6 k = D.transpose() * a + Ht.transpose() * ah;
    if (den > 0.0) r.tangent = D - Dm * k.transpose() / den;
  }
  return r;
}

double ReferenceModel::yield_value(const Vector6& stress, const StateVector& state) const {
  return rates_.yield(stress, internal(state));
}

Matrix6 ReferenceModel::elastic_tangent(const Vector6& stress, const StateVector& state) const {
  return rates_.elastic_stiffness(stress, internal(state));
}

}  // namespace microplast::accuracy
