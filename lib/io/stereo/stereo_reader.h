// Reader and calib.yaml writer for the stereo/ folder of a drive in the pgloc
// dataset format v1 (spec/dataset-format.md, section stereo/):
//   stereo/times.csv   columns frame,t (frame = image file stem, t in s)
//   stereo/left/<frame>.png, stereo/right/<frame>.png
//                      8-bit grey images (existence is checked here; pixels
//                      are lib/vo's business)
// and one calibration, in one of three forms:
//   stereo/calib.yaml  pgloc's: "key: value" lines fx, fy, cx, cy (px) of
//                      the rectified pair, baseline (m), and the left
//                      camera's mount x, y, z (m), roll, pitch, yaw (rad) as
//                      in core/stereo_sequence.h; optional width, height (px).
//                      The images are rectified.
//   stereo/calib.yaml  OpenCV FileStorage (cv::stereoCalibrate's results
//                      saved with cv::FileStorage; told apart by a K1 or M1
//                      key): K1 D1 K2 D2 R T or M1 D1 M2 D2 R T, the images
//                      raw (see ReadOpenCvStereoCalib).
//   stereo/camchain.yaml
//                      Kalibr's camchain (cam0 left, cam1 right), the images
//                      raw (see ReadKalibrCamchain).
// With a raw calibration, lib/vo rectifies (cv::stereoRectify), and the
// optional stereo/mount.yaml (x, y, z, roll, pitch, yaw, all required)
// gives the raw left camera's mount; without it the mount is all zero (a
// camera at the vehicle origin looking straight ahead).
#ifndef PGLOC_IO_STEREO_STEREO_READER_H_
#define PGLOC_IO_STEREO_STEREO_READER_H_

#include <Eigen/Geometry>
#include <string>

#include "common/status.h"
#include "core/stereo_sequence.h"

namespace pgloc {

// Reads <drive_dir>/stereo/. The source is the stereo folder and image paths
// are <stereo>/left|right/<frame>.png (relative if drive_dir is). The
// sequence is rectified with pgloc's calib.yaml, raw (rectified = false,
// left_raw, right_raw, right_T_left) with an OpenCV calib.yaml or a Kalibr
// camchain.yaml. Errors (the first problem found, naming file, line and
// column / key):
// - NotFoundError: no stereo/ folder, no times.csv, neither calib.yaml nor
//   camchain.yaml; DataError: both calib.yaml and camchain.yaml;
// - times.csv: a missing frame or t column, an empty or unusable frame name
//   (path separators, "." or ".."), a duplicated frame, a non-numeric t, t
//   not strictly increasing, a left or right image that does not exist, no
//   frames at all;
// - calib.yaml: a missing key, a non-numeric or non-finite value, fx, fy or
//   baseline <= 0, width / height given but not a positive integer (and any
//   YAML that io/text/yaml_lite.h refuses);
// - OpenCV calib.yaml, camchain.yaml, mount.yaml: as the functions below;
//   a raw calibration without an image size takes it from the first left
//   and right PNG (their IHDR), and they must be PNGs of one size.
StatusOr<StereoSequence> ReadPglocStereo(const std::string& drive_dir);

// A raw (unrectified) stereo pair as calibration tools give it: the two
// cameras (body_T_camera identity) and right_T_left (left camera
// coordinates to right camera coordinates; translation in metres).
struct RawStereoRig {
  RawCamera left;
  RawCamera right;
  Eigen::Isometry3d right_T_left = Eigen::Isometry3d::Identity();
};

// Kalibr camchain.yaml: cam0 (left) and cam1 (right), each with
// camera_model pinhole, intrinsics [fu, fv, pu, pv] (px), distortion_model
// radtan (or radial-tangential; 4 distortion_coeffs k1 k2 p1 p2) or none
// (distortion_coeffs empty or absent), resolution [w, h]; cam1's T_cn_cnm1
// (4x4, cam1_T_cam0 = right_T_left, m) as a list of four rows. Other keys
// (T_cam_imu, rostopic, cam_overlaps, further cameras) are ignored. Errors
// name the file, the line and the dotted key ("cam1.T_cn_cnm1"): a missing
// key, a camera model other than pinhole, a distortion model other than
// radtan / none, a wrong count, fu or fv <= 0, a resolution not > 0,
// T_cn_cnm1 not 4x4, its last row not 0 0 0 1, its rotation not
// orthonormal and proper (max |R^T R - I| > 1e-6; it is re-orthonormalised).
StatusOr<RawStereoRig> ReadKalibrCamchain(const std::string& path);

// OpenCV FileStorage stereo calibration (the "%YAML:1.0" files of
// cv::FileStorage, matrices as !!opencv-matrix rows/cols/dt/data, or plain
// lists of rows): K1, D1, K2, D2, R, T (or M1, D1, M2, D2, R, T as OpenCV's
// stereo_calib sample names them). K: 3x3 camera matrices (fx, fy > 0, last
// row 0 0 1); D: 1xN or Nx1 with N = 4, 5, 8, 12 or 14 (OpenCV's order);
// R (3x3) and T (3x1 or 1x3, m): cv::stereoCalibrate's right_T_left
// (x_right = R x_left + T). The size is image_width and image_height, or
// imageSize / image_size [w, h] (OpenCV writes a cv::Size so), or absent
// (width_px = height_px = 0: ReadPglocStereo takes it from the images).
// Errors name the file, the line and the key, as for Kalibr, and a T longer
// than 10 m (OpenCV gives T in the unit of the board's squares: pgloc wants
// metres).
StatusOr<RawStereoRig> ReadOpenCvStereoCalib(const std::string& path);

// stereo/mount.yaml: x, y, z (m), roll, pitch, yaw (rad), all required and
// finite.
StatusOr<CameraMount> ReadCameraMountYaml(const std::string& path);

// Reads only a calib.yaml of pgloc's form (same rules as above).
StatusOr<StereoCalibration> ReadStereoCalibYaml(const std::string& path);

// Writes calib.yaml atomically with every value in its shortest exact form,
// so ReadStereoCalibYaml returns the same numbers. width / height are
// written when > 0. InvalidArgumentError (nothing written) for a calibration
// the reader would refuse.
Status WriteStereoCalibYaml(const std::string& path,
                            const StereoCalibration& calibration);

// The mount whose VehicleTCamera() is `vehicle_T_camera` (inverse of
// VehicleTCamera; the rotation is taken as given, so it must be orthonormal).
// Angles are in (-pi, pi], pitch in [-pi/2, pi/2]; at pitch = +-pi/2 roll is
// set to 0.
CameraMount MountFromVehicleTCamera(const Eigen::Isometry3d& vehicle_T_camera);

}  // namespace pgloc

#endif  // PGLOC_IO_STEREO_STEREO_READER_H_
