#include "vo/camera_motion.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/stereo_sequence.h"

namespace pgloc {
namespace {

TEST(VehicleTCamera, ForwardLookingAxes) {
  const Eigen::Isometry3d v_T_c =
      VehicleTCamera(CameraMount{1.0, 0.2, 1.5, 0, 0, 0});
  // Camera z (optical axis) is vehicle x; camera x (right) is vehicle -y.
  EXPECT_TRUE(v_T_c.linear().col(2).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(v_T_c.linear().col(0).isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(v_T_c.linear().col(1).isApprox(-Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE(v_T_c.translation().isApprox(Eigen::Vector3d(1.0, 0.2, 1.5)));
}

TEST(VehicleMotionSe2, ForwardMotionAndLeftTurn) {
  const Eigen::Isometry3d v_T_c =
      VehicleTCamera(CameraMount{1.7, -0.3, 1.4, 0, 0, 0});
  // The vehicle drives 2 m forward and turns 0.1 rad left about its origin.
  Eigen::Isometry3d vehicle_motion = Eigen::Isometry3d::Identity();
  vehicle_motion.linear() =
      Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  vehicle_motion.translation() = Eigen::Vector3d(2.0, 0.05, 0.0);
  const Eigen::Isometry3d camera_motion =
      v_T_c.inverse() * vehicle_motion * v_T_c;
  const Pose2 m = VehicleMotionSe2(camera_motion, v_T_c);
  EXPECT_NEAR(m.x_m, 2.0, 1e-12);
  EXPECT_NEAR(m.y_m, 0.05, 1e-12);
  EXPECT_NEAR(m.yaw_rad, 0.1, 1e-12);
}

TEST(VehicleMotionSe2, PitchedCameraStillGivesPlanarMotion) {
  const Eigen::Isometry3d v_T_c =
      VehicleTCamera(CameraMount{1.0, 0.0, 1.3, 0.0, 0.08, -0.02});
  Eigen::Isometry3d vehicle_motion = Eigen::Isometry3d::Identity();
  vehicle_motion.linear() =
      Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  vehicle_motion.translation() = Eigen::Vector3d(1.2, -0.4, 0.0);
  const Pose2 m =
      VehicleMotionSe2(v_T_c.inverse() * vehicle_motion * v_T_c, v_T_c);
  EXPECT_NEAR(m.x_m, 1.2, 1e-12);
  EXPECT_NEAR(m.y_m, -0.4, 1e-12);
  EXPECT_NEAR(m.yaw_rad, -0.3, 1e-12);
}

}  // namespace
}  // namespace pgloc
