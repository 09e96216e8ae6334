// The one residual every graph model uses (paper eq. 1): for nodes
// X_i = (t_i, θ_i), X_j = (t_j, θ_j) and measurement Z = (t_z, θ_z),
//
//   e = [ R(θ_z)^T ( R(θ_i)^T (t_j - t_i) - t_z ) ]
//       [ wrap(θ_j - θ_i - θ_z)                  ]
//
// and the weighted residual r = S e with S^T S = Ω.
//
// This is log(Z^-1 X_i^-1 X_j) in the chart g2o uses for SE(2) (the paper's
// solver, section 3): the translation of the relative pose, not V(θ)^-1 times
// it. The two agree to first order at e = 0; the chart matters for GNSS edges,
// whose heading carries no information: with the exact log, a GNSS node's
// free heading would rotate and scale its position error by V(θ)^-1.
// The angle stays on its manifold through wrap() here and Pose2Manifold.
#ifndef PGLOC_SOLVE_RELATIVE_POSE_ERROR_H_
#define PGLOC_SOLVE_RELATIVE_POSE_ERROR_H_

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>
#include <cmath>

#include "common/angles.h"
#include "common/pose2.h"
#include "graph/pose_graph.h"

namespace pgloc {

// Shared residual math; `pose_i`, `pose_j` and `z` are (x_m, y_m, yaw_rad).
template <typename T, typename Z>
void RelativePoseError(const T* pose_i, const T* pose_j, const Z* z, T* error) {
  using std::cos;
  using std::sin;
  const T dx = pose_j[0] - pose_i[0];
  const T dy = pose_j[1] - pose_i[1];
  const T ci = cos(pose_i[2]), si = sin(pose_i[2]);
  // R(θ_i)^T (t_j - t_i) - t_z
  const T lx = ci * dx + si * dy - T(z[0]);
  const T ly = -si * dx + ci * dy - T(z[1]);
  const Z cz = cos(z[2]), sz = sin(z[2]);
  error[0] = T(cz) * lx + T(sz) * ly;
  error[1] = T(-sz) * lx + T(cz) * ly;
  error[2] = WrapAngle(pose_j[2] - pose_i[2] - T(z[2]));
}

template <typename T>
void RelativePoseError(const T* pose_i, const T* pose_j, const Pose2& z,
                       T* error) {
  const double zz[3] = {z.x_m, z.y_m, z.yaw_rad};
  RelativePoseError(pose_i, pose_j, zz, error);
}

template <typename T>
void Whiten(const Eigen::Matrix3d& s, const T* e, T* residual) {
  for (int r = 0; r < 3; ++r) {
    residual[r] = T(s(r, 0)) * e[0] + T(s(r, 1)) * e[1] + T(s(r, 2)) * e[2];
  }
}

// S with S^T S = Ω for a symmetric positive semi-definite Ω (rows of a
// zero-information direction are zero, e.g. a GNSS edge's heading).
Eigen::Matrix3d SqrtInformation(const Eigen::Matrix3d& information);

// Edge between two optimised (or constant) nodes.
class RelativePoseCost {
 public:
  RelativePoseCost(const Pose2& i_T_j_measured,
                   const Eigen::Matrix3d& sqrt_information)
      : i_T_j_measured_(i_T_j_measured), sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* pose_i, const T* pose_j, T* residual) const {
    T e[3];
    RelativePoseError(pose_i, pose_j, i_T_j_measured_, e);
    Whiten(sqrt_information_, e, residual);
    return true;
  }

  static ceres::CostFunction* Create(const Pose2& i_T_j_measured,
                                     const Eigen::Matrix3d& information) {
    return new ceres::AutoDiffCostFunction<RelativePoseCost, 3, 3, 3>(
        new RelativePoseCost(i_T_j_measured, SqrtInformation(information)));
  }

 private:
  const Pose2 i_T_j_measured_;
  const Eigen::Matrix3d sqrt_information_;
};

