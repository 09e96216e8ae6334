#ifndef PGLOC_COMMON_ANGLES_H_
#define PGLOC_COMMON_ANGLES_H_

#include <cmath>

namespace pgloc {

constexpr double kPi = 3.14159265358979323846;

inline constexpr double DegToRad(double deg) { return deg * kPi / 180.0; }
inline constexpr double RadToDeg(double rad) { return rad * 180.0 / kPi; }

// Wraps an angle to [-pi, pi). Templated so Ceres Jets can use it; the
// floor-based form keeps derivatives intact (d/dx = 1).
template <typename T>
inline T WrapAngle(const T& angle_rad) {
  using std::floor;
  const T two_pi(2.0 * kPi);
  return angle_rad - two_pi * floor((angle_rad + T(kPi)) / two_pi);
}

}  // namespace pgloc

#endif  // PGLOC_COMMON_ANGLES_H_
