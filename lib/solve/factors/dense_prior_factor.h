// The dense Gaussian prior on some nodes (the marginalisation prior of
// lib/solve/marginalization.h, MarginalPrior): with x stacked over the
// prior's nodes (3 values for a pose, 1 for a bias) and ⊟ the pose
// manifold's Minus (heading difference wrapped),
//
//   r = S (x ⊟ x0) + r0,   dr/dx_k = S(:, columns of node k)
//
// (d wrap(θ - θ0)/dθ = 1). The one definition for the Ceres problem
// (ceres_problem.cc, the marginalisation's linearisation) and the own
// Gauss-Newton.
#ifndef PGLOC_SOLVE_FACTORS_DENSE_PRIOR_FACTOR_H_
#define PGLOC_SOLVE_FACTORS_DENSE_PRIOR_FACTOR_H_

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <vector>

#include "solve/marginal_prior.h"

namespace pgloc {

// One parameter block per node of the prior, in its order. Residuals: the
// rows of its S.
class DensePriorFactor : public ceres::CostFunction {
 public:
  // `shift_m`: the solver's state stores translations relative to it
  // (CeresProblemState::shift); x0 is absolute (UTM).
  DensePriorFactor(const MarginalPrior& prior, const Eigen::Vector2d& shift_m);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  const std::vector<int> sizes_;
  Eigen::VectorXd x0_;  // translations relative to the solver's shift
  const Eigen::MatrixXd sqrt_information_;
  const Eigen::VectorXd offset_;
};

}  // namespace pgloc

#endif  // PGLOC_SOLVE_FACTORS_DENSE_PRIOR_FACTOR_H_
