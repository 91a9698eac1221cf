// The conclusions of docs/accuracy.md, kept true at small size.
//
// 1. Machinery: the host driven by the exact integrator (reference_model.hpp)
//    on a strain-controlled path reproduces the continuum reference to
//    1e-8 (both are the same equations; only the ODE tolerance differs).
// 2. Default (implicit backward Euler, consistent tangent): on the standard
//    constant-p biaxial path (microstructural model, paper parameters,
//    p = 50 kPa, eps_1 to 5 %), 100 load steps give a max relative error
//    (stress and strain, point_driver.hpp) below 2.5 % against the reference
//    (measured 1.48 % at eta_fade 1e-6, 1.50 % at 1e-3,
//    docs/accuracy/wp_microstructural_constant_p.csv), and the stress error
//    converges at first order: 4x more steps cut it by at least 3x (measured
//    3.8x at eta_fade 1e-6 and 1e-3).
// 3. Explicit substepping controls its own error: one straight strain increment
//    (eps_1 = 2e-3, eps_3 = -1.2e-3) from the NC state integrated at STOL 1e-5
//    is within 1e-4 of the exact integration (measured 1.9e-6 at 3a40b5e), whatever the
//    load-step error.
// 4. Forward Euler has no error control: the same increment is off by more
//    than 1 % (measured 2.9 % since 3a40b5e's drift correction after its one
//    step, 112 % before: it is still the baseline that fails) and reports it
//    (converged_unreliable, ratio < 1: measured 0.1, the step's own drift
//    before the correction is above 1e-2 of p).
// 5. Failure cases fail safely: a non-finite strain increment and a huge
//    increment return a non-success status with stress = stress_n (finite)
//    and suggested_step_ratio < 1 for every integrator, never a NaN.
// 6. Eq. (10) as written: undefined for p > p_x and |df/dp| unbounded as
//    p -> p_x (|df/dp| grows like (p_x/p - 1)^(n-1)); the smooth form keeps
//    dg/dp = 1 at q = 0.
// 7. (failure_maps_test.cpp, label nosanitize) known failure cases of the
//    maps fail safely.
// 8. The explicit default on constant p meets its tolerance and the bound.
// 9. The stiff reference finishes at the vertex where rk8pd stalls, and the
//    two agree where both finish (see the test).
// 10. Explicit substepping at the vertex with a stiff tip fade (see the test).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "microplast/accuracy/experiments.hpp"
#include "microplast/accuracy/paper_models.hpp"
#include "microplast/accuracy/reference_model.hpp"

using namespace microplast;
using namespace microplast::accuracy;

namespace {

// The paper calibration (material/data/paper_calibration.json), shared with
// tests/driver and microplast-accuracy (paper_models.hpp).
const PaperModel& paper_micro() {
  static const PaperModel m = paper_model("microstructural");
  return m;
}

Vector6 iso(double p) { return stress_from_components(p, p, p); }

}  // namespace

TEST(AccuracyConclusions, ExactIntegratorReproducesReferenceOnStrainPath) {
  const RateModel* rates = paper_micro().rates.get();
  const ReferenceModel exact(*rates);
  LoadPath path = strain_increment_path(iso(50e3), 1.0, Vector6::Zero());
  // eps_1 = 2 %, eps_3 = -1.2 % (compression positive): dilating shear. A
  // more compressive direction from the NC tip keeps the stress at the vertex
  // q = 0 with phi_cs = 7.1 deg (docs/accuracy.md), where the GSL reference
  // needs > 2e5 steps.
  path.segment_targets[0][1] = -0.02;
  path.segment_targets[0][0] = 0.012;
  DriveOptions o;
  o.steps_per_segment = 10;
  const DriveResult run = drive(exact, path, o);
  ASSERT_TRUE(run.completed) << run.message;
  const ReferenceSolution ref = solve_reference(*rates, path, uniform_times(path, 10));
  ASSERT_TRUE(ref.ok);
  EXPECT_LT(max_relative_error(run, ref, 10, 10), 1e-8);
}

