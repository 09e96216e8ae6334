#include "solve/marginalization.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "common/angles.h"
#include "solve/ceres_problem.h"
#include "solve/factors/dense_prior_factor.h"
#include "solve/pose2_manifold.h"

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

namespace {
// (h, g) split into the kept indices (in `keep`'s order) and the others (in
// index order): the blocks both eliminations below start from.
struct Partition {
  Eigen::MatrixXd hkk, hko, hoo;
  Eigen::VectorXd gk, go;
};
Partition Split(const Eigen::MatrixXd& h, const Eigen::VectorXd& g,
                const std::vector<int>& keep) {
  const int n = static_cast<int>(h.rows());
  CHECK_EQ(h.cols(), n);
  CHECK_EQ(g.size(), n);
  std::vector<bool> kept(n, false);
  for (int k : keep) {
    CHECK(k >= 0 && k < n && !kept[k]) << "bad or repeated keep index " << k;
    kept[k] = true;
  }
  std::vector<int> out;
  for (int i = 0; i < n; ++i)
    if (!kept[i]) out.push_back(i);
  const int nk = static_cast<int>(keep.size());
  const int no = static_cast<int>(out.size());
  Partition p;
  p.hkk.resize(nk, nk);
  p.hko.resize(nk, no);
  p.hoo.resize(no, no);
  p.gk.resize(nk);
  p.go.resize(no);
  for (int a = 0; a < nk; ++a) {
    p.gk[a] = g[keep[a]];
    for (int b = 0; b < nk; ++b) p.hkk(a, b) = h(keep[a], keep[b]);
    for (int b = 0; b < no; ++b) p.hko(a, b) = h(keep[a], out[b]);
  }
  for (int a = 0; a < no; ++a) {
    p.go[a] = g[out[a]];
    for (int b = 0; b < no; ++b) p.hoo(a, b) = h(out[a], out[b]);
  }
  return p;
}
}  // namespace

