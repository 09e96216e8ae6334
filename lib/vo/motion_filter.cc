#include "vo/motion_filter.h"

#include <Eigen/Cholesky>
#include <cmath>

namespace pgloc {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

Vector6d ToXi(const Eigen::Isometry3d& m) {
  const Eigen::AngleAxisd aa(m.linear());
  Vector6d xi;
  xi << aa.angle() * aa.axis(), m.translation();
  return xi;
}

Eigen::Isometry3d FromXi(const Vector6d& xi) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w = xi.head<3>();
  const double angle = w.norm();
  if (angle > 1e-15) {
    m.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  }
  m.translation() = xi.tail<3>();
  return m;
}

}  // namespace

bool MotionFilterOptions::IsValid(std::string* error) const {
  if (!(rotation_accel_std_radps2 > 0.0) ||
      !(translation_accel_std_mps2 > 0.0)) {
    *error = "motion filter: acceleration stds must be > 0";
    return false;
  }
  if (max_bridged_frames < 0) {
    *error = "motion filter: max_bridged_frames must be >= 0";
    return false;
  }
  if (!(gate_chi2 >= 0.0)) {
    *error = "motion filter: gate_chi2 must be >= 0";
    return false;
  }
  return true;
}

MotionFilter::MotionFilter(const MotionFilterOptions& options)
    : options_(options) {}

void MotionFilter::Reset() {
  initialized_ = false;
  bridged_ = 0;
  x_.setZero();
  p_.setIdentity();
}

FilteredMotion MotionFilter::Update(bool measurement_valid,
                                    const Eigen::Isometry3d& camera_prev_T_cur,
                                    const Matrix6d& covariance, double dt_s) {
  FilteredMotion out;
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    out.failure = "motion filter: time step must be > 0";
    return out;
  }
  if (!options_.enabled) {
    out.valid = measurement_valid;
    if (!measurement_valid) out.failure = "no valid measurement";
    out.camera_prev_T_cur = camera_prev_T_cur;
    out.covariance = covariance;
    return out;
  }

  const Vector6d z = ToXi(camera_prev_T_cur) / dt_s;
  const Matrix6d r = covariance / (dt_s * dt_s);
  bool use = measurement_valid && z.allFinite() && r.allFinite();
  if (!initialized_) {
    if (!use) {
      out.failure = "no valid measurement and no filter state to bridge";
      return out;
    }
    // First measurement: start from it (nothing to fuse with yet).
    x_ = z;
    p_ = r;
    initialized_ = true;
    bridged_ = 0;
    out.valid = true;
    out.camera_prev_T_cur = FromXi(x_ * dt_s);
    out.covariance = p_ * dt_s * dt_s;
    return out;
  }

  // Predict: constant velocity, velocity random walk over dt.
  Vector6d q;
  const double sr = options_.rotation_accel_std_radps2 * dt_s;
  const double st = options_.translation_accel_std_mps2 * dt_s;
  q << sr * sr, sr * sr, sr * sr, st * st, st * st, st * st;
  p_ += q.asDiagonal();

  std::string gated;
  if (use) {
    const Vector6d innovation = z - x_;
    const Matrix6d s = p_ + r;
    const Eigen::LDLT<Matrix6d> ldlt(s);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) {
      use = false;
      gated = "singular innovation covariance";
    } else {
      const double d2 = innovation.dot(ldlt.solve(innovation));
      if (options_.gate_chi2 > 0.0 && d2 > options_.gate_chi2) {
        use = false;
        gated = "measurement gated (chi2 " + std::to_string(d2) + ")";
      } else {
        // K = P S^-1; Joseph form keeps P symmetric positive definite.
        const Matrix6d k = ldlt.solve(p_).transpose();
        x_ += k * innovation;
        const Matrix6d ik = Matrix6d::Identity() - k;
        p_ = ik * p_ * ik.transpose() + k * r * k.transpose();
        p_ = 0.5 * (p_ + p_.transpose());
      }
    }
  }
  if (use) {
    bridged_ = 0;
  } else {
    if (bridged_ >= options_.max_bridged_frames) {
      out.failure = gated.empty()
                        ? "no valid measurement; bridging limit of " +
                              std::to_string(options_.max_bridged_frames) +
                              " frames reached"
                        : gated + "; bridging limit reached";
      Reset();
      return out;
    }
    ++bridged_;
    out.bridged = true;
    out.failure = gated.empty() ? "no valid measurement" : gated;
  }
  out.valid = true;
  out.camera_prev_T_cur = FromXi(x_ * dt_s);
  out.covariance = p_ * dt_s * dt_s;
  return out;
}

}  // namespace pgloc
