// A stereo image sequence as a reader finds it on disk: the frames (times and
// image paths) and the calibration. Pure description, no pixels: loading and
// rectifying images is lib/vo's job (OpenCV stays out of lib/io).
//
// Frames: camera frame is OpenCV's (x right, y down, z forward); vehicle frame
// is x forward, y left, z up. vehicle_T_camera maps camera coordinates to
// vehicle coordinates; with roll = pitch = yaw = 0 the camera looks straight
// ahead (camera z = vehicle x, camera x = vehicle -y, camera y = vehicle -z),
// and roll/pitch/yaw rotate that about the vehicle's x, y, z axes
// (R = Rz(yaw) * Ry(pitch) * Rx(roll) * R_forward).
#ifndef PGLOC_CORE_STEREO_SEQUENCE_H_
#define PGLOC_CORE_STEREO_SEQUENCE_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace pgloc {

// Camera-to-vehicle mounting, as calib.yaml gives it.
struct CameraMount {
  double x_m = 0.0;  // camera centre in the vehicle frame, m
  double y_m = 0.0;
  double z_m = 0.0;
  double roll_rad = 0.0;   // about vehicle x, rad
  double pitch_rad = 0.0;  // about vehicle y, rad
  double yaw_rad = 0.0;    // about vehicle z, rad
};

// vehicle_T_camera of a mount (see the frame convention above).
Eigen::Isometry3d VehicleTCamera(const CameraMount& mount);

// Pinhole model of one unrectified camera (EuRoC, KITTI unrectified).
struct RawCamera {
  int width_px = 0;
  int height_px = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  // intrinsics, px
  // OpenCV radial-tangential order k1, k2, p1, p2[, k3]; empty = none.
  std::vector<double> distortion;
  // body_T_camera (EuRoC T_BS); identity where the source has none.
  Eigen::Isometry3d body_T_camera = Eigen::Isometry3d::Identity();
};

// The rectified pair the VO works on.
struct StereoCalibration {
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  double baseline_m = 0.0;  // right camera centre is at +baseline_m on camera x
  int width_px = 0;         // 0 = take from the first image
  int height_px = 0;
  CameraMount mount;  // left camera in the vehicle frame
};

struct StereoFrame {
  std::string frame;  // file stem
  double t_s = 0.0;
  std::string left_path;  // absolute or relative to the working directory
  std::string right_path;
};

struct StereoSequence {
  std::string source;               // folder it was read from
  std::vector<StereoFrame> frames;  // time ordered
  // true: images are rectified and `calibration` describes them.
  // false: `left_raw`/`right_raw` describe the cameras and lib/vo rectifies
  // (calibration is then filled by the rectifier).
  bool rectified = true;
  StereoCalibration calibration;
  RawCamera left_raw;
  RawCamera right_raw;
  // right_T_left of the raw pair (maps left camera coordinates to right).
  Eigen::Isometry3d right_T_left = Eigen::Isometry3d::Identity();
};

}  // namespace pgloc

#endif  // PGLOC_CORE_STEREO_SEQUENCE_H_
