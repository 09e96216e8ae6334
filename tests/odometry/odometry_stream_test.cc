// OdometryStream (the streamed front end) against BuildOdometryChain: the
// same nodes, edges and request nodes, bit for bit, on CAN logs with
// standstills, turns, gaps and requests before, at, between and after the
// samples.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "odometry/odometry.h"

namespace pgloc {
namespace {

struct Log {
  std::vector<CanSample> can;
  std::vector<double> requests;
};

Log RandomLog(unsigned seed, int n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Log log;
  double t = 10.0;
  for (int i = 0; i < n; ++i) {
    CanSample s;
    s.t_s = t;
    const bool stand = (i / 200) % 4 == 3;
    s.speed_mps = stand ? 0.0 : 5.0 + 20.0 * u(rng);
    s.yaw_rate_radps = (u(rng) - 0.5) * (i % 50 < 10 ? 0.8 : 0.05);
    log.can.push_back(s);
    // 25 Hz, with a 3 s gap now and then and equal timestamps.
    t += i % 997 == 500 ? 3.0 : (i % 313 == 7 ? 0.0 : 0.04);
  }
  // Requests at 1 Hz from before the first sample to after the last, some
  // exactly on samples.
  for (double r = 8.0; r < t + 3.0; r += 1.0) log.requests.push_back(r);
  log.requests.push_back(log.can.front().t_s);
  log.requests.push_back(log.can[777].t_s);
  log.requests.push_back(log.can.back().t_s);
  std::sort(log.requests.begin(), log.requests.end());
  return log;
}

void ExpectSamePose(const Pose2& a, const Pose2& b) {
  EXPECT_EQ(a.x_m, b.x_m);
  EXPECT_EQ(a.y_m, b.y_m);
  EXPECT_EQ(a.yaw_rad, b.yaw_rad);
}

TEST(OdometryStreamTest, SameChainAsBuildOdometryChain) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const Log log = RandomLog(seed, 5000);
    OdometryOptions o;
    auto chain = BuildOdometryChain(log.can, log.requests, o);
    ASSERT_TRUE(chain.ok());
    OdometryStream s(o);
    std::vector<OdometryNode> nodes;
    std::vector<OdometryEdge> edges;
    std::vector<int> node_of_request(log.requests.size(), -2);
    std::vector<OdometryStream::Event> events;
    auto drain = [&] {
      s.TakeEvents(&events);
      for (const auto& e : events) {
        if (e.kind == OdometryStream::Event::Kind::kNode) {
          EXPECT_EQ(e.node, static_cast<int>(nodes.size()));
          nodes.push_back(e.value);
          if (e.node > 0) edges.push_back(e.edge);
        } else {
          // Resolved to the newest node, or outside the coverage.
          EXPECT_TRUE(e.node == -1 ||
                      e.node == static_cast<int>(nodes.size()) - 1);
          node_of_request[e.request] = e.node;
        }
      }
    };
    size_t r = 0;
    for (const CanSample& c : log.can) {
      while (r < log.requests.size() && log.requests[r] <= c.t_s)
        s.AddRequest(log.requests[r++]);
      ASSERT_TRUE(s.AddSample(c).ok());
      drain();
    }
    while (r < log.requests.size()) s.AddRequest(log.requests[r++]);
    ASSERT_TRUE(s.Finish().ok());
    drain();
    ASSERT_EQ(nodes.size(), chain->nodes.size());
    ASSERT_EQ(edges.size(), chain->edges.size());
    for (size_t k = 0; k < nodes.size(); ++k) {
      EXPECT_EQ(nodes[k].t_s, chain->nodes[k].t_s);
      EXPECT_EQ(nodes[k].distance_m, chain->nodes[k].distance_m);
      ExpectSamePose(nodes[k].world_T_vehicle, chain->nodes[k].world_T_vehicle);
    }
    for (size_t k = 0; k < edges.size(); ++k) {
      EXPECT_EQ(edges[k].from, chain->edges[k].from);
      EXPECT_EQ(edges[k].to, chain->edges[k].to);
      ExpectSamePose(edges[k].from_T_to, chain->edges[k].from_T_to);
      EXPECT_TRUE(edges[k].information == chain->edges[k].information) << k;
      EXPECT_EQ(edges[k].standstill, chain->edges[k].standstill);
      EXPECT_EQ(edges[k].across_gap, chain->edges[k].across_gap);
    }
    EXPECT_EQ(node_of_request, chain->node_of_request);
    EXPECT_EQ(s.standstill_edges(), chain->standstill_edges);
    EXPECT_EQ(s.gap_edges(), chain->gap_edges);
    EXPECT_EQ(s.distance_m(), chain->distance_m);
    EXPECT_GT(chain->standstill_edges, 0);
    EXPECT_GT(chain->gap_edges, 0);
  }
}

TEST(OdometryStreamTest, ErrorsAsBuildOdometryChain) {
  OdometryStream one((OdometryOptions()));
  ASSERT_TRUE(one.AddSample({0.0, 1.0, 0.0}).ok());
  EXPECT_FALSE(one.Finish().ok());  // fewer than 2 samples
  OdometryStream back((OdometryOptions()));
  ASSERT_TRUE(back.AddSample({1.0, 1.0, 0.0}).ok());
  EXPECT_FALSE(back.AddSample({0.5, 1.0, 0.0}).ok());  // time backwards
  OdometryOptions bad;
  bad.node_distance_m = 0.0;
  OdometryStream invalid(bad);
  EXPECT_FALSE(invalid.AddSample({0.0, 1.0, 0.0}).ok());
}

}  // namespace
}  // namespace pgloc
