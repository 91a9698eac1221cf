// Return mapping and tangents of every model composition.
//
// Expected answers and tolerances:
//  * consistent tangent (implicit) = finite-difference tangent of the
//    integrated stress: ||T - T_fd|| / ||T_fd|| < 1e-6 (local tolerance 1e-13,
//    central differences at 1e-7 and 5e-8, Richardson-extrapolated: rounding
//    ~1e-11, truncation O(h^4));
//  * |f| <= 1e-10 after a converged implicit return;
//  * an elastic step returns the elastic tangent exactly (1e-12 relative);
//  * non-associated flow gives a non-symmetric tangent (||T - T^T|| / ||T|| > 1e-3).
//  * modified Cam-clay, undrained (isochoric) triaxial from a normally
//    consolidated isotropic state, 3d invariants: closed-form critical state
//    p_f = p_0 2^(-(lambda - kappa)/lambda), q_f = M p_f (rate equations with
//    K = (1+e) p/kappa and constant e); explicit (STOL 1e-8) within 1e-6
//    (measured 3e-10), implicit (1000 steps, first order) within 1e-3 (measured 3.7e-4).
//  * isotropic normal compression: de/d ln p = -lambda; explicit within 1e-6
//    relative (measured 6e-10), implicit (200 steps of 0.1 % strain) within
//    2e-3 (measured 9e-4).
#include <gtest/gtest.h>

#include <cmath>

#include "common.hpp"

using namespace microplast;
using namespace microplast::testing;

namespace {

Matrix6 central_difference(const Model& m, const Vector6& s, const StateVector& st, const Vector6& de,
                           const IntegrationOptions& o, double h) {
  Matrix6 T;
  for (int j = 0; j < 6; ++j) {
    Vector6 dp = de, dm = de;
    dp(j) += h;
    dm(j) -= h;
    T.col(j) = (m.integrate(s, st, dp, o).stress - m.integrate(s, st, dm, o).stress) / (2 * h);
  }
  return T;
}
/// Richardson-extrapolated central differences (steps h and h/2): truncation
/// O(h^4). Needed where a step ends inside the stress-dilatancy tip fade
/// (q/p ~ eta_fade = 1e-3 after a 1e-4 increment from the tip), where plain
/// central differences at h = 1e-7 are off by 5.5e-6 through h^2 truncation
/// alone (measured: 5.5e-4, 5.0e-5, 5.5e-6, 5.0e-7, 5.5e-8 at h = 1e-6 ... 1e-8).
Matrix6 numerical_tangent(const Model& m, const Vector6& s, const StateVector& st, const Vector6& de,
                          const IntegrationOptions& o, double h = 1e-7) {
  return (4 * central_difference(m, s, st, de, o, 0.5 * h) - central_difference(m, s, st, de, o, h)) / 3;
}

/// A sheared state on the yield surface: 20 plastic steps along a shear path from p0.
void sheared_state(const Model& m, Vector6& s, StateVector& st) {
  InitialConditions ic;
  ic.stress = isotropic(100e3);
  s = ic.stress;
  st = m.initial_state(ic);
  Vector6 de;
  de << -1e-4, 0.5e-4, 0.25e-4, 0, 0, 0;
  for (int k = 0; k < 20; ++k) {
    const Result r = m.integrate(s, st, de, IntegrationOptions{});
    ASSERT_TRUE(is_success(r.status));
    s = r.stress;
    st = r.state;
  }
}

/// The two start points of the tangent tests: k = 0 the normally consolidated
/// isotropic state at 100 kPa (the tip of the surface), k = 1 a sheared state
/// on the surface (sheared_state).
struct TangentStarts {
  Vector6 stress[2];
  StateVector state[2];
};
void tangent_starts(const Model& m, TangentStarts& t) {
  InitialConditions ic;
  ic.stress = isotropic(100e3);
  t.stress[0] = ic.stress;
  t.state[0] = m.initial_state(ic);
  sheared_state(m, t.stress[1], t.state[1]);
}

/// The smooth eq. (10) surface has infinite curvature at its tip (q ~ (p_x - p)^n,
/// n = 0.6): from an isotropic trial state q(q_tr) ~ q_tr^1.5, whose derivative (0,
/// what the code returns) no finite difference resolves. The tangent tests skip
/// that one point: associated flow, start at the tip, isotropic increment.
bool associated_tip_isotropic(const Case& c, int start, const Vector6& de) {
  return c.model == "microstructural" && c.parameters.at("flow_rule") == 0 && start == 0 && de(0) == de(1) &&
         de(1) == de(2);
}

std::vector<Vector6> increments() {
  std::vector<Vector6> v;
  Vector6 d;
  d << -2e-3, 1e-3, 0, 0.5e-3, 0, 0;  // compression + shear
  v.push_back(d);
  d << -1e-4, 0.2e-4, 0.1e-4, 0.3e-4, 0.1e-4, -0.2e-4;  // small, general
  v.push_back(d);
  d << -1e-3, 1e-3, 0, 0, 0, 0;  // isochoric in plane
  v.push_back(d);
  d << -3e-3, -3e-3, -3e-3, 0, 0, 0;  // isotropic compression
  v.push_back(d);
  d << -4e-3, 3e-3, 2e-3, 1e-3, 0, 0;  // dilatant shear
  v.push_back(d);
  return v;
}

}  // namespace

