// microplast-material-bench: cost of one Model::integrate() call.
//
// For each model (modified Cam-clay, microstructural with stress-dilatancy
// and with associated flow), invariant set (plane strain: plane_2d
// invariants, increments with eps33 = 0; 3D: 3d invariants, general
// increments), step type (elastic: overconsolidated point, small increment;
// plastic: a sheared point on the yield surface (10 shear steps from the
// normally consolidated state), loading increment of 1e-4, a
// typical FE increment (trial stress change ~ 6 % for MCC with kappa = 0.002);
// plastic_large: 1e-3 (~ 65 %)) and
// integrator (implicit backward Euler, explicit substepping at STOL 1e-6,
// forward Euler, and implicit with step_error_tolerance 1e-3). Counters: local iterations or substeps per call.
// The same call is repeated from the same start state, so every iteration
// does identical work. Run with --benchmark_repetitions=N and report medians.
#include <benchmark/benchmark.h>

#include <string>

#include "microplast/model.hpp"

using namespace microplast;

namespace {

ParameterSet micro(int flow, int inv) {
  return {{"kappa", 0.813}, {"n", 0.6},   {"N_ref", 3.9},        {"p_ref", 50e3},
          {"beta", 0.05},   {"h_N", 2.0}, {"K_ref", 2e7},        {"m_K", 0.5},
          {"nu", 0.2},      {"phi_cs_deg", 10.0}, {"flow_rule", double(flow)}, {"invariants", double(inv)}};
}
ParameterSet mcc(int inv) {
  return {{"lambda", 0.01}, {"kappa", 0.002}, {"M", 0.856}, {"nu", 0.2}, {"e_N", 0.3}, {"invariants", double(inv)}};
}

void integrate_once(benchmark::State& state, std::string model, ParameterSet params, bool plane_strain,
                    int step, IntegratorKind kind, double step_error_tolerance) {
  const bool plastic = step > 0;  // 0 elastic, 1 plastic (1e-4), 2 plastic_large (1e-3)
  const auto m = make_model(model, params);
  InitialConditions ic;
  ic.stress << -50e3, -50e3, -50e3, 0, 0, 0;
  ic.overconsolidation_ratio = plastic ? 1.0 : 4.0;
  StateVector s0 = m->initial_state(ic);
  Vector6 sigma0 = ic.stress;
  if (plastic) {  // start from a sheared state on the yield surface (10 shear steps from the NC state)
    Vector6 pre;
    pre << -1e-4, 0.6e-4, plane_strain ? 0.0 : 0.3e-4, 0, 0, 0;
    for (int k = 0; k < 10; ++k) {
      const Result r0 = m->integrate(sigma0, s0, pre, IntegrationOptions{});
      sigma0 = r0.stress;
      s0 = r0.state;
    }
  }
  Vector6 de;
  if (plane_strain)
    de << -1e-3, 0.4e-3, 0, 0.2e-3, 0, 0;
  else
    de << -1e-3, 0.4e-3, 0.2e-3, 0.2e-3, -0.1e-3, 0.05e-3;
  if (step == 0) de *= 1e-3;
  if (step == 1) de *= 0.1;
  IntegrationOptions o;
  o.integrator = kind;
  o.step_error_tolerance = step_error_tolerance;
  Result r = m->integrate(sigma0, s0, de, o);
  if (!is_success(r.status) || r.plastic != plastic) {
    state.SkipWithError("unexpected status or plasticity of the benchmark step");
    return;
  }
  const int its = r.iterations;
  for (auto _ : state) {
    r = m->integrate(sigma0, s0, de, o);
    benchmark::DoNotOptimize(r);
  }
  state.counters["iterations"] = its;
}

/// Peer measured in the same run: 1000 dependent multiply-adds (latency
/// bound, ~6 cycles each on this machine's cores). Its CPU time shows how
/// much the shared machine slows a register-only loop.
void reference_dependent_multiply_add(benchmark::State& state) {
  double a = 0.999999, b = 1e-7;
  benchmark::DoNotOptimize(a);
  benchmark::DoNotOptimize(b);
  for (auto _ : state) {
    double x = 1;
    for (int i = 0; i < 1000; ++i) x = x * a + b;
    benchmark::DoNotOptimize(x);
  }
}

const char* short_name(IntegratorKind k) {
  switch (k) {
    case IntegratorKind::implicit_backward_euler: return "implicit";
    case IntegratorKind::explicit_substepping: return "explicit";
    case IntegratorKind::forward_euler: return "forward_euler";
  }
  return "?";
}

int register_all() {
  struct M {
    const char* label;
    const char* model;
    int flow;
  };
  for (const M& mod : {M{"mcc", "modified_cam_clay", -1}, M{"micro_dilatancy", "microstructural", 1},
                       M{"micro_associated", "microstructural", 0}})
    for (bool plane : {true, false})
      for (int step : {1, 2, 0})
        for (int variant = 0; variant < 4; ++variant) {
          // variant 3: implicit with the step error control (step_error_tolerance 1e-3: two to four more
          // returns per call, whether the step is then flagged or not)
          const IntegratorKind k = variant == 3 ? IntegratorKind::implicit_backward_euler : IntegratorKind(variant);
          const int inv = plane ? 0 : 1;
          const ParameterSet p = mod.flow < 0 ? mcc(inv) : micro(mod.flow, inv);
          const std::string name = std::string(mod.label) + "/" + (plane ? "plane_strain" : "3d") + "/" +
                                   (step == 0 ? "elastic" : step == 1 ? "plastic" : "plastic_large") + "/" +
                                   (variant == 3 ? "implicit_error_control" : short_name(k));
          benchmark::RegisterBenchmark(name.c_str(), integrate_once, std::string(mod.model), p, plane, step, k,
                                       variant == 3 ? 1e-3 : 0.0)
              ->Unit(benchmark::kMicrosecond);
        }
  benchmark::RegisterBenchmark("reference/dependent_multiply_add_x1000", reference_dependent_multiply_add)
      ->Unit(benchmark::kMicrosecond);
  return 0;
}
const int registered = register_all();

}  // namespace

BENCHMARK_MAIN();
