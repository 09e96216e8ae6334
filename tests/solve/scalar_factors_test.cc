// ScalarPriorCost and ScalarDifferenceCost (solve/factors/scalar_*_factor.h).
#include <gtest/gtest.h>

#include <memory>

#include "factor_test_util.h"
#include "solve/factors/scalar_difference_factor.h"
#include "solve/factors/scalar_prior_factor.h"

namespace pgloc {
namespace {

using testing_util::Evaluate;
using testing_util::ExpectJacobiansMatchNumeric;

TEST(ScalarPriorFactorTest, ZeroAtTheMeanAndHandComputed) {
  // ω = 1 / (0.01 rad/s)^2: 0.03 rad/s off the mean is 3 sigmas.
  std::unique_ptr<ceres::CostFunction> f(ScalarPriorCost::Create(0.02, 1e4));
  EXPECT_NEAR(Evaluate(*f, {{0.02}}).residuals[0], 0.0, 1e-15);
  const auto e = Evaluate(*f, {{0.05}});
  EXPECT_NEAR(e.residuals[0], 3.0, 1e-12);
  EXPECT_NEAR(e.jacobians[0][0], 100.0, 1e-12);
  ExpectJacobiansMatchNumeric(*f, {{-0.3}}, 1e-8);
}

TEST(ScalarDifferenceFactorTest, ZeroOnTheWalkAndHandComputed) {
  std::unique_ptr<ceres::CostFunction> f(
      ScalarDifferenceCost::Create(0.5, 4.0));
  EXPECT_NEAR(Evaluate(*f, {{1.0}, {1.5}}).residuals[0], 0.0, 1e-15);
  // 2 (3 - 1 - 0.5) = 3.
  const auto e = Evaluate(*f, {{1.0}, {3.0}});
  EXPECT_NEAR(e.residuals[0], 3.0, 1e-12);
  EXPECT_NEAR(e.jacobians[0][0], -2.0, 1e-15);
  EXPECT_NEAR(e.jacobians[1][0], 2.0, 1e-15);
  ExpectJacobiansMatchNumeric(*f, {{0.2}, {-0.7}}, 1e-8);
}

}  // namespace
}  // namespace pgloc
