#include "odometry/odometry.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/angles.h"

namespace pgloc {
namespace {

std::vector<CanSample> Constant(double speed, double yaw_rate, double seconds,
                                double rate_hz = 25.0) {
  std::vector<CanSample> can;
  const int n = static_cast<int>(seconds * rate_hz);
  for (int i = 0; i <= n; ++i) can.push_back({i / rate_hz, speed, yaw_rate});
  return can;
}

TEST(OdometryTest, StraightLineMakesNodesEveryNodeDistance) {
  OdometryOptions o;
  o.drift_correlation_m = 0.0;  // the paper's independent-edge model
  auto chain = BuildOdometryChain(Constant(10.0, 0.0, 10.0), {}, o);
  ASSERT_TRUE(chain.ok()) << chain.status().message();
  EXPECT_NEAR(chain->distance_m, 100.0, 1e-9);
  // 100 m / 1.5 m -> 66 threshold nodes + the start node.
  EXPECT_EQ(chain->nodes.size(), 68u);  // + the closing node at 100 m
  for (size_t k = 0; k + 1 < chain->edges.size(); ++k) {
    const auto& e = chain->edges[k];
    EXPECT_NEAR(e.from_T_to.x_m, 1.5, 1e-6);
    EXPECT_NEAR(e.from_T_to.y_m, 0.0, 1e-12);
    // Paper drift model: sigma = 1.1 % of 1.5 m.
    EXPECT_NEAR(e.information(0, 0), 1.0 / std::pow(0.011 * 1.5, 2), 1e-3);
  }
  EXPECT_NEAR(chain->nodes[66].world_T_vehicle.x_m, 99.0, 1e-6);
  EXPECT_NEAR(chain->nodes.back().world_T_vehicle.x_m, 100.0, 1e-6);
}

TEST(OdometryTest, CircleClosesAndHeadingThresholdTriggers) {
  // 2 m/s on a circle of radius 4 m (0.5 rad/s): 5 deg is 0.35 m of travel,
  // so the heading threshold makes the nodes, not the distance.
  OdometryOptions o;
  const double period = 2.0 * kPi / 0.5;
  auto chain = BuildOdometryChain(Constant(2.0, 0.5, period, 100.0), {}, o);
  ASSERT_TRUE(chain.ok());
  const Pose2& end = chain->nodes.back().world_T_vehicle;
  EXPECT_NEAR(end.x_m, 0.0, 0.05);
  EXPECT_NEAR(end.y_m, 0.0, 0.05);
  EXPECT_NEAR(chain->nodes.size(), 74u, 2u);  // 360 / 5 + start + end
}

TEST(OdometryTest, RequestedTimesGetNodesAtExactlyThatTime) {
  OdometryOptions o;
  auto chain = BuildOdometryChain(Constant(1.0, 0.0, 5.0), {-1.0, 0.0, 1.02, 2.5, 9.0}, o);
  ASSERT_TRUE(chain.ok());
  ASSERT_EQ(chain->node_of_request.size(), 5u);
  EXPECT_EQ(chain->node_of_request[0], -1);  // before the CAN log
  EXPECT_EQ(chain->node_of_request[1], 0);
  EXPECT_EQ(chain->node_of_request[4], -1);  // after it
  const auto& n = chain->nodes[chain->node_of_request[2]];
  EXPECT_DOUBLE_EQ(n.t_s, 1.02);
  EXPECT_NEAR(n.world_T_vehicle.x_m, 1.02, 1e-9);
  EXPECT_NEAR(chain->nodes[chain->node_of_request[3]].world_T_vehicle.x_m, 2.5, 1e-9);
}

TEST(OdometryTest, StandstillEdgesAreIdentityWithHighInformation) {
  // Parked with a yaw-rate bias: the bias must not turn the car.
  OdometryOptions o;
  auto chain = BuildOdometryChain(Constant(0.0, 0.002, 10.0), {1, 2, 3, 4, 5}, o);
  ASSERT_TRUE(chain.ok());
  EXPECT_EQ(chain->standstill_edges, 6);  // 5 requested + the closing node
  for (const auto& e : chain->edges) {
    EXPECT_TRUE(e.standstill);
    EXPECT_EQ(e.from_T_to.yaw_rad, 0.0);
    EXPECT_EQ(e.information(2, 2), 1e5);
  }
  EXPECT_EQ(chain->nodes.back().world_T_vehicle.yaw_rad, 0.0);
}

TEST(OdometryTest, CanGapIsNotBridged) {
  std::vector<CanSample> can = Constant(10.0, 0.0, 2.0);
  for (auto s : Constant(10.0, 0.0, 2.0)) {
    s.t_s += 10.0;  // 8 s gap
    can.push_back(s);
  }
  OdometryOptions o;
  auto chain = BuildOdometryChain(can, {5.0, 11.0}, o);
  ASSERT_TRUE(chain.ok());
  EXPECT_EQ(chain->gap_edges, 1);
  EXPECT_EQ(chain->node_of_request[0], -1);  // inside the gap
  EXPECT_GE(chain->node_of_request[1], 0);
  EXPECT_NEAR(chain->distance_m, 40.0, 1e-6);
}

TEST(OdometryTest, CorrelatedDriftScalesVariance) {
  OdometryOptions o;
  o.drift_correlation_m = 100.0;
  const Eigen::Matrix3d info = OdometryInformation(1.5, 0.0, 0.1, o);
  EXPECT_NEAR(info(0, 0), 1.0 / (0.011 * 0.011 * 1.5 * 100.0), 1e-6);
  // Over 100 m of 1.5 m edges the summed variance is (1.1 % of 100 m)^2.
  EXPECT_NEAR(100.0 / 1.5 / info(0, 0), std::pow(0.011 * 100.0, 2), 1e-9);
}

TEST(OdometryTest, RejectsTooFewSamples) {
  EXPECT_FALSE(BuildOdometryChain({{0, 1, 0}}, {}, OdometryOptions()).ok());
}

}  // namespace
}  // namespace pgloc