TEST(Integrators, ImplicitConsistentTangentMatchesNumericalTangentForEveryComposition) {
  IntegrationOptions o;
  o.yield_tolerance = 1e-13;
  int checked = 0;
  for (const Case& c : all_cases()) {
    const auto m = make_model(c.model, c.parameters);
    TangentStarts t;
    tangent_starts(*m, t);
    for (int k = 0; k < 2; ++k) {
      for (const Vector6& de : increments()) {
        const Result r = m->integrate(t.stress[k], t.state[k], de, o);
        ASSERT_TRUE(is_success(r.status)) << c.label << " " << to_string(r.status);
        // Only a single converged backward-Euler step has an exact consistent tangent.
        if (!r.plastic || r.status != Status::converged) continue;
        if (associated_tip_isotropic(c, k, de)) continue;
        const Matrix6 Tn = numerical_tangent(*m, t.stress[k], t.state[k], de, o);
        EXPECT_LT((r.tangent - Tn).norm() / Tn.norm(), 1e-6) << c.label << " start " << k << " de " << de.transpose();
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 70) << "of 80 (8 compositions x 2 states x 5 increments)";
}

// The explicit integrators' DDSDDE is the derivative of their own update
// (difference_tangent), not the continuum tangent at the end state (which
// misses by 30-87 % in the fe_demo replay): for every composition, both
// start states and every increment that ends plastic and succeeds,
// ||T - T_fd|| / ||T_fd|| against the test's own Richardson-extrapolated
// differences of the returned stress is < 1e-5 for forward Euler (one step;
// measured <= 4.2e-6: its elastic fraction is a root found to |f| <= 1e-10)
// and < 1e-3 for explicit substepping (STOL 1e-4, measured <= 1.5e-4: the
// adaptive substep sequence makes the update smooth only to ~1e-4 at the
// perturbation scale; the continuum tangent would be off by 0.3-0.9). The isotropic increment is left out for explicit
// substepping: it runs through the cone vertex in rate form, where the
// update has kinks at the perturbation scale (two difference pairs disagree
// by 2.5e-4 .. 4e-2), so no difference defines its derivative. Since session 7
// forward Euler ends with a drift correction back to the surface (3a40b5e), which
// passes the same corner and tip fade on the isotropic increment (difference pairs
// disagree by 0.045-0.61), so that increment is left out for it too; and a forward-Euler
// step it flags (converged_unreliable, PNEWDT < 1: the host discards and retries it)
// has no tangent the host uses, and its central differences at h = 1e-7 carry
// 2-3.4e-5 of truncation from the update's curvature, so flagged steps are skipped.
// Measured at 3a40b5e (Release): 82 checked = 64 explicit + 18 forward Euler;
// forward Euler's largest error 1.7e-7 (bound 1e-5), explicit's 7.7e-6 (bound 1e-3).
// Under ASan (two increments): 46 checked (bound 40).
// Under ASan/UBSan (./test.sh's Debug stage) every difference of an explicit
// update costs 13 updates, and this test ~200 s CPU: there it checks the
// first two increments only (same code paths); Release checks all five.
#if defined(__SANITIZE_ADDRESS__)
constexpr std::size_t explicit_tangent_increments = 2;
#else
constexpr std::size_t explicit_tangent_increments = 5;
#endif

TEST(Integrators, ExplicitTangentIsTheDerivativeOfTheUpdate) {
  int checked = 0;
  for (IntegratorKind kind : {IntegratorKind::explicit_substepping, IntegratorKind::forward_euler}) {
    IntegrationOptions o;
    o.integrator = kind;
    for (const Case& c : all_cases()) {
      const auto m = make_model(c.model, c.parameters);
      TangentStarts t;
      tangent_starts(*m, t);
      const std::vector<Vector6> all = increments();
      for (int k = 0; k < 2; ++k)
        for (std::size_t i = 0; i < explicit_tangent_increments; ++i) {
          const Vector6& de = all[i];
          const Result r = m->integrate(t.stress[k], t.state[k], de, o);
          if (!is_success(r.status) || !r.plastic) continue;
          if (associated_tip_isotropic(c, k, de)) continue;  // as in the implicit test
          const bool explicit_kind = kind == IntegratorKind::explicit_substepping;
          if (de(0) == de(1) && de(1) == de(2)) continue;  // through the vertex: see above
          if (!explicit_kind && r.status != Status::converged) continue;  // flagged: the host retries the step
          const Matrix6 Tn = numerical_tangent(*m, t.stress[k], t.state[k], de, o);
          EXPECT_LT((r.tangent - Tn).norm() / Tn.norm(), explicit_kind ? 1e-3 : 1e-5)
              << to_string(kind) << " " << c.label << " start " << k << " de " << de.transpose();
          ++checked;
        }
    }
  }
  EXPECT_GE(checked, explicit_tangent_increments == 5 ? 80 : 40)
      << "of 128 (8 cases x 2 starts x 4 non-isotropic increments per integrator; plastic and, for forward Euler, unflagged ones only; fewer increments under ASan)";
}

TEST(Integrators, ConvergedImplicitReturnIsOnTheYieldSurface) {
  for (const Case& c : all_cases()) {
    const auto m = make_model(c.model, c.parameters);
    InitialConditions ic;
    ic.stress = isotropic(100e3);
    for (const Vector6& de : increments()) {
      const Result r = m->integrate(ic.stress, m->initial_state(ic), de, IntegrationOptions{});
      ASSERT_TRUE(is_success(r.status)) << c.label;
      if (r.status != Status::converged) continue;
      EXPECT_TRUE(r.plastic) << c.label;
      EXPECT_LE(std::abs(m->yield_value(r.stress, r.state)), 1e-10) << c.label;
    }
  }
}

TEST(Integrators, ElasticStepReturnsTheElasticTangent) {
  for (const Case& c : all_cases()) {
    const auto m = make_model(c.model, c.parameters);
    InitialConditions ic;
    ic.stress = isotropic(100e3);
    ic.overconsolidation_ratio = 4;
    const StateVector st = m->initial_state(ic);
    Vector6 de;
    de << -1e-5, 0.4e-5, 0.2e-5, 1e-5, 0, 0;
    for (IntegratorKind k : {IntegratorKind::implicit_backward_euler, IntegratorKind::explicit_substepping,
                             IntegratorKind::forward_euler}) {
      IntegrationOptions o;
      o.integrator = k;
      const Result r = m->integrate(ic.stress, st, de, o);
      ASSERT_EQ(r.status, Status::converged) << c.label;
      EXPECT_FALSE(r.plastic);
      if (k != IntegratorKind::explicit_substepping) {
        const Matrix6 De = m->elastic_tangent(ic.stress, st);
        EXPECT_LT((r.tangent - De).norm(), 1e-12 * De.norm()) << c.label;
      }
      // Explicit substepping is left out: its tangent is the derivative of its adaptive update, on
      // elastic increments too since session 31 (moduli following p, so not De at the start; the
      // UMAT test UmatTangent.ExplicitElasticIncrementDdsddeIsTheDerivativeOfTheUpdate checks it
      // against differences). On this 1e-5 increment De and that derivative differ by 3.3-8.9e-4
      // (measured, session 24). ExplicitTangentIsTheDerivativeOfTheUpdate checks plastic increments.
    }
  }
}

TEST(Integrators, NonAssociatedFlowGivesNonSymmetricTangent) {
  const auto m = make_model("microstructural", micro_parameters(1, 0));
  Vector6 s;
  StateVector st;
  sheared_state(*m, s, st);
  Vector6 de;
  de << -1e-4, 0.5e-4, 0, 0, 0, 0;
  const Result r = m->integrate(s, st, de, IntegrationOptions{});
  ASSERT_TRUE(r.plastic);
  EXPECT_GT((r.tangent - r.tangent.transpose()).norm() / r.tangent.norm(), 1e-3);
}

// Undrained MCC reaches the closed-form critical state.
TEST(CamClayPaths, UndrainedTriaxialReachesClosedFormCriticalState) {
  const double lambda = 0.1, kappa = 0.02, M = 0.856, p0 = 100e3;
  const double p_f = p0 * std::pow(2.0, -(lambda - kappa) / lambda);
  const auto m = make_model("modified_cam_clay", cam_clay_parameters(1));
  for (auto [kind, steps, tol] : {std::tuple{IntegratorKind::explicit_substepping, 20, 1e-6},
                                  std::tuple{IntegratorKind::implicit_backward_euler, 1000, 1e-3}}) {
    InitialConditions ic;
    ic.stress = isotropic(p0);
    Vector6 s = ic.stress;
    StateVector st = m->initial_state(ic);
    IntegrationOptions o;
    o.integrator = kind;
    o.substep_tolerance = 1e-8;
    const double total = 0.3;  // axial strain
    Vector6 de;
    de << -1, 0.5, 0.5, 0, 0, 0;
    de *= total / steps;
    for (int k = 0; k < steps; ++k) {
      const Result r = m->integrate(s, st, de, o);
      ASSERT_TRUE(is_success(r.status)) << to_string(kind) << " step " << k;
      s = r.stress;
      st = r.state;
    }
    const double p = -(s(0) + s(1) + s(2)) / 3, q = -(s(0) - s(1));
    EXPECT_NEAR(p / p_f, 1.0, tol) << to_string(kind);
    EXPECT_NEAR(q / p, M, M * tol) << to_string(kind);
  }
}

TEST(CamClayPaths, IsotropicNormalCompressionLineHasSlopeLambda) {
  const double lambda = 0.1;
  const auto m = make_model("modified_cam_clay", cam_clay_parameters(1));
  for (auto [kind, tol] : {std::pair{IntegratorKind::explicit_substepping, 1e-6},
                           std::pair{IntegratorKind::implicit_backward_euler, 2e-3}}) {
    InitialConditions ic;
    ic.stress = isotropic(100e3);
    Vector6 s = ic.stress;
    StateVector st = m->initial_state(ic);
    const double e0 = st[1];
    IntegrationOptions o;
    o.integrator = kind;
    o.substep_tolerance = 1e-8;
    Vector6 de;
    de << -1e-3 / 3, -1e-3 / 3, -1e-3 / 3, 0, 0, 0;
    for (int k = 0; k < 200; ++k) {
      const Result r = m->integrate(s, st, de, o);
      ASSERT_TRUE(is_success(r.status));
      s = r.stress;
      st = r.state;
    }
    const double p = -s.head<3>().sum() / 3;
    const double slope = -(st[1] - e0) / std::log(p / 100e3);
    EXPECT_NEAR(slope / lambda, 1.0, tol) << to_string(kind);
    EXPECT_NEAR(st[0] / p, 1.0, 1e-8) << "stays on the NCL: p_x = p";
  }
}

// One explicit increment that starts inside the surface (OCR 2) and ends on
// the NCL: the elastic fraction (Pegasus) and the elastic law K = (1+e)p/kappa
// are integrated exactly in the rate form, so the end state follows in
// closed form from e(p) = e0 - kappa ln(p_x0/p0) - lambda ln(p/p_x0) and
// 1 + e = (1 + e0) exp(-eps_v). Expected: p within 1e-5 relative (STOL 1e-8).
// Unloading (elastic) in one increment: e = e0 + kappa ln(p0/p), same tolerance.
TEST(CamClayPaths, ExplicitIncrementCrossingTheYieldSurfaceMatchesClosedForm) {
  const double lambda = 0.1, kappa = 0.02, p0 = 100e3, ocr = 2;
  const auto m = make_model("modified_cam_clay", cam_clay_parameters(1));
  InitialConditions ic;
  ic.stress = isotropic(p0);
  ic.overconsolidation_ratio = ocr;
  const StateVector st = m->initial_state(ic);
  const double e0 = st[1], px0 = ocr * p0;
  IntegrationOptions o;
  o.integrator = IntegratorKind::explicit_substepping;
  o.substep_tolerance = 1e-8;
  for (double eps_v : {0.05, -0.005}) {  // compression through the surface; unloading
    Vector6 de;
    de << -eps_v / 3, -eps_v / 3, -eps_v / 3, 0, 0, 0;
    const Result r = m->integrate(ic.stress, st, de, o);
    ASSERT_EQ(r.status, Status::converged);
    const double e_end = (1 + e0) * std::exp(-eps_v) - 1;
    const double p_expected = eps_v > 0 ? px0 * std::exp((e0 - kappa * std::log(px0 / p0) - e_end) / lambda)
                                        : p0 * std::exp((e0 - e_end) / kappa);
    const double p = -r.stress.head<3>().sum() / 3;
    EXPECT_NEAR(p / p_expected, 1.0, 1e-5) << eps_v;
    EXPECT_NEAR(r.state[1], e_end, 1e-12);
    EXPECT_EQ(r.plastic, eps_v > 0);
    if (eps_v > 0) {
      EXPECT_NEAR(r.state[0] / p, 1.0, 1e-6) << "ends on the NCL";
    }
  }
}

// Isochoric plane-strain shearing of the microstructural model with the
// stress-dilatancy flow (plane_2d) reaches the steady state where the plastic
// volumetric rate vanishes, D(phi_c) = 0, i.e. tan(phi_c - phi_cs) = tan(phi_c)/2
// (stress_dilatancy.md), so q/p -> 2 sin(phi_c). For phi_cs = 10 deg:
// phi_c from bisection. Expected within 1e-3 relative after 40 % shear strain
// (implicit, 2000 steps; explicit, 200 increments).
TEST(MicrostructuralPaths, IsochoricShearReachesTheZeroDilatancyStressRatio) {
  const double phi_cs = 10.0 * M_PI / 180;
  double lo = phi_cs, hi = 54.7 * M_PI / 180;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::tan(mid - phi_cs) < std::tan(mid) / 2 ? lo : hi) = mid;
  }
  const double eta_c = 2 * std::sin(0.5 * (lo + hi));
  const auto m = make_model("microstructural", micro_parameters(1, 0));
  for (auto [kind, steps] : {std::pair{IntegratorKind::implicit_backward_euler, 2000},
                             std::pair{IntegratorKind::explicit_substepping, 200}}) {
    InitialConditions ic;
    ic.stress = isotropic(100e3);
    Vector6 s = ic.stress;
    StateVector st = m->initial_state(ic);
    IntegrationOptions o;
    o.integrator = kind;
    Vector6 de;
    de << -0.2, 0.2, 0, 0, 0, 0;
    de /= steps;
    for (int k = 0; k < steps; ++k) {
      const Result r = m->integrate(s, st, de, o);
      ASSERT_TRUE(is_success(r.status)) << to_string(kind) << " " << k;
      s = r.stress;
      st = r.state;
    }
    const double p = -(s(0) + s(1)) / 2, q = std::abs(s(0) - s(1));
    EXPECT_NEAR(q / p / eta_c, 1.0, 1e-3) << to_string(kind) << " eta_c = " << eta_c;
    RecordProperty(to_string(kind), std::to_string(q / p) + " vs " + std::to_string(eta_c));
  }
}

