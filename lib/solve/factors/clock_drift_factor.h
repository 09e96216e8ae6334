// The clock link of the tightly-coupled mode: consecutive epochs' receiver
// clocks c_0, c_1 [m] joined by the drift d_0 [m/s] shared by the systems,
// over dt with the clock's random walk sigma_m = sigma_c sqrt(dt):
//
//   r = (c_1 - c_0 - d_0 dt) / sigma_m
//   dr/dc_0 = -1 / sigma_m,  dr/dc_1 = 1 / sigma_m,  dr/dd_0 = -dt / sigma_m
//
// (random walks on d and on the height use ScalarDifferenceCost).
#ifndef PGLOC_SOLVE_FACTORS_CLOCK_DRIFT_FACTOR_H_
#define PGLOC_SOLVE_FACTORS_CLOCK_DRIFT_FACTOR_H_

#include <ceres/sized_cost_function.h>

namespace pgloc {

// Blocks: c_0 (1), c_1 (1), d_0 (1). Residuals: 1.
class ClockDriftCost : public ceres::SizedCostFunction<1, 1, 1, 1> {
 public:
  ClockDriftCost(double dt_s, double sigma_m)
      : dt_s_(dt_s), sigma_m_(sigma_m) {}

  // sigma_m: the clock's random walk over dt, sigma_c sqrt(dt) [m].
  static ClockDriftCost* Create(double dt_s, double sigma_m) {
    return new ClockDriftCost(dt_s, sigma_m);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    residuals[0] =
        (parameters[1][0] - parameters[0][0] - parameters[2][0] * dt_s_) /
        sigma_m_;
    if (jacobians != nullptr) {
      if (jacobians[0] != nullptr) jacobians[0][0] = -1.0 / sigma_m_;
      if (jacobians[1] != nullptr) jacobians[1][0] = 1.0 / sigma_m_;
      if (jacobians[2] != nullptr) jacobians[2][0] = -dt_s_ / sigma_m_;
    }
    return true;
  }

 private:
  const double dt_s_;
  const double sigma_m_;
};

}  // namespace pgloc

#endif  // PGLOC_SOLVE_FACTORS_CLOCK_DRIFT_FACTOR_H_
