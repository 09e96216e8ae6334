// Marginalisation of pose-graph nodes into a dense Gaussian prior (beyond
// the paper, issue 11; Merfels & Stachniss, the paper's ref. [21]).
//
// The factors that touch the nodes being dropped (D) are linearised at the
// current estimate: cost(δ) ≈ c + g^T δ + 1/2 δ^T H δ over the tangent
// deltas δ of D and of the free nodes those factors also touch (the Markov
// blanket, K). Eliminating D gives the marginal on K,
//
//   H_m = H_kk - H_kd H_dd^-1 H_dk,   g_m = g_k - H_kd H_dd^-1 g_d,
//
// written as a residual r = S (x ⊟ x0) + r0 with S^T S = H_m and
// S^T r0 = g_m (S = Λ^½ V^T from the eigen-decomposition of H_m; directions
// with an eigenvalue below a floor carry no information and are dropped).
// For SE(2) nodes x ⊟ x0 is Pose2Manifold::Minus (x, y additive, yaw
// wrapped), the chart the solver steps in; bias nodes are 1-D.
#ifndef PGLOC_SOLVE_MARGINALIZATION_H_
#define PGLOC_SOLVE_MARGINALIZATION_H_

#include <ceres/cost_function.h>
#include <ceres/problem.h>

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

#include "common/status.h"
#include "graph/pose_graph.h"
#include "solve/marginal_prior.h"
#include "solve/solver.h"

namespace pgloc {

struct MarginalizationOptions {
  // Eigenvalues of the marginal information below this fraction of the
  // largest one are clamped to zero (rank deficiency), unitless.
  double relative_eigenvalue_floor = 1e-10;
  bool IsValid(std::string* error) const;
};

// The prior itself, MarginalPrior, is in solve/marginal_prior.h.

// The information form of a Gaussian over stacked tangent deltas:
// cost(δ) = const + gradient^T δ + 1/2 δ^T information δ.
struct LinearSystem {
  Eigen::MatrixXd information;
  Eigen::VectorXd gradient;
};

// Dense Schur complement onto the indices `keep` (in the given order) of the
// system (h, g); the other indices are eliminated. Their block must be
// positive definite (CHECKed): a programmer error otherwise.
LinearSystem SchurComplement(const Eigen::MatrixXd& h, const Eigen::VectorXd& g,
                             const std::vector<int>& keep);

// The same for a sparse h whose first `num_dropped` indices are eliminated
// (sparse Cholesky of the dropped block, dense result on the rest). Fails
// when the dropped block is not positive definite.
StatusOr<LinearSystem> SchurComplementSparse(
    const Eigen::SparseMatrix<double>& h, const Eigen::VectorXd& g,
    int num_dropped);

// Linearisation + elimination, the one copy (MarginalizeNodes, the
// tightly-coupled online window): the residual blocks of `problem`
// linearised at its parameter blocks' current values (Jacobian columns:
// `drop`, then `keep`, tangent sizes in that order), H = J^T J, g = J^T r,
// and the dropped columns eliminated (SchurComplementSparse). Fails when
// the problem cannot be evaluated or the dropped block is singular.
StatusOr<LinearSystem> LinearizeAndEliminate(ceres::Problem* problem,
                                             const std::vector<double*>& drop,
                                             const std::vector<double*>& keep);

// One factor of a fold (the tightly-coupled online window's slide): its
// cost and loss (not owned; the loss may be null) on `blocks`, its cost
// multiplied by `weight` (> 0), so it adds weight J^T J and weight J^T r.
// A factor left out of the fold is simply not passed (issue 18, fifth
// attempt: the ranges the mixture classifies reflected).
struct FoldTerm {
  ceres::CostFunction* cost = nullptr;
  ceres::LossFunction* loss = nullptr;
  std::vector<double*> blocks;
  double weight = 1.0;  // [-], > 0
};

// LinearizeAndEliminate of `terms` at their blocks' current values; the
// blocks in `pose_blocks` step on Pose2Manifold. A term of weight 1 enters
// as it is (bit for bit the unweighted fold). Every block of `drop` and
// `keep` must be touched by a term (CHECKed).
StatusOr<LinearSystem> FoldTerms(const std::vector<FoldTerm>& terms,
                                 const std::vector<double*>& drop,
                                 const std::vector<double*>& keep,
                                 const std::vector<double*>& pose_blocks);

// The Schur complement of a dense system onto the indices `keep` with the
// other block pseudo-inverted (eigenvalues below `relative_floor` times the
// largest treated as zero), for a block that may be singular: a prior's
// states integrated out of it (TightOptions::fold_out_clock).
LinearSystem IntegrateOut(const LinearSystem& system,
                          const std::vector<int>& keep,
                          double relative_floor = 1e-10);

// A random walk on state `index` of the Gaussian `system`: x_i + n with
// n ~ N(0, variance), in information form without inverting H (Woodbury):
// H' = H - H e e^T H / (1 / variance + e^T H e), g' likewise. Variance 0
// leaves it unchanged (TightOptions::fold_isb_walk_m_per_sqrt_s).
void AddRandomWalk(int index, double variance, LinearSystem* system);

// S and r0 of the prior for the system (see the file comment).
void FactorInformation(const LinearSystem& system,
                       const MarginalizationOptions& options,
                       Eigen::MatrixXd* sqrt_information,
                       Eigen::VectorXd* offset);

// The dense prior factor of `prior` (solve/factors/dense_prior_factor.h),
// one parameter block per node (pose blocks use Pose2Manifold). `shift_m` is
// subtracted from the pose translations of x0, as the solver stores
// translations relative to a shift (see solver.cc).
ceres::CostFunction* MakeMarginalPriorCost(const MarginalPrior& prior,
                                           const Eigen::Vector2d& shift_m);

struct MarginalizationResult {
  MarginalPrior prior;           // on the blanket (ids in `graph`); may be
                                 // empty (no nodes) if nothing touches D
  std::vector<int> kept_priors;  // indices of `priors` not touching D
  int dropped_factors = 0;       // edges and priors eliminated
};

// Marginalises the free nodes `drop` of `graph` out of the edges and
// `priors` that touch them, linearised at the nodes' current values.
// Fixed nodes are constants. Fails (Status) when the linearised dropped
// block is singular (e.g. an unobservable dropped node).
StatusOr<MarginalizationResult> MarginalizeNodes(
    const PoseGraph& graph, const std::vector<MarginalPrior>& priors,
    const std::vector<int>& drop, const MarginalizationOptions& options);

// SolvePoseGraph with extra dense priors on the graph's nodes (now the
// priors overload of SolvePoseGraph, solver.h; kept for its callers).
SolverReport SolvePoseGraphWithPriors(const SolverOptions& options,
                                      const std::vector<MarginalPrior>& priors,
                                      PoseGraph* graph);

}  // namespace pgloc

#endif  // PGLOC_SOLVE_MARGINALIZATION_H_
