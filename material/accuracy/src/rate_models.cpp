// Rate-form equations of the two models for the reference solution. Written
// from docs/calibration_schema.md and the paper, independently of
// material/core, so that the reference and the integrators are two code paths.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "microplast/accuracy/rate_model.hpp"

namespace microplast::accuracy {

double mean_stress(const Vector6& s, Invariants inv) {
  return inv == Invariants::plane_2d ? -(s[0] + s[1]) / 2.0 : -(s[0] + s[1] + s[2]) / 3.0;
}

double deviator(const Vector6& s, Invariants inv) {
  if (inv == Invariants::plane_2d) {
    const double d = s[0] - s[1];
    return std::sqrt(d * d + 2.0 * s[3] * s[3]);  // s[3] = sqrt2 * s12
  }
  const double m = (s[0] + s[1] + s[2]) / 3.0;
  Vector6 dev = s;
  dev[0] -= m; dev[1] -= m; dev[2] -= m;
  return std::sqrt(1.5 * dev.squaredNorm());
}

Vector6 mean_stress_gradient(Invariants inv) {
  Vector6 g = Vector6::Zero();
  if (inv == Invariants::plane_2d) {
    g[0] = g[1] = -0.5;
  } else {
    g[0] = g[1] = g[2] = -1.0 / 3.0;
  }
  return g;
}

Vector6 deviator_gradient(const Vector6& s, Invariants inv) {
  Vector6 g = Vector6::Zero();
  const double q = deviator(s, inv);
  if (q <= 0.0) return g;
  if (inv == Invariants::plane_2d) {
    g[0] = (s[0] - s[1]) / q;
    g[1] = -g[0];
    g[3] = 2.0 * s[3] / q;
    return g;
  }
  const double m = (s[0] + s[1] + s[2]) / 3.0;
  g = s;
  g[0] -= m; g[1] -= m; g[2] -= m;
  return 1.5 * g / q;
}

Matrix6 isotropic_stiffness(double bulk, double shear) {
  Matrix6 d = Matrix6::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) d(i, j) = bulk - 2.0 * shear / 3.0;
  for (int i = 0; i < 6; ++i) d(i, i) += 2.0 * shear;
  return d;
}

Vector6 stress_from_components(double sigma_lateral, double sigma_axial, double sigma_out) {
  Vector6 s = Vector6::Zero();
  s[0] = -sigma_lateral;
  s[1] = -sigma_axial;
  s[2] = -sigma_out;
  return s;
}

double state_by_name(std::span<const VariableInfo> table, const StateVector& s, std::string_view name) {
  for (std::size_t i = 0; i < table.size(); ++i)
    if (table[i].name == name) return s[i];
  throw std::invalid_argument("state variable '" + std::string(name) + "' not in the model's state table");
}

