// The pose graph as a ceres::Problem with the factors of lib/solve/factors/
// (MakeEdgeFactor, DensePriorFactor): used by Levenberg-Marquardt
// (ceres::Solve) and by the marginalisation's linearisation. The own
// Gauss-Newton (lib/solve/gauss_newton.h) evaluates the same cost functions
// with its own linear algebra.
#ifndef PGLOC_SOLVE_CERES_PROBLEM_H_
#define PGLOC_SOLVE_CERES_PROBLEM_H_

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <array>
#include <vector>

#include "graph/pose_graph.h"
#include "solve/marginal_prior.h"

namespace pgloc {

// Parameter blocks copied out of the graph: one (x, y, yaw) per node.
struct CeresProblemState {
  // Every node's translation is stored relative to `shift` (UTM metres are
  // ~1e6: Ceres' relative parameter tolerance would otherwise stop after a
  // step of metres). Relative poses, and so every residual, are unchanged
  // by a common shift, including edges from the fixed origin.
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  std::vector<std::array<double, 3>> blocks;
  std::vector<double*> free_blocks;
  std::vector<int> free_sizes;  // 3 (pose) or 1 (bias)
  std::vector<int> free_nodes;
};

// Problem options the builder expects (it hands manifolds to the problem).
ceres::Problem::Options CeresProblemOptions();

// The shift is the first free pose node's translation.
void InitCeresBlocks(const PoseGraph& graph, CeresProblemState* state);

// One edge's residual block (none when both its nodes are fixed).
void AddEdgeResidual(const PoseGraph& graph, const Edge& e,
                     CeresProblemState* state, ceres::Problem* problem);

// A dense prior's residual block (none when it has no rows).
void AddPriorResidual(const PoseGraph& graph, const MarginalPrior& prior,
                      CeresProblemState* state, ceres::Problem* problem);

// Manifolds, and the free blocks in node order.
void FinishCeresProblem(const PoseGraph& graph, CeresProblemState* state,
                        ceres::Problem* problem);

// Copies the free blocks back into the graph's nodes.
void CopyCeresStateToGraph(const CeresProblemState& state, PoseGraph* graph);

}  // namespace pgloc

#endif  // PGLOC_SOLVE_CERES_PROBLEM_H_