LinearSystem SchurComplement(const Eigen::MatrixXd& h, const Eigen::VectorXd& g,
                             const std::vector<int>& keep) {
  const Partition p = Split(h, g, keep);
  const Eigen::MatrixXd& hkk = p.hkk;
  const Eigen::MatrixXd& hkd = p.hko;
  const Eigen::MatrixXd& hdd = p.hoo;
  const Eigen::VectorXd& gk = p.gk;
  const Eigen::VectorXd& gd = p.go;
  const int nd = static_cast<int>(hdd.rows());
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

StatusOr<LinearSystem> LinearizeAndEliminate(ceres::Problem* problem,
                                             const std::vector<double*>& drop,
                                             const std::vector<double*>& keep) {
  ceres::Problem::EvaluateOptions eval;
  eval.parameter_blocks = drop;
  eval.parameter_blocks.insert(eval.parameter_blocks.end(), keep.begin(),
                               keep.end());
  eval.num_threads = 1;
  int num_dropped = 0;
  for (double* p : drop) num_dropped += problem->ParameterBlockTangentSize(p);
  double cost = 0.0;
  std::vector<double> residuals;
  ceres::CRSMatrix crs;
  if (!problem->Evaluate(eval, &cost, &residuals, nullptr, &crs)) {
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
  return SchurComplementSparse(h, g, num_dropped);
}

StatusOr<LinearSystem> FoldTerms(const std::vector<FoldTerm>& terms,
                                 const std::vector<double*>& drop,
                                 const std::vector<double*>& keep,
                                 const std::vector<double*>& pose_blocks) {
  ceres::Problem::Options po = CeresProblemOptions();
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem m(po);
  // The weighted terms' losses: a ScaledLoss (weight x rho, or weight x s
  // without a loss) scales the cost, so the Jacobian and residual by
  // sqrt(weight) after Ceres' corrector.
  std::vector<std::unique_ptr<ceres::LossFunction>> scaled;
  for (const FoldTerm& t : terms) {
    CHECK(t.cost != nullptr);
    CHECK(t.weight > 0.0 && std::isfinite(t.weight)) << t.weight;
    ceres::LossFunction* loss = t.loss;
    if (t.weight != 1.0) {
      scaled.push_back(std::make_unique<ceres::ScaledLoss>(
          t.loss, t.weight, ceres::DO_NOT_TAKE_OWNERSHIP));
      loss = scaled.back().get();
    }
    m.AddResidualBlock(t.cost, loss, t.blocks);
  }
  for (double* p : drop) CHECK(m.HasParameterBlock(p)) << "untouched drop";
  for (double* p : keep) CHECK(m.HasParameterBlock(p)) << "untouched keep";
  for (double* p : pose_blocks)
    if (m.HasParameterBlock(p)) m.SetManifold(p, new Pose2Manifold);
  return LinearizeAndEliminate(&m, drop, keep);
}

LinearSystem IntegrateOut(const LinearSystem& system,
                          const std::vector<int>& keep, double relative_floor) {
  const Partition p = Split(system.information, system.gradient, keep);
  const Eigen::MatrixXd& hkk = p.hkk;
  const Eigen::MatrixXd& hko = p.hko;
  const Eigen::MatrixXd& hoo = p.hoo;
  const Eigen::VectorXd& gk = p.gk;
  const Eigen::VectorXd& go = p.go;
  const int no = static_cast<int>(hoo.rows());
  LinearSystem r;
  if (no == 0) {
    r.information = hkk;
    r.gradient = gk;
    return r;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(
      0.5 * (hoo + hoo.transpose()));
  const Eigen::VectorXd& lambda = es.eigenvalues();
  const double floor = std::max(relative_floor * lambda.cwiseAbs().maxCoeff(),
                                std::numeric_limits<double>::min());
  Eigen::VectorXd inv(no);
  for (int i = 0; i < no; ++i) inv[i] = lambda[i] > floor ? 1.0 / lambda[i] : 0;
  const Eigen::MatrixXd pinv =
      es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
  r.information = hkk - hko * pinv * hko.transpose();
  r.gradient = gk - hko * pinv * go;
  return r;
}

void AddRandomWalk(int index, double variance, LinearSystem* system) {
  CHECK(index >= 0 && index < system->information.rows());
  CHECK_GE(variance, 0.0);
  if (variance == 0.0) return;
  const Eigen::VectorXd he = system->information.col(index);
  const double d = 1.0 / variance + he[index];
  const double eg = system->gradient[index];
  system->information -= he * he.transpose() / d;
  system->gradient -= he * (eg / d);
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

ceres::CostFunction* MakeMarginalPriorCost(const MarginalPrior& prior,
                                           const Eigen::Vector2d& shift_m) {
  return new DensePriorFactor(prior, shift_m);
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
  CeresProblemState state;
  InitCeresBlocks(graph, &state);
  ceres::Problem problem(CeresProblemOptions());
  for (const Edge& e : graph.edges) {
    if (!dropped[e.from] && !dropped[e.to] && !(e.bias >= 0 && dropped[e.bias]))
      continue;
    AddEdgeResidual(graph, e, &state, &problem);
    ++out.dropped_factors;
  }
  for (size_t i = 0; i < priors.size(); ++i) {
    bool touches = false;
    for (int id : priors[i].nodes) touches = touches || dropped[id];
    if (!touches) {
      out.kept_priors.push_back(static_cast<int>(i));
      continue;
    }
    AddPriorResidual(graph, priors[i], &state, &problem);
    ++out.dropped_factors;
  }
  if (problem.NumResidualBlocks() == 0) return out;
  FinishCeresProblem(graph, &state, &problem);
  // Columns: the dropped nodes first, then the blanket, each in node order.
  std::vector<double*> drop_blocks, keep_blocks;
  for (size_t k = 0; k < state.free_nodes.size(); ++k)
    if (dropped[state.free_nodes[k]])
      drop_blocks.push_back(state.free_blocks[k]);
  for (size_t k = 0; k < state.free_nodes.size(); ++k) {
    const int id = state.free_nodes[k];
    if (dropped[id]) continue;
    keep_blocks.push_back(state.free_blocks[k]);
    out.prior.nodes.push_back(id);
    out.prior.sizes.push_back(state.free_sizes[k]);
  }
  PGLOC_ASSIGN_OR_RETURN(
      auto system, LinearizeAndEliminate(&problem, drop_blocks, keep_blocks));
  FactorInformation(system, options, &out.prior.sqrt_information,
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
  return SolvePoseGraph(options, priors, graph);
}

}  // namespace pgloc
