// SE(2) pose parameter block (x_m, y_m, yaw_rad): Euclidean in x, y, and the
// heading kept in [-pi, pi) by Plus/Minus.
#ifndef PGLOC_SOLVE_POSE2_MANIFOLD_H_
#define PGLOC_SOLVE_POSE2_MANIFOLD_H_

#include <ceres/manifold.h>

namespace pgloc {

class Pose2Manifold : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 3; }
  int TangentSize() const override { return 3; }
  bool Plus(const double* x, const double* delta,
            double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x,
             double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

}  // namespace pgloc

#endif  // PGLOC_SOLVE_POSE2_MANIFOLD_H_
