// Robustness of every model and integrator.
//  * Fuzz: random strain increments (magnitudes 1e-14 .. 1e2, NaN, inf,
//    tension) from states on the surface, overconsolidated, near the tip,
//    near p = 0 and in tension. Expected: never a throw, never a non-finite
//    number in stress, state or tangent; every non-success has
//    suggested_step_ratio < 1 and returns stress_n unchanged.
//  * No heap allocation inside integrate() (global operator new counted: 0).
//  * Parameters outside their bounds are rejected with a message naming the
//    parameter.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <stdexcept>

#include "common.hpp"

long allocation_count();  // allocation_counter.cpp

using namespace microplast;
using namespace microplast::testing;

namespace {

bool finite_state(const StateVector& s) {
  for (double v : s)
    if (!std::isfinite(v)) return false;
  return true;
}

}  // namespace

// The explicit integrator's substep budget in the fuzz. Under ASan/UBSan
// (./test.sh's Debug stage) the huge increments that exhaust 20000 substeps
// cost ~250 s; there the budget is 2000: the same code paths (the budget
// is then reached sooner, failing with max_iterations as it does at 20000),
// the same calls and checks. Release keeps 20000.
#if defined(__SANITIZE_ADDRESS__)
constexpr int fuzz_max_substeps = 2000;
#else
constexpr int fuzz_max_substeps = 20000;
#endif

TEST(Robustness, FuzzedIncrementsNeverGiveNaNAndEveryFailureAsksForASmallerStep) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(-1, 1), expo(-14, 2);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  int failures = 0, calls = 0;
  for (const Case& c : all_cases()) {
    const auto m = make_model(c.model, c.parameters);
    for (int trial = 0; trial < 60; ++trial) {
      // start state
      InitialConditions ic;
      const int kind = trial % 6;
      const double p0 = kind == 3 ? 20.0 : 100e3;
      ic.stress = isotropic(p0);
      ic.overconsolidation_ratio = kind == 1 ? 3.0 : 1.0;
      StateVector st = m->initial_state(ic);
      Vector6 s = ic.stress;
      if (kind == 2) s(0) -= 1e3;                           // near the tip
      if (kind == 4) s << 5e3, -1e3, 2e3, 1e3, 0, 0;        // tension
      if (kind == 5) s << -150e3, -60e3, -90e3, 2e4, 1e3, -1e3;  // sheared, outside or inside
      // increment
      Vector6 de;
      const double mag = std::pow(10.0, expo(rng));
      for (int i = 0; i < 6; ++i) de(i) = mag * u(rng);
      if (trial % 17 == 0) de(trial % 6) = nan;
      if (trial % 19 == 0) de(trial % 6) = inf;
      if (trial % 23 == 0) de.setZero();
      // variant 3: implicit with the step error control (tolerance 1e-3)
      for (int variant = 0; variant < 4; ++variant) {
        const IntegratorKind k = variant == 3 ? IntegratorKind::implicit_backward_euler : IntegratorKind(variant);
        IntegrationOptions o;
        o.integrator = k;
        o.max_substeps = fuzz_max_substeps;
        if (variant == 3) o.step_error_tolerance = 1e-3;
        Result r;
        EXPECT_NO_THROW(r = m->integrate(s, st, de, o));
        ++calls;
        ASSERT_TRUE(r.stress.allFinite()) << c.label << " " << to_string(k);
        ASSERT_TRUE(finite_state(r.state)) << c.label << " " << to_string(k);
        ASSERT_TRUE(r.tangent.allFinite()) << c.label << " " << to_string(k);
        ASSERT_TRUE(std::isfinite(r.suggested_step_ratio));
        if (!is_success(r.status)) {
          ++failures;
          EXPECT_LT(r.suggested_step_ratio, 1.0) << c.label << " " << to_string(r.status);
          EXPECT_EQ(r.stress, s) << c.label;
        }
        if (r.status == Status::converged_unreliable) {
          EXPECT_LT(r.suggested_step_ratio, 1.0);
        }
      }
    }
  }
  // Non-finite increments alone make failures: the fuzz must have produced some.
  EXPECT_GT(failures, 0);
  RecordProperty("calls", calls);
  RecordProperty("failures", failures);
}

