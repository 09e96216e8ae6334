// Stereo visual odometry after libviso2 (paper section 5.1): features in
// both rectified images, circle matching against the previous pair, RANSAC
// motion estimation on the reprojection error, Kalman filter refinement.
// With num_threads = 2 the left and right images' feature extraction and
// half of the circle matching run on a persistent worker thread; results are
// bit-identical to num_threads = 1.
#ifndef PGLOC_VO_STEREO_VO_H_
#define PGLOC_VO_STEREO_VO_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "common/status.h"
#include "core/stereo_sequence.h"
#include "vo/circle_matcher.h"
#include "vo/features.h"
#include "vo/motion_estimator.h"
#include "vo/motion_filter.h"

namespace pgloc {

class VoWorker;

struct StereoVoOptions {
  FeatureOptions features;
  CircleMatcherOptions matcher;
  MotionEstimatorOptions motion;
  MotionFilterOptions filter;
  int num_threads = 2;  // 1 or 2, count
  // Fewer features than this in either current image: no estimate, count.
  int min_features = 20;

  bool IsValid(std::string* error) const;
};

// Calibration usable by the VO: fx, fy, baseline > 0 and finite centre.
bool IsValidStereoCalibration(const StereoCalibration& calibration,
                              std::string* error);

struct StereoVoResult {
  bool valid = false;    // false on the first frame and on failures
  bool bridged = false;  // valid, but predicted by the filter only
  std::string failure;   // why not valid, or why bridged
  Eigen::Isometry3d camera_prev_T_cur = Eigen::Isometry3d::Identity();
  // Of the right perturbation xi = (dtheta rad, dt m), camera_prev_T_cur_true
  // = camera_prev_T_cur * (Exp(dtheta), dt), in the current camera frame;
  // the filter's posterior when the filter is on. rad^2, rad m, m^2.
  Eigen::Matrix<double, 6, 6> covariance =
      Eigen::Matrix<double, 6, 6>::Identity();
  int features_left = 0;             // current left image, count
  int features_right = 0;            // current right image, count
  int matches = 0;                   // closed circles, count
  int inliers = 0;                   // RANSAC inliers after refinement, count
  double reprojection_rms_px = 0.0;  // of the inliers, px
  double t_prev_s = 0.0;
  double t_cur_s = 0.0;
};

class StereoVo {
 public:
  // Invalid calibration or options are reported by status() and by every
  // Process() result (valid = false), never by a crash.
  StereoVo(const StereoCalibration& calibration,
           const StereoVoOptions& options);
  ~StereoVo();
  StereoVo(StereoVo&&) noexcept;
  StereoVo& operator=(StereoVo&&) noexcept;

  // 8-bit single-channel rectified images of equal size. The first call
  // returns valid = false.
  StereoVoResult Process(const cv::Mat& left, const cv::Mat& right, double t_s);

  // Forget the previous frame and the filter state.
  void Reset();

  const Status& status() const { return status_; }

 private:
  // Runs left(); right() concurrently when a worker exists.
  template <typename L, typename R>
  void RunPair(L&& left, R&& right);

  StereoCalibration calibration_;
  StereoVoOptions options_;
  Status status_;
  std::unique_ptr<CircleMatcher> matcher_;
  std::unique_ptr<MotionEstimator> estimator_;
  std::unique_ptr<MotionFilter> filter_;
  std::unique_ptr<VoWorker> worker_;  // null with num_threads = 1
  bool has_prev_ = false;
  double t_prev_s_ = 0.0;
  ImageFeatures prev_left_;
  ImageFeatures prev_right_;
};

}  // namespace pgloc

#endif  // PGLOC_VO_STEREO_VO_H_
