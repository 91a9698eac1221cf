#include "microplast/accuracy/paper_models.hpp"

#include <microplast/support/error.hpp>

namespace microplast::accuracy {

namespace {

double get(const ParameterSet& p, const char* name, double fallback) {
  const auto it = p.find(name);
  return it == p.end() ? fallback : it->second;
}

// "invariants" parameter: 0 = the paper's plane_2d set, otherwise 3D (the model table's encoding).
Invariants invariants_of(const ParameterSet& p) {
  return get(p, "invariants", 0.0) == 0.0 ? Invariants::plane_2d : Invariants::three_d;
}

}  // namespace

std::filesystem::path paper_calibration_file() { return MICROPLAST_PAPER_CALIBRATION; }

MicrostructuralParameters microstructural_rate_parameters(const ParameterSet& p) {
  MicrostructuralParameters m;
  m.kappa = get(p, "kappa", m.kappa);
  m.n = get(p, "n", m.n);
  m.N_ref = get(p, "N_ref", m.N_ref);
  m.p_ref = get(p, "p_ref", m.p_ref);
  m.beta = get(p, "beta", m.beta);
  m.h_N = get(p, "h_N", m.h_N);
  m.K_ref = get(p, "K_ref", m.K_ref);
  m.m_K = get(p, "m_K", m.m_K);
  m.nu = get(p, "nu", m.nu);
  m.phi_cs_deg = get(p, "phi_cs_deg", m.phi_cs_deg);
  m.p_min = get(p, "p_min", m.p_min);
  m.eta_fade = get(p, "eta_fade", m.eta_fade);
  m.flow_rule = static_cast<int>(get(p, "flow_rule", m.flow_rule));
  m.invariants = invariants_of(p);
  return m;
}

CamClayParameters cam_clay_rate_parameters(const ParameterSet& p) {
  CamClayParameters c;
  c.lambda = get(p, "lambda", c.lambda);
  c.kappa = get(p, "kappa", c.kappa);
  c.M = get(p, "M", c.M);
  c.nu = get(p, "nu", c.nu);
  c.p_min = get(p, "p_min", c.p_min);
  c.invariants = invariants_of(p);
  return c;
}

PaperModel paper_model(const std::string& name, int flow_rule, const std::filesystem::path& file) {
  PaperModel m;
  m.name = name;
  if (name == "microstructural") {
    m.spec = io::load_material(file, "microstructural");
    if (flow_rule >= 0) m.spec.parameters["flow_rule"] = static_cast<double>(flow_rule);
  } else if (name == "mcc" || name == "modified_cam_clay") {
    m.name = "mcc";
    m.spec = io::load_material(file, "modified_cam_clay");
  } else {
    throw InputError("command line", "--model", "'" + name + "' is not one of microstructural, mcc");
  }
  m.model = io::build_model(m.spec);
  // The reference gets the numbers the model uses: the file's values, and
  // for an optional key the file leaves out (e.g. eta_fade) the value of the
  // model's parameter table -- numbers only, no code of material/core.
  ParameterSet values = m.model->parameters();
  for (const auto& [key, v] : m.spec.parameters) values[key] = v;
  m.rates = m.name == "mcc" ? make_cam_clay_rates(cam_clay_rate_parameters(values))
                            : make_microstructural_rates(microstructural_rate_parameters(values));
  return m;
}

std::vector<PaperModel> paper_models(int flow_rule, const std::filesystem::path& file) {
  std::vector<PaperModel> v;
  v.push_back(paper_model("microstructural", flow_rule, file));
  v.push_back(paper_model("mcc", -1, file));
  return v;
}

}  // namespace microplast::accuracy
