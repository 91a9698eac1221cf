// Probe of docs/accuracy/fe_meshed.md (session 5): N equal strain increments (tension positive,
// plane strain, optional gamma_12) from the normally consolidated tip at 50 kPa; final stress, total
// substeps, time. Paper calibration (fe_demo meshed scene PROPS).
//   tip_fade_path N E11 E22 INTEGRATOR STOL [GAMMA12]
#include <cstdio>
#include <cstdlib>
#include <chrono>
#include "microplast/model.hpp"
using namespace microplast;
// strain path from the NC tip at 50 kPa: N increments of (e1, e2) (tension positive), plane strain
int main(int argc, char** argv) {
  ParameterSet ps = {{"kappa", 0.813}, {"n", 0.6}, {"N_ref", 3.6}, {"p_ref", 5e4}, {"beta", 0.0135}, {"h_N", 2.14},
                     {"K_ref", 3.17e7}, {"m_K", 0.5}, {"nu", 0.2}, {"phi_cs_deg", 7.1}, {"p_min", 1}, {"flow_rule", 1},
                     {"invariants", 0}, {"eta_fade", 1e-3}};
  auto m = make_model("microstructural", ps);
  int N = atoi(argv[1]); double e1 = atof(argv[2]), e2 = atof(argv[3]); int integ = atoi(argv[4]); double stol = atof(argv[5]);
  InitialConditions ic; ic.stress << -5e4, -5e4, -5e4, 0, 0, 0;
  StateVector st = m->initial_state(ic); Vector6 s = ic.stress;
  Vector6 de; double g = argc > 6 ? atof(argv[6]) : 0; de << e1, e2, 0, g, 0, 0;
  IntegrationOptions o;
  o.integrator = integ == 1 ? IntegratorKind::explicit_substepping : (integ == 2 ? IntegratorKind::forward_euler : IntegratorKind::implicit_backward_euler);
  o.substep_tolerance = stol; o.max_substeps = 1000000; o.tangent = TangentRequest::none;
  long subs = 0; auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < N; ++k) { Result r = m->integrate(s, st, de, o); if (!is_success(r.status)) { printf("fail at %d status %d\n", k, int(r.status)); return 1; } s = r.stress; st = r.state; subs += r.iterations; }
  double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  printf("%.12e %.12e %.12e substeps %ld time_us %.0f\n", s(0), s(1), s(2), subs, us);
}