// The tip fade of the stress-dilatancy flow (m_q = eta/sqrt(eta^2 + eta_fade^2),
// eta_fade = 1e-3) makes the rate equations stiff below q/p ~ eta_fade: the
// plastic deviatoric rate relaxes the deviator at d s/d lambda ~ -G_q/(eta_fade p) s.
// Explicit substepping takes that mode linearly implicit (return_mapping.hpp,
// plastic_rate). Expected, with the paper calibration
// (material/data/paper_calibration.json, fe_demo's meshed scene):
//  * one isotropic plane-strain call from p = 5 kPa (normally consolidated)
//    with q/p = 1e-6 of deviator noise (what an FE host hands over after
//    isotropic loading), d eps_11 = d eps_22 = -2e-3: explicit STOL 1e-4 needs
//    <= 100 substeps (measured 45, as from q/p = 1e-12; 19311 with the
//    explicit treatment of that mode), p within 1e-5 of explicit STOL 1e-10
//    (measured 4.7e-7), and the deviator relaxes: q/p <= 1e-6 (measured 6e-10;
//    exact: decays to 0; before 6.4e-5);
//  * shearing from the tip at 50 kPa, 50 increments of (d eps_11, d eps_22,
//    gamma_12) = (-1e-3, 4e-4, 3e-4) (principal axes turn, so both the radial
//    and the tangential mode of the deviator are excited): explicit STOL 1e-4
//    within 1e-4 of STOL 1e-10 in sigma_11, sigma_22, sigma_33 (measured
//    1.6e-5; 1.2e-5 with a2692b0) with <= 1000 substeps (measured 394; 9755 before).
TEST(MicrostructuralPaths, ExplicitSubsteppingIsStableInTheTipFadeOfTheFlow) {
  const ParameterSet paper = {{"kappa", 0.813}, {"n", 0.6},       {"N_ref", 3.6},        {"p_ref", 5e4},
                              {"beta", 0.0135}, {"h_N", 2.14},    {"K_ref", 3.17e7},     {"m_K", 0.5},
                              {"nu", 0.2},      {"phi_cs_deg", 7.1}, {"p_min", 1},       {"flow_rule", 1},
                              {"invariants", 0}, {"eta_fade", 1e-3}};
  const auto m = make_model("microstructural", paper);
  auto options = [](double stol) {
    IntegrationOptions o;
    o.integrator = IntegratorKind::explicit_substepping;
    o.substep_tolerance = stol;
    o.max_substeps = 1000000;
    o.tangent = TangentRequest::none;
    return o;
  };
  auto p_of = [](const Vector6& s) { return -(s(0) + s(1)) / 2; };
  auto q_of = [](const Vector6& s) { return std::hypot(s(0) - s(1), std::sqrt(2.0) * s(3)); };
  {
    const double p0 = 5e3, noise = 1e-6;
    InitialConditions ic;
    ic.stress << -p0 * (1 + noise), -p0 * (1 - noise), -p0, 0, 0, 0;
    const StateVector st = m->initial_state(ic);
    Vector6 de;
    de << -2e-3, -2e-3, 0, 0, 0, 0;
    const Result ref = m->integrate(ic.stress, st, de, options(1e-10));
    const Result r = m->integrate(ic.stress, st, de, options(1e-4));
    ASSERT_EQ(r.status, Status::converged);
    EXPECT_LE(r.iterations, 100);
    EXPECT_NEAR(p_of(r.stress) / p_of(ref.stress), 1.0, 1e-5);
    EXPECT_LE(q_of(r.stress) / p_of(r.stress), 1e-6);
  }
  {
    InitialConditions ic;
    ic.stress = isotropic(50e3);
    const StateVector st0 = m->initial_state(ic);
    auto run = [&](const IntegrationOptions& o, long& substeps) {
      Vector6 s = ic.stress, de;
      StateVector st = st0;
      de << -1e-3, 4e-4, 0, 3e-4, 0, 0;
      substeps = 0;
      for (int k = 0; k < 50; ++k) {
        const Result r = m->integrate(s, st, de, o);
        EXPECT_TRUE(is_success(r.status)) << k;
        s = r.stress;
        st = r.state;
        substeps += r.iterations;
      }
      return s;
    };
    long n_ref = 0, n_ex = 0;
    const Vector6 ref = run(options(1e-10), n_ref);
    const Vector6 ex = run(options(1e-4), n_ex);
    EXPECT_LE(n_ex, 1000);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(ex(i) / ref(i), 1.0, 1e-4) << i;
  }
}

