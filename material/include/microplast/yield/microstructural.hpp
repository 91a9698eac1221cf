#pragma once
// The microstructural yield function, eq. (10):
//   f = q/p - kappa (p_x/p - 1)^n = 0.
//
// As written (MicrostructuralAsWritten) it is defined for p <= p_x only and
// its p-derivative is infinite at the tip p = p_x when n < 1; it is kept
// for the comparison charts and the zero-set test.
//
// The integrators use the equivalent smooth form (REFERENCES.md §0 item 10),
// obtained by solving eq. (10) for p_x:
//   g = p + p^(1-1/n) (q/kappa)^(1/n) - p_x = 0,
// divided by p_x (dimensionless):
//   F(r, t) = r + r^a (t/kappa)^b - 1,  a = 1 - 1/n, b = 1/n,
// defined for all r > 0 (including p > p_x, where F > 0) and with a finite
// gradient (1, 0)/p_x at the tip. For 1/2 < n < 1 the curvature is still
// infinite at q = 0 (the surface meets the p axis like q ~ (p_x - p)^n):
// F_tt ~ t^(b-2) is evaluated with t floored at t_floor. As p -> 0 with
// q > 0, F -> +inf (the surface reaches the origin tangentially to q);
// r is floored at r_floor.
#include <algorithm>
#include <cmath>

#include "microplast/yield/yield_function.hpp"

namespace microplast::yield {

struct MicrostructuralSmooth {
  double kappa;  ///< kappa of eq. (10)
  double n;      ///< n of eq. (10)
  static constexpr double t_floor = 1e-12;
  static constexpr double r_floor = 1e-12;

  ScaledValue scaled(double r, double t) const {
    r = std::max(r, r_floor);
    t = std::max(t, 0.0);
    const double a = 1.0 - 1.0 / n, b = 1.0 / n;
    const double ra = std::pow(r, a);
    const double w = std::pow(t / kappa, b);  // (t/kappa)^b
    ScaledValue s;
    s.F = r + ra * w - 1.0;
    s.Fr = 1.0 + a * ra / r * w;
    s.Frr = a * (a - 1.0) * ra / (r * r) * w;
    const double tt = std::max(t, t_floor);
    const double wt = t >= t_floor ? w : std::pow(tt / kappa, b);
    s.Ft = t > 0 ? ra * b * w / t : 0.0;  // b > 1: -> 0 at t = 0
    s.Frt = t > 0 ? a * ra / r * b * w / t : 0.0;
    s.Ftt = ra * b * (b - 1.0) * wt / (tt * tt);
    return s;
  }
};

struct MicrostructuralAsWritten {
  double kappa;
  double n;

  /// Valid for 0 < r < 1; at r >= 1 the bracket is taken as 0 (value only,
  /// derivatives of the bracket set to 0): eq. (10) is not defined there.
  ScaledValue scaled(double r, double t) const {
    const double ir = 1.0 / r;
    const double u = ir - 1.0;
    ScaledValue s;
    if (u <= 0) {
      s.F = t * ir;
      s.Fr = -t * ir * ir;
      s.Ft = ir;
      s.Frr = 2 * t * ir * ir * ir;
      s.Frt = -ir * ir;
      return s;
    }
    const double un = std::pow(u, n);
    s.F = t * ir - kappa * un;
    s.Fr = -t * ir * ir + kappa * n * un / u * ir * ir;
    s.Ft = ir;
    s.Frr = 2 * t * ir * ir * ir - kappa * n * (n - 1) * un / (u * u) * ir * ir * ir * ir -
            2 * kappa * n * un / u * ir * ir * ir;
    s.Frt = -ir * ir;
    s.Ftt = 0.0;
    return s;
  }
};

}  // namespace microplast::yield
