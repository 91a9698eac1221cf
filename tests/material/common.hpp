#pragma once
// Models and states shared by the material tests.
#include <memory>
#include <string>
#include <vector>

#include "microplast/model.hpp"

namespace microplast::testing {

struct Case {
  std::string label;
  std::string model;
  ParameterSet parameters;
};

inline ParameterSet micro_parameters(int flow_rule, int invariants) {
  return {{"kappa", 0.813}, {"n", 0.6},   {"N_ref", 3.9},        {"p_ref", 50e3},
          {"beta", 0.05},   {"h_N", 2.0}, {"K_ref", 2e7},        {"m_K", 0.5},
          {"nu", 0.2},      {"phi_cs_deg", 10.0}, {"flow_rule", double(flow_rule)},
          {"invariants", double(invariants)}};
}
inline ParameterSet cam_clay_parameters(int invariants) {
  return {{"lambda", 0.1}, {"kappa", 0.02}, {"M", 0.856}, {"nu", 0.3}, {"e_N", 1.0}, {"invariants", double(invariants)}};
}

/// Every elastoplastic composition: 3 yield functions x flow rules x 2 invariant sets.
inline std::vector<Case> all_cases() {
  std::vector<Case> c;
  for (int inv = 0; inv < 2; ++inv) {
    const std::string s = inv == 0 ? "plane_2d" : "3d";
    c.push_back({"MCC/" + s, "modified_cam_clay", cam_clay_parameters(inv)});
    c.push_back({"OCC/" + s, "original_cam_clay", cam_clay_parameters(inv)});
    c.push_back({"micro-associated/" + s, "microstructural", micro_parameters(0, inv)});
    c.push_back({"micro-dilatancy/" + s, "microstructural", micro_parameters(1, inv)});
  }
  return c;
}

inline Vector6 isotropic(double p) {
  Vector6 s;
  s << -p, -p, -p, 0, 0, 0;
  return s;
}

}  // namespace microplast::testing
