#include "common/pose2.h"

namespace pgloc {
namespace {
// sin(w)/w and (1-cos(w))/w with Taylor series near zero.
void VCoefficients(double w, double* a, double* b) {
  if (std::abs(w) < 1e-6) {
    *a = 1.0 - w * w / 6.0;
    *b = w / 2.0;
  } else {
    *a = std::sin(w) / w;
    *b = (1.0 - std::cos(w)) / w;
  }
}
}  // namespace

Pose2 Exp(const Eigen::Vector3d& tangent) {
  double a, b;
  const double w = tangent.z();
  VCoefficients(w, &a, &b);
  return Pose2(a * tangent.x() - b * tangent.y(),
               b * tangent.x() + a * tangent.y(), WrapAngle(w));
}

Eigen::Vector3d Log(const Pose2& pose) {
  double a, b;
  const double w = WrapAngle(pose.yaw_rad);
  VCoefficients(w, &a, &b);
  // V^-1 = 1/(a^2+b^2) [a, b; -b, a]
  const double d = a * a + b * b;
  return {(a * pose.x_m + b * pose.y_m) / d, (-b * pose.x_m + a * pose.y_m) / d,
          w};
}

Pose2 Interpolate(const Pose2& a, const Pose2& b, double f) {
  return Pose2(a.x_m + f * (b.x_m - a.x_m), a.y_m + f * (b.y_m - a.y_m),
               WrapAngle(a.yaw_rad + f * WrapAngle(b.yaw_rad - a.yaw_rad)));
}

}  // namespace pgloc
