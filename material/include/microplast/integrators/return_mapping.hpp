#pragma once
// One set of integrators for any composition of elasticity, yield function,
// flow rule and hardening (docs/models/integrators.md has the derivations).
//
// A `Law` provides (all in compression-positive soil invariants):
//   InvariantSet invariants;  double p_min;
//   elasticity::Moduli moduli(double p, double void_ratio) const;
//   yield::Derivatives yield(double p, double q, double p_x) const;        // dimensionless f
//   flow::Direction flow(double p, double q, double p_x, const yield::Derivatives&) const;
//   double p_x(const StateVector&) const;
//   double void_ratio(const StateVector&) const;
//   double hardening_modulus(double void_ratio) const;  // H = d ln p_x / d eps_v^p
//   bool admissible(const StateVector&) const;
//   void write_state(const StateVector& s_n, double p_x, double d_eps_v_p, double d_eps_q_p,
//                    double void_ratio, StateVector& out) const;
//
// IMPLICIT BACKWARD EULER (closest-point projection in (p, q)). The elastic
// moduli K, G are frozen at the start of the step (p_n, e_n). With isotropic
// elasticity and a flow direction made of dp/dsigma and dq/dsigma, the
// (in-plane) deviator keeps the trial direction and the return reduces to
// four unknowns x = (p, q, dlambda, y = ln p_x) with residuals
//   r0 = (p - p_tr)/K_p + dlambda m_p            [strain]
//   r1 = (q - q_tr)/G_q + dlambda m_q            [strain]
//   r2 = f(p, q, p_x)                            [dimensionless, f is scaled by p_x]
//   r3 = y - y_n - H dlambda m_p                 [dimensionless]
// with K_p = K, G_q = 3G (3d) and K_p = K + G/3, G_q = 4G (plane_2d; the
// out-of-plane stress follows as s33 = s33_tr - (K - 2G/3) dlambda m_p).
// Convergence: |r0| K_p/p_x,n, |r1| G_q/p_x,n, |r2|, |r3| all <= yield_tolerance.
// Newton with backtracking line search on the scaled residual norm;
// dlambda >= 0, p >= p_min, q >= 0 enforced by projection; if q reaches 0 the
// vertex of the cone q = c|s| is solved instead (q = 0, the deviatoric
// plastic strain consumes the trial deviator, which the subgradient allows
// while q_tr <= G_q dlambda m_q). Trial states with p_tr < p_min (tension)
// take the regular return first; with none, the internal cuts below, and only
// if no cut returns regularly in every substep, the apex p = p_min, q = 0 (converged_unreliable,
// ratio 0.5).
// The consistent tangent follows from the linearised residuals at the
// solution: d(p, q) = A d(p_tr, q_tr), A from J^-1; it is non-symmetric for
// non-associated flow (and slightly so for associated flow, through the
// implicit hardening). Where Newton fails the increment is cut internally
// into 2..16 substeps (converged_unreliable, ratio 1/substeps).
//
// EXPLICIT SUBSTEPPING: Sloan, Abbo & Sheng (2001) modified Euler with the
// local error R = max(|dsig2 - dsig1| / (2 |sig|), |dy2 - dy1| / 2) <= STOL,
// step factor 0.9 sqrt(STOL/R) in [0.1, 1.1], consistent drift correction
// (normal correction if |f| grows), error control on elastic substeps too,
// elastic fraction by the Pegasus method on the same elastic map, the cone
// vertex in rate form, moduli following p continuously. Tangent (consistent
// request, plastic and elastic steps): the derivative of the substepped update
// itself, by central differences of the whole update replaying the run's
// decisions (difference_tangent), or, where such a replay leaves the run's
// accuracy (replay_error_factor), of the neighbouring updates
// (neighbour_difference_tangent); the continuum D_ep at the end state is
// 30-87 % off it (fe_demo replay of the meshed scene), which stalls a global
// Newton. The `elastic` request: D at the end state.
//
// FORWARD EULER (+ drift correction, session 7): elastic fraction by
// Pegasus, then one explicit step with D_ep (the tip fade's W-step as in
// explicit substepping), no error control, then the consistent drift
// correction of explicit substepping (Potts & Gens 1985, Sloan et al. 2001:
// back to the updated surface along the plastic flow, N/p_x hardening with
// it). A step whose own drift before the correction (a relative stress
// distance) or W-step change exceeds 1e-2 p is flagged (converged_unreliable,
// ratio < 1). Tangent as for explicit substepping (difference_tangent on
// plastic steps).
//
// All: never throw, no heap allocation, never NaN; every failure returns
// stress_n, state_n, a status and suggested_step_ratio < 1. (One exception to
// "no allocation": an explicit run with a consistent tangent and more than 4096
// substep decisions keeps the rest in its thread's reused buffer, which grows
// when a run is longer than any before it on that thread: SubstepDecisions.)
#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cstddef>
#include <cmath>
#include <concepts>
#include <limits>
#include <vector>

#include "microplast/elasticity/elasticity.hpp"
#include "microplast/flow/flow_rule.hpp"
#include "microplast/model.hpp"
#include "microplast/tensor/mandel.hpp"
#include "microplast/yield/yield_function.hpp"