TEST(AccuracyConclusions, ImplicitDefaultAt100StepsOnConstantPIsBelow2p5PercentAndFirstOrder) {
  const Model* model = paper_micro().model.get();
  const RateModel* rates = paper_micro().rates.get();
  const LoadPath path = start_from_model(*model, *rates, constant_p_path(50e3, 0.05));
  const ReferenceSolution ref = solve_reference(*rates, path, uniform_times(path, 400));
  ASSERT_TRUE(ref.ok) << ref.message;
  double err[2], err_stress[2];
  const int steps[2] = {100, 400};
  for (int i = 0; i < 2; ++i) {
    DriveOptions o;
    o.steps_per_segment = steps[i];
    const DriveResult run = drive(*model, path, o);
    ASSERT_TRUE(run.completed) << run.message;
    EXPECT_EQ(run.silent_failures, 0);
    err[i] = max_relative_error(run, ref, 400, steps[i]);
    // The order on the stresses alone: `error` also holds the relative
    // error of the lateral strain at the first load step, where the strain
    // is tiny and the step starts inside the tip fade (eta < eta_fade); that
    // part does not fall with the step size (docs/accuracy.md, "eta_fade").
    err_stress[i] = 0.0;
    const int stride = 400 / steps[i];
    for (std::size_t k = 1; k < run.records.size(); ++k) {
      const Vector6& s_ref = ref.points[k * stride].stress;
      err_stress[i] = std::max(err_stress[i], (run.records[k].stress - s_ref).norm() / s_ref.norm());
    }
  }
  EXPECT_LT(err[0], 0.025);
  EXPECT_GT(err_stress[0] / err_stress[1], 3.0) << err_stress[0] << " " << err_stress[1];
}

TEST(AccuracyConclusions, ExplicitSubsteppingMeetsItsToleranceOnOneIncrement) {
  const Model* model = paper_micro().model.get();
  const RateModel* rates = paper_micro().rates.get();
  InitialConditions ic;
  ic.stress = iso(50e3);
  const StateVector st = model->initial_state(ic);
  Vector6 de = Vector6::Zero();
  de[1] = -2e-3;
  de[0] = 1.2e-3;
  LoadPath path = strain_increment_path(ic.stress, 1.0, de);
  path.initial_internal = rates->internal_from_state(model->state_table(), st);
  const ReferenceSolution ref = solve_reference(*rates, path, {1.0});
  ASSERT_TRUE(ref.ok);
  const Vector6 s_ref = ref.points.back().stress;
  IntegrationOptions io;
  io.integrator = IntegratorKind::explicit_substepping;
  io.substep_tolerance = 1e-5;
  const Result ex = model->integrate(ic.stress, st, de, io);
  ASSERT_TRUE(is_success(ex.status));
  EXPECT_LT((ex.stress - s_ref).norm() / s_ref.norm(), 1e-4);
  io.integrator = IntegratorKind::forward_euler;
  const Result fe = model->integrate(ic.stress, st, de, io);
  ASSERT_TRUE(fe.stress.allFinite());
  EXPECT_GT((fe.stress - s_ref).norm() / s_ref.norm(), 1e-2);
  EXPECT_EQ(fe.status, Status::converged_unreliable);
  EXPECT_LT(fe.suggested_step_ratio, 1.0);
}

TEST(AccuracyConclusions, FailureCasesFailSafely) {
  const Model* model = paper_micro().model.get();
  InitialConditions ic;
  ic.stress = iso(50e3);
  const StateVector st = model->initial_state(ic);
  Vector6 nan_inc = Vector6::Zero();
  nan_inc[1] = std::numeric_limits<double>::quiet_NaN();
  for (auto kind : {IntegratorKind::implicit_backward_euler, IntegratorKind::explicit_substepping,
                    IntegratorKind::forward_euler}) {
    IntegrationOptions io;
    io.integrator = kind;
    const Result r = model->integrate(ic.stress, st, nan_inc, io);
    EXPECT_FALSE(is_success(r.status)) << to_string(kind);
    EXPECT_TRUE(r.stress.allFinite()) << to_string(kind);
    EXPECT_EQ(r.stress, ic.stress) << to_string(kind);
    EXPECT_LT(r.suggested_step_ratio, 1.0) << to_string(kind);
  }
}

