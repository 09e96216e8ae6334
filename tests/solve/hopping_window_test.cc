#include "solve/hopping_window.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

namespace pgloc {
namespace {

// A straight drive east on y = 0: `nodes` nodes 10 m (and 1 s) apart, exact
// odometry, a fix at every node, fix_north_m(i) north of node i's truth, with
// epx = epy = epx_m.
GraphInputs EastDrive(int nodes, double epx_m,
                      const std::function<double(int)>& fix_north_m) {
  GraphInputs in;
  for (int i = 0; i < nodes; ++i) {
    in.vehicle_t_s.push_back(i);
    in.vehicle_distance_m.push_back(10.0 * i);
    in.vehicle_initial.push_back(Pose2(10.0 * i, 0.0, 0.0));
    if (i > 0) {
      in.odometry.push_back({i - 1, i, Pose2(10.0, 0.0, 0.0),
                             Eigen::Matrix3d::Identity() * 100.0});
    }
    in.gnss.push_back({i, Eigen::Vector2d(10.0 * i, fix_north_m(i)),
                       GnssInformation(epx_m, epx_m)});
  }
  return in;
}

// The east drive over 3000 m, so windows, batches and kept lengths fall on
// nodes; fixes 1 m north of the truth: the solution moves towards them.
PoseGraph StraightDrive(GraphModel model, double length_m = 3000.0) {
  const int n = static_cast<int>(length_m / 10.0) + 1;
  GraphOptions go;
  go.model = model;
  return BuildPoseGraph(EastDrive(n, 2, [](int) { return 1.0; }), go);
}

// The tests' window on the straight drive: 1000 m, the last 300 m kept, an
// update every batch_m of new travel and none at the fixes (fix_batch 0).
HoppingOptions Window1000(double batch_m) {
  HoppingOptions o;
  o.window_m = 1000.0;
  o.batch_m = batch_m;
  o.kept_m = 300.0;
  o.fix_batch = 0;
  return o;
}

TEST(HoppingWindowTest, WindowAndBatchBoundaries) {
  const HoppingOptions o = Window1000(100.0);  // the paper: by distance only
  const PoseGraph g = StraightDrive(GraphModel::kG2);
  const HoppingResult r = RunHoppingWindow(g, 0, Pose2(), o, SolverOptions());
  // New measurements 0-1000 m, then 1000-2000, 2000-3000: three windows.
  ASSERT_EQ(r.windows, 3);
  ASSERT_EQ(r.window_info.size(), 3u);
  EXPECT_EQ(r.window_info[0].first_vehicle, 0);
  EXPECT_EQ(r.window_info[0].seeded_vehicles, 1);
  // Window 2 is seeded with the last 300 m of window 1: nodes at 700..1000 m
  // (31 nodes), the one at 700 m fixed; its new travel starts at 1000 m.
  EXPECT_EQ(r.window_info[1].first_vehicle, 70);
  EXPECT_EQ(r.window_info[1].seeded_vehicles, 31);
  EXPECT_DOUBLE_EQ(r.window_info[1].start_distance_m, 1000.0);
  EXPECT_EQ(r.window_info[2].first_vehicle, 170);
  EXPECT_DOUBLE_EQ(r.window_info[2].start_distance_m, 2000.0);
  // One Gauss-Newton iteration every 100 m of new travel: 10 per window.
  for (const auto& w : r.window_info) EXPECT_EQ(w.iterations, 10);
  EXPECT_EQ(r.iterations, 30);
  EXPECT_EQ(r.iteration_s.size(), 30u);
  EXPECT_EQ(r.recreation_s.size(), 3u);
}

TEST(HoppingWindowTest, FixedFirstNodeAndConvergenceTowardsFixes) {
  HoppingOptions o = Window1000(10.0);  // an iteration at every node
  o.fix_start_position = true;  // the paper's start and no position gate
  o.fix_gate_chi2 = 0.0;
  for (GraphModel m : {GraphModel::kG1, GraphModel::kG2, GraphModel::kG3}) {
    const PoseGraph g = StraightDrive(m);
    const HoppingResult r = RunHoppingWindow(g, 0, Pose2(), o, SolverOptions());
    EXPECT_EQ(r.unusable_iterations, 0);
    // The start node is fixed where it was put, on the truth (y = 0).
    EXPECT_EQ(r.window_final[0].y_m, 0.0);
    EXPECT_EQ(r.online[0].y_m, 0.0);
    // Far from the start, fixes (y = 1) and exact odometry agree on y = 1.
    EXPECT_NEAR(r.window_final[250].y_m, 1.0, 0.05) << GraphModelName(m);
    EXPECT_NEAR(r.online[290].y_m, 1.0, 0.05) << GraphModelName(m);
    EXPECT_NEAR(r.online[290].x_m, 2900.0, 1e-4);
  }
}

TEST(HoppingWindowTest, FixTriggeredUpdates) {
  HoppingOptions o = Window1000(1e6);  // no distance batches: only fixes
  o.fix_batch = 1;  // an update at every accepted fix: here every node
  const PoseGraph g = StraightDrive(GraphModel::kG2);
  const HoppingResult r = RunHoppingWindow(g, 0, Pose2(), o, SolverOptions());
  // 300 arriving nodes, each with a fix (the start node is not "arriving").
  EXPECT_EQ(r.updates, 300);
  EXPECT_EQ(r.iterations, 300);
  o.fix_batch = 3;
  const HoppingResult r3 = RunHoppingWindow(g, 0, Pose2(), o, SolverOptions());
  EXPECT_EQ(r3.updates, 100);
}

// Issue 18: the start node held in heading only. The start pose is put
// 5 m north of the truth (a raw fix's error) with the true heading; the
// fixes say y = 1.
TEST(HoppingWindowTest, StartHeldInHeadingOnlyMovesToTheFixes) {
  HoppingOptions o = Window1000(10.0);
  const PoseGraph g = StraightDrive(GraphModel::kG2);
  const Pose2 start(0.0, 5.0, 0.0);
  o.fix_gate_chi2 = 0.0;  // the start alone
  o.fix_start_position = true;
  const HoppingResult fixed = RunHoppingWindow(g, 0, start, o, SolverOptions());
  // The paper: the raw start stays where it was put, and pulls its window.
  EXPECT_EQ(fixed.window_final[0].y_m, 5.0);
  o.fix_start_position = false;
  const HoppingResult held = RunHoppingWindow(g, 0, start, o, SolverOptions());
  EXPECT_EQ(held.unusable_iterations, 0);
  // Free in position: the window moves the start onto the fixes ...
  EXPECT_NEAR(held.window_final[0].y_m, 1.0, 0.1);
  EXPECT_NEAR(held.window_final[50].y_m, 1.0, 0.1);
  // ... held in heading (exact odometry and fixes agree on heading 0).
  EXPECT_NEAR(held.window_final[0].yaw_rad, 0.0, 1e-3);
  o.start_heading_sigma_rad = 0.0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("start_heading_sigma_rad"), std::string::npos) << why;
}

// Issue 18: the window's position gate drops a fix that disagrees with the
// odometry-predicted position, and only that one.
TEST(HoppingWindowTest, FixGateDropsAnOutlierAgainstThePrediction) {
  // sigma 1 m (epx 2 m); node 120's fix is 40 m north.
  const PoseGraph g = BuildPoseGraph(
      EastDrive(201, 2, [](int i) { return i == 120 ? 40.0 : 0.0; }),
      GraphOptions());
  HoppingOptions o;
  o.fix_batch = 1;
  o.fix_gate_chi2 = 0.0;
  const HoppingResult off = RunHoppingWindow(g, 0, Pose2(), o, SolverOptions());
  EXPECT_EQ(off.fixes_gated, 0);
  EXPECT_GT(off.online[120].y_m, 5.0);  // one iteration towards 40 m
  o.fix_gate_chi2 = 9.21;
  const HoppingResult on = RunHoppingWindow(g, 0, Pose2(), o, SolverOptions());
  EXPECT_EQ(on.fixes_gated, 1);
  EXPECT_EQ(on.fixes_forced, 0);
  EXPECT_NEAR(on.online[120].y_m, 0.0, 1e-3);
  EXPECT_NEAR(on.window_final[120].y_m, 0.0, 1e-3);
  // A window that is off by more than the gate recovers: after
  // fix_gate_max_rejections fixes in a row, the next enters (here a start
  // fixed 30 m off, and no warm-up, so that only the forced fixes move it).
  o.fix_gate_max_rejections = 3;
  o.fix_start_position = true;
  o.fix_gate_warmup_fixes = 0;
  const HoppingResult lost =
      RunHoppingWindow(g, 0, Pose2(0.0, 30.0, 0.0), o, SolverOptions());
  EXPECT_GE(lost.fixes_forced, 1);
  EXPECT_NEAR(lost.online[200].y_m, 0.0, 0.5);
}

// Issue 18, the defaults: a start planted on a bad first fix (8 m north)
// and, later, a group of consistently reflected fixes that moves with the
// car (30 m north, nodes 120-122: the fix-to-fix gate cannot see it; as
// long as the default fix_gate_max_rejections, so that none is forced in). The
// start node held in heading only takes its position from the fixes, and
// the position gate keeps the group out; the paper's fixed start keeps the
// offset and takes the group in.
GraphInputs ReflectedGroupDrive() {
  return EastDrive(201, 4,
                   [](int i) { return i >= 120 && i < 123 ? 30.0 : 0.0; });
}

TEST(HoppingWindowTest, DefaultStartAndGateRideOutABadStartAndAReflectedGroup) {
  const PoseGraph g = BuildPoseGraph(ReflectedGroupDrive(), GraphOptions());
  const Pose2 bad_start(0.0, 8.0, 0.0);
  double worst_in_group = 0.0;
  const HoppingResult def =
      RunHoppingWindow(g, 0, bad_start, HoppingOptions(), SolverOptions());
  EXPECT_EQ(def.unusable_iterations, 0);
  EXPECT_NEAR(def.window_final[0].y_m, 0.0, 0.5);  // the start moved
  EXPECT_NEAR(def.online[100].y_m, 0.0, 0.1);
  ASSERT_EQ(HoppingOptions().fix_gate_max_rejections, 3);
  for (int i = 120; i < 123; ++i)
    worst_in_group = std::max(worst_in_group, std::abs(def.online[i].y_m));
  EXPECT_LT(worst_in_group, 0.1);
  EXPECT_EQ(def.fixes_gated, 3);  // the group, and only the group
  EXPECT_EQ(def.fixes_forced, 0);

  HoppingOptions paper;
  paper.fix_start_position = true;
  paper.fix_gate_chi2 = 0.0;
  const HoppingResult p =
      RunHoppingWindow(g, 0, bad_start, paper, SolverOptions());
  EXPECT_EQ(p.window_final[0].y_m, 8.0);  // fixed where it was put
  EXPECT_EQ(p.fixes_gated, 0);
  EXPECT_GT(p.online[122].y_m, 3.0);  // the group pulls the window
}

// The gate's warm-up: a start 40 m off (a reflected start fix). Without
// it, the first fixes are judged against a prediction that is as far off
// as the start and dropped, until a distance batch moves the window; with
// it, the first fix_gate_warmup_fixes fixes enter and the start converges.
TEST(HoppingWindowTest, FixGateWarmupLetsTheFirstFixesIn) {
  const PoseGraph g = BuildPoseGraph(ReflectedGroupDrive(), GraphOptions());
  const Pose2 far_start(0.0, 40.0, 0.0);
  HoppingOptions o;
  o.batch_m = 1e6;  // updates at fixes only: nothing else moves the window
  o.fix_gate_warmup_fixes = 0;
  const HoppingResult cold =
      RunHoppingWindow(g, 0, far_start, o, SolverOptions());
  // Locked out: only forced fixes (every fix_gate_max_rejections + 1-th)
  // enter the window until it is within the gate.
  EXPECT_GE(cold.fixes_forced, 1);
  EXPECT_GT(cold.fixes_gated, 3);
  o.fix_gate_warmup_fixes = 5;
  const HoppingResult warm =
      RunHoppingWindow(g, 0, far_start, o, SolverOptions());
  EXPECT_EQ(warm.fixes_forced, 0);
  EXPECT_EQ(warm.fixes_gated, 3);  // the reflected group only
  EXPECT_NEAR(warm.window_final[0].y_m, 0.0, 0.5);
  EXPECT_NEAR(warm.online[10].y_m, 0.0, 0.5);
  o.fix_gate_warmup_fixes = -1;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("fix_gate_warmup_fixes"), std::string::npos) << why;
}