namespace microplast::integrators {

namespace detail {

/// NaN and inf propagate into a sum (inf - inf = NaN), so one test of the sum
/// checks every entry (a finite overflow to inf is reported too, which is fine).
template <class Derived>
inline bool all_finite(const Eigen::MatrixBase<Derived>& v) { return std::isfinite(v.sum()); }
inline bool all_finite(const StateVector& s, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(s[i])) return false;
  return true;
}

inline Result failure(const Vector6& stress_n, const StateVector& state_n, Status status, double ratio,
                      int iterations = 0) {
  Result r;
  r.stress = stress_n;
  r.state = state_n;
  r.status = status;
  r.suggested_step_ratio = ratio;
  r.iterations = iterations;
  r.tangent.setZero();
  return r;
}

/// Volumetric strain (compression positive, 3D trace) of a tension-positive increment.
inline double volumetric_compression(const Vector6& de) { return -(de(0) + de(1) + de(2)); }

/// Void ratio after a total volumetric (compression-positive) strain increment: de = -(1+e) d eps_v.
inline double void_ratio_after(double e_n, double d_eps_v) { return (1 + e_n) * std::exp(-d_eps_v) - 1; }

/// Moduli conjugate to the invariants: dp = K_p d eps_v^e, dq = G_q d eps_q^e.
struct ReducedModuli {
  double K_p, G_q, c33;  ///< c33: d s33 / d(dlambda m_p) / K_p ... see compose()
};
inline ReducedModuli reduced(const elasticity::Moduli& m, InvariantSet set) {
  if (set == InvariantSet::three_d) return {m.K, 3 * m.G, 0.0};
  const double Kp = m.K + m.G / 3;
  return {Kp, 4 * m.G, (m.K - 2 * m.G / 3) / Kp};
}

/// Everything the explicit integrators need at one stress point.
struct PointEval {
  tensor::Invariants inv;
  Matrix6 D;
  yield::Derivatives f;
  flow::Direction g;
  Vector6 a, b;  ///< df/dsigma_c and the plastic strain direction (compression positive)
  double H = 0, p_x = 0, denom = 0;
};

template <class Law>
PointEval evaluate_point(const Law& law, const Vector6& sc, double y, double e) {
  PointEval P;
  P.inv = tensor::invariants(sc, law.invariants);
  const double p = std::max(P.inv.p, law.p_min);
  P.D = tensor::isotropic_stiffness(law.moduli(p, e).K, law.moduli(p, e).G);
  P.p_x = std::exp(y);
  P.f = law.yield(p, P.inv.q, P.p_x);
  P.g = law.flow(p, P.inv.q, P.p_x, P.f);
  P.a = P.f.gradient(0) * P.inv.dp + P.f.gradient(1) * P.inv.dq;
  P.b = P.g.m(0) * P.inv.dp + P.g.m(1) * P.inv.dq;
  P.H = law.hardening_modulus(e);
  P.denom = P.a.dot(P.D * P.b) - P.f.gradient(2) * P.p_x * P.H * P.g.m(0);
  return P;
}

/// Plastic rate over a strain increment de (compression positive) from
/// (sc, y): stress, ln p_x and plastic strain increments, and the point
/// evaluation used. At the vertex q = 0 with m_q(p, 0) > 0 the deviatoric
/// trial increment is absorbed by the subgradient of the cone while
/// q_e <= G_q dlambda m_q (the rate form of the implicit vertex return);
/// otherwise the deviatoric direction is that of the trial increment.
struct PlasticRate {
  Vector6 ds;
  double dy = 0, d_eps_v_p = 0, d_eps_q_p = 0;
  double stiff_change = 0;  ///< |stress change of the tip-fade W-step| (0 where it is not taken)
  bool ok = true;
};
template <class Law>
PlasticRate plastic_rate(const Law& law, const Vector6& sc, double y, double e, const Vector6& de,
                         bool implicit_tip_fade = false) {
  PlasticRate r;
  PointEval P = evaluate_point(law, sc, y, e);
  const Vector6 dse = P.D * de;
  const double p_scale = std::max(P.inv.p, law.p_min);
  if (P.inv.q <= 1e-9 * p_scale) {
    const tensor::Invariants ie = tensor::invariants(dse, law.invariants);
    if (P.g.m(1) > 0) {
      const elasticity::Moduli mo = law.moduli(p_scale, e);
      const ReducedModuli rm = reduced(mo, law.invariants);
      const double fp = P.f.gradient(0), fx = P.f.gradient(2);
      const double denom_v = fp * rm.K_p * P.g.m(0) - fx * P.p_x * P.H * P.g.m(0);
      const double dp_e = P.inv.dp.dot(dse);
      double dl = denom_v > 0 ? fp * dp_e / denom_v : 0.0;
      if (!(dl > 0)) dl = 0;
      if (dl > 0 && ie.q <= rm.G_q * dl * P.g.m(1)) {
        const double dp = dp_e - rm.K_p * dl * P.g.m(0);
        r.ds = dse;
        if (law.invariants == InvariantSet::three_d) {
          r.ds.setZero();
          r.ds.head<3>().setConstant(dp);
        } else {
          r.ds(0) = r.ds(1) = dp;
          r.ds(3) = 0;
          r.ds(2) = dse(2) - (mo.K - 2 * mo.G / 3) * dl * P.g.m(0);
        }
        r.dy = P.H * P.g.m(0) * dl;
        r.d_eps_v_p = dl * P.g.m(0);
        r.d_eps_q_p = ie.q / rm.G_q;
        return r;
      }
    }
    // leave the vertex along the trial deviatoric increment
    if (ie.q > 0) {
      const double c = tensor::factors(law.invariants).c_q;
      P.inv.dq = c * ie.direction;
      P.a = P.f.gradient(0) * P.inv.dp + P.f.gradient(1) * P.inv.dq;
      P.b = P.g.m(0) * P.inv.dp + P.g.m(1) * P.inv.dq;
      P.denom = P.a.dot(P.D * P.b) - P.f.gradient(2) * P.p_x * P.H * P.g.m(0);
    }
  }
  if (!(P.denom > 0)) {
    r.ok = false;
    return r;
  }
  const double dl = std::max(P.a.dot(dse) / P.denom, 0.0);
  r.ds = dse - dl * (P.D * P.b);
  r.dy = P.H * P.g.m(0) * dl;
  r.d_eps_v_p = dl * P.g.m(0);
  r.d_eps_q_p = P.inv.dq.squaredNorm() > 0 ? dl * P.g.m(1) : 0.0;
  // Tip fade of the stress-dilatancy flow (m_q = eta/sqrt(eta^2 + eta_fade^2)):
  // the plastic deviatoric rate -G_q dlambda m_q n relaxes the deviator s
  // with the rates (Jacobian with respect to s, per dlambda)
  //   radial (along n):      G_q dm_q/dq   ~ G_q eta_fade^2/(p rho^3),
  //   tangential (turning n): G_q m_q/q     =  G_q/(p rho),   rho = sqrt(eta^2 + eta_fade^2),
  // both G_q/(eta_fade p) below eta_fade: a stiff mode (relaxation over
  // dlambda ~ 1e-3 p/G_q ~ 1e-6). Taken explicitly it limits the substep by
  // stability, not accuracy (one isotropic call from q/p = 1e-6: 19311
  // substeps at STOL 1e-4 against 45 from q/p = 1e-12; forward Euler turns
  // q/p = 1e-6 into 5.7e-2). The deviatoric part of the increment is
  // therefore taken linearly implicit in these two modes (a Rosenbrock
  // W-step with the exact deviatoric Jacobian): its radial part / (1 + J_r),
  // its tangential part / (1 + J_t), J = dlambda x the rates above. Radial:
  // J_r -> 0 as (eta_fade/eta)^2, so on coaxial paths away from the tip the
  // step is the explicit one; at q = 0 both give the implicit vertex tangent
  // 2G/(1 + G_q dlambda/(eta_fade p)). The plastic deviatoric strain takes
  // what q did not. Only the stiff excess is taken implicit: each factor is
  // 1/(1 + max(J - 1, 0)), so where J <= 1 (modified Euler stable and its
  // error estimate valid) the substep stays explicit and second order; a
  // plain W-factor 1/(1 + J) there left a first-order error the estimate
  // does not see (local error on a cyclic path from the tip 117 x STOL at
  // STOL 1e-8; with the threshold 0.07 x, as before the change).
  // Explicit substepping (implicit_tip_fade): its error control keeps each
  // substep inside the region where this Jacobian holds. Forward Euler
  // (one step, no error control) takes it too since session 7: with the
  // explicit rate its stiff mode made the meshed isotropic stage fail at any
  // increment. A single step from the tip that leaves the fade (q_tr/p >>
  // eta_fade) then takes the fade's relaxation over the whole increment and
  // its update depends on the compaction through J (slopes ~1e10 Pa at the
  // kink d eps_v = 0, session 5): forward Euler flags such a step by the
  // stress the W-step changed (stiff_change; docs/accuracy/fe_meshed.md).
  if constexpr (requires { law.flow_depends_on_stress_ratio_only(); law.flow_tip_fade(); }) {
    const double cq = tensor::factors(law.invariants).c_q;
    if (implicit_tip_fade && law.flow_depends_on_stress_ratio_only() && law.flow_tip_fade() > 0 && dl > 0 &&
        P.inv.dq.squaredNorm() > 0) {
      const double G_q = reduced(law.moduli(p_scale, e), law.invariants).G_q;
      const double J_r = G_q * dl * P.g.dm(1, 1);
      const double J_t = P.inv.q > 0 ? G_q * dl * P.g.m(1) / P.inv.q : J_r;
      constexpr double stiff_from = 1.0;
      if (std::max(J_r, J_t) > stiff_from && std::isfinite(J_r) && std::isfinite(J_t)) {
        const Vector6 n = P.inv.dq / cq;  // unit deviator direction (the trial one at the vertex)
        // the deviatoric part of the increment the invariant set sees (the 2D set: the in-plane
        // 11-22 deviator and 12; 33, 13, 23 and the mean stay as they are)
        const Vector6 dev = tensor::deviatoric_projector(law.invariants) * r.ds;
        const double radial = n.dot(dev);
        const double shrink_r = 1 / (1 + std::max(J_r - stiff_from, 0.0)), shrink_t = 1 / (1 + std::max(J_t - stiff_from, 0.0));
        const Vector6 w_change = radial * shrink_r * n + (dev - radial * n) * shrink_t - dev;
        r.stiff_change = w_change.norm();
        r.ds += w_change;
        r.d_eps_q_p += cq * radial * (1 - shrink_r) / G_q;
      }
    }
  }
  return r;
}

/// Pegasus root of g(alpha) on [a0, a1] with g(a0) < 0 < g(a1).
template <class G>
double pegasus(G&& g, double a0, double a1, double g0, double g1, double tol, int max_iter = 50) {
  for (int i = 0; i < max_iter; ++i) {
    const double a = a1 - g1 * (a1 - a0) / (g1 - g0);
    const double ga = g(a);
    if (std::abs(ga) <= tol) return a;
    if (ga * g1 < 0) {
      a0 = a1;
      g0 = g1;
    } else {
      g0 *= g1 / (g1 + ga);
    }
    a1 = a;
    g1 = ga;
  }
  return a1;
}

/// Solves J X = B in place (B becomes X) by Gaussian elimination with
/// partial pivoting, fully unrolled for the 4x4 local Newton system (about
/// a quarter of the instructions of a cofactor inverse plus determinant).
/// Returns false if a pivot is zero or the result is not finite.
template <int NRHS>
inline bool solve4(Eigen::Matrix<double, 4, 4> J, Eigen::Matrix<double, 4, NRHS>& B) {
  for (int k = 0; k < 4; ++k) {
    int piv = k;
    double best = std::abs(J(k, k));
    for (int i = k + 1; i < 4; ++i)
      if (std::abs(J(i, k)) > best) {
        best = std::abs(J(i, k));
        piv = i;
      }
    if (!(best > 0)) return false;
    if (piv != k) {
      J.row(k).swap(J.row(piv));
      B.row(k).swap(B.row(piv));
    }
    const double inv = 1.0 / J(k, k);
    for (int i = k + 1; i < 4; ++i) {
      const double l = J(i, k) * inv;
      for (int j = k + 1; j < 4; ++j) J(i, j) -= l * J(k, j);
      B.row(i) -= l * B.row(k);
    }
  }
  for (int k = 3; k >= 0; --k) {
    for (int j = k + 1; j < 4; ++j) B.row(k) -= J(k, j) * B.row(j);
    B.row(k) /= J(k, k);
  }
  return all_finite(B);
}

/// Laws whose flow direction depends on the stress ratio eta = q/p only
/// (the stress-dilatancy rule) say so with
/// `bool flow_depends_on_stress_ratio_only() const`; the implicit integrator
/// then solves the return as one scalar equation in eta (see below).
/// Such laws also give `double flow_stress_ratio_limit() const`, the eta
/// up to which the scalar return searches (above it: the 4x4 Newton), and
/// `double flow_tip_fade() const`, the stress ratio below which the
/// deviatoric flow fades out (eta_fade of stress_dilatancy.hpp).
template <class Law>
constexpr bool may_have_ratio_flow = requires(const Law& l) {
  { l.flow_depends_on_stress_ratio_only() } -> std::convertible_to<bool>;
  { l.flow_stress_ratio_limit() } -> std::convertible_to<double>;
  { l.flow_tip_fade() } -> std::convertible_to<double>;
};

/// Laws whose deviatoric flow is linear in q, m_q = q w(p, p_x) (modified
/// Cam-clay: m_q = 2q/p_x^2), say so with
/// `bool deviatoric_flow_linear_in_q() const` and give
/// `flow::DeviatoricFlowFactor deviatoric_flow_factor(double p, double p_x) const`
/// (w and its partial derivatives); r1 then
/// gives q in closed form, q = q_tr/(1 + G_q dlambda w), r0 gives
/// y = H (p_tr - p)/K_p, and the implicit return is a 2x2 Newton in
/// (p, dlambda) (see below).
template <class Law>
constexpr bool may_have_linear_deviatoric_flow = requires(const Law& l) {
  { l.deviatoric_flow_linear_in_q() } -> std::convertible_to<bool>;
  { l.deviatoric_flow_factor(1.0, 1.0) } -> std::convertible_to<flow::DeviatoricFlowFactor>;
};

/// One point of the scalar (stress-ratio) return: R = ln(1 + f) and dR/dx.
struct ScalarPoint {
  double R = 0, dR = 0, f = 0, p = 0, q = 0, dl = 0, y = 0;
};
/// The scalar return's equation R(f) = ln(1 + f) outside (f > 0: f grows
/// exponentially with the hardening there), R = f inside (f may reach and pass
/// -1 when the hardening is stiff, H ~ 1e2-1e5); C1 at f = 0, so Newton keeps
/// a derivative on both sides of the root.
inline ScalarPoint scalar_point(double f, double df, double p, double q, double dl, double y) {
  if (f > 0) return {std::log1p(f), df / (1.0 + f), f, p, q, dl, y};
  return {f, df, f, p, q, dl, y};
}
/// Where an evaluation of the scalar return landed.
enum class Side { valid, outside, inside };  ///< valid: R, dR usable; outside/inside: side of the root only

/// Safeguarded Newton on a bracket [a, b]: the end a is outside the surface
/// (the trial state, R > 0), b inside or invalid. Points where the equation
/// cannot be evaluated report the side they lie on (e.g. a hardening
/// exponent beyond 50: inside; p_x -> 0: outside). A Newton step leaving the
/// open bracket, or from a point without a derivative, is replaced by
/// bisection. Below `reciprocal_below` the Newton step is taken in 1/x
/// (see inside). Converged when |f| <= tol.
template <class Eval>
bool bracketed_newton(Eval&& eval, double a, const ScalarPoint& Pa, double b, double tol, int max_iter,
                      ScalarPoint& out, int& iterations, bool geometric_from_zero = false,
                      double reciprocal_below = 0.0) {
  double x = a;
  ScalarPoint P = Pa;
  bool newton = true;
  int zero_bisections = 0;
  for (int k = 0; k < max_iter; ++k) {
    const double lo = std::min(a, b), hi = std::max(a, b);
    // bisection: geometric where the bracket spans decades (the stress-ratio
    // root can sit at the tip fade, q/p ~ 1e-6, from a trial ratio ~ 0.2)
    // (from a bracket [0, hi]: halve once, then jump by 1e-3)
    // Below reciprocal_below the Newton step is taken in 1/x: in the stress-
    // ratio return inside the tip fade (m_q ~ eta/eta_fade) dlambda(eta) ~
    // (q_tr/eta - p_tr)/const, so R is close to linear in 1/eta there
    double xn = -1.0;
    if (newton && P.dR != 0) {
      if (x > 0 && x < reciprocal_below) {
        const double d = 1 + P.R / (x * P.dR);
        if (d > 0) xn = x / d;
      } else {
        xn = x - P.R / P.dR;
      }
    }
    if (!(xn > lo && xn < hi)) {
      if (lo > 0 && hi > 10 * lo)
        xn = std::sqrt(lo * hi);
      else if (lo == 0 && geometric_from_zero && zero_bisections++ > 0)
        xn = 1e-3 * hi;
      else
        xn = 0.5 * (a + b);
    }
    ++iterations;
    ScalarPoint Pn;
    const Side side = eval(xn, Pn);
    if (side == Side::valid && std::abs(Pn.f) <= tol) {
      out = Pn;
      return true;
    }
    if (side == Side::outside || (side == Side::valid && Pn.R > 0))
      a = xn;
    else
      b = xn;
    x = xn;
    P = Pn;
    newton = side == Side::valid;
    if (!(std::abs(b - a) > 1e-15 * std::max(std::abs(a), std::abs(b)))) return false;
  }
  return false;
}

}  // namespace detail