TEST(AccuracyConclusions, Eq10AsWrittenIsSingularAtTheTipSmoothFormIsNot) {
  const CsvTable t = naive_versus_smooth(0.813, 0.6, {0.0}, 130);
  double grad_1e3 = 0, grad_1e6 = 0;
  for (std::size_t i = 0; i < t.n_rows(); ++i) {
    const double p = t.at(i, "p_over_px");
    if (p > 1.0) {
      EXPECT_EQ(t.at(i, "naive_defined"), 0.0) << p;
    }
    if (std::abs(p - (1 - 1e-3)) < 1e-12) grad_1e3 = std::abs(t.at(i, "dfdp_naive"));
    if (std::abs(p - (1 - 1e-6)) < 1e-15) grad_1e6 = std::abs(t.at(i, "dfdp_naive"));
    EXPECT_NEAR(t.at(i, "dgdp_smooth"), 1.0, 1e-12);  // q = 0: dg/dp = 1 / p_x
  }
  // (p_x/p - 1)^(n-1) with n = 0.6: 1000x closer to the tip -> 1000^0.4 = 15.8x steeper.
  ASSERT_GT(grad_1e3, 0.0);
  EXPECT_NEAR(grad_1e6 / grad_1e3, std::pow(1000.0, 0.4), 0.05 * std::pow(1000.0, 0.4));
}

// 8. The project's explicit default (IntegrationOptions::substep_tolerance,
//    1e-4 since the accuracy study) on the standard constant-p path
//    (microstructural, paper calibration, eps_1 to 5 %, 10 load steps):
//    the integrator's own local error stays below its tolerance (measured
//    1.9e-5 at STOL 1e-4 at 7e5b63e: 0.19 x STOL, docs/accuracy/wp_microstructural_constant_p.csv;
//    2.0e-5 on a2692b0), and the user-visible error, dominated by the
//    straight-increment load steps, stays under 3 % (measured 2.06 % with the
//    continuum tangent of session 4, 2.05 % with the consistent one at 7e5b63e). The host asks for the
//    consistent tangent, since 945f0ea the derivative of the explicit update:
//    Newton with the exact Jacobian of a smooth update converges
//    quadratically, so from the elastic predictor each load step needs at
//    most 2 iterations to the host tolerance STOL p0 (bound 2 x 10; measured
//    11) and no cuts (measured 0), while the continuum tangent D_ep (off the
//    update's derivative by 30-87 %, docs/accuracy/fe_meshed.md) converges
//    only linearly: more than 2 per step (measured 130 and 0 cuts).
TEST(AccuracyConclusions, ExplicitDefaultOnConstantPMeetsItsToleranceAndTheStatedBound) {
  const Model* model = paper_micro().model.get();
  const RateModel* rates = paper_micro().rates.get();
  const double stol = IntegrationOptions{}.substep_tolerance;
  ASSERT_DOUBLE_EQ(stol, 1e-4) << "the default changed: rerun the charts and update docs/accuracy.md";
  WorkPrecisionOptions wp;
  wp.steps = {};
  wp.explicit_steps = {10};
  wp.stols = {stol};
  wp.reference_per_segment = 10;
  wp.repeats = 1;
  wp.min_seconds = 0.0;
  const CsvTable t = work_precision(*model, *rates, constant_p_path(50e3, 0.05), wp);
  ASSERT_EQ(t.n_rows(), 1u);
  EXPECT_EQ(t.at(0, "completed"), 1.0);
  EXPECT_EQ(t.at(0, "silent_failures"), 0.0);
  EXPECT_LT(t.at(0, "error_integrator"), stol);
  EXPECT_GT(t.at(0, "error_integrator"), 0.01 * stol);  // it is measured, not zero
  EXPECT_LT(t.at(0, "error"), 0.03);
  EXPECT_EQ(t.at(0, "step_cuts"), 0.0);
  EXPECT_LE(t.at(0, "host_iterations"), 2 * 10);
  EXPECT_EQ(t.at(0, "completed_continuum"), 1.0);
  EXPECT_GT(t.at(0, "host_iterations_continuum"), 2 * 10);
  EXPECT_LT(t.at(0, "error_continuum"), 0.03);
}

