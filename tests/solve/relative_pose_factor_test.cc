#include "solve/factors/relative_pose_factor.h"

#include <ceres/autodiff_cost_function.h>
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "common/angles.h"
#include "factor_test_util.h"

namespace pgloc {
namespace {

using testing_util::Evaluate;
using testing_util::ExpectJacobiansMatchNumeric;
using testing_util::ExpectSameAs;

// The header comment's math, written generically for autodiff: the
// reference the analytic Jacobians are checked against.
struct ReferenceRelativePose {
  Pose2 z;
  Eigen::Matrix3d s;
  template <typename T>
  bool operator()(const T* xi, const T* xj, T* r) const {
    using std::cos;
    using std::sin;
    const T dx = xj[0] - xi[0], dy = xj[1] - xi[1];
    const T lx = cos(xi[2]) * dx + sin(xi[2]) * dy - T(z.x_m);
    const T ly = -sin(xi[2]) * dx + cos(xi[2]) * dy - T(z.y_m);
    const T e[3] = {T(std::cos(z.yaw_rad)) * lx + T(std::sin(z.yaw_rad)) * ly,
                    T(-std::sin(z.yaw_rad)) * lx + T(std::cos(z.yaw_rad)) * ly,
                    WrapAngle(xj[2] - xi[2] - T(z.yaw_rad))};
    for (int i = 0; i < 3; ++i)
      r[i] = T(s(i, 0)) * e[0] + T(s(i, 1)) * e[1] + T(s(i, 2)) * e[2];
    return true;
  }
};

std::vector<std::vector<double>> Params(const Pose2& a, const Pose2& b) {
  return {{a.x_m, a.y_m, a.yaw_rad}, {b.x_m, b.y_m, b.yaw_rad}};
}

TEST(RelativePoseFactorTest, ZeroAtTruth) {
  const Pose2 xi(10.0, -3.0, 2.8), xj(12.0, 1.0, -2.9);
  std::unique_ptr<ceres::CostFunction> f(RelativePoseFactor::Create(
      xi.Inverse() * xj, Eigen::Matrix3d::Identity() * 4.0));
  const auto r = Evaluate(*f, Params(xi, xj)).residuals;
  for (double v : r) EXPECT_NEAR(v, 0.0, 1e-12);  // heading wraps across ±pi
}

TEST(RelativePoseFactorTest, HandComputed) {
  // X_i at origin facing +y; X_j at (1, 3) facing -x; Z = 2 m ahead, turn
  // +90 deg. In X_i's frame X_j is at (3, -1); minus t_z = (1, -1); rotated
  // by R(90 deg)^T -> (-1, -1). Angle: pi - pi/2 - pi/2 = 0. Ω = diag(4, 9,
  // 1): r = (2 * -1, 3 * -1, 0).
  Eigen::Matrix3d info = Eigen::Vector3d(4.0, 9.0, 1.0).asDiagonal();
  std::unique_ptr<ceres::CostFunction> f(
      RelativePoseFactor::Create(Pose2(2.0, 0.0, kPi / 2), info));
  const auto r =
      Evaluate(*f, Params(Pose2(0.0, 0.0, kPi / 2), Pose2(1.0, 3.0, kPi)))
          .residuals;
  EXPECT_NEAR(r[0], -2.0, 1e-12);
  EXPECT_NEAR(r[1], -3.0, 1e-12);
  EXPECT_NEAR(r[2], 0.0, 1e-12);
}

TEST(RelativePoseFactorTest, AngleWrapsAtPi) {
  std::unique_ptr<ceres::CostFunction> f(
      RelativePoseFactor::Create(Pose2(), Eigen::Matrix3d::Identity()));
  const auto r =
      Evaluate(*f, Params(Pose2(0, 0, kPi - 0.05), Pose2(0, 0, -kPi + 0.05)))
          .residuals;
  EXPECT_NEAR(r[2], 0.1, 1e-12);
  // And the Jacobians hold across the wrap (the step stays on one side).
  ExpectJacobiansMatchNumeric(
      *f, Params(Pose2(1, 2, kPi - 0.05), Pose2(3, 1, -kPi + 0.05)), 1e-6);
}

TEST(RelativePoseFactorTest, SqrtInformationSquaresToTheInformation) {
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  info.diagonal() << 4.0, 0.25, 0.0;  // GNSS: sigma 0.5 m, 2 m, no heading
  const Eigen::Matrix3d s = SqrtInformation(info);
  EXPECT_NEAR((s.transpose() * s - info).norm(), 0.0, 1e-12);
  EXPECT_EQ(s.row(2).norm(), 0.0);
  Eigen::Matrix3d full;
  full << 4, 1, 0.5, 1, 3, 0.2, 0.5, 0.2, 2;
  const Eigen::Matrix3d sf = SqrtInformation(full);
  EXPECT_NEAR((sf.transpose() * sf - full).norm(), 0.0, 1e-10);
}

// Analytic against autodiff of the header's formula and against central
// differences, at random poses (away from and across the ±pi wrap) with a
// full information matrix.
TEST(RelativePoseFactorTest, JacobiansMatchAutodiffAndNumeric) {
  Eigen::Matrix3d info;
  info << 9, 1, 0.2, 1, 4, 0.1, 0.2, 0.1, 25;
  const Pose2 z(1.3, -0.4, 0.7);
  std::unique_ptr<ceres::CostFunction> f(RelativePoseFactor::Create(z, info));
  ceres::AutoDiffCostFunction<ReferenceRelativePose, 3, 3, 3> reference(
      new ReferenceRelativePose{z, SqrtInformation(info)});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.1, 3.1);
  for (int trial = 0; trial < 50; ++trial) {
    const auto p = Params(Pose2(u(rng) * 10, u(rng) * 10, u(rng)),
                          Pose2(u(rng) * 10, u(rng) * 10, u(rng)));
    ExpectSameAs(*f, reference, p, 1e-12, 1e-12);
    ExpectJacobiansMatchNumeric(*f, p, 1e-5);
  }
}

// A null Jacobian block (a fixed node, Ceres' constant block) is skipped
// and the other block is still written.
TEST(RelativePoseFactorTest, NullJacobianBlockIsSkipped) {
  std::unique_ptr<ceres::CostFunction> f(RelativePoseFactor::Create(
      Pose2(1.0, 0.0, 0.1), Eigen::Matrix3d::Identity()));
  const double xi[3] = {0, 0, 0}, xj[3] = {1, 0.2, 0.3};
  const double* p[2] = {xi, xj};
  double r[3], jj[9];
  double* jac[2] = {nullptr, jj};
  ASSERT_TRUE(f->Evaluate(p, r, jac));
  EXPECT_NEAR(jj[8], 1.0, 1e-15);  // de_θ/dθ_j
}

}  // namespace
}  // namespace pgloc
