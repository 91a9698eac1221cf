// The microstructural stress-dilatancy flow (eqs. 2, 3, 5, 6) on the paths
// where a bug in the flow direction, the hardening sign, the N update, the
// plane_2d embedding or the implicit return would show (issue 5, items 1, 2, 4).
//
// Expected answers and tolerances (all parameters in the test, none from a
// calibration file that may change):
//  * implicit step: d eps_v^p / d eps_q^p = f D(phi_end), D = sin phi -
//    2 cos phi tan(phi - phi_cs), f = 2 (plane_2d, sin phi = q/2p) or 1.5 (3d,
//    sin phi = 3 eta/(6 + eta)), phi of the END stress (backward Euler):
//    relative 1e-8 (return tolerance 1e-10); D from std::tan, not the library;
//  * plastic dissipation p d eps_v^p + q d eps_q^p > 0 on every plastic step of
//    every composition; for stress-dilatancy in plane_2d it equals
//    4 p cos phi (tan phi - tan(phi - phi_cs)) d eps_q^p + the tip fade's
//    share 2 p D (sqrt(1 + (eta_fade/eta)^2) - 1) d eps_q^p (relative 1e-8,
//    at q/p > 0.05);
//  * constant p = 50 kPa plane-strain shearing with the stiff contact-density
//    hardening of the 800-disk DEM calibration (H = h_N/beta = 8.36e4,
//    K = 2.46 GPa): every implicit step converged (no internal cut: the case
//    that produced 1200 driver bisections), sigma_1/sigma_3 ->
//    (1 + sin phi_c)/(1 - sin phi_c) with tan(phi_c - phi_cs) = tan(phi_c)/2
//    (2.11368 for phi_cs = 10.116 deg): relative 1e-9 (implicit), 1e-6
//    (explicit, STOL 1e-8); p_x = p (1 + (eta_c/kappa)^(1/n)) and
//    eps_v = eps_v^p = ln(p_x/p_x0)/H (elastic eps_v = 0 at constant p):
//    relative 1e-8 (implicit), 1e-5 (explicit);
//  * the same from OCR 1.5 (above the critical ratio): peak, then softening
//    with dilation (eps_v decreasing, p_x decreasing) to the same ratio, final
//    eps_v^p = ln(p_x/p_x0)/H < 0: relative 1e-8;
//  * modified Cam-clay at constant p (plane_2d): q/p -> M and
//    e_end - e_0 = -(lambda - kappa) ln 2 (p_x = 2 p at critical state): explicit
//    (STOL 1e-8) relative 1e-6 on q/p and 1e-5 on the void-ratio change;
//  * stress-controlled isotropic compression 50 -> 150 kPa, plane strain
//    (the accuracy study's anomaly: implicit 95-99 % off): eps_11 = eps_22 to
//    1e-12 relative for both integrators; implicit (40 steps) vs explicit
//    (STOL 1e-8) within 1.5e-3 relative on eps_v (first-order implicit with
//    moduli frozen over a step; measured 7.0e-4);
//  * tangent at an isotropic plastic state (q = 0, tip limit form): finite;
//    the shear modulus equals 2G/(1 + G_q dlambda/(eta_fade p)) (relative
//    1e-9) and the whole tangent equals central differences within 1e-6 of
//    its norm (FD step 1e-8, return tolerance 1e-13; the response is linear
//    while q_tr << G_q dlambda, here q_tr / (G_q dlambda) ~ 3e-5).
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <random>

#include "common.hpp"
#include "microplast/flow/stress_dilatancy.hpp"

using namespace microplast;
using namespace microplast::testing;

