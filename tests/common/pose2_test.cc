#include "common/pose2.h"

#include <gtest/gtest.h>

#include "common/angles.h"

namespace pgloc {
namespace {

TEST(AnglesTest, WrapAngleStaysInHalfOpenRange) {
  EXPECT_NEAR(WrapAngle(kPi + 0.1), -kPi + 0.1, 1e-12);
  EXPECT_NEAR(WrapAngle(-kPi - 0.1), kPi - 0.1, 1e-12);
  EXPECT_NEAR(WrapAngle(7.0 * kPi), -kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(0.3), 0.3, 1e-15);
  EXPECT_NEAR(WrapAngle(-4.0 * kPi + 0.2), 0.2, 1e-12);
}

TEST(Pose2Test, ComposeWithInverseIsIdentity) {
  const Pose2 a(3.0, -2.0, 2.5);
  const Pose2 e = a * a.Inverse();
  EXPECT_NEAR(e.x_m, 0.0, 1e-12);
  EXPECT_NEAR(e.y_m, 0.0, 1e-12);
  EXPECT_NEAR(e.yaw_rad, 0.0, 1e-12);
}

TEST(Pose2Test, ComposeHandComputed) {
  // a at (1, 2) facing +y; b is 3 m ahead: result (1, 5), heading wraps.
  const Pose2 a(1.0, 2.0, kPi / 2);
  const Pose2 b(3.0, 0.0, kPi / 2 + 0.5);
  const Pose2 c = a * b;
  EXPECT_NEAR(c.x_m, 1.0, 1e-12);
  EXPECT_NEAR(c.y_m, 5.0, 1e-12);
  EXPECT_NEAR(c.yaw_rad, -kPi + 0.5, 1e-12);
}

TEST(Pose2Test, ExpLogRoundTrip) {
  for (const Eigen::Vector3d& t :
       {Eigen::Vector3d(1.0, 2.0, 0.3), Eigen::Vector3d(-4.0, 0.5, -2.9),
        Eigen::Vector3d(0.1, -0.2, 1e-9), Eigen::Vector3d(5.0, 0.0, 0.0)}) {
    const Eigen::Vector3d back = Log(Exp(t));
    EXPECT_NEAR((back - t).norm(), 0.0, 1e-9) << t.transpose();
  }
}

TEST(Pose2Test, ExpIsArc) {
  // Driving a quarter circle of radius 10 m: tangent (pi/2 * 10, 0, pi/2).
  const Pose2 p = Exp(Eigen::Vector3d(kPi / 2 * 10.0, 0.0, kPi / 2));
  EXPECT_NEAR(p.x_m, 10.0, 1e-9);
  EXPECT_NEAR(p.y_m, 10.0, 1e-9);
  EXPECT_NEAR(p.yaw_rad, kPi / 2, 1e-12);
}

TEST(Pose2Test, InterpolateTakesShortArcAcrossPi) {
  const Pose2 a(0, 0, kPi - 0.1), b(2, 2, -kPi + 0.1);
  const Pose2 m = Interpolate(a, b, 0.5);
  EXPECT_NEAR(m.x_m, 1.0, 1e-12);
  EXPECT_NEAR(std::abs(m.yaw_rad), kPi, 1e-9);
}

}  // namespace
}  // namespace pgloc
