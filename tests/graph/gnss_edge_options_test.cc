// GraphOptions' two switches of issue 19's G1-vs-G2 experiment: where G2's
// GNSS node starts (gnss_node_start) and a heading row on GNSS edges
// (gnss_heading_information). Both off by default.
#include <gtest/gtest.h>

#include <cmath>

#include "graph/pose_graph.h"

namespace pgloc {
namespace {

// Three vehicles driving east at 10 m/s; odometry starts 30 m north of
// the fixes and turned by 0.2 rad, as a poor initial guess would.
GraphInputs Inputs() {
  GraphInputs in;
  for (int i = 0; i < 4; ++i) {
    // Fixes at t = 0, 1, 2 and 5 s (a 3 s gap before the last).
    const double t = i < 3 ? i : 5.0;
    in.vehicle_t_s.push_back(t);
    in.vehicle_distance_m.push_back(10.0 * t);
    in.vehicle_initial.push_back(Pose2(10.0 * t, 30.0, 0.2));
    // Fixes move 10 m east and 10 m north per second: course 45 deg.
    in.gnss.push_back(
        {i, Eigen::Vector2d(10.0 * t, 10.0 * t), GnssInformation(1.0, 4.0)});
  }
  for (int i = 0; i + 1 < 4; ++i) {
    in.odometry.push_back({i, i + 1, Pose2(10.0, 0.0, 0.0),
                           Eigen::Matrix3d::Identity(), 1.0, false});
  }
  return in;
}

GraphOptions Options(GraphModel model) {
  GraphOptions o;
  o.model = model;
  o.estimate_yaw_rate_bias = false;
  return o;
}

std::vector<const Edge*> EdgesOf(const PoseGraph& g, EdgeKind kind) {
  std::vector<const Edge*> out;
  for (const Edge& e : g.edges)
    if (e.kind == kind) out.push_back(&e);
  return out;
}

TEST(GnssEdgeOptionsTest, G2GnssNodeStartsOnItsVehicleOrAtTheReading) {
  const GraphInputs in = Inputs();
  GraphOptions o = Options(GraphModel::kG2);
  ASSERT_EQ(o.gnss_node_start, GraphOptions::GnssNodeStart::kVehicle);
  for (auto start : {GraphOptions::GnssNodeStart::kVehicle,
                     GraphOptions::GnssNodeStart::kReading}) {
    o.gnss_node_start = start;
    const PoseGraph g = BuildPoseGraph(in, o);
    int seen = 0;
    for (const Node& n : g.nodes) {
      if (n.kind != NodeKind::kGnss) continue;
      ASSERT_FALSE(n.fixed);
      const Pose2& v = in.vehicle_initial[n.vehicle];
      const Eigen::Vector2d& fix = in.gnss[n.vehicle].utm_m;
      const Eigen::Vector2d at = start == GraphOptions::GnssNodeStart::kVehicle
                                     ? v.Translation()
                                     : fix;
      EXPECT_DOUBLE_EQ(n.world_T_node.x_m, at.x()) << n.vehicle;
      EXPECT_DOUBLE_EQ(n.world_T_node.y_m, at.y()) << n.vehicle;
      // Either way the heading is the vehicle's: a fix has none.
      EXPECT_DOUBLE_EQ(n.world_T_node.yaw_rad, 0.2);
      ++seen;
    }
    EXPECT_EQ(seen, 4);
  }
  EXPECT_EQ(GnssNodeStartName(*ParseGnssNodeStart("reading")), "reading");
  EXPECT_EQ(GnssNodeStartName(*ParseGnssNodeStart("vehicle")), "vehicle");
  const auto bad = ParseGnssNodeStart("fix");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("vehicle|reading"), std::string::npos);
}

// The translation error a GNSS-carrying edge sees for a vehicle at `p`, in
// the edge's frame: R(z_yaw)^T (p - z) for G1 (from the origin); for G3 the
// same through the fixed GNSS node.
Eigen::Vector2d EdgeError(const PoseGraph& g, const Edge& e,
                          const Eigen::Vector2d& p) {
  const Pose2& from = g.nodes[e.from].world_T_node;
  const double yaw = from.yaw_rad + e.from_T_to.yaw_rad;
  const Eigen::Vector2d z =
      e.kind == EdgeKind::kIdentity
          ? from.Translation()
          : Eigen::Vector2d(e.from_T_to.x_m, e.from_T_to.y_m);
  const Eigen::Vector2d d = p - z;
  return Eigen::Vector2d(std::cos(yaw) * d.x() + std::sin(yaw) * d.y(),
                         -std::sin(yaw) * d.x() + std::cos(yaw) * d.y());
}

TEST(GnssEdgeOptionsTest, HeadingRowMeasuresTheCourseFromThePreviousFix) {
  const GraphInputs in = Inputs();
  const double kCourse = M_PI / 4;  // fixes move north-east
  for (GraphModel model : {GraphModel::kG1, GraphModel::kG3}) {
    GraphOptions o = Options(model);
    const EdgeKind kind =
        model == GraphModel::kG1 ? EdgeKind::kGnss : EdgeKind::kIdentity;
    // Off (default): no heading information anywhere, yaw 0.
    const PoseGraph off = BuildPoseGraph(in, o);
    const auto off_edges = EdgesOf(off, kind);
    ASSERT_EQ(off_edges.size(), 4u);
    for (const Edge* e : off_edges) EXPECT_EQ(e->information(2, 2), 0.0);

    o.gnss_heading_information = 400.0;  // 1/rad^2: 2.9 deg 1-sigma
    const PoseGraph on = BuildPoseGraph(in, o);
    const auto edges = EdgesOf(on, kind);
    ASSERT_EQ(edges.size(), 4u);
    // The first fix has no predecessor, the last one is 3 s after its.
    EXPECT_EQ(edges[0]->information(2, 2), 0.0);
    EXPECT_EQ(edges[3]->information(2, 2), 0.0);
    for (int k : {1, 2}) {
      const Edge& e = *edges[k];
      EXPECT_DOUBLE_EQ(e.information(2, 2), 400.0) << k;
      const double yaw = model == GraphModel::kG1
                             ? e.from_T_to.yaw_rad
                             : on.nodes[e.from].world_T_node.yaw_rad;
      EXPECT_NEAR(yaw, kCourse, 1e-12) << k;
      // The east/north information means the same in the turned frame:
      // the same cost for any position error.
      const Edge& plain = *off_edges[k];
      for (const Eigen::Vector2d& p :
           {Eigen::Vector2d(13.0, 7.0), Eigen::Vector2d(-4.0, 25.0)}) {
        const Eigen::Vector2d a = EdgeError(on, e, p);
        const Eigen::Vector2d b = EdgeError(off, plain, p);
        const double cost_on = a.dot(e.information.topLeftCorner<2, 2>() * a);
        const double cost_off =
            b.dot(plain.information.topLeftCorner<2, 2>() * b);
        EXPECT_NEAR(cost_on, cost_off, 1e-9 * cost_off) << k;
        EXPECT_GT(cost_off, 1.0);
      }
    }
  }
  // G2: the row is on the origin -> GNSS node edge; identity edges as ever.
  GraphOptions o = Options(GraphModel::kG2);
  o.gnss_heading_information = 400.0;
  const PoseGraph g2 = BuildPoseGraph(in, o);
  const auto gnss = EdgesOf(g2, EdgeKind::kGnss);
  ASSERT_EQ(gnss.size(), 4u);
  EXPECT_DOUBLE_EQ(gnss[1]->information(2, 2), 400.0);
  EXPECT_NEAR(gnss[1]->from_T_to.yaw_rad, kCourse, 1e-12);
  for (const Edge* e : EdgesOf(g2, EdgeKind::kIdentity))
    EXPECT_EQ(e->information, Eigen::Matrix3d::Identity() * 1e6);
}

TEST(GnssEdgeOptionsTest, HeadingInformationRange) {
  GraphOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.gnss_heading_information = -1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("gnss_heading_information"), std::string::npos) << error;
  o.gnss_heading_information = 2e6;
  EXPECT_FALSE(o.IsValid(&error));
  o.gnss_heading_information = 1e6;
  EXPECT_TRUE(o.IsValid(&error)) << error;
}

}  // namespace
}  // namespace pgloc
