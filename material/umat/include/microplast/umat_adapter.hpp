#pragma once
// The one place where Abaqus conventions meet the model library's.
//
//   Abaqus:  Voigt order 11, 22, 33, 12, 13, 23; stress shear sigma_12;
//            strain shear engineering gamma_12 = 2 eps_12; NTENS = 4
//            (NDI = 3, NSHR = 1: 11, 22, 33, 12) or 6.
//   Library: Mandel 6-vector [11, 22, 33, sqrt2*12, sqrt2*13, sqrt2*23]
//            for stress and (tensor) strain alike.
// So  stress: m_k = sqrt2 * v_k,   strain: m_k = v_k / sqrt2   (shear k),
// and with s = (1, 1, 1, sqrt2, sqrt2, sqrt2):
//   sigma_M = C_M eps_M  <=>  sigma_V = S^-1 C_M S^-1 eps_V,
//   i.e. DDSDDE(i, j) = C_M(i, j) / (s_i s_j).
// Tension positive in both. Header-only, no allocation.
#include <cmath>
#include <microplast/model.hpp>

namespace microplast::umat {

inline constexpr double sqrt2 = 1.41421356237309504880;

/// The PROPS after a model's parameters (integration options and the initial state), in order:
/// the one table of their names and meanings (docs/umat.md's PROPS tables are checked against
/// it). The standard layout has the first six (n_props_tail_standard: what
/// microplast_umat_nprops and microplast_umat_props_from_file give); the seventh,
/// step_error_tolerance, is optional (NPROPS = P + 7). A 0 takes the default; a value that is not
/// finite, an initial OCR in (0, 1) or above 1e6, an initial void ratio above 10 (the bounds of the
/// driver's --ocr / --e0 and of the material files), a max_iterations that is not a whole number
/// below 1e6, or a step_error_tolerance above 1 or with an integrator other than implicit is a
/// configuration error.
struct PropsTailEntry {
  const char* name;
  const char* description;
};
inline constexpr int n_props_tail = 7;
inline constexpr int n_props_tail_standard = 6;
inline constexpr PropsTailEntry props_tail[n_props_tail] = {
    {"integrator", "0 implicit backward Euler, 1 explicit substepping, 2 forward Euler"},
    {"yield_tolerance", "tolerance on the yield value f at convergence (<= 0: 1e-10)"},
    {"substep_tolerance", "STOL of explicit substepping (<= 0: 1e-4)"},
    {"max_iterations", "local Newton iterations (<= 0: 50; else a whole number below 1e6)"},
    {"initial_ocr", "p_x/p when STATEV is initialised (<= 0: 1; a value in (0, 1) is a configuration error)"},
    {"initial_void_ratio", "e0 when STATEV is initialised (<= 0: the model's default)"},
    {"step_error_tolerance", "optional (NPROPS = P + 7), implicit only: local error estimate above which a converged "
                             "increment asks PNEWDT < 1 (<= 0: off; at most 1)"}};

/// Mandel index of Abaqus component k for NSHR shear components (1 or 3).
/// NSHR = 1: 11, 22, 33, 12 -> 0, 1, 2, 3. NSHR = 3: identity.
constexpr int mandel_index(int k) { return k; }  // same order in both layouts
constexpr double mandel_scale(int k) { return k < 3 ? 1.0 : sqrt2; }

/// Abaqus stress (NTENS comps) -> Mandel 6-vector (missing shears zero).
inline Vector6 stress_to_mandel(const double* voigt, int ntens) {
  Vector6 m = Vector6::Zero();
  for (int k = 0; k < ntens; ++k) m[mandel_index(k)] = voigt[k] * mandel_scale(k);
  return m;
}
/// Abaqus engineering strain (NTENS comps) -> Mandel tensor strain.
inline Vector6 strain_to_mandel(const double* voigt, int ntens) {
  Vector6 m = Vector6::Zero();
  for (int k = 0; k < ntens; ++k) m[mandel_index(k)] = voigt[k] / mandel_scale(k);
  return m;
}
inline void mandel_to_stress(const Vector6& m, double* voigt, int ntens) {
  for (int k = 0; k < ntens; ++k) voigt[k] = m[mandel_index(k)] / mandel_scale(k);
}
inline void mandel_to_strain(const Vector6& m, double* voigt, int ntens) {
  for (int k = 0; k < ntens; ++k) voigt[k] = m[mandel_index(k)] * mandel_scale(k);
}
/// Mandel tangent -> DDSDDE (NTENS x NTENS, column-major as Fortran stores it).
/// For NTENS = 4 this is the 11-22-33-12 block: eps_13 = eps_23 = 0 are
/// fixed, sigma_13, sigma_23 are not returned.
inline void mandel_to_ddsdde(const Matrix6& c, double* ddsdde, int ntens) {
  for (int j = 0; j < ntens; ++j)
    for (int i = 0; i < ntens; ++i)
      ddsdde[i + j * ntens] =
          c(mandel_index(i), mandel_index(j)) / (mandel_scale(i) * mandel_scale(j));
}

}  // namespace microplast::umat
