// InterSystemBiasCost (solve/factors/inter_system_bias_factor.h): the range
// cost at clock c + b_s, its Jacobians against central differences, the
// clock column used for both c and b_s, with one-residual and two-residual
// inner costs.
#include "solve/factors/inter_system_bias_factor.h"

#include <gtest/gtest.h>

#include <memory>

#include "factor_test_util.h"
#include "solve/factors/max_mixture_pseudorange_factor.h"
#include "solve/factors/max_sum_mixture_pseudorange_factor.h"
#include "solve/factors/pseudorange_factor.h"

namespace pgloc {
namespace {

using testing_util::Evaluate;
using testing_util::ExpectJacobiansMatchNumeric;
using testing_util::TiltedSatelliteGeometry;

// The range holds a 30 km receiver clock and a -12.5 m inter-system bias at
// l = 0.
constexpr double kClockM = 30000.0, kIsbM = -12.5;
TEST(InterSystemBiasFactorTest, ZeroAtTruthAndTheInnerCostAtTheSum) {
  const PseudorangeGeometry g = TiltedSatelliteGeometry(kClockM + kIsbM);
  std::unique_ptr<ceres::CostFunction> f(
      InterSystemBiasCost::Create(PseudorangeCost::Create(g, 2.0)));
  ASSERT_EQ(f->parameter_block_sizes(), (std::vector<int32_t>{3, 1, 1, 1}));
  ASSERT_EQ(f->num_residuals(), 1);
  // At the truth (l = 0, clock, ISB) the range is explained.
  EXPECT_NEAR(Evaluate(*f, {{10.0, -5.0, 0.3}, {40.0}, {kClockM}, {kIsbM}})
                  .residuals[0],
              0.0, 1e-6);
  // Without the ISB the range is 12.5 m shorter than predicted: r = -6.25.
  EXPECT_NEAR(
      Evaluate(*f, {{10.0, -5.0, 0.3}, {40.0}, {kClockM}, {0.0}}).residuals[0],
      -6.25, 1e-6);
  // Anywhere: the inner cost at clock + ISB, same residual and Jacobians.
  std::unique_ptr<ceres::CostFunction> inner(PseudorangeCost::Create(g, 2.0));
  const auto a = Evaluate(*f, {{13.0, -1.0, 2.0}, {35.0}, {29990.0}, {4.0}});
  const auto b = Evaluate(*inner, {{13.0, -1.0, 2.0}, {35.0}, {29994.0}});
  EXPECT_NEAR(a.residuals[0], b.residuals[0], 1e-9);
  for (int k = 0; k < 3; ++k)
    for (size_t i = 0; i < b.jacobians[k].size(); ++i)
      EXPECT_DOUBLE_EQ(a.jacobians[k][i], b.jacobians[k][i]) << k << " " << i;
  // dr/db_s = dr/dc = -1 / sigma.
  EXPECT_DOUBLE_EQ(a.jacobians[3][0], -0.5);
  EXPECT_DOUBLE_EQ(a.jacobians[2][0], -0.5);
}

TEST(InterSystemBiasFactorTest, JacobiansMatchNumericDifferentiation) {
  const PseudorangeGeometry g = TiltedSatelliteGeometry(kClockM + kIsbM);
  const std::vector<std::vector<double>> p = {
      {13.0, -1.0, 2.0}, {35.0}, {29990.0}, {-3.0}};
  std::unique_ptr<ceres::CostFunction> plain(
      InterSystemBiasCost::Create(PseudorangeCost::Create(g, 2.0)));
  ExpectJacobiansMatchNumeric(*plain, p, 1e-4, 1e-3);
  // Two-residual inner costs: the max-mixture (LOS and reflected
  // components, and its Cauchy stage) and the max-sum-mixture.
  MixtureState state;
  std::unique_ptr<ceres::CostFunction> mm(InterSystemBiasCost::Create(
      MaxMixturePseudorangeCost::Create(g, 2.0, &state)));
  std::unique_ptr<ceres::CostFunction> msm(InterSystemBiasCost::Create(
      MaxSumMixturePseudorangeCost::Create(g, 2.0, &state)));
  ASSERT_EQ(mm->num_residuals(), 2);
  for (double e_m : {0.5, 8.0, 60.0}) {
    // The clock that leaves e_m of error at p's pose and height.
    std::vector<std::vector<double>> q = p;
    const double e0 = Evaluate(*plain, p).residuals[0] * 2.0;
    q[3][0] += e0 - e_m;
    for (bool robust : {false, true}) {
      state.robust_stage = robust;
      ExpectJacobiansMatchNumeric(*mm, q, 1e-4, 1e-4);
      ExpectJacobiansMatchNumeric(*msm, q, 1e-4, 1e-4);
      // Clock and ISB columns identical, in every row.
      const auto ev = Evaluate(*msm, q);
      for (int r = 0; r < 2; ++r)
        EXPECT_DOUBLE_EQ(ev.jacobians[2][r], ev.jacobians[3][r]) << r;
    }
  }
  // Only the ISB's Jacobian asked for (the clock block held constant).
  const double* params[4] = {p[0].data(), p[1].data(), p[2].data(),
                             p[3].data()};
  double residual = 0.0, j_isb = 0.0;
  double* jacobians[4] = {nullptr, nullptr, nullptr, &j_isb};
  ASSERT_TRUE(plain->Evaluate(params, &residual, jacobians));
  EXPECT_DOUBLE_EQ(j_isb, -0.5);
}

// Two bias blocks (isb_sat with a tie: the system bias b and the
// satellite's offset o_s): the inner cost at c + b + o_s, the clock column
// in all three blocks, and the Jacobians against central differences.
TEST(InterSystemBiasFactorTest, TwoBiasBlocksAddToTheClock) {
  const PseudorangeGeometry g = TiltedSatelliteGeometry(kClockM + kIsbM);
  std::unique_ptr<ceres::CostFunction> f(
      InterSystemBiasCost::Create(PseudorangeCost::Create(g, 2.0), 2));
  ASSERT_EQ(f->parameter_block_sizes(), (std::vector<int32_t>{3, 1, 1, 1, 1}));
  // b + o_s = -12.5 m at the truth, split any way.
  EXPECT_NEAR(
      Evaluate(*f, {{10.0, -5.0, 0.3}, {40.0}, {kClockM}, {-10.0}, {-2.5}})
          .residuals[0],
      0.0, 1e-6);
  // Without the offset the range is 2.5 m shorter than predicted.
  EXPECT_NEAR(
      Evaluate(*f, {{10.0, -5.0, 0.3}, {40.0}, {kClockM}, {-10.0}, {0.0}})
          .residuals[0],
      -1.25, 1e-6);
  std::unique_ptr<ceres::CostFunction> one(
      InterSystemBiasCost::Create(PseudorangeCost::Create(g, 2.0)));
  const auto a =
      Evaluate(*f, {{13.0, -1.0, 2.0}, {35.0}, {29990.0}, {4.0}, {-1.5}});
  const auto b = Evaluate(*one, {{13.0, -1.0, 2.0}, {35.0}, {29990.0}, {2.5}});
  EXPECT_NEAR(a.residuals[0], b.residuals[0], 1e-9);
  for (int k = 2; k < 5; ++k) EXPECT_DOUBLE_EQ(a.jacobians[k][0], -0.5) << k;
  MixtureState state;
  std::unique_ptr<ceres::CostFunction> msm(InterSystemBiasCost::Create(
      MaxSumMixturePseudorangeCost::Create(g, 2.0, &state), 2));
  const std::vector<std::vector<double>> p = {
      {13.0, -1.0, 2.0}, {35.0}, {29990.0}, {-3.0}, {1.0}};
  ExpectJacobiansMatchNumeric(*f, p, 1e-4, 1e-3);
  ExpectJacobiansMatchNumeric(*msm, p, 1e-4, 1e-4);
}

}  // namespace
}  // namespace pgloc
