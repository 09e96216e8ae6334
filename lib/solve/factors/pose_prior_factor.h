// A diagonal prior on one pose, heading wrapped: the start of an online
// estimate (a weak heading, so a car standing still at the start has one).
// With s = 1 / sigma per component:
//
//   r = ( s_x (x - x0),  s_y (y - y0),  s_θ wrap(θ - θ0) ),   dr/dX = diag(s)
#ifndef PGLOC_SOLVE_FACTORS_POSE_PRIOR_FACTOR_H_
#define PGLOC_SOLVE_FACTORS_POSE_PRIOR_FACTOR_H_

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "common/angles.h"

namespace pgloc {

// Blocks: X (3). Residuals: 3.
class PosePriorCost : public ceres::SizedCostFunction<3, 3> {
 public:
  PosePriorCost(const double prior[3], const Eigen::Vector3d& sqrt_diag)
      : prior_{prior[0], prior[1], prior[2]}, sqrt_diag_(sqrt_diag) {}

  // sigma: (x_m, y_m, yaw_rad) standard deviations.
  static PosePriorCost* Create(const double prior[3],
                               const Eigen::Vector3d& sigma) {
    return new PosePriorCost(prior, sigma.cwiseInverse());
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* x = parameters[0];
    residuals[0] = sqrt_diag_.x() * (x[0] - prior_[0]);
    residuals[1] = sqrt_diag_.y() * (x[1] - prior_[1]);
    residuals[2] = sqrt_diag_.z() * WrapAngle(x[2] - prior_[2]);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      double* j = jacobians[0];
      for (int i = 0; i < 9; ++i) j[i] = 0.0;
      j[0] = sqrt_diag_.x();
      j[4] = sqrt_diag_.y();
      j[8] = sqrt_diag_.z();
    }
    return true;
  }

 private:
  const double prior_[3];
  const Eigen::Vector3d sqrt_diag_;
};

}  // namespace pgloc

#endif  // PGLOC_SOLVE_FACTORS_POSE_PRIOR_FACTOR_H_