namespace {

double shear_from_bulk(double bulk, double nu) { return 1.5 * bulk * (1.0 - 2.0 * nu) / (1.0 + nu); }

double plastic_volumetric(const Vector6& m, Invariants inv) {
  return inv == Invariants::plane_2d ? -(m[0] + m[1]) : -(m[0] + m[1] + m[2]);
}

class CamClayRates final : public RateModel {
 public:
  explicit CamClayRates(const CamClayParameters& p) : p_(p) {}
  std::string name() const override { return "modified_cam_clay"; }
  int n_internal() const override { return 2; }
  VectorX initial_internal(const Vector6& s, double ocr) const override {
    VectorX h(2);
    h[0] = ocr * std::max(mean_stress(s), p_.p_min);
    h[1] = p_.e0;
    return h;
  }
  VectorX internal_from_state(std::span<const VariableInfo> table, const StateVector& st) const override {
    VectorX h(2);
    h[0] = state_by_name(table, st, "p_x");
    h[1] = state_by_name(table, st, "e");
    return h;
  }
  VectorX internal_scale(const VectorX& h0) const override {
    VectorX sc(2);
    sc[0] = h0[0];
    sc[1] = 1.0;
    return sc;
  }
  // f = (q^2 + M^2 p (p - p_c)) / p_c^2 (eq. 12, scaled as material/core scales it)
  double yield(const Vector6& s, const VectorX& h) const override {
    const double p = std::max(mean_stress(s), p_.p_min), q = deviator(s);
    return (q * q + p_.M * p_.M * p * (p - h[0])) / (h[0] * h[0]);
  }
  Vector6 yield_gradient(const Vector6& s, const VectorX& h) const override {
    const double p = std::max(mean_stress(s), p_.p_min), q = deviator(s);
    const double n = h[0] * h[0];
    return (p_.M * p_.M * (2.0 * p - h[0]) * mean_stress_gradient(p_.invariants) +
            2.0 * q * deviator_gradient(s, p_.invariants)) / n;
  }
  VectorX yield_gradient_internal(const Vector6& s, const VectorX& h) const override {
    const double p = std::max(mean_stress(s), p_.p_min), q = deviator(s);
    const double pc = h[0];
    // f = (q^2 + M^2 p^2)/pc^2 - M^2 p/pc
    VectorX g(2);
    g[0] = -2.0 * (q * q + p_.M * p_.M * p * p) / (pc * pc * pc) + p_.M * p_.M * p / (pc * pc);
    g[1] = 0.0;
    return g;
  }
  Vector6 flow_direction(const Vector6& s, const VectorX& h) const override {
    return yield_gradient(s, h);
  }
  VectorX internal_rate_plastic(const Vector6& s, const VectorX& h) const override {
    VectorX r(2);
    r[0] = h[0] * (1.0 + h[1]) / (p_.lambda - p_.kappa) *
           plastic_volumetric(flow_direction(s, h), p_.invariants);
    r[1] = 0.0;
    return r;
  }
  MatrixX6 internal_rate_total(const Vector6& s, const VectorX& h) const override {
    (void)s;
    MatrixX6 r = MatrixX6::Zero(2, 6);
    // e_dot = -(1+e) epsv_dot, epsv compression positive = -tr(eps) (3D volume change)
    r(1, 0) = r(1, 1) = r(1, 2) = (1.0 + h[1]);
    return r;
  }
  Matrix6 elastic_stiffness(const Vector6& s, const VectorX& h) const override {
    const double p = std::max(mean_stress(s), p_.p_min);
    const double bulk = (1.0 + h[1]) * p / p_.kappa;
    return isotropic_stiffness(bulk, shear_from_bulk(bulk, p_.nu));
  }
  double p_x(const VectorX& h) const override { return h[0]; }
  double ocr_on_surface(double p, double q) const override {
    return 1.0 + q * q / (p_.M * p_.M * p * p);
  }
  double mean_stress(const Vector6& s) const override { return accuracy::mean_stress(s, p_.invariants); }
  double deviator(const Vector6& s) const override { return accuracy::deviator(s, p_.invariants); }

