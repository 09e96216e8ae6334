// The relative-pose factor every graph model uses (paper eq. 1): odometry
// edges, GNSS edges from the fixed UTM origin (G1, G2) and the identity edge
// between a GNSS node and its vehicle node (G2, G3). For nodes
// X_i = (t_i, θ_i), X_j = (t_j, θ_j) and measurement Z = (t_z, θ_z):
//
//   l = R(θ_i)^T (t_j - t_i)
//   e = [ R(θ_z)^T (l - t_z)        ]
//       [ wrap(θ_j - θ_i - θ_z)     ]
//   r = S e,   S^T S = Ω
//
// This is log(Z^-1 X_i^-1 X_j) in the chart g2o uses for SE(2) (the paper's
// solver, section 3): the translation of the relative pose, not V(θ)^-1 times
// it. The two agree to first order at e = 0; the chart matters for GNSS edges,
// whose heading carries no information: with the exact log, a GNSS node's
// free heading would rotate and scale its position error by V(θ)^-1.
//
// Jacobians (analytic, as Cartographer's AnalyticalSpaCostFunction2D), with
// A = R(θ_z)^T R(θ_i)^T and u = (-s_i dx + c_i dy), w = (-c_i dx - s_i dy):
//
//   de/dX_j = [ A  0 ]      de/dX_i = [ -A  R(θ_z)^T (u, w) ]
//             [ 0  1 ]                [  0       -1         ]
//
// and dr/dX = S de/dX. The heading stays on its manifold through wrap() here
// and Pose2Manifold (Plus is x + δ with the heading wrapped, so these are
// also the Jacobians in the tangent space). A fixed X_i (the UTM origin, a
// fixed GNSS node, a window's first node) is the same factor with X_i's block
// held constant.
#ifndef PGLOC_SOLVE_FACTORS_RELATIVE_POSE_FACTOR_H_
#define PGLOC_SOLVE_FACTORS_RELATIVE_POSE_FACTOR_H_

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <cmath>

#include "common/angles.h"
#include "common/pose2.h"

namespace pgloc {

// S with S^T S = Ω for a symmetric positive semi-definite Ω (rows of a
// zero-information direction are zero, e.g. a GNSS edge's heading).
Eigen::Matrix3d SqrtInformation(const Eigen::Matrix3d& information);

// The unwhitened error e of the header comment and, where not null, its
// row-major 3x3 Jacobians de/dX_i, de/dX_j. `z` is (x_m, y_m, yaw_rad),
// cz, sz the cosine and sine of z's yaw. Shared with the bias-corrected
// odometry factor (odometry_bias_factor.h); inline, as it runs once per
// factor per linearisation.
inline void RelativePoseErrorAndJacobians(const double* pose_i,
                                          const double* pose_j, const double* z,
                                          double cz, double sz, double* e,
                                          double* de_di, double* de_dj) {
  const double dx = pose_j[0] - pose_i[0];
  const double dy = pose_j[1] - pose_i[1];
  const double ci = std::cos(pose_i[2]), si = std::sin(pose_i[2]);
  const double lx = ci * dx + si * dy - z[0];
  const double ly = -si * dx + ci * dy - z[1];
  e[0] = cz * lx + sz * ly;
  e[1] = -sz * lx + cz * ly;
  e[2] = WrapAngle(pose_j[2] - pose_i[2] - z[2]);
  if (de_di == nullptr && de_dj == nullptr) return;
  const double a00 = cz * ci - sz * si, a01 = cz * si + sz * ci;
  const double a10 = -sz * ci - cz * si, a11 = -sz * si + cz * ci;
  if (de_dj != nullptr) {
    de_dj[0] = a00, de_dj[1] = a01, de_dj[2] = 0.0;
    de_dj[3] = a10, de_dj[4] = a11, de_dj[5] = 0.0;
    de_dj[6] = 0.0, de_dj[7] = 0.0, de_dj[8] = 1.0;
  }
  if (de_di != nullptr) {
    const double u = -si * dx + ci * dy, w = -ci * dx - si * dy;
    de_di[0] = -a00, de_di[1] = -a01, de_di[2] = cz * u + sz * w;
    de_di[3] = -a10, de_di[4] = -a11, de_di[5] = -sz * u + cz * w;
    de_di[6] = 0.0, de_di[7] = 0.0, de_di[8] = -1.0;
  }
}

// out = S in for a 3-vector, and for a row-major 3 x cols matrix.
inline void Whiten3(const Eigen::Matrix3d& s, const double* in, double* out) {
  for (int r = 0; r < 3; ++r)
    out[r] = s(r, 0) * in[0] + s(r, 1) * in[1] + s(r, 2) * in[2];
}
inline void Whiten3(const Eigen::Matrix3d& s, const double* in, int cols,
                    double* out) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < cols; ++c) {
      out[r * cols + c] =
          s(r, 0) * in[c] + s(r, 1) * in[cols + c] + s(r, 2) * in[2 * cols + c];
    }
  }
}

// Blocks: X_i (3), X_j (3). Residuals: 3.
class RelativePoseFactor : public ceres::SizedCostFunction<3, 3, 3> {
 public:
  RelativePoseFactor(const Pose2& i_T_j_measured,
                     const Eigen::Matrix3d& sqrt_information)
      : z_{i_T_j_measured.x_m, i_T_j_measured.y_m, i_T_j_measured.yaw_rad},
        cos_z_(std::cos(i_T_j_measured.yaw_rad)),
        sin_z_(std::sin(i_T_j_measured.yaw_rad)),
        sqrt_information_(sqrt_information) {}

  // Ω, not S: the factor takes its square root.
  static RelativePoseFactor* Create(const Pose2& i_T_j_measured,
                                    const Eigen::Matrix3d& information) {
    return new RelativePoseFactor(i_T_j_measured, SqrtInformation(information));
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    double e[3], ei[9], ej[9];
    double* ji = jacobians != nullptr ? jacobians[0] : nullptr;
    double* jj = jacobians != nullptr ? jacobians[1] : nullptr;
    RelativePoseErrorAndJacobians(parameters[0], parameters[1], z_, cos_z_,
                                  sin_z_, e, ji ? ei : nullptr,
                                  jj ? ej : nullptr);
    Whiten3(sqrt_information_, e, residuals);
    if (ji != nullptr) Whiten3(sqrt_information_, ei, 3, ji);
    if (jj != nullptr) Whiten3(sqrt_information_, ej, 3, jj);
    return true;
  }

 private:
  const double z_[3];
  const double cos_z_, sin_z_;
  const Eigen::Matrix3d sqrt_information_;
};

}  // namespace pgloc

#endif  // PGLOC_SOLVE_FACTORS_RELATIVE_POSE_FACTOR_H_