namespace {

constexpr double pi = 3.14159265358979323846;

/// The 800-disk DEM calibration of the previous session (commit 1223097):
/// H = h_N/beta = 8.36e4, K = 2.46 GPa, n = 0.295.
ParameterSet dem_like_parameters() {
  return {{"kappa", 1.2430181262472009}, {"n", 0.29483815326118606}, {"N_ref", 2.6826246032235184},
          {"p_ref", 50e3},               {"beta", 0.02272226882487719}, {"h_N", 1899.8455414297382},
          {"K_ref", 2455173778.267715},  {"m_K", 0.026531802114130712}, {"nu", 0.2},
          {"phi_cs_deg", 10.11619191817939}, {"flow_rule", 1.0},      {"invariants", 0.0}, {"p_min", 1.0}};
}

/// The start of the explicit-tangent tests' stiff 3d path: the DEM-like
/// hardening with 3d invariants, normally consolidated at 50 kPa, then 50
/// isotropic increments of 1e-4 with explicit substepping (all converged).
/// `options`: explicit substepping with a consistent tangent; `no_tangent`: the same without.
struct StiffPath {
  std::unique_ptr<Model> model;
  IntegrationOptions options, no_tangent;
  Vector6 stress;
  StateVector state;
};
StiffPath stiff_3d_path_after_isotropic_compression() {
  ParameterSet P = dem_like_parameters();
  P["invariants"] = 1;
  StiffPath path{make_model("microstructural", P), {}, {}, isotropic(50e3), {}};
  path.options.integrator = IntegratorKind::explicit_substepping;
  path.no_tangent = path.options;
  path.no_tangent.tangent = TangentRequest::none;
  InitialConditions ic;
  ic.stress = path.stress;
  path.state = path.model->initial_state(ic);
  Vector6 de;
  de << -1e-4, -1e-4, -1e-4, 0, 0, 0;
  for (int i = 0; i < 50; ++i) {
    const Result r = path.model->integrate(path.stress, path.state, de, path.options);
    EXPECT_EQ(r.status, Status::converged) << "isotropic increment " << i;
    path.stress = r.stress;
    path.state = r.state;
  }
  return path;
}

/// D(phi) written independently of the library (trigonometric form).
double dilatancy_D(double sin_phi, double phi_cs) {
  const double phi = std::asin(sin_phi);
  return sin_phi - 2 * std::cos(phi) * std::tan(phi - phi_cs);
}

/// phi_c with D(phi_c) = 0 by bisection.
double critical_phi(double phi_cs) {
  double lo = phi_cs, hi = 54.7 * pi / 180;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::tan(mid - phi_cs) < std::tan(mid) / 2 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

struct PQ {
  double p, q;
};
PQ invariants_of(const Vector6& s, int set) {
  const Vector6 c = -s;
  if (set == 0) {
    const double d = 0.5 * (c(0) - c(1));
    return {0.5 * (c(0) + c(1)), 2 * std::sqrt(d * d + 0.5 * c(3) * c(3))};
  }
  const double p = (c(0) + c(1) + c(2)) / 3;
  Vector6 dev = c;
  dev.head<3>().array() -= p;
  return {p, std::sqrt(1.5) * dev.norm()};
}

/// One plane-strain step at constant p = (s11 + s22)/2 (compression positive):
/// d eps_11 given, d eps_22 by Newton on the model's tangent (first
/// iteration) then secant updates (the explicit integrator's continuum
/// tangent is not the algorithmic one). Returns false if the mixed control
/// did not converge or the model failed.
bool constant_p_step(const Model& m, Vector6& s, StateVector& st, double d_eps_11, double p0,
                     const IntegrationOptions& o, Result& out, double p_tolerance = 1e-10) {
  double x = -d_eps_11;  // isochoric first guess
  double x_prev = 0, g_prev = 0;
  for (int k = 0; k < 60; ++k) {
    Vector6 de;
    de << d_eps_11, x, 0, 0, 0, 0;
    out = m.integrate(s, st, de, o);
    if (!is_success(out.status)) return false;
    const double g = -0.5 * (out.stress(0) + out.stress(1)) - p0;
    if (std::abs(g) <= p_tolerance * p0) {
      s = out.stress;
      st = out.state;
      return true;
    }
    double dg = -0.5 * (out.tangent(0, 1) + out.tangent(1, 1));
    if (k > 0 && x != x_prev && g != g_prev) dg = (g - g_prev) / (x - x_prev);
    if (!(dg != 0)) return false;
    x_prev = x;
    g_prev = g;
    x -= g / dg;
  }
  return false;
}

}  // namespace

TEST(StressDilatancy, ImplicitPlasticStrainRatioIsFTimesDOfTheEndStressRatio) {
  for (int set : {0, 1}) {
    for (const ParameterSet& P : {micro_parameters(1, set), [&] {
                                    ParameterSet q = dem_like_parameters();
                                    q["invariants"] = set;
                                    return q;
                                  }()}) {
      const auto m = make_model("microstructural", P);
      const double phi_cs = P.at("phi_cs_deg") * pi / 180;
      const double fade = m->parameters().at("eta_fade");
      InitialConditions ic;
      ic.stress = isotropic(50e3);
      std::mt19937 rng(7);
      std::uniform_real_distribution<double> u(-1, 1);
      int checked = 0;
      for (int trial = 0; trial < 40; ++trial) {
        Vector6 s = ic.stress;
        StateVector st = m->initial_state(ic);
        Vector6 de;
        de << -1e-4 * (1 + u(rng)), 1e-4 * u(rng), set == 0 ? 0.0 : 0.5e-4 * u(rng), 0.5e-4 * u(rng), 0, 0;
        for (int k = 0; k < 3; ++k) {
          const Result r = m->integrate(s, st, de, IntegrationOptions{});
          ASSERT_TRUE(is_success(r.status));
          if (r.plastic && k > 0) {
            const PQ e = invariants_of(r.stress, set);
            const double eta = e.q / e.p;
            const double sin_phi = set == 0 ? eta / 2 : 3 * eta / (6 + eta);
            const double expected = (set == 0 ? 2.0 : 1.5) * dilatancy_D(sin_phi, phi_cs) *
                                    std::sqrt(1 + std::pow(fade / eta, 2));
            const double dv = r.state[3] - st[3], dq = r.state[4] - st[4];
            ASSERT_GT(dq, 0);
            EXPECT_NEAR(dv / dq, expected, 1e-8 * std::max(1.0, std::abs(expected)))
                << "set " << set << " eta " << eta << " K_ref " << P.at("K_ref");
            ++checked;
          }
          s = r.stress;
          st = r.state;
        }
      }
      EXPECT_GT(checked, 40);
    }
  }
}

TEST(StressDilatancy, PlasticDissipationIsPositiveOnEveryPlasticStep) {
  std::vector<Case> cases = all_cases();
  cases.push_back({"micro-dilatancy/DEM-like", "microstructural", dem_like_parameters()});
  for (const Case& c : cases) {
    const auto m = make_model(c.model, c.parameters);
    const int set = int(c.parameters.at("invariants"));
    const bool micro = c.model == "microstructural";
    const int iv = micro ? 3 : 2, iq = micro ? 4 : 3;  // eps_v^p, eps_q^p in the state table
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1, 1);
    int plastic = 0;
    for (int trial = 0; trial < 60; ++trial) {
      InitialConditions ic;
      ic.stress = isotropic(80e3);
      ic.overconsolidation_ratio = 1.0 + 0.5 * (1 + u(rng));
      Vector6 s = ic.stress;
      StateVector st = m->initial_state(ic);
      // strain scale ~ 40 kPa of elastic stress change per step
      const double scale = 4e4 / m->elastic_tangent(s, st)(0, 0);
      Vector6 de;
      de << -scale * (1 + u(rng)), scale * u(rng), set == 0 ? 0.0 : 0.5 * scale * u(rng), 0.5 * scale * u(rng), 0, 0;
      for (int k = 0; k < 4; ++k) {
        const Result r = m->integrate(s, st, de, IntegrationOptions{});
        ASSERT_TRUE(is_success(r.status)) << c.label;
        // (the tension cut-off, p = p_min with status converged_unreliable, is not flow by the rule)
        if (r.plastic && r.status == Status::converged) {
          const PQ e = invariants_of(r.stress, set);
          const double dv = r.state[iv] - st[iv], dq = r.state[iq] - st[iq];
          const double work = e.p * dv + e.q * dq;
          EXPECT_GT(work, 0) << c.label << " p " << e.p << " q " << e.q;
          if (micro && c.parameters.at("flow_rule") == 1 && set == 0 && e.q > 0.05 * e.p) {
            const double sin_phi = e.q / (2 * e.p), phi = std::asin(sin_phi);
            const double phi_cs = c.parameters.at("phi_cs_deg") * pi / 180;
            // + the tip fade's share: d eps_v^p = 2 D s d eps_q^p with s = sqrt(1 + (eta_fade/eta)^2)
            const double fade_factor = std::sqrt(1 + std::pow(m->parameters().at("eta_fade") * e.p / e.q, 2));
            const double expected = 4 * e.p * std::cos(phi) * (std::tan(phi) - std::tan(phi - phi_cs)) * dq +
                                    2 * e.p * dilatancy_D(sin_phi, phi_cs) * (fade_factor - 1) * dq;
            EXPECT_NEAR(work, expected, 1e-8 * expected) << c.label;
          }
          ++plastic;
        }
        s = r.stress;
        st = r.state;
      }
    }
    EXPECT_GT(plastic, 30) << c.label;
  }
}

