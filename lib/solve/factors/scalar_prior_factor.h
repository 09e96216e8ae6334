// A prior on one scalar state (the yaw-rate bias's prior in G3; in the
// tightly-coupled mode the height's and the clocks' priors):
//
//   r = sqrt(ω) (b - mean),   dr/db = sqrt(ω)
#ifndef PGLOC_SOLVE_FACTORS_SCALAR_PRIOR_FACTOR_H_
#define PGLOC_SOLVE_FACTORS_SCALAR_PRIOR_FACTOR_H_

#include <ceres/sized_cost_function.h>

#include <cmath>

namespace pgloc {

// Blocks: b (1). Residuals: 1.
class ScalarPriorCost : public ceres::SizedCostFunction<1, 1> {
 public:
  ScalarPriorCost(double mean, double sqrt_information)
      : mean_(mean), sqrt_information_(sqrt_information) {}

  // ω (the information, 1 / sigma^2), not its square root.
  static ScalarPriorCost* Create(double mean, double information) {
    return new ScalarPriorCost(mean, std::sqrt(information));
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    residuals[0] = sqrt_information_ * (parameters[0][0] - mean_);
    if (jacobians != nullptr && jacobians[0] != nullptr)
      jacobians[0][0] = sqrt_information_;
    return true;
  }

 private:
  const double mean_;
  const double sqrt_information_;
};

}  // namespace pgloc

#endif  // PGLOC_SOLVE_FACTORS_SCALAR_PRIOR_FACTOR_H_
