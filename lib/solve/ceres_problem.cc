#include "solve/ceres_problem.h"

#include <glog/logging.h>

#include <optional>

#include "solve/factors/dense_prior_factor.h"
#include "solve/factors/edge_factor.h"
#include "solve/pose2_manifold.h"

namespace pgloc {

ceres::Problem::Options CeresProblemOptions() {
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::TAKE_OWNERSHIP;
  return po;
}

void InitCeresBlocks(const PoseGraph& graph, CeresProblemState* state) {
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

void AddEdgeResidual(const PoseGraph& graph, const Edge& e,
                     CeresProblemState* state, ceres::Problem* problem) {
  std::optional<EdgeFactor> f = MakeEdgeFactor(graph, e);
  if (!f) return;  // both nodes fixed: nothing to optimise
  std::array<double*, 3> blocks{};
  for (int k = 0; k < f->num_nodes; ++k)
    blocks[k] = state->blocks[f->nodes[k]].data();
  problem->AddResidualBlock(f->cost.release(), f->loss.release(), blocks.data(),
                            f->num_nodes);
  for (int k = 0; k < f->num_nodes; ++k)
    if (graph.nodes[f->nodes[k]].fixed)
      problem->SetParameterBlockConstant(blocks[k]);
}

void AddPriorResidual(const PoseGraph& graph, const MarginalPrior& prior,
                      CeresProblemState* state, ceres::Problem* problem) {
  if (prior.sqrt_information.rows() == 0) return;
  std::vector<double*> blocks;
  for (size_t k = 0; k < prior.nodes.size(); ++k) {
    const int id = prior.nodes[k];
    CHECK(id >= 0 && id < static_cast<int>(graph.nodes.size()));
    CHECK_EQ(prior.sizes[k], graph.nodes[id].kind == NodeKind::kBias ? 1 : 3);
    blocks.push_back(state->blocks[id].data());
  }
  problem->AddResidualBlock(new DensePriorFactor(prior, state->shift), nullptr,
                            blocks);
  for (int id : prior.nodes)
    if (graph.nodes[id].fixed)
      problem->SetParameterBlockConstant(state->blocks[id].data());
}

void FinishCeresProblem(const PoseGraph& graph, CeresProblemState* state,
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

void CopyCeresStateToGraph(const CeresProblemState& state, PoseGraph* graph) {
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

}  // namespace pgloc
