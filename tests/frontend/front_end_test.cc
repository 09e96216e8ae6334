// The one front end (issue 17, item 3): fed from memory it gives the nodes,
// edges, fix-to-node map and gate decisions that the whole-drive builders
// (BuildOdometryChain, GateFixes) give; the online start and the
// start-heading check on hand-made fixes; one UTM zone choice with its
// fallbacks.
#include "frontend/front_end.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/angles.h"
#include "pipeline/pipeline.h"
#include "sim/simulator.h"

namespace pgloc {
namespace {

class Collect : public FrontEndSink {
 public:
  Status OnVehicle(int v, const OdometryNode& node,
                   const OdometryEdge* edge) override {
    EXPECT_EQ(v, static_cast<int>(nodes.size()));
    EXPECT_EQ(edge != nullptr, v > 0);
    if (edge != nullptr) edges.push_back(*edge);
    nodes.push_back(node);
    return Status::Ok();
  }
  Status OnFix(const FixRecord& fix) override {
    fixes.push_back(fix);
    return Status::Ok();
  }
  void OnRequest(int request, int vehicle) override {
    EXPECT_EQ(request, static_cast<int>(node_of_request.size()));
    node_of_request.push_back(vehicle);
  }
  std::vector<OdometryNode> nodes;
  std::vector<OdometryEdge> edges;
  std::vector<FixRecord> fixes;
  std::vector<int> node_of_request;
};

TEST(FrontEndTest, FedFromMemoryEqualsTheWholeDriveChainAndGate) {
  auto drive =
      SimulateDrive(ShortSuite().at(1), SimOptions(), SuiteDriveSeed(1, 1));
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  const RunOptions o;
  auto zone = DriveZone(*drive);
  ASSERT_TRUE(zone.ok());
  const UtmProjector utm(*zone);
  std::vector<FixRecord> fixes;
  std::vector<double> times;
  std::vector<int> request_of_fix;
  bool defaulted = false;
  for (const GnssFix& g : drive->gnss) {
    if (g.mode < 2) continue;
    FixRecord f;
    Status error;
    ASSERT_TRUE(MakeFixRecord(g, utm, o, "gnss.csv", &defaulted, &f, &error));
    request_of_fix.push_back(static_cast<int>(fixes.size()));
    fixes.push_back(f);
    times.push_back(f.t_s);
  }
  ASSERT_GT(fixes.size(), 100u);

  Collect sink;
  FrontEnd front(o, &sink);
  ASSERT_TRUE(FeedDrive(drive->can, times, fixes, request_of_fix, &front).ok());

  // The whole-drive builders.
  auto chain = BuildOdometryChain(drive->can, times, o.odometry);
  ASSERT_TRUE(chain.ok());
  ASSERT_EQ(sink.nodes.size(), chain->nodes.size());
  ASSERT_EQ(sink.edges.size(), chain->edges.size());
  for (size_t n = 0; n < chain->nodes.size(); ++n) {
    EXPECT_EQ(sink.nodes[n].t_s, chain->nodes[n].t_s);
    EXPECT_EQ(sink.nodes[n].world_T_vehicle.x_m,
              chain->nodes[n].world_T_vehicle.x_m);
    EXPECT_EQ(sink.nodes[n].world_T_vehicle.yaw_rad,
              chain->nodes[n].world_T_vehicle.yaw_rad);
  }
  EXPECT_EQ(sink.node_of_request, chain->node_of_request);
  EXPECT_EQ(front.odometry().distance_m(), chain->distance_m);
  std::vector<GateInput> gate_in(fixes.size());
  for (size_t i = 0; i < fixes.size(); ++i) {
    gate_in[i].t_s = fixes[i].t_s;
    gate_in[i].utm_m = fixes[i].utm_m;
    const int v = chain->node_of_request[i];
    if (v >= 0) gate_in[i].odometry = chain->nodes[v].world_T_vehicle;
  }
  const auto decisions = GateFixes(gate_in, o.gate);
  ASSERT_EQ(sink.fixes.size(), fixes.size());
  int accepted = 0, rejected = 0;
  for (size_t i = 0; i < fixes.size(); ++i) {
    EXPECT_EQ(sink.fixes[i].t_s, fixes[i].t_s);
    EXPECT_EQ(sink.fixes[i].vehicle, chain->node_of_request[i]);
    EXPECT_EQ(sink.fixes[i].gate.accepted, decisions[i].accepted) << i;
    EXPECT_EQ(sink.fixes[i].gate.reason, decisions[i].reason) << i;
    (decisions[i].accepted ? accepted : rejected) += 1;
  }
  // The gate did decide both ways on this drive.
  EXPECT_GT(accepted, 100);
  EXPECT_GT(rejected, 0);
  // The online start is an accepted fix's vehicle, at that fix.
  ASSERT_TRUE(front.online_start().found());
  bool at_a_fix = false;
  for (const FixRecord& f : sink.fixes) {
    if (f.vehicle == front.online_start().vehicle() && f.gate.accepted) {
      at_a_fix = f.utm_m.x() == front.online_start().pose().x_m &&
                 f.utm_m.y() == front.online_start().pose().y_m;
      break;
    }
  }
  EXPECT_TRUE(at_a_fix);
  EXPECT_TRUE(front.online_start().course_found());
}

// Odometry heading north, GNSS course east: the start heading is the
// odometry's turned by -90 deg.
TEST(OnlineStartTest, FirstFixWithAPartnerFarEnoughGivesTheStart) {
  RunOptions o;
  o.init_heading_distance_m = 20.0;
  OnlineStart start(o);
  start.Add({0.0, Eigen::Vector2d(100, 200), Pose2(0, 0, M_PI / 2)}, 3);
  // 10 m: too short to give a course.
  start.Add({5.0, Eigen::Vector2d(110, 200), Pose2(0, 10, M_PI / 2)}, 7);
  EXPECT_FALSE(start.found());
  EXPECT_FALSE(start.course_found());
  start.Add({10.0, Eigen::Vector2d(125, 200), Pose2(0, 25, M_PI / 2)}, 12);
  ASSERT_TRUE(start.found());
  EXPECT_EQ(start.vehicle(), 12);
  EXPECT_DOUBLE_EQ(start.pose().x_m, 125.0);
  EXPECT_DOUBLE_EQ(start.pose().y_m, 200.0);
  EXPECT_NEAR(start.pose().yaw_rad, 0.0, 1e-12);
  EXPECT_TRUE(start.course_found());
  // Later fixes change nothing.
  start.Add({11.0, Eigen::Vector2d(500, 200), Pose2(0, 400, 0.3)}, 13);
  EXPECT_EQ(start.vehicle(), 12);
}

// Fixes more than kCourseWindowS apart never pair; without
// init_heading_from_gnss the odometry's own heading is kept.
TEST(OnlineStartTest, NoPairAcrossTheCourseWindow) {
  RunOptions o;
  o.init_heading_from_gnss = false;
  OnlineStart start(o);
  start.Add({0.0, Eigen::Vector2d(0, 0), Pose2(0, 0, 0.2)}, 0);
  start.Add({kCourseWindowS + 1.0, Eigen::Vector2d(50, 0), Pose2(50, 0, 0.2)},
            5);
  EXPECT_FALSE(start.found());
  start.Add({kCourseWindowS + 3.0, Eigen::Vector2d(80, 0), Pose2(80, 0, 0.2)},
            6);
  ASSERT_TRUE(start.found());
  EXPECT_EQ(start.vehicle(), 6);
  EXPECT_DOUBLE_EQ(start.pose().yaw_rad, 0.2);
}

TEST(OnlineStartTest, CourseNotFoundWithinTheWindowOfTheFirstFix) {
  RunOptions o;
  OnlineStart start(o);
  start.Add({0.0, Eigen::Vector2d(0, 0), Pose2(0, 0, 0)}, 0);
  start.Add({kCourseWindowS + 1.0, Eigen::Vector2d(50, 0), Pose2(50, 0, 0)}, 5);
  start.Add({kCourseWindowS + 3.0, Eigen::Vector2d(80, 0), Pose2(80, 0, 0)}, 6);
  EXPECT_TRUE(start.found());
  // The first accepted fix had no partner within the window.
  EXPECT_FALSE(start.course_found());
}

TEST(ChooseDriveZoneTest, ForcedThenFixesThenTruth) {
  ZoneVote fixes, truth, none;
  fixes.Add(52.5, 13.4);  // Berlin, 33N
  fixes.Add(52.5, 13.4);
  fixes.Add(0.0, 0.0);     // a glitch, 31N
  truth.Add(35.1, 136.9);  // Nagoya, 53N
  auto z = ChooseDriveZone(std::string("53N"), fixes, truth, "d");
  ASSERT_TRUE(z.ok());
  EXPECT_EQ(z->ToString(), "53N");
  z = ChooseDriveZone(std::nullopt, fixes, truth, "d");
  ASSERT_TRUE(z.ok());
  EXPECT_EQ(z->ToString(), "33N");
  z = ChooseDriveZone(std::nullopt, none, truth, "d");
  ASSERT_TRUE(z.ok());
  EXPECT_EQ(z->ToString(), "53N");
  z = ChooseDriveZone(std::nullopt, none, none, "drives/x");
  ASSERT_FALSE(z.ok());
  EXPECT_EQ(z.status().code(), StatusCode::kDataError);
  EXPECT_EQ(z.status().message(),
            "drives/x: no GNSS fix and no truth: cannot place the drive");
  z = ChooseDriveZone(std::string("99Q"), fixes, truth, "d");
  EXPECT_EQ(z.status().code(), StatusCode::kInvalidArgument);
}

TEST(AppendOdometryItemsTest, BiasOnTheCanPartAndVoHeadingItem) {
  OdometryEdge e;
  e.from = 4;
  e.to = 5;
  e.from_T_to = Pose2(1.0, 0.0, 0.01);
  e.information = Eigen::Matrix3d::Identity();
  std::vector<GraphInputs::Odometry> items;
  AppendOdometryItems(e, 10.0, 10.5, &items);
  ASSERT_EQ(items.size(), 1u);
  EXPECT_DOUBLE_EQ(items[0].duration_s, 0.5);
  EXPECT_FALSE(items[0].bias_free);
  e.vo_fraction = 0.6;
  e.can_duration_s = 0.2;
  e.can_from_T_to = Pose2(1.1, 0.0, 0.02);
  e.can_information = 7.0 * Eigen::Matrix3d::Identity();
  items.clear();
  AppendOdometryItems(e, 10.0, 10.5, &items);
  ASSERT_EQ(items.size(), 2u);
  EXPECT_DOUBLE_EQ(items[0].duration_s, 0.2);
  EXPECT_DOUBLE_EQ(items[1].duration_s, 0.5);
  EXPECT_DOUBLE_EQ(items[1].from_T_to.yaw_rad, 0.02);
  EXPECT_DOUBLE_EQ(items[1].information(2, 2), 7.0);
  EXPECT_DOUBLE_EQ(items[1].information(0, 0), 1e-9);
  e.standstill = true;
  items.clear();
  AppendOdometryItems(e, 10.0, 10.5, &items);
  EXPECT_TRUE(items[0].bias_free);
}

}  // namespace
}  // namespace pgloc