// The restart's heading (HoppingOptions::lost_check_s): the weighted
// rigid fit of a dead-reckoned track to its fixes.
TEST(HoppingWindowTest, FitTrackToFixesRecoversARotatedTrack) {
  // An L-shaped track, 10 m legs; its fixes are the track turned by +30 deg
  // about the origin and moved by (100, -50): x' = c x - s y + 100,
  // y' = s x + c y - 50 with c = cos 30 deg = 0.8660, s = 0.5.
  const std::vector<Eigen::Vector2d> track = {
      {0.0, 0.0}, {10.0, 0.0}, {20.0, 0.0}, {20.0, 10.0}, {20.0, 20.0}};
  const double c = std::sqrt(3.0) / 2.0, sn = 0.5;
  std::vector<Eigen::Vector2d> fixes;
  for (const Eigen::Vector2d& p : track)
    fixes.emplace_back(c * p.x() - sn * p.y() + 100.0,
                       sn * p.x() + c * p.y() - 50.0);
  // (20, 20) -> (17.32 - 10 + 100, 10 + 17.32 - 50) = (107.32, -22.68).
  EXPECT_NEAR(fixes.back().x(), 107.3205, 1e-4);
  EXPECT_NEAR(fixes.back().y(), -22.6795, 1e-4);
  const std::vector<double> ones(track.size(), 1.0);
  double rotation = 0.0;
  Eigen::Vector2d translation;
  ASSERT_TRUE(
      FitTrackToFixes(track, fixes, ones, 5.0, &rotation, &translation));
  EXPECT_NEAR(rotation, M_PI / 6.0, 1e-12);
  EXPECT_NEAR(translation.x(), 100.0, 1e-9);
  EXPECT_NEAR(translation.y(), -50.0, 1e-9);

  // The weights are the fixes' 1 / sigma^2: a fix pulled 40 m sideways
  // (the last) with weight 1 turns the fit; the same fix with weight 1e-6
  // (sigma 1000 m) barely does (equal weights: -0.817 rad off, by hand from
  // the closed form about the centroids, (14, 6) for the track).
  std::vector<Eigen::Vector2d> pulled = fixes;
  pulled.back() += Eigen::Vector2d(40.0, 0.0);
  ASSERT_TRUE(
      FitTrackToFixes(track, pulled, ones, 5.0, &rotation, &translation));
  EXPECT_NEAR(rotation - M_PI / 6.0, -0.817, 0.001);
  std::vector<double> w = ones;
  w.back() = 1e-6;
  ASSERT_TRUE(FitTrackToFixes(track, pulled, w, 5.0, &rotation, &translation));
  EXPECT_NEAR(rotation, M_PI / 6.0, 1e-4);
  // Weight 2 on a point is the point twice.
  std::vector<double> w2 = ones;
  w2[1] = 2.0;
  std::vector<Eigen::Vector2d> t3 = track, f3 = pulled;
  t3.push_back(track[1]);
  f3.push_back(pulled[1]);
  double r2 = 0.0, r3 = 0.0;
  Eigen::Vector2d tr2, tr3;
  ASSERT_TRUE(FitTrackToFixes(track, pulled, w2, 5.0, &r2, &tr2));
  ASSERT_TRUE(
      FitTrackToFixes(t3, f3, std::vector<double>(6, 1.0), 5.0, &r3, &tr3));
  EXPECT_NEAR(r2, r3, 1e-12);
  EXPECT_NEAR((tr2 - tr3).norm(), 0.0, 1e-9);

  // Not determined: a track that does not extend (a car standing), one
  // point, mismatched sizes, a weight that is not positive.
  rotation = 7.0;
  const std::vector<Eigen::Vector2d> standing = {{0.0, 0.0}, {0.5, 0.0}};
  EXPECT_FALSE(FitTrackToFixes(standing, {fixes[0], fixes[1]}, {1.0, 1.0}, 5.0,
                               &rotation, &translation));
  EXPECT_FALSE(FitTrackToFixes({track[0]}, {fixes[0]}, {1.0}, 0.0, &rotation,
                               &translation));
  EXPECT_FALSE(
      FitTrackToFixes(track, fixes, {1.0}, 5.0, &rotation, &translation));
  w.back() = 0.0;
  EXPECT_FALSE(FitTrackToFixes(track, fixes, w, 5.0, &rotation, &translation));
  EXPECT_EQ(rotation, 7.0);  // nothing written
  // The track's spread (weighted RMS distance from its centroid) decides:
  // the L's is sqrt(mean |p - (14, 6)|^2) = sqrt(640 / 5) = 11.31 m.
  EXPECT_TRUE(
      FitTrackToFixes(track, fixes, ones, 11.3, &rotation, &translation));
  EXPECT_FALSE(
      FitTrackToFixes(track, fixes, ones, 11.4, &rotation, &translation));
}

