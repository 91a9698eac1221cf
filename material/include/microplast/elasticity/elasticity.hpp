#pragma once
// Isotropic elasticity laws: bulk and shear moduli as functions of the mean
// stress p (of the model's invariant set, compression positive) and the void
// ratio. How the laws are integrated over a step is the integrator's
// business (docs/models/integrators.md): the implicit integrator freezes the
// moduli at the start of the step, the explicit ones follow p continuously.
#include <algorithm>
#include <cmath>

namespace microplast::elasticity {

struct Moduli {
  double K;  ///< bulk modulus, Pa
  double G;  ///< shear modulus, Pa
};

/// G from K at constant Poisson's ratio: G = 3K(1 - 2 nu)/(2(1 + nu)).
inline constexpr double shear_from_bulk(double K, double nu) { return 1.5 * K * (1 - 2 * nu) / (1 + nu); }

/// Constant moduli from Young's modulus and Poisson's ratio.
struct Linear {
  double E, nu;
  Moduli moduli(double /*p*/, double /*void_ratio*/) const {
    return {E / (3 * (1 - 2 * nu)), E / (2 * (1 + nu))};
  }
};

/// Pressure-dependent: K = K_ref (p/p_ref)^m_K with constant nu, p floored at p_min.
/// m_K = 1 is the Cam-clay-like K proportional to p.
struct PressureDependent {
  double K_ref, p_ref, m_K, nu, p_min;
  Moduli moduli(double p, double /*void_ratio*/) const {
    const double K = K_ref * std::pow(std::max(p, p_min) / p_ref, m_K);
    return {K, shear_from_bulk(K, nu)};
  }
};

/// Cam-clay: K = (1 + e) p / kappa (kappa: slope of the unload-reload line
/// in e - ln p), constant nu, p floored at p_min.
struct CamClay {
  double kappa, nu, p_min;
  Moduli moduli(double p, double void_ratio) const {
    const double K = (1 + void_ratio) * std::max(p, p_min) / kappa;
    return {K, shear_from_bulk(K, nu)};
  }
};

}  // namespace microplast::elasticity
