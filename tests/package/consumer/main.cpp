// Consumer of the installed package. One small isotropic strain increment
// from an overconsolidated modified Cam-clay state (OCR = 4) stays elastic:
// the stress change must equal K * d(eps_v) with K = (1 + e) p / kappa,
// to a relative 1e-3 (the step is small: dp/p ~ 1e-4, so the secant and
// tangent bulk moduli differ by ~ 1e-4).
#include <cmath>
#include <cstdio>
#include <microplast/model.hpp>

int main() {
  using namespace microplast;
  const double lambda = 0.1, kappa = 0.02, e0 = 0.8, p0 = 100e3;
  auto model = make_model("modified_cam_clay", {{"lambda", lambda}, {"kappa", kappa},
                                                {"M", 1.0}, {"nu", 0.3}, {"e_N", 2.0},
                                                {"invariants", 1}});
  InitialConditions ic;
  ic.stress << -p0, -p0, -p0, 0, 0, 0;  // tension positive
  ic.overconsolidation_ratio = 4.0;
  ic.void_ratio = e0;
  const StateVector s0 = model->initial_state(ic);
  const double deps = -1e-6;  // compressive volumetric increment split over 3 axes
  Vector6 de;
  de << deps / 3, deps / 3, deps / 3, 0, 0, 0;
  const Result r = model->integrate(ic.stress, s0, de, IntegrationOptions{});
  if (!is_success(r.status)) {
    std::printf("integration failed: %s\n", to_string(r.status));
    return 1;
  }
  const double dp = -(r.stress.head<3>().sum() / 3.0) - p0;
  const double expected = (1 + e0) * p0 / kappa * (-deps);
  std::printf("dp = %.6g Pa, expected %.6g Pa\n", dp, expected);
  return std::abs(dp - expected) <= 1e-3 * expected && !r.plastic ? 0 : 1;
}
