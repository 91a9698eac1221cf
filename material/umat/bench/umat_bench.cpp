// microplast-umat-bench: cost of the UMAT adapter (Voigt/Mandel maps, PROPS
// cache lookup, STATEV copies, PNEWDT policy) against a direct
// Model::integrate() of the same increment, measured side by side.
//
//   build/release/material/umat/microplast-umat-bench --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true   (one line)
//
// Every iteration integrates the same plastic increment from the same start
// (on the NCL / yield surface), so each call does a full return map.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <microplast/model.hpp>
#include <microplast/models/tables.hpp>
#include <microplast/umat.h>

namespace {

using namespace microplast;

ParameterSet parameters(const std::string& model) {
  if (model == "modified_cam_clay")
    return {{"lambda", 0.1}, {"kappa", 0.02}, {"M", 1.0}, {"nu", 0.3}, {"e_N", 1.2}, {"invariants", 0}};
  return {{"kappa", 0.813}, {"n", 0.6},    {"N_ref", 3.6}, {"p_ref", 50e3},      {"beta", 0.0135},
          {"h_N", 2.14},    {"K_ref", 3.17e7}, {"m_K", 0.5}, {"nu", 0.2}, {"phi_cs_deg", 7.1},
          {"flow_rule", 1}, {"invariants", 0}};
}

constexpr double p0 = 50e3;
constexpr double dstran6[6] = {-2e-4, 5e-5, 0.0, 8e-5, 0.0, 0.0};  // engineering shear

void direct(benchmark::State& st, const std::string& model) {
  const auto m = make_model(model, parameters(model));
  InitialConditions ic;
  ic.stress << -p0, -p0, -p0, 0, 0, 0;
  const StateVector s0 = m->initial_state(ic);
  Vector6 de;
  de << dstran6[0], dstran6[1], dstran6[2], dstran6[3] / std::sqrt(2.0), 0, 0;
  const IntegrationOptions o;
  bool plastic = true;
  for (auto _ : st) {
    Result r = m->integrate(ic.stress, s0, de, o);
    benchmark::DoNotOptimize(r);
    plastic = plastic && r.plastic;
  }
  if (!plastic) st.SkipWithError("the increment is not plastic");
}

void through_umat(benchmark::State& st, const std::string& model, int ntens) {
  const auto table = models::parameter_infos(model);
  const ParameterSet values = make_model(model, parameters(model))->parameters();
  std::vector<double> props;
  for (const auto& info : table) props.push_back(values.at(std::string(info.name)));
  for (double t : {0.0, 0.0, 0.0, 0.0, 1.0, 0.0}) props.push_back(t);
  const int nstatv = microplast_umat_nstatv(model.c_str()), nprops = int(props.size());
  std::vector<double> statev0(std::size_t(nstatv), 0.0), statev(statev0);
  double stress0[6] = {-p0, -p0, -p0, 0, 0, 0}, stress[6], ddsdde[36], dstran[6], stran[6] = {};
  for (int i = 0; i < 6; ++i) dstran[i] = dstran6[i];
  char cmname[80];
  std::memset(cmname, ' ', 80);
  std::memcpy(cmname, model.data(), model.size());
  double sse = 0, spd = 0, scd = 0, rpl = 0, drpldt = 0, dtime = 1, temp = 0, dtemp = 0, celent = 1;
  double ddsddt[6], drplde[6], time[2] = {}, predef[1] = {}, dpred[1] = {}, coords[3] = {},
         drot[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const int ndi = 3, nshr = ntens - 3, one = 1;
  int kinc = 1;
  // Initialise STATEV once (first call builds the state from STRESS).
  {
    std::memcpy(stress, stress0, sizeof stress);
    double zero[6] = {};
    double pnewdt = 1e30;
    umat_(stress, statev0.data(), ddsdde, &sse, &spd, &scd, &rpl, ddsddt, drplde, &drpldt, stran, zero,
          time, &dtime, &temp, &dtemp, predef, dpred, cmname, &ndi, &nshr, &ntens, &nstatv, props.data(),
          &nprops, coords, drot, &pnewdt, &celent, drot, drot, &one, &one, &one, &one, &one, &kinc, 80);
  }
  bool ok = true;
  for (auto _ : st) {
    std::memcpy(stress, stress0, sizeof stress);
    std::memcpy(statev.data(), statev0.data(), sizeof(double) * statev.size());
    double pnewdt = 1e30;
    umat_(stress, statev.data(), ddsdde, &sse, &spd, &scd, &rpl, ddsddt, drplde, &drpldt, stran, dstran,
          time, &dtime, &temp, &dtemp, predef, dpred, cmname, &ndi, &nshr, &ntens, &nstatv, props.data(),
          &nprops, coords, drot, &pnewdt, &celent, drot, drot, &one, &one, &one, &one, &one, &kinc, 80);
    benchmark::DoNotOptimize(stress);
    benchmark::DoNotOptimize(ddsdde);
    ok = ok && pnewdt > 1;
  }
  if (!ok) st.SkipWithError("umat_ reported a failure");
}

}  // namespace

BENCHMARK_CAPTURE(direct, mcc_plane_strain_plastic, std::string("modified_cam_clay"));
BENCHMARK_CAPTURE(through_umat, mcc_ntens4_plastic, std::string("modified_cam_clay"), 4);
BENCHMARK_CAPTURE(through_umat, mcc_ntens6_plastic, std::string("modified_cam_clay"), 6);
BENCHMARK_CAPTURE(direct, microstructural_plane_strain_plastic, std::string("microstructural"));
BENCHMARK_CAPTURE(through_umat, microstructural_ntens4_plastic, std::string("microstructural"), 4);
BENCHMARK_CAPTURE(through_umat, microstructural_ntens6_plastic, std::string("microstructural"), 6);
BENCHMARK_MAIN();
