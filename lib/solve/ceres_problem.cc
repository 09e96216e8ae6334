#include "solve/ceres_problem.h"

#include <glog/logging.h>

#include "solve/marginalization.h"
#include "solve/pose2_manifold.h"
#include "solve/relative_pose_error.h"

namespace pgloc {
namespace {

// Ceres owns the returned loss (Problem default ownership).
ceres::LossFunction* MakeLoss(const Edge& e) {
  // Ceres' scale a acts on the squared norm s: Huber is quadratic up to
  // s = a^2, so a is in sigmas of the whitened residual.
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

}  // namespace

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
  if (to_fixed && from_fixed) return;  // nothing to optimise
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
  problem->AddResidualBlock(MakeMarginalPriorCost(prior, state->shift), nullptr,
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
