// Residuals of the tightly-coupled GNSS mode (issue 10, graph/
// pseudorange_inputs.h). For a vehicle node pose (x, y, yaw) stored relative
// to the Ceres state's shift, the epoch's height h and the receiver clock
// c_s of the range's system, all in metres:
//
//   l      = (x, y, h) - (ref_local - (shift, 0))
//   x_ecef = ref_ecef + J l
//   e      = range - (|sat - x_ecef| + c_s)          (observed - predicted)
//
// e > 0 means the range is longer than the geometry says, as a reflected
// (NLOS) signal makes it. PseudorangeCost whitens e by the range's sigma
// (r = e / sigma, robust kernels on top through Ceres' loss, DcsLoss);
// MaxMixturePseudorangeCost evaluates the max-mixture of gnss/
// nlos_mixture.h:
//
//   k   = argmin_j  0.5 ((e - mu_j) / sigma_j)^2 - log(w_j / sigma_j)
//   r_0 = (e - mu_k) / sigma_k
//   r_1 = sqrt(2 (-log(w_k / sigma_k) - min_j -log(w_j / sigma_j)))
//
// so 0.5 |r|^2 is the chosen component's negative log-likelihood up to a
// constant (r_1 >= 0 keeps the cost a sum of squares). The clock model links
// consecutive epochs with a drift d (m/s) shared by the systems:
//
//   r = (c_s,k+1 - c_s,k - d_k dt) / (sigma_c sqrt(dt))   (ClockDriftCost)
//
// and random walks on d and h use ScalarDifferenceCost.
#ifndef PGLOC_SOLVE_PSEUDORANGE_COST_H_
#define PGLOC_SOLVE_PSEUDORANGE_COST_H_

#include <ceres/autodiff_cost_function.h>
#include <ceres/jet.h>
#include <ceres/loss_function.h>

#include <Eigen/Core>
#include <cmath>

#include "common/angles.h"
#include "gnss/nlos_mixture.h"
#include "graph/pseudorange_inputs.h"

namespace pgloc {

inline double ScalarPart(double v) { return v; }
template <typename T, int N>
double ScalarPart(const ceres::Jet<T, N>& v) {
  return ScalarPart(v.a);
}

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

  // e = range - (|sat - x_ecef| + clock) [m].
  template <typename T>
  T Error(const T* pose, const T* height, const T* clock) const {
    using std::sqrt;
    const T l[3] = {pose[0] - T(ref_local_shifted_m.x()),
                    pose[1] - T(ref_local_shifted_m.y()),
                    height[0] - T(ref_local_shifted_m.z())};
    T d2 = T(0.0);
    for (int r = 0; r < 3; ++r) {
      const T v = T(sat_minus_ref_m(r)) - T(ecef_J_local(r, 0)) * l[0] -
                  T(ecef_J_local(r, 1)) * l[1] - T(ecef_J_local(r, 2)) * l[2];
      d2 += v * v;
    }
    return T(range_m) - (sqrt(d2) + clock[0]);
  }
};

// r = e / sigma. Blocks: pose (3), height (1), clock (1).
class PseudorangeCost {
 public:
  PseudorangeCost(const PseudorangeGeometry& geometry, double sigma_m)
      : geometry_(geometry), sigma_m_(sigma_m) {}

  template <typename T>
  bool operator()(const T* pose, const T* height, const T* clock,
                  T* residual) const {
    residual[0] = geometry_.Error(pose, height, clock) / T(sigma_m_);
    return true;
  }

  static ceres::CostFunction* Create(const PseudorangeGeometry& geometry,
                                     double sigma_m) {
    return new ceres::AutoDiffCostFunction<PseudorangeCost, 1, 3, 1, 1>(
        new PseudorangeCost(geometry, sigma_m));
  }

 private:
  const PseudorangeGeometry geometry_;
  const double sigma_m_;
};

// What the max-mixture residual reads at every evaluation, so self-tuning
// and the two solve stages can change it between solves; it must outlive the
// cost functions.
//   robust_stage: a Cauchy M-estimator on e / (s sigma_i) instead of the
//     mixture, r_0 = c u sqrt(log(1 + q) / q), q = u^2, u = e / (c s sigma_i),
//     r_1 = 0 (0.5 r_0^2 = Cauchy's rho). A max-mixture only converges from
//     within a few LOS sigmas (further out every range looks reflected), so
//     each solve first gets close with this stage.
struct MixtureState {
  NlosMixture mixture;
  bool robust_stage = false;
  double robust_scale = 3.0;  // Cauchy scale c, in LOS sigmas [-]
};

// The max-mixture residual (header comment).
class MaxMixturePseudorangeCost {
 public:
  MaxMixturePseudorangeCost(const PseudorangeGeometry& geometry, double sigma_m,
                            const MixtureState* state)
      : geometry_(geometry), sigma_m_(sigma_m), state_(state) {}

