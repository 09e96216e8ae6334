#include "solve/factors/dense_prior_factor.h"

#include <gtest/gtest.h>

#include "common/angles.h"
#include "factor_test_util.h"

namespace pgloc {
namespace {

using testing_util::Evaluate;
using testing_util::ExpectJacobiansMatchNumeric;

// A prior on a pose (3) and a bias (1), x0 in UTM metres, the state shifted.
MarginalPrior PoseAndBiasPrior() {
  MarginalPrior p;
  p.nodes = {4, 7};
  p.sizes = {3, 1};
  p.x0.resize(4);
  p.x0 << 500010.0, 4000020.0, kPi - 0.1, 0.01;
  p.sqrt_information.setZero(3, 4);
  p.sqrt_information << 2, 0.5, 0, 0,  //
      0, 1, 0.3, 0,                    //
      0, 0, 4, 10;
  p.offset.resize(3);
  p.offset << 0.1, -0.2, 0.3;
  return p;
}

TEST(DensePriorFactorTest, OffsetAtTheLinearisationPoint) {
  const Eigen::Vector2d shift(500000.0, 4000000.0);
  DensePriorFactor f(PoseAndBiasPrior(), shift);
  EXPECT_EQ(f.num_residuals(), 3);
  ASSERT_EQ(f.parameter_block_sizes().size(), 2u);
  const auto r = Evaluate(f, {{10.0, 20.0, kPi - 0.1}, {0.01}}).residuals;
  EXPECT_NEAR(r[0], 0.1, 1e-12);
  EXPECT_NEAR(r[1], -0.2, 1e-12);
  EXPECT_NEAR(r[2], 0.3, 1e-12);
}

TEST(DensePriorFactorTest, HandComputedAcrossTheHeadingWrap) {
  DensePriorFactor f(PoseAndBiasPrior(), Eigen::Vector2d(500000.0, 4000000.0));
  // dx = (1, -2, wrap(-pi + 0.1 - (pi - 0.1)) = 0.2, 0.02):
  // r = S dx + r0 = (2 - 1 + 0.1, -2 + 0.06 - 0.2, 0.8 + 0.2 + 0.3).
  const auto e = Evaluate(f, {{11.0, 18.0, -kPi + 0.1}, {0.03}});
  EXPECT_NEAR(e.residuals[0], 1.1, 1e-9);
  EXPECT_NEAR(e.residuals[1], -2.14, 1e-9);
  EXPECT_NEAR(e.residuals[2], 1.3, 1e-9);
  // The Jacobian is S's columns.
  EXPECT_EQ(e.jacobians[0][2], 0.0);
  EXPECT_EQ(e.jacobians[0][5], 0.3);
  EXPECT_EQ(e.jacobians[1][2], 10.0);
  ExpectJacobiansMatchNumeric(f, {{11.0, 18.0, -kPi + 0.1}, {0.03}}, 1e-6);
}

}  // namespace
}  // namespace pgloc
