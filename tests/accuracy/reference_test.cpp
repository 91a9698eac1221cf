// The GSL reference of the rate equations against closed-form solutions.
//
// 1. Modified Cam-clay, plane strain, isotropic stress-controlled compression
//    on the NCL from p0 to 10 p0 (plane_2d invariants, eps_33 = 0): the in-plane
//    bulk stiffness is K (1 + c), c = (1 - 2 nu) / (2 (1 + nu)), so
//      v = v0 - (lambda - kappa + kappa / (1 + c)) ln(p / p0)
//    exactly. Expected e to 1e-9 absolute.
// 2. Microstructural model, same path: p = p_x, dp_x/p_x = (h_N/beta) deps_v^p,
//      eps_v = p_ref^m / (K_ref (1+c) (1-m)) (p^(1-m) - p0^(1-m)) + (beta/h_N) ln(p/p0).
//    Expected eps_v to 1e-9 relative.
// 3. Constant-p path: p stays p0 to 1e-9 relative (mixed control), the plastic
//    drift stays below 1e-8, and tolerances 1e-8 and 1e-11 agree to 1e-6.
// 4. An elastic-plastic switch inside a strain increment is located: from
//    OCR = 2 (inside the surface) an isotropic compression first loads
//    elastically, then yields where f = 0; the final state is on the surface.
#include <gtest/gtest.h>

#include <cmath>

#include "microplast/accuracy/reference.hpp"

using namespace microplast;
using namespace microplast::accuracy;

namespace {
double c_of(double nu) { return (1.0 - 2.0 * nu) / (2.0 * (1.0 + nu)); }
double eps_v(const ReferencePoint& p) { return -(p.strain[0] + p.strain[1]); }
}  // namespace

TEST(AccuracyReference, CamClayIsotropicNclMatchesClosedForm) {
  CamClayParameters cp;
  auto rates = make_cam_clay_rates(cp);
  const LoadPath path = isotropic_path(50e3, 10.0);
  const auto sol = solve_reference(*rates, path, uniform_times(path, 4));
  ASSERT_TRUE(sol.ok) << sol.message;
  ASSERT_EQ(sol.points.size(), 5u);
  for (const auto& pt : sol.points) {
    const double p = rates->mean_stress(pt.stress);
    const double v = 1.0 + cp.e0 - (cp.lambda - cp.kappa + cp.kappa / (1.0 + c_of(cp.nu))) * std::log(p / 50e3);
    EXPECT_NEAR(1.0 + pt.internal[1], v, 1e-9) << "t = " << pt.t;
    EXPECT_NEAR(pt.p_x / p, 1.0, 1e-9);
  }
  EXPECT_NEAR(rates->mean_stress(sol.points.back().stress), 500e3, 1e-6 * 500e3);
}

TEST(AccuracyReference, MicrostructuralIsotropicMatchesClosedForm) {
  MicrostructuralParameters mp;
  auto rates = make_microstructural_rates(mp);
  const LoadPath path = isotropic_path(50e3, 10.0);
  const auto sol = solve_reference(*rates, path, uniform_times(path, 4));
  ASSERT_TRUE(sol.ok) << sol.message;
  const double c = c_of(mp.nu), m = mp.m_K, p0 = 50e3;
  for (const auto& pt : sol.points) {
    const double p = rates->mean_stress(pt.stress);
    const double expected = std::pow(mp.p_ref, m) / (mp.K_ref * (1.0 + c) * (1.0 - m)) *
                                (std::pow(p, 1.0 - m) - std::pow(p0, 1.0 - m)) +
                            mp.beta / mp.h_N * std::log(p / p0);
    EXPECT_NEAR(eps_v(pt), expected, 1e-9 * std::max(1e-6, std::abs(expected))) << "t = " << pt.t;
  }
}

