// The EKF as a back end of the one front end (issue 17): it sees the very
// fixes and zone RunDrive's graph back ends see, its start and prediction
// on a hand-made straight drive, and its output does not depend on whether
// a fix reaches it before or after the CAN sample that follows it.
#include "pipeline/ekf_back_end.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sim/simulator.h"

namespace pgloc {
namespace {

void ExpectSameTrack(const EkfTrack& a, const EkfTrack& b) {
  ASSERT_EQ(a.fixes.size(), b.fixes.size());
  for (size_t i = 0; i < a.fixes.size(); ++i) {
    EXPECT_EQ(a.fixes[i].t_s, b.fixes[i].t_s) << i;
    EXPECT_EQ(a.started[i], b.started[i]) << i;
    EXPECT_EQ(a.accepted[i], b.accepted[i]) << i;
    EXPECT_EQ(a.chi2[i], b.chi2[i]) << i;
    EXPECT_EQ(a.world_T_vehicle[i].x_m, b.world_T_vehicle[i].x_m) << i;
    EXPECT_EQ(a.world_T_vehicle[i].y_m, b.world_T_vehicle[i].y_m) << i;
    EXPECT_EQ(a.world_T_vehicle[i].yaw_rad, b.world_T_vehicle[i].yaw_rad) << i;
  }
}

TEST(EkfBackEndTest, SeesRunDrivesFixesAndZone) {
  auto drive =
      SimulateDrive(ShortSuite().at(1), SimOptions(), SuiteDriveSeed(1, 1));
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  RunOptions o;
  auto graph = RunDrive(*drive, o);
  ASSERT_TRUE(graph.ok()) << graph.status().message();
  auto track = RunEkfOnDrive(*drive, o, o.ekf);
  ASSERT_TRUE(track.ok()) << track.status().message();
  EXPECT_EQ(track->zone.ToString(), graph->zone.ToString());
  ASSERT_EQ(track->fixes.size(), graph->fixes.size());
  ASSERT_GT(track->fixes.size(), 100u);
  for (size_t i = 0; i < track->fixes.size(); ++i) {
    const FixRecord& e = track->fixes[i];
    const FixRecord& g = graph->fixes[i];
    EXPECT_EQ(e.t_s, g.t_s) << i;
    EXPECT_EQ(e.utm_m, g.utm_m) << i;
    EXPECT_EQ(e.epx_m, g.epx_m) << i;
    EXPECT_EQ(e.epy_m, g.epy_m) << i;
    EXPECT_EQ(e.sigma_source, g.sigma_source) << i;
    EXPECT_EQ(e.vehicle, g.vehicle) << i;  // the same front end
  }
  // The gate (on by default in RunOptions::ekf) rejects some of this urban
  // canyon's fixes; the filter runs on every one after its start.
  // The filter starts at the first fix 20 m from an earlier one and runs
  // on every fix after it.
  size_t start = 0;
  while (start < track->fixes.size() && !track->started[start]) ++start;
  ASSERT_GT(start, 0u);
  ASSERT_LT(start, track->fixes.size());
  double farthest_m = 0.0;
  for (size_t a = 0; a < start; ++a) {
    farthest_m = std::max(
        farthest_m, (track->fixes[start].utm_m - track->fixes[a].utm_m).norm());
  }
  EXPECT_GE(farthest_m, o.init_heading_distance_m);
  int rejected = 0;
  for (size_t i = start; i < track->fixes.size(); ++i) {
    EXPECT_TRUE(track->started[i]) << i;
    rejected += !track->accepted[i];
  }
  EXPECT_GT(rejected, 0);
  EXPECT_EQ(track->update_s.size(), track->fixes.size() - start - 1);
}

// A car driving east at 10 m/s, CAN at 10 Hz, a fix every second exactly on
// its path (epx = epy = 2 m).
struct StraightDrive {
  std::vector<CanSample> can;
  std::vector<FixRecord> fixes;
  StraightDrive() {
    for (int k = 0; k <= 100; ++k) can.push_back({0.1 * k, 10.0, 0.0});
    for (int s = 0; s <= 9; ++s) {
      FixRecord f;
      f.t_s = 0.5 + s;
      f.utm_m = Eigen::Vector2d(500000.0 + 10.0 * f.t_s, 4000000.0);
      f.epx_m = f.epy_m = 2.0;
      f.sigma_source = "receiver_ep";
      f.vehicle = s;
      fixes.push_back(f);
    }
  }
};

TEST(EkfBackEndTest, StartsAtTheFirstFixTwentyMetresOnAndFollowsTheCar) {
  const StraightDrive d;
  RunOptions o;
  o.ekf.gate_chi2 = 9.21;
  auto track = RunEkf(d.can, d.fixes, UtmZone(), o, o.ekf, "straight");
  ASSERT_TRUE(track.ok()) << track.status().message();
  ASSERT_EQ(track->fixes.size(), 10u);
  // Fixes 10 m apart: the third (20 m from the first) starts the filter,
  // heading east from their course.
  EXPECT_FALSE(track->started[0]);
  EXPECT_FALSE(track->started[1]);
  EXPECT_TRUE(track->started[2]);
  EXPECT_EQ(track->world_T_vehicle[2].x_m, d.fixes[2].utm_m.x());
  EXPECT_EQ(track->world_T_vehicle[2].yaw_rad, 0.0);
  // The prediction is exact (10 m/s east), so every fix agrees with it.
  for (size_t i = 3; i < 10; ++i) {
    EXPECT_TRUE(track->accepted[i]) << i;
    EXPECT_NEAR(track->chi2[i], 0.0, 1e-9) << i;
    EXPECT_NEAR(track->world_T_vehicle[i].x_m, d.fixes[i].utm_m.x(), 1e-6);
    EXPECT_NEAR(track->world_T_vehicle[i].y_m, d.fixes[i].utm_m.y(), 1e-6);
  }
  // A fix 30 m off the path is gated out and leaves the state predicted.
  StraightDrive off;
  off.fixes[6].utm_m.y() += 30.0;
  auto gated = RunEkf(off.can, off.fixes, UtmZone(), o, o.ekf, "straight");
  ASSERT_TRUE(gated.ok());
  EXPECT_FALSE(gated->accepted[6]);
  EXPECT_GT(gated->chi2[6], 9.21);
  EXPECT_NEAR(gated->world_T_vehicle[6].y_m, 4000000.0, 1e-6);
}

TEST(EkfBackEndTest, AFixBeforeOrAfterItsCanSampleGivesTheSameTrack) {
  auto drive =
      SimulateDrive(ShortSuite().at(3), SimOptions(), SuiteDriveSeed(1, 3));
  ASSERT_TRUE(drive.ok());
  RunOptions o;
  auto zone = DriveZone(*drive);
  ASSERT_TRUE(zone.ok());
  std::vector<std::string> warnings;
  auto fixes = DriveFixRecords(*drive, UtmProjector(*zone), o, &warnings);
  ASSERT_TRUE(fixes.ok());
  auto through_front_end =
      RunEkf(drive->can, *fixes, *zone, o, o.ekf, drive->source);
  ASSERT_TRUE(through_front_end.ok());
  // Every fix first, then the CAN: each fix waits for its sample.
  EkfTrack early;
  {
    EkfBackEnd b(o, o.ekf, &early);
    for (const FixRecord& f : *fixes) ASSERT_TRUE(b.OnFix(f).ok());
    for (const CanSample& s : drive->can) b.OnCan(s);
    ASSERT_TRUE(b.OnFinish().ok());
  }
  // The CAN first, then the fixes: all samples are held until used.
  EkfTrack late;
  {
    EkfBackEnd b(o, o.ekf, &late);
    for (const CanSample& s : drive->can) b.OnCan(s);
    for (const FixRecord& f : *fixes) ASSERT_TRUE(b.OnFix(f).ok());
    ASSERT_TRUE(b.OnFinish().ok());
  }
  ExpectSameTrack(*through_front_end, early);
  ExpectSameTrack(*through_front_end, late);
}

TEST(EkfBackEndTest, BadInputIsAnError) {
  const StraightDrive d;
  RunOptions o;
  std::vector<CanSample> one = {d.can[0]};
  auto r = RunEkf(one, d.fixes, UtmZone(), o, o.ekf, "drives/x");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kDataError);
  EXPECT_EQ(r.status().message(), "drives/x: EKF needs at least 2 CAN samples");
  EkfOptions bad;
  bad.gate_chi2 = -1.0;
  r = RunEkf(d.can, d.fixes, UtmZone(), o, bad, "drives/x");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace pgloc
