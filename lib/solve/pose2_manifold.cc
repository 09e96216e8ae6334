#include "solve/pose2_manifold.h"

#include <Eigen/Eigenvalues>

#include "common/angles.h"
#include "solve/relative_pose_error.h"

namespace pgloc {

bool Pose2Manifold::Plus(const double* x, const double* delta,
                         double* x_plus_delta) const {
  x_plus_delta[0] = x[0] + delta[0];
  x_plus_delta[1] = x[1] + delta[1];
  x_plus_delta[2] = WrapAngle(x[2] + delta[2]);
  return true;
}

bool Pose2Manifold::PlusJacobian(const double*, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(jacobian)
      .setIdentity();
  return true;
}

bool Pose2Manifold::Minus(const double* y, const double* x,
                          double* y_minus_x) const {
  y_minus_x[0] = y[0] - x[0];
  y_minus_x[1] = y[1] - x[1];
  y_minus_x[2] = WrapAngle(y[2] - x[2]);
  return true;
}

bool Pose2Manifold::MinusJacobian(const double*, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(jacobian)
      .setIdentity();
  return true;
}

Eigen::Matrix3d SqrtInformation(const Eigen::Matrix3d& information) {
  const Eigen::Matrix3d sym = 0.5 * (information + information.transpose());
  if (sym.isDiagonal(0.0)) {
    return sym.diagonal().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(sym);
  const Eigen::Vector3d d = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  // S = D^(1/2) V^T  =>  S^T S = V D V^T = Ω.
  return d.asDiagonal() * es.eigenvectors().transpose();
}

}  // namespace pgloc
