// RunningMetrics (the streamed run's scores) against hand-computed values
// and the batch ComputeMetrics: n, means, Max and RMSE bit-identical, Prec
// equal to rounding, also far from the origin.
#include "eval/running_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace pgloc {
namespace {

Metrics Running(const std::vector<Eigen::Vector2d>& errors) {
  RunningMetrics r;
  for (const Eigen::Vector2d& e : errors) r.Add(e);
  return r.Get();
}

TEST(RunningMetricsTest, HandComputedExampleEqualsTheBatchMetrics) {
  // Errors (1,0), (3,0), (2,3): mean (2,1), Acc = sqrt(5); distances to the
  // mean squared 2, 2, 4: Prec = sqrt(8 / 2) = 2; Max = sqrt(13); RMSE =
  // sqrt((1 + 9 + 13) / 3).
  const std::vector<Eigen::Vector2d> errors = {{1, 0}, {3, 0}, {2, 3}};
  const Metrics m = Running(errors);
  EXPECT_EQ(m.n, 3);
  EXPECT_NEAR(m.max_m, std::sqrt(13.0), 1e-12);
  EXPECT_NEAR(m.acc_m, std::sqrt(5.0), 1e-12);
  EXPECT_NEAR(m.prec_m, 2.0, 1e-12);
  EXPECT_NEAR(m.rmse_m, std::sqrt(23.0 / 3.0), 1e-12);
  EXPECT_NEAR(m.mean_east_m, 2.0, 1e-12);
  EXPECT_NEAR(m.mean_north_m, 1.0, 1e-12);
  const Metrics b = ComputeMetrics(errors);
  EXPECT_EQ(m.n, b.n);
  EXPECT_EQ(m.max_m, b.max_m);
  EXPECT_EQ(m.acc_m, b.acc_m);
  EXPECT_EQ(m.rmse_m, b.rmse_m);
  EXPECT_EQ(m.mean_east_m, b.mean_east_m);
  EXPECT_EQ(m.mean_north_m, b.mean_north_m);
  EXPECT_NEAR(m.prec_m, b.prec_m, 1e-12);
}

TEST(RunningMetricsTest, FewPointsAndAMeanFarFromZero) {
  EXPECT_EQ(Running({}).n, 0);
  EXPECT_FALSE(Running({}).scored());
  const Metrics one = Running({{3, 4}});
  EXPECT_EQ(one.n, 1);
  EXPECT_EQ(one.max_m, 5.0);
  EXPECT_EQ(one.prec_m, 0.0);  // n - 1 = 0: not defined, 0 as in the batch
  // A 1 km offset with +-1 m spread: sums of squares ~1e6 x n would lose
  // the spread's digits without the shift by the first error.
  std::vector<Eigen::Vector2d> far;
  for (int i = 0; i < 1000; ++i)
    far.push_back({1000.0 + ((i % 2) ? 1.0 : -1.0), -1000.0});
  const Metrics m = Running(far);
  const Metrics b = ComputeMetrics(far);
  EXPECT_NEAR(m.prec_m, std::sqrt(1000.0 / 999.0), 1e-12);
  EXPECT_NEAR(m.prec_m, b.prec_m, 1e-12 * b.prec_m);
  EXPECT_EQ(m.max_m, b.max_m);
  EXPECT_EQ(m.rmse_m, b.rmse_m);
}

}  // namespace
}  // namespace pgloc
