#pragma once
// Whether the rows of a mixed stress/strain constraint Jacobian are independent, judged on rows of
// one scale. A host that controls some stress and some strain components solves J d = r with
// J = A C + B (stress rows A carry the stiffness C, 1e5 .. 1e16 Pa and more; strain rows B
// coefficients of size 1). Eigen's rank test on J itself counts a pivot only above ~6 eps of the
// largest, so once the stiffness passes ~1e15 the strain rows' pivots read as zero and independent
// constraints are refused (session 32: microplast-point refused mcc_example.json's drained_triaxial
// from p0 = 1e13 Pa as "not independent"). Dividing each row by its largest |entry| changes no
// row's independence, so the test below is scale-free; at the usual scales it takes the decisions
// of the test on J. Used by microplast-point's global Newton (material/driver) and by the
// reference solution of microplast-accuracy (material/accuracy/src/reference.cpp).
#include <Eigen/Dense>

namespace microplast {

/// (6 x 6, Mandel components; an Eigen expression converts to the matrix.)
inline bool rows_independent(const Eigen::Matrix<double, 6, 6>& J) {
  if (!J.allFinite()) return false;
  Eigen::Matrix<double, 6, 6> S = J;
  for (int i = 0; i < 6; ++i) {
    const double m = S.row(i).cwiseAbs().maxCoeff();
    if (!(m > 0)) return false;  // a row of zeros controls nothing
    S.row(i) /= m;
  }
  return Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>>(S).rank() == 6;
}

}  // namespace microplast
