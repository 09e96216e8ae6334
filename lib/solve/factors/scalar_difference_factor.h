// A random walk between two scalar states (the yaw-rate bias walk of G3; in
// the tightly-coupled mode the height's and the clock drift's walks):
//
//   r = sqrt(ω) (b_j - b_i - mean),   dr/db_i = -sqrt(ω),  dr/db_j = sqrt(ω)
#ifndef PGLOC_SOLVE_FACTORS_SCALAR_DIFFERENCE_FACTOR_H_
#define PGLOC_SOLVE_FACTORS_SCALAR_DIFFERENCE_FACTOR_H_

#include <ceres/sized_cost_function.h>

#include <cmath>

namespace pgloc {

// Blocks: b_i (1), b_j (1). Residuals: 1.
class ScalarDifferenceCost : public ceres::SizedCostFunction<1, 1, 1> {
 public:
  ScalarDifferenceCost(double mean, double sqrt_information)
      : mean_(mean), sqrt_information_(sqrt_information) {}

  // ω (the information, 1 / sigma^2), not its square root.
  static ScalarDifferenceCost* Create(double mean, double information) {
    return new ScalarDifferenceCost(mean, std::sqrt(information));
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    residuals[0] =
        sqrt_information_ * (parameters[1][0] - parameters[0][0] - mean_);
    if (jacobians != nullptr) {
      if (jacobians[0] != nullptr) jacobians[0][0] = -sqrt_information_;
      if (jacobians[1] != nullptr) jacobians[1][0] = sqrt_information_;
    }
    return true;
  }

 private:
  const double mean_;
  const double sqrt_information_;
};

}  // namespace pgloc

#endif  // PGLOC_SOLVE_FACTORS_SCALAR_DIFFERENCE_FACTOR_H_
