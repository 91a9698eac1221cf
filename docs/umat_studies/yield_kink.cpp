// Why a host's plain Newton can stall at first yield (session 27; docs/umat.md, "Notes for host
// writers"). A drained plane-strain biaxial path from an isotropic 50 kPa state with
// overconsolidation ratio OCR: axial strain increments of -1e-5, the lateral strain found so that
// sigma_22 stays -50 kPa by a plain Newton on the model's consistent tangent (no line search, at
// most 30 iterations, |residual| < 1e-3 Pa). Printed per model: the drained axial stiffness
// E_d = D11 - D12 D21 / D22 just before and just after first yield and their ratio, the number of
// the first 400 increments whose plain Newton did not converge, and how many of those ended at the
// tension apex (sigma_11 = -p_min): an iterate that overshot into tension, where the response is flat.
//
// Build and run from the repository root after `cmake --build build/dem` (or any Release build):
//   g++ -std=c++20 -O2 -Imaterial/include -Imaterial/io/include -isystem /usr/include/eigen3
//       docs/umat_studies/yield_kink.cpp build/dem/material/io/libmicroplast_io.a
//       build/dem/material/core/libmicroplast_material.a build/dem/material/support/libmicroplast_support.a
//       -o /tmp/yield_kink
//   /tmp/yield_kink calibration/data/default_calibration.json 1.5
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "microplast/io/parameter_file.hpp"
#include "microplast/model.hpp"

using namespace microplast;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: yield_kink CALIBRATION.json [OCR]\n");
    return 2;
  }
  const double ocr = argc > 2 ? std::atof(argv[2]) : 1.5;
  for (const char* model : {"microstructural", "modified_cam_clay"}) {
    const auto m = io::build_model(io::load_material(argv[1], model));
    InitialConditions ic;
    ic.stress << -50e3, -50e3, -50e3, 0, 0, 0;
    ic.overconsolidation_ratio = ocr;
    StateVector st = m->initial_state(ic);
    Vector6 s = ic.stress;
    const IntegrationOptions o;
    double E_before = 0, E_after = 0;
    int first_yield = -1, not_converged = 0, at_apex = 0;
    for (int k = 0; k < 400; ++k) {
      Vector6 d = Vector6::Zero();
      d(0) = -1e-5;
      Result r;
      bool converged = false;
      for (int it = 0; it < 30 && !converged; ++it) {
        r = m->integrate(s, st, d, o);
        const double residual = r.stress(1) + 50e3;
        converged = std::abs(residual) < 1e-3;
        if (!converged) d(1) -= residual / r.tangent(1, 1);
      }
      if (!converged) {
        ++not_converged;
        if (r.stress(0) >= -m->parameters().at("p_min")) ++at_apex;
      }
      const Matrix6& D = r.tangent;
      const double E_d = D(0, 0) - D(0, 1) * D(1, 0) / D(1, 1);
      if (first_yield < 0 && r.plastic) {
        first_yield = k;
        E_after = E_d;
      } else if (first_yield < 0) {
        E_before = E_d;
      }
      s = r.stress;
      st = r.state;
    }
    std::printf("%s, OCR %g: first yield at increment %d, E_d %.4g -> %.4g Pa (ratio %.3g); plain Newton on "
                "eps_22 not converged in %d of 400 increments, %d of them at the apex\n",
                model, ocr, first_yield, E_before, E_after, E_after > 0 ? E_before / E_after : 0.0, not_converged, at_apex);
  }
  return 0;
}
