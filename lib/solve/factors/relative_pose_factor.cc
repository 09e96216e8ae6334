#include "solve/factors/relative_pose_factor.h"

#include <Eigen/Eigenvalues>

namespace pgloc {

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