namespace {
/// The implicit step's error against the same step taken as 1024 implicit substeps (whose own error
/// is ~1/1024 of one step's: local error C de^2), in the estimator's measure: max of the stress
/// difference relative to max(|sigma_ref|, p_min) and the difference of ln p_x.
struct StepErrorProbe {
  double estimate = 0, actual = 0;
  bool reference = false;  ///< the 1024-substep reference completed
  bool plastic = false;
  Status status = Status::converged;
};
StepErrorProbe probe_step_error(const Model& m, const Vector6& s, const StateVector& st, const Vector6& de,
                                double p_min) {
  IntegrationOptions o;
  o.step_error_tolerance = 1e-300;  // every step flagged: the estimate is what is read
  const Result r = m.integrate(s, st, de, o);
  StepErrorProbe out;
  out.estimate = r.local_error_estimate;
  out.plastic = r.plastic;
  out.status = r.status;
  Vector6 sr = s;
  StateVector str = st;
  const IntegrationOptions plain;
  for (int k = 0; k < 1024; ++k) {
    const Result q = m.integrate(sr, str, de / 1024, plain);
    if (!is_success(q.status)) return out;
    sr = q.stress;
    str = q.state;
  }
  out.reference = true;
  std::size_t ix = 0;
  while (m.state_table()[ix].name != "p_x") ++ix;
  const double p_x = r.state[ix], p_x_ref = str[ix];
  out.actual = std::max((r.stress - sr).norm() / std::max(sr.norm(), p_min), std::abs(std::log(p_x / p_x_ref)));
  return out;
}
}  // namespace