// A window lost for good: the start heading 0.6 rad off (a course from
// reflected fixes), held by the start's prior, on the straight east drive
// with exact odometry and fixes on the truth. The position gate then
// rejects the fixes (a prediction 6 m more off every 10 m) and the forced
// ones cannot turn the held heading. With the receiver's fixes as
// reference fixes, the window restarts at a fix after lost_check_s, with
// the heading fitted to the lost period's track: exact here.
GraphInputs StiffEastDrive() {
  GraphInputs in = EastDrive(201, 2.0, [](int) { return 0.0; });
  // Stiff odometry (1 mm, 1 mrad per edge): the window cannot bend the
  // track towards the fixes, as a car's CAN odometry over a few minutes.
  for (GraphInputs::Odometry& e : in.odometry)
    e.information = Eigen::Matrix3d::Identity() * 1e6;
  return in;
}

// Every fix of `in` as a reference fix, sigma 1 m (epx 2 m, 95 %).
std::vector<ReferenceFix> ReferenceFixes(const GraphInputs& in) {
  std::vector<ReferenceFix> fixes;
  for (const GraphInputs::Gnss& f : in.gnss) {
    ReferenceFix r;
    r.vehicle = f.vehicle;
    r.utm_m = f.utm_m;
    r.sigma_m = Eigen::Vector2d(1.0, 1.0);
    fixes.push_back(r);
  }
  return fixes;
}

