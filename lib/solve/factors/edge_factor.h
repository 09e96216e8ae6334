// The one Edge -> factor dispatch: which cost function, which robust loss
// and which nodes (parameter blocks) an edge of a PoseGraph becomes. The
// Ceres problem (ceres_problem.cc) and the own Gauss-Newton
// (gauss_newton.cc) both build their residual blocks with it.
//
//   kBiasPrior              ScalarPriorCost(mean = Z.x, ω = Ω(0,0)) on `to`
//   kBiasWalk               ScalarDifferenceCost(0, Ω(0,0)) on from, to
//   odometry with bias >= 0 OdometryBiasFactor on from, to, bias
//   every other edge        RelativePoseFactor on from, to, with its loss
//                           (none when both nodes are fixed)
//
// Fixed nodes are parameter blocks held constant.
#ifndef PGLOC_SOLVE_FACTORS_EDGE_FACTOR_H_
#define PGLOC_SOLVE_FACTORS_EDGE_FACTOR_H_

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>

#include <array>
#include <memory>
#include <optional>

#include "graph/pose_graph.h"

namespace pgloc {

struct EdgeFactor {
  std::unique_ptr<ceres::CostFunction> cost;
  std::unique_ptr<ceres::LossFunction> loss;  // null: plain least squares
  std::array<int, 3> nodes = {-1, -1, -1};    // node ids, one per block
  int num_nodes = 0;
};

// Ceres' scale a acts on the squared norm s: Huber is quadratic up to
// s = a^2, so a is in sigmas of the whitened residual. Null for kNone.
std::unique_ptr<ceres::LossFunction> MakeLoss(LossKind kind, double scale);

// Nothing for an edge between two fixed nodes (nothing to optimise).
std::optional<EdgeFactor> MakeEdgeFactor(const PoseGraph& graph, const Edge& e);

}  // namespace pgloc

#endif  // PGLOC_SOLVE_FACTORS_EDGE_FACTOR_H_
