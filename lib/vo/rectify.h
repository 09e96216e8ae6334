// Stereo rectification (OpenCV) and loading of rectified 8-bit grey pairs.
//
// For a raw sequence (StereoSequence::rectified == false) the rectifier runs
// cv::stereoRectify on left_raw / right_raw / right_T_left with
// CALIB_ZERO_DISPARITY (both rectified cameras share cx, cy) and
// options.alpha (0: the rectified images hold valid pixels only), and builds
// the cv::initUndistortRectifyMap maps that cv::remap applies.
//
// The rectified calibration: fx, fy, cx, cy from P1, baseline =
// -P2(0,3) / P2(0,0) (> 0: the right camera at +x), the raw image size.
//
// Mount: the rectified left camera has the raw left camera's centre but is
// rotated by R1 (x_rect = R1 * x_raw). The sequence's calibration.mount of a
// raw sequence is read as the mount of the raw left camera, and R1 is folded
// in: VehicleTCamera(calibration().mount) = VehicleTCamera(seq mount) *
// [R1^T | 0], so motion estimated in rectified coordinates maps to the
// vehicle correctly. (For EuRoC, whose mount is an arbitrary identity-forward
// one, this only turns "forward" by R1's few tenths of a degree.)
//
// An already rectified sequence gives a pass-through rectifier whose
// calibration is the sequence's.
#ifndef PGLOC_VO_RECTIFY_H_
#define PGLOC_VO_RECTIFY_H_

#include <Eigen/Core>
#include <cstddef>
#include <opencv2/core.hpp>
#include <string>
#include <utility>

#include "common/status.h"
#include "core/stereo_sequence.h"

namespace pgloc {

struct StereoRectifierOptions {
  // Free scaling parameter of cv::stereoRectify, in [0, 1]: 0 zooms in so
  // that every rectified pixel is valid (no black border), 1 keeps every raw
  // pixel (with black borders). Dimensionless.
  double alpha = 0.0;

  // False (with a reason in *error if not null) unless alpha is in [0, 1].
  bool IsValid(std::string* error) const;
};

class StereoRectifier {
 public:
  // Errors: InvalidArgumentError for invalid options; DataError for a raw
  // pair that cannot be rectified: image sizes not > 0 or different between
  // the cameras, K with fx or fy <= 0 or not finite, a distortion vector not
  // of 0, 4, 5, 8, 12 or 14 finite values, right_T_left not finite or with a
  // baseline under 1 mm, a pair that is not side by side (|P2(1,3)| >
  // |P2(0,3)|), the right camera on the left camera's -x (swapped
  // cameras), or OpenCV failing.
  static StatusOr<StereoRectifier> Create(
      const StereoSequence& seq, const StereoRectifierOptions& options = {});

  // The rectified pair (see the file comment).
  const StereoCalibration& calibration() const { return calibration_; }
  // True if the sequence was already rectified (Rectify copies).
  bool passthrough() const { return passthrough_; }
  // R1 and R2 of cv::stereoRectify: rectified_R_raw of each camera
  // (identity for a pass-through rectifier).
  const Eigen::Matrix3d& left_rect_R_raw() const { return left_rect_R_raw_; }
  const Eigen::Matrix3d& right_rect_R_raw() const { return right_rect_R_raw_; }
  // Size the raw images must have (the calibration's for a pass-through).
  int raw_width_px() const { return raw_width_px_; }
  int raw_height_px() const { return raw_height_px_; }

  // Rectifies a raw pair (bilinear, black outside the raw image). The inputs
  // must be 8-bit single-channel images of raw_width_px x raw_height_px
  // (InvalidArgumentError otherwise; a pass-through checks only the type and
  // that both sizes match). Outputs are new images (never share the inputs).
  Status Rectify(const cv::Mat& left_raw, const cv::Mat& right_raw,
                 cv::Mat* left, cv::Mat* right) const;

 private:
  StereoRectifier() = default;

  StereoCalibration calibration_;
  bool passthrough_ = true;
  Eigen::Matrix3d left_rect_R_raw_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d right_rect_R_raw_ = Eigen::Matrix3d::Identity();
  int raw_width_px_ = 0;
  int raw_height_px_ = 0;
  cv::Mat left_map_x_, left_map_y_;  // CV_32FC1
  cv::Mat right_map_x_, right_map_y_;
};

// Loads frame `index` of `seq` as 8-bit grey images (left, right): colour
// images are converted to grey, other depths are refused. A rectified
// sequence is returned as read (the rectifier is not needed; if the
// calibration gives a size, the images must have it); a raw sequence is
// rectified with `rectifier`, which must have been created from it.
// Errors name the file: NotFoundError for a missing image, DataError for an
// undecodable one, a depth other than 8 bits, left and right of different
// sizes, or a size other than expected; InvalidArgumentError for an index
// out of range or a raw sequence without a (non pass-through) rectifier.
StatusOr<std::pair<cv::Mat, cv::Mat>> LoadStereoPair(
    const StereoSequence& seq, size_t index,
    const StereoRectifier* rectifier = nullptr);

}  // namespace pgloc

#endif  // PGLOC_VO_RECTIFY_H_