/// Constant-p plane-strain shearing at p0 = 50 kPa of the DEM-like
/// calibration: the model, its zero-dilatancy (critical) ratio and H, shared
/// by the normally and the over-consolidated runs.
class DemLikeConstantP : public ::testing::Test {
 protected:
  const ParameterSet P = dem_like_parameters();
  const std::unique_ptr<Model> m = make_model("microstructural", P);
  const double p0 = 50e3;
  const double phi_c = critical_phi(P.at("phi_cs_deg") * pi / 180);
  const double eta_c = 2 * std::sin(phi_c);                             ///< q/p at D(phi_c) = 0
  const double R_c = (1 + std::sin(phi_c)) / (1 - std::sin(phi_c));     ///< sigma_1/sigma_3 there
  const double H = P.at("h_N") / P.at("beta");                          ///< d ln p_x / d eps_v^p

  /// Initial stress and state at p0 with the given OCR.
  void start(double ocr, Vector6& s, StateVector& st) const {
    InitialConditions ic;
    ic.stress = isotropic(p0);
    ic.overconsolidation_ratio = ocr;
    s = ic.stress;
    st = m->initial_state(ic);
  }
};

TEST_F(DemLikeConstantP, ShearingWithStiffContactHardeningSettlesAtTheZeroDilatancyRatio) {
  const double px_c = p0 * (1 + std::pow(eta_c / P.at("kappa"), 1 / P.at("n")));
  for (auto [kind, tol_R, tol_v] : {std::tuple{IntegratorKind::implicit_backward_euler, 1e-9, 1e-8},
                                    std::tuple{IntegratorKind::explicit_substepping, 1e-6, 1e-5}}) {
    IntegrationOptions o;
    o.integrator = kind;
    o.substep_tolerance = 1e-8;
    Vector6 s;
    StateVector st;
    start(1.0, s, st);
    const double px0 = st[1];
    int unreliable = 0;
    for (int k = 0; k < 60; ++k) {  // eps_1 to 3 % in steps of 5e-4 (the run.sh stage's step)
      Result r;
      ASSERT_TRUE(constant_p_step(*m, s, st, -5e-4, p0, o, r)) << to_string(kind) << " step " << k;
      unreliable += r.status != Status::converged;
    }
    EXPECT_EQ(unreliable, 0) << to_string(kind);
    const double R = s(0) / s(1);  // sigma_1/sigma_3 (both negative)
    EXPECT_NEAR(R / R_c, 1.0, tol_R) << to_string(kind) << " R_c " << R_c;
    EXPECT_NEAR(st[1] / px_c, 1.0, tol_v) << to_string(kind);
    const double eps_v_p = std::log(px_c / px0) / H;
    EXPECT_NEAR(st[3] / eps_v_p, 1.0, tol_v) << to_string(kind) << " eps_v^p " << st[3];
    RecordProperty(std::string(to_string(kind)) + "_R", std::to_string(R));
  }
}

