#pragma once
// Common form of every yield function and plastic potential of the library
// (TFEL's three orders: value, gradient, Hessian).
//
// All of them are homogeneous of degree 0 in (p, q, p_x): they are written as
// F(r, t) with r = p/p_x and t = q/p_x, so the value is dimensionless and
// its scale does not change as the surface hardens. `lift` turns the
// derivatives with respect to (r, t) into derivatives with respect to
// (p, q, p_x), which the integrators use. Compression-positive p.
#include <Eigen/Core>

namespace microplast::yield {

/// F(r, t) and its derivatives with respect to r = p/p_x and t = q/p_x.
struct ScaledValue {
  double F = 0, Fr = 0, Ft = 0, Frr = 0, Frt = 0, Ftt = 0;
};

/// f(p, q, p_x) with gradient and Hessian in the variables (p, q, p_x).
struct Derivatives {
  double value = 0;
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();  ///< (df/dp, df/dq, df/dp_x)
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();   ///< symmetric
};

/// Chain rule for a degree-0 homogeneous f(p, q, p_x) = F(p/p_x, q/p_x):
///   f_p = F_r/p_x, f_q = F_t/p_x, f_x = -(r F_r + t F_t)/p_x = -S/p_x,
///   f_pp = F_rr/p_x^2, f_pq = F_rt/p_x^2, f_qq = F_tt/p_x^2,
///   f_px = -(r F_rr + t F_rt + F_r)/p_x^2, f_qx = -(r F_rt + t F_tt + F_t)/p_x^2,
///   f_xx = (2 S + r^2 F_rr + 2 r t F_rt + t^2 F_tt)/p_x^2.
/// (ix = 1/p_x, computed once by the caller: one division per evaluation)
inline Derivatives lift(const ScaledValue& s, double r, double t, double ix) {
  Derivatives d;
  const double ix2 = ix * ix;
  const double S = r * s.Fr + t * s.Ft;
  d.value = s.F;
  d.gradient << s.Fr * ix, s.Ft * ix, -S * ix;
  const double hpx = -(r * s.Frr + t * s.Frt + s.Fr) * ix2;
  const double hqx = -(r * s.Frt + t * s.Ftt + s.Ft) * ix2;
  const double hxx = (2 * S + r * r * s.Frr + 2 * r * t * s.Frt + t * t * s.Ftt) * ix2;
  d.hessian << s.Frr * ix2, s.Frt * ix2, hpx,
               s.Frt * ix2, s.Ftt * ix2, hqx,
               hpx, hqx, hxx;
  return d;
}

/// Evaluates a yield function type Y (with `ScaledValue scaled(r, t) const`)
/// at (p, q, p_x).
template <class Y>
Derivatives evaluate(const Y& y, double p, double q, double p_x) {
  const double ix = 1.0 / p_x, r = p * ix, t = q * ix;
  return lift(y.scaled(r, t), r, t, ix);
}

}  // namespace microplast::yield
