#include "core/stereo_sequence.h"

namespace pgloc {

Eigen::Isometry3d VehicleTCamera(const CameraMount& mount) {
  // Columns: camera x, y, z axes expressed in the vehicle frame.
  Eigen::Matrix3d forward;
  forward << 0.0, 0.0, 1.0,  //
      -1.0, 0.0, 0.0,        //
      0.0, -1.0, 0.0;
  const Eigen::Matrix3d r =
      (Eigen::AngleAxisd(mount.yaw_rad, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(mount.pitch_rad, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(mount.roll_rad, Eigen::Vector3d::UnitX()))
          .toRotationMatrix() *
      forward;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = Eigen::Vector3d(mount.x_m, mount.y_m, mount.z_m);
  return t;
}

}  // namespace pgloc
