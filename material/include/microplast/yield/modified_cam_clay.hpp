#pragma once
// Modified Cam-clay, eq. (12): f = q^2 + M^2 (p^2 - p_x p) = 0,
// scaled by p_x^2 so that it is dimensionless:
//   F(r, t) = t^2 + M^2 r (r - 1),  r = p/p_x, t = q/p_x.
// Smooth everywhere; the gradient at the tips (p = 0, p = p_x) is finite.
#include "microplast/yield/yield_function.hpp"

namespace microplast::yield {

struct ModifiedCamClay {
  double M;  ///< critical-state stress ratio q/p

  ScaledValue scaled(double r, double t) const {
    const double M2 = M * M;
    return {t * t + M2 * r * (r - 1), M2 * (2 * r - 1), 2 * t, 2 * M2, 0.0, 2.0};
  }
};

}  // namespace microplast::yield
