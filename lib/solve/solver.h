// Global optimisation of a PoseGraph with Ceres (section 6: "optimise the
// entire pose graph offline"). Solver state is copied out of the graph into
// parameter blocks and back.
#ifndef PGLOC_SOLVE_SOLVER_H_
#define PGLOC_SOLVE_SOLVER_H_

#include <string>
#include <vector>

#include "common/range.h"
#include "common/status.h"
#include "graph/pose_graph.h"
#include "solve/marginal_prior.h"

namespace pgloc {

enum class SolverMethod {
  // Undamped Gauss-Newton as in g2o (the paper's solver): every step is
  // taken; normal equations by sparse LDL^T in the graph's time order
  // (SolverOptions::ordering).
  kGaussNewton,
  // Ceres' Levenberg-Marquardt trust region, sparse normal Cholesky
  // (SuiteSparse): rejects steps that raise the cost, so it converges from
  // initial guesses where plain Gauss-Newton diverges.
  kLevenbergMarquardt,
};
StatusOr<SolverMethod> ParseSolverMethod(const std::string& text);
std::string SolverMethodName(SolverMethod method);

struct SolverOptions {
  SolverMethod method = SolverMethod::kGaussNewton;  // the paper's
  int max_iterations = 100;                          // iterations
  // Converged when the relative cost decrease of an iteration is below this.
  double function_tolerance = 1e-9;  // relative, unitless
  // ... or the largest step component is below this (m or rad).
  double step_tolerance = 1e-7;
  // Diverged when the cost exceeds this multiple of the initial cost.
  double divergence_factor = 1e6;
  int num_threads = 1;  // fixed for reproducible results
  // Gauss-Newton: order of the normal equations' elimination.
  // kTime: the graph's own order (newest variable first, up-looking sparse
  // LDL^T, solve/sparse_cholesky.h): on time-ordered pose graphs a
  // chain elimination with linear fill and memory walked in order. kAmd:
  // CHOLMOD's AMD ordering and simplicial LL^T (what one-off solves used
  // before; kept for comparison, `pgloc bench`).
  enum class Ordering { kTime, kAmd };
  Ordering ordering = Ordering::kTime;
  // Gauss-Newton: evaluate the cost after the last step (for the report).
  // The hopping window's single iteration per batch does not need it.
  bool evaluate_final_cost = true;
  // Gauss-Newton: when the undamped steps find no cost below their best
  // within 10 steps (they oscillate) or the cost stops being finite, go back
  // to the best state and continue as Levenberg-Marquardt (a step that
  // raises the cost undone and retried damped). Until then the steps are
  // undamped Gauss-Newton's (the paper's, configs/paper.flags), to the last
  // bit, climbs included. Needs the cost after each step: the hopping
  // window's single step per batch (evaluate_final_cost false) is never
  // damped. Measured: without it, a car parked for the whole log never
  // converges (its heading is unobservable and the undamped step turns it
  // by radians; README, "Measured defaults").
  bool damping = true;
  bool IsValid(std::string* error) const;
};

// Valid ranges of SolverOptions' fields (IsValid, the command line, --help).
// A global solve converges in 4-10 iterations; 10,000 bounds a run's time.
struct SolverRanges {
  static constexpr ValueRange max_iterations{1.0, 10000.0, ""};
};

// How a solve ended (as ceres::TerminationType).
enum class SolverTermination {
  // A tolerance was met: a minimum, to tolerance.
  kConvergence,
  // Stopped without meeting a tolerance (max_iterations, or no damped step
  // lowers the cost): the state is finite and written back, not a minimum.
  kNoConvergence,
  // Singular normal equations, a non-finite state or cost, divergence, or
  // invalid options: the graph is left as it was.
  kFailure,
};
std::string SolverTerminationName(SolverTermination termination);

struct SolverReport;
// Sets report->termination and the two flags derived from it (converged,
// usable).
void SetTermination(SolverTermination termination, SolverReport* report);

struct SolverReport {
  std::string method;
  SolverTermination termination = SolverTermination::kFailure;
  int iterations = 0;
  double initial_cost = 0.0;  // 1/2 sum r^T r, as Ceres reports it
  double final_cost = 0.0;
  double time_s = 0.0;
  // From `termination` (SetTermination), for the callers that only ask
  // these: converged = kConvergence, usable = not kFailure (Ceres'
  // IsSolutionUsable).
  bool converged = false;
  bool usable = false;
  bool diverged = false;
  // Gauss-Newton with damping: steps undone (the undamped ones since the
  // best state when they stalled, and damped ones that raised the cost), and
  // steps taken damped; 0 and 0 where undamped Gauss-Newton converged.
  int rejected_steps = 0;
  int damped_steps = 0;
  std::string message;
  int num_parameters = 0;
  int num_residuals = 0;
  // Gauss-Newton only: where time_s went, s (for `pgloc bench`). setup:
  // taking the graph in and laying out H; linearize: residuals, Jacobians
  // and J^T J, J^T r (every evaluation, the last one cost only); analyse:
  // ordering and symbolic factorisation; factorize: the numeric one; solve:
  // the triangular solves and the state update.
  double setup_s = 0.0;
  double linearize_s = 0.0;
  double analyse_s = 0.0;
  double factorize_s = 0.0;
  double solve_s = 0.0;
  // Gauss-Newton only: minor page faults during the solve (first touches of
  // the freshly allocated system: a cost per byte that a small problem
  // re-using warm heap memory does not pay).
  long page_faults = 0;
};

// Optimises every non-fixed node of `graph` in place. Gauss-Newton runs on
// lib/solve/gauss_newton.h (analytic Jacobians, sparse LDL^T); Levenberg-
// Marquardt on ceres::Solve.
SolverReport SolvePoseGraph(const SolverOptions& options, PoseGraph* graph);

// The same with extra dense priors on the graph's nodes (the hopping
// window's marginalisation prior, lib/solve/marginalization.h).
SolverReport SolvePoseGraph(const SolverOptions& options,
                            const std::vector<MarginalPrior>& priors,
                            PoseGraph* graph);

}  // namespace pgloc

#endif  // PGLOC_SOLVE_SOLVER_H_
