#include "gnss/raim.h"

#include <gtest/gtest.h>

#include <cmath>

namespace pgloc {
namespace {

TEST(RaimTest, ChiSquareQuantileMatchesTables) {
  // Standard chi-square tables (e.g. NIST/SEMATECH e-Handbook 1.3.6.7.4).
  EXPECT_NEAR(ChiSquareQuantile(0.95, 1), 3.841459, 1e-5);
  EXPECT_NEAR(ChiSquareQuantile(0.999, 1), 10.827566, 1e-5);
  EXPECT_NEAR(ChiSquareQuantile(0.99, 3), 11.344867, 1e-5);
  EXPECT_NEAR(ChiSquareQuantile(0.999, 5), 20.515006, 1e-5);
  EXPECT_NEAR(ChiSquareQuantile(0.95, 10), 18.307038, 1e-5);
  EXPECT_NEAR(ChiSquareQuantile(0.05, 10), 3.940299, 1e-5);
  EXPECT_NEAR(ChiSquareQuantile(0.999, 30), 59.702971, 1e-4);
}

TEST(RaimTest, CdfAndQuantileAreInverse) {
  for (int dof : {1, 2, 3, 7, 15, 40}) {
    for (double p : {1e-4, 0.01, 0.5, 0.9, 0.999, 1.0 - 1e-7}) {
      const double x = ChiSquareQuantile(p, dof);
      EXPECT_NEAR(ChiSquareCdf(x, dof), p, 1e-9) << dof << " " << p;
    }
  }
  // dof 2 is the exponential distribution: P(X <= x) = 1 - exp(-x / 2).
  EXPECT_NEAR(ChiSquareCdf(3.0, 2), 1.0 - std::exp(-1.5), 1e-12);
  EXPECT_NEAR(RegularizedGammaP(1.0, 0.7), 1.0 - std::exp(-0.7), 1e-12);
  EXPECT_EQ(ChiSquareCdf(0.0, 4), 0.0);
  EXPECT_EQ(ChiSquareCdf(-1.0, 4), 0.0);
}

TEST(RaimTest, InvalidArgumentsGiveNaN) {
  EXPECT_TRUE(std::isnan(ChiSquareQuantile(0.0, 3)));
  EXPECT_TRUE(std::isnan(ChiSquareQuantile(1.0, 3)));
  EXPECT_TRUE(std::isnan(ChiSquareQuantile(0.5, 0)));
  EXPECT_TRUE(std::isnan(ChiSquareCdf(1.0, 0)));
  EXPECT_TRUE(std::isnan(RegularizedGammaP(0.0, 1.0)));
  EXPECT_TRUE(std::isnan(RegularizedGammaP(1.0, -1.0)));
}

}  // namespace
}  // namespace pgloc
