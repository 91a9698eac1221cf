// The models of the library, each a composition of an elasticity law, a
// yield function, a flow rule and a hardening law, all integrated by the
// integrators of microplast/integrators/return_mapping.hpp.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "microplast/elasticity/elasticity.hpp"
#include "microplast/flow/flow_rule.hpp"
#include "microplast/flow/stress_dilatancy.hpp"
#include "microplast/hardening/hardening.hpp"
#include "microplast/integrators/return_mapping.hpp"
#include "microplast/model.hpp"
#include "microplast/models/tables.hpp"
#include "microplast/tensor/mandel.hpp"
#include "microplast/yield/microstructural.hpp"
#include "microplast/yield/modified_cam_clay.hpp"
#include "microplast/yield/original_cam_clay.hpp"

namespace microplast {

const char* to_string(Status s) {
  switch (s) {
    case Status::converged: return "converged";
    case Status::converged_unreliable: return "converged_unreliable";
    case Status::max_iterations: return "max_iterations";
    case Status::non_finite_input: return "non_finite_input";
    case Status::inadmissible_state: return "inadmissible_state";
    case Status::inadmissible_parameters: return "inadmissible_parameters";
  }
  return "unknown";
}

const char* to_string(IntegratorKind k) {
  switch (k) {
    case IntegratorKind::implicit_backward_euler: return "implicit_backward_euler";
    case IntegratorKind::explicit_substepping: return "explicit_substepping";
    case IntegratorKind::forward_euler: return "forward_euler";
  }
  return "unknown";
}

namespace {

constexpr double deg = 3.14159265358979323846 / 180.0;
constexpr double kPa = 1e3;
/// Void ratio of the microstructural model's points when InitialConditions
/// gives none: the paper's initial 2D void ratio (e does not enter the model).
constexpr double default_void_ratio_microstructural = 0.2685;

/// A value in a message: the shortest %g (6 to 17 digits) that reads back as v, so that -1e-07
/// does not read "-0.000000" (std::to_string's %f). microplast::format_exact (support/format.hpp)
/// written here with snprintf: this library depends on Eigen only (material/core/CMakeLists.txt).
std::string message_number(double v) {
  if (std::isnan(v)) return "nan";
  char b[40];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(b, sizeof b, "%.*g", digits, v);
    if (digits == 17 || std::strtod(b, nullptr) == v) break;
  }
  return b;
}

/// Validated parameter values in table order, with defaults filled in.
ParameterSet validate(std::string_view model, const ParameterSet& given) {
  const auto specs = models::parameter_specs(model);
  for (const auto& [name, value] : given) {
    bool known = false;
    for (const auto& s : specs) known = known || s.info.name == name;
    if (!known) {
      std::string list;
      for (const auto& s : specs) list += (list.empty() ? "" : ", ") + std::string(s.info.name);
      throw ParameterError(name, "model '" + std::string(model) + "': unknown parameter '" + name +
                                  "' (parameters: " + list + ")");
    }
  }
  ParameterSet out;
  for (const auto& s : specs) {
    const std::string name(s.info.name);
    auto it = given.find(name);
    double v;
    if (it == given.end()) {
      if (std::isnan(s.default_value))
        throw ParameterError(name, "model '" + std::string(model) + "': missing parameter '" + name + "' in " +
                                    models::format_bounds(s) + " " + std::string(s.info.unit));
      v = s.default_value;
    } else {
      v = it->second;
    }
    if (!(v >= s.info.lower && v <= s.info.upper) || (s.integer && v != std::round(v)))
      throw ParameterError(name, "model '" + std::string(model) + "': parameter '" + name + "' = " +
                                  message_number(v) + " outside its range " + models::format_bounds(s) +
                                  (s.integer ? " (an integer code)" : "") + " " + std::string(s.info.unit));
    out[name] = v;
  }
  return out;
}

// ---------------------------------------------------------------------------
// Laws (see the concept in return_mapping.hpp).
// ---------------------------------------------------------------------------
struct MicrostructuralLaw {
  InvariantSet invariants;
  double p_min;
  elasticity::PressureDependent elastic;
  yield::MicrostructuralSmooth surface;
  bool associated;
  flow::StressDilatancy dilatancy;
  hardening::ContactDensity contacts;
  double eta_most_dilative;  ///< upper end of the scalar implicit return (stress_dilatancy.hpp)

