#include "vo/camera_motion.h"

#include <cmath>

namespace pgloc {

Eigen::Isometry3d VehicleMotion3d(const Eigen::Isometry3d& camera_prev_T_cur,
                                  const Eigen::Isometry3d& vehicle_T_camera) {
  return vehicle_T_camera * camera_prev_T_cur * vehicle_T_camera.inverse();
}

Pose2 VehicleMotionSe2(const Eigen::Isometry3d& camera_prev_T_cur,
                       const Eigen::Isometry3d& vehicle_T_camera) {
  const Eigen::Isometry3d m =
      VehicleMotion3d(camera_prev_T_cur, vehicle_T_camera);
  // Heading change: direction of the rotated x axis in the ground plane.
  const Eigen::Vector3d x_axis = m.linear().col(0);
  const double yaw = std::atan2(x_axis.y(), x_axis.x());
  return Pose2(m.translation().x(), m.translation().y(), yaw);
}

}  // namespace pgloc