// ---------------------------------------------------------------------------
// Implicit backward Euler.
// ---------------------------------------------------------------------------
namespace detail {
template <class Law>
Result implicit_single_step(const Law& law, const Vector6& stress_n, const StateVector& state_n,
                            const Vector6& strain_increment, const IntegrationOptions& options) {
  const InvariantSet set = law.invariants;
  const Vector6 sc_n = tensor::to_compression_positive(stress_n);
  const Vector6 dec = tensor::to_compression_positive(strain_increment);
  const double p_n = set == InvariantSet::three_d ? (sc_n(0) + sc_n(1) + sc_n(2)) / 3.0 : 0.5 * (sc_n(0) + sc_n(1));
  const double e_n = law.void_ratio(state_n);
  const elasticity::Moduli mod = law.moduli(std::max(p_n, law.p_min), e_n);
  // trial stress D dec = 2G dec + (K - 2G/3) tr(dec) 1 (no 6x6 product); D itself only where returned
  const double lame = mod.K - 2 * mod.G / 3;
  Vector6 sc_tr = sc_n + 2 * mod.G * dec;
  sc_tr.head<3>().array() += lame * (dec(0) + dec(1) + dec(2));
  auto D = [&] { return tensor::isotropic_stiffness(mod.K, mod.G); };
  const tensor::Invariants tr = tensor::invariants(sc_tr, set);
  const double px_n = law.p_x(state_n);
  // Unknown 3 is y = ln(p_x/p_x,n) (0 at the start: no log, and no exp at the
  // trial state); p_x = p_x,n e^y.
  constexpr double y_n = 0.0;
  auto px_of = [px_n](double y) { return y == 0.0 ? px_n : px_n * std::exp(y); };
  const double e_new = void_ratio_after(e_n, volumetric_compression(strain_increment));
  const double tol = options.yield_tolerance;

  Result res;
  const bool tension = tr.p < law.p_min;
  if (!tension) {
    const double f_tr = law.yield(tr.p, tr.q, px_n).value;
    if (f_tr <= tol) {
      res.stress = -sc_tr;
      law.write_state(state_n, px_n, 0.0, 0.0, e_new, res.state);
      if (options.tangent != TangentRequest::none) res.tangent = D();
      res.iterations = 0;
      return res;
    }
  }
  res.plastic = true;
  const ReducedModuli rm = reduced(mod, set);
  const double H = law.hardening_modulus(e_n);

  // Apex return: a cohesionless material carries no tension. A trial in
  // tension with a deviator first tries the regular return: dilative flow
  // (m_p < 0 above the zero-dilatancy ratio, the dry side of Cam-clay) raises
  // p from p_tr back to the surface, which neighbouring increments reach
  // continuously. Before session 26 every trial with p_tr < p_min went to the
  // apex: the response jumped from the surface (p ~ 70 kPa) to p_min within
  // 1e-5 of strain on a drained biaxial path, and a host's Newton stalled
  // (FE-host audit D3).
  auto apex_return = [&]() {
    Result ra;
    ra.plastic = true;
    const double p = law.p_min;
    const double d_eps_v_p = (tr.p - p) / rm.K_p;  // negative: opening
    const double d_eps_q_p = tr.q / rm.G_q;
    const double px = std::max(px_of(y_n + H * d_eps_v_p), law.p_min);
    Vector6 sc = tensor::compose(p, 0.0, tr.direction, sc_tr, set);
    if (set == InvariantSet::plane_2d) sc(2) = sc_tr(2) - rm.c33 * (tr.p - p);
    ra.stress = -sc;
    law.write_state(state_n, px, d_eps_v_p, d_eps_q_p, e_new, ra.state);
    if (options.tangent != TangentRequest::none) {
      const elasticity::Moduli m0 = law.moduli(law.p_min, e_new);
      ra.tangent = tensor::isotropic_stiffness(m0.K, m0.G);
    }
    ra.status = Status::converged_unreliable;
    ra.suggested_step_ratio = 0.5;
    if (!all_finite(ra.stress) || !all_finite(ra.state, max_state_variables))
      ra = failure(stress_n, state_n, Status::inadmissible_state, 0.25);
    return ra;
  };
  if (tension && !(tr.q > 0)) return apex_return();

  const double s_p = rm.K_p / px_n, s_q = rm.G_q / px_n;  // residual scaling to dimensionless
  using Vec4 = Eigen::Matrix<double, 4, 1>;
  using Mat4 = Eigen::Matrix<double, 4, 4>;
  auto residual = [&](const Vec4& x, Vec4& r, Mat4* J) {
    const double p = x(0), q = x(1), dl = x(2), px = px_of(x(3));
    const yield::Derivatives f = law.yield(p, q, px);
    const flow::Direction g = law.flow(p, q, px, f);
    r(0) = (p - tr.p) / rm.K_p + dl * g.m(0);
    r(1) = (q - tr.q) / rm.G_q + dl * g.m(1);
    r(2) = f.value;
    r(3) = x(3) - y_n - H * dl * g.m(0);
    if (J) {
      Mat4& j = *J;
      j << 1 / rm.K_p + dl * g.dm(0, 0), dl * g.dm(0, 1), g.m(0), dl * g.dm(0, 2) * px,
          dl * g.dm(1, 0), 1 / rm.G_q + dl * g.dm(1, 1), g.m(1), dl * g.dm(1, 2) * px,
          f.gradient(0), f.gradient(1), 0.0, f.gradient(2) * px,
          -H * dl * g.dm(0, 0), -H * dl * g.dm(0, 1), -H * g.m(0), 1 - H * dl * g.dm(0, 2) * px;
    }
  };
  auto scaled_norm = [&](const Vec4& r) {
    return std::max({std::abs(r(0)) * s_p, std::abs(r(1)) * s_q, std::abs(r(2)), std::abs(r(3))});
  };
  auto merit = [&](const Vec4& r) {
    return r(0) * r(0) * s_p * s_p + r(1) * r(1) * s_q * s_q + r(2) * r(2) + r(3) * r(3);
  };

  Vec4 x(tr.p, tr.q, 0.0, y_n), r;
  Mat4 J;
  int it = 0;
  double vertex_dp_dptr = 0;  // dp/dp_tr at the vertex (consistent tangent)
  bool have_A = false;         // A = d(p, q)/d(p_tr, q_tr) already known (reduced return)
  double A_red[4] = {0, 0, 0, 0};

  // Regular problem (q > 0). Returns 0 converged, 1 failed, 2 q reached 0
  // where the vertex applies (m_q(p, 0) > 0).
  auto solve_regular = [&](bool vertex_shortcut) {
    residual(x, r, &J);
    Vec4 xt, rt;
    Mat4 Jt;
    for (; it < options.max_iterations; ++it) {
      if (scaled_norm(r) <= tol) return 0;
      // 4x4: Eigen's closed-form (cofactor, vectorised) inverse is the cheapest
      // solve here; a singular J gives non-finite entries, caught below.
      Vec4 dx = -(J.inverse() * r);
      if (!all_finite(dx)) {
        dx = -r;
        if (!solve4(J, dx)) return 1;
      }
      const double m0 = merit(r);
      double alpha = 1.0;
      if (x(1) + dx(1) < 0) {  // q would become negative
        const double pxx = px_of(x(3));
        const bool vertex_applies = law.flow(x(0), 0.0, pxx, law.yield(x(0), 0.0, pxx)).m(1) > 0;
        if (vertex_applies && (vertex_shortcut || x(1) <= 1e-12 * px_n)) return 2;
        if (x(1) > 1e-12 * px_n) alpha = 0.9 * x(1) / (-dx(1));  // damp towards q = 0
      }
      for (int ls = 0; ls < 10; ++ls) {
        xt = x + alpha * dx;
        xt(0) = std::max(xt(0), law.p_min);
        xt(1) = std::max(xt(1), 0.0);
        xt(2) = std::max(xt(2), 0.0);
        xt(3) = std::clamp(xt(3), y_n - 50.0, y_n + 50.0);
        residual(xt, rt, &Jt);
        if (std::isfinite(merit(rt)) && merit(rt) <= (1 - 1e-4 * alpha) * m0) break;
        alpha *= 0.5;
      }
      x = xt;
      r = rt;
      J = Jt;
    }
    return scaled_norm(r) <= tol ? 0 : 1;
  };

  // Vertex problem (q = 0): unknowns (p, dlambda, y); valid while
  // q_tr <= G_q dlambda m_q.
  using Vec3 = Eigen::Vector3d;
  using Mat3 = Eigen::Matrix3d;
  auto residual_v = [&](const Vec3& z_, Vec3& r_, Mat3* J_) {
    const double p = z_(0), dl = z_(1), px = px_of(z_(2));
    const yield::Derivatives f = law.yield(p, 0.0, px);
    const flow::Direction g = law.flow(p, 0.0, px, f);
    r_(0) = (p - tr.p) / rm.K_p + dl * g.m(0);
    r_(1) = f.value;
    r_(2) = z_(2) - y_n - H * dl * g.m(0);
    if (J_) {
      *J_ << 1 / rm.K_p + dl * g.dm(0, 0), g.m(0), dl * g.dm(0, 2) * px,
          f.gradient(0), 0.0, f.gradient(2) * px,
          -H * dl * g.dm(0, 0), -H * g.m(0), 1 - H * dl * g.dm(0, 2) * px;
    }
    return g.m(1);
  };
  auto solve_vertex = [&]() {
    Vec3 z(std::max(x(0), law.p_min), std::max(x(2), 0.0), x(3)), rv, rt;
    Mat3 Jv, Jt;
    auto merit_v = [&](const Vec3& r_) { return r_(0) * r_(0) * s_p * s_p + r_(1) * r_(1) + r_(2) * r_(2); };
    auto norm_v = [&](const Vec3& r_) { return std::max({std::abs(r_(0)) * s_p, std::abs(r_(1)), std::abs(r_(2))}); };
    double m_q = residual_v(z, rv, &Jv);
    bool ok = false;
    for (; it < options.max_iterations; ++it) {
      if (norm_v(rv) <= tol) {
        ok = true;
        break;
      }
      const Vec3 dz = Jv.partialPivLu().solve(-rv);
      if (!all_finite(dz)) break;
      const double m0 = merit_v(rv);
      double alpha = 1.0;
      Vec3 zt;
      double mq_t = m_q;
      for (int ls = 0; ls < 10; ++ls) {
        zt = z + alpha * dz;
        zt(0) = std::max(zt(0), law.p_min);
        zt(1) = std::max(zt(1), 0.0);
        zt(2) = std::clamp(zt(2), y_n - 50.0, y_n + 50.0);
        mq_t = residual_v(zt, rt, &Jt);
        if (std::isfinite(merit_v(rt)) && merit_v(rt) <= (1 - 1e-4 * alpha) * m0) break;
        alpha *= 0.5;
      }
      z = zt;
      rv = rt;
      Jv = Jt;
      m_q = mq_t;
    }
    if (!ok || tr.q > rm.G_q * z(1) * m_q * (1 + 1e-8) + 1e-14 * px_n) return false;
    x << z(0), 0.0, z(1), z(2);
    vertex_dp_dptr = Jv.inverse()(0, 0) / rm.K_p;
    return true;
  };

  // Scalar return for flow directions that depend on eta = q/p only
  // (stress-dilatancy). With m = m(eta), r0, r1 and eta = q/p give
  //   dlambda(eta) = (q_tr - eta p_tr) / (G_q m_q - eta K_p m_p),
  //   p = p_tr - K_p dlambda m_p,  q = eta p,  y = y_n + H dlambda m_p,
  // so the return is the one equation R(eta) = ln(1 + f(p, q, e^y)) = 0 on
  // eta in (0, eta_tr], solved by bracketed Newton from eta_tr (R > 0).
  // At an isotropic trial state (q_tr = 0, m_q(0) = 0) q stays 0 and the
  // unknown is dlambda in [0, (p_tr - p_min)/(K_p m_p)]. This replaces the
  // 4x4 Newton, which diverges from far trial states when H = d ln p_x /
  // d eps_v^p is large (DEM calibrations: H ~ 1e5). The 4x4 Jacobian at the
  // solution gives the consistent tangent as before; if the scalar solve
  // fails the 4x4 Newton runs.
  bool ratio_solved = false;
  // Solved as isotropic (the trial deviator at rounding level): the tangent is
  // the isotropic one (below), whatever direction the rounding gave the deviator.
  bool isotropic_return = false;
  if constexpr (may_have_ratio_flow<Law>) if (law.flow_depends_on_stress_ratio_only()) {
    const yield::Derivatives no_f{};
    ScalarPoint sol;
    int its = 0;
    bool ok = false;
    // A trial ratio far below the tip fade (q_tr < 1e-3 eta_fade p_tr: an isotropic
    // path with rounding in the deviator) is solved as isotropic, q then
    // follows in the 4x4 polish (r1 is linear in q there): bisecting eta over
    // many decades would cost ~20 iterations.
    if (tr.q > 1e-3 * law.flow_tip_fade() * tr.p) {
      auto eval_eta = [&](double eta, ScalarPoint& P) {
        const flow::Direction g = law.flow(1.0, eta, 1.0, no_f);  // m(eta); dm/deta = dm(., 1) at p = 1
        const double mp = g.m(0), mq = g.m(1);
        const double num = tr.q - eta * tr.p;
        const double den = rm.G_q * mq - eta * rm.K_p * mp;
        // den <= 0: between eta_tr and a pole of dlambda(eta) (dlambda < 0), on the trial's side
        if (!(den > 0)) return Side::outside;
        const double dl = num / den;
        const double vol = dl * mp;  // plastic volumetric strain
        const double p = tr.p - rm.K_p * vol;
        if (!(p >= law.p_min)) return Side::inside;  // compaction beyond p_min: p_x grows, f -> -1
        if (H * vol > 50.0) return Side::inside;
        if (H * vol < -50.0) return Side::outside;
        const double y = y_n + H * vol;
        const double px = px_of(y), q = eta * p;
        const yield::Derivatives f = law.yield(p, q, px);
        if (!std::isfinite(f.value)) return Side::outside;
        const double dden = rm.G_q * g.dm(1, 1) - rm.K_p * mp - eta * rm.K_p * g.dm(0, 1);
        const double ddl = (-tr.p * den - num * dden) / (den * den);
        const double dvol = ddl * mp + dl * g.dm(0, 1);  // d(dlambda m_p)/deta
        const double dp = -rm.K_p * dvol;
        const double df = f.gradient(0) * dp + f.gradient(1) * (p + eta * dp) + f.gradient(2) * px * H * dvol;
        P = scalar_point(f.value, df, p, q, dl, y);
        return Side::valid;
      };
      // Upper end: eta_tr, or the law's limit of the physical branch (for the
      // stress-dilatancy the most dilative ratio: above it D rises again and
      // the equation has spurious roots; dlambda(eta) has a pole beyond the cap).
      // (a trial in tension, p_tr <= 0: the ratio is beyond every limit)
      const double eta_a = tr.p > 0 ? std::min(tr.q / tr.p, law.flow_stress_ratio_limit()) : law.flow_stress_ratio_limit();
      ScalarPoint Pa;
      const Side side_a = eval_eta(eta_a, Pa);
      if (side_a == Side::outside || (side_a == Side::valid && Pa.R > 0)) {
        if (side_a != Side::valid) Pa = ScalarPoint{};  // bisect first: no derivative there
        ok = bracketed_newton(eval_eta, eta_a, Pa, 0.0, tol, 120, sol, its, true, 3 * law.flow_tip_fade());
      }
    } else {
      const flow::Direction g0 = law.flow(1.0, 0.0, 1.0, no_f);
      const double mp = g0.m(0);
      if (g0.m(1) == 0 && mp > 0) {
        auto eval_dl = [&](double dl, ScalarPoint& P) {
          const double p = tr.p - rm.K_p * dl * mp;
          if (!(p >= law.p_min)) return Side::inside;
          if (H * dl * mp > 50.0) return Side::inside;
          const double y = y_n + H * dl * mp;
          const double px = px_of(y);
          const yield::Derivatives f = law.yield(p, 0.0, px);
          if (!std::isfinite(f.value)) return Side::outside;
          const double df = -f.gradient(0) * rm.K_p * mp + f.gradient(2) * px * H * mp;
          P = scalar_point(f.value, df, p, 0.0, dl, y);
          return Side::valid;
        };
        ScalarPoint Pa;
        if (eval_dl(0.0, Pa) != Side::valid) Pa = ScalarPoint{};
        ok = bracketed_newton(eval_dl, 0.0, Pa, (tr.p - law.p_min) / (rm.K_p * mp), tol, 120, sol, its);
        isotropic_return = ok;
      }
    }
    if (ok) {
      x << sol.p, sol.q, sol.dl, sol.y;
      residual(x, r, &J);
      ratio_solved = scaled_norm(r) <= tol || solve_regular(false) == 0;  // polish if rounding left r0, r1 off
    }
    isotropic_return = isotropic_return && ratio_solved;
    if (!ratio_solved) x << tr.p, tr.q, 0.0, y_n;  // the 4x4 Newton starts from the trial state
    it += its;
  }

  // Reduced return for m_q = q w(p, p_x) (modified Cam-clay): with
  //   q(p, dlambda) = q_tr / (1 + G_q dlambda w),  p_x(p) = p_x,n exp(H (p_tr - p)/K_p)
  // (r1 and r3 solved exactly), two residuals remain,
  //   g1 = (p - p_tr)/K_p + dlambda m_p(p, q, p_x),  g2 = f(p, q, p_x),
  // solved by Newton on the 2x2 Jacobian of total derivatives with the
  // same backtracking as the 4x4 Newton (one exp and one yield/flow
  // evaluation per iteration, no 4x4 solve). At the solution the 4x4
  // residual and Jacobian are evaluated once (consistent tangent as before);
  // if the reduced Newton fails the 4x4 Newton runs from the trial state.
  if constexpr (may_have_linear_deviatoric_flow<Law>) if (!ratio_solved && law.deviatoric_flow_linear_in_q()) {
    struct Point {
      double p, dl, q, px, y, g1, g2, J00, J01, J10, J11, S;
      yield::Derivatives f;
      flow::Direction g;
    };
    // (divisions kept off the iteration's dependency chain: 1/p_x in the yield
    // evaluation, 1/den, 1/det; the rest are products)
    const double inv_Kp = 1 / rm.K_p, H_over_Kp = H * inv_Kp;
    auto eval = [&](double p, double dl, Point& P) {
      P.p = p;
      P.dl = dl;
      P.y = H_over_Kp * (tr.p - p);
      P.px = px_of(P.y);
      const flow::DeviatoricFlowFactor w = law.deviatoric_flow_factor(p, P.px);
      const double den = 1 + rm.G_q * dl * w.w, inv_den = 1 / den;
      P.q = tr.q * inv_den;
      P.f = law.yield(p, P.q, P.px);
      P.g = law.flow(p, P.q, P.px, P.f);
      const yield::Derivatives& f = P.f;
      const flow::Direction& g = P.g;
      P.g1 = (p - tr.p) * inv_Kp + dl * g.m(0);
      // g2 = f den^2: for modified Cam-clay a quadratic in dlambda at given p
      // (f itself is rational in dlambda through q): 4 instead of 5 iterations
      // (scaling by (p_x/p_x,n)^2 as well, to make it linear in p_x, was tried: no fewer)
      const double S = den * den;
      P.g2 = f.value * S;
      // total derivatives: p_x' = dp_x/dp = -p_x H/K_p; q_p = dq/dp, q_l = dq/d dlambda
      const double pxp = -P.px * H_over_Kp;
      const double wp = w.dw_dp + w.dw_dpx * pxp;
      const double q_p = -P.q * rm.G_q * dl * wp * inv_den;
      const double q_l = -P.q * rm.G_q * w.w * inv_den;
      P.J00 = inv_Kp + dl * (g.dm(0, 0) + g.dm(0, 1) * q_p + g.dm(0, 2) * pxp);
      P.J01 = g.m(0) + dl * g.dm(0, 1) * q_l;
      // dS/dp = 2 S G_q dl wp/den, dS/d dlambda = 2 S G_q w/den
      const double S_p = 2 * S * rm.G_q * dl * wp * inv_den;
      const double S_l = 2 * S * rm.G_q * w.w * inv_den;
      P.J10 = S * (f.gradient(0) + f.gradient(1) * q_p + f.gradient(2) * pxp) + f.value * S_p;
      P.J11 = S * f.gradient(1) * q_l + f.value * S_l;
      P.S = S;
      return std::isfinite(P.g1) && std::isfinite(P.g2) && std::abs(P.y) <= 50.0;
    };
    // r0 scaled by K_p/p_x,n and r3 = -H g1 (dimensionless) both from g1
    const double s_g1 = std::max(s_p, H);
    auto norm2 = [&](const Point& P) { return std::max(std::abs(P.g1) * s_g1, std::abs(P.f.value)); };
    auto merit2 = [&](const Point& P) { return P.g1 * P.g1 * s_g1 * s_g1 + P.g2 * P.g2; };
    Point buffers[2];
    Point* Pc = &buffers[0];  // current point; the trial point of the line search goes to the other buffer
    bool ok = eval(tr.p, 0.0, *Pc);
    bool done = false;
    for (; ok && it < options.max_iterations; ++it) {
      const Point& P = *Pc;
      Point& Pt = *(Pc == &buffers[0] ? &buffers[1] : &buffers[0]);
      if (norm2(P) <= tol) {
        done = true;
        break;
      }
      const double det = P.J00 * P.J11 - P.J01 * P.J10;
      if (!(std::abs(det) > 0)) break;
      const double inv_det = 1 / det;
      const double dp = (-P.g1 * P.J11 + P.g2 * P.J01) * inv_det;
      const double dd = (-P.g2 * P.J00 + P.g1 * P.J10) * inv_det;
      const double m0 = merit2(P);
      double alpha = 1.0;
      bool accepted = false;
      for (int ls = 0; ls < 10; ++ls) {
        const double pt = std::max(P.p + alpha * dp, law.p_min), dlt = std::max(P.dl + alpha * dd, 0.0);
        if (eval(pt, dlt, Pt) && merit2(Pt) <= (1 - 1e-4 * alpha) * m0) {
          accepted = true;
          break;
        }
        alpha *= 0.5;
      }
      if (!accepted) break;
      Pc = &Pt;
    }
    const Point& P = *Pc;
    if (done) {
      x << P.p, P.q, P.dl, P.y;
      ratio_solved = true;
      // Consistent tangent from the reduced system (implicit function theorem,
      // no 4x4 solve): with the partial derivatives of g = (g1, f) and of q
      // with respect to the trial (p_tr, q_tr) at fixed (p, dlambda),
      //   d(p, dlambda) = -Jr^-1 g_tr d(p_tr, q_tr),
      //   dq = q_p dp + q_l d dlambda + q_tr-partials,
      // Jr the 2x2 Jacobian with row 2 of f (= row 2 of f S divided by S at f = 0).
      const yield::Derivatives& f = P.f;
      const flow::Direction& g = P.g;
      const double dl = P.dl, q = P.q;
      const flow::DeviatoricFlowFactor w = law.deviatoric_flow_factor(P.p, P.px);
      const double den = 1 + rm.G_q * dl * w.w, inv_den = 1 / den;
      const double pxp = -P.px * H_over_Kp;  // dp_x/dp; dp_x/dp_tr = -pxp
      const double q_p = -q * rm.G_q * dl * (w.dw_dp + w.dw_dpx * pxp) * inv_den;
      const double q_l = -q * rm.G_q * w.w * inv_den;
      const double q_ptr = q * rm.G_q * dl * w.dw_dpx * pxp * inv_den;  // -q G_q dl dw/dpx (dp_x/dp_tr)/den
      const double q_qtr = inv_den;
      const double inv_S = 1 / P.S, J10 = P.J10 * inv_S, J11 = P.J11 * inv_S;
      const double g1_ptr = -inv_Kp + dl * (g.dm(0, 1) * q_ptr - g.dm(0, 2) * pxp);
      const double g1_qtr = dl * g.dm(0, 1) * q_qtr;
      const double g2_ptr = f.gradient(1) * q_ptr - f.gradient(2) * pxp;
      const double g2_qtr = f.gradient(1) * q_qtr;
      const double inv_det = 1 / (P.J00 * J11 - P.J01 * J10);
      // -Jr^-1 = -(1/det) [J11 -J01; -J10 J00]
      const double dp_ptr = -(J11 * g1_ptr - P.J01 * g2_ptr) * inv_det;
      const double dp_qtr = -(J11 * g1_qtr - P.J01 * g2_qtr) * inv_det;
      const double dl_ptr = -(-J10 * g1_ptr + P.J00 * g2_ptr) * inv_det;
      const double dl_qtr = -(-J10 * g1_qtr + P.J00 * g2_qtr) * inv_det;
      A_red[0] = dp_ptr;
      A_red[1] = dp_qtr;
      A_red[2] = q_p * dp_ptr + q_l * dl_ptr + q_ptr;
      A_red[3] = q_p * dp_qtr + q_l * dl_qtr + q_qtr;
      have_A = std::isfinite(A_red[0] + A_red[1] + A_red[2] + A_red[3]);
      if (!have_A) {  // (not expected) fall back to the 4x4 Jacobian at the solution
        residual(x, r, &J);
        ratio_solved = scaled_norm(r) <= tol;
      }
    }
    if (!ratio_solved) x << tr.p, tr.q, 0.0, y_n;
  }

  bool converged = ratio_solved, vertex = false;
  bool start_at_vertex = false;
  if (tr.q <= 0 && !ratio_solved) {
    const yield::Derivatives f0 = law.yield(tr.p, 0.0, px_n);
    start_at_vertex = law.flow(tr.p, 0.0, px_n, f0).m(1) > 0;
  }
  if (ratio_solved) {
    // done: x, r, J at the solution
  } else if (start_at_vertex) {
    vertex = converged = solve_vertex();
  } else {
    int status = solve_regular(true);
    if (status == 2) {
      const Vec4 x_keep = x;
      vertex = converged = solve_vertex();
      if (!converged) {  // the vertex does not hold: damped regular Newton from where it was
        x = x_keep;
        status = solve_regular(false);
        if (status == 2) vertex = converged = solve_vertex();
      }
    }
    if (!vertex) converged = status == 0;
  }
  res.iterations = it;
  // (x(0) < p_min: a Newton that stopped at the unclamped trial point of a tension trial)
  if (!converged || x(2) < 0 || !all_finite(x) || x(0) < law.p_min) {
    if (tension) {  // no regular return from this trial: the apex
      res = apex_return();
      res.iterations = it;
      return res;
    }
    res = failure(stress_n, state_n, Status::max_iterations, 0.25, it);
    return res;
  }

  const double p = x(0), q = x(1), px = px_of(x(3));
  const double d_eps_v_p = (tr.p - p) / rm.K_p;
  const double d_eps_q_p = (tr.q - q) / rm.G_q;
  Vector6 sc = tensor::compose(p, q, tr.direction, sc_tr, set);
  if (set == InvariantSet::plane_2d) sc(2) = sc_tr(2) - rm.c33 * (tr.p - p);
  res.stress = -sc;
  law.write_state(state_n, px, d_eps_v_p, d_eps_q_p, e_new, res.state);

  if (options.tangent == TangentRequest::elastic) {
    res.tangent = D();
  } else if (options.tangent != TangentRequest::none) {  // consistent (continuum: the same here)
    double A00, A01 = 0, A10 = 0, A11 = 0;
    if (vertex) {
      A00 = vertex_dp_dptr;
    } else if (have_A) {
      A00 = A_red[0];
      A01 = A_red[1];
      A10 = A_red[2];
      A11 = A_red[3];
    } else {
      const Mat4 Jinv = J.inverse();
      A00 = Jinv(0, 0) / rm.K_p;
      A01 = Jinv(0, 1) / rm.G_q;
      A10 = Jinv(1, 0) / rm.K_p;
      A11 = Jinv(1, 1) / rm.G_q;
    }
    // An isotropic trial (q_tr at rounding level, solved as isotropic): q_tr is
    // a norm, so p and q are not differentiable in the deviatoric strain there;
    // the tangent is the limit of the central difference, which sees no p-q
    // coupling (+h and -h raise q alike) and the same dq/dq_tr = A11 in every
    // deviatoric direction. Before session 26 the coupling came with the
    // rounding's direction and, with q_tr > 0 from rounding and q = 0, the
    // deviatoric stiffness q/q_tr = 0 (a shear tangent of zero in 3d).
    const bool isotropic_tangent = isotropic_return && !vertex;
    if (isotropic_tangent) A01 = A10 = 0;
    const double c = tensor::factors(set).c_q;
    if (set == InvariantSet::plane_2d) {
      // T = C D written out: only the (11, 22, 33, 12) block and the elastic
      // 13, 23 shears are non-zero. With v_p = D dp_tr/dsigma =
      // (K + G/3, K + G/3, K - 2G/3, 0), v_q = D dq_tr/dsigma = 2G c n,
      // (P_2 - n n) D = 2G (P_2 - n n) and D_p = A00 v_p + A01 v_q,
      // D_q = A10 v_p + A11 v_q:
      //   rows 11, 22, 12: 1_2 (x) D_p + (n/c) (x) D_q + beta 2G (P_2 - n n),
      //   row 33: D row 33 - c33 (v_p - D_p);  beta = q/q_tr (A11 at an isotropic trial, 0 at the vertex).
      const double G2 = 2 * mod.G;
      const double vp01 = mod.K + mod.G / 3;
      const double beta = vertex ? 0.0 : (tr.q > 0 && !isotropic_tangent ? q / tr.q : A11);
      const double n0 = tr.direction(0), n1 = tr.direction(1), n3 = tr.direction(3);
      const double vq0 = G2 * c * n0, vq1 = G2 * c * n1, vq3 = G2 * c * n3;
      const double Dp[4] = {A00 * vp01 + A01 * vq0, A00 * vp01 + A01 * vq1, A00 * lame, A01 * vq3};
      const double Dq[4] = {A10 * vp01 + A11 * vq0, A10 * vp01 + A11 * vq1, A10 * lame, A11 * vq3};
      const double nc[4] = {n0 / c, n1 / c, 0.0, n3 / c};
      const double n[4] = {n0, n1, 0.0, n3};
      static constexpr double P2[4][4] = {{0.5, -0.5, 0, 0}, {-0.5, 0.5, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 1}};
      Matrix6& T = res.tangent;  // zero from Result's initialiser: only the non-zero entries are written
      for (int i : {0, 1, 3})
        for (int j = 0; j < 4; ++j)
          T(i, j) = (i < 2 ? Dp[j] : 0.0) + nc[i] * Dq[j] + beta * G2 * (P2[i][j] - n[i] * n[j]);
      const double vp[4] = {vp01, vp01, lame, 0.0};
      const double D2[4] = {lame, lame, lame + G2, 0.0};
      for (int j = 0; j < 4; ++j) T(2, j) = D2[j] - rm.c33 * (vp[j] - Dp[j]);
      T(4, 4) = T(5, 5) = G2;
    } else {
    const Vector6 dp_row = A00 * tr.dp + A01 * tr.dq;
    const Vector6 dq_row = A10 * tr.dp + A11 * tr.dq;
    Matrix6 C;
    if (set == InvariantSet::three_d) {
      C = tensor::identity() * dp_row.transpose() + (tr.direction / c) * dq_row.transpose();
      if (!vertex && tr.q > 0 && !isotropic_tangent)
        C += (q / tr.q) * (tensor::deviatoric_projector() - tr.direction * tr.direction.transpose());
      else if (!vertex)  // isotropic trial state: the deviator is scaled by dq/dq_tr in every direction
        C += A11 * (tensor::deviatoric_projector() - tr.direction * tr.direction.transpose());
    } else {
      C = tensor::identity_in_plane() * dp_row.transpose() + (tr.direction / c) * dq_row.transpose();
      if (!vertex && tr.q > 0 && !isotropic_tangent)
        C += (q / tr.q) * (tensor::in_plane_deviatoric_projector() - tr.direction * tr.direction.transpose());
      else if (!vertex)
        C += A11 * (tensor::in_plane_deviatoric_projector() - tr.direction * tr.direction.transpose());
      C(2, 2) += 1.0;
      C(4, 4) += 1.0;
      C(5, 5) += 1.0;
      C.row(2) -= rm.c33 * (0.5 * tensor::identity_in_plane() - dp_row).transpose();
    }
    // C D with D = 2G I + (K - 2G/3) 1(x)1: 2G C + (K - 2G/3) (C 1)(x)1 (no 6x6 product).
    const Vector6 C1 = C.leftCols<3>().rowwise().sum();
    res.tangent = 2 * mod.G * C;
    res.tangent.leftCols<3>().colwise() += (mod.K - 2 * mod.G / 3) * C1;
    }
  }
  if (!all_finite(res.stress) || !all_finite(res.state, max_state_variables) || !all_finite(res.tangent))
    res = failure(stress_n, state_n, Status::max_iterations, 0.25, it);
  return res;  // (every path returns res: constructed in place, no copy)
}

}  // namespace detail

