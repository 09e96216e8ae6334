// From 6-DoF camera motion to the vehicle's planar motion.
#ifndef PGLOC_VO_CAMERA_MOTION_H_
#define PGLOC_VO_CAMERA_MOTION_H_

#include <Eigen/Geometry>

#include "common/pose2.h"

namespace pgloc {

// prev_T_cur of the camera (camera frame, OpenCV axes) -> prev_T_cur of the
// vehicle, projected to SE(2): vehicle motion = vehicle_T_camera *
// camera motion * camera_T_vehicle; keep x, y and the yaw of the rotation's
// projection on the vehicle's ground plane.
Pose2 VehicleMotionSe2(const Eigen::Isometry3d& camera_prev_T_cur,
                       const Eigen::Isometry3d& vehicle_T_camera);

// The full 3-D vehicle motion (before projection), for tests and logs.
Eigen::Isometry3d VehicleMotion3d(const Eigen::Isometry3d& camera_prev_T_cur,
                                  const Eigen::Isometry3d& vehicle_T_camera);

}  // namespace pgloc

#endif  // PGLOC_VO_CAMERA_MOTION_H_
