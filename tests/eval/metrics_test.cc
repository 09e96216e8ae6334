#include "eval/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace pgloc {
namespace {

TEST(MetricsTest, HandComputedExample) {
  // Errors (east, north): (1,0), (3,0), (2,3). Mean (2,1): Acc = sqrt(5).
  // D^2 = 1+1, 1+1, 0+4 -> sum 8, Prec = sqrt(8/2) = 2. Max = sqrt(13).
  const Metrics m = ComputeMetrics({{1, 0}, {3, 0}, {2, 3}});
  EXPECT_EQ(m.n, 3);
  EXPECT_NEAR(m.max_m, std::sqrt(13.0), 1e-12);
  EXPECT_NEAR(m.acc_m, std::sqrt(5.0), 1e-12);
  EXPECT_NEAR(m.prec_m, 2.0, 1e-12);
  EXPECT_NEAR(m.rmse_m, std::sqrt((1 + 9 + 13) / 3.0), 1e-12);
  EXPECT_NEAR(m.mean_east_m, 2.0, 1e-12);
  EXPECT_NEAR(m.mean_north_m, 1.0, 1e-12);
}

TEST(MetricsTest, ConstantBiasHasZeroPrecision) {
  const Metrics m = ComputeMetrics({{0.5, -0.5}, {0.5, -0.5}, {0.5, -0.5}});
  EXPECT_NEAR(m.acc_m, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(m.prec_m, 0.0, 1e-12);
}

TEST(MetricsTest, ImprovementPercent) {
  EXPECT_NEAR(ImprovementPercent(23.53, 7.17), 69.53, 0.01);  // Table 2, G2
  EXPECT_NEAR(ImprovementPercent(1.63, 1.74), -6.75, 0.01);   // Table 2, G1
}

TEST(MetricsTest, TruthInterpolationAndGaps) {
  const UtmProjector p({31, true});
  std::vector<TruthSample> truth = {{0.0, 0.0, 3.0}, {1.0, 0.0, 3.001},
                                    {5.0, 0.0, 3.002}};
  const TruthInterpolator ti(truth, p, 1.5);
  Eigen::Vector2d a, b, mid;
  ASSERT_TRUE(ti.At(0.0, &a));
  ASSERT_TRUE(ti.At(1.0, &b));
  ASSERT_TRUE(ti.At(0.5, &mid));
  EXPECT_NEAR((mid - 0.5 * (a + b)).norm(), 0.0, 1e-9);
  EXPECT_FALSE(ti.At(3.0, &mid));   // inside a 4 s gap
  EXPECT_FALSE(ti.At(-0.1, &mid));  // before the truth
  const ScoredTrack s = ScoreTrack({0.0, 3.0, 1.0}, {a + Eigen::Vector2d(1, 0),
                                                     a, b}, ti);
  EXPECT_EQ(s.skipped_no_truth, 1);
  EXPECT_EQ(s.metrics.n, 2);
  EXPECT_NEAR(s.metrics.max_m, 1.0, 1e-9);
}

}  // namespace
}  // namespace pgloc
