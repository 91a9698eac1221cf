// Derivatives of every yield function, plastic potential and invariant
// against central finite differences.
// Expected: |analytic - FD| <= 1e-6 * (|analytic| + scale) (FD step 1e-6
// relative, truncation error O(h^2) ~ 1e-12, rounding ~ 1e-10 / h = 1e-4 of
// the value's scale at worst; 1e-6 leaves two decades on both sides).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>
#include <functional>

#include "microplast/flow/flow_rule.hpp"
#include "microplast/flow/stress_dilatancy.hpp"
#include "microplast/tensor/mandel.hpp"
#include "microplast/yield/microstructural.hpp"
#include "microplast/yield/modified_cam_clay.hpp"
#include "microplast/yield/original_cam_clay.hpp"

using namespace microplast;

namespace {

constexpr double rel_tol = 1e-6;

// (p, q, p_x) sample points: well inside, near the tip, near p = 0, on the dilatant side.
const Eigen::Vector3d samples[] = {
    {60e3, 30e3, 100e3}, {99e3, 2e3, 100e3}, {2e3, 5e3, 100e3}, {30e3, 45e3, 100e3}, {80e3, 50e3, 100e3}};

template <class Y>
void check_yield(const Y& y, const char* name) {
  for (const auto& x : samples) {
    const yield::Derivatives d = yield::evaluate(y, x(0), x(1), x(2));
    for (int i = 0; i < 3; ++i) {
      const double h = 1e-6 * x(i);
      Eigen::Vector3d xp = x, xm = x;
      xp(i) += h;
      xm(i) -= h;
      const yield::Derivatives dp = yield::evaluate(y, xp(0), xp(1), xp(2));
      const yield::Derivatives dm = yield::evaluate(y, xm(0), xm(1), xm(2));
      const double g_fd = (dp.value - dm.value) / (2 * h);
      const double gscale = d.gradient.cwiseAbs().maxCoeff();
      EXPECT_NEAR(d.gradient(i), g_fd, rel_tol * (std::abs(g_fd) + gscale)) << name << " gradient " << i;
      for (int j = 0; j < 3; ++j) {
        const double h_fd = (dp.gradient(j) - dm.gradient(j)) / (2 * h);
        const double hscale = d.hessian.cwiseAbs().maxCoeff();
        EXPECT_NEAR(d.hessian(j, i), h_fd, rel_tol * (std::abs(h_fd) + hscale)) << name << " hessian " << j << i;
      }
    }
    EXPECT_NEAR((d.hessian - d.hessian.transpose()).norm(), 0.0, 1e-12 * d.hessian.norm()) << name;
  }
}

}  // namespace

TEST(YieldDerivatives, ModifiedCamClayGradientAndHessianMatchFiniteDifferences) {
  check_yield(yield::ModifiedCamClay{0.856}, "MCC");
}
TEST(YieldDerivatives, OriginalCamClayGradientAndHessianMatchFiniteDifferences) {
  check_yield(yield::OriginalCamClay{0.856}, "OCC");
}
TEST(YieldDerivatives, SmoothEq10GradientAndHessianMatchFiniteDifferences) {
  check_yield(yield::MicrostructuralSmooth{0.813, 0.6}, "eq10 smooth");
  check_yield(yield::MicrostructuralSmooth{0.5, 1.0}, "eq10 smooth n=1");
}
TEST(YieldDerivatives, WrittenEq10GradientAndHessianMatchFiniteDifferencesInsideItsDomain) {
  check_yield(yield::MicrostructuralAsWritten{0.813, 0.6}, "eq10 written");  // all samples have p < p_x
}

// The smooth form has the same zero set as eq. (10): points of the written
// surface q = kappa p (p_x/p - 1)^n give g = 0 to rounding (1e-12), and the
// signs agree off the surface.
TEST(YieldDerivatives, SmoothEq10HasTheZeroSetOfTheWrittenForm) {
  const double kappa = 0.813, n = 0.6, px = 100e3;
  const yield::MicrostructuralSmooth smooth{kappa, n};
  const yield::MicrostructuralAsWritten written{kappa, n};
  for (int i = 1; i < 100; ++i) {
    const double p = px * i / 100.0;
    const double q = kappa * p * std::pow(px / p - 1, n);
    EXPECT_NEAR(yield::evaluate(smooth, p, q, px).value, 0.0, 1e-12) << p;
    EXPECT_NEAR(yield::evaluate(written, p, q, px).value, 0.0, 1e-12) << p;
    for (double s : {0.9, 1.1}) {
      const double gs = yield::evaluate(smooth, p, s * q, px).value;
      const double gw = yield::evaluate(written, p, s * q, px).value;
      EXPECT_EQ(gs > 0, gw > 0) << p << " " << s;
    }
  }
  // Beyond the tip (p > p_x) the smooth form is defined and positive (outside).
  EXPECT_GT(yield::evaluate(smooth, 1.2 * px, 0.0, px).value, 0.0);
  // Finite gradient (1, 0, -1)/p_x at the tip, where eq. (10) as written has an infinite one.
  const yield::Derivatives tip = yield::evaluate(smooth, px, 0.0, px);
  EXPECT_NEAR(tip.gradient(0) * px, 1.0, 1e-12);
  EXPECT_NEAR(tip.gradient(1) * px, 0.0, 1e-12);
  EXPECT_NEAR(tip.gradient(2) * px, -1.0, 1e-12);
  // Near p -> 0 the surface closes on the origin (q_surface = kappa p^(1-n) p_x^n -> 0,
  // 51 Pa at p = 1e-3 Pa): q = 1 kPa there is outside, finite value, no NaN.
  const double g0 = yield::evaluate(smooth, 1e-3, 1e3, px).value;
  EXPECT_TRUE(std::isfinite(g0));
  EXPECT_GT(g0, 0.0);
}

