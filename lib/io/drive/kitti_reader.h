// Reader for one drive of the KITTI raw dataset, synced and rectified
// ("<date>_drive_<nnnn>_sync/"):
//   image_00/ (left grey), image_01/ (right grey): timestamps.txt (one
//     "YYYY-MM-DD HH:MM:SS.fffffffff" per frame) and data/<10-digit>.png;
//   oxts/: timestamps.txt and data/<10-digit>.txt, one line of 30 values
//     (lat lon alt roll pitch yaw vn ve vf vl vu ax ay az af al au wx wy wz
//     wf wl wu pos_accuracy vel_accuracy navstat numsats posmode velmode
//     orimode);
//   calib_cam_to_cam.txt, calib_velo_to_cam.txt, calib_imu_to_velo.txt,
//     "key: numbers" lines, looked up in the drive folder first and then in
//     its parent (the date folder, where KITTI ships them).
// Times: every timestamp is read as a civil time on the UNIX epoch scale
// (seconds since 1970-01-01 00:00:00, as if UTC; KITTI does not state the
// zone, and only differences matter). Images and oxts share that clock.
#ifndef PGLOC_IO_DRIVE_KITTI_READER_H_
#define PGLOC_IO_DRIVE_KITTI_READER_H_

#include <Eigen/Geometry>
#include <string>
#include <string_view>

#include "common/status.h"
#include "core/drive.h"
#include "core/stereo_sequence.h"

namespace pgloc {

struct KittiRaw {
  // Rectified pair (rectified = true): fx, fy, cx, cy from P_rect_00;
  // baseline = -(P_rect_01[0][3] - P_rect_00[0][3]) / P_rect_01[0][0]
  // (P_rect_00[0][3] is 0 in KITTI, giving -P_rect_01[0][3] / fx); width
  // and height from S_rect_00 (0 if absent); mount = vehicle_T_camera.
  // Frames: frame = 10-digit index, t_s from image_00/timestamps.txt, paths
  // image_00|image_01/data/<frame>.png.
  StereoSequence stereo;
  // Vehicle = IMU frame (x forward, y left, z up). truth: lat, lon, alt of
  // every oxts row; can: speed = vf (m/s), yaw rate = wu (rad/s, about up,
  // counter-clockwise positive) of every oxts row; gnss is empty (oxts is
  // the RTK/INS solution, i.e. truth; a note says so).
  Drive drive;
  // The calibration chain. The rectified left camera is rotated by R_rect_00
  // from the unrectified cam0 (KITTI devkit: x_rect = R_rect_00 *
  // cam_T_velo * x_velo), so vehicle_T_camera =
  // inverse(rect_T_cam0 * cam0_T_velo * velo_T_imu); without R_rect_00 in
  // calib_cam_to_cam.txt rect_T_cam0 is identity (and a note says so).
  Eigen::Isometry3d velo_T_imu = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d cam0_T_velo = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d rect_T_cam0 = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d vehicle_T_camera = Eigen::Isometry3d::Identity();
};

// Reads the drive folder. Errors (the first problem, naming file, line and
// field): a missing folder or file (NotFoundError); a timestamp that is not
// "YYYY-MM-DD HH:MM:SS[.f]" with a valid date and time; image times not
// strictly increasing, oxts times going backwards; a blank line in a
// timestamps file; a listed image or oxts file that does not exist; image_00
// and image_01 with different frame counts; an oxts line without exactly 30
// finite numbers (the field is named, e.g. column 'vf'), |lat| > 90,
// |lon| > 180; a calibration key missing or with the wrong number of values
// or a non-number; a rotation that is not orthonormal (1e-5) and proper; a
// P_rect whose last row is not 0 0 1 0, with fx or fy <= 0, P_rect_01
// intrinsics different from P_rect_00's, or a baseline <= 0 or not finite;
// a camera mount that is not finite; an oxts file with more than one
// non-blank record; S_rect_00 not two positive integers.
StatusOr<KittiRaw> ReadKittiRaw(const std::string& drive_dir);

// Only the Drive of ReadKittiRaw (oxts/ and the folder name, same checks and
// notes), for callers that need truth and CAN but not the images or the
// calibration (which need not be present).
StatusOr<Drive> ReadKittiOxtsDrive(const std::string& drive_dir);

// Seconds since 1970-01-01 00:00:00 of "YYYY-MM-DD HH:MM:SS[.fffffffff]"
// (up to 9 fraction digits; spaces around are ignored). False if malformed.
bool ParseKittiTimestamp(std::string_view text, double* seconds);

}  // namespace pgloc

#endif  // PGLOC_IO_DRIVE_KITTI_READER_H_
