// Undamped Gauss-Newton on a pose graph (the paper's solver, as in g2o),
// the one implementation behind SolvePoseGraph (with or without dense
// priors) and the hopping window.
//
// Residuals and Jacobians come from the factors of lib/solve/factors/ (the
// same ceres::CostFunction objects, built by the same MakeEdgeFactor, as the
// Ceres problem's residual blocks), robust losses applied as Ceres'
// Corrector does. The normal equations J^T J dx = -J^T r
// are assembled in place into a fixed sparse pattern (upper triangle, every
// factor knows where its blocks go) and solved by a back end of
// sparse_cholesky.h: an up-looking LDL^T on H stored in its elimination
// order, the graph's time order (SolverOptions::Ordering::kTime), or
// CHOLMOD's simplicial LL^T with its own ordering (kAmd). Solve reports a
// SolverTermination. The problem
// persists across solves: a graph that only grows (the hopping window adds
// nodes and edges between updates) is extended in place, and the layout and
// the symbolic factorisation are redone only when the pattern changed (new
// variables or new pairs of them).
#ifndef PGLOC_SOLVE_GAUSS_NEWTON_H_
#define PGLOC_SOLVE_GAUSS_NEWTON_H_

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <vector>

#include "graph/pose_graph.h"
#include "solve/marginal_prior.h"
#include "solve/solver.h"

namespace pgloc {

class GaussNewtonSolver {
 public:
  // ordering: kTime, newest variable first (the reverse of the order they
  // were first met), H stored in that order and factorised without
  // permutation (SparseLdl): on the hopping window's time-ordered graphs a
  // chain elimination (a GNSS node goes before its vehicle node, a bias
  // state after the vehicle nodes of its segment) with linear fill. kAmd:
  // CHOLMOD's AMD (on pose graphs its analysis grows faster than the graph,
  // callgrind: 1730x the instructions for 127x the nodes, and its
  // permutation scatters the chain over memory; kept to compare).
  // fuse_forward_substitution (kTime only): for a graph solved once
  // (SolvePoseGraph), one pass over L fewer per iteration; its sums run in
  // another order, so steps differ from the unfused ones in the last bits
  // (the hopping window keeps it off).
  explicit GaussNewtonSolver(
      SolverOptions::Ordering ordering = SolverOptions::Ordering::kAmd,
      bool fuse_forward_substitution = false);
  ~GaussNewtonSolver();
  GaussNewtonSolver(const GaussNewtonSolver&) = delete;
  GaussNewtonSolver& operator=(const GaussNewtonSolver&) = delete;

  // Takes in the nodes and edges of `graph` added since the last call (all
  // of them on the first). Between calls the graph may only grow: existing
  // nodes keep their kind and fixed flag, existing edges stay, and existing
  // nodes' values are not re-read (the solver's state is the newer one).
  void Extend(const PoseGraph& graph);
  // A dense prior on nodes already taken in (ids in that graph).
  void AddPrior(const MarginalPrior& prior);

  // Gauss-Newton from the current state (the graph's values when they were
  // taken in, or the last solve's). On a usable result the free nodes are
  // written back into `graph`; otherwise the state is reset to the graph's
  // values. Extends with `graph` first.
  SolverReport Solve(const SolverOptions& options, PoseGraph* graph);

  // Generic states and factors, for a problem that is not a PoseGraph (the
  // tightly-coupled online window, solve/tight_coupling.h): a state is a
  // pose (3 values, x_m, y_m, yaw_rad, stepped on Pose2Manifold) or a scalar
  // (1 value); a factor is a cost function of lib/solve/factors/ (not owned:
  // the caller keeps it, and its loss, alive while the factor is in) on any
  // number of states, in its parameter block order. A solver is fed either
  // this way or by Extend, not both. New states and factors only extend
  // the layout, as Extend does; RemoveFactors and SetFixed change what is
  // free, so the next solve lays H out again (the symbolic analysis too).
  int AddState(int size, const double* value, bool fixed = false);
  // Returns the factor's handle (0, 1, ... in the order added).
  int AddFactor(const ceres::CostFunction* cost,
                const ceres::LossFunction* loss,
                const std::vector<int>& states);
  void RemoveFactors(const std::vector<int>& handles);
  void SetFixed(int state, bool fixed);
  const double* state(int id) const;
  void SetState(int id, const double* value);  // a fixed state, or before
                                               // its first solve
  int num_states() const;
  int num_factors() const;  // in the problem now
  // Solves the generic problem from its current state. monotone: damped
  // from the first step, every step that raises the cost undone
  // (Levenberg-Marquardt as Ceres runs it, lambda from 1e-4); otherwise the
  // StepControl of Solve (undamped first). On an unusable result the state
  // is reset to the one before the call.
  SolverReport SolveStates(const SolverOptions& options, bool monotone);

  int num_parameters() const;
  int num_residuals() const;

  // For tests: the normal equations at the current state, dense, over the
  // free nodes in `column_nodes` order (3 columns per pose, 1 per bias;
  // state ids for the generic problem).
  void Linearization(Eigen::MatrixXd* h, Eigen::VectorXd* g, double* cost,
                     std::vector<int>* column_nodes);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pgloc

#endif  // PGLOC_SOLVE_GAUSS_NEWTON_H_