  template <typename T>
  bool operator()(const T* pose, const T* height, const T* clock,
                  T* residual) const {
    using std::log;
    using std::sqrt;
    const T e = geometry_.Error(pose, height, clock);
    const NlosMixture& m = state_->mixture;
    const double sigma_los = m.los_scale * sigma_m_;
    if (state_->robust_stage) {
      const double c = state_->robust_scale;
      const T u = e / T(c * sigma_los);
      const T q = u * u;
      // log(1 + q) / q, with its limit 1 - q / 2 near 0 (smooth Jacobian).
      const T ratio =
          ScalarPart(q) > 1e-12 ? log(T(1.0) + q) / q : T(1.0) - q * T(0.5);
      residual[0] = T(c) * u * sqrt(ratio);
      residual[1] = T(0.0);
      return true;
    }
    const int k = BestComponent(m, ScalarPart(e), sigma_m_);
    const double c0 = -std::log(m.los_weight / sigma_los);
    const double c1 = -std::log((1.0 - m.los_weight) / m.nlos_sigma_m);
    const double c_min = std::min(c0, c1);
    if (k == 0) {
      residual[0] = e / T(sigma_los);
      residual[1] = T(std::sqrt(2.0 * (c0 - c_min)));
    } else {
      residual[0] = (e - T(m.nlos_mean_m)) / T(m.nlos_sigma_m);
      residual[1] = T(std::sqrt(2.0 * (c1 - c_min)));
    }
    return true;
  }

  static ceres::CostFunction* Create(const PseudorangeGeometry& geometry,
                                     double sigma_m,
                                     const MixtureState* state) {
    return new ceres::AutoDiffCostFunction<MaxMixturePseudorangeCost, 2, 3, 1,
                                           1>(
        new MaxMixturePseudorangeCost(geometry, sigma_m, state));
  }

 private:
  const PseudorangeGeometry geometry_;
  const double sigma_m_;
  const MixtureState* state_;
};

// r = (c_1 - c_0 - d_0 dt) / (sigma_c sqrt(dt)). Blocks: c_0, c_1, d_0.
class ClockDriftCost {
 public:
  ClockDriftCost(double dt_s, double sigma_m)
      : dt_s_(dt_s), sigma_m_(sigma_m) {}

  template <typename T>
  bool operator()(const T* c0, const T* c1, const T* d0, T* residual) const {
    residual[0] = (c1[0] - c0[0] - d0[0] * T(dt_s_)) / T(sigma_m_);
    return true;
  }

  // sigma_m: the clock's random walk over dt, sigma_c sqrt(dt) [m].
  static ceres::CostFunction* Create(double dt_s, double sigma_m) {
    return new ceres::AutoDiffCostFunction<ClockDriftCost, 1, 1, 1, 1>(
        new ClockDriftCost(dt_s, sigma_m));
  }

 private:
  const double dt_s_;
  const double sigma_m_;
};

// r = S (pose - prior), heading wrapped: the start of an online estimate
// (a weak heading, so a car standing still at the start has one).
class PosePriorCost {
 public:
  PosePriorCost(const double prior[3], const Eigen::Vector3d& sqrt_diag)
      : prior_{prior[0], prior[1], prior[2]}, sqrt_diag_(sqrt_diag) {}

  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    residual[0] = T(sqrt_diag_.x()) * (pose[0] - T(prior_[0]));
    residual[1] = T(sqrt_diag_.y()) * (pose[1] - T(prior_[1]));
    residual[2] = T(sqrt_diag_.z()) * WrapAngle(pose[2] - T(prior_[2]));
    return true;
  }

  static ceres::CostFunction* Create(const double prior[3],
                                     const Eigen::Vector3d& sigma) {
    return new ceres::AutoDiffCostFunction<PosePriorCost, 3, 3>(
        new PosePriorCost(prior, sigma.cwiseInverse()));
  }

 private:
  const double prior_[3];
  const Eigen::Vector3d sqrt_diag_;
};

// Dynamic covariance scaling (Agarwal et al. 2013) as a Ceres loss on the
// squared whitened residual s: the residual is scaled by
// min(1, 2 phi / (phi + s)), i.e.
//   rho(s) = s                              for s <= phi
//   rho(s) = phi (3 s - phi) / (s + phi)    for s >  phi
// with rho'(s) = (2 phi / (phi + s))^2, continuous with value and slope.
class DcsLoss : public ceres::LossFunction {
 public:
  explicit DcsLoss(double phi) : phi_(phi) {}
  void Evaluate(double s, double rho[3]) const override {
    if (s <= phi_) {
      rho[0] = s;
      rho[1] = 1.0;
      rho[2] = 0.0;
      return;
    }
    const double q = s + phi_;
    rho[0] = phi_ * (3.0 * s - phi_) / q;
    rho[1] = 4.0 * phi_ * phi_ / (q * q);
    rho[2] = -8.0 * phi_ * phi_ / (q * q * q);
  }

 private:
  const double phi_;
};

}  // namespace pgloc

#endif  // PGLOC_SOLVE_PSEUDORANGE_COST_H_
