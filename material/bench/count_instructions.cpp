// Instruction count of one Model::integrate() call (load-independent peer
// of the wall-time benchmark): the same steps as microplast-material-bench
// (MCC plane strain, paper-like parameters), repeated N times from the same
// start state. Run under callgrind twice (N = 1000, 3000) and divide the
// difference of the totals by 2000: material/bench/count_instructions.sh.
//
//   count_instructions <step> <N>   step: plastic | elastic | plastic3d | tip
#include <cstdio>
#include <cstdlib>
#include <string>

#include "microplast/model.hpp"

using namespace microplast;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s plastic|elastic|plastic3d|tip N\n", argv[0]);
    return 2;
  }
  const std::string step = argv[1];
  const int n = std::atoi(argv[2]);
  const bool plane = step != "plastic3d";
  const bool plastic = step != "elastic";
  const ParameterSet p = {{"lambda", 0.01}, {"kappa", 0.002}, {"M", 0.856},
                          {"nu", 0.2},      {"e_N", 0.3},     {"invariants", plane ? 0.0 : 1.0}};
  const auto m = make_model("modified_cam_clay", p);
  InitialConditions ic;
  ic.stress << -50e3, -50e3, -50e3, 0, 0, 0;
  ic.overconsolidation_ratio = plastic ? 1.0 : 4.0;
  StateVector s0 = m->initial_state(ic);
  Vector6 sigma0 = ic.stress;
  if (plastic && step != "tip") {
    Vector6 pre;
    pre << -1e-4, 0.6e-4, plane ? 0.0 : 0.3e-4, 0, 0, 0;
    for (int k = 0; k < 10; ++k) {
      const Result r0 = m->integrate(sigma0, s0, pre, IntegrationOptions{});
      sigma0 = r0.stress;
      s0 = r0.state;
    }
  }
  Vector6 de;
  if (plane)
    de << -1e-3, 0.4e-3, 0, 0.2e-3, 0, 0;
  else
    de << -1e-3, 0.4e-3, 0.2e-3, 0.2e-3, -0.1e-3, 0.05e-3;
  de *= plastic ? 0.1 : 1e-3;
  double sink = 0;
  int its = 0;
  for (int k = 0; k < n; ++k) {
    const Result r = m->integrate(sigma0, s0, de, IntegrationOptions{});
    sink += r.stress(0);
    its = r.iterations;
    if (!is_success(r.status) || r.plastic != plastic) {
      std::fprintf(stderr, "unexpected status or plasticity\n");
      return 1;
    }
  }
  std::printf("%s iterations %d sink %.17g\n", step.c_str(), its, sink / n);
  return 0;
}
