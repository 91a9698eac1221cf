// Integrated results against a reference solution of the rate equations.
//
// The rate equations (continuum elastoplasticity, strain-controlled path
// d eps/dt constant) are written here independently of the library's
// integrators, in full stress space, and solved with GSL's rk8pd with
// relative tolerance 1e-12:
//   dsig = D(sig, e) (deps - dlambda b),  dlambda = a.D deps / (a.D b - df/dp_x dp_x/dlambda),
//   de = -(1 + e) tr(deps).
// Expected:
//  * explicit substepping (STOL 1e-8, 10 increments) within 1e-5 (relative stress error);
//  * implicit backward Euler converges at first order (frozen moduli and
//    void ratio over a step): error(1000 steps) < 2e-3 and
//    error(200)/error(1000) in [3, 7] (ideal 5).
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <functional>

#include "common.hpp"

using namespace microplast;
using namespace microplast::testing;

namespace {

using Rhs = std::function<void(const double* y, double* dydt)>;

int gsl_rhs(double, const double y[], double dydt[], void* params) {
  (*static_cast<Rhs*>(params))(y, dydt);
  return GSL_SUCCESS;
}

/// Integrates dy/dt = rhs(y) from t = 0 to 1.
void solve(Rhs rhs, double* y, int dim) {
  gsl_odeiv2_system sys{gsl_rhs, nullptr, static_cast<size_t>(dim), &rhs};
  gsl_odeiv2_driver* d = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-4, 1e-9, 1e-12);
  double t = 0;
  const int status = gsl_odeiv2_driver_apply(d, &t, 1.0, y);
  gsl_odeiv2_driver_free(d);
  ASSERT_EQ(status, GSL_SUCCESS);
}

Eigen::Matrix<double, 6, 6> stiffness(double K, double G) {
  Eigen::Matrix<double, 6, 6> D = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) D(i, j) = K - 2 * G / 3 + (i == j ? 2 * G : 0);
  for (int i = 3; i < 6; ++i) D(i, i) = 2 * G;
  return D;
}

/// Runs a model along the path with `steps` equal increments.
Vector6 run(const Model& m, Vector6 s, StateVector st, const Vector6& total, int steps, IntegratorKind kind) {
  IntegrationOptions o;
  o.integrator = kind;
  o.substep_tolerance = 1e-8;
  for (int k = 0; k < steps; ++k) {
    const Result r = m.integrate(s, st, total / steps, o);
    EXPECT_TRUE(is_success(r.status)) << to_string(r.status);
    s = r.stress;
    st = r.state;
  }
  return s;
}

double rel(const Vector6& a, const Vector6& b) { return (a - b).norm() / b.norm(); }

std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}

}  // namespace

// Modified Cam-clay, 3d invariants, normally consolidated start p0 = 100 kPa, e0 = 0.8.
TEST(ReferenceSolution, ModifiedCamClayMatchesGslSolutionOfTheRateEquations) {
  const double lambda = 0.1, kappa = 0.02, M = 0.856, nu = 0.3, p0 = 100e3, e0 = 0.8;
  Vector6 total;  // tension positive
  total << -2e-2, 0.6e-2, 0.2e-2, 0.5e-2, 0, 0;
  const Vector6 rate_c = -total;  // compression positive, per unit t
  // y = [sig_c (6), p_x, e]
  double y[8] = {p0, p0, p0, 0, 0, 0, p0, e0};
  Rhs rhs = [&](const double* yy, double* dy) {
    Eigen::Map<const Vector6> sc(yy);
    const double px = yy[6], e = yy[7];
    const double p = (sc(0) + sc(1) + sc(2)) / 3;
    Vector6 s = sc;
    s.head<3>().array() -= p;
    const double K = (1 + e) * p / kappa, G = 1.5 * K * (1 - 2 * nu) / (1 + nu);
    const Matrix6 D = stiffness(K, G);
    Vector6 a = 3 * s;  // df/dsig for f = q^2 + M^2 p (p - p_x)
    a.head<3>().array() += M * M * (2 * p - px) / 3;
    const double trace_a = M * M * (2 * p - px);
    const double H = (1 + e) * px / (lambda - kappa);  // dp_x / d eps_v^p
    const double dl = a.dot(D * rate_c) / (a.dot(D * a) + M * M * p * H * trace_a);
    const Vector6 ds = D * (rate_c - std::max(dl, 0.0) * a);
    for (int i = 0; i < 6; ++i) dy[i] = ds(i);
    dy[6] = H * std::max(dl, 0.0) * trace_a;
    dy[7] = -(1 + e) * rate_c.head<3>().sum();
  };
  solve(rhs, y, 8);
  const Vector6 ref = -Eigen::Map<const Vector6>(y);

  const auto m = make_model("modified_cam_clay", cam_clay_parameters(1));
  InitialConditions ic;
  ic.stress = isotropic(p0);
  ic.void_ratio = e0;
  const StateVector st = m->initial_state(ic);
  const double err_explicit = rel(run(*m, ic.stress, st, total, 10, IntegratorKind::explicit_substepping), ref);
  const double err200 = rel(run(*m, ic.stress, st, total, 200, IntegratorKind::implicit_backward_euler), ref);
  const double err1000 = rel(run(*m, ic.stress, st, total, 1000, IntegratorKind::implicit_backward_euler), ref);
  EXPECT_LT(err_explicit, 1e-5);
  EXPECT_LT(err1000, 2e-3);
  EXPECT_GT(err200 / err1000, 3.0);
  EXPECT_LT(err200 / err1000, 7.0);
  RecordProperty("explicit", sci(err_explicit));
  RecordProperty("implicit200", sci(err200));
  RecordProperty("implicit1000", sci(err1000));
}