  explicit MicrostructuralLaw(const ParameterSet& P)
      : invariants(static_cast<InvariantSet>(static_cast<int>(P.at("invariants")))),
        p_min(P.at("p_min")),
        elastic{P.at("K_ref"), P.at("p_ref"), P.at("m_K"), P.at("nu"), P.at("p_min")},
        surface{P.at("kappa"), P.at("n")},
        associated(P.at("flow_rule") == 0),
        dilatancy{P.at("phi_cs_deg") * deg, invariants, P.at("eta_fade")},
        contacts{P.at("N_ref"), P.at("p_ref"), P.at("beta"), P.at("h_N")},
        eta_most_dilative(dilatancy.most_dilative_stress_ratio()) {}

  elasticity::Moduli moduli(double p, double e) const { return elastic.moduli(p, e); }
  yield::Derivatives yield(double p, double q, double px) const { return yield::evaluate(surface, p, q, px); }
  flow::Direction flow(double p, double q, double /*px*/, const yield::Derivatives& f) const {
    return associated ? flow::associated(f) : dilatancy.direction(p, q);
  }
  /// Stress-dilatancy: m = m(q/p), the implicit return is a scalar equation in q/p.
  bool flow_depends_on_stress_ratio_only() const { return !associated; }
  double flow_stress_ratio_limit() const { return eta_most_dilative; }
  double flow_tip_fade() const { return dilatancy.eta_fade; }
  double p_x(const StateVector& s) const { return contacts.p_x(s[0]); }
  double void_ratio(const StateVector& s) const { return s[2]; }
  double hardening_modulus(double /*e*/) const { return contacts.modulus(); }
  bool admissible(const StateVector& s) const {
    return s[0] > 0 && s[2] > -1 && std::isfinite(p_x(s)) && p_x(s) > 0;
  }
  void write_state(const StateVector& s_n, double px, double dv, double dq, double e, StateVector& out) const {
    out = s_n;
    out[0] = contacts.N_from_p_x(px);
    out[1] = px;
    out[2] = e;
    out[3] = s_n[3] + dv;
    out[4] = s_n[4] + dq;
  }
  StateVector initial_state(double p0, const InitialConditions& ic) const {
    StateVector s{};
    const double px = ic.overconsolidation_ratio * p0;
    s[0] = contacts.N_from_p_x(px);
    s[1] = px;
    s[2] = std::isnan(ic.void_ratio) ? default_void_ratio_microstructural : ic.void_ratio;
    return s;
  }
};

template <class Surface>
struct CamClayLaw {
  InvariantSet invariants;
  double p_min;
  elasticity::CamClay elastic;
  Surface surface;
  hardening::CamClayVolumetric hard;
  double lambda, kappa, e_N;

  explicit CamClayLaw(const ParameterSet& P)
      : invariants(static_cast<InvariantSet>(static_cast<int>(P.at("invariants")))),
        p_min(P.at("p_min")),
        elastic{P.at("kappa"), P.at("nu"), P.at("p_min")},
        surface{P.at("M")},
        hard{P.at("lambda"), P.at("kappa")},
        lambda(P.at("lambda")),
        kappa(P.at("kappa")),
        e_N(P.at("e_N")) {
    if (!(kappa < lambda))
      throw ParameterError("kappa", "parameter 'kappa' = " + message_number(kappa) +
                                  " must be smaller than 'lambda' = " + message_number(lambda));
  }

  elasticity::Moduli moduli(double p, double e) const { return elastic.moduli(p, e); }
  yield::Derivatives yield(double p, double q, double px) const { return yield::evaluate(surface, p, q, px); }
  flow::Direction flow(double, double, double, const yield::Derivatives& f) const { return flow::associated(f); }

  /// Modified Cam-clay: m_q = 2 q/p_x^2 (the implicit return eliminates q; return_mapping.hpp).
  bool deviatoric_flow_linear_in_q() const { return std::is_same_v<Surface, yield::ModifiedCamClay>; }
  /// m_q/q = f_qq = 2/p_x^2 (F = t^2 + M^2 r (r - 1)), independent of p.
  flow::DeviatoricFlowFactor deviatoric_flow_factor(double /*p*/, double px) const {
    const double ix = 1.0 / px, w = 2 * ix * ix;
    return {w, 0.0, -2 * w * ix};
  }
  double p_x(const StateVector& s) const { return s[0]; }
  double void_ratio(const StateVector& s) const { return s[1]; }
  double hardening_modulus(double e) const { return hard.modulus(e); }
  bool admissible(const StateVector& s) const { return s[0] > 0 && s[1] > -1; }
  void write_state(const StateVector& s_n, double px, double dv, double dq, double e, StateVector& out) const {
    out = s_n;
    out[0] = px;
    out[1] = e;
    out[2] = s_n[2] + dv;
    out[3] = s_n[3] + dq;
  }
  /// Default void ratio: on the unload-reload line through p_x on the NCL,
  /// e = e_N - lambda ln(p_x/1 kPa) + kappa ln(p_x/p0).
  StateVector initial_state(double p0, const InitialConditions& ic) const {
    StateVector s{};
    const double px = ic.overconsolidation_ratio * p0;
    s[0] = px;
    s[1] = std::isnan(ic.void_ratio) ? e_N - lambda * std::log(px / kPa) + kappa * std::log(px / p0) : ic.void_ratio;
    return s;
  }
};

template <class Law>
class ElastoplasticModel final : public Model {
 public:
  ElastoplasticModel(std::string name, const ParameterSet& validated)
      : name_(std::move(name)), parameters_(validated), law_(validated) {
    parameter_table_ = models::parameter_infos(name_);
    state_table_ = models::state_infos(name_);
  }
  std::string_view name() const override { return name_; }
  std::span<const VariableInfo> parameter_table() const override { return parameter_table_; }
  std::span<const VariableInfo> state_table() const override { return state_table_; }
  ParameterSet parameters() const override { return parameters_; }

