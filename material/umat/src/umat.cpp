// Abaqus UMAT entry point (see microplast/umat.h and docs/umat.md).
// Everything Abaqus-specific lives in this file and umat_adapter.hpp.
#include "microplast/umat.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <string>
#include <string_view>

#include <microplast/io/parameter_file.hpp>
#include <microplast/model.hpp>
#include <microplast/models/tables.hpp>
#include <microplast/support/format.hpp>
#include <microplast/tensor/mandel.hpp>
#include <microplast/umat_adapter.hpp>

#include "umat_internal.hpp"

namespace microplast::umat {
namespace {

struct Alias {
  std::string_view alias, model;
};
// Longest names first so that "MODIFIED_CAM_CLAY_X" is not read as "MCC..." etc.
constexpr Alias aliases[] = {
    {"MODIFIED_CAM_CLAY", "modified_cam_clay"}, {"ORIGINAL_CAM_CLAY", "original_cam_clay"},
    {"MICROSTRUCTURAL", "microstructural"},     {"LINEAR_ELASTIC", "linear_elastic"},
    {"ELASTIC", "linear_elastic"},              {"MICRO", "microstructural"},
    {"MCC", "modified_cam_clay"},               {"OCC", "original_cam_clay"},
};
constexpr std::string_view model_names[] = {"microstructural", "modified_cam_clay",
                                            "original_cam_clay", "linear_elastic"};

// The message of the last umat_ call on this thread: cleared at the entry of every call (umat_),
// set by configuration errors (and printed), integration failures and converged_unreliable results.
thread_local char last_error[512] = "";

void set_error(const char* text) {
  std::snprintf(last_error, sizeof last_error, "%s", text);
  static std::atomic<int> printed{0};
  if (printed.fetch_add(1) < 20) std::fprintf(stderr, "microplast umat: %s\n", text);
}

void copy_message(const std::string& text, char* message, int message_len) {
  if (message && message_len > 0) std::snprintf(message, std::size_t(message_len), "%s", text.c_str());
}

}  // namespace

int model_index_from_name(const char* name, int length) {
  if (!name || length <= 0) return -1;
  length = std::min(length, 80);
  char upper[81];
  int n = 0;
  for (int i = 0; i < length && name[i] != '\0'; ++i)
    upper[n++] = char(std::toupper(static_cast<unsigned char>(name[i])));
  while (n > 0 && (upper[n - 1] == ' ' || upper[n - 1] == '\t')) --n;
  std::string_view s(upper, std::size_t(n));
  // CalculiX prefixes user materials with "ABAQUS" (ABAQUS<name>).
  // One separator after it is stripped too: "ABAQUS_MICRO", "ABAQUS-MICRO", "ABAQUS.MICRO", "ABAQUS MICRO".
  if (s.substr(0, 6) == "ABAQUS" && s.size() > 6) s.remove_prefix(std::strchr("-_. ", s[6]) != nullptr ? 7 : 6);
  for (const auto& a : aliases) {
    if (s.substr(0, a.alias.size()) != a.alias) continue;
    if (s.size() == a.alias.size() || std::strchr("-_. ", s[a.alias.size()]) != nullptr) {
      for (int m = 0; m < int(std::size(model_names)); ++m)
        if (model_names[m] == a.model) return m;
    }
  }
  // Library spelling in lower case ("modified_cam_clay") is covered by the
  // upper-casing above.
  return -1;
}

int model_index_from_c_string(const char* name) {
  return name ? model_index_from_name(name, int(std::strlen(name))) : -1;
}

std::string_view model_name(int index) { return model_names[index]; }

std::span<const VariableInfo> parameter_table(int index) {
  return models::parameter_infos(model_names[index]);
}
std::span<const VariableInfo> state_table(int index) {
  return models::state_infos(model_names[index]);
}
int n_model_parameters(int index) { return int(parameter_table(index).size()); }
int n_legacy_model_parameters(int index) {
  // microstructural: eta_fade (PROPS 14) was appended in session 3
  return model_names[index] == "microstructural" ? n_model_parameters(index) - 1 : n_model_parameters(index);
}
int n_model_states(int index) { return int(state_table(index).size()); }

namespace {

/// One material (model kind + PROPS) built once per thread.
struct CacheEntry {
  int model = -1;
  int nprops = 0;
  std::array<char, 80> cmname{};  ///< CMNAME as passed (fast path: no parsing)
  int cmname_len = -1;
  std::array<double, max_props> props{};
  std::unique_ptr<Model> instance;
  IntegrationOptions options;
  InitialConditions initial;
  /// The state is built from the incoming STRESS (every model with a p_min, i.e. all but
  /// linear_elastic): p must exceed p_min there (p in the model's invariants).
  bool needs_initial_stress = false;
  double p_min = 0.0;
  InvariantSet invariants = InvariantSet::plane_2d;
  std::string error;  // non-empty: PROPS could not be turned into a model
};

struct Cache {
  std::array<CacheEntry, 8> entries;
  int next = 0;
};
thread_local Cache cache;

/// Builds the model and options from PROPS (see umat.h for the layout).
void build_entry(CacheEntry& e) {
  e.instance.reset();
  e.error.clear();
  const auto table = parameter_table(e.model);
  const int p_full = int(table.size()), p_legacy = n_legacy_model_parameters(e.model);
  // Model parameters given: the full table, or the older layout without the
  // appended parameters (they take their table defaults).
  // The optional seventh tail entry (step_error_tolerance) needs the full table: the older
  // layout plus seven would read as the full one plus six (microstructural: 13 + 7 = 14 + 6).
  int p = -1;
  for (const int n : {p_full, p_legacy})
    if (e.nprops == n || e.nprops == n + n_tail_props || (n == p_full && e.nprops == n + n_tail_props_extended)) {
      p = n;
      break;
    }
  if (p < 0) {
    e.error = "NPROPS = " + std::to_string(e.nprops) + " for model '" +
              std::string(model_names[e.model]) + "'; expected " + std::to_string(p_full) + ", " +
              std::to_string(p_full + n_tail_props) + " or " + std::to_string(p_full + n_tail_props_extended) +
              (p_legacy != p_full ? " (or the layout without the appended parameters, " +
                                        std::to_string(p_legacy) + " or " +
                                        std::to_string(p_legacy + n_tail_props) + ")"
                                  : std::string()) +
              " (see docs/umat.md)";
    return;
  }
  // NPROPS of the older layout (e.g. 19 for microstructural: a full PROPS list missing one entry
  // reads so) is said with every error, so that a shifted list is recognised as such.
  const auto layout_note = [&]() -> std::string {
    if (p == p_full) return std::string();
    const std::string full_name(table[std::size_t(p_legacy)].name);
    return " (NPROPS = " + std::to_string(e.nprops) + " is read as the layout without '" + full_name +
           "': PROPS(1.." + std::to_string(p_legacy) + ") the parameters" +
           (e.nprops == p + n_tail_props
                ? ", PROPS(" + std::to_string(p_legacy + 1) + ".." + std::to_string(e.nprops) +
                      ") the six integrator/initial-state entries"
                : std::string()) +
           "; the full layout has " + std::to_string(p_full + n_tail_props) + " (or " +
           std::to_string(p_full) + "), PROPS(" + std::to_string(p_legacy + 1) + ") = '" + full_name +
           "'; see docs/umat.md)";
  };
  ParameterSet parameters;
  for (int i = 0; i < p; ++i) {
    if (!std::isfinite(e.props[std::size_t(i)])) {
      e.error = "PROPS(" + std::to_string(i + 1) + ") (" + std::string(table[std::size_t(i)].name) +
                ") is not finite" + layout_note();
      return;
    }
    parameters[std::string(table[std::size_t(i)].name)] = e.props[std::size_t(i)];
  }
  IntegrationOptions o;
  InitialConditions ic;
  const int n_tail = e.nprops - p;  // 0, 6 or 7 (the optional step_error_tolerance)
  if (n_tail >= n_tail_props) {
    const double* t = e.props.data() + p;
    // every tail entry finite; 0 (or below, documented) takes the default, except the integrator code
    for (int k = 0; k < n_tail; ++k)
      if (!std::isfinite(t[k])) {
        e.error = "PROPS(" + std::to_string(p + k + 1) + ") (" + props_tail[k].name + ") is not finite" +
                  layout_note();
        return;
      }
    const double code = t[0];
    if (!(code == 0.0 || code == 1.0 || code == 2.0)) {
      e.error = "PROPS(" + std::to_string(p + 1) +
                ") (integrator) must be 0 (implicit), 1 (explicit substepping) or 2 (forward "
                "Euler), got " + format_g(code, 17) + layout_note();
      return;
    }
    o.integrator = IntegratorKind(int(code));
    if (t[1] > 0) o.yield_tolerance = t[1];
    if (t[2] > 0) o.substep_tolerance = t[2];
    if (t[3] > 0) {
      if (!(t[3] >= 1 && t[3] < 1e6 && t[3] == std::floor(t[3]))) {
        e.error = "PROPS(" + std::to_string(p + 4) + ") (max_iterations) must be <= 0 (the default, 50) or a whole " +
                  "number from 1 to 999999, got " + format_g(t[3], 17) + layout_note();
        return;
      }
      o.max_iterations = int(t[3]);
    }
    // the driver's --ocr / --e0 and the material files' bounds: OCR in [1, 1e6], e0 in (0, 10]
    if (t[4] > 0) {
      if (!(t[4] >= 1.0 && t[4] <= 1e6)) {
        e.error = "PROPS(" + std::to_string(p + 5) + ") (initial_ocr) must be <= 0 (the default, 1) or in [1, 1e6], got " +
                  format_g(t[4], 17) + layout_note();
        return;
      }
      ic.overconsolidation_ratio = t[4];
    }
    if (t[5] > 0) {
      if (!(t[5] <= 10.0)) {
        e.error = "PROPS(" + std::to_string(p + 6) + ") (initial_void_ratio) must be <= 0 (the model's default) or in (0, 10], got " +
                  format_g(t[5], 17) + layout_note();
        return;
      }
      ic.void_ratio = t[5];
    }
    if (n_tail == n_tail_props_extended && t[6] > 0) {
      if (t[6] > 1) {
        e.error = "PROPS(" + std::to_string(p + 7) + ") (step_error_tolerance) must be <= 0 (off) or in (0, 1], got " +
                  format_g(t[6], 17);
        return;
      }
      if (o.integrator != IntegratorKind::implicit_backward_euler) {
        e.error = "PROPS(" + std::to_string(p + 7) + ") (step_error_tolerance) = " + format_g(t[6], 17) +
                  " applies to the implicit integrator only (PROPS(" + std::to_string(p + 1) + ") = 0), got integrator " +
                  format_g(t[0], 17) + " (explicit substepping has its own control: substep_tolerance)";
        return;
      }
      o.step_error_tolerance = t[6];
    }
  }
  try {
    e.instance = make_model(model_names[e.model], parameters);
  } catch (const ParameterError& ex) {  // one parameter named (its bounds, or kappa < lambda): its PROPS index
    std::string where;
    for (int i = 0; i < p; ++i)
      if (table[std::size_t(i)].name == ex.parameter())
        where = "PROPS(" + std::to_string(i + 1) + ") (" + ex.parameter() + "): ";
    e.error = std::string("PROPS do not define a valid '") + std::string(model_names[e.model]) + "': " + where +
              ex.what() + layout_note();
    return;
  } catch (const std::exception& ex) {
    e.error = std::string("PROPS do not define a valid '") + std::string(model_names[e.model]) +
              "': " + ex.what() + layout_note();
    return;
  }
  e.options = o;
  e.initial = ic;
  const ParameterSet values = e.instance->parameters();
  const auto p_min = values.find("p_min"), inv = values.find("invariants");
  e.needs_initial_stress = p_min != values.end();
  e.p_min = e.needs_initial_stress ? p_min->second : 0.0;
  e.invariants = (inv != values.end() && inv->second == 1.0) ? InvariantSet::three_d : InvariantSet::plane_2d;
}

/// The entry of exactly this CMNAME and PROPS, or nullptr.
CacheEntry* find_cached(const char* cmname, int cmname_len, const double* props, int nprops) {
  if (!cmname || nprops < 0 || nprops > max_props) return nullptr;
  cmname_len = std::clamp(cmname_len, 0, 80);
  for (auto& e : cache.entries) {
    if (e.model >= 0 && e.cmname_len == cmname_len && e.nprops == nprops &&
        std::memcmp(e.cmname.data(), cmname, std::size_t(cmname_len)) == 0 &&
        std::memcmp(e.props.data(), props, sizeof(double) * std::size_t(nprops)) == 0)
      return &e;
  }
  return nullptr;
}

CacheEntry& lookup(int model, const double* props, int nprops) {
  for (auto& e : cache.entries) {
    if (e.model == model && e.nprops == nprops &&
        std::memcmp(e.props.data(), props, sizeof(double) * std::size_t(nprops)) == 0)
      return e;
  }
  CacheEntry& e = cache.entries[std::size_t(cache.next)];
  cache.next = (cache.next + 1) % int(cache.entries.size());
  e.model = model;
  e.nprops = nprops;
  std::fill(e.props.begin(), e.props.end(), 0.0);
  std::copy(props, props + nprops, e.props.begin());
  build_entry(e);
  return e;
}

double step_ratio(double suggested) {
  double r = (std::isfinite(suggested) && suggested > 0 && suggested < 1) ? suggested : 0.25;
  return std::max(r, 0.01);
}

}  // namespace

void run_umat(const UmatCall& c) {
  const int ntens = c.ntens;
  auto fail_before_model = [&](const char* text) {
    set_error(text);
    *c.pnewdt = std::min(*c.pnewdt, 0.25);
    std::fill(c.ddsdde, c.ddsdde + std::size_t(std::max(ntens, 0) * std::max(ntens, 0)), 0.0);
  };
  if (!((c.ndi == 3 && c.nshr == 3 && ntens == 6) || (c.ndi == 3 && c.nshr == 1 && ntens == 4))) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "NDI = %d, NSHR = %d, NTENS = %d not supported (3D: 3/3/6; plane strain or "
                  "axisymmetric: 3/1/4; plane stress is not supported)",
                  c.ndi, c.nshr, ntens);
    if (ntens > 0 && ntens <= 6) fail_before_model(text);
    else { set_error(text); *c.pnewdt = std::min(*c.pnewdt, 0.25); }
    return;
  }
  CacheEntry* cached = find_cached(c.cmname, c.cmname_len, c.props, c.nprops);
  const int model = cached ? cached->model : model_index_from_name(c.cmname, c.cmname_len);
  if (model < 0) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "CMNAME '%.*s' names no model (MICROSTRUCTURAL, MODIFIED_CAM_CLAY|MCC, "
                  "ORIGINAL_CAM_CLAY|OCC, LINEAR_ELASTIC|ELASTIC)",
                  std::max(0, std::min(c.cmname_len, 80)), c.cmname ? c.cmname : "");
    fail_before_model(text);
    return;
  }
  if (c.nprops < 0 || c.nprops > max_props) {
    fail_before_model("NPROPS out of range [0, 64]");
    return;
  }
  CacheEntry& e = cached ? *cached : lookup(model, c.props, c.nprops);
  if (!cached && c.cmname) {
    e.cmname_len = std::clamp(c.cmname_len, 0, 80);
    std::memcpy(e.cmname.data(), c.cmname, std::size_t(e.cmname_len));
  }
  if (!e.instance) {
    fail_before_model(e.error.c_str());
    return;
  }
  const Model& m = *e.instance;
  const int ns = int(m.state_table().size());
  if (c.nstatv < ns + n_adapter_states) {
    char text[160];
    std::snprintf(text, sizeof text, "NSTATV = %d for model '%s'; at least %d needed (see docs/umat.md)",
                  c.nstatv, std::string(model_names[model]).c_str(), ns + n_adapter_states);
    fail_before_model(text);
    return;
  }

  double* adapter = c.statev + ns;
  const bool initialise = adapter[0] != 1.0;
  // The start of the increment must be a state: a non-finite incoming STRESS (or STATEV(1..S)
  // of an initialised point) is the host's, and cutting the step cannot mend it. STRESS and
  // STATEV stay as received, umat_status = 3, DDSDDE zero, PNEWDT <= 0.25, the message printed.
  auto fail_on_start = [&](Status status, const char* text) {
    fail_before_model(text);
    adapter[1] = double(static_cast<int>(status));
    adapter[2] = 0.0;
  };
  for (int k = 0; k < ntens; ++k)
    if (!std::isfinite(c.stress[k])) {
      char text[300];
      std::snprintf(text, sizeof text,
                    "%s STRESS(%d) = %g at element %d, point %d is not finite: there is no "
                    "start-of-increment state to integrate from (STRESS and STATEV left as received; "
                    "docs/umat.md, failure policy)",
                    initialise ? "initial" : "incoming", k + 1, c.stress[k], c.noel, c.npt);
      fail_on_start(Status::non_finite_input, text);
      return;
    }
  if (!initialise)
    for (int k = 0; k < ns; ++k)
      if (!std::isfinite(c.statev[k])) {
        char text[300];
        std::snprintf(text, sizeof text,
                      "incoming STATEV(%d) (%s) = %g at element %d, point %d is not finite: there is "
                      "no start-of-increment state to integrate from (STRESS and STATEV left as "
                      "received)",
                      k + 1, std::string(m.state_table()[std::size_t(k)].name).c_str(), c.statev[k],
                      c.noel, c.npt);
        fail_on_start(Status::non_finite_input, text);
        return;
      }
  const Vector6 stress_n = stress_to_mandel(c.stress, ntens);
  // The state is built from STRESS: p <= p_min there (zero is Abaqus's default without
  // *INITIAL CONDITIONS, TYPE=STRESS) would give p_x = p_min, i.e. a material without strength and
  // stiffness (microstructural) or one cut back on every call (Cam-clay). A configuration error.
  if (initialise && e.needs_initial_stress) {
    const double p = tensor::invariants(tensor::to_compression_positive(stress_n), e.invariants).p;
    if (!(p > e.p_min)) {
      char text[512];
      std::snprintf(text, sizeof text,
                    "initial STRESS at element %d, point %d has p = %g Pa (compression positive, %s "
                    "invariants) <= p_min = %g Pa: model '%s' cannot build its state from it (a zero "
                    "STRESS is Abaqus's default without *INITIAL CONDITIONS, TYPE=STRESS). Set an "
                    "initial stress with p > p_min (*INITIAL CONDITIONS, TYPE=STRESS, e.g. "
                    "geostatic), or preset STATEV with umat_initialised = 1 (TYPE=SOLUTION)",
                    c.noel, c.npt, p == 0.0 ? 0.0 : p, e.invariants == InvariantSet::three_d ? "3d" : "plane_2d",
                    e.p_min, std::string(model_names[model]).c_str());
      fail_on_start(Status::inadmissible_state, text);
      return;
    }
  }
  const Vector6 dstrain = strain_to_mandel(c.dstran, ntens);
  StateVector state_n{};
  if (initialise) {
    InitialConditions ic = e.initial;
    ic.stress = stress_n;
    state_n = m.initial_state(ic);
    adapter[0] = 1.0;
  } else {
    std::copy(c.statev, c.statev + ns, state_n.begin());
  }

  const Result r = m.integrate(stress_n, state_n, dstrain, e.options);
  adapter[1] = double(static_cast<int>(r.status));
  adapter[2] = double(r.iterations);
  // Zero thermal / energy couplings the models do not have.
  *c.rpl = 0.0;
  *c.drpldt = 0.0;
  std::fill(c.ddsddt, c.ddsddt + ntens, 0.0);
  std::fill(c.drplde, c.drplde + ntens, 0.0);

  bool ok = is_success(r.status) && r.stress.allFinite() && r.tangent.allFinite();
  for (int i = 0; ok && i < ns; ++i) ok = std::isfinite(r.state[std::size_t(i)]);
  if (ok) {
    // Energies per unit volume, trapezoidal over the increment (tension
    // positive, Mandel dot = tensor contraction): dW = (s_n + s)/2 : d eps,
    // elastic part d eps^e = D_n^-1 (s - s_n) with the start-of-increment
    // isotropic moduli (K, G read off D_n), SPD += dW - (s_n + s)/2 : d eps^e,
    // SSE += the rest. K(p) elasticity is hypoelastic: SSE is the integrated
    // elastic work, not a state function. SCD (creep) is left as received.
    if (c.sse || c.spd) {
      const Matrix6 d_n = m.elastic_tangent(stress_n, state_n);
      const double G = 0.5 * (d_n(0, 0) - d_n(0, 1)), K = d_n(0, 1) + 2 * G / 3;
      const Vector6 ds = r.stress - stress_n, s_mid = 0.5 * (r.stress + stress_n);
      const double tr = ds(0) + ds(1) + ds(2);
      Vector6 de_el = ds / (2 * G);
      de_el.head<3>().array() += tr / (9 * K) - tr / (6 * G);
      const double w = s_mid.dot(dstrain), w_el = s_mid.dot(de_el);
      if (std::isfinite(w) && std::isfinite(w_el) && G > 0 && K > 0) {
        if (c.sse) *c.sse += w_el;
        if (c.spd) *c.spd += w - w_el;
      }
    }
    mandel_to_stress(r.stress, c.stress, ntens);
    std::copy(r.state.begin(), r.state.begin() + ns, c.statev);
    mandel_to_ddsdde(r.tangent, c.ddsdde, ntens);
    if (r.tangent_rough && r.status == Status::converged)
      std::snprintf(last_error, sizeof last_error,
                    "explicit substepping tangent (element %d, point %d): DDSDDE differences perturbed updates that "
                    "take different substep decisions and may be off by up to ~STOL |sigma|/1e-7 (docs/umat.md, "
                    "'Tangent: accuracy and symmetry'); stress, state and PNEWDT are unaffected",
                    c.noel, c.npt);
    if (r.status == Status::converged_unreliable) {
      const double ratio = step_ratio(r.suggested_step_ratio);
      *c.pnewdt = std::min(*c.pnewdt, ratio);
      if (r.local_error_estimate > e.options.step_error_tolerance && e.options.step_error_tolerance > 0)
        std::snprintf(last_error, sizeof last_error,
                      "integration converged_unreliable (element %d, point %d): local error estimate %.3g above "
                      "step_error_tolerance %.3g, result kept, step ratio %g requested through PNEWDT",
                      c.noel, c.npt, r.local_error_estimate, e.options.step_error_tolerance, ratio);
      else
        std::snprintf(last_error, sizeof last_error,
                      "integration converged_unreliable (element %d, point %d): result kept, step ratio "
                      "%g requested through PNEWDT",
                      c.noel, c.npt, ratio);
    }
    return;
  }
  // Failure: start-of-increment stress and state (written back: the first
  // call may have built the state), elastic stiffness, smaller step.
  std::copy(state_n.begin(), state_n.begin() + ns, c.statev);
  if (is_success(r.status)) adapter[1] = double(static_cast<int>(Status::converged_unreliable));
  Matrix6 de = m.elastic_tangent(stress_n, state_n);
  if (!de.allFinite()) de.setZero();
  mandel_to_ddsdde(de, c.ddsdde, ntens);
  *c.pnewdt = std::min(*c.pnewdt, step_ratio(r.suggested_step_ratio));
  std::snprintf(last_error, sizeof last_error, "integration failed: %s (element %d, point %d)",
                to_string(r.status), c.noel, c.npt);
}