namespace detail {
/// Normalised yield value at a compression-positive stress and a given p_x (tension, p < p_min:
/// outside, 1).
template <class Law>
double yield_value_at_p_x(const Law& law, const Vector6& s, double p_x) {
  const tensor::Invariants inv = tensor::invariants(s, law.invariants);
  if (inv.p < law.p_min) return 1.0;
  return law.yield(inv.p, inv.q, p_x).value;
}

/// The same with the hardening variable as y = ln p_x (the integrators' unknown).
template <class Law>
double yield_value_at(const Law& law, const Vector6& s, double y) {
  return yield_value_at_p_x(law, s, std::exp(y));
}

/// Step error control of the implicit integrator (IntegrationOptions::step_error_tolerance > 0):
/// the converged one-step result r is compared with a finer path over the same increment (no
/// tangent): the elastic part, to where the trial path of the step's own elastic map (moduli frozen
/// at the start) meets the yield surface, and the plastic rest, each in two backward-Euler halves;
/// a step that starts on the surface, or stays elastic, is simply taken in two halves. Backward Euler's
/// local error is C de^2 + O(de^3), so the one step is off by ~C de^2, the two halves by ~C de^2 / 2,
/// and the difference estimates the one step's error as twice itself (Richardson). The elastic part
/// is split off because two plain halves put the whole plastic part into the second half when the
/// step crosses the surface past its middle, and then repeat the one step exactly (measured:
/// estimate 0 against an error of 1e-5 for an isochoric increment from OCR 2). Stress relative to
/// max(|sigma|, p_min); the hardening variable as ln p_x (the stress scale of the surface), as
/// explicit substepping measures it. The returned stress stays the one step's, so that the tangent
/// is its derivative; a step above the tolerance is flagged converged_unreliable with the ratio
/// 0.9 tol / E in [0.1, 0.9]: first order, because from the tip of a surface (a kink) the error of
/// one step grows only linearly with its size (measured: 4x the increment, 4x the error), and with
/// a square-root rule only 58 of 213 flagged steps met the tolerance after one retry (113 with the
/// linear rule; both measured with plain halves, before the elastic part was split off).
template <class Law>
void estimate_step_error(const Law& law, const Vector6& stress_n, const StateVector& state_n,
                         const Vector6& strain_increment, const IntegrationOptions& options, Result& r) {
  IntegrationOptions o = options;
  o.tangent = TangentRequest::none;
  o.step_error_tolerance = 0;
  // the elastic part: the fraction alpha of the increment where the step's elastic map meets f = 0
  double alpha = 0;
  if (r.plastic) {
    const Vector6 sc_n = tensor::to_compression_positive(stress_n);
    const Vector6 dsc = evaluate_point(law, sc_n, std::log(law.p_x(state_n)), law.void_ratio(state_n)).D *
                        tensor::to_compression_positive(strain_increment);
    const double p_x = law.p_x(state_n);
    auto f_at = [&](double a) { return yield_value_at_p_x(law, Vector6(sc_n + a * dsc), p_x); };
    const double f0 = f_at(0), f1 = f_at(1);
    if (f0 < -options.yield_tolerance && f1 > 0)
      alpha = std::clamp(pegasus(f_at, 0.0, 1.0, f0, f1, options.yield_tolerance), 0.0, 1.0);
  }
  Vector6 s = stress_n;
  StateVector st = state_n;
  bool ok = true;
  // each part in two halves: the elastic part's error is that of moduli frozen at its start
  // (K ~ p^m_K: 4 % for an elastic step from 100 to 150 kPa), the plastic part's that of the return
  const double fractions[4] = {0.5 * alpha, 0.5 * alpha, 0.5 * (1 - alpha), 0.5 * (1 - alpha)};
  for (int k = alpha > 0 ? 0 : 2; k < 4 && ok; ++k) {
    const Result h = implicit_single_step(law, s, st, fractions[k] * strain_increment, o);
    ok = h.status == Status::converged;
    s = h.stress;
    st = h.state;
  }
  double estimate = std::numeric_limits<double>::infinity();
  if (ok) {
    const double scale = std::max(s.norm(), law.p_min);
    const double d_stress = (r.stress - s).norm() / scale;
    const double d_y = std::abs(std::log(law.p_x(r.state)) - std::log(law.p_x(st)));
    estimate = 2 * std::max(d_stress, d_y);
  }
  r.local_error_estimate = estimate;
  // Not flagged where E is unknown (a step of the finer path met the tension apex or failed while the
  // one step returned regularly): a smaller increment would meet the same there, and an opt-in accuracy
  // control must not turn a completed path into one that a host cuts to its minimum increment.
  const double tol = options.step_error_tolerance;
  if (std::isfinite(estimate) && estimate > tol) {
    r.status = Status::converged_unreliable;
    r.suggested_step_ratio = std::clamp(0.9 * tol / estimate, 0.1, 0.9);
  }
}
}  // namespace detail

