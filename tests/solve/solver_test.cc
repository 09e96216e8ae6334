// The pose manifold and every model x solver on a closed-form graph.
#include "solve/solver.h"

#include <gtest/gtest.h>

#include "common/angles.h"
#include "graph/pose_graph.h"
#include "solve/pose2_manifold.h"

namespace pgloc {
namespace {

TEST(Pose2ManifoldTest, PlusWrapsHeading) {
  Pose2Manifold m;
  const double x[3] = {1, 2, kPi - 0.1}, d[3] = {0.5, -0.5, 0.2};
  double y[3], back[3];
  m.Plus(x, d, y);
  EXPECT_NEAR(y[2], -kPi + 0.1, 1e-12);
  m.Minus(y, x, back);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(back[k], d[k], 1e-12);
}

// Two GNSS readings and one odometry edge: the weighted least-squares
// solution has a closed form along x.
PoseGraph TwoNodeGraph(GraphModel model, double yaw0) {
  GraphInputs in;
  in.vehicle_t_s = {0.0, 1.0};
  in.vehicle_initial = {Pose2(100.0, 200.0, yaw0), Pose2(111.0, 199.0, yaw0)};
  Eigen::Matrix3d odo = Eigen::Matrix3d::Identity() * 1e4;  // σ 1 cm, 0.01 rad
  in.odometry.push_back({0, 1, Pose2(10.0, 0.0, 0.0), odo});
  // Fixes at x = 100 and 112 (σ = 1 m): odometry says 10 m apart, so the
  // LS solution splits the 2 m disagreement: x0 = 101, x1 = 111 (σ_odo -> 0).
  in.gnss.push_back(
      {0, Eigen::Vector2d(100.0, 200.0), GnssInformation(2.0, 2.0)});
  in.gnss.push_back(
      {1, Eigen::Vector2d(112.0, 200.0), GnssInformation(2.0, 2.0)});
  GraphOptions go;
  go.model = model;
  return BuildPoseGraph(in, go);
}

TEST(SolverTest, ClosedFormTwoNodeSolutionForEveryModelAndSolver) {
  for (GraphModel model : {GraphModel::kG1, GraphModel::kG2, GraphModel::kG3}) {
    for (SolverMethod method :
         {SolverMethod::kGaussNewton, SolverMethod::kLevenbergMarquardt}) {
      PoseGraph g = TwoNodeGraph(model, 0.05);
      SolverOptions so;
      so.method = method;
      const SolverReport r = SolvePoseGraph(so, &g);
      ASSERT_TRUE(r.usable) << r.message;
      EXPECT_TRUE(r.converged) << r.message;
      // Odometry info 1e4 vs GNSS 1: x0 = 101 - 2/(2 + 4e4)*... ~ 101.0000
      const Pose2& a = g.nodes[g.vehicle_nodes[0]].world_T_node;
      const Pose2& b = g.nodes[g.vehicle_nodes[1]].world_T_node;
      EXPECT_NEAR(a.x_m, 101.0, 1e-3) << GraphModelName(model);
      EXPECT_NEAR(b.x_m, 111.0, 1e-3);
      EXPECT_NEAR(a.y_m, 200.0, 1e-3);
      EXPECT_NEAR(a.yaw_rad, 0.0, 1e-3);
      EXPECT_LT(r.final_cost, r.initial_cost);
    }
  }
}

}  // namespace
}  // namespace pgloc