TEST(HoppingWindowTest, RestartsWhenLostWithAFittedHeading) {
  const GraphInputs in = StiffEastDrive();
  GraphOptions go;
  go.estimate_yaw_rate_bias = false;
  const PoseGraph g = BuildPoseGraph(in, go);
  const std::vector<ReferenceFix> fixes = ReferenceFixes(in);
  const Pose2 bad_start(0.0, 0.0, 0.6);
  HoppingOptions o;
  o.fix_gate_max_rejections = 100000;  // no forced fixes: lock-in for good
  ASSERT_EQ(o.lost_check_s, 20.0);
  const HoppingResult off =
      RunHoppingWindow(g, 0, bad_start, o, SolverOptions());  // no fixes
  const HoppingResult on =
      RunHoppingWindow(g, 0, bad_start, o, SolverOptions(), fixes);
  EXPECT_EQ(off.restarts, 0);
  EXPECT_GT(std::abs(off.online[200].y_m), 50.0);
  ASSERT_GE(on.restarts, 1);
  EXPECT_EQ(on.restarts, 1);
  // The start's window, the restart's, and one hop 1500 m after it.
  ASSERT_EQ(on.windows, 3);
  // The restart's node starts at its fix with the fitted heading, so from
  // it on the online poses are on the truth. The window's pose disagrees
  // with the fixes from node 2 on (its ellipse: 3 m), so the restart comes
  // lost_check_s = 20 nodes (1 s each) later.
  const int restart_at = on.window_info[1].first_vehicle;
  EXPECT_EQ(on.window_info[1].seeded_vehicles, 1);
  EXPECT_EQ(restart_at, 22);
  EXPECT_GT(on.online[restart_at - 1].y_m, 50.0);
  for (int i = restart_at; i <= 200; ++i) {
    ASSERT_NEAR(on.online[i].x_m, 10.0 * i, 1e-6) << i;
    ASSERT_NEAR(on.online[i].y_m, 0.0, 1e-6) << i;
    ASSERT_NEAR(on.online[i].yaw_rad, 0.0, 1e-9) << i;
  }
  // Reference fixes without a positive sigma are no evidence: ignored.
  std::vector<ReferenceFix> no_sigma = fixes;
  for (ReferenceFix& f : no_sigma) f.sigma_m = Eigen::Vector2d(0.0, 1.0);
  EXPECT_EQ(
      RunHoppingWindow(g, 0, bad_start, o, SolverOptions(), no_sigma).restarts,
      0);
  // Off: never restarted, reference fixes or not.
  o.lost_check_s = 0.0;
  const HoppingResult disabled =
      RunHoppingWindow(g, 0, bad_start, o, SolverOptions(), fixes);
  EXPECT_EQ(disabled.restarts, 0);
  EXPECT_EQ(disabled.online[200].y_m, off.online[200].y_m);
  o.lost_check_s = -1.0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("lost_check_s"), std::string::npos) << why;
  o.lost_check_s = 20.0;
  o.lost_chi2 = 0.5;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("lost_chi2"), std::string::npos) << why;
}