// Step error control of the implicit integrator (IntegrationOptions::step_error_tolerance):
//  * the estimate E is the step's actual error within a factor 2.5 either way on every
//    composition, from the tip, from a sheared state and from inside the surface (OCR 2: the
//    step crosses the yield surface), for the five increments at 0.1, 1 and 4 times their size;
//    actual = against the same step in 1024 implicit substeps, in the estimator's measure
//    (measured: E / actual in [0.49, 2.14], within 25 % on 304 of 338 steps);
//  * stress, state and tangent are bit for bit those without the option: it only flags, and
//    flags exactly the steps with E > tol;
//  * a host that retries a flagged step with the suggested ratio until it is accepted needs at
//    most 8 attempts (measured 7; 211 of 213 within 4), and the accepted step's actual error is
//    below 2 tol (tol 1e-3; measured 1.56 tol).
TEST(Integrators, ImplicitStepErrorEstimateIsTheStepsErrorWithinAFactorTwoAndAHalf) {
  constexpr double lo = 0.4, hi = 2.5, tol = 1e-3;
  int checked = 0, exact = 0, within_quarter = 0, retried = 0, retry_within = 0;
  double worst_lo = 1e300, worst_hi = 0;
  int worst_attempts = 0;
  double worst_accepted_actual = 0;
  for (const Case& c : all_cases()) {
    const auto m = make_model(c.model, c.parameters);
    const double p_min = m->parameters().at("p_min");
    TangentStarts t;
    tangent_starts(*m, t);
    Vector6 stress[3] = {t.stress[0], t.stress[1], isotropic(100e3)};
    InitialConditions ic;
    ic.stress = stress[2];
    ic.overconsolidation_ratio = 2;
    StateVector state[3] = {t.state[0], t.state[1], m->initial_state(ic)};
    for (int k = 0; k < 3; ++k) {
      for (const Vector6& dir : increments()) {
        for (double scale : {0.1, 1.0, 4.0}) {
          const Vector6 de = scale * dir;
          const StepErrorProbe p = probe_step_error(*m, stress[k], state[k], de, p_min);
          // the option does not change the result
          IntegrationOptions on;
          on.step_error_tolerance = tol;
          const Result a = m->integrate(stress[k], state[k], de, IntegrationOptions{});
          const Result b = m->integrate(stress[k], state[k], de, on);
          EXPECT_TRUE(a.stress == b.stress && a.tangent == b.tangent && a.state == b.state) << c.label;
          EXPECT_EQ(a.local_error_estimate, 0.0);
          if (a.status != Status::converged) continue;  // cut or apex: flagged without an estimate
          EXPECT_TRUE(p.reference) << c.label << " start " << k << " scale " << scale << ": no reference";
          EXPECT_TRUE(std::isfinite(p.estimate)) << c.label << " start " << k << " scale " << scale;
          if (!(p.actual > 1e-12)) {  // an exact step (elastic with constant moduli): nothing to compare
            ++exact;
            continue;
          }
          const double ratio = p.estimate / p.actual;
          EXPECT_TRUE(ratio >= lo && ratio <= hi)
              << c.label << " start " << k << " scale " << scale << ": estimate " << p.estimate << ", actual " << p.actual
              << " status " << to_string(p.status);
          worst_lo = std::min(worst_lo, ratio);
          worst_hi = std::max(worst_hi, ratio);
          within_quarter += std::abs(ratio - 1) <= 0.25;
          ++checked;
          // flagged exactly when the estimate exceeds the tolerance; the retry meets it
          EXPECT_EQ(b.status == Status::converged_unreliable, p.estimate > tol) << c.label;
          if (b.status == Status::converged_unreliable) {
            // a host's cutback: retry the first part of the increment with the suggested ratio
            // until a step is accepted
            double h = 1;
            Result step = b;
            int attempts = 1;
            while (step.status == Status::converged_unreliable && attempts < 12) {
              h *= step.suggested_step_ratio;
              step = m->integrate(stress[k], state[k], h * de, on);
              ++attempts;
            }
            ++retried;
            EXPECT_EQ(step.status, Status::converged) << c.label << " start " << k << " scale " << scale;
            retry_within += attempts <= 4;
            worst_attempts = std::max(worst_attempts, attempts);
            const StepErrorProbe acc = probe_step_error(*m, stress[k], state[k], h * de, p_min);
            EXPECT_TRUE(acc.reference) << c.label << " start " << k << " scale " << scale;
            worst_accepted_actual = std::max(worst_accepted_actual, acc.actual / tol);
            EXPECT_LT(acc.actual, 2 * tol) << c.label << " start " << k << " scale " << scale << " accepted at " << h;
          }
        }
      }
    }
  }
  std::printf("checked %d: estimate / actual in [%.3f, %.3f], within 25 %% on %d; flagged %d, accepted within 4 "
              "attempts %d, worst %d attempts; accepted steps' actual error <= %.3f tol\n",
              checked, worst_lo, worst_hi, within_quarter, retried, retry_within, worst_attempts, worst_accepted_actual);
  EXPECT_GE(checked, 320) << "of 360 (8 compositions x 3 starts x 5 increments x 3 sizes; measured 338, "
                         << exact << " exact steps)";
  EXPECT_GE(within_quarter, 0.8 * checked);
  EXPECT_GE(retried, 150);
  EXPECT_GE(retry_within, 0.95 * retried);
  EXPECT_LE(worst_attempts, 8);
}
