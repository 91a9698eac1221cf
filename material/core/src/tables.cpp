// Parameter and state tables (names and bounds as docs/calibration_schema.md).
#include "microplast/models/tables.hpp"

#include "microplast/flow/stress_dilatancy.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <vector>

namespace microplast::models {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// Nearest double inside an open bound.
double above(double x) { return std::nextafter(x, inf); }
double below(double x) { return std::nextafter(x, -inf); }

ParameterSpec spec(std::string_view name, std::string_view unit, double lo, bool lo_open, double hi, bool hi_open,
                   std::string_view description, double def = nan, bool integer = false) {
  return ParameterSpec{
      VariableInfo{name, unit, lo_open ? above(lo) : lo, hi_open && std::isfinite(hi) ? below(hi) : hi, description},
      lo_open, hi_open, def, integer};
}

const std::vector<ParameterSpec>& microstructural_specs() {
  static const std::vector<ParameterSpec> t = {
      spec("kappa", "1", 0, true, 10, false, "kappa of eq. (10) (= a/b of eqs. 7 and 8)"),
      spec("n", "1", 0, true, 1, false, "n of eqs. (7) and (10)"),
      spec("N_ref", "1", 0, true, 12, false, "N on the isotropic loading branch at p_ref"),
      spec("p_ref", "Pa", 0, true, inf, true, "reference pressure of the isotropic law and elasticity"),
      spec("beta", "1", 0, true, 2, false, "isotropic law N_iso(p) = N_ref (p/p_ref)^beta, p_x = p_ref (N/N_ref)^(1/beta)"),
      spec("h_N", "1", 0, true, inf, true, "hardening: dN/N = h_N d eps_v^p"),
      spec("K_ref", "Pa", 0, true, inf, true, "elastic bulk modulus at p_ref"),
      spec("m_K", "1", 0, false, 1, false, "K = K_ref (p/p_ref)^m_K (m_K = 1: Cam-clay-like K ~ p)"),
      spec("nu", "1", 0, false, 0.5, true, "Poisson's ratio (G from K and nu)"),
      spec("phi_cs_deg", "deg", 0, true, 60, true,
           "obliquity of the mobilized plane where -d eps_N/d gamma = 0 (= 1.08 delta, eqs. 2, 3, 6)"),
      spec("p_min", "Pa", 0, true, inf, true, "floor of p in elasticity and yield evaluation (tension guard)", 1.0),
      spec("flow_rule", "-", 0, false, 1, false, "0 = associated, 1 = stress_dilatancy (eqs. 2, 3, 5, 6)", 1.0, true),
      spec("invariants", "-", 0, false, 1, false, "0 = plane_2d (p = (s1+s3)/2, q = s1-s3), 1 = 3d", 0.0, true),
      // appended in session 3 (last, so PROPS 1..13 keep their meaning; the UMAT accepts the old NPROPS)
      spec("eta_fade", "1", 0, true, 0.1, false,
           "tip fade of the stress-dilatancy flow: m_q = eta/sqrt(eta^2 + eta_fade^2) (limit form at q = 0)",
           flow::StressDilatancy::default_eta_fade),
  };
  return t;
}

const std::vector<ParameterSpec>& cam_clay_specs() {
  static const std::vector<ParameterSpec> t = {
      spec("lambda", "1", 0, true, 1, true, "slope of the NCL in e - ln p"),
      spec("kappa", "1", 0, true, 1, true, "slope of unload-reload lines (must be < lambda)"),
      spec("M", "1", 0, true, 3, true, "critical-state stress ratio (in the model's invariants)"),
      spec("nu", "1", 0, false, 0.5, true, "Poisson's ratio"),
      spec("e_N", "1", 0, true, 10, true, "void ratio on the NCL at p = 1 kPa"),
      spec("p_min", "Pa", 0, true, inf, true, "floor of p", 1.0),
      spec("invariants", "-", 0, false, 1, false, "0 = plane_2d, 1 = 3d", 0.0, true),
  };
  return t;
}

const std::vector<ParameterSpec>& linear_elastic_specs() {
  static const std::vector<ParameterSpec> t = {
      spec("E", "Pa", 0, true, inf, true, "Young's modulus"),
      spec("nu", "1", -1, true, 0.5, true, "Poisson's ratio"),
  };
  return t;
}

// e0 (0, 10] and N0 (0, 12]: the bounds material/io checked (analysis had
// e0 (0, 10)); 12 is N_ref's upper bound, 10 e_N's. ocr: optional (1),
// material/io's [1, 1e6] (analysis rejected the key). p0 (0, 1e10] since session 32
// (was (0, inf); material/io bounded it at 1e10 in that session, and the table is the one source).
const std::vector<ParameterSpec>& reference_state_table() {
  static const std::vector<ParameterSpec> t = {
      spec("p0", "Pa", 0, true, max_reference_mean_stress, false,
           "reference mean stress (start of the calibration's shearing)"),
      spec("e0", "1", 0, true, 10, false, "void ratio at p0"),
      spec("N0", "1", 0, true, 12, false, "coordination number at p0 (recorded; the model's N follows from p0 and the OCR)"),
      spec("ocr", "1", 1, false, 1e6, false, "overconsolidation ratio p_x/p0 at the start of shearing", 1.0),
  };
  return t;
}

const std::vector<ParameterSpec>& specs_of(std::string_view model) {
  if (model == "microstructural") return microstructural_specs();
  if (model == "modified_cam_clay" || model == "original_cam_clay") return cam_clay_specs();
  if (model == "linear_elastic") return linear_elastic_specs();
  throw std::invalid_argument("unknown model '" + std::string(model) +
                              "' (known: microstructural, modified_cam_clay, original_cam_clay, linear_elastic)");
}

template <class Specs>
std::vector<VariableInfo> infos(const Specs& s) {
  std::vector<VariableInfo> v;
  for (const auto& x : s) v.push_back(x.info);
  return v;
}

const std::vector<VariableInfo>& microstructural_states() {
  static const std::vector<VariableInfo> t = {
      {"N", "1", std::numeric_limits<double>::min(), inf,
       "hardening variable: mean coordination number Z (calibration_schema.md)"},
      {"p_x", "Pa", 0, inf, "isotropic yield stress of eq. (10), p_ref (N/N_ref)^(1/beta) (derived output)"},
      {"e", "1", 0, inf, "void ratio, updated from the total volumetric strain: de = -(1 + e) d eps_v, eps_v compression positive (exactly: 1 + e = (1 + e0) exp(-eps_v))"},
      {"eps_v_p", "1", -inf, inf, "accumulated plastic volumetric strain (conjugate to p, compression positive)"},
      {"eps_q_p", "1", -inf, inf, "accumulated plastic deviatoric strain (conjugate to q)"},
  };
  return t;
}
const std::vector<VariableInfo>& cam_clay_states() {
  static const std::vector<VariableInfo> t = {
      {"p_x", "Pa", std::numeric_limits<double>::min(), inf, "preconsolidation pressure p_x of eqs. (11), (12)"},
      {"e", "1", 0, inf, "void ratio, updated from the total volumetric strain: de = -(1 + e) d eps_v, eps_v compression positive (exactly: 1 + e = (1 + e0) exp(-eps_v))"},
      {"eps_v_p", "1", -inf, inf, "accumulated plastic volumetric strain (conjugate to p, compression positive)"},
      {"eps_q_p", "1", -inf, inf, "accumulated plastic deviatoric strain (conjugate to q)"},
  };
  return t;
}

}  // namespace