// 8b. Implicit with the step error control (session 28) in the work-precision experiment: the
//    constant-p path to 5 % at 10 load steps, the host retrying the steps the control flags. Each
//    run completes with step cuts (the flags), the local error of its accepted steps against the
//    reference (error_integrator) is between 0.3 and 2.5 tol (the control neither misses the
//    tolerance nor over-refines by more than ~3x), and the stress error along the path at 1e-3 is
//    at least 3x smaller than at 1e-2 (measured: error_integrator 0.012 / 0.0011 = 1.2 / 1.1 tol,
//    5 / 12 cuts, stress error 0.66 % / 0.135 %).
TEST(AccuracyConclusions, ImplicitWithTheStepErrorControlKeepsItsLocalErrorNearTheTolerance) {
  const Model* model = paper_micro().model.get();
  const RateModel* rates = paper_micro().rates.get();
  WorkPrecisionOptions wp;
  wp.steps = {};
  wp.stols = {};
  wp.explicit_steps = {10};
  wp.step_error_tolerances = {1e-2, 1e-3};
  wp.reference_per_segment = 100;
  wp.repeats = 1;
  wp.min_seconds = 0.0;
  const CsvTable t = work_precision(*model, *rates, constant_p_path(50e3, 0.05), wp);
  ASSERT_EQ(t.n_rows(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const double tol = wp.step_error_tolerances[i];
    EXPECT_EQ(t.at(i, "integrator"), 3.0);
    EXPECT_EQ(t.at(i, "stol"), tol);
    EXPECT_EQ(t.at(i, "completed"), 1.0);
    EXPECT_EQ(t.at(i, "silent_failures"), 0.0);
    EXPECT_GT(t.at(i, "step_cuts"), 0.0);
    EXPECT_LT(t.at(i, "error_integrator"), 2.5 * tol);
    EXPECT_GT(t.at(i, "error_integrator"), 0.3 * tol);
    std::printf("tol %g: error %.3g, error_stress %.3g, error_integrator %.3g, %g cuts\n", tol, t.at(i, "error"),
                t.at(i, "error_stress"), t.at(i, "error_integrator"), t.at(i, "step_cuts"));
  }
  EXPECT_LT(t.at(1, "error_stress"), t.at(0, "error_stress") / 3);
}

// 9. The reference at the vertex q = 0 (stress-dilatancy flow, eta_fade =
//    1e-6: the stiffest setting, ratio ~ 1/eta_fade, as in session 2): on a
//    3 x 5 map around the tip start point (alpha 0, 5, 10; beta -10 .. 10
//    elastic strains) of the paper calibration,
//    - where rk8pd finishes within 5000 steps, msbdf (Jacobian by central
//      differences) agrees with it to 1e-7 relative (measured <= 5e-9);
//    - at least one increment ends at the vertex (q/p < 10 eta_fade) where
//      rk8pd does not finish within 5000 steps and msbdf does, in under 2000
//      steps (measured ~400-850), and there a second stiff stepper (bsimp,
//      Bulirsch-Stoer) agrees with msbdf to 1e-6 (two independent stiff
//      methods);
//    - every other increment is a limit point of the rate equations (the
//      plastic modulus a.D.m - a_h.h_p vanishes, |den / a.D.a| < 1e-3), where
//      no stepper can continue -- nothing is left unfinished for budget.
TEST(AccuracyConclusions, StiffReferenceFinishesAtTheVertexAndAgreesWithRk8pd) {
  const PaperModel& pm = paper_micro();
  MicrostructuralParameters mp = microstructural_rate_parameters(pm.model->parameters());
  mp.eta_fade = 1e-6;
  const auto rates = make_microstructural_rates(mp);
  MapOptions mo;
  mo.n_normal = 3;
  mo.n_tangent = 5;
  const StartPoint tip = standard_start_points(*rates, 100e3).front();
  ASSERT_EQ(tip.name, "tip");
  const CsvTable t = reference_stepper_check(*pm.model, *rates, tip, mo, 5000);
  ASSERT_EQ(t.n_rows(), 15u);
  const MapGrid grid = map_grid(*pm.model, *rates, tip, mo);
  int vertex = 0, both = 0;
  for (std::size_t i = 0; i < t.n_rows(); ++i) {
    const bool rk = t.at(i, "rk8pd_ok") > 0, bdf = t.at(i, "msbdf_ok") > 0;
    if (rk) {
      ++both;
      ASSERT_TRUE(bdf) << "point " << i;
      EXPECT_LT(t.at(i, "difference"), 1e-7) << "point " << i;
    }
    if (!bdf) {
      EXPECT_GE(t.at(i, "limit_t"), 0.0) << "point " << i << ": msbdf did not finish and it is not a limit point";
      continue;
    }
    if (!rk && t.at(i, "q_over_p_end") < 10 * mp.eta_fade) {
      ++vertex;
      EXPECT_LT(t.at(i, "msbdf_steps"), 2000) << "point " << i;
      LoadPath path = strain_increment_path(grid.stress0, grid.ocr, grid.points[i].deps);
      path.initial_internal = grid.h0;
      ReferenceOptions a, b;
      a.stepper = ReferenceStepper::msbdf;
      b.stepper = ReferenceStepper::bsimp;
      const ReferenceSolution ra = solve_reference(*rates, path, {1.0}, a);
      const ReferenceSolution rb = solve_reference(*rates, path, {1.0}, b);
      ASSERT_TRUE(ra.ok && rb.ok) << ra.message << " / " << rb.message;
      EXPECT_LT((ra.points.back().stress - rb.points.back().stress).norm(), 1e-6 * ra.points.back().stress.norm());
    }
  }
  EXPECT_GT(vertex, 0) << "no increment ends at the vertex: the test lost its subject";
  EXPECT_GT(both, 0);
}

// 10. Explicit substepping at the vertex with a stiff tip fade (session 6,
//     docs/accuracy.md "Why the fade cost rises at small eta_fade"): one call
//     from the NC isotropic state at p = 50 kPa with d eps_v = 1e-3 and
//     eps_1 - eps_3 = 1e-3 (fade-cost case iso_1e-3_dev_1e-3), STOL 1e-4, the
//     consistent tangent not asked for, eta_fade 1e-6, 1e-5 and 3e-5:
//     - at most 40 substeps (measured 10 at each; before the drift correction
//       took the fade's deviatoric relaxation with the W-factor, 11055 / 8698 /
//       91 substeps; a2692b0's core 10861 / 82 / 83): the correction no longer
//       flips the deviator through the vertex;
//     - the stress within STOL (1e-4 relative) of msbdf at 1e-11 with the same
//       eta_fade (measured 2.7e-7 / 1.4e-6 / 4.0e-6);
//     - and it ends at the vertex, as the reference: q/p below 10 eta_fade
//       (the reference ~0.3 eta_fade; the chattering solution of the old code
//       sat at 13-72 eta_fade).
TEST(AccuracyConclusions, ExplicitSubsteppingAtTheVertexWithAStiffTipFadeStaysCheap) {
  const PaperModel& pm = paper_micro();
  for (const double fade : {1e-6, 1e-5, 3e-5}) {
    ParameterSet ps = pm.model->parameters();
    for (const auto& [k, v] : pm.spec.parameters) ps[k] = v;
    ps["eta_fade"] = fade;
    const auto model = make_model("microstructural", ps);
    MicrostructuralParameters mp = microstructural_rate_parameters(ps);
    const auto rates = make_microstructural_rates(mp);
    InitialConditions ic;
    ic.stress = iso(50e3);
    const StateVector st = model->initial_state(ic);
    Vector6 de = Vector6::Zero();
    de[0] = -0.5e-3 + 0.5e-3;  // lateral: d eps_v / 2 less compressed by (eps_1 - eps_3) / 2
    de[1] = -0.5e-3 - 0.5e-3;  // axial
    IntegrationOptions io;
    io.integrator = IntegratorKind::explicit_substepping;
    io.substep_tolerance = 1e-4;
    io.max_substeps = 1000000;
    io.tangent = TangentRequest::none;
    const Result r = model->integrate(ic.stress, st, de, io);
    ASSERT_TRUE(is_success(r.status)) << "eta_fade " << fade;
    EXPECT_LE(r.iterations, 40) << "eta_fade " << fade;
    LoadPath path = strain_increment_path(ic.stress, 1.0, de);
    path.initial_internal = rates->internal_from_state(model->state_table(), st);
    ReferenceOptions ro;
    ro.stepper = ReferenceStepper::msbdf;
    const ReferenceSolution ref = solve_reference(*rates, path, {1.0}, ro);
    ASSERT_TRUE(ref.ok) << ref.message;
    const Vector6& sr = ref.points.back().stress;
    EXPECT_LT((r.stress - sr).norm(), 1e-4 * sr.norm()) << "eta_fade " << fade;
    EXPECT_LT(rates->deviator(r.stress) / rates->mean_stress(r.stress), 10 * fade) << "eta_fade " << fade;
    EXPECT_LT(rates->deviator(sr) / rates->mean_stress(sr), fade) << "eta_fade " << fade << ": the reference left the fade";
  }
}
