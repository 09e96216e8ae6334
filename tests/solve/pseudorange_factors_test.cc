// The tightly-coupled mode's factors (solve/factors/pseudorange_factor.h,
// max_mixture_pseudorange_factor.h, clock_drift_factor.h,
// pose_prior_factor.h): analytic Jacobians against autodiff of the header
// formula and against central differences; hand-computed residuals.
#include <ceres/autodiff_cost_function.h>
#include <gtest/gtest.h>

#include <memory>

#include "common/angles.h"
#include "factor_test_util.h"
#include "solve/factors/clock_drift_factor.h"
#include "solve/factors/max_mixture_pseudorange_factor.h"
#include "solve/factors/pose_prior_factor.h"
#include "solve/factors/pseudorange_factor.h"

namespace pgloc {
namespace {

using testing_util::Evaluate;
using testing_util::ExpectJacobiansMatchNumeric;
using testing_util::ExpectSameAs;
using testing_util::TiltedSatelliteGeometry;

struct ReferencePseudorange {
  PseudorangeGeometry g;
  double sigma;
  template <typename T>
  bool operator()(const T* pose, const T* h, const T* clock, T* r) const {
    using std::sqrt;
    const T l[3] = {pose[0] - T(g.ref_local_shifted_m.x()),
                    pose[1] - T(g.ref_local_shifted_m.y()),
                    h[0] - T(g.ref_local_shifted_m.z())};
    T d2(0.0);
    for (int i = 0; i < 3; ++i) {
      const T v = T(g.sat_minus_ref_m(i)) - T(g.ecef_J_local(i, 0)) * l[0] -
                  T(g.ecef_J_local(i, 1)) * l[1] -
                  T(g.ecef_J_local(i, 2)) * l[2];
      d2 += v * v;
    }
    r[0] = (T(g.range_m) - (sqrt(d2) + clock[0])) / T(sigma);
    return true;
  }
};

TEST(PseudorangeFactorTest, ZeroAtTruthHandComputedAndAutodiff) {
  const PseudorangeGeometry g = TiltedSatelliteGeometry(/*clock_m=*/7.0);
  std::unique_ptr<ceres::CostFunction> f(PseudorangeCost::Create(g, 2.0));
  // At l = 0 with the 7 m clock the range is explained: r = 0; 3 m less
  // clock leaves e = 3 m, r = 1.5.
  EXPECT_NEAR(Evaluate(*f, {{10.0, -5.0, 0.3}, {40.0}, {7.0}}).residuals[0],
              0.0, 1e-6);
  EXPECT_NEAR(Evaluate(*f, {{10.0, -5.0, 0.3}, {40.0}, {4.0}}).residuals[0],
              1.5, 1e-6);
  ceres::AutoDiffCostFunction<ReferencePseudorange, 1, 3, 1, 1> reference(
      new ReferencePseudorange{g, 2.0});
  const std::vector<std::vector<double>> p = {{13.0, -1.0, 2.0}, {35.0}, {5.0}};
  ExpectSameAs(*f, reference, p, 1e-9, 1e-12);
  ExpectJacobiansMatchNumeric(*f, p, 1e-4, 1e-3);
  // The heading does not enter.
  EXPECT_EQ(Evaluate(*f, p).jacobians[0][2], 0.0);
}

TEST(MaxMixturePseudorangeFactorTest, JacobiansInEveryComponentAndStage) {
  const PseudorangeGeometry g = TiltedSatelliteGeometry(/*clock_m=*/7.0);
  MixtureState state;  // default mixture
  std::unique_ptr<ceres::CostFunction> f(
      MaxMixturePseudorangeCost::Create(g, 2.0, &state));
  // e = 0.5 m (LOS), 60 m (reflected), and the Cauchy stage at 0, 5, 60 m.
  for (double clock : {6.5, -53.0}) {
    ExpectJacobiansMatchNumeric(*f, {{10.0, -5.0, 0.3}, {40.0}, {clock}}, 1e-4,
                                1e-3);
  }
  const auto los = Evaluate(*f, {{10.0, -5.0, 0.3}, {40.0}, {6.5}});
  EXPECT_NEAR(los.residuals[0], 0.5 / (state.mixture.los_scale * 2.0), 1e-6);
  EXPECT_NEAR(los.jacobians[2][0], -1.0 / (state.mixture.los_scale * 2.0),
              1e-12);
  EXPECT_EQ(los.jacobians[2][1], 0.0);  // r_1 is constant
  state.robust_stage = true;
  for (double clock : {7.0, 2.0, -53.0}) {
    ExpectJacobiansMatchNumeric(*f, {{10.0, -5.0, 0.3}, {40.0}, {clock}}, 1e-4,
                                1e-3);
  }
  // 0.5 r_0^2 is Cauchy's rho: c^2 / 2 log(1 + (e / (c sigma))^2) in sigmas.
  const auto r = Evaluate(*f, {{10.0, -5.0, 0.3}, {40.0}, {-53.0}}).residuals;
  const double c = state.robust_scale, s = state.mixture.los_scale * 2.0;
  const double u = 60.0 / (c * s);
  EXPECT_NEAR(0.5 * r[0] * r[0], 0.5 * c * c * std::log(1 + u * u), 1e-6);
  EXPECT_EQ(r[1], 0.0);
}

// The optional broad third component: a range far outside both fitted
// components takes it (r_0 = e / sigma_out), a line-of-sight one keeps the
// LOS component, and 0.5 |r|^2 differences are the components' -log ratios.
TEST(MaxMixturePseudorangeFactorTest, OutlierComponentTakesTheFarRanges) {
  const PseudorangeGeometry g = TiltedSatelliteGeometry(/*clock_m=*/7.0);
  MixtureState state;
  state.mixture.nlos_mean_m = 5.0;
  state.mixture.nlos_sigma_m = 3.0;
  state.outlier_weight = 0.05;
  state.outlier_sigma_m = 100.0;
  std::unique_ptr<ceres::CostFunction> f(
      MaxMixturePseudorangeCost::Create(g, 2.0, &state));
  // e = 207 m (clock -200): far outside N(5, 3^2).
  const auto far = Evaluate(*f, {{10.0, -5.0, 0.3}, {40.0}, {-200.0}});
  EXPECT_NEAR(far.residuals[0], 207.0 / 100.0, 1e-6);
  const double sl = state.mixture.los_scale * 2.0;
  const double c0 = -std::log(0.95 * state.mixture.los_weight / sl);
  const double c2 = -std::log(0.05 / 100.0);
  EXPECT_NEAR(0.5 * far.residuals[1] * far.residuals[1], c2 - c0, 1e-9);
  EXPECT_NEAR(far.jacobians[2][0], -1.0 / 100.0, 1e-12);
  ExpectJacobiansMatchNumeric(*f, {{10.0, -5.0, 0.3}, {40.0}, {-200.0}}, 1e-4,
                              1e-3);
  // e = 0.5 m: the LOS component, as without the third one.
  const auto los = Evaluate(*f, {{10.0, -5.0, 0.3}, {40.0}, {6.5}});
  EXPECT_NEAR(los.residuals[0], 0.5 / sl, 1e-6);
  EXPECT_NEAR(los.residuals[1], 0.0, 1e-12);
  // Weight 0 is the two-component factor, value for value.
  state.outlier_weight = 0.0;
  const auto two = Evaluate(*f, {{10.0, -5.0, 0.3}, {40.0}, {-200.0}});
  EXPECT_NEAR(two.residuals[0], (207.0 - 5.0) / 3.0, 1e-6);
}

TEST(ClockDriftFactorTest, HandComputedAndNumeric) {
  std::unique_ptr<ceres::CostFunction> f(ClockDriftCost::Create(0.2, 0.1));
  // (3 - 1 - 5 * 0.2) / 0.1 = 10.
  const auto e = Evaluate(*f, {{1.0}, {3.0}, {5.0}});
  EXPECT_NEAR(e.residuals[0], 10.0, 1e-12);
  EXPECT_NEAR(e.jacobians[2][0], -2.0, 1e-12);
  EXPECT_NEAR(Evaluate(*f, {{1.0}, {2.0}, {5.0}}).residuals[0], 0.0, 1e-12);
  ExpectJacobiansMatchNumeric(*f, {{1.0}, {3.0}, {5.0}}, 1e-7);
}

TEST(PosePriorFactorTest, ZeroAtThePriorAndWrapsTheHeading) {
  const double prior[3] = {1.0, 2.0, kPi - 0.1};
  std::unique_ptr<ceres::CostFunction> f(
      PosePriorCost::Create(prior, Eigen::Vector3d(0.5, 2.0, 0.1)));
  for (double v : Evaluate(*f, {{1.0, 2.0, kPi - 0.1}}).residuals)
    EXPECT_NEAR(v, 0.0, 1e-15);
  // (2 * 1, 0.5 * -1, 10 * wrap(0.2)).
  const auto r = Evaluate(*f, {{2.0, 1.0, -kPi + 0.1}}).residuals;
  EXPECT_NEAR(r[0], 2.0, 1e-12);
  EXPECT_NEAR(r[1], -0.5, 1e-12);
  EXPECT_NEAR(r[2], 2.0, 1e-9);
  ExpectJacobiansMatchNumeric(*f, {{2.0, 1.0, -kPi + 0.1}}, 1e-6);
}

}  // namespace
}  // namespace pgloc