int nstatv(int model) { return n_model_states(model) + n_adapter_states; }

}  // namespace microplast::umat

using namespace microplast;
using namespace microplast::umat;

extern "C" {

void umat_(double* stress, double* statev, double* ddsdde, double* sse, double* spd, double* scd,
           double* rpl, double* ddsddt, double* drplde, double* drpldt, const double* stran,
           const double* dstran, const double* time, const double* dtime, const double* temp,
           const double* dtemp, const double* predef, const double* dpred, const char* cmname,
           const int* ndi, const int* nshr, const int* ntens, const int* nstatv_, const double* props,
           const int* nprops, const double* coords, const double* drot, double* pnewdt,
           const double* celent, const double* dfgrd0, const double* dfgrd1, const int* noel,
           const int* npt, const int* layer, const int* kspt, const int* kstep, int* kinc,
           int cmname_len) {
  (void)scd, (void)stran, (void)time, (void)dtime, (void)temp, (void)dtemp;
  (void)predef, (void)dpred, (void)coords, (void)drot, (void)celent, (void)dfgrd0, (void)dfgrd1;
  (void)layer, (void)kspt, (void)kstep, (void)kinc;
  last_error[0] = '\0';  // the message belongs to this call only
  UmatCall c{stress, statev, ddsdde, rpl, ddsddt, drplde, drpldt, dstran, cmname, cmname_len,
             *ndi, *nshr, *ntens, *nstatv_, props, *nprops, pnewdt, noel ? *noel : 0,
             npt ? *npt : 0, sse, spd};
  try {
    run_umat(c);
  } catch (const std::exception& e) {  // nothing may escape into Fortran
    set_error(e.what());
    *pnewdt = std::min(*pnewdt, 0.25);
  } catch (...) {
    set_error("unknown exception");
    *pnewdt = std::min(*pnewdt, 0.25);
  }
}

int microplast_umat_nstatv(const char* model) {
  const int m = model_index_from_c_string(model);
  if (m < 0) return -1;
  return nstatv(m);
}

int microplast_umat_nprops(const char* model) {
  const int m = model_index_from_c_string(model);
  if (m < 0) return -1;
  return n_model_parameters(m) + n_tail_props;
}

int microplast_umat_props_from_file(const char* path, const char* model, double* props,
                                    int max_props_, int* nprops, char* message, int message_len) {
  copy_message("", message, message_len);
  if (nprops) *nprops = 0;
  try {
    if (!path || !props || !nprops) throw std::invalid_argument("null argument");
    std::string name;
    if (model && *model) {
      const int m = model_index_from_c_string(model);
      if (m < 0) throw std::invalid_argument(std::string("unknown model '") + model + "'");
      name = std::string(model_names[m]);
    }
    const io::MaterialSpec spec = io::load_material(path, name);
    const auto instance = io::build_model(spec);
    const auto table = instance->parameter_table();
    const ParameterSet values = instance->parameters();
    const int n = int(table.size()) + n_tail_props;
    if (n > max_props_)
      throw std::invalid_argument("max_props = " + std::to_string(max_props_) + " < " +
                                  std::to_string(n) + " PROPS needed");
    for (std::size_t i = 0; i < table.size(); ++i) {
      const auto it = values.find(table[i].name);
      if (it == values.end())
        throw std::logic_error("model reports no value for parameter " + std::string(table[i].name));
      props[i] = it->second;
    }
    double* t = props + table.size();
    t[0] = double(static_cast<int>(spec.integration.integrator));
    t[1] = spec.integration.yield_tolerance;
    t[2] = spec.integration.substep_tolerance;
    t[3] = double(spec.integration.max_iterations);
    t[4] = spec.initial.overconsolidation_ratio;
    t[5] = std::isfinite(spec.initial.void_ratio) ? spec.initial.void_ratio : 0.0;
    *nprops = n;
    return 0;
  } catch (const std::exception& e) {
    copy_message(e.what(), message, message_len);
    return 1;
  }
}

int microplast_umat_initial_mean_stress(const char* path, double* p0, char* message,
                                        int message_len) {
  copy_message("", message, message_len);
  try {
    if (!path || !p0) throw std::invalid_argument("null argument");
    // Any model of the file will do: the initial state is shared.
    const io::MaterialSpec spec = io::load_material(path, "");
    if (!std::isfinite(spec.initial_mean_stress))
      throw std::invalid_argument(std::string(path) + ": no p0 in reference_state / initial_state");
    *p0 = spec.initial_mean_stress;
    return 0;
  } catch (const std::exception& e) {
    copy_message(e.what(), message, message_len);
    return 1;
  }
}

int microplast_umat_prop_name(const char* model, int index, char* name, int name_len) {
  const int m = model_index_from_c_string(model);
  if (m < 0 || index < 0) return -1;
  const auto table = parameter_table(m);
  std::string s;
  if (index < int(table.size())) s = std::string(table[std::size_t(index)].name);
  else if (index < int(table.size()) + n_tail_props_extended) s = props_tail[index - int(table.size())].name;
  else return -1;
  copy_message(s, name, name_len);
  return 0;
}

int microplast_umat_statev_name(const char* model, int index, char* name, int name_len) {
  const int m = model_index_from_c_string(model);
  if (m < 0 || index < 0) return -1;
  const auto table = state_table(m);
  static constexpr const char* tail[n_adapter_states] = {"umat_initialised", "umat_status",
                                                         "umat_iterations"};
  std::string s;
  if (index < int(table.size())) s = std::string(table[std::size_t(index)].name);
  else if (index < int(table.size()) + n_adapter_states) s = tail[index - int(table.size())];
  else return -1;
  copy_message(s, name, name_len);
  return 0;
}

int microplast_umat_last_error(char* message, int message_len) {
  copy_message(last_error, message, message_len);
  return int(std::strlen(last_error));
}

}  // extern "C"
