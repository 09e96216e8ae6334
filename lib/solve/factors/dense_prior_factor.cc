#include "solve/factors/dense_prior_factor.h"

#include <glog/logging.h>

#include "common/angles.h"

namespace pgloc {

DensePriorFactor::DensePriorFactor(const MarginalPrior& prior,
                                   const Eigen::Vector2d& shift_m)
    : sizes_(prior.sizes),
      x0_(prior.x0),
      sqrt_information_(prior.sqrt_information),
      offset_(prior.offset) {
  CHECK_EQ(x0_.size(), prior.dimension());
  CHECK_EQ(sqrt_information_.cols(), prior.dimension());
  CHECK_EQ(offset_.size(), sqrt_information_.rows());
  CHECK_GT(sqrt_information_.rows(), 0);
  int o = 0;
  for (int size : sizes_) {
    CHECK(size == 3 || size == 1);
    if (size == 3) {
      x0_[o] -= shift_m.x();
      x0_[o + 1] -= shift_m.y();
    }
    mutable_parameter_block_sizes()->push_back(size);
    o += size;
  }
  set_num_residuals(static_cast<int>(sqrt_information_.rows()));
}

bool DensePriorFactor::Evaluate(double const* const* parameters,
                                double* residuals, double** jacobians) const {
  Eigen::VectorXd delta(x0_.size());
  int o = 0;
  for (size_t k = 0; k < sizes_.size(); ++k) {
    for (int i = 0; i < sizes_[k]; ++i)
      delta[o + i] = parameters[k][i] - x0_[o + i];
    if (sizes_[k] == 3) delta[o + 2] = WrapAngle(delta[o + 2]);
    o += sizes_[k];
  }
  const int m = num_residuals();
  Eigen::Map<Eigen::VectorXd>(residuals, m) =
      sqrt_information_ * delta + offset_;
  if (jacobians != nullptr) {
    o = 0;
    for (size_t k = 0; k < sizes_.size(); ++k) {
      if (jacobians[k] != nullptr) {
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                 Eigen::RowMajor>>(jacobians[k], m, sizes_[k]) =
            sqrt_information_.middleCols(o, sizes_[k]);
      }
      o += sizes_[k];
    }
  }
  return true;
}

}  // namespace pgloc
