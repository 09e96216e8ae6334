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

#include <cmath>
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

// canyon-sim-12 of `pgloc compare --sim_canyon 40 --seed 7`: both online
// windows get lost on it (the tests below).
StatusOr<SimulatedDrive> LostCanyonDrive() {
  DriveProfile profile = CanyonDriveProfile();
  profile.name = "canyon-lost";
  return SimulateCanyonDrive(profile, SimOptions(), SimRangeOptions(),
                             SuiteDriveSeed(7, 311), nullptr);
}

// RMS of a scored track's error over [t0_s, t1_s); at least 40 epochs.
double RmsBetween(const ScoredTrack& s, double t0_s, double t1_s) {
  double ss = 0.0;
  int n = 0;
  for (size_t k = 0; k < s.t_s.size(); ++k) {
    if (s.t_s[k] < t0_s || s.t_s[k] >= t1_s) continue;
    ss += s.errors_m[k].squaredNorm();
    ++n;
  }
  EXPECT_GT(n, 40);
  return n > 0 ? std::sqrt(ss / n) : 0.0;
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

// The tight window's restart when lost (TightOptions::lost_check_s). On this
// canyon drive (not one of the gate's) the online start falls inside a
// reflection episode: the start fix is 80 m off and the GNSS course gives a
// heading 49 deg off. Without the restart the window never finds its way
// back (RMSE 171 m; 209 m RMS from t = 180 s on) although the fixes are
// within 5 m for minutes: its prior holds the wrong place and the
// self-tuned mixture explains the good ranges as reflected. With it, after
// 20 s outside every fix's 99 % ellipse the window restarts at the fix at
// t = 150 s (RMSE 39.6 m) and tracks within 2.9 m RMS from t = 180 s on,
// through three episodes where the raw fixes are 20.6 m RMS.
TEST(HoppingCanyonTest, TightWindowRestartsWhenLost) {
  auto sim = LostCanyonDrive();
  ASSERT_TRUE(sim.ok()) << sim.status().message();
  RunOptions o;
  o.gnss_input = GnssInput::kPseudorange;
  o.mode = BackEnd::kHopping;
  ASSERT_EQ(o.tight.lost_check_s, 20.0);  // the defaults
  ASSERT_EQ(o.tight.lost_chi2, 9.21);
  RunOptions off = o;
  off.tight.lost_check_s = 0.0;
  auto lost = RunDrive(sim->drive, off);
  auto restarted = RunDrive(sim->drive, o);
  ASSERT_TRUE(lost.ok()) << lost.status().message();
  ASSERT_TRUE(restarted.ok()) << restarted.status().message();
  EXPECT_EQ(lost->tight.restarts, 0);
  EXPECT_GT(lost->fused.metrics.rmse_m, 150.0);  // 170.6 m
  EXPECT_EQ(restarted->tight.restarts, 1);
  EXPECT_LT(restarted->fused.metrics.rmse_m, 60.0);  // 39.6 m
  // From t = 180 s: RMS of the error, with and without the restart, and of
  // the raw fixes.
  EXPECT_LT(RmsBetween(restarted->fused, 180.0, 1e9), 6.0);  // 2.9 m
  EXPECT_GT(RmsBetween(lost->fused, 180.0, 1e9), 100.0);     // 209 m
  EXPECT_GT(RmsBetween(restarted->gnss, 180.0, 1e9), 10.0);  // 20.6 m
}

// The loosely-coupled window on the same drive (canyon-sim-12 of `pgloc
// compare --sim_canyon 40 --seed 7`, the worst of the 40 for it): it
// starts on a reflected fix with its heading far off, the bias states bend
// it further and the fix gate then rejects the good fixes (lock-in).
TEST(HoppingCanyonTest, LooseWindowRestartsWhenLost) {
  auto sim = LostCanyonDrive();
  ASSERT_TRUE(sim.ok()) << sim.status().message();
  RunOptions o;
  o.mode = BackEnd::kHopping;
  ASSERT_EQ(o.hopping.lost_check_s, 20.0);  // the defaults
  ASSERT_EQ(o.hopping.lost_chi2, 9.21);
  RunOptions off = o;
  off.hopping.lost_check_s = 0.0;
  auto lost = RunDrive(sim->drive, off);
  auto restarted = RunDrive(sim->drive, o);
  ASSERT_TRUE(lost.ok()) << lost.status().message();
  ASSERT_TRUE(restarted.ok()) << restarted.status().message();
  EXPECT_EQ(lost->hopping.restarts, 0);
  EXPECT_GT(lost->fused.metrics.rmse_m, 90.0);       // 103.5 m
  EXPECT_GT(lost->fused.metrics.max_m, 250.0);       // 278.5 m
  EXPECT_EQ(restarted->hopping.restarts, 1);         // at t = 168 s
  EXPECT_LT(restarted->fused.metrics.rmse_m, 55.0);  // 48.7 m
  EXPECT_LT(restarted->fused.metrics.max_m, 200.0);  // 189.3 m, before it
  // From the restart (t = 168 s) to the next reflection episode (238 s):
  // RMS of the error with and without the restart, and of the raw fixes.
  EXPECT_LT(RmsBetween(restarted->fused, 170.0, 238.0), 5.0);  // 2.5 m
  EXPECT_GT(RmsBetween(lost->fused, 170.0, 238.0), 12.0);      // 16.8 m
  EXPECT_GT(RmsBetween(restarted->gnss, 170.0, 238.0), 8.0);   // 10.4 m
  // To the end, through one more episode: 16.0 against 118.8 m (raw 19.8).
  EXPECT_LT(RmsBetween(restarted->fused, 170.0, 1e9), 25.0);
  EXPECT_GT(RmsBetween(lost->fused, 170.0, 1e9), 90.0);
}

}  // namespace
}  // namespace pgloc
