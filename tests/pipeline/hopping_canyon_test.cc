// Issue 18: the loosely-coupled hopping window's start and position gate on
// the regression gate's simulated canyon drives (sim/gnss_ranges.h: groups
// of reflected satellites that agree with each other, fixes from pgloc's
// own SPP), against the paper's start (fixed at the raw start fix) with no
// position gate. canyon-01 starts on a good fix and then meets a group of
// four reflected satellites (fixes ~65 m off for 15 s) that the
// fix-to-fix gate lets through three times; canyon-02 starts inside a
// reflection episode (the start fix 15 m off) before a 33 s outage.
// The figures are the g++ build's, as the gate's: with clang's last-bit
// differences these drives come out otherwise (scripts/test leaves this
// test out of the sanitized clang run).
#include <gtest/gtest.h>

#include <string>

#include "pipeline/pipeline.h"
#include "sim/gnss_ranges.h"
#include "sim/simulator.h"

namespace pgloc {
namespace {

StatusOr<DriveResult> RunCanyon(int index, const RunOptions& options) {
  DriveProfile profile = CanyonDriveProfile();
  profile.name = "canyon-0" + std::to_string(index + 1);
  // The gate's seeds (ComputeRegressSuites): suite seed 1, drive 100 + i.
  auto sim = SimulateCanyonDrive(profile, SimOptions(), SimRangeOptions(),
                                 SuiteDriveSeed(1, 100 + index), nullptr);
  if (!sim.ok()) return sim.status();
  return RunDrive(sim->drive, options);
}

TEST(HoppingCanyonTest, HeldStartAndPositionGateAgainstThePaperStart) {
  RunOptions defaults;
  defaults.mode = BackEnd::kHopping;
  RunOptions paper_start = defaults;
  paper_start.hopping.fix_start_position = true;
  paper_start.hopping.fix_gate_chi2 = 0.0;

  auto d1 = RunCanyon(0, defaults), p1 = RunCanyon(0, paper_start);
  ASSERT_TRUE(d1.ok()) << d1.status().message();
  ASSERT_TRUE(p1.ok()) << p1.status().message();
  // The reflected fixes that passed the fix-to-fix gate pull the paper's
  // window 55 m off (RMSE 16.8, Max 63.2 m); the position gate drops them.
  EXPECT_GT(p1->fused.metrics.max_m, 50.0);
  EXPECT_GT(p1->fused.metrics.rmse_m, 15.0);
  EXPECT_EQ(p1->hopping.fixes_gated, 0);
  EXPECT_GE(d1->hopping.fixes_gated, 3);
  EXPECT_EQ(d1->hopping.fixes_forced, 0);
  EXPECT_LT(d1->fused.metrics.max_m, 20.0);  // 13.3 m
  EXPECT_LT(d1->fused.metrics.rmse_m, 7.0);  // 5.1 m

  auto d2 = RunCanyon(1, defaults), p2 = RunCanyon(1, paper_start);
  ASSERT_TRUE(d2.ok()) << d2.status().message();
  ASSERT_TRUE(p2.ok()) << p2.status().message();
  // The fixed start keeps its reflected fix's offset for the whole drive
  // (RMSE 34.8 m); held in heading only, the window moves it onto the
  // fixes after the outage (19.1 m), and the gate's warm-up lets those in.
  EXPECT_GT(p2->fused.metrics.rmse_m, 30.0);
  EXPECT_LT(d2->fused.metrics.rmse_m, 22.0);
  EXPECT_EQ(d2->hopping.fixes_forced, 0);
  // Without the warm-up the first fixes after the outage are judged
  // against a prediction far off and dropped, and the one forced in cannot
  // pull the window back alone (RMSE 31.1 m against 19.1 m).
  RunOptions cold = defaults;
  cold.hopping.fix_gate_warmup_fixes = 0;
  auto c2 = RunCanyon(1, cold);
  ASSERT_TRUE(c2.ok()) << c2.status().message();
  EXPECT_GE(c2->hopping.fixes_gated, 3);
  EXPECT_GE(c2->hopping.fixes_forced, 1);
  EXPECT_GT(c2->fused.metrics.rmse_m, 25.0);
}

}  // namespace
}  // namespace pgloc