// No restart at a standstill: a car standing 60 s with every fix 10 m
// north (one multipath error, sigma 1 m), its window held at the truth by
// the fixed start; then it drives east with fixes on the truth. The
// window's pose is outside the fixes' ellipses for 60 s, but the lost
// period's track does not extend, so its heading cannot be fitted and the
// window waits; once moving, the fixes agree again.
// Standing 60 s, then 100 s east at 10 m/s; the fixes 10 m north while
// standing, and after it too if `north_after`.
GraphInputs StandThenDrive(bool north_after, std::vector<ReferenceFix>* fixes) {
  GraphInputs in;
  for (int i = 0; i < 160; ++i) {
    const double x = i < 60 ? 0.0 : 10.0 * (i - 59);
    in.vehicle_t_s.push_back(i);
    in.vehicle_distance_m.push_back(x);
    in.vehicle_initial.push_back(Pose2(x, 0.0, 0.0));
    if (i > 0) {
      in.odometry.push_back({i - 1, i, Pose2(i < 60 ? 0.0 : 10.0, 0.0, 0.0),
                             Eigen::Matrix3d::Identity() * 1e6});
    }
    const Eigen::Vector2d fix(x, i < 60 || north_after ? 10.0 : 0.0);
    in.gnss.push_back({i, fix, GnssInformation(2.0, 2.0)});
    ReferenceFix r;
    r.vehicle = i;
    r.utm_m = fix;
    r.sigma_m = Eigen::Vector2d(1.0, 1.0);
    fixes->push_back(r);
  }
  return in;
}

TEST(HoppingWindowTest, NoRestartAtAStandstill) {
  std::vector<ReferenceFix> fixes;
  const GraphInputs in = StandThenDrive(false, &fixes);
  GraphOptions go;
  go.estimate_yaw_rate_bias = false;
  const PoseGraph g = BuildPoseGraph(in, go);
  HoppingOptions o;
  o.fix_start_position = true;  // the start fixed at the truth
  o.fix_gate_warmup_fixes = 0;
  o.fix_gate_max_rejections = 100000;
  ASSERT_EQ(o.lost_check_s, 20.0);
  const HoppingResult r =
      RunHoppingWindow(g, 0, Pose2(), o, SolverOptions(), fixes);
  EXPECT_EQ(r.restarts, 0);
  EXPECT_EQ(r.windows, 1);
  EXPECT_GE(r.fixes_gated, 59);  // the standing fixes
  for (int i = 0; i < 160; i += 10) {
    EXPECT_NEAR(r.online[i].x_m, in.vehicle_initial[i].x_m, 1e-6) << i;
    EXPECT_NEAR(r.online[i].y_m, 0.0, 1e-6) << i;
  }
  // The fixes still 10 m north once it drives: the window is lost, and
  // restarts as soon as the lost period's track extends (the newest 120 s:
  // 60 standing fixes and the driven ones; weighted RMS spread >= 10 m at
  // the 6th node driven, node 65), at its fix, heading east (fitted).
  std::vector<ReferenceFix> north;
  const PoseGraph g2 = BuildPoseGraph(StandThenDrive(true, &north), go);
  const HoppingResult r2 =
      RunHoppingWindow(g2, 0, Pose2(), o, SolverOptions(), north);
  EXPECT_EQ(r2.restarts, 1);
  ASSERT_EQ(r2.windows, 2);
  const int at = r2.window_info[1].first_vehicle;
  EXPECT_EQ(at, 65);
  EXPECT_NEAR(r2.online[at].y_m, 10.0, 1e-9);
  EXPECT_NEAR(r2.online[at].yaw_rad, 0.0, 1e-9);
  EXPECT_NEAR(r2.online[159].y_m, 10.0, 1e-3);
}

TEST(HoppingWindowTest, NodesBeforeTheStartAreNotInTheGraph) {
  const PoseGraph g = StraightDrive(GraphModel::kG2, 500.0);
  const HoppingResult r = RunHoppingWindow(g, 5, Pose2(50.0, 0.0, 0.0),
                                           HoppingOptions(), SolverOptions());
  EXPECT_FALSE(r.in_graph[4]);
  EXPECT_TRUE(r.in_graph[5]);
  EXPECT_TRUE(r.in_graph[50]);
  EXPECT_EQ(r.windows, 1);
}

// A seeded simulated drive: 4 km of curves at 10 m/s, a node every 5 m,
// odometry with white noise and a planted 0.002 rad/s yaw-rate bias, a fix
// (sigma 1.5 m) every second node. G2 with bias states (the defaults).
struct SimulatedDrive {
  PoseGraph graph;
  std::vector<Pose2> truth;
};

