// A pseudorange of a non-reference system (GLONASS, Galileo, BeiDou) under
// the tightly-coupled mode's `isb` clock model (TightOptions::clock_model):
// one receiver clock c per epoch shared by all systems, and one constant
// inter-system bias b_s per non-reference system for the whole drive (as
// libRSF's AddInterSystemBiasModel). The range's clock is their sum,
//
//   c_s = c + b_s,
//
// and the factor is any pseudorange cost f(pose, h, c_s) of this directory
// (PseudorangeCost, MaxMixturePseudorangeCost, MaxSumMixturePseudorangeCost:
// blocks pose (3), height (1), clock (1)) evaluated at that sum:
//
//   r(pose, h, c, b_s) = f(pose, h, c + b_s)
//   dr/dpose = df/dpose,  dr/dh = df/dh,  dr/dc = dr/db_s = df/dc_s
//
// (analytic: the inner cost's own Jacobians, the clock column used twice).
// So one definition of each range model serves both clock models; the
// reference system's ranges (GPS) use f directly on c.
//
// With two bias blocks (`isb_sat` with a tie, TightOptions::
// isb_sat_tie_sigma_m: the system bias b and the satellite's offset o_s)
// the clock is c + b + o_s and the column serves all three blocks.
#ifndef PGLOC_SOLVE_FACTORS_INTER_SYSTEM_BIAS_FACTOR_H_
#define PGLOC_SOLVE_FACTORS_INTER_SYSTEM_BIAS_FACTOR_H_

#include <ceres/cost_function.h>
#include <glog/logging.h>

#include <memory>
#include <vector>

namespace pgloc {

// Blocks: pose (3), height (1), receiver clock c (1), then `bias_blocks`
// (1 or 2) additive biases of 1 each. Residuals: the inner cost's. Owns
// the inner cost.
class InterSystemBiasCost : public ceres::CostFunction {
 public:
  explicit InterSystemBiasCost(ceres::CostFunction* inner, int bias_blocks = 1)
      : inner_(inner), bias_blocks_(bias_blocks) {
    const std::vector<int32_t>& sizes = inner_->parameter_block_sizes();
    CHECK(sizes.size() == 3 && sizes[0] == 3 && sizes[1] == 1 && sizes[2] == 1)
        << "InterSystemBiasCost wraps a (pose, height, clock) cost";
    CHECK(bias_blocks == 1 || bias_blocks == 2) << bias_blocks;
    set_num_residuals(inner_->num_residuals());
    *mutable_parameter_block_sizes() = {3, 1, 1, 1};
    if (bias_blocks == 2) mutable_parameter_block_sizes()->push_back(1);
  }

  // Takes ownership of `inner`.
  static InterSystemBiasCost* Create(ceres::CostFunction* inner,
                                     int bias_blocks = 1) {
    return new InterSystemBiasCost(inner, bias_blocks);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int last = 2 + bias_blocks_;  // the last clock-like block
    double clock = 0.0;
    for (int b = 2; b <= last; ++b) clock += parameters[b][0];
    const double* inner_parameters[3] = {parameters[0], parameters[1], &clock};
    if (jacobians == nullptr)
      return inner_->Evaluate(inner_parameters, residuals, nullptr);
    // The clock column is needed for c, for a bias, or for several.
    const int m = num_residuals();
    double clock_column[8];
    CHECK_LE(m, 8);
    double* inner_jacobians[3] = {jacobians[0], jacobians[1], nullptr};
    bool want_clock = false;
    for (int b = 2; b <= last; ++b) want_clock |= jacobians[b] != nullptr;
    if (want_clock) inner_jacobians[2] = clock_column;
    if (!inner_->Evaluate(inner_parameters, residuals, inner_jacobians))
      return false;
    for (int b = 2; b <= last; ++b) {
      if (jacobians[b] == nullptr) continue;
      for (int r = 0; r < m; ++r) jacobians[b][r] = clock_column[r];
    }
    return true;
  }

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  int bias_blocks_;
};

}  // namespace pgloc

#endif  // PGLOC_SOLVE_FACTORS_INTER_SYSTEM_BIAS_FACTOR_H_
