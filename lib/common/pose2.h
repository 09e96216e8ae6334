// SE(2) poses. Frames are named as a_T_b: the pose of frame b in frame a,
// mapping points from b to a (p_a = a_T_b * p_b).
#ifndef PGLOC_COMMON_POSE2_H_
#define PGLOC_COMMON_POSE2_H_

#include <Eigen/Core>
#include <cmath>

#include "common/angles.h"

namespace pgloc {

struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;

  Pose2() = default;
  Pose2(double x, double y, double yaw) : x_m(x), y_m(y), yaw_rad(yaw) {}

  static Pose2 Identity() { return Pose2(); }

  Pose2 operator*(const Pose2& b) const {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    return Pose2(x_m + c * b.x_m - s * b.y_m, y_m + s * b.x_m + c * b.y_m,
                 WrapAngle(yaw_rad + b.yaw_rad));
  }
  Pose2 Inverse() const {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    return Pose2(-c * x_m - s * y_m, s * x_m - c * y_m, WrapAngle(-yaw_rad));
  }
  Eigen::Vector2d Translation() const { return {x_m, y_m}; }
  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    return {x_m + c * p.x() - s * p.y(), y_m + s * p.x() + c * p.y()};
  }
};

// Exact SE(2) exponential and logarithm, tangent ordered (x, y, yaw):
// exp([rho; w]) = (V(w) rho, w), V(w) = [sin w/w, -(1-cos w)/w; (1-cos w)/w,
// sin w/w].
Pose2 Exp(const Eigen::Vector3d& tangent);
Eigen::Vector3d Log(const Pose2& pose);

// Linear interpolation of two poses, yaw along the shorter arc.
Pose2 Interpolate(const Pose2& a, const Pose2& b, double fraction);

}  // namespace pgloc

#endif  // PGLOC_COMMON_POSE2_H_
