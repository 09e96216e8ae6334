// The yaw-rate bias state recovers the simulator's planted bias.
#include <gtest/gtest.h>

#include <cmath>

#include "pipeline/pipeline.h"
#include "sim/simulator.h"

namespace pgloc {
namespace {

TEST(BiasTest, RecoversPlantedYawRateBiasWithin10Percent) {
  const auto suite = ShortSuite();
  int checked = 0;
  for (size_t i = 0; i < suite.size(); ++i) {
    auto sim = SimulateDriveWithTruth(suite[i], SimOptions(), SuiteDriveSeed(1, i));
    ASSERT_TRUE(sim.ok());
    double planted = 0.0;
    for (double b : sim->yaw_rate_bias_radps) planted += b;
    planted /= sim->yaw_rate_bias_radps.size();
    if (std::abs(planted) < 0.001) continue;  // too small to be a fair test
    auto r = RunDrive(sim->drive, RunOptions());
    ASSERT_TRUE(r.ok());
    ASSERT_FALSE(r->yaw_rate_bias_radps.empty());
    double est = 0.0;
    for (double b : r->yaw_rate_bias_radps) est += b;
    est /= r->yaw_rate_bias_radps.size();
    EXPECT_NEAR(est, planted, 0.1 * std::abs(planted)) << suite[i].name;
    ++checked;
  }
  EXPECT_GE(checked, 3);
}

}  // namespace
}  // namespace pgloc
