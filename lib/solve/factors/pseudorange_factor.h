// The pseudorange factor of the tightly-coupled GNSS mode (issue 10, graph/
// pseudorange_inputs.h). For a vehicle node pose (x, y, yaw) stored relative
// to the solver state's shift, the epoch's height h and the receiver clock
// c_s of the range's system, all in metres:
//
//   l      = (x, y, h) - (ref_local - (shift, 0))
//   v      = (sat - ref_ecef) - J l          (receiver to satellite, ECEF)
//   e      = range - (|v| + c_s)             (observed - predicted)
//   r      = e / sigma
//
// e > 0 means the range is longer than the geometry says, as a reflected
// (NLOS) signal makes it; robust kernels go on top through Ceres' loss
// (DcsLoss, dcs_loss.h). Jacobians, with u = v / |v| the line of sight:
//
//   de/dl = u^T J   (so de/d(x, y, yaw) = (u^T J_0, u^T J_1, 0),
//                    de/dh = u^T J_2),   de/dc_s = -1,   dr = de / sigma
#ifndef PGLOC_SOLVE_FACTORS_PSEUDORANGE_FACTOR_H_
#define PGLOC_SOLVE_FACTORS_PSEUDORANGE_FACTOR_H_

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <cmath>

#include "graph/pseudorange_inputs.h"

namespace pgloc {

// What one range needs, precomputed: sat - ref_ecef, J and ref_local in the
// shifted frame.
struct PseudorangeGeometry {
  Eigen::Vector3d sat_minus_ref_m;
  Eigen::Matrix3d ecef_J_local;
  Eigen::Vector3d ref_local_shifted_m;
  double range_m;

  static PseudorangeGeometry Make(const PseudorangeEpochInputs& epoch,
                                  const PseudorangeMeasurement& m,
                                  const Eigen::Vector2d& shift_m) {
    PseudorangeGeometry g;
    g.sat_minus_ref_m = m.sat_ecef_m - epoch.ref_ecef_m;
    g.ecef_J_local = epoch.ecef_J_local;
    g.ref_local_shifted_m = epoch.ref_local_m;
    g.ref_local_shifted_m.x() -= shift_m.x();
    g.ref_local_shifted_m.y() -= shift_m.y();
    g.range_m = m.range_m;
    return g;
  }

  // e = range - (|v| + clock) [m] and, if not null, de/dl (3 values).
  double Error(const double* pose, const double* height, const double* clock,
               double* de_dl = nullptr) const {
    const double l[3] = {pose[0] - ref_local_shifted_m.x(),
                         pose[1] - ref_local_shifted_m.y(),
                         height[0] - ref_local_shifted_m.z()};
    double v[3];
    double d2 = 0.0;
    for (int r = 0; r < 3; ++r) {
      v[r] = sat_minus_ref_m(r) - ecef_J_local(r, 0) * l[0] -
             ecef_J_local(r, 1) * l[1] - ecef_J_local(r, 2) * l[2];
      d2 += v[r] * v[r];
    }
    const double d = std::sqrt(d2);
    if (de_dl != nullptr) {
      for (int c = 0; c < 3; ++c) {
        de_dl[c] = (v[0] * ecef_J_local(0, c) + v[1] * ecef_J_local(1, c) +
                    v[2] * ecef_J_local(2, c)) /
                   d;
      }
    }
    return range_m - (d + clock[0]);
  }

  // e and its Jacobians into the three blocks' rows, each scaled by
  // `scale` (null blocks skipped): pose (3), height (1), clock (1).
  double ErrorAndJacobians(double const* const* parameters, double** jacobians,
                           double scale) const {
    if (jacobians == nullptr)
      return Error(parameters[0], parameters[1], parameters[2]);
    double de_dl[3];
    const double e = Error(parameters[0], parameters[1], parameters[2], de_dl);
    if (jacobians[0] != nullptr) {
      jacobians[0][0] = scale * de_dl[0];
      jacobians[0][1] = scale * de_dl[1];
      jacobians[0][2] = 0.0;
    }
    if (jacobians[1] != nullptr) jacobians[1][0] = scale * de_dl[2];
    if (jacobians[2] != nullptr) jacobians[2][0] = -scale;
    return e;
  }
};

// r = e / sigma. Blocks: pose (3), height (1), clock (1). Residuals: 1.
class PseudorangeCost : public ceres::SizedCostFunction<1, 3, 1, 1> {
 public:
  PseudorangeCost(const PseudorangeGeometry& geometry, double sigma_m)
      : geometry_(geometry), sigma_m_(sigma_m) {}

  static PseudorangeCost* Create(const PseudorangeGeometry& geometry,
                                 double sigma_m) {
    return new PseudorangeCost(geometry, sigma_m);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    residuals[0] =
        geometry_.ErrorAndJacobians(parameters, jacobians, 1.0 / sigma_m_) /
        sigma_m_;
    return true;
  }

 private:
  const PseudorangeGeometry geometry_;
  const double sigma_m_;
};

}  // namespace pgloc

#endif  // PGLOC_SOLVE_FACTORS_PSEUDORANGE_FACTOR_H_