SimulatedDrive SimulateCurvyDrive(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01;
  GraphInputs in;
  SimulatedDrive out;
  Pose2 truth(500000.0, 4000000.0, 0.3);
  const int n = 800;
  const double dt = 0.5, step = 5.0, bias = 0.002;
  for (int i = 0; i < n; ++i) {
    out.truth.push_back(truth);
    in.vehicle_t_s.push_back(dt * i);
    in.vehicle_distance_m.push_back(step * i);
    in.vehicle_initial.push_back(truth);
    if (i % 2 == 0) {
      const Eigen::Vector2d fix =
          truth.Translation() + 1.5 * Eigen::Vector2d(n01(rng), n01(rng));
      in.gnss.push_back({i, fix, GnssInformation(3.0, 3.0)});
    }
    const double yaw_rate =
        0.06 * std::sin(0.01 * i) + 0.03 * std::sin(0.037 * i);
    const Pose2 motion(step, 0.0, yaw_rate * dt);
    if (i + 1 < n) {
      const Pose2 measured(step + 0.02 * n01(rng), 0.01 * n01(rng),
                           motion.yaw_rad + bias * dt + 0.002 * n01(rng));
      in.odometry.push_back(
          {i, i + 1, measured,
           Eigen::DiagonalMatrix<double, 3>(2500.0, 1e4, 2.5e5).toDenseMatrix(),
           dt, false});
    }
    truth = truth * motion;
  }
  out.graph = BuildPoseGraph(in, GraphOptions());
  return out;
}

double OnlineRmse(const HoppingResult& r, const std::vector<Pose2>& truth) {
  double sum = 0.0;
  int count = 0;
  for (size_t v = 0; v < truth.size(); ++v) {
    if (!r.in_graph[v]) continue;
    sum += (r.online[v].Translation() - truth[v].Translation()).squaredNorm();
    ++count;
  }
  return std::sqrt(sum / std::max(count, 1));
}

TEST(HoppingWindowTest, MarginalizedWindowStartOnSimulatedDrive) {
  const SimulatedDrive d = SimulateCurvyDrive(11);
  HoppingOptions o;
  o.window_m = 1000.0;
  o.kept_m = 300.0;
  const HoppingResult copy =
      RunHoppingWindow(d.graph, 0, d.truth[0], o, SolverOptions());
  o.window_start = WindowStart::kMarginalize;
  const HoppingResult marg =
      RunHoppingWindow(d.graph, 0, d.truth[0], o, SolverOptions());
  // Smaller windows: marginalisation carries the information, copying loses
  // more of it at every re-creation.
  o.window_m = 300.0;
  o.kept_m = 100.0;
  const HoppingResult marg_small =
      RunHoppingWindow(d.graph, 0, d.truth[0], o, SolverOptions());
  o.window_start = WindowStart::kCopyAndFix;
  const HoppingResult copy_small =
      RunHoppingWindow(d.graph, 0, d.truth[0], o, SolverOptions());
  for (const HoppingResult* r : {&copy, &marg, &marg_small, &copy_small}) {
    EXPECT_EQ(r->unusable_iterations, 0);
    EXPECT_EQ(r->marginalization_failures, 0);
  }
  ASSERT_GE(marg.windows, 4);
  EXPECT_EQ(marg.windows, copy.windows);
  EXPECT_EQ(marg.window_info[0].prior_dimension, 0);
  for (size_t w = 1; w < marg.window_info.size(); ++w) {
    // The first node's pose and at least one bias state.
    EXPECT_GE(marg.window_info[w].prior_dimension, 4) << w;
    EXPECT_EQ(marg.window_info[w].first_vehicle,
              copy.window_info[w].first_vehicle);
  }
  const double rmse_copy = OnlineRmse(copy, d.truth);
  const double rmse_marg = OnlineRmse(marg, d.truth);
  const double rmse_copy_small = OnlineRmse(copy_small, d.truth);
  const double rmse_marg_small = OnlineRmse(marg_small, d.truth);
  std::printf(
      "online RMSE, m: w 1000 copy %.3f marginalise %.3f | w 300 copy "
      "%.3f marginalise %.3f\n",
      rmse_copy, rmse_marg, rmse_copy_small, rmse_marg_small);
  // Measured (seed 11): w 1000 copy 0.724, marginalise 0.705; w 300
  // copy 0.795, marginalise 0.705 (independent of the window size).
  EXPECT_LT(rmse_marg, 0.8);
  EXPECT_LT(rmse_marg, rmse_copy);
  EXPECT_LT(rmse_marg_small, 1.02 * rmse_marg);
  EXPECT_LT(rmse_marg_small, 0.95 * rmse_copy_small);
}

TEST(HoppingWindowTest, MarginalizeWithOneWindowIsCopyAndFix) {
  // No window re-creation: no prior, and the same solver path.
  const PoseGraph g = StraightDrive(GraphModel::kG2, 900.0);
  HoppingOptions o;
  const HoppingResult a = RunHoppingWindow(g, 0, Pose2(), o, SolverOptions());
  o.window_start = WindowStart::kMarginalize;
  const HoppingResult b = RunHoppingWindow(g, 0, Pose2(), o, SolverOptions());
  ASSERT_EQ(a.windows, 1);
  ASSERT_EQ(b.windows, 1);
  for (size_t v = 0; v < a.online.size(); ++v) {
    EXPECT_EQ(a.online[v].x_m, b.online[v].x_m);
    EXPECT_EQ(a.online[v].y_m, b.online[v].y_m);
    EXPECT_EQ(a.online[v].yaw_rad, b.online[v].yaw_rad);
  }
}

