#include "solve/solver.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <chrono>

#include "solve/ceres_problem.h"
#include "solve/gauss_newton.h"

namespace pgloc {

StatusOr<SolverMethod> ParseSolverMethod(const std::string& text) {
  if (text == "gn" || text == "gauss-newton") return SolverMethod::kGaussNewton;
  if (text == "lm" || text == "levenberg-marquardt")
    return SolverMethod::kLevenbergMarquardt;
  return InvalidArgumentError("unknown solver '" + text + "' (expected gn|lm)");
}

std::string SolverMethodName(SolverMethod method) {
  return method == SolverMethod::kGaussNewton ? "gn" : "lm";
}

std::string SolverTerminationName(SolverTermination termination) {
  switch (termination) {
    case SolverTermination::kConvergence:
      return "convergence";
    case SolverTermination::kNoConvergence:
      return "no_convergence";
    case SolverTermination::kFailure:
      return "failure";
  }
  return "failure";
}

void SetTermination(SolverTermination termination, SolverReport* report) {
  report->termination = termination;
  report->converged = termination == SolverTermination::kConvergence;
  report->usable = termination != SolverTermination::kFailure;
}

bool SolverOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!CheckRange("max_iterations", max_iterations,
                  SolverRanges::max_iterations, error)) {
    return false;
  }
  if (!(function_tolerance > 0)) return fail("function_tolerance must be > 0");
  if (!(step_tolerance > 0)) return fail("step_tolerance must be > 0");
  if (!(divergence_factor > 1)) return fail("divergence_factor must be > 1");
  if (num_threads < 1) return fail("num_threads must be >= 1");
  return true;
}

namespace {

using Clock = std::chrono::steady_clock;

void LevenbergMarquardt(const SolverOptions& o,
                        const std::vector<MarginalPrior>& priors,
                        PoseGraph* graph, SolverReport* report) {
  ceres::Problem problem(CeresProblemOptions());
  CeresProblemState state;
  InitCeresBlocks(*graph, &state);
  for (const Edge& e : graph->edges)
    AddEdgeResidual(*graph, e, &state, &problem);
  for (const MarginalPrior& p : priors)
    AddPriorResidual(*graph, p, &state, &problem);
  FinishCeresProblem(*graph, &state, &problem);
  report->num_parameters = 0;
  for (int size : state.free_sizes) report->num_parameters += size;
  report->num_residuals = problem.NumResiduals();
  if (state.free_blocks.empty()) {
    report->message = "nothing to optimise";
    report->converged = report->usable = true;
    return;
  }
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = o.function_tolerance;
  so.parameter_tolerance = o.step_tolerance;
  so.num_threads = o.num_threads;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  report->initial_cost = summary.initial_cost;
  report->final_cost = summary.final_cost;
  report->iterations = static_cast<int>(summary.iterations.size()) - 1;
  switch (summary.termination_type) {
    case ceres::CONVERGENCE:
    case ceres::USER_SUCCESS:
      SetTermination(SolverTermination::kConvergence, report);
      break;
    case ceres::NO_CONVERGENCE:
      SetTermination(SolverTermination::kNoConvergence, report);
      break;
    case ceres::FAILURE:
    case ceres::USER_FAILURE:
      SetTermination(SolverTermination::kFailure, report);
      break;
  }
  // Ceres' own word on usability (the same three cases).
  CHECK_EQ(report->usable, summary.IsSolutionUsable());
  report->message = summary.message;
  if (report->usable) CopyCeresStateToGraph(state, graph);
}

}  // namespace

SolverReport SolvePoseGraph(const SolverOptions& options, PoseGraph* graph) {
  return SolvePoseGraph(options, {}, graph);
}

SolverReport SolvePoseGraph(const SolverOptions& options,
                            const std::vector<MarginalPrior>& priors,
                            PoseGraph* graph) {
  if (options.method == SolverMethod::kGaussNewton) {
    // A graph solved once: the forward substitution fused into the
    // factorisation (sparse_cholesky.h; the hopping window keeps it apart).
    GaussNewtonSolver gn(options.ordering,
                         /*fuse_forward_substitution=*/true);
    gn.Extend(*graph);
    for (const MarginalPrior& p : priors) gn.AddPrior(p);
    return gn.Solve(options, graph);
  }
  SolverReport report;
  report.method = SolverMethodName(options.method);
  std::string why;
  if (!options.IsValid(&why)) {
    report.message = "invalid solver options: " + why;
    return report;
  }
  const auto start = Clock::now();
  LevenbergMarquardt(options, priors, graph, &report);
  report.time_s = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace pgloc