TEST_F(DemLikeConstantP, OverconsolidatedShearingPeaksThenDilatesAndSoftensToTheCriticalRatio) {
  Vector6 s;
  StateVector st;
  start(1.5, s, st);
  const double px0 = st[1];
  double R_peak = 0, eps_v_at_peak = 0, px_prev = px0;
  bool softening_px_monotone = true;
  for (int k = 0; k < 200; ++k) {  // eps_1 steps from 1e-8 growing by 5 % to 2e-4: the peak is at eps_1 ~ 1e-5
    Result r;
    const double step = std::min(1e-8 * std::pow(1.05, k), 2e-4);
    ASSERT_TRUE(constant_p_step(*m, s, st, -step, p0, IntegrationOptions{}, r)) << k;
    EXPECT_EQ(r.status, Status::converged) << k;
    const double R = s(0) / s(1);
    if (R > R_peak) {
      R_peak = R;
      eps_v_at_peak = st[3];
    } else if (st[1] > px_prev * (1 + 1e-9)) {
      softening_px_monotone = false;
    }
    px_prev = st[1];
  }
  EXPECT_GT(R_peak, 1.2 * R_c);
  EXPECT_NEAR(s(0) / s(1) / R_c, 1.0, 1e-9);
  EXPECT_TRUE(softening_px_monotone);
  EXPECT_LT(st[1], px0);               // softened
  EXPECT_LT(st[3], eps_v_at_peak);      // dilated after the peak
  EXPECT_NEAR(st[3] / (std::log(st[1] / px0) / H), 1.0, 1e-8);
  RecordProperty("peak_R", std::to_string(R_peak));
  RecordProperty("eps_v_p_end", std::to_string(st[3]));
}

TEST(CamClayPaths, ConstantPShearingEndsAtCriticalStateWithVoidRatioChangeLambdaMinusKappaLn2) {
  // lambda - kappa = 0.016: q/p approaches M like exp(-H M eps_q), H = (1+e)/(lambda-kappa) ~ 125
  const ParameterSet P = {{"lambda", 0.02}, {"kappa", 0.004}, {"M", 0.856}, {"nu", 0.3}, {"e_N", 1.0}, {"invariants", 0.0}};
  const auto m = make_model("modified_cam_clay", P);
  const double p0 = 100e3;
  IntegrationOptions o;
  o.integrator = IntegratorKind::explicit_substepping;
  o.substep_tolerance = 1e-8;
  InitialConditions ic;
  ic.stress = isotropic(p0);
  Vector6 s = ic.stress;
  StateVector st = m->initial_state(ic);
  const double e0 = st[1];
  for (int k = 0; k < 100; ++k) {
    Result r;
    // p held to 1e-8: the adaptive substepping's result is smooth in the increment only to ~STOL
    ASSERT_TRUE(constant_p_step(*m, s, st, -3e-3, p0, o, r, 1e-8)) << k;
  }
  const PQ e = invariants_of(s, 0);
  EXPECT_NEAR(e.q / e.p / P.at("M"), 1.0, 1e-6);
  const double de_expected = -(P.at("lambda") - P.at("kappa")) * std::log(2.0);
  EXPECT_NEAR((st[1] - e0) / de_expected, 1.0, 1e-5);
}

TEST(StressDilatancy, StressControlledIsotropicCompressionGivesIsotropicStrainWithBothIntegrators) {
  const auto m = make_model("microstructural", micro_parameters(1, 0));
  const double p_start = 50e3, p_end = 150e3;
  double eps_v[2] = {0, 0};
  for (int which : {0, 1}) {
    IntegrationOptions o;
    o.integrator = which == 0 ? IntegratorKind::implicit_backward_euler : IntegratorKind::explicit_substepping;
    // the host Newton of the explicit run uses D_ep: the difference tangent of the
    // substepped update is isotropic only to ~1e-5 (substep-sequence noise), which
    // would leave e11/e22 - 1 ~ 6e-6 at the host's convergence, not 1e-12
    if (which == 1) o.tangent = TangentRequest::continuum;
    o.substep_tolerance = 1e-8;
    const int steps = 40;
    InitialConditions ic;
    ic.stress = isotropic(p_start);
    Vector6 s = ic.stress;
    StateVector st = m->initial_state(ic);
    double e11 = 0, e22 = 0;
    for (int k = 1; k <= steps; ++k) {
      const double target = p_start + (p_end - p_start) * k / steps;
      // host Newton on (d eps_11, d eps_22) for s11 = s22 = -target, eps_33 = 0
      Eigen::Vector2d x(0, 0);
      Result r;
      bool done = false;
      for (int it = 0; it < 40 && !done; ++it) {
        Vector6 de;
        de << x(0), x(1), 0, 0, 0, 0;
        r = m->integrate(s, st, de, o);
        ASSERT_TRUE(is_success(r.status));
        const Eigen::Vector2d g(r.stress(0) + target, r.stress(1) + target);
        if (g.cwiseAbs().maxCoeff() <= 1e-9 * target) {
          done = true;
          break;
        }
        const Eigen::Matrix2d J = r.tangent.topLeftCorner<2, 2>();
        ASSERT_GT(std::abs(J.determinant()), 0) << "singular host Jacobian (zero shear tangent at q = 0)";
        x -= J.inverse() * g;
      }
      ASSERT_TRUE(done) << "step " << k;
      e11 += x(0);
      e22 += x(1);
      s = r.stress;
      st = r.state;
    }
    EXPECT_NEAR(e11 / e22, 1.0, 1e-12) << to_string(o.integrator);
    eps_v[which] = e11 + e22;
  }
  EXPECT_NEAR(eps_v[0] / eps_v[1], 1.0, 1.5e-3) << "implicit " << eps_v[0] << " explicit " << eps_v[1];
  RecordProperty("eps_v_implicit_over_explicit", std::to_string(eps_v[0] / eps_v[1]));
}

