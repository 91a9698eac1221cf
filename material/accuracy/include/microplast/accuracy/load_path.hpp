#pragma once
// Mixed strain/stress control of a material point, the form every standard
// laboratory path takes:  A eps(t) + B sigma(t) = c(t),  six rows, with c
// piecewise linear in pseudo-time over equal-length segments. A strain row
// has A = e_i, B = 0; a stress row has A = 0 and B = a combination of stress
// components (e.g. sigma_11 + sigma_22 = -2 p0 for the constant-p path).
// Tensors are Mandel, tension positive; component 1 (index 1, "22") is the
// paper's axial direction sigma_1, index 0 ("11") the lateral sigma_3,
// index 2 ("33") the out-of-plane direction (plane strain: eps_33 = 0).
#include <string>
#include <vector>

#include "microplast/model.hpp"

namespace microplast::accuracy {

struct LoadPath {
  std::string name;           ///< "isotropic", "constant_p", "constant_sigma3", "cyclic"
  std::string description;    ///< one line for the CSV provenance
  Matrix6 A = Matrix6::Zero();
  Matrix6 B = Matrix6::Zero();
  Vector6 initial_stress = Vector6::Zero();  ///< tension positive
  double ocr = 1.0;                          ///< p_x / p at the start
  /// Reference internal variables at the start (rate_model.hpp); empty: from ocr.
  Eigen::VectorXd initial_internal;
  /// c at the end of each segment (c at t = 0 is A*0 + B*initial_stress);
  /// every segment lasts one unit of pseudo-time.
  std::vector<Vector6> segment_targets;

  int n_segments() const { return static_cast<int>(segment_targets.size()); }
  Vector6 initial_target() const { return B * initial_stress; }
  /// c at pseudo-time t in [0, n_segments].
  Vector6 target(double t) const;
};

/// The standard paths of issue 7 (plane strain, starting isotropic at p0 on
/// the yield surface unless ocr says otherwise; compression positive inputs).
/// isotropic: sigma_11 = sigma_22 = -p, p from p0 to p_factor * p0.
LoadPath isotropic_path(double p0, double p_factor);
/// constant_p: eps_22 to -axial_strain, sigma_11 + sigma_22 = -2 p0.
LoadPath constant_p_path(double p0, double axial_strain);
/// constant_sigma3: eps_22 to -axial_strain, sigma_11 = -p0.
LoadPath constant_sigma3_path(double p0, double axial_strain);
/// cyclic: constant sigma_3, axial strain 0 -> a -> 0.95a -> 2a -> 1.95a -> 3a (five
/// segments; the 0.05a unloadings are elastic and take q most of the way back).
LoadPath cyclic_path(double p0, double amplitude);
/// One straight strain increment (all six components controlled).
LoadPath strain_increment_path(const Vector6& initial_stress, double ocr, const Vector6& increment);

}  // namespace microplast::accuracy
