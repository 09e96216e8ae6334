// The one linearise-and-eliminate of the marginalisation
// (LinearizeAndEliminate), which the tightly-coupled online window and
// MarginalizeNodes share: on a linear chain it is the Schur complement of
// the hand-built normal equations, and a singular dropped block is a data
// error (the window then counts a marginalisation failure), not a crash.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "solve/marginalization.h"

namespace pgloc {
namespace {

// r = w (x1 - x0 - d) (two blocks) or r = w (x0 - d) (one block).
class Linear : public ceres::CostFunction {
 public:
  Linear(double w, double d, int blocks) : w_(w), d_(d) {
    set_num_residuals(1);
    for (int i = 0; i < blocks; ++i)
      mutable_parameter_block_sizes()->push_back(1);
  }
  bool Evaluate(double const* const* x, double* r, double** j) const override {
    const bool two = parameter_block_sizes().size() == 2;
    r[0] = w_ * ((two ? x[1][0] - x[0][0] : x[0][0]) - d_);
    if (j != nullptr) {
      if (j[0] != nullptr) j[0][0] = two ? -w_ : w_;
      if (two && j[1] != nullptr) j[1][0] = w_;
    }
    return true;
  }

 private:
  double w_, d_;
};

TEST(LinearizeAndEliminateTest, IsTheSchurComplementOfTheNormalEquations) {
  double x[3] = {0.5, 2.0, 6.5};
  ceres::Problem p;
  p.AddResidualBlock(new Linear(2.0, 1.0, 1), nullptr, &x[0]);
  p.AddResidualBlock(new Linear(3.0, 2.0, 2), nullptr, &x[0], &x[1]);
  p.AddResidualBlock(new Linear(0.5, 3.0, 2), nullptr, &x[1], &x[2]);
  auto s = LinearizeAndEliminate(&p, {&x[0]}, {&x[1], &x[2]});
  ASSERT_TRUE(s.ok()) << s.status().message();
  // By hand: J rows (x0, x1, x2) and residuals at x.
  Eigen::MatrixXd j(3, 3);
  j << 2, 0, 0, -3, 3, 0, 0, -0.5, 0.5;
  Eigen::VectorXd r(3);
  r << 2.0 * (0.5 - 1.0), 3.0 * (2.0 - 0.5 - 2.0), 0.5 * (6.5 - 2.0 - 3.0);
  const LinearSystem dense =
      SchurComplement(j.transpose() * j, j.transpose() * r, {1, 2});
  ASSERT_EQ(s->information.rows(), 2);
  EXPECT_TRUE(s->information.isApprox(dense.information, 1e-12))
      << s->information << "\nvs\n"
      << dense.information;
  EXPECT_TRUE(s->gradient.isApprox(dense.gradient, 1e-12));
  // x1's marginal information: 3^2 in series with 2^2 (4 * 9 / 13) plus
  // the link to x2.
  EXPECT_NEAR(s->information(0, 0), 36.0 / 13.0 + 0.25, 1e-12);
}

TEST(LinearizeAndEliminateTest, SingularDroppedBlockIsADataError) {
  double x[2] = {0.0, 1.0};
  ceres::Problem p;
  // x0 appears only with a zero weight: its information is 0.
  p.AddResidualBlock(new Linear(0.0, 1.0, 2), nullptr, &x[0], &x[1]);
  p.AddResidualBlock(new Linear(1.0, 1.0, 1), nullptr, &x[1]);
  auto s = LinearizeAndEliminate(&p, {&x[0]}, {&x[1]});
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kDataError);
  EXPECT_NE(s.status().message().find("singular"), std::string::npos);
}

}  // namespace
}  // namespace pgloc