TEST(StressDilatancy, TangentAtAnIsotropicPlasticStateIsFiniteAndMatchesFiniteDifferences) {
  for (int set : {0, 1}) {
    const ParameterSet P = micro_parameters(1, set);
    const auto m = make_model("microstructural", P);
    InitialConditions ic;
    ic.stress = isotropic(50e3);
    const StateVector st = m->initial_state(ic);
    Vector6 de;
    de << -1e-4, -1e-4, set == 0 ? 0.0 : -1e-4, 0, 0, 0;
    IntegrationOptions o;
    o.yield_tolerance = 1e-13;
    const Result r = m->integrate(ic.stress, st, de, o);
    ASSERT_EQ(r.status, Status::converged);
    ASSERT_TRUE(r.plastic);
    // closed form of the shear modulus: q = q_tr / (1 + G_q dlambda/(eta_fade p))
    const PQ e = invariants_of(r.stress, set);
    const double K = P.at("K_ref") * std::pow(50e3 / P.at("p_ref"), P.at("m_K"));
    const double nu = P.at("nu"), G = 1.5 * K * (1 - 2 * nu) / (1 + nu);
    const double phi_cs = P.at("phi_cs_deg") * pi / 180;
    const double m_p0 = (set == 0 ? 2.0 : 1.5) * dilatancy_D(0.0, phi_cs);
    const double dlambda = (r.state[3] - st[3]) / m_p0;
    const double G_q = set == 0 ? 4 * G : 3 * G;
    const double shear = 2 * G / (1 + G_q * dlambda / (m->parameters().at("eta_fade") * e.p));
    EXPECT_GT(shear, 0);
    EXPECT_NEAR(r.tangent(3, 3) / shear, 1.0, 1e-9) << "set " << set;
    Matrix6 T_fd;
    const double h = 1e-8;
    for (int j = 0; j < 6; ++j) {
      Vector6 dp = de, dm = de;
      dp(j) += h;
      dm(j) -= h;
      T_fd.col(j) = (m->integrate(ic.stress, st, dp, o).stress - m->integrate(ic.stress, st, dm, o).stress) / (2 * h);
    }
    if (set == 0) {  // plane_2d: 13 and 23 are elastic and decoupled; compare the in-plane 4x4 block and 33
      const Eigen::Matrix4d diff = (r.tangent - T_fd).topLeftCorner(4, 4), ref = T_fd.topLeftCorner(4, 4);
      EXPECT_LT(diff.norm() / ref.norm(), 1e-6);
    } else {
      EXPECT_LT((r.tangent - T_fd).norm() / T_fd.norm(), 1e-6);
    }
    EXPECT_NEAR(T_fd(3, 3) / shear, 1.0, 1e-5) << "set " << set;
  }
}

