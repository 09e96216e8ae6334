#include "solve/factors/edge_factor.h"

#include "solve/factors/odometry_bias_factor.h"
#include "solve/factors/relative_pose_factor.h"
#include "solve/factors/scalar_difference_factor.h"
#include "solve/factors/scalar_prior_factor.h"

namespace pgloc {

std::unique_ptr<ceres::LossFunction> MakeLoss(LossKind kind, double scale) {
  switch (kind) {
    case LossKind::kNone:
      return nullptr;
    case LossKind::kHuber:
      return std::make_unique<ceres::HuberLoss>(scale);
    case LossKind::kCauchy:
      return std::make_unique<ceres::CauchyLoss>(scale);
  }
  return nullptr;
}

std::optional<EdgeFactor> MakeEdgeFactor(const PoseGraph& graph,
                                         const Edge& e) {
  EdgeFactor f;
  if (e.kind == EdgeKind::kBiasPrior) {
    f.cost.reset(ScalarPriorCost::Create(e.from_T_to.x_m, e.information(0, 0)));
    f.nodes = {e.to, -1, -1};
    f.num_nodes = 1;
    return f;
  }
  if (e.kind == EdgeKind::kBiasWalk) {
    f.cost.reset(ScalarDifferenceCost::Create(0.0, e.information(0, 0)));
    f.nodes = {e.from, e.to, -1};
    f.num_nodes = 2;
    return f;
  }
  if (e.bias >= 0) {
    f.cost.reset(
        OdometryBiasFactor::Create(e.from_T_to, e.duration_s, e.information));
    f.nodes = {e.from, e.to, e.bias};
    f.num_nodes = 3;
    return f;
  }
  if (graph.nodes[e.from].fixed && graph.nodes[e.to].fixed) return std::nullopt;
  f.cost.reset(RelativePoseFactor::Create(e.from_T_to, e.information));
  f.loss = MakeLoss(e.loss, e.loss_scale);
  f.nodes = {e.from, e.to, -1};
  f.num_nodes = 2;
  return f;
}

}  // namespace pgloc
