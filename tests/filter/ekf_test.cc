#include "filter/ekf.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

namespace pgloc {
namespace {

// Straight drive east at 10 m/s with a planted yaw-rate bias: exact fixes
// every second pull the filter onto the line and the bias state learns it.
TEST(EkfTest, TracksAStraightDriveAndLearnsTheBias) {
  const double bias = 0.004;                   // rad/s, what the sensor adds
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

// Without motion the filter is a linear Kalman filter on a static state:
// after n updates its estimate is the closed-form information-weighted mean,
// P_n^-1 = P_0^-1 + sum R_i^-1, x_n = P_n (P_0^-1 x_0 + sum R_i^-1 z_i).
TEST(EkfTest, StaticUpdatesEqualTheClosedFormKalmanSolution) {
  EkfOptions o;
  o.initial_position_sigma_m = 3.0;
  Ekf f(o, Pose2(10.0, -4.0, 0.3));
  const Eigen::Vector2d zs[] = {
      {11.0, -3.0}, {9.5, -4.5}, {10.4, -3.2}, {12.0, -5.0}};
  const Eigen::Matrix2d rs[] = {
      Eigen::Vector2d(1.0, 4.0).asDiagonal(),
      (Eigen::Matrix2d() << 2.0, 0.5, 0.5, 1.0).finished(),
      Eigen::Vector2d(0.25, 0.25).asDiagonal(),
      Eigen::Vector2d(9.0, 0.5).asDiagonal()};
  Eigen::Matrix2d info = Eigen::Matrix2d::Identity() / 9.0;
  Eigen::Vector2d weighted = info * Eigen::Vector2d(10.0, -4.0);
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(f.Update(zs[i], rs[i]));
    info += rs[i].inverse();
    weighted += rs[i].inverse() * zs[i];
  }
  const Eigen::Matrix2d p = info.inverse();
  const Eigen::Vector2d x = p * weighted;
  EXPECT_NEAR(f.pose().x_m, x.x(), 1e-9);
  EXPECT_NEAR(f.pose().y_m, x.y(), 1e-9);
  const Eigen::Matrix2d pf = f.covariance().topLeftCorner<2, 2>();
  EXPECT_TRUE(pf.isApprox(p, 1e-9));
  // Heading and bias are not observed by position fixes without motion.
  EXPECT_DOUBLE_EQ(f.pose().yaw_rad, 0.3);
}

TEST(EkfTest, ChiSquareGateRejectsAnOutlierAndRecovers) {
  EkfOptions o;
  o.gate_chi2 = 9.21;
  o.max_consecutive_rejections = 3;
  Ekf f(o, Pose2(0.0, 0.0, 0.0));
  const Eigen::Matrix2d r = Eigen::Matrix2d::Identity();
  double chi2 = 0.0;
  EXPECT_TRUE(f.Update(Eigen::Vector2d(1.0, 0.5), r, &chi2));
  EXPECT_LT(chi2, 9.21);
  const Pose2 before = f.pose();
  // 50 m off: rejected, state unchanged.
  EXPECT_FALSE(f.Update(Eigen::Vector2d(50.0, 0.0), r, &chi2));
  EXPECT_GT(chi2, 9.21);
  EXPECT_EQ(f.pose().x_m, before.x_m);
  EXPECT_FALSE(f.Update(Eigen::Vector2d(50.0, 0.0), r));
  EXPECT_FALSE(f.Update(Eigen::Vector2d(50.0, 0.0), r));
  // After 3 rejections in a row the filter takes the next fix (it may be
  // the filter that is wrong).
  EXPECT_TRUE(f.Update(Eigen::Vector2d(50.0, 0.0), r));
  EXPECT_GT(f.pose().x_m, 10.0);
  EkfOptions bad;
  bad.gate_chi2 = -1.0;
  EXPECT_FALSE(bad.IsValid(nullptr));
}

}  // namespace
}  // namespace pgloc