TEST(Robustness, NonFiniteInputIsReportedAsSuch) {
  const auto m = make_model("modified_cam_clay", cam_clay_parameters(0));
  InitialConditions ic;
  ic.stress = isotropic(100e3);
  const StateVector st = m->initial_state(ic);
  Vector6 de = Vector6::Zero();
  de(2) = std::numeric_limits<double>::quiet_NaN();
  const Result r = m->integrate(ic.stress, st, de, IntegrationOptions{});
  EXPECT_EQ(r.status, Status::non_finite_input);
  EXPECT_LT(r.suggested_step_ratio, 1.0);
  EXPECT_EQ(r.stress, ic.stress);
}

TEST(Robustness, IntegrateDoesNotAllocate) {
  for (const Case& c : all_cases()) {
    const auto m = make_model(c.model, c.parameters);
    InitialConditions ic;
    ic.stress = isotropic(100e3);
    const StateVector st = m->initial_state(ic);
    Vector6 de;
    de << -2e-3, 1e-3, 0, 5e-4, 0, 0;
    for (int variant = 0; variant < 4; ++variant) {  // 3: implicit with the step error control
      const IntegratorKind k = variant == 3 ? IntegratorKind::implicit_backward_euler : IntegratorKind(variant);
      IntegrationOptions o;
      o.integrator = k;
      if (variant == 3) o.step_error_tolerance = 1e-3;
      const long before = allocation_count();
      double sink = 0;
      for (int i = 0; i < 10; ++i) sink += m->integrate(ic.stress, st, de * (1 + 0.1 * i), o).stress(0);
      EXPECT_EQ(allocation_count() - before, 0) << c.label << " " << to_string(k);
      EXPECT_TRUE(std::isfinite(sink));
    }
  }
}

