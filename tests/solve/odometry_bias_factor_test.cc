#include "solve/factors/odometry_bias_factor.h"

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

// The header comment's math for autodiff: the measurement corrected by
// CorrectForYawRateBias, then the relative-pose error, whitened.
struct ReferenceOdometryBias {
  Pose2 z;
  double dt;
  Eigen::Matrix3d s;
  template <typename T>
  bool operator()(const T* xi, const T* xj, const T* b, T* r) const {
    using std::cos;
    using std::sin;
    T zc[3];
    CorrectForYawRateBias(z, dt, b[0], zc);
    const T dx = xj[0] - xi[0], dy = xj[1] - xi[1];
    const T lx = cos(xi[2]) * dx + sin(xi[2]) * dy - zc[0];
    const T ly = -sin(xi[2]) * dx + cos(xi[2]) * dy - zc[1];
    const T e[3] = {cos(zc[2]) * lx + sin(zc[2]) * ly,
                    -sin(zc[2]) * lx + cos(zc[2]) * ly,
                    WrapAngle(xj[2] - xi[2] - zc[2])};
    for (int i = 0; i < 3; ++i)
      r[i] = T(s(i, 0)) * e[0] + T(s(i, 1)) * e[1] + T(s(i, 2)) * e[2];
    return true;
  }
};

TEST(OdometryBiasFactorTest, ZeroAtTruthWithTheBiasRemoved) {
  // The car turned 0.2 rad in 2 s along a 10 m arc; the gyro read 0.01
  // rad/s too high, so the integrated odometry says 0.22 rad and a chord
  // turned by 0.01 rad more. With b = 0.01 the factor is zero at the truth.
  const double dt = 2.0, b = 0.01, turn = 0.2, chord = 10.0;
  const Pose2 truth(chord * std::cos(turn / 2), chord * std::sin(turn / 2),
                    turn);
  const double a = b * dt / 2;
  const Pose2 measured(chord * std::cos(turn / 2 + a),
                       chord * std::sin(turn / 2 + a), turn + b * dt);
  std::unique_ptr<ceres::CostFunction> f(
      OdometryBiasFactor::Create(measured, dt, Eigen::Matrix3d::Identity()));
  const Pose2 xi(5.0, 6.0, 3.0), xj = xi * truth;  // xj's heading wraps
  const auto r =
      Evaluate(
          *f, {{xi.x_m, xi.y_m, xi.yaw_rad}, {xj.x_m, xj.y_m, xj.yaw_rad}, {b}})
          .residuals;
  for (double v : r) EXPECT_NEAR(v, 0.0, 1e-12);
}

TEST(OdometryBiasFactorTest, HandComputedHeadingResidual) {
  // Both nodes at the origin facing +x, Z = identity, b = 0.05 rad/s over
  // 2 s: Z(b) has heading -0.1, so e_θ = 0 - 0 - (-0.1) = 0.1; its
  // translation stays zero. Ω = diag(1, 1, 100): r_θ = 10 * 0.1 = 1.
  std::unique_ptr<ceres::CostFunction> f(OdometryBiasFactor::Create(
      Pose2(), 2.0, Eigen::Vector3d(1.0, 1.0, 100.0).asDiagonal()));
  const auto r = Evaluate(*f, {{0, 0, 0}, {0, 0, 0}, {0.05}}).residuals;
  EXPECT_NEAR(r[0], 0.0, 1e-15);
  EXPECT_NEAR(r[1], 0.0, 1e-15);
  EXPECT_NEAR(r[2], 1.0, 1e-12);
}

TEST(OdometryBiasFactorTest, JacobiansMatchAutodiffAndNumeric) {
  Eigen::Matrix3d info;
  info << 9, 1, 0.2, 1, 4, 0.1, 0.2, 0.1, 25;
  const Pose2 z(1.3, -0.4, 0.7);
  std::unique_ptr<ceres::CostFunction> f(
      OdometryBiasFactor::Create(z, 0.8, info));
  ceres::AutoDiffCostFunction<ReferenceOdometryBias, 3, 3, 3, 1> reference(
      new ReferenceOdometryBias{z, 0.8, SqrtInformation(info)});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.1, 3.1);
  for (int trial = 0; trial < 50; ++trial) {
    const std::vector<std::vector<double>> p = {
        {u(rng) * 10, u(rng) * 10, u(rng)},
        {u(rng) * 10, u(rng) * 10, u(rng)},
        {0.01 * u(rng)}};
    ExpectSameAs(*f, reference, p, 1e-12, 1e-12);
    ExpectJacobiansMatchNumeric(*f, p, 1e-5);
  }
  // Across the wrap of the corrected heading.
  ExpectJacobiansMatchNumeric(
      *f, {{0, 0, kPi - 0.6}, {1, 1, -kPi + 0.05}, {0.01}}, 1e-6);
}

}  // namespace
}  // namespace pgloc