TEST(AccuracyReference, ConstantPHoldsPAndConvergesInTolerance) {
  for (int model = 0; model < 2; ++model) {
    auto rates = model == 0 ? make_cam_clay_rates({}) : make_microstructural_rates({});
    const LoadPath path = constant_p_path(50e3, 0.05);
    ReferenceOptions tight, loose;
    tight.tolerance = 1e-11;
    loose.tolerance = 1e-8;
    const auto a = solve_reference(*rates, path, uniform_times(path, 10), tight);
    const auto b = solve_reference(*rates, path, uniform_times(path, 10), loose);
    ASSERT_TRUE(a.ok && b.ok) << a.message << b.message;
    EXPECT_LT(a.max_yield_drift, 1e-8) << rates->name();
    for (std::size_t k = 0; k < a.points.size(); ++k) {
      EXPECT_NEAR(rates->mean_stress(a.points[k].stress), 50e3, 1e-9 * 50e3);
      EXPECT_LT((a.points[k].stress - b.points[k].stress).norm(), 1e-6 * a.points[k].stress.norm());
    }
    // The path sheared the point: q/p grew from zero.
    EXPECT_GT(rates->deviator(a.points.back().stress), 0.3 * 50e3) << rates->name();
  }
}

TEST(AccuracyReference, ElasticPlasticSwitchIsLocated) {
  CamClayParameters cp;
  auto rates = make_cam_clay_rates(cp);
  LoadPath path = isotropic_path(50e3, 4.0);
  path.ocr = 2.0;  // p_c = 100 kPa: elastic to 100 kPa, then on the NCL
  const auto sol = solve_reference(*rates, path, uniform_times(path, 1));
  ASSERT_TRUE(sol.ok) << sol.message;
  EXPECT_EQ(sol.switches, 1);
  const auto& end = sol.points.back();
  EXPECT_NEAR(end.p_x, rates->mean_stress(end.stress), 1e-8 * 200e3);
  // Elastic part: v changes by kappa/(1+c) ln 2; plastic part by (lambda - kappa + kappa/(1+c)) ln 2.
  const double ke = cp.kappa / (1.0 + c_of(cp.nu));
  const double v = 1.0 + cp.e0 - ke * std::log(2.0) - (cp.lambda - cp.kappa + ke) * std::log(2.0);
  EXPECT_NEAR(1.0 + end.internal[1], v, 1e-9);
}

// 5. The stiff stepper (msbdf, Jacobian by central differences) and rk8pd
//    are two integrations of the same equations: on the constant-p path of
//    both models (not stiff: rk8pd finishes) their stresses agree to 1e-8
//    relative at every output point (measured: a few 1e-10), and `automatic`
//    keeps rk8pd where it finishes.
TEST(AccuracyReference, StiffAndExplicitSteppersAgreeOnConstantP) {
  for (int model = 0; model < 2; ++model) {
    auto rates = model == 0 ? make_cam_clay_rates({}) : make_microstructural_rates({});
    const LoadPath path = constant_p_path(50e3, 0.05);
    ReferenceOptions rk, bdf;
    rk.stepper = ReferenceStepper::rk8pd;
    bdf.stepper = ReferenceStepper::msbdf;
    const auto a = solve_reference(*rates, path, uniform_times(path, 10), rk);
    const auto b = solve_reference(*rates, path, uniform_times(path, 10), bdf);
    ASSERT_TRUE(a.ok && b.ok) << a.message << " / " << b.message;
    EXPECT_EQ(b.stepper_used, ReferenceStepper::msbdf);
    EXPECT_GT(b.jacobian_evaluations, 0);
    ASSERT_EQ(a.points.size(), b.points.size());
    for (std::size_t k = 0; k < a.points.size(); ++k)
      EXPECT_LT((a.points[k].stress - b.points[k].stress).norm(), 1e-8 * b.points[k].stress.norm())
          << rates->name() << " t = " << a.points[k].t;
    const auto c = solve_reference(*rates, path, uniform_times(path, 10));  // automatic
    ASSERT_TRUE(c.ok);
    EXPECT_EQ(c.stepper_used, ReferenceStepper::rk8pd) << rates->name();
  }
}
