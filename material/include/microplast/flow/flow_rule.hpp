#pragma once
// Flow rules: the plastic strain-rate direction in (p, q),
//   d eps_v^p = dlambda m_p,   d eps_q^p = dlambda m_q,
// where eps_v^p and eps_q^p are the strains conjugate to p and q of the
// invariant set (plane_2d: eps_v = eps_1 + eps_3, eps_q = (eps_1 - eps_3)/2;
// 3d: eps_v = tr eps, eps_q = sqrt(2/3)|e|), with the derivatives of m with
// respect to (p, q, p_x) that the implicit Jacobian needs.
#include <Eigen/Core>

#include "microplast/yield/yield_function.hpp"

namespace microplast::flow {

struct Direction {
  Eigen::Vector2d m = Eigen::Vector2d::Zero();                    ///< (m_p, m_q)
  Eigen::Matrix<double, 2, 3> dm = Eigen::Matrix<double, 2, 3>::Zero();  ///< d(m_p, m_q)/d(p, q, p_x)
};

/// A deviatoric flow linear in q, m_q = q w(p, p_x) (modified Cam-clay:
/// w = 2/p_x^2): w and its partial derivatives (integrators/return_mapping.hpp).
struct DeviatoricFlowFactor {
  double w, dw_dp, dw_dpx;
};

/// Associated flow: m = (df/dp, df/dq), dm = rows 0, 1 of the yield Hessian.
inline Direction associated(const yield::Derivatives& f) {
  Direction d;
  d.m = f.gradient.head<2>();
  d.dm = f.hessian.topRows<2>();
  return d;
}

}  // namespace microplast::flow
