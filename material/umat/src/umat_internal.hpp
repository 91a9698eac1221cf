#pragma once
// Internals of the UMAT adapter shared by umat.cpp's C entry points.
#include <string_view>

#include <microplast/model.hpp>
#include <microplast/umat_adapter.hpp>

namespace microplast::umat {

inline constexpr int max_props = 64;        ///< largest NPROPS accepted
inline constexpr int n_tail_props = n_props_tail_standard;  ///< integrator options + initial state after the parameters (props_tail)
inline constexpr int n_tail_props_extended = n_props_tail;  ///< with the optional step_error_tolerance
inline constexpr int n_adapter_states = 3;  ///< initialised flag, last status, last iterations

/// The arguments umat_ uses, by name.
struct UmatCall {
  double* stress;
  double* statev;
  double* ddsdde;
  double* rpl;
  double* ddsddt;
  double* drplde;
  double* drpldt;
  const double* dstran;
  const char* cmname;
  int cmname_len;
  int ndi, nshr, ntens, nstatv;
  const double* props;
  int nprops;
  double* pnewdt;
  int noel, npt;
  double* sse = nullptr;  ///< specific elastic strain energy, updated when not null
  double* spd = nullptr;  ///< plastic dissipation, updated when not null
};

void run_umat(const UmatCall& call);

/// Index into the model list (microstructural, modified_cam_clay,
/// original_cam_clay, linear_elastic) from a CMNAME or model name; -1 if none.
int model_index_from_name(const char* name, int length);
int model_index_from_c_string(const char* name);
std::string_view model_name(int index);
std::span<const VariableInfo> parameter_table(int index);
std::span<const VariableInfo> state_table(int index);
int n_model_parameters(int index);
/// Parameters of the layout before parameters were appended to the model's
/// table (session 2: 13 for microstructural, before eta_fade); NPROPS of that
/// length (+ tail) stays valid, the appended parameters take their defaults.
int n_legacy_model_parameters(int index);
int n_model_states(int index);
int nstatv(int model);

}  // namespace microplast::umat
