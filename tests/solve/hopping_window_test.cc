#include "solve/hopping_window.h"

#include <gtest/gtest.h>

namespace pgloc {
namespace {

// A straight drive east, a node every 10 m, a fix at every node, exact
// odometry: 3000 m, so windows, batches and kept lengths fall on nodes.
PoseGraph StraightDrive(GraphModel model, double length_m = 3000.0) {
  GraphInputs in;
  const int n = static_cast<int>(length_m / 10.0) + 1;
  for (int i = 0; i < n; ++i) {
    in.vehicle_t_s.push_back(i);
    in.vehicle_distance_m.push_back(10.0 * i);
    in.vehicle_initial.push_back(Pose2(10.0 * i, 0.0, 0.0));
    if (i > 0) {
      in.odometry.push_back({i - 1, i, Pose2(10.0, 0.0, 0.0),
                             Eigen::Matrix3d::Identity() * 100.0});
    }
    // Fixes 1 m north of the truth: the solution moves towards them.
    in.gnss.push_back({i, Eigen::Vector2d(10.0 * i, 1.0), GnssInformation(2, 2)});
  }
  GraphOptions go;
  go.model = model;
  return BuildPoseGraph(in, go);
}

TEST(HoppingWindowTest, WindowAndBatchBoundaries) {
  HoppingOptions o;
  o.window_m = 1000.0;
  o.batch_m = 100.0;
  o.kept_m = 300.0;
  o.fix_batch = 0;  // the paper: updates by distance only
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
  HoppingOptions o;
  o.window_m = 1000.0;
  o.batch_m = 10.0;  // an iteration at every node
  o.kept_m = 300.0;
  o.fix_batch = 0;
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
  HoppingOptions o;
  o.window_m = 1000.0;
  o.batch_m = 1e6;  // no distance batches: only the fixes trigger updates
  o.kept_m = 300.0;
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

TEST(HoppingWindowTest, NodesBeforeTheStartAreNotInTheGraph) {
  const PoseGraph g = StraightDrive(GraphModel::kG2, 500.0);
  const HoppingResult r =
      RunHoppingWindow(g, 5, Pose2(50.0, 0.0, 0.0), HoppingOptions(), SolverOptions());
  EXPECT_FALSE(r.in_graph[4]);
  EXPECT_TRUE(r.in_graph[5]);
  EXPECT_TRUE(r.in_graph[50]);
  EXPECT_EQ(r.windows, 1);
}

TEST(HoppingWindowTest, RejectsInvalidOptions) {
  HoppingOptions o;
  o.kept_m = o.window_m;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("kept length"), std::string::npos);
}

}  // namespace
}  // namespace pgloc
