// A dense Gaussian prior on some nodes of a pose graph (the marginalisation
// prior of lib/solve/marginalization.h), shared by the solvers.
#ifndef PGLOC_SOLVE_MARGINAL_PRIOR_H_
#define PGLOC_SOLVE_MARGINAL_PRIOR_H_

#include <Eigen/Core>
#include <vector>

namespace pgloc {

// r = sqrt_information * (x ⊟ x0) + offset,
// x stacked over `nodes` (3 values for a pose, 1 for a bias node, in order).
struct MarginalPrior {
  std::vector<int> nodes;  // node ids in the graph the prior belongs to
  std::vector<int> sizes;  // per node: 3 (x_m, y_m, yaw_rad) or 1 (rad/s)
  Eigen::VectorXd x0;      // linearisation point, stacked, absolute UTM
  Eigen::MatrixXd sqrt_information;     // rows = residuals, cols = sum(sizes)
  Eigen::VectorXd offset;               // r at x = x0
  int dimension() const;                // sum(sizes)
  Eigen::MatrixXd Information() const;  // S^T S
  Eigen::VectorXd Gradient() const;     // S^T r0
};

}  // namespace pgloc

#endif  // PGLOC_SOLVE_MARGINAL_PRIOR_H_
