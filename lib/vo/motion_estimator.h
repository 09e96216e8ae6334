// Frame-to-frame camera motion from circle matches, as in libviso2: points
// triangulated in the previous rectified pair, RANSAC on minimal sets of 3
// points (each hypothesis by Gauss-Newton on the reprojection error into both
// current images), then Gauss-Newton on all inliers.
//
// Parameterisation: the motion is prev_T_cur = (R, t) (maps current camera
// coordinates to previous ones). Updates and the covariance use the right
// perturbation xi = (dtheta, dt): prev_T_cur_true = prev_T_cur * (Exp(dtheta),
// dt), i.e. rotation vector (rad) then translation (m), both in the current
// camera frame.
#ifndef PGLOC_VO_MOTION_ESTIMATOR_H_
#define PGLOC_VO_MOTION_ESTIMATOR_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "core/stereo_sequence.h"
#include "vo/circle_matcher.h"

namespace pgloc {

struct MotionEstimatorOptions {
  int ransac_iterations = 200;  // minimal-set hypotheses, count
  // A match is an inlier when its reprojection error is below this in both
  // current images, px.
  double inlier_threshold_px = 2.0;
  // Hypotheses are scored on at most this many matches (an even spread);
  // the refinement uses all. 0 = all, count.
  int ransac_max_points = 500;
  int min_matches = 6;  // triangulated matches needed to try, count
  int min_inliers = 6;  // inliers needed for a valid estimate, count
  // Matches with a smaller previous disparity are too far to triangulate, px.
  double min_disparity_px = 0.5;
  int max_iterations = 30;  // Gauss-Newton iterations per solve, count
  // Converged when the Gauss-Newton step is below this (rad and m mixed,
  // Euclidean norm of xi).
  double convergence_step = 1e-10;
  uint32_t seed = 0;  // RANSAC sampling seed; equal seeds, equal results

  bool IsValid(std::string* error) const;
};

struct MotionEstimate {
  bool valid = false;
  std::string failure;  // why not valid
  Eigen::Isometry3d camera_prev_T_cur = Eigen::Isometry3d::Identity();
  // Of xi (see the top of the file): sigma^2 (J^T J)^-1 with sigma^2 the
  // residual variance of the final fit. rad^2, rad m, m^2.
  Eigen::Matrix<double, 6, 6> covariance =
      Eigen::Matrix<double, 6, 6>::Identity();
  int matches = 0;  // matches that could be triangulated, count
  int inliers = 0;  // count
  // sqrt(mean squared Euclidean reprojection error) over the inliers'
  // left and right observations, px.
  double reprojection_rms_px = 0.0;
  int iterations = 0;           // Gauss-Newton iterations of the final fit
  std::vector<int> inlier_ids;  // indices into the input matches
};

class MotionEstimator {
 public:
  // The calibration must be valid (fx, fy, baseline > 0): a programmer error
  // otherwise, since StereoVo checks it first.
  MotionEstimator(const StereoCalibration& calibration,
                  const MotionEstimatorOptions& options);

  MotionEstimate Estimate(const std::vector<StereoMatch>& matches) const;

 private:
  StereoCalibration calibration_;
  MotionEstimatorOptions options_;
};

}  // namespace pgloc

#endif  // PGLOC_VO_MOTION_ESTIMATOR_H_
