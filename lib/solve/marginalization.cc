#include "solve/marginalization.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <Eigen/CholmodSupport>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "common/angles.h"
#include "solve/pose2_manifold.h"
#include "solve/relative_pose_error.h"

namespace pgloc {

bool MarginalizationOptions::IsValid(std::string* error) const {
  if (!(relative_eigenvalue_floor >= 0.0 && relative_eigenvalue_floor < 1.0)) {
    if (error) *error = "relative_eigenvalue_floor must be in [0, 1)";
    return false;
  }
  return true;
}

int MarginalPrior::dimension() const {
  int n = 0;
  for (int s : sizes) n += s;
  return n;
}

Eigen::MatrixXd MarginalPrior::Information() const {
  return sqrt_information.transpose() * sqrt_information;
}

Eigen::VectorXd MarginalPrior::Gradient() const {
  return sqrt_information.transpose() * offset;
}

LinearSystem SchurComplement(const Eigen::MatrixXd& h, const Eigen::VectorXd& g,
                             const std::vector<int>& keep) {
  const int n = static_cast<int>(h.rows());
  CHECK_EQ(h.cols(), n);
  CHECK_EQ(g.size(), n);
  std::vector<bool> kept(n, false);
  for (int k : keep) {
    CHECK(k >= 0 && k < n && !kept[k]) << "bad or repeated keep index " << k;
    kept[k] = true;
  }
  std::vector<int> drop;
  for (int i = 0; i < n; ++i)
    if (!kept[i]) drop.push_back(i);
  const int nk = static_cast<int>(keep.size());
  const int nd = static_cast<int>(drop.size());
  Eigen::MatrixXd hkk(nk, nk), hkd(nk, nd), hdd(nd, nd);
  Eigen::VectorXd gk(nk), gd(nd);
  for (int a = 0; a < nk; ++a) {
    gk[a] = g[keep[a]];
    for (int b = 0; b < nk; ++b) hkk(a, b) = h(keep[a], keep[b]);
    for (int b = 0; b < nd; ++b) hkd(a, b) = h(keep[a], drop[b]);
  }
  for (int a = 0; a < nd; ++a) {
    gd[a] = g[drop[a]];
    for (int b = 0; b < nd; ++b) hdd(a, b) = h(drop[a], drop[b]);
  }
  LinearSystem out;
  if (nd == 0) {
    out.information = hkk;
    out.gradient = gk;
    return out;
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(hdd);
  CHECK(llt.info() == Eigen::Success)
      << "dropped block is not positive definite";
  out.information = hkk - hkd * llt.solve(hkd.transpose());
  out.gradient = gk - hkd * llt.solve(gd);
  return out;
}

StatusOr<LinearSystem> SchurComplementSparse(
    const Eigen::SparseMatrix<double>& h, const Eigen::VectorXd& g,
    int num_dropped) {
  const int n = static_cast<int>(h.rows());
  const int nd = num_dropped;
  const int nk = n - nd;
  CHECK(nd >= 0 && nk >= 0 && h.cols() == n && g.size() == n);
  LinearSystem out;
  const Eigen::MatrixXd hkk = h.block(nd, nd, nk, nk).toDense();
  if (nd == 0) {
    out.information = hkk;
    out.gradient = g;
    return out;
  }
  const Eigen::SparseMatrix<double> hdd = h.block(0, 0, nd, nd);
  const Eigen::MatrixXd hdk = h.block(0, nd, nd, nk).toDense();
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> llt(hdd);
  if (llt.info() != Eigen::Success) {
    return DataError(
        "marginalisation: the dropped nodes' information is singular");
  }
  const Eigen::MatrixXd x = llt.solve(hdk);
  const Eigen::VectorXd y = llt.solve(g.head(nd));
  out.information = hkk - hdk.transpose() * x;
  out.information =
      0.5 * (out.information + out.information.transpose()).eval();
  out.gradient = g.tail(nk) - hdk.transpose() * y;
  if (!out.information.allFinite() || !out.gradient.allFinite()) {
    return DataError("marginalisation: non-finite marginal information");
  }
  return out;
}

void FactorInformation(const LinearSystem& system,
                       const MarginalizationOptions& options,
                       Eigen::MatrixXd* sqrt_information,
                       Eigen::VectorXd* offset) {
  std::string why;
  CHECK(options.IsValid(&why)) << why;
  const int n = static_cast<int>(system.information.rows());
  CHECK_EQ(system.gradient.size(), n);
  if (n == 0) {
    *sqrt_information = Eigen::MatrixXd(0, 0);
    *offset = Eigen::VectorXd(0);
    return;
  }
  const Eigen::MatrixXd sym =
      0.5 * (system.information + system.information.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(sym);
  const Eigen::VectorXd& lambda = es.eigenvalues();  // ascending
  const double floor =
      std::max(options.relative_eigenvalue_floor * lambda.maxCoeff(),
               std::numeric_limits<double>::min());
  std::vector<int> rows;
  for (int i = 0; i < n; ++i)
    if (lambda[i] > floor) rows.push_back(i);
  sqrt_information->resize(static_cast<int>(rows.size()), n);
  offset->resize(static_cast<int>(rows.size()));
  for (size_t r = 0; r < rows.size(); ++r) {
    const double s = std::sqrt(lambda[rows[r]]);
    const Eigen::VectorXd v = es.eigenvectors().col(rows[r]);
    sqrt_information->row(r) = s * v.transpose();
    (*offset)[r] = v.dot(system.gradient) / s;
  }
}

namespace {

// r = S (x ⊟ x0) + r0 with one parameter block per node.
class MarginalPriorCost : public ceres::CostFunction {
 public:
  MarginalPriorCost(const MarginalPrior& prior, const Eigen::Vector2d& shift)
      : sizes_(prior.sizes),
        x0_(prior.x0),
        sqrt_information_(prior.sqrt_information),
        offset_(prior.offset) {
    CHECK_EQ(x0_.size(), prior.dimension());
    CHECK_EQ(sqrt_information_.cols(), prior.dimension());
    CHECK_EQ(offset_.size(), sqrt_information_.rows());
    CHECK_GT(sqrt_information_.rows(), 0);
    int o = 0;
    for (int size : sizes_) {
      CHECK(size == 3 || size == 1);
      if (size == 3) {
        x0_[o] -= shift.x();
        x0_[o + 1] -= shift.y();
      }
      mutable_parameter_block_sizes()->push_back(size);
      o += size;
    }
    set_num_residuals(static_cast<int>(sqrt_information_.rows()));
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    Eigen::VectorXd delta(x0_.size());
    int o = 0;
    for (size_t k = 0; k < sizes_.size(); ++k) {
      for (int i = 0; i < sizes_[k]; ++i)
        delta[o + i] = parameters[k][i] - x0_[o + i];
      if (sizes_[k] == 3) delta[o + 2] = WrapAngle(delta[o + 2]);
      o += sizes_[k];
    }
    const int m = num_residuals();
    Eigen::Map<Eigen::VectorXd>(residuals, m) =
        sqrt_information_ * delta + offset_;
    if (jacobians != nullptr) {
      o = 0;
      for (size_t k = 0; k < sizes_.size(); ++k) {
        if (jacobians[k] != nullptr) {
          // d wrap(yaw - yaw0) / d yaw = 1: the Jacobian is S's columns.
          Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                   Eigen::RowMajor>>(jacobians[k], m,
                                                     sizes_[k]) =
              sqrt_information_.middleCols(o, sizes_[k]);
        }
        o += sizes_[k];
      }
    }
    return true;
  }

 private:
  const std::vector<int> sizes_;
  Eigen::VectorXd x0_;  // translations relative to the solver's shift
  const Eigen::MatrixXd sqrt_information_;
  const Eigen::VectorXd offset_;
};

using Clock = std::chrono::steady_clock;

// Mirrors solver.cc's ProblemState/BuildProblem exactly (same shift, costs,
// losses and block order), so that a solve with no priors is SolvePoseGraph.
struct ProblemState {
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  std::vector<std::array<double, 3>> blocks;
  std::vector<double*> free_blocks;
  std::vector<int> free_sizes;  // 3 (pose) or 1 (bias)
  std::vector<int> free_nodes;
};

ceres::LossFunction* MakeLoss(const Edge& e) {
  switch (e.loss) {
    case LossKind::kNone:
      return nullptr;
    case LossKind::kHuber:
      return new ceres::HuberLoss(e.loss_scale);
    case LossKind::kCauchy:
      return new ceres::CauchyLoss(e.loss_scale);
  }
  return nullptr;
}

void InitBlocks(const PoseGraph& graph, ProblemState* state) {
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
    state->blocks[i] =
        n.kind == NodeKind::kBias
            ? std::array<double, 3>{n.value, 0.0, 0.0}
            : std::array<double, 3>{p.x_m - state->shift.x(),
                                    p.y_m - state->shift.y(), p.yaw_rad};
  }
}

void AddEdgeCost(const PoseGraph& graph, const Edge& e, ProblemState* state,
                 ceres::Problem* problem) {
  auto block = [&](int id) { return state->blocks[id].data(); };
  auto fixed_pose = [&](int id) {
    return Pose2(state->blocks[id][0], state->blocks[id][1],
                 state->blocks[id][2]);
  };
  const bool from_fixed = graph.nodes[e.from].fixed;
  const bool to_fixed = graph.nodes[e.to].fixed;
  if (e.kind == EdgeKind::kBiasPrior) {
    problem->AddResidualBlock(
        ScalarPriorCost::Create(e.from_T_to.x_m, e.information(0, 0)), nullptr,
        block(e.to));
    return;
  }
  if (e.kind == EdgeKind::kBiasWalk) {
    problem->AddResidualBlock(
        ScalarDifferenceCost::Create(0.0, e.information(0, 0)), nullptr,
        block(e.from), block(e.to));
    return;
  }
  if (e.bias >= 0) {
    problem->AddResidualBlock(
        OdometryWithBiasCost::Create(e.from_T_to, e.duration_s, e.information),
        nullptr, block(e.from), block(e.to), block(e.bias));
    if (from_fixed) problem->SetParameterBlockConstant(block(e.from));
    if (to_fixed) problem->SetParameterBlockConstant(block(e.to));
    return;
  }
  if (to_fixed && from_fixed) return;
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

void AddPriorCost(const PoseGraph& graph, const MarginalPrior& prior,
                  ProblemState* state, ceres::Problem* problem) {
  if (prior.sqrt_information.rows() == 0) return;
  std::vector<double*> blocks;
  for (size_t k = 0; k < prior.nodes.size(); ++k) {
    const int id = prior.nodes[k];
    CHECK(id >= 0 && id < static_cast<int>(graph.nodes.size()));
    CHECK_EQ(prior.sizes[k], graph.nodes[id].kind == NodeKind::kBias ? 1 : 3);
    blocks.push_back(state->blocks[id].data());
  }
  problem->AddResidualBlock(MakeMarginalPriorCost(prior, state->shift), nullptr,
                            blocks);
  for (int id : prior.nodes)
    if (graph.nodes[id].fixed)
      problem->SetParameterBlockConstant(state->blocks[id].data());
}

// Manifolds, and the free blocks in node order.
void FinishProblem(const PoseGraph& graph, ProblemState* state,
                   ceres::Problem* problem) {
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

// A copy of solver.cc's Gauss-Newton (see the TODO in the header).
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
        jt * Eigen::Map<const Eigen::VectorXd>(
                 residuals.data(), static_cast<int>(residuals.size()));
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

ceres::Problem::Options ProblemOptions() {
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::TAKE_OWNERSHIP;
  return po;
}

}  // namespace

ceres::CostFunction* MakeMarginalPriorCost(const MarginalPrior& prior,
                                           const Eigen::Vector2d& shift_m) {
  return new MarginalPriorCost(prior, shift_m);
}

StatusOr<MarginalizationResult> MarginalizeNodes(
    const PoseGraph& graph, const std::vector<MarginalPrior>& priors,
    const std::vector<int>& drop, const MarginalizationOptions& options) {
  std::string why;
  CHECK(options.IsValid(&why)) << why;
  const int num_nodes = static_cast<int>(graph.nodes.size());
  std::vector<bool> dropped(num_nodes, false);
  for (int id : drop) {
    CHECK(id >= 0 && id < num_nodes) << "node " << id << " not in the graph";
    CHECK(!graph.nodes[id].fixed) << "node " << id << " is fixed, not a state";
    dropped[id] = true;
  }
  MarginalizationResult out;
  ProblemState state;
  InitBlocks(graph, &state);
  ceres::Problem problem(ProblemOptions());
  for (const Edge& e : graph.edges) {
    if (!dropped[e.from] && !dropped[e.to] && !(e.bias >= 0 && dropped[e.bias]))
      continue;
    AddEdgeCost(graph, e, &state, &problem);
    ++out.dropped_factors;
  }
  for (size_t i = 0; i < priors.size(); ++i) {
    bool touches = false;
    for (int id : priors[i].nodes) touches = touches || dropped[id];
    if (!touches) {
      out.kept_priors.push_back(static_cast<int>(i));
      continue;
    }
    AddPriorCost(graph, priors[i], &state, &problem);
    ++out.dropped_factors;
  }
  if (problem.NumResidualBlocks() == 0) return out;
  FinishProblem(graph, &state, &problem);
  // Columns: the dropped nodes first, then the blanket, each in node order.
  std::vector<double*> order;
  int num_dropped = 0;
  for (size_t k = 0; k < state.free_nodes.size(); ++k) {
    if (!dropped[state.free_nodes[k]]) continue;
    order.push_back(state.free_blocks[k]);
    num_dropped += state.free_sizes[k];
  }
  for (size_t k = 0; k < state.free_nodes.size(); ++k) {
    const int id = state.free_nodes[k];
    if (dropped[id]) continue;
    order.push_back(state.free_blocks[k]);
    out.prior.nodes.push_back(id);
    out.prior.sizes.push_back(state.free_sizes[k]);
  }
  ceres::Problem::EvaluateOptions eval;
  eval.parameter_blocks = order;
  eval.num_threads = 1;
  double cost = 0.0;
  std::vector<double> residuals;
  ceres::CRSMatrix crs;
  if (!problem.Evaluate(eval, &cost, &residuals, nullptr, &crs)) {
    return DataError(
        "marginalisation: the dropped factors cannot be evaluated");
  }
  Eigen::Map<const Eigen::SparseMatrix<double, Eigen::RowMajor>> jac(
      crs.num_rows, crs.num_cols, static_cast<int>(crs.values.size()),
      crs.rows.data(), crs.cols.data(), crs.values.data());
  const Eigen::SparseMatrix<double> jt = jac.transpose();
  const Eigen::SparseMatrix<double> h = jt * jac;
  const Eigen::VectorXd g =
      jt * Eigen::Map<const Eigen::VectorXd>(
               residuals.data(), static_cast<int>(residuals.size()));
  auto system = SchurComplementSparse(h, g, num_dropped);
  if (!system.ok()) return system.status();
  FactorInformation(*system, options, &out.prior.sqrt_information,
                    &out.prior.offset);
  out.prior.x0.resize(out.prior.dimension());
  int o = 0;
  for (size_t k = 0; k < out.prior.nodes.size(); ++k) {
    const Node& n = graph.nodes[out.prior.nodes[k]];
    if (out.prior.sizes[k] == 1) {
      out.prior.x0[o] = n.value;
    } else {
      out.prior.x0.segment<3>(o) << n.world_T_node.x_m, n.world_T_node.y_m,
          n.world_T_node.yaw_rad;
    }
    o += out.prior.sizes[k];
  }
  return out;
}

SolverReport SolvePoseGraphWithPriors(const SolverOptions& options,
                                      const std::vector<MarginalPrior>& priors,
                                      PoseGraph* graph) {
  SolverReport report;
  report.method = SolverMethodName(options.method);
  std::string why;
  if (!options.IsValid(&why)) {
    report.message = "invalid solver options: " + why;
    return report;
  }
  const auto start = Clock::now();
  ceres::Problem problem(ProblemOptions());
  ProblemState state;
  InitBlocks(*graph, &state);
  for (const Edge& e : graph->edges) AddEdgeCost(*graph, e, &state, &problem);
  for (const MarginalPrior& p : priors)
    AddPriorCost(*graph, p, &state, &problem);
  FinishProblem(*graph, &state, &problem);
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
        n.world_T_node =
            Pose2(b[0] + state.shift.x(), b[1] + state.shift.y(), b[2]);
      }
    }
  }
  report.time_s = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace pgloc
