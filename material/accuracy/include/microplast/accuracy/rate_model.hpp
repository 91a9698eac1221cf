#pragma once
// Continuum (rate-form) elastoplastic equations of a material point, the
// object the reference solution integrates with a tight tolerance:
//
//   sigma_dot = D (eps_dot - lambda_dot m),        (hypoelastic, D = D(sigma, h))
//   h_dot     = lambda_dot h_p(sigma, h) + H_t(sigma, h) eps_dot,
//   f(sigma, h) = 0 and f_dot = 0 while plastic (consistency), lambda_dot >= 0,
//
// with a = df/dsigma, a_h = df/dh, so that
//   lambda_dot = (a.D + a_h.H_t) eps_dot / (a.D m - a_h.h_p).
//
// Tensors are Mandel 6-vectors, tension positive (model.hpp). The internal
// variables h are the reference's own (e.g. p_c and e for Cam-clay, N for the
// microstructural model), mapped to the project's StateVector only through
// their reported p_x.
#include <Eigen/Core>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "microplast/model.hpp"

namespace microplast::accuracy {

using VectorX = Eigen::VectorXd;
using MatrixX6 = Eigen::Matrix<double, Eigen::Dynamic, 6>;

class RateModel {
 public:
  virtual ~RateModel() = default;
  virtual std::string name() const = 0;
  virtual int n_internal() const = 0;
  /// Internal variables of a point at `stress` with p_x / p = ocr (the
  /// project's InitialConditions convention; p in the model's invariants).
  virtual VectorX initial_internal(const Vector6& stress, double ocr) const = 0;
  /// Internal variables from a project model's state (by the state table's names).
  virtual VectorX internal_from_state(std::span<const VariableInfo> table, const StateVector& s) const = 0;
  /// Typical magnitudes of the internal variables (scales the ODE tolerance).
  virtual VectorX internal_scale(const VectorX& h0) const = 0;
  /// Normalised yield value (dimensionless; <= 0 elastic).
  virtual double yield(const Vector6& stress, const VectorX& h) const = 0;
  virtual Vector6 yield_gradient(const Vector6& stress, const VectorX& h) const = 0;
  virtual VectorX yield_gradient_internal(const Vector6& stress, const VectorX& h) const = 0;
  /// Plastic strain rate per unit lambda_dot.
  virtual Vector6 flow_direction(const Vector6& stress, const VectorX& h) const = 0;
  /// dh / dlambda.
  virtual VectorX internal_rate_plastic(const Vector6& stress, const VectorX& h) const = 0;
  /// dh / deps (total strain; e.g. the void ratio). Zero by default.
  virtual MatrixX6 internal_rate_total(const Vector6& stress, const VectorX& h) const {
    (void)stress;
    return MatrixX6::Zero(h.size(), 6);
  }
  virtual Matrix6 elastic_stiffness(const Vector6& stress, const VectorX& h) const = 0;
  /// Isotropic yield stress p_x (MCC: p_c) of the internal variables, Pa.
  virtual double p_x(const VectorX& h) const = 0;
  /// p_x / p that puts (p, q) on the yield surface.
  virtual double ocr_on_surface(double p, double q) const = 0;
  /// Mean stress and deviator in the model's invariants (compression positive).
  virtual double mean_stress(const Vector6& stress) const = 0;
  virtual double deviator(const Vector6& stress) const = 0;
};

/// Value of the state variable `name` (throws std::invalid_argument if absent).
double state_by_name(std::span<const VariableInfo> table, const StateVector& s, std::string_view name);

/// Invariant conventions of docs/calibration_schema.md.
enum class Invariants { plane_2d = 0, three_d = 1 };

/// p (compression positive) and q; plane_2d: p = -(s11 + s22)/2,
/// q = sqrt((s11 - s22)^2 + 4 s12^2) (the paper's sigma1 - sigma3 in plane 1-2);
/// three_d: p = -tr/3, q = sqrt(3 J2).
double mean_stress(const Vector6& s, Invariants inv);
double deviator(const Vector6& s, Invariants inv);
Vector6 mean_stress_gradient(Invariants inv);
/// dq/dsigma; zero vector at q = 0.
Vector6 deviator_gradient(const Vector6& s, Invariants inv);
/// Isotropic elastic stiffness (Mandel) from bulk and shear moduli.
Matrix6 isotropic_stiffness(double bulk, double shear);
/// Mandel stress from principal-like in-plane values, compression positive
/// inputs: sigma_axial (22, the paper's sigma_1), sigma_lateral (11,
/// sigma_3), sigma_out (33).
Vector6 stress_from_components(double sigma_lateral, double sigma_axial, double sigma_out);

/// Modified Cam-clay, hypoelastic K = (1 + e) p / kappa_s, G from nu,
/// f = q^2 + M^2 p (p - p_c), associated flow, p_c_dot = p_c (1+e)/(lambda-kappa) epsv_p_dot,
/// e_dot = -(1+e) epsv_dot. Internal variables h = [p_c, e].
struct CamClayParameters {
  double lambda = 0.01, kappa = 0.002, M = 0.856, nu = 0.2, e0 = 0.30, p_min = 1.0;
  Invariants invariants = Invariants::plane_2d;
};
std::unique_ptr<RateModel> make_cam_clay_rates(const CamClayParameters& p);

/// Microstructural model of eq. (10) in the smooth form
///   g = p + p^(1 - 1/n) (q/kappa)^(1/n) - p_x   (= 0 exactly where eq. 10 is),
/// p_x = p_ref (N/N_ref)^(1/beta), N_dot = h_N N epsv_p_dot, K = K_ref (p/p_ref)^m_K,
/// associated or stress-dilatancy flow. Internal variables h = [N].
/// Stress-dilatancy flow at the vertex q = 0: the deviatoric part is faded as
/// m_q = eta / sqrt(eta^2 + eta_fade^2) (eta = q/p), the limit form of
/// docs/models/stress_dilatancy.md; eta_fade is the calibration's key
/// microstructural.eta_fade (the model's parameter of that name).
struct MicrostructuralParameters {
  double kappa = 0.813, n = 0.6, N_ref = 3.9, p_ref = 50e3, beta = 0.05, h_N = 2.0;
  double K_ref = 2e7, m_K = 0.5, nu = 0.2, phi_cs_deg = 20.0, p_min = 1.0;
  double eta_fade = 1e-6;
  int flow_rule = 0;  ///< 0 associated, 1 stress_dilatancy
  Invariants invariants = Invariants::plane_2d;
};
std::unique_ptr<RateModel> make_microstructural_rates(const MicrostructuralParameters& p);

}  // namespace microplast::accuracy