/// Backward Euler on the whole increment; where Newton fails, the increment
/// is cut internally into 2, 4, 8, 16 equal substeps. A result obtained by
/// cutting is returned as converged_unreliable (its tangent is the consistent
/// tangent of the last substep) with suggested_step_ratio = 1/substeps.
/// With IntegrationOptions::step_error_tolerance > 0 a converged result also
/// has its local error estimated (detail::estimate_step_error) and is
/// converged_unreliable where the estimate exceeds the tolerance.
template <class Law>
Result implicit_backward_euler(const Law& law, const Vector6& stress_n, const StateVector& state_n,
                               const Vector6& strain_increment, const IntegrationOptions& options) {
  Result r = detail::implicit_single_step(law, stress_n, state_n, strain_increment, options);
  if (r.status == Status::converged && options.step_error_tolerance > 0) {
    detail::estimate_step_error(law, stress_n, state_n, strain_increment, options, r);
    return r;
  }
  // A single step is converged_unreliable only at the tension apex (no regular return from the
  // trial, or a local Newton that failed from it). The cuts are tried there too (since session 27):
  // a path of smaller steps that all return regularly is the response that neighbouring increments
  // reach continuously; if no cut returns regularly in every substep (one meets the apex again or fails), the apex stands.
  const bool apex = r.status == Status::converged_unreliable;
  if (r.status != Status::max_iterations && !apex) return r;
  const Result apex_result = apex ? r : Result{};
  int total_iterations = r.iterations;
  for (int m = 2; m <= 16; m *= 2) {
    Vector6 s = stress_n;
    StateVector st = state_n;
    const Vector6 de = strain_increment / m;
    bool ok = true;
    bool plastic = false;
    for (int k = 0; k < m && ok; ++k) {
      r = detail::implicit_single_step(law, s, st, de, options);
      total_iterations += r.iterations;
      ok = apex ? r.status == Status::converged : is_success(r.status);
      plastic = plastic || r.plastic;
      s = r.stress;
      st = r.state;
    }
    if (ok) {
      r.status = Status::converged_unreliable;
      r.suggested_step_ratio = 1.0 / m;
      r.iterations = total_iterations;
      r.plastic = plastic;
      return r;
    }
  }
  if (apex) {
    r = apex_result;
    r.iterations = total_iterations;
    return r;
  }
  r = detail::failure(stress_n, state_n, Status::max_iterations, 0.25, total_iterations);
  return r;  // (one named result on every path: returned in place, no copy of the 0.5 kB Result)
}

