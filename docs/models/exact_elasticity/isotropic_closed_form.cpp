// Isotropic unloading (1 %) and NC loading (5 %) of MCC (3d) in 1, 5, 20, 200 implicit steps
// against e(p) = e0 - kappa ln(p/p0) and e0 - lambda ln(p/p0) (docs/models/exact_elasticity/README.md).
// g++ -std=c++20 -O2 -I/usr/include/eigen3 -Imaterial/include docs/models/exact_elasticity/isotropic_closed_form.cpp \
//   material/core/src/models.cpp material/core/src/tables.cpp -o iso && ./iso
#include <cstdio>
#include <cmath>
#include "microplast/model.hpp"
using namespace microplast;
int main() {
  const ParameterSet P = {{"lambda", 0.1}, {"kappa", 0.02}, {"M", 0.856}, {"nu", 0.3}, {"e_N", 1.0}, {"invariants", 1.0}};
  auto m = make_model("modified_cam_clay", P);
  for (int steps : {1, 5, 20, 200}) {
    for (double total : {-0.01, 0.05}) {  // unloading (elastic, OCR start), NC loading
      InitialConditions ic; ic.stress << -100e3, -100e3, -100e3, 0, 0, 0;
      if (total < 0) ic.overconsolidation_ratio = 1.0;
      Vector6 s = ic.stress; StateVector st = m->initial_state(ic); const double e0 = st[1];
      Vector6 de; de << -total/3, -total/3, -total/3, 0, 0, 0; de /= steps;
      for (int k = 0; k < steps; ++k) { Result r = m->integrate(s, st, de, IntegrationOptions{}); s = r.stress; st = r.state; }
      const double p = -s.head<3>().sum()/3;
      const double slope = total < 0 ? 0.02 : 0.1;
      const double e_closed = e0 - slope*std::log(p/100e3);
      std::printf("steps %3d total %+.3f  e %.15f closed %.15f rel.err(1+e) %.2e\n", steps, total, st[1], e_closed, (st[1]-e_closed)/(1+e_closed));
    }
  }
}