namespace {
void expect_rejected(const std::string& model, ParameterSet p, const std::string& name) {
  try {
    make_model(model, p);
    ADD_FAILURE() << "accepted " << name;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'" + name + "'"), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(Parameters, OutOfBoundsMissingOrUnknownParametersAreRejectedByName) {
  auto p = micro_parameters(1, 0);
  p["kappa"] = 20;  // (0, 10]
  expect_rejected("microstructural", p, "kappa");
  p = micro_parameters(1, 0);
  p["nu"] = 0.5;  // [0, 0.5)
  expect_rejected("microstructural", p, "nu");
  p = micro_parameters(1, 0);
  p["flow_rule"] = 0.5;  // integer code
  expect_rejected("microstructural", p, "flow_rule");
  p = micro_parameters(1, 0);
  p["phi_cs_deg"] = 60;  // (0, 60)
  expect_rejected("microstructural", p, "phi_cs_deg");
  p = micro_parameters(1, 0);
  p.erase("beta");
  expect_rejected("microstructural", p, "beta");
  p = micro_parameters(1, 0);
  p["betta"] = 1;
  expect_rejected("microstructural", p, "betta");
  auto c = cam_clay_parameters(1);
  c["kappa"] = 0.2;  // must be < lambda = 0.1
  expect_rejected("modified_cam_clay", c, "kappa");
  c = cam_clay_parameters(1);
  c["M"] = std::numeric_limits<double>::quiet_NaN();
  expect_rejected("original_cam_clay", c, "M");
  EXPECT_THROW(make_model("drucker_prager", {}), std::invalid_argument);
  // defaults: p_min = 1 Pa, invariants = plane_2d, flow_rule = stress_dilatancy
  p = micro_parameters(1, 0);
  p.erase("p_min");
  p.erase("flow_rule");
  p.erase("invariants");
  const auto m = make_model("microstructural", p);
  EXPECT_EQ(m->parameters().at("p_min"), 1.0);
  EXPECT_EQ(m->parameters().at("flow_rule"), 1.0);
  EXPECT_EQ(m->parameters().at("invariants"), 0.0);
}

// Forward Euler has no error control, but it must not fail silently
// (issue 7: the failure maps found |f| up to 27 reported as converged), and
// since session 7 it corrects its drift (return_mapping.hpp, correct_drift)
// so that the next call starts on the surface. Its error indicator is the
// step's own drift before the correction, |f| / (|df/dsigma| p), or the
// stress the tip fade's W-step changed over p, whichever is larger; above
// 1e-2 the step is flagged. Expected, for every model, from the tip
// (isotropic 100 kPa, on the surface) with increments of 1e-6, 1e-4, 1e-2:
//  * every successful plastic step ends on the updated surface:
//    |f(sigma, p_x)| <= 1e-10 (the default yield tolerance, the correction's
//    target; measured <= 3.2e-11);
//  * a step reported converged is within 3e-2 in |sigma| of explicit
//    substepping at STOL 1e-8 (a one-step method's error is about its
//    indicator: 1e-2, 3x for the first-order distance against the error);
//    a flagged step has 0.1 <= ratio < 1;
//  * a 1 % strain step from the tip is flagged or fails safely for the
//    microstructural cases, never reported converged (uncorrected |f|
//    22-24; with the W-step, micro-dilatancy/3d drifts by less than 1e-2,
//    but its error is 0.21: the W-step term flags it).
// Without the correction the first expectation fails (uncorrected |f| 1e-4
// .. 24); with the drift alone as indicator the second and third do.
TEST(Robustness, ForwardEulerCorrectsItsDriftAndFlagsLargeDrift) {
  int flagged = 0, converged_plastic = 0;
  for (const Case& c : all_cases()) {
    if (c.model == std::string("linear_elastic")) continue;
    const auto m = make_model(c.model, c.parameters);
    InitialConditions ic;
    ic.stress = isotropic(100e3);
    const StateVector st = m->initial_state(ic);
    for (double mag : {1e-6, 1e-4, 1e-2}) {
      Vector6 de;
      de << -mag, 0.5 * mag, 0.2 * mag, 0, 0, 0;
      IntegrationOptions o;
      o.integrator = IntegratorKind::forward_euler;
      const Result r = m->integrate(ic.stress, st, de, o);
      if (!is_success(r.status)) {  // fails safely: start state, smaller step
        EXPECT_EQ(r.stress, ic.stress) << c.label << " " << mag;
        EXPECT_LT(r.suggested_step_ratio, 1.0) << c.label << " " << mag;
        EXPECT_EQ(mag, 1e-2) << c.label << ": only the 1 % step may fail";
        continue;
      }
      if (!r.plastic) continue;
      EXPECT_LE(std::abs(m->yield_value(r.stress, r.state)), 1e-10) << c.label << " " << mag;
      if (r.status == Status::converged) {
        ++converged_plastic;
        IntegrationOptions x;
        x.integrator = IntegratorKind::explicit_substepping;
        x.substep_tolerance = 1e-8;
        const Result ref = m->integrate(ic.stress, st, de, x);
        ASSERT_TRUE(is_success(ref.status)) << c.label << " " << mag;
        EXPECT_LT((r.stress - ref.stress).norm() / ref.stress.norm(), 3e-2) << c.label << " " << mag;
        if (c.model == std::string("microstructural")) {
          EXPECT_NE(mag, 1e-2) << c.label << ": 1 % step not flagged";
        }
      } else {
        ++flagged;
        EXPECT_EQ(r.status, Status::converged_unreliable) << c.label << " " << mag;
        EXPECT_LT(r.suggested_step_ratio, 1.0);
        EXPECT_GE(r.suggested_step_ratio, 0.1);
      }
    }
  }
  // The 1 % steps from the tip drift far: some must have been flagged; the
  // 1e-6 steps drift by ~1e-12 p: those converge.
  EXPECT_GT(flagged, 0);
  EXPECT_GE(converged_plastic, 8) << "the 1e-6 steps of the 8 compositions";
}