namespace detail {
/// Algorithmic tangent of an explicit update de -> sigma(de) (explicit
/// substepping, forward Euler): central differences of the whole update,
///   T(:, j) = (sigma(de + h e_j) - sigma(de - h e_j)) / (2h),
/// h = clamp(1e-3 |de|_inf, 1e-9, 1e-7) (Mandel components in and out).
/// The update is smooth between changes of its substep sequence (the fe_demo
/// replay found its differences at 1e-9 .. 1e-7 to agree), so the
/// truncation is ~(h/eps_c)^2 (eps_c ~ kappa/(1+e) ~ 1e-3: < 1e-8) and the
/// rounding ~1e-16 |sigma|/(h |T|) (< 1e-10). Propagating the derivative
/// through the substeps analytically would need dD_ep/dsigma, the Pegasus
/// fraction and the drift correction's derivatives; the differences need
/// none of them and are exact to the update the integrator returns.
/// Cost: 12 more updates without tangent. If a perturbed update fails or is
/// not finite, T is left as it was (the continuum tangent) and false returned.
/// `integrate(de, options)` is the integrator itself (returns its Result); it
/// is called with the caller's options and no tangent requested.
template <class Integrate>
bool difference_tangent(Integrate&& integrate, const Vector6& de, const IntegrationOptions& options, Matrix6& T) {
  IntegrationOptions o = options;
  o.tangent = TangentRequest::none;
  auto update = [&](const Vector6& d, Vector6& s) {
    const Result r = integrate(d, o);
    s = r.stress;
    return is_success(r.status);
  };
  const double h = std::clamp(1e-3 * de.cwiseAbs().maxCoeff(), 1e-9, 1e-7);
  Matrix6 Tn;
  for (int j = 0; j < 6; ++j) {
    Vector6 dp = de, dm = de;
    dp(j) += h;
    dm(j) -= h;
    Vector6 sp, sm;
    if (!update(dp, sp) || !update(dm, sm)) return false;
    Tn.col(j) = (sp - sm) / (2 * h);
  }
  if (!all_finite(Tn)) return false;
  T = Tn;
  return true;
}
}  // namespace detail

namespace detail {
/// Drift correction back to the yield surface at fixed strain (Potts & Gens
/// 1985; Sloan, Abbo & Sheng 2001, Engineering Computations 18:121-194, the
/// "consistent correction"; REFERENCES.md 3.1 item 5): with a = df/dsigma,
/// b the plastic strain direction and the hardening at (s, y),
///   dl = f / (a.D b - f_x p_x H m_p),  s -= dl D b,  y += H m_p dl,
/// the plastic strains grow by dl (m_p, m_q); if that raises |f| the normal
/// correction s -= f a / |a|^2 (p_x kept) is taken instead. At most 10
/// rounds until |f| <= ftol; false if |f| is still above 1e3 ftol then, or
/// if the denominator is not positive. Used after every accepted substep of
/// explicit substepping and after the one step of forward Euler.
template <class Law>
bool correct_drift(const Law& law, Vector6& s, double& yy, double e, double ftol, double& eps_v_p, double& eps_q_p) {
  const InvariantSet set = law.invariants;
  for (int k = 0; k < 10; ++k) {
    const double f0 = yield_value_at(law, s, yy);
    if (std::abs(f0) <= ftol) return true;
    const PointEval P = evaluate_point(law, s, yy, e);
    if (!(P.denom > 0)) return false;
    const double dl = f0 / P.denom;
    Vector6 correction = dl * (P.D * P.b);
    double shrink_q = 1;  // share of the deviatoric correction kept (tip fade, below)
    // Tip fade of the stress-dilatancy flow: the deviatoric part of the
    // correction, G_q dl m_q n, relaxes q with the stiff rate of
    // plastic_rate (J = G_q dl m_q/q, secant, or G_q dl dm_q/dq, tangent);
    // taken explicitly with J > 1 it flips the deviator through the vertex
    // (q/p 4.7e-6 -> 4.1e-5 at eta_fade 1e-5, where the substeps keep q/p
    // ~ 0.3 eta_fade), and the substeps then chatter outside the fade at
    // R ~ STOL (8698 substeps for one call from the tip, docs/accuracy.md
    // "Why the fade cost rises at small eta_fade"). Like the substeps, only
    // the stiff excess is taken implicit: the deviatoric part / J if J > 1.
    if constexpr (requires { law.flow_depends_on_stress_ratio_only(); law.flow_tip_fade(); }) {
      if (law.flow_depends_on_stress_ratio_only() && law.flow_tip_fade() > 0 && dl > 0 && P.inv.q > 0) {
        const double G_q = reduced(law.moduli(std::max(P.inv.p, law.p_min), e), set).G_q;
        const double J = std::max(G_q * dl * P.g.m(1) / P.inv.q, G_q * dl * P.g.dm(1, 1));
        if (J > 1 && std::isfinite(J)) {
          shrink_q = 1 / J;
          const Vector6 dev = tensor::deviatoric_projector(set) * correction;
          correction += (shrink_q - 1) * dev;
        }
      }
    }
    Vector6 s1 = s - correction;
    double y1 = yy + P.H * P.g.m(0) * dl;
    if (std::abs(yield_value_at(law, s1, y1)) > std::abs(f0)) {
      const double dl2 = f0 / P.a.squaredNorm();
      s1 = s - dl2 * P.a;
      y1 = yy;
    } else {
      eps_v_p += dl * P.g.m(0);
      eps_q_p += P.inv.q > 0 ? shrink_q * dl * P.g.m(1) : 0.0;
    }
    s = s1;
    yy = y1;
  }
  return std::abs(yield_value_at(law, s, yy)) <= 1e3 * ftol;
}
}  // namespace detail