// Stress-dilatancy direction: m_p/m_q = 2 D(phi) (plane_2d), 1.5 D(phi) (3d),
// D = sin phi - 2 cos phi tan(phi - phi_cs); derivatives against FD
// (relative 1e-6, plus the FD rounding floor 1e-14/h: m_q = 1 - O(1e-12) far
// from the tip has a derivative ~1e-17 that FD cannot see). Samples include
// the tip limit form, q = 0.5, 1 and 3 eta_fade p, for the default fade and
// the ends of the study in docs/models/stress_dilatancy.md (1e-6, 3e-2).
TEST(FlowDerivatives, StressDilatancyDirectionAndDerivativeMatchFiniteDifferences) {
  for (double fade : {flow::StressDilatancy::default_eta_fade, 1e-6, 3e-2})
  for (InvariantSet set : {InvariantSet::plane_2d, InvariantSet::three_d}) {
    std::vector<Eigen::Vector3d> points(std::begin(samples), std::end(samples));
    for (double k : {0.5, 1.0, 3.0}) points.push_back({50e3, k * fade * 50e3, 100e3});
    const flow::StressDilatancy sd{10.0 * 3.14159265358979 / 180, set, fade};
    for (const auto& x : points) {
      const flow::Direction d = sd.direction(x(0), x(1));
      for (int i = 0; i < 2; ++i) {
        const double h = 1e-6 * x(i);
        Eigen::Vector3d xp = x, xm = x;
        xp(i) += h;
        xm(i) -= h;
        const Eigen::Vector2d fd = (sd.direction(xp(0), xp(1)).m - sd.direction(xm(0), xm(1)).m) / (2 * h);
        for (int k = 0; k < 2; ++k)
          EXPECT_NEAR(d.dm(k, i), fd(k), rel_tol * (std::abs(fd(k)) + d.dm.cwiseAbs().maxCoeff()) + 1e-14 / h)
              << "fade " << fade << " p " << x(0) << " q " << x(1) << " component " << k << " wrt " << i;
      }
    }
  }
}

// At phi = phi_cs the mobilized-plane dilatancy vanishes, so D = sin(phi_cs)
// (eq. 5: d eps_v = (d eps_1 - d eps_3) sin phi when d eps_N = 0), to 1e-14.
TEST(FlowDerivatives, MobilizedPlaneDilatancyVanishesAtPhiCs) {
  const double phi_cs = 10.0 * 3.14159265358979 / 180;
  const flow::StressDilatancy sd{phi_cs, InvariantSet::plane_2d};
  const double p = 50e3, q = 2 * p * std::sin(phi_cs);
  EXPECT_NEAR(sd.direction(p, q).m(0), 2 * std::sin(phi_cs), 1e-14);
}

// Invariants: dp, dq and d2q against FD of the invariant functions, both sets.
TEST(Invariants, FirstAndSecondDerivativesMatchFiniteDifferences) {
  Vector6 s;
  s << 120e3, 70e3, 90e3, 15e3, -8e3, 4e3;
  for (InvariantSet set : {InvariantSet::plane_2d, InvariantSet::three_d}) {
    const tensor::Invariants inv = tensor::invariants(s, set);
    const Matrix6 Hq = tensor::q_hessian(inv, set);
    for (int i = 0; i < 6; ++i) {
      const double h = 1.0;
      Vector6 sp = s, sm = s;
      sp(i) += h;
      sm(i) -= h;
      const tensor::Invariants ip = tensor::invariants(sp, set), im = tensor::invariants(sm, set);
      EXPECT_NEAR(inv.dp(i), (ip.p - im.p) / (2 * h), 1e-9);
      EXPECT_NEAR(inv.dq(i), (ip.q - im.q) / (2 * h), 1e-7);
      const Vector6 col = (ip.dq - im.dq) / (2 * h);
      for (int k = 0; k < 6; ++k) EXPECT_NEAR(Hq(k, i), col(k), 1e-6 * Hq.cwiseAbs().maxCoeff());
    }
  }
  // The paper's 2D invariants of principal stresses (s1, s3) = (150, 50) kPa: p = 100 kPa, q = 100 kPa.
  Vector6 pr;
  pr << 150e3, 50e3, 77e3, 0, 0, 0;
  const tensor::Invariants i2 = tensor::invariants(pr, InvariantSet::plane_2d);
  EXPECT_NEAR(i2.p, 100e3, 1e-9);
  EXPECT_NEAR(i2.q, 100e3, 1e-9);
  // 3d: p = tr/3, q = sqrt(3 J2) for a triaxial state (s1, s3, s3) -> q = s1 - s3.
  pr << 150e3, 50e3, 50e3, 0, 0, 0;
  const tensor::Invariants i3 = tensor::invariants(pr, InvariantSet::three_d);
  EXPECT_NEAR(i3.p, 250e3 / 3, 1e-9);
  EXPECT_NEAR(i3.q, 100e3, 1e-9);
}
