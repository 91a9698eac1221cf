#pragma once
// Helpers shared by the UMAT tests: a C-side call of umat_ with the full
// argument list, and the PROPS of small reference materials.
#include <array>
#include <cstring>
#include <string>
#include <vector>

#include <microplast/model.hpp>
#include <microplast/umat.h>

namespace umat_test {

/// Everything one umat_ call needs, with Abaqus-like defaults.
struct Call {
  std::string cmname = "MODIFIED_CAM_CLAY";
  int ntens = 6;
  std::vector<double> stress = std::vector<double>(6, 0.0);
  std::vector<double> statev;
  std::vector<double> ddsdde = std::vector<double>(36, 0.0);
  std::vector<double> stran = std::vector<double>(6, 0.0);
  std::vector<double> dstran = std::vector<double>(6, 0.0);
  std::vector<double> props;
  double pnewdt = 1e30;  // Abaqus sets a large value before each call
  double sse = 0, spd = 0, scd = 0;  // accumulated over calls, as Abaqus carries them
  int noel = 1, npt = 1;             // element and integration point (named in messages)

  void resize(int n) {
    ntens = n;
    stress.resize(std::size_t(n), 0.0);
    stran.resize(std::size_t(n), 0.0);
    dstran.resize(std::size_t(n), 0.0);
    ddsdde.assign(std::size_t(n * n), 0.0);
  }
  double D(int i, int j) const { return ddsdde[std::size_t(i + j * ntens)]; }  // column-major

  void run() {
    char name[80];
    std::memset(name, ' ', sizeof name);
    std::memcpy(name, cmname.data(), std::min<std::size_t>(cmname.size(), 80));
    double rpl = 0, drpldt = 0, dtime = 1, temp = 0, dtemp = 0,
           celent = 1;
    double ddsddt[6] = {}, drplde[6] = {}, time[2] = {}, predef[1] = {}, dpred[1] = {},
           coords[3] = {}, drot[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1},
           dfgrd[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    const int ndi = 3, nshr = ntens - 3, nstatv = int(statev.size()), nprops = int(props.size());
    const int layer = 1, kspt = 1, kstep = 1;
    int kinc = 1;
    pnewdt = 1e30;
    umat_(stress.data(), statev.data(), ddsdde.data(), &sse, &spd, &scd, &rpl, ddsddt, drplde,
          &drpldt, stran.data(), dstran.data(), time, &dtime, &temp, &dtemp, predef, dpred, name,
          &ndi, &nshr, &ntens, &nstatv, props.data(), &nprops, coords, drot, &pnewdt, &celent,
          dfgrd, dfgrd, &noel, &npt, &layer, &kspt, &kstep, &kinc, 80);
  }
};

/// PROPS for `model` (library name) from named parameters (order from the
/// library's table through microplast_umat_prop_name; parameters not given
/// take the table's default, as make_model fills them) plus the six tail
/// entries (integrator, yield tol, substep tol, max iterations, OCR, e0).
inline std::vector<double> props_for(const char* model, const microplast::ParameterSet& given,
                                     std::array<double, 6> tail = {0, 0, 0, 0, 1, 0}) {
  const microplast::ParameterSet values = microplast::make_model(model, given)->parameters();
  const int n = microplast_umat_nprops(model);
  std::vector<double> props;
  for (int i = 0; i < n - 6; ++i) {
    char name[64];
    microplast_umat_prop_name(model, i, name, sizeof name);
    props.push_back(values.at(std::string(name)));
  }
  for (double t : tail) props.push_back(t);
  return props;
}

inline microplast::ParameterSet mcc_parameters(double invariants = 1.0) {
  return {{"lambda", 0.1}, {"kappa", 0.02}, {"M", 1.0},          {"nu", 0.3},
          {"e_N", 1.2},    {"p_min", 1.0},  {"invariants", invariants}};
}
/// The paper's calibration (material/data/paper_calibration.json).
inline microplast::ParameterSet microstructural_parameters(double flow_rule = 1.0,
                                                           double invariants = 0.0) {
  return {{"kappa", 0.813}, {"n", 0.6},       {"N_ref", 3.6},      {"p_ref", 50e3},
          {"beta", 0.0135}, {"h_N", 2.14},    {"K_ref", 3.17e7},   {"m_K", 0.5},
          {"nu", 0.2},      {"phi_cs_deg", 16}, {"p_min", 1.0},    {"flow_rule", flow_rule},
          {"invariants", invariants}};
}

/// Sets the isotropic start stress -p (tension positive) and a fresh STATEV.
inline void start_isotropic(Call& c, double p, const char* model) {
  for (int i = 0; i < c.ntens; ++i) c.stress[std::size_t(i)] = i < 3 ? -p : 0.0;
  c.statev.assign(std::size_t(microplast_umat_nstatv(model)), 0.0);
}

}  // namespace umat_test