// ---------------------------------------------------------------------------
// Explicit substepping (Sloan, Abbo & Sheng 2001, modified Euler).
// ---------------------------------------------------------------------------
namespace detail {
/// The decisions of an explicit substepping run (elastic or plastic substep,
/// substep rejected or accepted, elastic part up to the surface or not), for
/// its consistent tangent: the perturbed increments of difference_tangent
/// take the same decisions and run the same step-size formulas, so the
/// differences see one smooth map (the step sizes follow the strain through
/// the error estimates) and not the jumps where the adaptive control decides
/// otherwise (~STOL |sigma| where the substep count changes: an O(1) error in
/// the differences before session 26). The first 4096 decisions (about 1000
/// substeps) are stored in place; a longer run stores the rest in a buffer of
/// its thread, which is reused, so it allocates only when a run is longer than
/// any before it on that thread (a replay only reads; a recording run never
/// nests another). Until session 27 a longer run was differenced without its
/// decisions, silently with the O(1) error above; now only a buffer that
/// cannot grow (out of memory: `overflow`, no exception) falls back to that.
struct SubstepDecisions {
  static constexpr std::size_t inline_capacity = 4096;
  std::array<bool, inline_capacity> taken_inline;
  std::vector<bool>* taken_beyond = nullptr;  // decisions inline_capacity, inline_capacity + 1, ...
  std::size_t size = 0;
  bool overflow = false;
  void push(bool taken) noexcept {
    if (overflow) return;
    if (size < inline_capacity) {
      taken_inline[size++] = taken;
      return;
    }
    try {
      static thread_local std::vector<bool> buffer;
      if (size == inline_capacity) {
        buffer.clear();
        taken_beyond = &buffer;
      }
      taken_beyond->push_back(taken);
      ++size;
    } catch (...) {  // std::bad_alloc
      overflow = true;
    }
  }
  bool operator[](std::size_t k) const { return k < inline_capacity ? taken_inline[k] : (*taken_beyond)[k - inline_capacity]; }
};

/// A replayed run (the perturbed updates of the tangent) that must accept a substep whose error
/// estimate R exceeds this multiple of STOL, where the run itself would reject it, fails instead:
/// the recorded decisions are then no discretisation of the perturbed increment to the run's
/// accuracy, and their differences are not the derivative of the update. Perturbations of 1e-7
/// change R by ~1e-3 of itself where the update is smooth in the strain (a replay accepts at most a
/// few per cent above STOL there); next to an equilibrium of a stiff mode they need not: at the
/// critical state of the default calibration's eq. (10) an isochoric shear increment leaves the
/// stress where it is (the run accepts a substep of the whole increment, R ~ 3e-4), while 1e-7 of
/// volumetric strain excites the mode (R ~ 5e-2, 52 substeps instead of 7). Replayed there, the
/// run's decisions gave a tangent 1.08 of max|D| off the update's differences (UMAT audit).
inline constexpr double replay_error_factor = 2.0;

/// The tangent's fallback where the run's own decisions do not replay (see replay_error_factor, or a
/// replay that fails): column j from the natural (adaptive) update at de + h e_j, recorded, and its
/// decisions replayed at de - h e_j (or the other way round where that replay fails), so that each
/// column differences one smooth map through the neighbouring updates, which are those a host's
/// differences see. Where neither side replays at the other, the column is the difference of the two
/// natural updates (it may cross a jump of ~STOL |sigma|: `smooth` set false). False (T unchanged)
/// if a natural perturbed update fails or a column is not finite.
template <class Run>
bool neighbour_difference_tangent(Run&& run, const Vector6& de, const IntegrationOptions& options, Matrix6& T,
                                  bool* smooth = nullptr) {
  IntegrationOptions o = options;
  o.tangent = TangentRequest::none;
  const double h = std::clamp(1e-3 * de.cwiseAbs().maxCoeff(), 1e-9, 1e-7);
  SubstepDecisions rec;
  bool all_smooth = true;
  Matrix6 Tn;
  for (int j = 0; j < 6; ++j) {
    Vector6 dp = de, dm = de;
    dp(j) += h;
    dm(j) -= h;
    // the natural update at `from` (recorded) and `to` with those decisions, or nothing
    auto pair = [&](const Vector6& from, const Vector6& to, Vector6& s_from, Vector6& s_to, bool& replayed) {
      rec.size = 0;
      rec.overflow = false;
      const Result a = run(from, o, nullptr, &rec);
      if (!is_success(a.status)) return false;
      s_from = a.stress;
      replayed = !rec.overflow;
      if (replayed) {
        const Result b = run(to, o, &rec, nullptr);
        replayed = is_success(b.status);
        if (replayed) s_to = b.stress;
      }
      return true;
    };
    Vector6 sp, sm;
    bool replayed = false;
    if (!pair(dp, dm, sp, sm, replayed)) return false;
    if (!replayed) {
      const Vector6 sp_natural = sp;
      if (!pair(dm, dp, sm, sp, replayed)) return false;
      if (!replayed) {  // sm is the natural update at dm
        sp = sp_natural;
        all_smooth = false;
      }
    }
    Tn.col(j) = (sp - sm) / (2 * h);
  }
  if (!all_finite(Tn)) return false;
  T = Tn;
  if (smooth) *smooth = all_smooth;
  return true;
}
}  // namespace detail

template <class Law>
Result explicit_substepping(const Law& law, const Vector6& stress_n, const StateVector& state_n,
                            const Vector6& strain_increment, const IntegrationOptions& options,
                            const detail::SubstepDecisions* replay = nullptr,
                            detail::SubstepDecisions* record_into = nullptr) {
  using namespace detail;
  const InvariantSet set = law.invariants;
  const double STOL = std::max(options.substep_tolerance, 1e-14);
  const double FTOL = std::max(options.yield_tolerance, 1e-12);
  constexpr double dT_min = 1e-9;
  const Vector6 dec = tensor::to_compression_positive(strain_increment);
  const double e_n = law.void_ratio(state_n);
  const double dev_total = volumetric_compression(strain_increment);
  auto e_at = [&](double T) { return void_ratio_after(e_n, T * dev_total); };

  Vector6 sc = tensor::to_compression_positive(stress_n);
  double y = std::log(law.p_x(state_n));
  double eps_v_p = 0, eps_q_p = 0;
  double T = 0, dT = 1;
  int nsub = 0;
  bool last_plastic = false;

  auto yield_at = [&](const Vector6& s, double yy) { return yield_value_at(law, s, yy); };  // tension: 1
  auto elastic_D = [&](const Vector6& s, double e) {
    const tensor::Invariants inv = tensor::invariants(s, set);
    const elasticity::Moduli m = law.moduli(std::max(inv.p, law.p_min), e);
    return tensor::isotropic_stiffness(m.K, m.G);
  };
  // consistent drift correction after each accepted plastic substep (detail::correct_drift)
  auto drift_correct = [&](Vector6& s, double& yy, double e) { return correct_drift(law, s, yy, e, FTOL, eps_v_p, eps_q_p); };

  // record the decisions when the tangent will be differenced; replay them on its perturbed increments
  // (record_into: a perturbed run of the tangent's neighbour differences records there instead)
  SubstepDecisions own_record;
  SubstepDecisions& record = record_into ? *record_into : own_record;
  const bool recording = !replay && (record_into || options.tangent == TangentRequest::consistent);
  std::size_t next = 0;
  bool replay_lost = false;  // the replay ran out of decisions
  auto decide = [&](bool natural) {
    if (replay) {
      if (next >= replay->size) {
        replay_lost = true;
        return natural;
      }
      return (*replay)[next++];
    }
    if (recording) record.push(natural);
    return natural;
  };

  while (T < 1.0 - 1e-14) {
    if (++nsub > options.max_substeps) return failure(stress_n, state_n, Status::max_iterations, 0.25, nsub);
    if (replay_lost) return failure(stress_n, state_n, Status::max_iterations, 0.25, nsub);
    // (every branch below is a decision that a replay takes as recorded)
    if (decide(dT >= 1.0 - T)) dT = 1.0 - T;
    dT = std::min(dT, 1.0 - T);
    const Vector6 de = dT * dec;
    const double e0 = e_at(T), e1 = e_at(T + dT);
    const double f0 = yield_at(sc, y);
    bool plastic = false;
    if (f0 > -FTOL) {
      const PointEval P = evaluate_point(law, sc, y, e0);
      plastic = P.a.dot(P.D * de) > 0 || f0 > FTOL;
    }
    if (!decide(plastic)) {
      // Modified Euler elastic step over alpha de (moduli following p).
      auto elastic_step = [&](double alpha, double& R_out) {
        const Vector6 da = alpha * de;
        const Vector6 d1 = elastic_D(sc, e0) * da;
        const Vector6 d2 = elastic_D(sc + d1, e_at(T + alpha * dT)) * da;
        const Vector6 se = sc + 0.5 * (d1 + d2);
        R_out = std::max(0.5 * (d2 - d1).norm() / std::max(se.norm(), law.p_min), 1e-16);
        return se;
      };
      double R;
      const Vector6 se = elastic_step(1.0, R);
      if (decide(R > STOL && dT > dT_min)) {  // error control first: the elastic part must be accurate too
        dT *= std::clamp(0.9 * std::sqrt(STOL / R), 0.1, 1.0);
        continue;
      }
      if (replay && R > replay_error_factor * STOL && dT > dT_min)  // a replay that leaves the update's accuracy
        return failure(stress_n, state_n, Status::max_iterations, 0.25, nsub);
      const double fe = yield_at(se, y);
      if (decide(fe <= FTOL)) {
        sc = se;
        T += dT;
        dT *= std::clamp(0.9 * std::sqrt(STOL / R), 0.1, 1.1);
        last_plastic = false;
        continue;
      }
      // elastic -> plastic within this substep: elastic fraction alpha by the
      // Pegasus method on the same (accurate) elastic map.
      double Ra;
      auto g = [&](double a) { return yield_at(elastic_step(a, Ra), y); };
      double a0 = 0, g0 = f0;
      if (g0 > -FTOL) {  // on the surface and unloading first: find a negative point
        a0 = -1;
        for (int j = 1; j <= 10; ++j) {
          const double gj = g(0.1 * j);
          if (gj < -FTOL) {
            a0 = 0.1 * j;
            g0 = gj;
            break;
          }
        }
      }
      double alpha = 0;
      if (a0 >= 0 && g0 < 0) alpha = std::clamp(pegasus(g, a0, 1.0, g0, fe, FTOL), 0.0, 1.0);
      if (decide(alpha > 0)) {
        if (!(alpha > 0)) return failure(stress_n, state_n, Status::max_iterations, 0.25, nsub);  // (a replay only)
        sc = elastic_step(alpha, Ra);
        T += alpha * dT;
        dT *= (1 - alpha);
        last_plastic = false;
        continue;
      }
      // no elastic part: plastic loading from here
    }
    // plastic modified Euler substep
    const PlasticRate k1 = plastic_rate(law, sc, y, e0, de, true);
    if (!k1.ok) return failure(stress_n, state_n, Status::max_iterations, 0.25, nsub);
    const PlasticRate k2 = plastic_rate(law, sc + k1.ds, y + k1.dy, e1, de, true);
    if (decide(!k2.ok)) {
      if (dT <= dT_min) return failure(stress_n, state_n, Status::max_iterations, 0.25, nsub);
      dT *= 0.25;
      continue;
    }
    if (!k2.ok) return failure(stress_n, state_n, Status::max_iterations, 0.25, nsub);  // (a replay only)
    const Vector6& ds1 = k1.ds;
    const Vector6& ds2 = k2.ds;
    const double dy1 = k1.dy, dy2 = k2.dy;
    Vector6 s_new = sc + 0.5 * (ds1 + ds2);
    double y_new = y + 0.5 * (dy1 + dy2);
    double R = std::max(0.5 * (ds2 - ds1).norm() / std::max(s_new.norm(), law.p_min), 0.5 * std::abs(dy2 - dy1));
    R = std::max(R, 1e-16);
    if (decide(!std::isfinite(R) || (R > STOL && dT > dT_min))) {
      if (!std::isfinite(R) && dT <= dT_min) return failure(stress_n, state_n, Status::max_iterations, 0.25, nsub);
      dT *= std::isfinite(R) ? std::clamp(0.9 * std::sqrt(STOL / R), 0.1, 1.0) : 0.1;
      continue;
    }
    if (!std::isfinite(R)) return failure(stress_n, state_n, Status::max_iterations, 0.25, nsub);  // (a replay only)
    if (replay && R > replay_error_factor * STOL && dT > dT_min)  // a replay that leaves the update's accuracy
      return failure(stress_n, state_n, Status::max_iterations, 0.25, nsub);
    eps_v_p += 0.5 * (k1.d_eps_v_p + k2.d_eps_v_p);
    eps_q_p += 0.5 * (k1.d_eps_q_p + k2.d_eps_q_p);
    if (!drift_correct(s_new, y_new, e1)) return failure(stress_n, state_n, Status::max_iterations, 0.25, nsub);
    sc = s_new;
    y = y_new;
    T += dT;
    dT *= std::clamp(0.9 * std::sqrt(STOL / R), 0.1, 1.1);
    last_plastic = true;
    if (!all_finite(sc)) return failure(stress_n, state_n, Status::max_iterations, 0.25, nsub);
  }
  // a replay must take every recorded decision and no more (replay_lost: it ran out in its last substep)
  if (replay && (replay_lost || next != replay->size)) return failure(stress_n, state_n, Status::max_iterations, 0.25, nsub);

  Result res;
  res.iterations = nsub;
  res.stress = -sc;
  res.plastic = eps_v_p != 0 || eps_q_p != 0;
  const double e_new = e_at(1.0);
  law.write_state(state_n, std::exp(y), eps_v_p, eps_q_p, e_new, res.state);
  if (options.tangent != TangentRequest::none) {
    const PointEval P = evaluate_point(law, sc, y, e_new);
    res.tangent = P.D;
    if (options.tangent != TangentRequest::elastic && last_plastic && P.denom > 0)
      res.tangent -= (P.D * P.b) * (P.a.transpose() * P.D) / P.denom;  // continuum D_ep
  }
  if (tensor::invariants(sc, set).p < law.p_min || !all_finite(res.stress) ||
      !all_finite(res.state, max_state_variables) || !all_finite(res.tangent))
    return failure(stress_n, state_n, Status::inadmissible_state, 0.25, nsub);
  if (options.tangent == TangentRequest::consistent && !replay && !record_into) {
    // differences of the update with this run's decisions (elastic runs too: D at the end state is
    // not the derivative of an update whose moduli follow p); where a perturbed replay fails or
    // leaves the update's accuracy (or the record could not grow), each column from one
    // perturbed run's decisions replayed at the other (neighbour_difference_tangent)
    const bool replayed = !record.overflow && difference_tangent(
        [&](const Vector6& d, const IntegrationOptions& o) { return explicit_substepping(law, stress_n, state_n, d, o, &record); },
        strain_increment, options, res.tangent);
    bool smooth = true;
    if (!replayed)
      neighbour_difference_tangent(
          [&](const Vector6& d, const IntegrationOptions& o, const SubstepDecisions* rp, SubstepDecisions* rec) {
            return explicit_substepping(law, stress_n, state_n, d, o, rp, rec);
          },
          strain_increment, options, res.tangent, &smooth);
    res.tangent_rough = !smooth;
  }
  return res;
}

