// Probe of docs/accuracy/fe_meshed.md (session 7): forward Euler's drift, measured as a stress
// distance. Two parts, paper calibration as fe_demo's meshed scene passes it in PROPS
// (tip_fade_common.hpp):
//  1. `replay CALLS.csv [ITERATION=2]`: the recorded isotropic UMAT calls of fe_demo (Debug/UMAT
//     call log; q/p ~ 1e-14, so the in-plane normal components are replayed and the shear set to
//     0) through forward Euler: |f| at the end and the relative first-order stress distance
//     |f| / (|df/dsigma| p), df/dsigma by central differences of Model::yield_value (p =
//     in-plane mean, compression positive); status and step ratio.
//  2. `tip [P0=50e3]`: one forward-Euler step from the normally consolidated tip (sigma_3 out of
//     plane = 0.4 p0) over axial strains 1e-6 .. 5e-3 with lateral strain -(1 + v) x axial,
//     v = -0.2 / 0 / +0.2 (compaction / none / dilation): status, ratio and the error against
//     explicit substepping at STOL 1e-8, with q/p of both.
// Built and run at a tree or commit by diagnose_s7.sh.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tip_fade_common.hpp"
using namespace microplast;

namespace {
double in_plane_p(const Vector6& s) { return -(s(0) + s(1)) / 2; }

double relative_distance(const Model& m, const Vector6& s, const StateVector& st) {
  const double f = m.yield_value(s, st);
  Vector6 g;
  const double h = 1e-6 * std::max(1.0, std::abs(in_plane_p(s)));
  for (int j = 0; j < 6; ++j) {
    Vector6 a = s, b = s;
    a(j) += h;
    b(j) -= h;
    g(j) = (m.yield_value(a, st) - m.yield_value(b, st)) / (2 * h);
  }
  return std::abs(f) / (g.norm() * in_plane_p(s));
}

int replay(const char* file, int iteration) {
  const auto m = fe_scenes::paper_model();
  std::ifstream in(file);
  if (!in) {
    std::fprintf(stderr, "forward_euler_drift_probe: cannot read %s\n", file);
    return 2;
  }
  std::string line;
  std::vector<std::string> head;
  int n = 0, flagged = 0;
  double f_max = 0, d_min = 1e300, d_max = 0, ratio_min = 1;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> v;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ',')) v.push_back(x);
    if (head.empty()) {
      head = v;
      continue;
    }
    std::map<std::string, double> r;
    for (std::size_t i = 0; i < head.size() && i < v.size(); ++i) r[head[i]] = std::atof(v[i].c_str());
    if (int(r["iteration"]) != iteration) continue;
    Vector6 s = Vector6::Zero(), de = Vector6::Zero();
    s << r["stress_in_1"], r["stress_in_2"], r["stress_in_3"], 0, 0, 0;
    de << r["dstran_1"], r["dstran_2"], r["dstran_3"], 0, 0, 0;
    StateVector st{};
    for (std::size_t i = 0; i < m->state_table().size(); ++i) st[i] = r["statev_in_" + std::to_string(i + 1)];
    const Result res = m->integrate(s, st, de, fe_scenes::probe_options(2, 1e-4, 100000));
    const double f = std::abs(m->yield_value(res.stress, res.state)), d = relative_distance(*m, res.stress, res.state);
    f_max = std::max(f_max, f);
    d_min = std::min(d_min, d);
    d_max = std::max(d_max, d);
    if (res.status != Status::converged) {
      ++flagged;
      ratio_min = std::min(ratio_min, res.suggested_step_ratio);
    }
    if (n++ == 0)
      std::printf("first call: p %.6g -> %.6g (dp/p %.4f), end |f| %.4e, distance/p %.4e, status %d, ratio %.3g\n",
                  in_plane_p(s), in_plane_p(res.stress), in_plane_p(res.stress) / in_plane_p(s) - 1, f, d,
                  int(res.status), res.suggested_step_ratio);
  }
  std::printf("%d calls (iteration %d): end |f| max %.4e, distance/p %.4e .. %.4e, flagged %d, smallest ratio %.3g\n", n,
              iteration, f_max, d_min, d_max, flagged, ratio_min);
  return n > 0 ? 0 : 2;
}

int tip(double p0) {
  const auto m = fe_scenes::paper_model();
  InitialConditions ic;
  ic.stress << -p0, -p0, -0.4 * p0, 0, 0, 0;
  const StateVector st = m->initial_state(ic);
  for (double e1 : {1e-6, 1e-5, 1e-4, 5e-4, 5e-3})
    for (double v : {-0.2, 0.0, 0.2}) {
      Vector6 de;
      de << -e1, e1 * (1 + v), 0, 0, 0, 0;
      const Result f = m->integrate(ic.stress, st, de, fe_scenes::probe_options(2, 1e-4, 100000));
      const Result x = m->integrate(ic.stress, st, de, fe_scenes::probe_options(1, 1e-8, 1000000));
      auto eta = [](const Vector6& s) { return (s(1) - s(0)) / in_plane_p(s); };
      std::printf("axial %.0e v %+.1f: forward Euler status %d ratio %.3f error %.3e (q/p %.4g, explicit STOL 1e-8 %.4g)\n",
                  e1, v, int(f.status), f.suggested_step_ratio, (f.stress - x.stress).norm() / x.stress.norm(), eta(f.stress),
                  eta(x.stress));
    }
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "replay" && argc > 2) return replay(argv[2], argc > 3 ? std::atoi(argv[3]) : 2);
  if (mode == "tip") return tip(argc > 2 ? std::atof(argv[2]) : 50e3);
  std::fprintf(stderr, "usage: forward_euler_drift_probe replay CALLS.csv [ITERATION] | tip [P0]\n");
  return 2;
}