// Edge from a fixed pose (the UTM origin, a fixed GNSS node, a window's first
// node) to an optimised node: the same residual with X_i a constant.
class RelativePoseFromFixedCost {
 public:
  RelativePoseFromFixedCost(const Pose2& world_T_i, const Pose2& i_T_j_measured,
                            const Eigen::Matrix3d& sqrt_information)
      : world_T_i_(world_T_i),
        i_T_j_measured_(i_T_j_measured),
        sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* pose_j, T* residual) const {
    const T pose_i[3] = {T(world_T_i_.x_m), T(world_T_i_.y_m),
                         T(world_T_i_.yaw_rad)};
    T e[3];
    RelativePoseError(pose_i, pose_j, i_T_j_measured_, e);
    Whiten(sqrt_information_, e, residual);
    return true;
  }

  static ceres::CostFunction* Create(const Pose2& world_T_i,
                                     const Pose2& i_T_j_measured,
                                     const Eigen::Matrix3d& information) {
    return new ceres::AutoDiffCostFunction<RelativePoseFromFixedCost, 3, 3>(
        new RelativePoseFromFixedCost(world_T_i, i_T_j_measured,
                                      SqrtInformation(information)));
  }

 private:
  const Pose2 world_T_i_;
  const Pose2 i_T_j_measured_;
  const Eigen::Matrix3d sqrt_information_;
};

// Odometry edge with a yaw-rate bias state b (rad/s): the same residual with
// the measurement corrected for the bias, Z(b) = CorrectForYawRateBias(Z,
// dt, b) (lib/graph/pose_graph.h).
class OdometryWithBiasCost {
 public:
  OdometryWithBiasCost(const Pose2& i_T_j_measured, double duration_s,
                       const Eigen::Matrix3d& sqrt_information)
      : i_T_j_measured_(i_T_j_measured),
        duration_s_(duration_s),
        sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* pose_i, const T* pose_j, const T* bias_radps,
                  T* residual) const {
    T z[3];
    CorrectForYawRateBias(i_T_j_measured_, duration_s_, bias_radps[0], z);
    T e[3];
    RelativePoseError(pose_i, pose_j, z, e);
    Whiten(sqrt_information_, e, residual);
    return true;
  }

  static ceres::CostFunction* Create(const Pose2& i_T_j_measured,
                                     double duration_s,
                                     const Eigen::Matrix3d& information) {
    return new ceres::AutoDiffCostFunction<OdometryWithBiasCost, 3, 3, 3, 1>(
        new OdometryWithBiasCost(i_T_j_measured, duration_s,
                                 SqrtInformation(information)));
  }

 private:
  const Pose2 i_T_j_measured_;
  const double duration_s_;
  const Eigen::Matrix3d sqrt_information_;
};

// Scalar state difference, r = sqrt(Ω) (b_j - b_i - mean): the bias random
// walk (two states) or, with b_i a constant, its prior.
class ScalarDifferenceCost {
 public:
  ScalarDifferenceCost(double mean, double sqrt_information)
      : mean_(mean), sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* b_i, const T* b_j, T* residual) const {
    residual[0] = T(sqrt_information_) * (b_j[0] - b_i[0] - T(mean_));
    return true;
  }

  static ceres::CostFunction* Create(double mean, double information) {
    return new ceres::AutoDiffCostFunction<ScalarDifferenceCost, 1, 1, 1>(
        new ScalarDifferenceCost(mean, std::sqrt(information)));
  }

 private:
  const double mean_;
  const double sqrt_information_;
};

class ScalarPriorCost {
 public:
  ScalarPriorCost(double mean, double sqrt_information)
      : mean_(mean), sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* b, T* residual) const {
    residual[0] = T(sqrt_information_) * (b[0] - T(mean_));
    return true;
  }

  static ceres::CostFunction* Create(double mean, double information) {
    return new ceres::AutoDiffCostFunction<ScalarPriorCost, 1, 1>(
        new ScalarPriorCost(mean, std::sqrt(information)));
  }

 private:
  const double mean_;
  const double sqrt_information_;
};

}  // namespace pgloc

#endif  // PGLOC_SOLVE_RELATIVE_POSE_ERROR_H_
