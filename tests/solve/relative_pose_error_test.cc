#include "solve/relative_pose_error.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "common/angles.h"
#include "graph/pose_graph.h"
#include "solve/pose2_manifold.h"
#include "solve/solver.h"

namespace pgloc {
namespace {

TEST(RelativePoseErrorTest, ZeroAtTruth) {
  const Pose2 xi(10.0, -3.0, 2.8), xj(12.0, 1.0, -2.9);
  const Pose2 z = xi.Inverse() * xj;
  const double pi[3] = {xi.x_m, xi.y_m, xi.yaw_rad};
  const double pj[3] = {xj.x_m, xj.y_m, xj.yaw_rad};
  double e[3];
  RelativePoseError(pi, pj, z, e);
  EXPECT_NEAR(e[0], 0.0, 1e-12);
  EXPECT_NEAR(e[1], 0.0, 1e-12);
  EXPECT_NEAR(e[2], 0.0, 1e-12);  // wraps across ±pi
}

TEST(RelativePoseErrorTest, HandComputed) {
  // X_i at origin facing +y; X_j at (1, 3) facing -x; Z = 2 m ahead, turn
  // +90 deg. In X_i's frame X_j is at (3, -1); minus t_z = (1, -1); rotated
  // by R(90 deg)^T -> (-1, -1). Angle: pi - pi/2 - pi/2 = 0.
  const double pi[3] = {0.0, 0.0, kPi / 2};
  const double pj[3] = {1.0, 3.0, kPi};
  double e[3];
  RelativePoseError(pi, pj, Pose2(2.0, 0.0, kPi / 2), e);
  EXPECT_NEAR(e[0], -1.0, 1e-12);
  EXPECT_NEAR(e[1], -1.0, 1e-12);
  EXPECT_NEAR(e[2], 0.0, 1e-12);
}

TEST(RelativePoseErrorTest, AngleWrapsAtPi) {
  const double pi[3] = {0, 0, kPi - 0.05};
  const double pj[3] = {0, 0, -kPi + 0.05};
  double e[3];
  RelativePoseError(pi, pj, Pose2(), e);
  EXPECT_NEAR(e[2], 0.1, 1e-12);
}

TEST(RelativePoseErrorTest, WeightedBySqrtInformation) {
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  info.diagonal() << 4.0, 0.25, 0.0;  // GNSS: sigma 0.5 m, 2 m, no heading
  const Eigen::Matrix3d s = SqrtInformation(info);
  EXPECT_NEAR((s.transpose() * s - info).norm(), 0.0, 1e-12);
  Eigen::Matrix3d full;
  full << 4, 1, 0.5, 1, 3, 0.2, 0.5, 0.2, 2;
  const Eigen::Matrix3d sf = SqrtInformation(full);
  EXPECT_NEAR((sf.transpose() * sf - full).norm(), 0.0, 1e-10);
}

// Autodiff Jacobians of both cost functions against central differences.
TEST(RelativePoseErrorTest, JacobiansMatchNumericDifferentiation) {
  Eigen::Matrix3d info;
  info << 9, 1, 0.2, 1, 4, 0.1, 0.2, 0.1, 25;
  const Pose2 z(1.3, -0.4, 0.7);
  std::unique_ptr<ceres::CostFunction> cost(RelativePoseCost::Create(z, info));
  std::unique_ptr<ceres::CostFunction> fixed(
      RelativePoseFromFixedCost::Create(Pose2(2.0, 1.0, -3.0), z, info));
  for (const auto& [a, b] :
       {std::pair<Pose2, Pose2>{{0.1, 0.2, 0.3}, {1.5, -0.1, 1.2}},
        {{5.0, -2.0, 3.1}, {6.0, -1.0, -3.0}}}) {
    double xi[3] = {a.x_m, a.y_m, a.yaw_rad}, xj[3] = {b.x_m, b.y_m, b.yaw_rad};
    const double* params[2] = {xi, xj};
    double r[3], ji[9], jj[9];
    double* jac[2] = {ji, jj};
    ASSERT_TRUE(cost->Evaluate(params, r, jac));
    for (int blk = 0; blk < 2; ++blk) {
      double* x = blk == 0 ? xi : xj;
      for (int k = 0; k < 3; ++k) {
        const double h = 1e-6, saved = x[k];
        double rp[3], rm[3];
        x[k] = saved + h;
        cost->Evaluate(params, rp, nullptr);
        x[k] = saved - h;
        cost->Evaluate(params, rm, nullptr);
        x[k] = saved;
        for (int row = 0; row < 3; ++row) {
          EXPECT_NEAR(jac[blk][row * 3 + k], (rp[row] - rm[row]) / (2 * h),
                      1e-6)
              << "block " << blk << " row " << row << " col " << k;
        }
      }
    }
    const double* params1[1] = {xj};
    double jf[9];
    double* jac1[1] = {jf};
    ASSERT_TRUE(fixed->Evaluate(params1, r, jac1));
    for (int k = 0; k < 3; ++k) {
      const double h = 1e-6, saved = xj[k];
      double rp[3], rm[3];
      xj[k] = saved + h;
      fixed->Evaluate(params1, rp, nullptr);
      xj[k] = saved - h;
      fixed->Evaluate(params1, rm, nullptr);
      xj[k] = saved;
      for (int row = 0; row < 3; ++row)
        EXPECT_NEAR(jf[row * 3 + k], (rp[row] - rm[row]) / (2 * h), 1e-6);
    }
  }
}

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