// Expected: along 50 increments of isotropic compression (each starting from
// the previous end stress, whose deviator is at rounding level, q_tr ~ 1e-10 Pa
// at p ~ 1e5 Pa: the implicit return solves those as isotropic) the shear
// entries of the consistent tangent equal central differences (FD step 1e-8,
// return tolerance 1e-13) within 1e-5 relative, for plane_2d (12) and 3d
// (12, 13, 23), and the whole tangent within 1e-6 of its norm. Before session
// 26 the 3d tangent had a zero shear stiffness where rounding left q_tr > 0
// but q = 0 (q/q_tr = 0), 12 of 50 increments with the default calibration.
TEST(StressDilatancy, ShearTangentAlongAnIsotropicPathWithRoundingMatchesFiniteDifferencesEveryIncrement) {
  for (int set : {0, 1}) {
    const ParameterSet P = micro_parameters(1, set);
    const auto m = make_model("microstructural", P);
    InitialConditions ic;
    ic.stress = isotropic(50e3);
    StateVector st = m->initial_state(ic);
    Vector6 s = ic.stress;
    Vector6 de;
    de << -1e-4, -1e-4, set == 0 ? 0.0 : -1e-4, 0, 0, 0;
    IntegrationOptions o;
    o.yield_tolerance = 1e-13;
    int rounded = 0;  // increments whose trial deviator is non-zero (rounding)
    for (int i = 0; i < 50; ++i) {
      const Result r = m->integrate(s, st, de, o);
      ASSERT_EQ(r.status, Status::converged) << "set " << set << " increment " << i;
      Matrix6 T_fd;
      const double h = 1e-8;
      for (int j = 0; j < 6; ++j) {
        Vector6 dp = de, dm = de;
        dp(j) += h;
        dm(j) -= h;
        T_fd.col(j) = (m->integrate(s, st, dp, o).stress - m->integrate(s, st, dm, o).stress) / (2 * h);
      }
      const PQ trial = invariants_of(s + m->elastic_tangent(s, st) * de, set);
      rounded += trial.q > 0 ? 1 : 0;
      for (int k : set == 0 ? std::vector<int>{3} : std::vector<int>{3, 4, 5}) {
        ASSERT_GT(T_fd(k, k), 0);
        EXPECT_NEAR(r.tangent(k, k) / T_fd(k, k), 1.0, 1e-5) << "set " << set << " increment " << i << " entry " << k;
      }
      const int b = set == 0 ? 4 : 6;
      EXPECT_LT((r.tangent - T_fd).topLeftCorner(b, b).norm() / T_fd.topLeftCorner(b, b).norm(), 1e-6)
          << "set " << set << " increment " << i;
      s = r.stress;
      st = r.state;
    }
    RecordProperty(set == 0 ? "rounded_trials_plane_2d" : "rounded_trials_3d", rounded);
    if (set == 1) {
      EXPECT_GT(rounded, 0) << "the path never had a rounding-level deviator: the case is not exercised";
    }
  }
}

// Expected: a trial in tension (p_tr < p_min) with a large deviator, from a
// state sheared above the zero-dilatancy ratio, is returned to the yield
// surface when the dilative flow raises p back above p_min (backward Euler has
// that solution, and increments just short of p_tr = p_min reach it
// continuously): status converged, |f| <= 1e-9, p > 1 kPa, the stress moved
// from the last increment with p_tr > 0 by at most twice the rate of the
// regular response there (and by less than q/5; the apex is q away), and the tangent equal to
// central differences within 1e-6 of its norm. Before session 26 every trial
// with p_tr < p_min went to the apex (sigma = -p_min, status
// converged_unreliable): a jump of the whole stress within 1e-4 of strain
// (FE-host audit D3, where a host's Newton then stalled). A trial with no
// regular return in one step takes the internal cuts before the apex (since
// session 27; the tail of the test).
TEST(StressDilatancy, TrialInTensionThatDilatancyBringsBackIsReturnedToTheSurfaceNotTheApex) {
  const ParameterSet P = micro_parameters(1, 0);
  const auto m = make_model("microstructural", P);
  InitialConditions ic;
  ic.stress = isotropic(50e3);
  StateVector st = m->initial_state(ic);
  Vector6 s = ic.stress;
  Vector6 de;
  de << 0.5e-4, -1e-4, 0, 0, 0, 0;  // plane-strain shear, 60 increments
  IntegrationOptions o;
  o.yield_tolerance = 1e-12;
  for (int i = 0; i < 60; ++i) {
    const Result r = m->integrate(s, st, de, o);
    ASSERT_EQ(r.status, Status::converged);
    s = r.stress;
    st = r.state;
  }
  auto increment = [](double e11) {
    Vector6 d;
    d << e11, -1e-4, 0, 0, 0, 0;
    return d;
  };
  const Result earlier = m->integrate(s, st, increment(2.0e-3), o), before = m->integrate(s, st, increment(2.1e-3), o);
  ASSERT_EQ(earlier.status, Status::converged);
  ASSERT_EQ(before.status, Status::converged);
  for (const double e11 : {2.2e-3, 2.3e-3}) {
    const Vector6 d = increment(e11);
    const Vector6 trial = s + m->elastic_tangent(s, st) * d;
    ASSERT_LT(-(trial(0) + trial(1)) / 2, 1.0) << "premise: the trial is in tension (p_min = 1 Pa)";
    const Result r = m->integrate(s, st, d, o);
    EXPECT_EQ(r.status, Status::converged) << e11;
    EXPECT_LE(std::abs(m->yield_value(r.stress, r.state)), 1e-9) << e11;
    const PQ e = invariants_of(r.stress, 0), eb = invariants_of(before.stress, 0);
    EXPECT_GT(e.p, 1e3) << e11;
    // continuity: at most twice the rate of the regular response just before
    const double rate = (before.stress - earlier.stress).head<4>().norm() / 1e-4;
    EXPECT_LT((r.stress - before.stress).head<4>().norm(), 2 * rate * (e11 - 2.1e-3)) << e11;
    EXPECT_GT(eb.q, 5 * (r.stress - before.stress).head<4>().norm()) << e11;
    Matrix6 T_fd;
    const double h = 1e-9;
    for (int j = 0; j < 6; ++j) {
      Vector6 dp = d, dm = d;
      dp(j) += h;
      dm(j) -= h;
      T_fd.col(j) = (m->integrate(s, st, dp, o).stress - m->integrate(s, st, dm, o).stress) / (2 * h);
    }
    EXPECT_LT((r.tangent - T_fd).topLeftCorner(4, 4).norm() / T_fd.topLeftCorner(4, 4).norm(), 1e-6) << e11;
  }
  // 2.4e-3 of lateral strain has no regular return in one step (at the most dilative ratio the
  // return lands inside the surface). Since session 27 the internal cuts are tried before the apex:
  // two steps of 1.2e-3 return regularly (flagged, ratio 1/2), within 8 % (measured 5.0 %) of 1000
  // steps in the in-plane components, where the apex (sigma_11 = sigma_22 = -p_min, what session 26
  // returned) is 100 % away.
  auto fine = [&](const Vector6& d) {
    Vector6 sf = s;
    StateVector stf = st;
    for (int k = 0; k < 1000; ++k) {
      const Result q = m->integrate(sf, stf, d / 1000, o);
      EXPECT_EQ(q.status, Status::converged) << "reference step " << k;
      sf = q.stress;
      stf = q.state;
    }
    return sf;
  };
  const Result cut = m->integrate(s, st, increment(2.4e-3), o);
  const Vector6 ref = fine(increment(2.4e-3));
  EXPECT_EQ(cut.status, Status::converged_unreliable);
  EXPECT_EQ(cut.suggested_step_ratio, 0.5);
  EXPECT_GT(invariants_of(cut.stress, 0).p, 1e3);
  EXPECT_LE(std::abs(m->yield_value(cut.stress, cut.state)), 1e-9);
  // in-plane components (sigma_11, sigma_22, sigma_12): the apex sets sigma_11 = sigma_22 = -p_min
  auto in_plane = [](const Vector6& v) { return Eigen::Vector3d(v(0), v(1), v(3)); };
  const double cut_error = (in_plane(cut.stress) - in_plane(ref)).norm() / in_plane(ref).norm();
  const double apex_error = (Eigen::Vector3d(-1.0, -1.0, 0.0) - in_plane(ref)).norm() / in_plane(ref).norm();
  EXPECT_LT(cut_error, 0.08);
  EXPECT_GT(apex_error, 0.9);
  RecordProperty("cut_in_plane_error", std::to_string(cut_error));
  RecordProperty("apex_in_plane_error", std::to_string(apex_error));
  // 0.1 of lateral strain meets the apex in every cut (the material reaches its tension corner: a
  // path of 1000 steps fails there): the apex, sigma = -p_min in the in-plane direct components, flagged
  const Result apex = m->integrate(s, st, increment(0.1), o);
  EXPECT_EQ(apex.status, Status::converged_unreliable);
  EXPECT_EQ(apex.suggested_step_ratio, 0.5);
  EXPECT_DOUBLE_EQ(apex.stress(0), -1.0);
  EXPECT_DOUBLE_EQ(apex.stress(1), -1.0);
}