TEST(HoppingWindowTest, ParsesWindowStart) {
  EXPECT_EQ(*ParseWindowStart("copy"), WindowStart::kCopyAndFix);
  EXPECT_EQ(*ParseWindowStart("marginalize"), WindowStart::kMarginalize);
  EXPECT_EQ(WindowStartName(WindowStart::kMarginalize), "marginalize");
  EXPECT_FALSE(ParseWindowStart("fix").ok());
}

TEST(HoppingWindowTest, RejectsInvalidOptions) {
  HoppingOptions o;
  o.kept_m = o.window_m;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("kept length"), std::string::npos);
}

// A chain with noisy odometry, turns, standstills (bias-free edges), a CAN
// gap, fixes at most nodes (some missing), yaw-rate bias states every
// 20 s: what the front end emits, as GraphInputs.
GraphInputs RandomFrontEnd(unsigned seed, int n) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  GraphInputs in;
  Pose2 truth;
  double t = 0.0, d = 0.0;
  for (int i = 0; i < n; ++i) {
    in.vehicle_t_s.push_back(t);
    in.vehicle_distance_m.push_back(d);
    in.vehicle_initial.push_back(truth);
    if (i > 0 && u(rng) < 0.8) {
      in.gnss.push_back({i,
                         Eigen::Vector2d(truth.x_m + 2.0 * noise(rng),
                                         truth.y_m + 2.0 * noise(rng)),
                         GnssInformation(4.0, 4.0)});
    }
    const bool stand = (i % 300) > 280;
    const double step = stand ? 0.0 : 8.0 + 4.0 * u(rng);
    const double turn = stand ? 0.0 : 0.05 * std::sin(0.01 * i);
    const Pose2 z(step, 0.0, turn);
    truth = truth * z;
    t += 1.0;
    d += step;
    if (i + 1 < n) {
      const Pose2 measured(step * (1.0 + 0.01 * noise(rng)), 0.05 * noise(rng),
                           turn + 0.002 * noise(rng));
      Eigen::Matrix3d info = Eigen::Matrix3d::Identity() * 100.0;
      info(2, 2) = 1e5;
      in.odometry.push_back(
          {i, i + 1, stand ? Pose2() : measured, info, 1.0, stand});
    }
  }
  return in;
}

GraphOptions BiasEvery20s(GraphModel model) {
  GraphOptions go;
  go.model = model;
  go.estimate_yaw_rate_bias = true;
  go.bias_segment_s = 20.0;
  return go;
}

// Feeds `in` the way the streamed front end does (lib/pipeline/
// stream_run.cc): vehicle v, the edge v-1 -> v, the fixes of v-1, then
// vehicle v-1 handed over; ids from an interleaved PoseGraphBuilder, so
// they differ from BuildPoseGraph's.
struct StreamedReplay {
  std::vector<Pose2> online, window_final;
  std::vector<bool> in_graph;
  HoppingResult stats;
  int max_held_vehicles = 0;
  int max_held_nodes = 0;
};

StreamedReplay ReplayStreamed(const GraphInputs& in, const GraphOptions& go,
                              int start, const Pose2& start_pose,
                              const HoppingOptions& o,
                              const std::vector<ReferenceFix>& fixes = {}) {
  const int n = static_cast<int>(in.vehicle_initial.size());
  StreamedReplay r;
  r.online.assign(n, Pose2());
  r.window_final.assign(n, Pose2());
  r.in_graph.assign(n, false);
  HoppingWindowStream h(
      o, SolverOptions(),
      [&](int v, const Pose2& p) {
        r.online[v] = p;
        r.in_graph[v] = true;
      },
      [&](int v, const Pose2& p) { r.window_final[v] = p; });
  PoseGraphBuilder b(go);
  auto feed = [&] {
    int first = 0;
    const PoseGraph g = b.TakeNew(&first);
    for (size_t k = 0; k < g.nodes.size(); ++k)
      h.AddNode(first + static_cast<int>(k), g.nodes[k]);
    for (const Edge& e : g.edges) h.AddEdge(e);
  };
  auto complete = [&](int v) {
    if (v < start) {
      h.Skip(v);
    } else if (v == start) {
      h.Start(v, start_pose);
    } else {
      h.Arrive(v);
    }
    b.ForgetVehiclesBefore(v + 1);
    r.max_held_vehicles = std::max(r.max_held_vehicles, h.held_vehicles());
    r.max_held_nodes = std::max(r.max_held_nodes, h.held_nodes());
  };
  size_t next_gnss = 0;
  auto add_gnss_of = [&](int v) {
    while (next_gnss < in.gnss.size() && in.gnss[next_gnss].vehicle == v)
      b.AddGnss(in.gnss[next_gnss++]);
    for (const ReferenceFix& f : fixes)
      if (f.vehicle == v) h.AddReferenceFix(f);
  };
  for (int v = 0; v < n; ++v) {
    b.AddVehicle(in.vehicle_t_s[v], in.vehicle_distance_m[v],
                 in.vehicle_initial[v]);
    if (v > 0) {
      b.AddOdometry(in.odometry[v - 1]);
      add_gnss_of(v - 1);
    }
    feed();
    if (v > 0) complete(v - 1);
  }
  add_gnss_of(n - 1);
  feed();
  complete(n - 1);
  h.Finish();
  r.stats = h.stats();
  return r;
}