// Microstructural model, plane_2d invariants, stress-dilatancy flow; eq. (10)
// as written (valid away from the tip), plane-strain shearing from a state on
// the surface at p = 100 kPa, p_x = 120 kPa.
TEST(ReferenceSolution, MicrostructuralStressDilatancyMatchesGslSolutionOfTheRateEquations) {
  const auto P = micro_parameters(1, 0);
  const double kappa = P.at("kappa"), n = P.at("n"), beta = P.at("beta"), h_N = P.at("h_N");
  const double K_ref = P.at("K_ref"), p_ref = P.at("p_ref"), m_K = P.at("m_K"), nu = P.at("nu");
  const double phi_cs = P.at("phi_cs_deg") * M_PI / 180;
  const double p0 = 100e3, px0 = 120e3;
  const double q0 = kappa * p0 * std::pow(px0 / p0 - 1, n);
  Vector6 total;
  total << -1e-2, 0.7e-2, 0, 0, 0, 0;  // plane strain, axial compression along 1
  const Vector6 rate_c = -total;
  double y[7] = {p0 + q0 / 2, p0 - q0 / 2, p0, 0, 0, 0, px0};
  Rhs rhs = [&](const double* yy, double* dy) {
    Eigen::Map<const Vector6> sc(yy);
    const double px = yy[6];
    const double p = 0.5 * (sc(0) + sc(1));
    const double q = std::sqrt((sc(0) - sc(1)) * (sc(0) - sc(1)) + 2 * sc(3) * sc(3));
    Vector6 dp, dq;
    dp << 0.5, 0.5, 0, 0, 0, 0;
    dq << (sc(0) - sc(1)) / q, -(sc(0) - sc(1)) / q, 0, 2 * sc(3) / q, 0, 0;
    const double K = K_ref * std::pow(p / p_ref, m_K), G = 1.5 * K * (1 - 2 * nu) / (1 + nu);
    const Matrix6 D = stiffness(K, G);
    const double u = px / p - 1;
    const double f_p = -q / (p * p) + kappa * n * std::pow(u, n - 1) * px / (p * p);
    const double f_q = 1 / p, f_x = -kappa * n * std::pow(u, n - 1) / p;
    const double sin_phi = q / (2 * p), phi = std::asin(sin_phi);
    const double Dr = std::sin(phi) - 2 * std::cos(phi) * std::tan(phi - phi_cs);  // eq. (5) with (2), (3), (6)
    const Vector6 a = f_p * dp + f_q * dq, b = 2 * Dr * dp + dq;
    const double H = h_N / beta * px;  // dp_x / d eps_v^p
    const double dl = a.dot(D * rate_c) / (a.dot(D * b) - f_x * H * 2 * Dr);
    const Vector6 ds = D * (rate_c - std::max(dl, 0.0) * b);
    for (int i = 0; i < 6; ++i) dy[i] = ds(i);
    dy[6] = H * std::max(dl, 0.0) * 2 * Dr;
  };
  solve(rhs, y, 7);
  const Vector6 ref = -Eigen::Map<const Vector6>(y);

  const auto m = make_model("microstructural", P);
  InitialConditions ic;
  ic.stress << -(p0 + q0 / 2), -(p0 - q0 / 2), -p0, 0, 0, 0;
  ic.overconsolidation_ratio = px0 / p0;
  const StateVector st = m->initial_state(ic);
  ASSERT_NEAR(m->yield_value(ic.stress, st), 0.0, 1e-12);
  const double err_explicit = rel(run(*m, ic.stress, st, total, 10, IntegratorKind::explicit_substepping), ref);
  const double err200 = rel(run(*m, ic.stress, st, total, 200, IntegratorKind::implicit_backward_euler), ref);
  const double err1000 = rel(run(*m, ic.stress, st, total, 1000, IntegratorKind::implicit_backward_euler), ref);
  EXPECT_LT(err_explicit, 1e-5);
  EXPECT_LT(err1000, 2e-3);
  EXPECT_GT(err200 / err1000, 3.0);
  EXPECT_LT(err200 / err1000, 7.0);
  RecordProperty("explicit", sci(err_explicit));
  RecordProperty("implicit200", sci(err200));
  RecordProperty("implicit1000", sci(err1000));
}