// Expected: the explicit-substepping tangent equals the central difference of
// the update (step 1e-9) within 1e-2 of its norm on every one of 100
// increments around the 110th shear increment of a 3d path with the stiff DEM
// hardening, wherever that difference does not itself cross a change of the
// substep count (the reference is skipped there). Before session 26 the
// integrator differenced its adaptive update with steps of 1e-7, which
// crossed such changes (jumps of ~STOL |sigma|): 10 of the 100 off by more
// than 1e-3, the worst by 1.11 (FE-host audit D2: 0.50). The decisions of the
// run are now replayed on the perturbed increments (measured worst 1.3e-3).
TEST(StressDilatancy, ExplicitTangentIsTheDerivativeOfTheUpdateWhereTheSubstepCountChangesNearby) {
  auto [m, o, on, s, st] = stiff_3d_path_after_isotropic_compression();
  Vector6 de;
  de << 4e-5, -1e-4, 0, 2e-5 * std::sqrt(2.0), 0, 0;
  for (int i = 0; i < 110; ++i) {
    const Result r = m->integrate(s, st, de, o);
    ASSERT_EQ(r.status, Status::converged);
    s = r.stress;
    st = r.state;
  }
  int checked = 0;
  double worst = 0;
  for (int k = 0; k < 100; ++k) {
    Vector6 d = de;
    d(1) *= 1 + 1e-3 * k;
    const Result r = m->integrate(s, st, d, o);
    ASSERT_EQ(r.status, Status::converged);
    const double h = 1e-9;
    Matrix6 T_fd;
    bool smooth = true;  // the reference's own +-h have the substep count of d
    for (int j = 0; j < 6 && smooth; ++j) {
      Vector6 dp = d, dm = d;
      dp(j) += h;
      dm(j) -= h;
      const Result a = m->integrate(s, st, dp, on), b = m->integrate(s, st, dm, on);
      smooth = a.iterations == r.iterations && b.iterations == r.iterations;
      T_fd.col(j) = (a.stress - b.stress) / (2 * h);
    }
    if (!smooth) continue;
    ++checked;
    const double e = (r.tangent - T_fd).norm() / T_fd.norm();
    worst = std::max(worst, e);
    EXPECT_LT(e, 1e-2) << "increment " << k << " (" << r.iterations << " substeps)";
  }
  EXPECT_GE(checked, 90);
  RecordProperty("worst_relative_error", std::to_string(worst));
}

