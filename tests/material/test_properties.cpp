// Property tests on random admissible states (STYLE.md practice 7).
// Expected:
//  * objectivity: integrating R sigma R^T with R deps R^T gives R sigma_new R^T
//    (3d invariants: any rotation; plane_2d: rotations about axis 3), with the
//    same state; relative 1e-9 (local tolerance 1e-10 scaled by p_x);
//  * yield value invariant under those rotations (1e-12);
//  * |f| <= 1e-10 after every converged (reliable) implicit return from random
//    states and increments;
//  * the continuum tangent (explicit integrator) of associated flow has major
//    symmetry (1e-10 relative); the stress-dilatancy one does not (> 1e-3).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "common.hpp"

using namespace microplast;
using namespace microplast::testing;

namespace {

constexpr double s2 = 1.41421356237309504880;

Eigen::Matrix3d to_tensor(const Vector6& v) {
  Eigen::Matrix3d t;
  t << v(0), v(3) / s2, v(4) / s2, v(3) / s2, v(1), v(5) / s2, v(4) / s2, v(5) / s2, v(2);
  return t;
}
Vector6 to_mandel(const Eigen::Matrix3d& t) {
  Vector6 v;
  v << t(0, 0), t(1, 1), t(2, 2), s2 * t(0, 1), s2 * t(0, 2), s2 * t(1, 2);
  return v;
}
Vector6 rotate(const Eigen::Matrix3d& R, const Vector6& v) { return to_mandel(R * to_tensor(v) * R.transpose()); }

}  // namespace

TEST(Properties, IntegrationIsObjectiveAndYieldValueRotationInvariant) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  int plastic = 0;
  for (const Case& c : all_cases()) {
    const auto m = make_model(c.model, c.parameters);
    const bool three_d = c.parameters.at("invariants") == 1;
    for (int trial = 0; trial < 20; ++trial) {
      InitialConditions ic;
      ic.stress = isotropic(100e3);
      ic.overconsolidation_ratio = 1.0 + 0.05 * (u(rng) + 1);
      const StateVector st = m->initial_state(ic);
      Vector6 s = ic.stress, de;
      for (int i = 0; i < 6; ++i) {
        s(i) += 10e3 * u(rng) * (three_d || i == 0 || i == 1 || i == 3 || i == 2 ? 1 : 0);
        de(i) = 1e-3 * u(rng) * (three_d || i == 0 || i == 1 || i == 3 || i == 2 ? 1 : 0);
      }
      de.head<3>().array() -= 0.5e-3;  // mostly loading
      const Eigen::Matrix3d R =
          three_d ? Eigen::Matrix3d(Eigen::AngleAxisd(3 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()))
                  : Eigen::Matrix3d(Eigen::AngleAxisd(3 * u(rng), Eigen::Vector3d::UnitZ()));
      EXPECT_NEAR(m->yield_value(rotate(R, s), st), m->yield_value(s, st), 1e-12) << c.label;
      const Result a = m->integrate(s, st, de, IntegrationOptions{});
      const Result b = m->integrate(rotate(R, s), st, rotate(R, de), IntegrationOptions{});
      ASSERT_EQ(a.status, b.status) << c.label;
      if (!is_success(a.status)) continue;
      plastic += a.plastic;
      EXPECT_LT((rotate(R, a.stress) - b.stress).norm(), 1e-9 * a.stress.norm()) << c.label;
      for (std::size_t k = 0; k < m->state_table().size(); ++k)
        EXPECT_NEAR(a.state[k], b.state[k], 1e-9 * (std::abs(a.state[k]) + 1e-9)) << c.label << " state " << k;
    }
  }
  EXPECT_GT(plastic, 80) << "of 160 trials";
}

TEST(Properties, ConvergedReturnsFromRandomStatesAreOnTheSurface) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  int plastic = 0;
  for (const Case& c : all_cases()) {
    const auto m = make_model(c.model, c.parameters);
    for (int trial = 0; trial < 50; ++trial) {
      InitialConditions ic;
      ic.stress = isotropic(20e3 + 180e3 * (u(rng) + 1) / 2);
      ic.overconsolidation_ratio = 1.0 + 0.1 * (u(rng) + 1);
      const StateVector st = m->initial_state(ic);
      Vector6 de;
      const double mag = std::pow(10.0, -3.5 + u(rng));
      for (int i = 0; i < 6; ++i) de(i) = mag * u(rng);
      de.head<3>().array() -= mag / 2;  // mostly compressive: loading
      const Result r = m->integrate(ic.stress, st, de, IntegrationOptions{});
      if (r.status != Status::converged || !r.plastic) continue;
      ++plastic;
      EXPECT_LE(std::abs(m->yield_value(r.stress, r.state)), 1e-10) << c.label;
      EXPECT_GE(r.state[m->state_table().size() - 1] - st[m->state_table().size() - 1], -1e-15)
          << "eps_q_p does not decrease (dlambda >= 0)";
    }
  }
  EXPECT_GT(plastic, 200) << "of 400 random trials";
}

TEST(Properties, ContinuumTangentIsSymmetricExactlyForAssociatedFlow) {
  for (const Case& c : all_cases()) {
    const auto m = make_model(c.model, c.parameters);
    InitialConditions ic;
    ic.stress = isotropic(100e3);
    const StateVector st = m->initial_state(ic);
    Vector6 s = ic.stress;
    s(0) -= 5e3;
    s(1) += 2e3;
    // bring the point onto the surface with one implicit step, then take a small explicit one
    Vector6 de;
    de << -2e-4, 1e-4, 0.5e-4, 0, 0, 0;
    const Result r0 = m->integrate(s, st, de, IntegrationOptions{});
    ASSERT_TRUE(is_success(r0.status));
    IntegrationOptions o;
    o.integrator = IntegratorKind::explicit_substepping;
    o.tangent = TangentRequest::continuum;  // D_ep itself (consistent = differences of the update)
    const Result r = m->integrate(r0.stress, r0.state, de * 0.01, o);
    ASSERT_TRUE(r.plastic) << c.label;
    const double asym = (r.tangent - r.tangent.transpose()).norm() / r.tangent.norm();
    const bool associated = c.model != "microstructural" || c.parameters.at("flow_rule") == 0;
    if (associated) {
      EXPECT_LT(asym, 1e-10) << c.label;
    } else {
      EXPECT_GT(asym, 1e-3) << c.label;
    }
  }
}
