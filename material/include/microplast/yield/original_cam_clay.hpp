#pragma once
// Original Cam-clay, eq. (11): f = q/p - M ln(p_x/p) = 0.
//   F(r, t) = t/r + M ln r,  defined for r > 0.
// The surface has a corner at the tip (r = 1, t = 0): normals (M, +-1)
// there; the integrators treat q = 0 as the vertex of the cone q = c|s|.
// The integrators keep p >= p_min > 0 (tension guard).
#include <cmath>

#include "microplast/yield/yield_function.hpp"

namespace microplast::yield {

struct OriginalCamClay {
  double M;

  ScaledValue scaled(double r, double t) const {
    const double ir = 1.0 / r;
    return {t * ir + M * std::log(r), -t * ir * ir + M * ir, ir, 2 * t * ir * ir * ir - M * ir * ir, -ir * ir,
            0.0};
  }
};

}  // namespace microplast::yield