// Expected: recording the substep decisions for the tangent changes nothing of the update: the
// stress and state of explicit substepping with a consistent tangent requested equal, bit for bit,
// those with no tangent requested, on 40 increments of the stiff 3d shear path.
TEST(StressDilatancy, RecordingTheSubstepDecisionsLeavesTheExplicitUpdateBitIdentical) {
  ParameterSet P = dem_like_parameters();
  P["invariants"] = 1;
  const auto m = make_model("microstructural", P);
  InitialConditions ic;
  ic.stress = isotropic(50e3);
  StateVector st = m->initial_state(ic);
  Vector6 s = ic.stress;
  IntegrationOptions with, without;
  with.integrator = without.integrator = IntegratorKind::explicit_substepping;
  with.tangent = TangentRequest::consistent;
  without.tangent = TangentRequest::none;
  Vector6 de;
  de << 4e-5, -1e-4, 0, 2e-5 * std::sqrt(2.0), 0, 0;
  int plastic = 0;
  for (int i = 0; i < 40; ++i) {
    const Result a = m->integrate(s, st, de, with), b = m->integrate(s, st, de, without);
    ASSERT_EQ(a.status, Status::converged);
    for (int k = 0; k < 6; ++k) EXPECT_EQ(a.stress(k), b.stress(k)) << "increment " << i;
    for (std::size_t k = 0; k < m->state_table().size(); ++k) EXPECT_EQ(a.state[k], b.state[k]) << "increment " << i;
    EXPECT_EQ(a.iterations, b.iterations);
    plastic += a.plastic ? 1 : 0;
    s = a.stress;
    st = a.state;
  }
  EXPECT_GT(plastic, 30);
}

// Expected: an explicit run of more than 4096 substep decisions (> 1366 substeps: one increment of
// 15 % lateral strain on the stiff 3d path, 1784 substeps at the default STOL 1e-4) still has the
// derivative of its replayed update as tangent: within 1e-3 (measured <= 5.2e-6) of central
// differences of step 1e-9 at four increments 3e-8 and 8e-8 on either side of a change of the
// substep count (found by bisection), where those differences cross none. There the adaptive
// update's own differences at the integrator's step (1e-7) cross the change and are off by more than
// 0.5 (measured 1.57-1.59): until session 27 the decisions were kept in a fixed buffer of 4096, and
// a longer run was differenced that way, silently.
TEST(StressDilatancy, ExplicitTangentOfARunWithMoreThan4096DecisionsStillReplaysThem) {
  auto [m, o, on, s, st] = stiff_3d_path_after_isotropic_compression();
  Vector6 big;
  big << 0.06, -0.15, 0, 0.03 * std::sqrt(2.0), 0, 0;
  auto at = [&](double e22) {
    Vector6 d = big;
    d(1) = e22;
    return d;
  };
  auto substeps = [&](double e22) { return m->integrate(s, st, at(e22), on).iterations; };
  // a change of the substep count: a bracket on e22, then bisection to the last bit
  double lo = big(1), hi = lo;
  const int n_lo = substeps(lo);
  ASSERT_GT(n_lo, 1366) << "premise: more than 4096 decisions (at least 3 per pass of the substep loop)";
  for (int k = 1; k <= 100 && substeps(hi) == n_lo; ++k) hi = big(1) * (1 + 1e-4 * k);
  ASSERT_NE(substeps(hi), n_lo) << "no change of the substep count within 1 % of e22";
  for (int it = 0; it < 80 && std::abs(hi - lo) > 1e-15; ++it) {
    const double mid = 0.5 * (lo + hi);
    (substeps(mid) == n_lo ? lo : hi) = mid;
  }
  auto differences = [&](const Vector6& d, double h, bool& smooth, int n) {
    Matrix6 T;
    smooth = true;
    for (int j = 0; j < 6; ++j) {
      Vector6 dp = d, dm = d;
      dp(j) += h;
      dm(j) -= h;
      const Result a = m->integrate(s, st, dp, on), b = m->integrate(s, st, dm, on);
      smooth = smooth && a.iterations == n && b.iterations == n;
      T.col(j) = (a.stress - b.stress) / (2 * h);
    }
    return T;
  };
  for (const double offset : {-8e-8, -3e-8, 3e-8, 8e-8}) {
    const Vector6 d = at(lo + offset);
    const Result r = m->integrate(s, st, d, o);
    ASSERT_EQ(r.status, Status::converged) << offset;
    bool smooth = false, crossing = false;
    const Matrix6 T_fd = differences(d, 1e-9, smooth, r.iterations);
    ASSERT_TRUE(smooth) << "premise: the reference crosses no change (offset " << offset << ")";
    const Matrix6 T_adaptive = differences(d, 1e-7, crossing, r.iterations);
    EXPECT_GT((T_adaptive - T_fd).norm() / T_fd.norm(), 0.5) << "premise: the adaptive differences cross the change";
    EXPECT_LT((r.tangent - T_fd).norm() / T_fd.norm(), 1e-3) << "offset " << offset << " (" << r.iterations << " substeps)";
  }
}

