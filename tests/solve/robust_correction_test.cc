#include "solve/factors/robust_correction.h"

#include <gtest/gtest.h>

#include <cmath>

namespace pgloc {
namespace {

// ρ(s) = s + s^2: ρ'' > 0, the branch with α != 0.
class QuadraticPlusSquareLoss : public ceres::LossFunction {
 public:
  void Evaluate(double s, double rho[3]) const override {
    rho[0] = s + s * s;
    rho[1] = 1.0 + 2.0 * s;
    rho[2] = 2.0;
  }
};

// The corrected block is the Gauss-Newton model of 0.5 ρ(r^2) for one
// residual r with dr/dx = J: J~^2 = ρ' + 2 r^2 ρ'' and J~ r~ = ρ' r J.
TEST(RobustCorrectionTest, ModelsTheSecondOrderTermWhereRhoTwoIsPositive) {
  const QuadraticPlusSquareLoss loss;
  double r = 1.0, j = 0.5;
  const RobustCorrection c(r * r, loss);
  EXPECT_NEAR(c.cost(), 1.0, 1e-15);  // 0.5 (1 + 1)
  c.CorrectJacobian(1, 1, &r, &j);
  c.CorrectResiduals(1, &r);
  EXPECT_NEAR(j * j, (3.0 + 2.0 * 2.0) * 0.25, 1e-12);  // 7 J^2
  EXPECT_NEAR(j * r, 3.0 * 1.0 * 0.5, 1e-12);
}

// Cauchy, ρ'' < 0: only the sqrt(ρ') scaling (α = 0), as Ceres.
TEST(RobustCorrectionTest, CauchyScalesBySqrtRhoPrime) {
  const ceres::CauchyLoss loss(1.0);
  double r[2] = {2.0, 0.0};
  double j[4] = {1.0, 0.0, 0.0, 1.0};  // 2 x 2, row-major
  const RobustCorrection c(4.0, loss);
  EXPECT_NEAR(c.cost(), 0.5 * std::log(5.0), 1e-15);
  c.CorrectJacobian(2, 2, r, j);
  c.CorrectResiduals(2, r);
  const double s = std::sqrt(0.2);
  EXPECT_NEAR(r[0], 2.0 * s, 1e-15);
  EXPECT_NEAR(j[0], s, 1e-15);
  EXPECT_NEAR(j[3], s, 1e-15);
  EXPECT_EQ(j[1], 0.0);
}

// A zero residual: no α (s = 0), the Jacobian scaled by sqrt(ρ'(0)).
TEST(RobustCorrectionTest, ZeroResidualIsOnlyScaled) {
  const ceres::HuberLoss loss(1.0);
  double r = 0.0, j = 2.0;
  const RobustCorrection c(0.0, loss);
  c.CorrectJacobian(1, 1, &r, &j);
  c.CorrectResiduals(1, &r);
  EXPECT_EQ(r, 0.0);
  EXPECT_NEAR(j, 2.0, 1e-15);
}

}  // namespace
}  // namespace pgloc