  StateVector initial_state(const InitialConditions& ic) const override {
    const tensor::Invariants inv =
        tensor::invariants(tensor::to_compression_positive(ic.stress), law_.invariants);
    return law_.initial_state(std::max(inv.p, law_.p_min), ic);
  }
  Result integrate(const Vector6& stress_n, const StateVector& state_n, const Vector6& strain_increment,
                   const IntegrationOptions& options) const override {
    return integrators::integrate(law_, stress_n, state_n, state_table_.size(), strain_increment, options);
  }
  double yield_value(const Vector6& stress, const StateVector& state) const override {
    const tensor::Invariants inv = tensor::invariants(tensor::to_compression_positive(stress), law_.invariants);
    return law_.yield(std::max(inv.p, law_.p_min), inv.q, law_.p_x(state)).value;
  }
  Matrix6 elastic_tangent(const Vector6& stress, const StateVector& state) const override {
    const tensor::Invariants inv = tensor::invariants(tensor::to_compression_positive(stress), law_.invariants);
    const elasticity::Moduli m = law_.moduli(std::max(inv.p, law_.p_min), law_.void_ratio(state));
    return tensor::isotropic_stiffness(m.K, m.G);
  }
  const Law& law() const { return law_; }

 private:
  std::string name_;
  ParameterSet parameters_;
  Law law_;
  std::span<const VariableInfo> parameter_table_, state_table_;
};

class LinearElasticModel final : public Model {
 public:
  explicit LinearElasticModel(const ParameterSet& P) : parameters_(P), law_{P.at("E"), P.at("nu")} {
    const elasticity::Moduli m = law_.moduli(0, 0);
    D_ = tensor::isotropic_stiffness(m.K, m.G);
  }
  std::string_view name() const override { return "linear_elastic"; }
  std::span<const VariableInfo> parameter_table() const override { return models::parameter_infos(name()); }
  std::span<const VariableInfo> state_table() const override { return {}; }
  ParameterSet parameters() const override { return parameters_; }
  StateVector initial_state(const InitialConditions&) const override { return StateVector{}; }
  Result integrate(const Vector6& stress_n, const StateVector& state_n, const Vector6& de,
                   const IntegrationOptions& options) const override {
    Result r;
    if (!stress_n.allFinite() || !de.allFinite()) {
      r.stress = stress_n.allFinite() ? stress_n : Vector6::Zero();
      r.state = state_n;
      r.status = Status::non_finite_input;
      r.suggested_step_ratio = 0.5;
      return r;
    }
    r.stress = stress_n + D_ * de;
    r.state = state_n;
    if (options.tangent != TangentRequest::none) r.tangent = D_;
    return r;
  }
  double yield_value(const Vector6&, const StateVector&) const override { return -1.0; }
  Matrix6 elastic_tangent(const Vector6&, const StateVector&) const override { return D_; }

 private:
  ParameterSet parameters_;
  elasticity::Linear law_;
  Matrix6 D_;
};

}  // namespace

std::unique_ptr<Model> make_model(std::string_view model_name, const ParameterSet& parameters) {
  const ParameterSet P = validate(model_name, parameters);
  if (model_name == "microstructural")
    return std::make_unique<ElastoplasticModel<MicrostructuralLaw>>("microstructural", P);
  if (model_name == "modified_cam_clay")
    return std::make_unique<ElastoplasticModel<CamClayLaw<yield::ModifiedCamClay>>>("modified_cam_clay", P);
  if (model_name == "original_cam_clay")
    return std::make_unique<ElastoplasticModel<CamClayLaw<yield::OriginalCamClay>>>("original_cam_clay", P);
  return std::make_unique<LinearElasticModel>(P);
}

}  // namespace microplast
