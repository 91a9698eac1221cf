#pragma once
// Isotropic hardening of p_x by plastic volumetric strain. Both laws of the
// library are exponential in eps_v^p over a step,
//   ln p_x = ln p_x,n + H d eps_v^p,
// which the integrators use with H = hardening_modulus(state_n).
#include <cmath>

namespace microplast::hardening {

/// Microstructural: N (mean coordination number) is the state.
///   isotropic loading law N_iso(p) = N_ref (p/p_ref)^beta  =>  p_x = p_ref (N/N_ref)^(1/beta)
///   evolution dN/N = h_N d eps_v^p                          =>  d ln p_x = (h_N/beta) d eps_v^p
struct ContactDensity {
  double N_ref, p_ref, beta, h_N;
  double p_x(double N) const { return p_ref * std::pow(N / N_ref, 1.0 / beta); }
  double N_from_p_x(double p_x) const { return N_ref * std::pow(p_x / p_ref, beta); }
  double modulus() const { return h_N / beta; }
  /// N after a plastic volumetric increment (exact for constant h_N).
  double N_after(double N_n, double d_eps_v_p) const { return N_n * std::exp(h_N * d_eps_v_p); }
};

/// Cam-clay: d p_x/p_x = (1 + e) d eps_v^p / (lambda - kappa), with e frozen
/// at the start of the step.
struct CamClayVolumetric {
  double lambda, kappa;
  double modulus(double void_ratio) const { return (1 + void_ratio) / (lambda - kappa); }
};

}  // namespace microplast::hardening