void ExpectBitIdentical(const Pose2& a, const Pose2& b, int v) {
  EXPECT_EQ(a.x_m, b.x_m) << "vehicle " << v;
  EXPECT_EQ(a.y_m, b.y_m) << "vehicle " << v;
  EXPECT_EQ(a.yaw_rad, b.yaw_rad) << "vehicle " << v;
}

TEST(HoppingWindowStreamTest, StreamedFeedIsBitIdenticalToRunHoppingWindow) {
  for (GraphModel model : {GraphModel::kG1, GraphModel::kG2, GraphModel::kG3}) {
    for (WindowStart ws :
         {WindowStart::kCopyAndFix, WindowStart::kMarginalize}) {
      SCOPED_TRACE(GraphModelName(model) + " " + WindowStartName(ws));
      const GraphInputs in = RandomFrontEnd(7, 900);
      const GraphOptions go = BiasEvery20s(model);
      HoppingOptions o;
      o.window_m = 1000.0;
      o.batch_m = 40.0;
      o.kept_m = 300.0;
      o.window_start = ws;
      const int start = 5;
      const Pose2 start_pose = in.vehicle_initial[start];
      const PoseGraph g = BuildPoseGraph(in, go);
      const HoppingResult batch =
          RunHoppingWindow(g, start, start_pose, o, SolverOptions());
      const StreamedReplay s = ReplayStreamed(in, go, start, start_pose, o);
      ASSERT_GT(batch.windows, 5);
      EXPECT_EQ(batch.windows, s.stats.windows);
      EXPECT_EQ(batch.iterations, s.stats.iterations);
      EXPECT_EQ(batch.updates, s.stats.updates);
      EXPECT_EQ(batch.unusable_iterations, s.stats.unusable_iterations);
      EXPECT_EQ(batch.marginalization_failures,
                s.stats.marginalization_failures);
      ASSERT_EQ(batch.window_info.size(), s.stats.window_info.size());
      for (size_t w = 0; w < batch.window_info.size(); ++w) {
        EXPECT_EQ(batch.window_info[w].first_vehicle,
                  s.stats.window_info[w].first_vehicle);
        EXPECT_EQ(batch.window_info[w].prior_dimension,
                  s.stats.window_info[w].prior_dimension);
      }
      for (size_t v = 0; v < in.vehicle_initial.size(); ++v) {
        ASSERT_EQ(batch.in_graph[v], s.in_graph[v]) << v;
        ExpectBitIdentical(batch.online[v], s.online[v], static_cast<int>(v));
        ExpectBitIdentical(batch.window_final[v], s.window_final[v],
                           static_cast<int>(v));
      }
      // Bounded by the window (about 100 nodes of 10 m per 1000 m, plus
      // the kept 300 m), not by the 900-node drive.
      EXPECT_LT(s.max_held_vehicles, 200);
      EXPECT_LT(s.max_held_nodes, 2 * 200 + 20);
    }
  }
}

// The restart when lost (lost_check_s) streamed: the reference fixes fed
// with their vehicle's fixes give the batch run's restart, bit for bit.
TEST(HoppingWindowStreamTest, StreamedRestartIsBitIdentical) {
  for (bool bias : {false, true}) {
    SCOPED_TRACE(bias ? "bias states" : "no bias states");
    const GraphInputs in = StiffEastDrive();
    GraphOptions go = BiasEvery20s(GraphModel::kG2);
    go.estimate_yaw_rate_bias = bias;
    const std::vector<ReferenceFix> fixes = ReferenceFixes(in);
    HoppingOptions o;
    o.fix_gate_max_rejections = 100000;
    const Pose2 bad_start(0.0, 0.0, 0.6);
    const PoseGraph g = BuildPoseGraph(in, go);
    const HoppingResult batch =
        RunHoppingWindow(g, 0, bad_start, o, SolverOptions(), fixes);
    const StreamedReplay s = ReplayStreamed(in, go, 0, bad_start, o, fixes);
    EXPECT_EQ(batch.restarts, 1);
    EXPECT_EQ(s.stats.restarts, 1);
    EXPECT_EQ(batch.windows, s.stats.windows);
    EXPECT_EQ(batch.updates, s.stats.updates);
    for (size_t v = 0; v < in.vehicle_initial.size(); ++v) {
      ExpectBitIdentical(batch.online[v], s.online[v], static_cast<int>(v));
      ExpectBitIdentical(batch.window_final[v], s.window_final[v],
                         static_cast<int>(v));
    }
    EXPECT_NEAR(batch.online[200].y_m, 0.0, 0.5);
  }
}

TEST(HoppingWindowStreamTest, HeldNodesDoNotGrowWithTheDrive) {
  HoppingOptions o;
  o.window_m = 500.0;
  o.kept_m = 100.0;
  const GraphOptions go = BiasEvery20s(GraphModel::kG2);
  const GraphInputs short_drive = RandomFrontEnd(3, 400);
  const GraphInputs long_drive = RandomFrontEnd(3, 4000);
  const StreamedReplay a =
      ReplayStreamed(short_drive, go, 0, short_drive.vehicle_initial[0], o);
  const StreamedReplay b =
      ReplayStreamed(long_drive, go, 0, long_drive.vehicle_initial[0], o);
  EXPECT_GT(b.stats.windows, 5 * a.stats.windows);
  EXPECT_LE(b.max_held_nodes, a.max_held_nodes + 20);
  EXPECT_LE(b.max_held_vehicles, a.max_held_vehicles + 10);
}

}  // namespace
}  // namespace pgloc
