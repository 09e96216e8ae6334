#include "filter/ekf.h"

#include <gtest/gtest.h>

#include <cmath>

namespace pgloc {
namespace {

// Straight drive east at 10 m/s with a planted yaw-rate bias: exact fixes
// every second pull the filter onto the line and the bias state learns it.
TEST(EkfTest, TracksAStraightDriveAndLearnsTheBias) {
  const double bias = 0.004;  // rad/s, what the sensor adds
  Ekf f(EkfOptions(), Pose2(0.0, 0.0, 0.05));  // start 3 deg off
  Eigen::Matrix2d r = Eigen::Matrix2d::Identity() * 0.25;
  double t = 0.0;
  for (int s = 1; s <= 300; ++s) {
    for (int k = 0; k < 25; ++k) f.Predict(10.0, bias, 0.04);
    t = s;
    f.Update(Eigen::Vector2d(10.0 * t, 0.0), r);
  }
  EXPECT_NEAR(f.pose().x_m, 3000.0, 0.5);
  EXPECT_NEAR(f.pose().y_m, 0.0, 0.5);
  EXPECT_NEAR(f.pose().yaw_rad, 0.0, 0.01);
  EXPECT_NEAR(f.bias_radps(), bias, 0.1 * bias);
}

TEST(EkfTest, StandingStillDoesNotTurn) {
  Ekf f(EkfOptions(), Pose2(5.0, 5.0, 1.0));
  for (int k = 0; k < 2500; ++k) f.Predict(0.0, 0.003, 0.04);
  EXPECT_DOUBLE_EQ(f.pose().yaw_rad, 1.0);
  EXPECT_DOUBLE_EQ(f.pose().x_m, 5.0);
}

}  // namespace
}  // namespace pgloc