// ---------------------------------------------------------------------------
// Forward Euler: one explicit step with D_ep, no error control, then the
// consistent drift correction back to the updated surface (detail::correct_drift,
// as after every substep of explicit substepping). The step's own drift
// before the correction, as a relative stress distance (below), is its error
// indicator: above forward_euler_drift_tolerance the result is flagged
// (converged_unreliable, step ratio < 1).
// ---------------------------------------------------------------------------
/// Drift tolerance of forward Euler: the largest first-order distance from the updated yield surface,
/// |f| / |df/dsigma| relative to max(p, p_min), that one step may drift
/// before its correction. The drift of a forward-Euler step is O(de^2), like
/// its local error, so PNEWDT = 0.9 sqrt(tol/distance) is the step the host
/// needs. |f| alone is no distance: f is scaled by p_x and, for eq. (10) as
/// written, its gradient is unbounded at the tip (docs/accuracy/fe_meshed.md,
/// session 7: fe_demo's isotropic step 6, |f| 1.05e-2 = distance 1.50e-2 p).
/// Sessions 1-6 tested |f| <= max(1e-6, yield tolerance) at the end without a
/// correction: every later call started off the surface and the test
/// ratcheted. The yield tolerance is now the correction's target only.
inline constexpr double forward_euler_drift_tolerance = 1e-2;

namespace detail {
/// |f| / (|df/dsigma| max(p, p_min)) at a compression-positive stress: the
/// first-order stress distance from the surface f = 0 at fixed p_x, relative
/// to p. df/dsigma = f_p dp/dsigma + f_q dq/dsigma (Mandel).
template <class Law>
double relative_drift_distance(const Law& law, const Vector6& s, double y, double f_value) {
  const tensor::Invariants inv = tensor::invariants(s, law.invariants);
  const double p = std::max(inv.p, law.p_min);
  const yield::Derivatives f = law.yield(p, inv.q, std::exp(y));
  const Vector6 a = f.gradient(0) * inv.dp + f.gradient(1) * inv.dq;
  const double grad = a.norm();
  if (!(grad > 0)) return f_value == 0 ? 0.0 : std::numeric_limits<double>::infinity();
  return std::abs(f_value) / (grad * p);
}
}  // namespace detail

template <class Law>
Result forward_euler(const Law& law, const Vector6& stress_n, const StateVector& state_n,
                     const Vector6& strain_increment, const IntegrationOptions& options) {
  using namespace detail;
  const InvariantSet set = law.invariants;
  const Vector6 sc_n = tensor::to_compression_positive(stress_n);
  const Vector6 dec = tensor::to_compression_positive(strain_increment);
  const double e_n = law.void_ratio(state_n);
  const double y_n = std::log(law.p_x(state_n));
  const double e_new = void_ratio_after(e_n, volumetric_compression(strain_increment));
  const PointEval P0 = evaluate_point(law, sc_n, y_n, e_n);
  const Vector6 sc_tr = sc_n + P0.D * dec;
  auto yield_at = [&](const Vector6& s) { return yield_value_at(law, s, y_n); };
  Result res;
  const double f_tr = yield_at(sc_tr);
  if (f_tr <= options.yield_tolerance) {
    res.stress = -sc_tr;
    law.write_state(state_n, std::exp(y_n), 0, 0, e_new, res.state);
    if (options.tangent != TangentRequest::none) res.tangent = P0.D;
    return res;
  }
  const double f0 = yield_at(sc_n);
  double alpha = 0;
  if (f0 < 0) alpha = pegasus([&](double a) { return yield_at(sc_n + a * (P0.D * dec)); }, 0.0, 1.0, f0, f_tr,
                              options.yield_tolerance);
  alpha = std::clamp(alpha, 0.0, 1.0);
  const Vector6 sc_a = sc_n + alpha * (P0.D * dec);
  const Vector6 de = (1 - alpha) * dec;
  const PlasticRate k = plastic_rate(law, sc_a, y_n, e_n, de, true);
  if (!k.ok) return failure(stress_n, state_n, Status::max_iterations, 0.25, 1);
  Vector6 sc = sc_a + k.ds;
  double y = y_n + k.dy;
  double eps_v_p = k.d_eps_v_p, eps_q_p = k.d_eps_q_p;
  // The tip fade's deviatoric relaxation is taken linearly implicit (the
  // W-step of plastic_rate, as in each substep of explicit substepping):
  // taken explicitly, its stiff mode (J ~ G_q dlambda/(eta_fade p) >> 1 for
  // any practical increment) made fe_demo's corner points ask PNEWDT 0.1-0.85
  // for increments down to 1e-7 of the isotropic step (session 7).
  // The step's own drift: f at the end minus f where the plastic part began
  // (on the surface after the elastic fraction, or the drift the start state
  // inherited), as a relative stress distance. The trial state was outside,
  // so this is measured and corrected even where the linearised loading
  // test gave no plastic flow (a·D de <= 0 at a kink of the surface, e.g.
  // dilation from the Cam-clay tip with a deviatoric increment: sessions 1-6
  // returned that end state, |f| 2e-2 outside, as an elastic step).
  const double f_end = yield_value_at(law, sc, y);
  // With it, the error indicator takes the stress the tip fade's W-step
  // changed (relative to p): where the fade's stiff mode is not resolved by
  // the increment (J >> 1) the step is first order in that mode whatever the
  // drift (a 1 % step from the tip, micro-dilatancy 3d: drift below 1e-2,
  // error 0.21 against explicit substepping at STOL 1e-8).
  const double drift =
      std::max(relative_drift_distance(law, sc, y, f_end - yield_value_at(law, sc_a, y_n)),
               k.stiff_change / std::max(tensor::invariants(sc, set).p, law.p_min));
  // The drift correction (at the end void ratio, to |f| <= the yield
  // tolerance): without it the drift of each step, O(de^2), is inherited by
  // the next call (sessions 1-6: fe_demo's isotropic calls all ended at
  // |f| 1.05e-2 and the old end test ratcheted, PNEWDT 0.88 however small the
  // increment). If it does not converge the step fails (as a substep of
  // explicit substepping does).
  if (!correct_drift(law, sc, y, e_new, std::max(options.yield_tolerance, 1e-12), eps_v_p, eps_q_p))
    return failure(stress_n, state_n, Status::max_iterations, 0.25, 1);
  const bool plastic = eps_v_p != 0 || eps_q_p != 0;
  res.stress = -sc;
  res.plastic = plastic;
  res.iterations = 1;
  law.write_state(state_n, std::exp(y), eps_v_p, eps_q_p, e_new, res.state);
  if (options.tangent != TangentRequest::none) {
    const PointEval P = evaluate_point(law, sc_a, y_n, e_n);
    res.tangent = P.D;
    if (options.tangent != TangentRequest::elastic && plastic && P.denom > 0)
      res.tangent -= (P.D * P.b) * (P.a.transpose() * P.D) / P.denom;  // continuum D_ep of the step
  }
  if (tensor::invariants(sc, set).p < law.p_min || !all_finite(res.stress) ||
      !all_finite(res.state, max_state_variables) || !all_finite(res.tangent))
    return failure(stress_n, state_n, Status::inadmissible_state, 0.25, 1);
  // No error control, but no silent failure either: a step whose own drift
  // exceeds the drift tolerance is usable (corrected) but flagged, with a
  // step ratio from the O(de^2) drift of one explicit step.
  const double tol = forward_euler_drift_tolerance;
  if (plastic && !(drift <= tol)) {
    res.status = Status::converged_unreliable;
    res.suggested_step_ratio = std::isfinite(drift) ? std::clamp(0.9 * std::sqrt(tol / drift), 0.1, 0.9) : 0.1;
  }
  if (options.tangent == TangentRequest::consistent && plastic) {
    difference_tangent(
        [&](const Vector6& d, const IntegrationOptions& o) { return forward_euler(law, stress_n, state_n, d, o); },
        strain_increment, options, res.tangent);
  }
  return res;
}

/// Checks the inputs and dispatches to the requested integrator.
template <class Law>
Result integrate(const Law& law, const Vector6& stress_n, const StateVector& state_n, std::size_t n_state,
                 const Vector6& strain_increment, const IntegrationOptions& options) {
  using namespace detail;
  if (!all_finite(stress_n) || !all_finite(strain_increment) || !all_finite(state_n, n_state))
    return failure(stress_n.allFinite() ? stress_n : Vector6::Zero(), state_n, Status::non_finite_input, 0.5);
  if (!law.admissible(state_n)) return failure(stress_n, state_n, Status::inadmissible_state, 0.5);
  switch (options.integrator) {
    case IntegratorKind::implicit_backward_euler:
      return implicit_backward_euler(law, stress_n, state_n, strain_increment, options);
    case IntegratorKind::explicit_substepping:
      return explicit_substepping(law, stress_n, state_n, strain_increment, options);
    case IntegratorKind::forward_euler:
      return forward_euler(law, stress_n, state_n, strain_increment, options);
  }
  return failure(stress_n, state_n, Status::max_iterations, 0.5);
}

}  // namespace microplast::integrators
