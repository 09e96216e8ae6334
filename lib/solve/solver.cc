#include "solve/solver.h"

#include <ceres/ceres.h>

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "solve/pose2_manifold.h"
#include "solve/relative_pose_error.h"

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

bool SolverOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(function_tolerance > 0)) return fail("function_tolerance must be > 0");
  if (!(step_tolerance > 0)) return fail("step_tolerance must be > 0");
  if (!(divergence_factor > 1)) return fail("divergence_factor must be > 1");
  if (num_threads < 1) return fail("num_threads must be >= 1");
  return true;
}

namespace {

using Clock = std::chrono::steady_clock;

// Parameter blocks copied out of the graph: one (x, y, yaw) per node.
struct ProblemState {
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

// Ceres owns the returned loss (Problem default ownership).
ceres::LossFunction* MakeLoss(const Edge& e) {
  // Ceres' scale a acts on the squared norm s: Huber is quadratic up to
  // s = a^2, so a is in sigmas of the whitened residual.
  switch (e.loss) {
    case LossKind::kNone: return nullptr;
    case LossKind::kHuber: return new ceres::HuberLoss(e.loss_scale);
    case LossKind::kCauchy: return new ceres::CauchyLoss(e.loss_scale);
  }
  return nullptr;
}

void BuildProblem(const PoseGraph& graph, ProblemState* state,
                  ceres::Problem* problem) {
  state->blocks.resize(graph.nodes.size());
  for (const Node& n : graph.nodes) {
    if (!n.fixed && n.kind != NodeKind::kBias) {
      state->shift = n.world_T_node.Translation();
      break;
    }
  }
  for (size_t i = 0; i < graph.nodes.size(); ++i) {
    const Node& n = graph.nodes[i];
    const Pose2& p = n.world_T_node;
    state->blocks[i] = n.kind == NodeKind::kBias
                           ? std::array<double, 3>{n.value, 0.0, 0.0}
                           : std::array<double, 3>{p.x_m - state->shift.x(),
                                                   p.y_m - state->shift.y(),
                                                   p.yaw_rad};
  }
  auto block = [&](int id) { return state->blocks[id].data(); };
  auto fixed_pose = [&](int id) {
    return Pose2(state->blocks[id][0], state->blocks[id][1], state->blocks[id][2]);
  };
  for (const Edge& e : graph.edges) {
    const bool from_fixed = graph.nodes[e.from].fixed;
    const bool to_fixed = graph.nodes[e.to].fixed;
    if (e.kind == EdgeKind::kBiasPrior) {
      problem->AddResidualBlock(
          ScalarPriorCost::Create(e.from_T_to.x_m, e.information(0, 0)), nullptr,
          block(e.to));
      continue;
    }
    if (e.kind == EdgeKind::kBiasWalk) {
      problem->AddResidualBlock(ScalarDifferenceCost::Create(0.0, e.information(0, 0)),
                                nullptr, block(e.from), block(e.to));
      continue;
    }
    if (e.bias >= 0) {
      problem->AddResidualBlock(
          OdometryWithBiasCost::Create(e.from_T_to, e.duration_s, e.information),
          nullptr, block(e.from), block(e.to), block(e.bias));
      if (from_fixed) problem->SetParameterBlockConstant(block(e.from));
      if (to_fixed) problem->SetParameterBlockConstant(block(e.to));
      continue;
    }
    if (to_fixed && from_fixed) continue;  // nothing to optimise
    if (from_fixed) {
      problem->AddResidualBlock(
          RelativePoseFromFixedCost::Create(fixed_pose(e.from), e.from_T_to,
                                            e.information),
          MakeLoss(e), block(e.to));
    } else {
      problem->AddResidualBlock(
          RelativePoseCost::Create(e.from_T_to, e.information), MakeLoss(e),
          block(e.from), block(e.to));
      if (to_fixed) problem->SetParameterBlockConstant(block(e.to));
    }
  }
  for (size_t i = 0; i < graph.nodes.size(); ++i) {
    double* b = state->blocks[i].data();
    if (!problem->HasParameterBlock(b)) continue;
    const bool scalar = graph.nodes[i].kind == NodeKind::kBias;
    if (!scalar) problem->SetManifold(b, new Pose2Manifold);
    if (!graph.nodes[i].fixed) {
      state->free_blocks.push_back(b);
      state->free_sizes.push_back(scalar ? 1 : 3);
      state->free_nodes.push_back(static_cast<int>(i));
    }
  }
}

bool AllFinite(const ProblemState& s) {
  for (size_t i = 0; i < s.free_blocks.size(); ++i)
    for (int k = 0; k < s.free_sizes[i]; ++k)
      if (!std::isfinite(s.free_blocks[i][k])) return false;
  return true;
}

// Undamped Gauss-Newton on Ceres' Jacobian; the normal equations
// J^T J dx = -J^T r are solved by CHOLMOD.
void GaussNewton(const SolverOptions& o, ceres::Problem* problem,
                 ProblemState* state, SolverReport* report) {
  ceres::Problem::EvaluateOptions eval;
  eval.parameter_blocks = state->free_blocks;
  eval.num_threads = o.num_threads;
  Pose2Manifold manifold;
  Eigen::CholmodSimplicialLLT<Eigen::SparseMatrix<double>> llt;
  bool analysed = false;
  double cost = 0.0;
  std::vector<double> residuals;
  ceres::CRSMatrix crs;
  problem->Evaluate(eval, &cost, &residuals, nullptr, &crs);
  report->initial_cost = cost;
  report->final_cost = cost;
  for (int it = 0; it < o.max_iterations; ++it) {
    Eigen::Map<const Eigen::SparseMatrix<double, Eigen::RowMajor>> jac(
        crs.num_rows, crs.num_cols, static_cast<int>(crs.values.size()),
        crs.rows.data(), crs.cols.data(), crs.values.data());
    const Eigen::SparseMatrix<double> jt = jac.transpose();
    const Eigen::SparseMatrix<double> h = jt * jac;
    const Eigen::VectorXd g =
        jt * Eigen::Map<const Eigen::VectorXd>(residuals.data(),
                                               static_cast<int>(residuals.size()));
    if (!analysed) {
      llt.analyzePattern(h);
      analysed = true;
    }
    llt.factorize(h);
    if (llt.info() != Eigen::Success) {
      report->message = "normal equations are singular (rank-deficient graph)";
      return;
    }
    const Eigen::VectorXd dx = llt.solve(-g);
    double step_max = 0.0;
    int offset = 0;
    for (size_t b = 0; b < state->free_blocks.size(); ++b) {
      double* x = state->free_blocks[b];
      const int size = state->free_sizes[b];
      double next[3];
      if (size == 3) {
        manifold.Plus(x, dx.data() + offset, next);
      } else {
        next[0] = x[0] + dx[offset];
      }
      for (int k = 0; k < size; ++k) {
        step_max = std::max(step_max, std::abs(dx[offset + k]));
        x[k] = next[k];
      }
      offset += size;
    }
    ++report->iterations;
    if (!AllFinite(*state)) {
      report->diverged = true;
      report->message = "state became non-finite";
      return;
    }
    if (it + 1 == o.max_iterations && !o.evaluate_final_cost) {
      report->final_cost = std::numeric_limits<double>::quiet_NaN();
      report->message = "reached max_iterations (final cost not evaluated)";
      return;
    }
    const double previous = cost;
    problem->Evaluate(eval, &cost, &residuals, nullptr, &crs);
    report->final_cost = cost;
    if (!std::isfinite(cost) || !AllFinite(*state)) {
      report->diverged = true;
      report->message = "cost or state became non-finite";
      return;
    }
    if (cost > o.divergence_factor * std::max(report->initial_cost, 1e-12)) {
      report->diverged = true;
      report->message = "cost grew beyond the divergence factor";
      return;
    }
    const double decrease = (previous - cost) / std::max(previous, 1e-300);
    if (step_max < o.step_tolerance ||
        (decrease >= 0.0 && decrease < o.function_tolerance)) {
      report->converged = true;
      report->message = step_max < o.step_tolerance
                            ? "step below step_tolerance"
                            : "cost decrease below function_tolerance";
      return;
    }
  }
  report->message = "reached max_iterations";
}

void LevenbergMarquardt(const SolverOptions& o, ceres::Problem* problem,
                        SolverReport* report) {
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
  ceres::Solve(so, problem, &summary);
  report->initial_cost = summary.initial_cost;
  report->final_cost = summary.final_cost;
  report->iterations = static_cast<int>(summary.iterations.size()) - 1;
  report->converged = summary.termination_type == ceres::CONVERGENCE;
  report->usable = summary.IsSolutionUsable();
  report->message = summary.message;
}

}  // namespace

SolverReport SolvePoseGraph(const SolverOptions& options, PoseGraph* graph) {
  SolverReport report;
  report.method = SolverMethodName(options.method);
  std::string why;
  if (!options.IsValid(&why)) {
    report.message = "invalid solver options: " + why;
    return report;
  }
  const auto start = Clock::now();
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ProblemState state;
  BuildProblem(*graph, &state, &problem);
  report.num_parameters = 0;
  for (int size : state.free_sizes) report.num_parameters += size;
  report.num_residuals = problem.NumResiduals();
  if (state.free_blocks.empty()) {
    report.message = "nothing to optimise";
    report.converged = report.usable = true;
    return report;
  }
  if (options.method == SolverMethod::kGaussNewton) {
    GaussNewton(options, &problem, &state, &report);
    report.usable = !report.diverged && AllFinite(state) &&
                    report.message.rfind("normal equations", 0) != 0;
  } else {
    LevenbergMarquardt(options, &problem, &report);
  }
  if (report.usable) {
    for (size_t k = 0; k < state.free_nodes.size(); ++k) {
      const double* b = state.free_blocks[k];
      Node& n = graph->nodes[state.free_nodes[k]];
      if (n.kind == NodeKind::kBias) {
        n.value = b[0];
      } else {
        n.world_T_node = Pose2(b[0] + state.shift.x(), b[1] + state.shift.y(), b[2]);
      }
    }
  }
  report.time_s =
      std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace pgloc
