// Kalman filter refining the frame-to-frame camera motion (libviso2's
// "refined by a Kalman filter" step of the paper, section 5.1).
//
// State: the camera's velocity twist w = (rotation rate, translation rate),
// rad/s and m/s, with the motion over dt being (Exp(w_rot dt), w_trans dt)
// (the same xi coordinates as the estimator's covariance). Constant velocity
// model: w is a random walk driven by white acceleration. Measurement: the
// RANSAC motion divided by dt, with its covariance / dt^2. Frames without a
// usable measurement are bridged by the prediction (flagged), up to a limit.
#ifndef PGLOC_VO_MOTION_FILTER_H_
#define PGLOC_VO_MOTION_FILTER_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace pgloc {

struct MotionFilterOptions {
  bool enabled = true;  // false: measurements pass through unchanged
  // Process noise: std of the angular / linear acceleration, rad/s^2, m/s^2.
  double rotation_accel_std_radps2 = 2.0;
  double translation_accel_std_mps2 = 5.0;
  // Consecutive frames that may be bridged by prediction alone, count.
  int max_bridged_frames = 5;
  // Measurements whose innovation has a squared Mahalanobis distance above
  // this are treated as failures and bridged; 0 = no gate. Unitless.
  double gate_chi2 = 0.0;

  bool IsValid(std::string* error) const;
};

struct FilteredMotion {
  bool valid = false;    // a motion is available (measured or bridged)
  bool bridged = false;  // prediction only: the measurement was unusable
  std::string failure;   // why not valid
  Eigen::Isometry3d camera_prev_T_cur = Eigen::Isometry3d::Identity();
  // Of xi over this frame's dt (see motion_estimator.h): rad^2, rad m, m^2.
  Eigen::Matrix<double, 6, 6> covariance =
      Eigen::Matrix<double, 6, 6>::Identity();
};

class MotionFilter {
 public:
  explicit MotionFilter(const MotionFilterOptions& options);

  // One frame of dt_s (> 0). measurement_valid = false: predict only.
  // The covariance is that of the measurement in xi coordinates.
  FilteredMotion Update(bool measurement_valid,
                        const Eigen::Isometry3d& camera_prev_T_cur,
                        const Eigen::Matrix<double, 6, 6>& covariance,
                        double dt_s);

  // Forget the state (after a break in the sequence).
  void Reset();

  bool initialized() const { return initialized_; }

 private:
  MotionFilterOptions options_;
  bool initialized_ = false;
  int bridged_ = 0;  // consecutive bridged frames
  Eigen::Matrix<double, 6, 1> x_ = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 6> p_ = Eigen::Matrix<double, 6, 6>::Identity();
};

}  // namespace pgloc

#endif  // PGLOC_VO_MOTION_FILTER_H_
