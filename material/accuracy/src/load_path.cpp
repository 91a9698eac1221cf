#include "microplast/accuracy/load_path.hpp"

#include <algorithm>
#include <cmath>

#include "microplast/accuracy/rate_model.hpp"

namespace microplast::accuracy {

Vector6 LoadPath::target(double t) const {
  const int n = n_segments();
  if (n == 0) return initial_target();
  t = std::clamp(t, 0.0, static_cast<double>(n));
  int k = std::min(static_cast<int>(std::floor(t)), n - 1);
  const Vector6 c0 = k == 0 ? initial_target() : segment_targets[k - 1];
  const double s = t - k;
  return (1.0 - s) * c0 + s * segment_targets[k];
}

namespace {

// Plane strain with zero shear: rows 2..5 hold eps_33 = eps_12 = eps_13 = eps_23 = 0.
void plane_strain_rows(LoadPath& path) {
  for (int i = 2; i < 6; ++i) path.A(i, i) = 1.0;
}

}  // namespace

LoadPath isotropic_path(double p0, double p_factor) {
  LoadPath path;
  path.name = "isotropic";
  path.description = "plane strain, sigma_11 = sigma_22 = -p, p from p0 to " +
                     std::to_string(p_factor) + " p0 (stress controlled)";
  path.initial_stress = stress_from_components(p0, p0, p0);
  path.B(0, 0) = 1.0;
  path.B(1, 1) = 1.0;
  plane_strain_rows(path);
  Vector6 c = path.initial_target();
  c[0] = c[1] = -p_factor * p0;
  path.segment_targets = {c};
  return path;
}

LoadPath constant_p_path(double p0, double axial_strain) {
  LoadPath path;
  path.name = "constant_p";
  path.description = std::string("plane strain biaxial, eps_1 to ") + std::to_string(axial_strain) +
                     ", p = (sigma_1 + sigma_3)/2 = p0 held";
  path.initial_stress = stress_from_components(p0, p0, p0);
  path.A(1, 1) = 1.0;                     // eps_22 (axial) controlled
  path.B(0, 0) = path.B(0, 1) = 1.0;      // sigma_11 + sigma_22 = -2 p0
  plane_strain_rows(path);
  Vector6 c = path.initial_target();
  c[1] = -axial_strain;
  path.segment_targets = {c};
  return path;
}

LoadPath constant_sigma3_path(double p0, double axial_strain) {
  LoadPath path;
  path.name = "constant_sigma3";
  path.description = std::string("plane strain biaxial, eps_1 to ") + std::to_string(axial_strain) +
                     ", sigma_3 = p0 held";
  path.initial_stress = stress_from_components(p0, p0, p0);
  path.A(1, 1) = 1.0;
  path.B(0, 0) = 1.0;
  plane_strain_rows(path);
  Vector6 c = path.initial_target();
  c[1] = -axial_strain;
  path.segment_targets = {c};
  return path;
}

LoadPath cyclic_path(double p0, double amplitude) {
  LoadPath path = constant_sigma3_path(p0, amplitude);
  path.name = "cyclic";
  path.description = std::string("plane strain biaxial, sigma_3 = p0 held, eps_1: 0 -> a -> 0.95a -> 2a -> 1.95a -> 3a, a = ") +
                     std::to_string(amplitude);
  Vector6 c = path.initial_target();
  path.segment_targets.clear();
  for (double e : {1.0, 0.95, 2.0, 1.95, 3.0}) {
    c[1] = -e * amplitude;
    path.segment_targets.push_back(c);
  }
  return path;
}

LoadPath strain_increment_path(const Vector6& initial_stress, double ocr, const Vector6& increment) {
  LoadPath path;
  path.name = "increment";
  path.description = "one straight strain increment";
  path.initial_stress = initial_stress;
  path.ocr = ocr;
  path.A = Matrix6::Identity();
  path.segment_targets = {increment};
  return path;
}

}  // namespace microplast::accuracy
