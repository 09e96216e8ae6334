#include "eval/drift_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/angles.h"

namespace pgloc {
namespace {

std::vector<Pose2> Straight(int n, double step_m) {
  std::vector<Pose2> p;
  for (int i = 0; i < n; ++i) p.emplace_back(i * step_m, 0.0, 0.0);
  return p;
}

TEST(DriftMetrics, PerfectEstimateHasNoDrift) {
  const auto truth = Straight(1000, 1.0);
  const DriftResult r = ComputeDrift(truth, truth, DriftOptions());
  EXPECT_GT(r.segments, 100);
  EXPECT_EQ(r.translation_percent, 0.0);
  EXPECT_EQ(r.rotation_deg_per_m, 0.0);
}

TEST(DriftMetrics, ScaleErrorIsItsPercentage) {
  const auto truth = Straight(1000, 1.0);
  const auto est = Straight(1000, 1.02);  // 2 % too long
  const DriftResult r = ComputeDrift(est, truth, DriftOptions());
  EXPECT_NEAR(r.translation_percent, 2.0, 1e-9);
  EXPECT_NEAR(r.rotation_deg_per_m, 0.0, 1e-12);
}

TEST(DriftMetrics, ConstantYawRateErrorIsDegreesPerMetre) {
  // The estimate turns 0.01 deg per metre where the truth goes straight.
  const auto truth = Straight(501, 1.0);
  std::vector<Pose2> est(1, Pose2());
  const double k = DegToRad(0.01);
  for (int i = 1; i <= 500; ++i) est.push_back(est.back() * Pose2(1.0, 0.0, k));
  DriftOptions o;
  o.segment_lengths_m = {100};
  o.step = 1;
  const DriftResult r = ComputeDrift(est, truth, o);
  EXPECT_EQ(r.segments, 401);
  EXPECT_NEAR(r.rotation_deg_per_m, 0.01, 1e-9);
  // Lateral offset after 100 steps: sum of sin(i k), i < 100 = k * 4950 m.
  EXPECT_NEAR(r.translation_percent, 100.0 * k * 4950.0 / 100.0, 0.005);
}

TEST(DriftMetrics, TooShortOrMismatchedGivesNoSegments) {
  const auto truth = Straight(50, 1.0);
  EXPECT_EQ(ComputeDrift(truth, truth, DriftOptions()).segments, 0);
  EXPECT_EQ(ComputeDrift(Straight(10, 1.0), truth, DriftOptions()).segments, 0);
}

}  // namespace
}  // namespace pgloc