 private:
  CamClayParameters p_;
};

class MicrostructuralRates final : public RateModel {
 public:
  explicit MicrostructuralRates(const MicrostructuralParameters& p) : p_(p) {}
  std::string name() const override { return "microstructural"; }
  int n_internal() const override { return 1; }
  double px_of_N(double N) const { return p_.p_ref * std::pow(N / p_.N_ref, 1.0 / p_.beta); }
  double N_of_px(double px) const { return p_.N_ref * std::pow(px / p_.p_ref, p_.beta); }
  VectorX initial_internal(const Vector6& s, double ocr) const override {
    VectorX h(1);
    h[0] = N_of_px(ocr * std::max(mean_stress(s), p_.p_min));
    return h;
  }
  VectorX internal_scale(const VectorX& h0) const override { return h0; }
  VectorX internal_from_state(std::span<const VariableInfo> table, const StateVector& st) const override {
    VectorX h(1);
    h[0] = state_by_name(table, st, "N");
    return h;
  }
  // T = p^(1-1/n) (q/kappa)^(1/n): g = p + T - p_x (smooth form of eq. 10)
  double yield(const Vector6& s, const VectorX& h) const override {
    const double p = std::max(mean_stress(s), p_.p_min), q = deviator(s);
    const double px = px_of_N(h[0]);
    return (p + tip_term(p, q)) / px - 1.0;
  }
  Vector6 yield_gradient(const Vector6& s, const VectorX& h) const override {
    const double p = std::max(mean_stress(s), p_.p_min), q = deviator(s);
    const double px = px_of_N(h[0]);
    const double inv_n = 1.0 / p_.n;
    const double dT_dp = q > 0 ? (1.0 - inv_n) * tip_term(p, q) / p : 0.0;
    const double dT_dq = q > 0 ? inv_n * tip_term(p, q) / q : 0.0;
    return ((1.0 + dT_dp) * mean_stress_gradient(p_.invariants) +
            dT_dq * deviator_gradient(s, p_.invariants)) / px;
  }
  VectorX yield_gradient_internal(const Vector6& s, const VectorX& h) const override {
    const double p = std::max(mean_stress(s), p_.p_min), q = deviator(s);
    const double px = px_of_N(h[0]);
    VectorX g(1);
    g[0] = -(p + tip_term(p, q)) / px / (p_.beta * h[0]);
    return g;
  }
  // Associated, or the stress-dilatancy of eqs. (2), (3), (5), (6):
  // D(phi) = d eps_v / (d eps_1 - d eps_3) = sin phi - 2 cos phi tan(phi - phi_cs),
  // plastic strain rate = m_p dp/dsigma + m_q dq/dsigma with (m_p, m_q) = (2 D, 1)
  // for plane_2d (sin phi = q/(2p)) and (1.5 D, 1) for 3d (sin phi = 3 eta/(6 + eta)),
  // sin phi capped at 0.995 (docs/models/stress_dilatancy.md).
  Vector6 flow_direction(const Vector6& s, const VectorX& h) const override {
    if (p_.flow_rule == 0) return yield_gradient(s, h);
    const double p = std::max(mean_stress(s), p_.p_min), q = deviator(s);
    const double eta = q / p;
    const bool plane = p_.invariants == Invariants::plane_2d;
    double sin_phi = plane ? 0.5 * eta : 3.0 * eta / (6.0 + eta);
    sin_phi = std::clamp(sin_phi, 0.0, 0.995);
    const double phi = std::asin(sin_phi);
    const double phi_cs = p_.phi_cs_deg * 3.14159265358979323846 / 180.0;
    const double D = sin_phi - 2.0 * std::cos(phi) * std::tan(phi - phi_cs);
    const double m_p = (plane ? 2.0 : 1.5) * D;
    // At q -> 0 the deviatoric direction is undefined (vertex); the deviatoric
    // flow fades out below q = eta_fade p, m_q = eta / sqrt(eta^2 + eta_fade^2),
    // so that an isotropic path keeps q = 0 instead of chattering around the
    // vertex (relative change of the flow ~ (eta_fade/eta)^2 / 2 above it).
    const double fade = q / std::sqrt(q * q + p_.eta_fade * p_.eta_fade * p * p);
    return m_p * mean_stress_gradient(p_.invariants) + fade * deviator_gradient(s, p_.invariants);
  }
  VectorX internal_rate_plastic(const Vector6& s, const VectorX& h) const override {
    VectorX r(1);
    r[0] = p_.h_N * h[0] * plastic_volumetric(flow_direction(s, h), p_.invariants);
    return r;
  }
  Matrix6 elastic_stiffness(const Vector6& s, const VectorX& h) const override {
    (void)h;
    const double p = std::max(mean_stress(s), p_.p_min);
    const double bulk = p_.K_ref * std::pow(p / p_.p_ref, p_.m_K);
    return isotropic_stiffness(bulk, shear_from_bulk(bulk, p_.nu));
  }
  double p_x(const VectorX& h) const override { return px_of_N(h[0]); }
  double ocr_on_surface(double p, double q) const override {
    return 1.0 + tip_term(p, q) / p;
  }
  double mean_stress(const Vector6& s) const override { return accuracy::mean_stress(s, p_.invariants); }
  double deviator(const Vector6& s) const override { return accuracy::deviator(s, p_.invariants); }

 private:
  double tip_term(double p, double q) const {
    if (q <= 0.0) return 0.0;
    return std::pow(p, 1.0 - 1.0 / p_.n) * std::pow(q / p_.kappa, 1.0 / p_.n);
  }
  MicrostructuralParameters p_;
};

}  // namespace

std::unique_ptr<RateModel> make_cam_clay_rates(const CamClayParameters& p) {
  return std::make_unique<CamClayRates>(p);
}
std::unique_ptr<RateModel> make_microstructural_rates(const MicrostructuralParameters& p) {
  return std::make_unique<MicrostructuralRates>(p);
}

}  // namespace microplast::accuracy
