// Odometry with a yaw-rate bias state (the G3 bias estimation): the
// relative-pose factor (relative_pose_factor.h) with its measurement
// corrected for the bias b (rad/s) over the edge's duration dt,
// Z(b) = CorrectForYawRateBias(Z, dt, b) (lib/graph/pose_graph.h):
//
//   a      = -b dt / 2
//   Z(b)   = ( R(a) t_z,  θ_z - b dt )
//   r      = S e(X_i, X_j, Z(b))
//
// Jacobians: de/dX_i, de/dX_j those of the relative-pose factor at Z(b);
// for b, with z = Z(b): dz_xy/db = (z_y, -z_x) dt / 2, dz_θ/db = -dt, and
// e_xy = R(z_θ)^T (l - z_xy) gives de_xy/dz_θ = (e_y, -e_x), de_θ/dz_θ = -1:
//
//   de/db = [ -R(z_θ)^T dz_xy/db - dt (e_y, -e_x) ]
//           [  dt                                  ]
#ifndef PGLOC_SOLVE_FACTORS_ODOMETRY_BIAS_FACTOR_H_
#define PGLOC_SOLVE_FACTORS_ODOMETRY_BIAS_FACTOR_H_

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "common/pose2.h"
#include "graph/pose_graph.h"
#include "solve/factors/relative_pose_factor.h"

namespace pgloc {

// Blocks: X_i (3), X_j (3), b (1). Residuals: 3.
class OdometryBiasFactor : public ceres::SizedCostFunction<3, 3, 3, 1> {
 public:
  OdometryBiasFactor(const Pose2& i_T_j_measured, double duration_s,
                     const Eigen::Matrix3d& sqrt_information)
      : z_(i_T_j_measured),
        duration_s_(duration_s),
        sqrt_information_(sqrt_information) {}

  // Ω, not S: the factor takes its square root.
  static OdometryBiasFactor* Create(const Pose2& i_T_j_measured,
                                    double duration_s,
                                    const Eigen::Matrix3d& information) {
    return new OdometryBiasFactor(i_T_j_measured, duration_s,
                                  SqrtInformation(information));
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    double zc[3];
    CorrectForYawRateBias(z_, duration_s_, parameters[2][0], zc);
    const double cz = std::cos(zc[2]), sz = std::sin(zc[2]);
    double* ji = jacobians != nullptr ? jacobians[0] : nullptr;
    double* jj = jacobians != nullptr ? jacobians[1] : nullptr;
    double* jb = jacobians != nullptr ? jacobians[2] : nullptr;
    double e[3], ei[9], ej[9];
    RelativePoseErrorAndJacobians(parameters[0], parameters[1], zc, cz, sz, e,
                                  ji ? ei : nullptr, jj ? ej : nullptr);
    Whiten3(sqrt_information_, e, residuals);
    if (ji != nullptr) Whiten3(sqrt_information_, ei, 3, ji);
    if (jj != nullptr) Whiten3(sqrt_information_, ej, 3, jj);
    if (jb != nullptr) {
      const double vx = 0.5 * duration_s_ * zc[1];
      const double vy = -0.5 * duration_s_ * zc[0];
      const double eb[3] = {-(cz * vx + sz * vy) - duration_s_ * e[1],
                            -(-sz * vx + cz * vy) + duration_s_ * e[0],
                            duration_s_};
      Whiten3(sqrt_information_, eb, 1, jb);
    }
    return true;
  }

 private:
  const Pose2 z_;  // before the bias correction
  const double duration_s_;
  const Eigen::Matrix3d sqrt_information_;
};

}  // namespace pgloc

#endif  // PGLOC_SOLVE_FACTORS_ODOMETRY_BIAS_FACTOR_H_
