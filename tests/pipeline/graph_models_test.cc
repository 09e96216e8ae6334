// Graph models G1, G2, G3 on identical simulated data (issue: Table 2):
// same minimum when well initialised, their convergence from a poor start
// heading, and end to end: G2 beats raw GNSS.
#include <gtest/gtest.h>

#include <cmath>

#include "commands/regress_command.h"
#include "common/angles.h"
#include "pipeline/pipeline.h"
#include "sim/simulator.h"

namespace pgloc {
namespace {

Drive SimDrive(size_t index) {
  const auto suite = ShortSuite();
  auto d = SimulateDrive(suite.at(index), SimOptions(), SuiteDriveSeed(1, index));
  EXPECT_TRUE(d.ok()) << d.status().message();
  return *d;
}

DriveResult RunModel(const Drive& d, GraphModel model, SolverMethod method,
                bool heading_from_gnss = true,
                InitMode init = InitMode::kOdometry, bool tight = true) {
  RunOptions o;
  o.init = init;
  o.graph.model = model;
  o.solver.method = method;
  if (tight) {  // for comparing minima to 1 cm / 0.01 deg
    o.solver.function_tolerance = 1e-12;
    o.solver.step_tolerance = 1e-9;
  }
  o.init_heading_from_gnss = heading_from_gnss;
  // One start: these tests study where each start converges to.
  o.multi_start = false;
  auto r = RunDrive(d, o);
  EXPECT_TRUE(r.ok()) << r.status().message();
  return *r;
}

TEST(GraphModelsTest, SameMinimumWhenWellInitialised) {
  const Drive d = SimDrive(1);
  const DriveResult g1 = RunModel(d, GraphModel::kG1, SolverMethod::kGaussNewton);
  const DriveResult g2 = RunModel(d, GraphModel::kG2, SolverMethod::kGaussNewton);
  const DriveResult g3 = RunModel(d, GraphModel::kG3, SolverMethod::kGaussNewton);
  for (const DriveResult* r : {&g1, &g2, &g3}) {
    ASSERT_TRUE(r->solver.converged) << r->solver.message;
  }
  ASSERT_EQ(g1.world_T_vehicle.size(), g2.world_T_vehicle.size());
  double max_dp = 0.0, max_dyaw = 0.0;
  for (size_t i = 0; i < g1.world_T_vehicle.size(); ++i) {
    for (const DriveResult* r : {&g2, &g3}) {
      const Pose2& a = g1.world_T_vehicle[i];
      const Pose2& b = r->world_T_vehicle[i];
      max_dp = std::max(max_dp, (a.Translation() - b.Translation()).norm());
      max_dyaw = std::max(max_dyaw, std::abs(WrapAngle(a.yaw_rad - b.yaw_rad)));
    }
  }
  EXPECT_LT(max_dp, 0.01);                 // 1 cm
  EXPECT_LT(RadToDeg(max_dyaw), 0.01);     // 0.01 deg
}

TEST(GraphModelsTest, EndToEndG2BeatsRawGnss) {
  const Drive d = SimDrive(0);  // highway with underpasses: outliers
  const DriveResult r = RunModel(d, GraphModel::kG2, SolverMethod::kGaussNewton);
  ASSERT_TRUE(r.solver.converged);
  // Stated margins: Max at least halved, Prec at least 30 % better.
  EXPECT_LT(r.fused.metrics.max_m, 0.5 * r.gnss.metrics.max_m)
      << r.fused.metrics.max_m << " vs " << r.gnss.metrics.max_m;
  EXPECT_LT(r.fused.metrics.prec_m, 0.7 * r.gnss.metrics.prec_m)
      << r.fused.metrics.prec_m << " vs " << r.gnss.metrics.prec_m;
  // Accuracy cannot improve (section 7.3.1): it stays within 0.3 m.
  EXPECT_NEAR(r.fused.metrics.acc_m, r.gnss.metrics.acc_m, 0.3);
}

TEST(GraphModelsTest, PoorStartHeadingConvergence) {
  // Start heading from the odometry frame (east) instead of the GNSS course:
  // dead reckoning then starts far off the fixes. Observed (and asserted
  // with margins): no model converges within 100 iterations; Gauss-Newton
  // oscillates the same way for all three; with Levenberg-Marquardt, G2 (the
  // flexible model, section 4.2) gets far closer than G1 and G3, which stay
  // kilometres off; re-anchoring the initial guess at the fixes fixes it.
  const Drive d = SimDrive(0);
  double lm_max[3];
  for (GraphModel m : {GraphModel::kG1, GraphModel::kG2, GraphModel::kG3}) {
    const DriveResult gn = RunModel(d, m, SolverMethod::kGaussNewton, false);
    EXPECT_FALSE(gn.solver.converged) << GraphModelName(m);
    EXPECT_GT(gn.fused.metrics.max_m, 20.0);
    const DriveResult lm = RunModel(d, m, SolverMethod::kLevenbergMarquardt, false);
    EXPECT_FALSE(lm.solver.converged) << GraphModelName(m);
    lm_max[static_cast<int>(m)] = lm.fused.metrics.max_m;
  }
  EXPECT_GT(lm_max[0], 1000.0);
  EXPECT_GT(lm_max[2], 1000.0);
  EXPECT_LT(lm_max[1], 0.2 * lm_max[0]);
  EXPECT_LT(lm_max[1], 0.2 * lm_max[2]);

  const DriveResult good = RunModel(d, GraphModel::kG2, SolverMethod::kGaussNewton);
  for (GraphModel m : {GraphModel::kG1, GraphModel::kG2, GraphModel::kG3}) {
    const DriveResult anchored = RunModel(d, m, SolverMethod::kGaussNewton, false,
                                          InitMode::kGnssAnchored);
    EXPECT_TRUE(anchored.solver.converged) << GraphModelName(m);
    EXPECT_NEAR(anchored.fused.metrics.max_m, good.fused.metrics.max_m, 0.05)
        << GraphModelName(m);
  }
}

TEST(GraphModelsTest, UsableAcrossALongOutageForEveryModel) {
  Drive d = SimDrive(1);
  // Remove 5 minutes of fixes in the middle: only odometry bridges them.
  const double t0 = d.gnss.front().t_s + 30.0;
  std::vector<GnssFix> kept;
  for (const auto& f : d.gnss)
    if (f.t_s < t0 || f.t_s > t0 + 300.0) kept.push_back(f);
  ASSERT_LT(kept.size(), d.gnss.size());
  d.gnss = kept;
  for (GraphModel m : {GraphModel::kG1, GraphModel::kG2, GraphModel::kG3}) {
    const DriveResult r = RunModel(d, m, SolverMethod::kGaussNewton, true,
                                   InitMode::kGnssAnchored, /*tight=*/false);
    EXPECT_TRUE(r.solver.usable) << GraphModelName(m) << ": " << r.solver.message;
    EXPECT_TRUE(r.solver.converged) << GraphModelName(m) << ": " << r.solver.message;
  }
}

}  // namespace
}  // namespace pgloc