std::span<const ParameterSpec> parameter_specs(std::string_view model_name) { return specs_of(model_name); }

std::span<const ParameterSpec> reference_state_specs() { return reference_state_table(); }

std::span<const VariableInfo> parameter_infos(std::string_view model_name) {
  static const std::vector<VariableInfo> micro = infos(microstructural_specs());
  static const std::vector<VariableInfo> cc = infos(cam_clay_specs());
  static const std::vector<VariableInfo> le = infos(linear_elastic_specs());
  const auto& s = specs_of(model_name);
  if (&s == &microstructural_specs()) return micro;
  if (&s == &cam_clay_specs()) return cc;
  return le;
}

std::span<const VariableInfo> state_infos(std::string_view model_name) {
  if (model_name == "microstructural") return microstructural_states();
  if (model_name == "modified_cam_clay" || model_name == "original_cam_clay") return cam_clay_states();
  if (model_name == "linear_elastic") return {};
  throw std::invalid_argument("unknown model '" + std::string(model_name) + "'");
}

double mean_stress_floor(std::string_view model_name, std::optional<double> given_p_min) {
  for (const ParameterSpec& s : parameter_specs(model_name))
    if (s.info.name == "p_min") return given_p_min ? *given_p_min : s.default_value;
  return 0.0;  // no floor (linear_elastic)
}

std::string format_bounds(const ParameterSpec& s) {
  auto num = [](double v) {
    if (std::isinf(v)) return std::string(v > 0 ? "inf" : "-inf");
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.15g", v);
    return std::string(buf);
  };
  const double lo = s.lower_open ? std::nextafter(s.info.lower, -inf) : s.info.lower;
  const double hi = s.upper_open && std::isfinite(s.info.upper) ? std::nextafter(s.info.upper, inf) : s.info.upper;
  // (built with snprintf: GCC 12 -O3 reports a false -Wrestrict on chained string +)
  char out[96];
  std::snprintf(out, sizeof out, "%s%s, %s%s", s.lower_open ? "(" : "[", num(lo).c_str(), num(hi).c_str(),
                s.upper_open ? ")" : "]");
  return out;
}

std::span<const std::string_view> model_names() {
  static constexpr std::string_view names[] = {"microstructural", "modified_cam_clay", "original_cam_clay",
                                               "linear_elastic"};
  return names;
}

}  // namespace microplast::models
