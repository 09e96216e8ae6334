// PoseGraphBuilder: BuildPoseGraph is the builder fed in batch order; fed
// interleaved (as the streamed front end feeds it) with vehicles dropped as
// it goes, it assembles the same nodes and edges under other ids.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <tuple>

#include "graph/pose_graph.h"

namespace pgloc {
namespace {

GraphInputs Inputs(unsigned seed, int n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  GraphInputs in;
  double t = 0.0, d = 0.0;
  for (int i = 0; i < n; ++i) {
    in.vehicle_t_s.push_back(t);
    in.vehicle_distance_m.push_back(d);
    in.vehicle_initial.push_back(Pose2(d, u(rng), 0.1 * u(rng)));
    if (u(rng) < 0.7) {
      in.gnss.push_back(
          {i, Eigen::Vector2d(d, u(rng)), GnssInformation(1.0 + u(rng), 2.0)});
    }
    if (i + 1 < n) {
      const double step = u(rng) < 0.1 ? 0.0 : 1.5;
      in.odometry.push_back({i, i + 1, Pose2(step, 0.0, 0.01 * u(rng)),
                             Eigen::Matrix3d::Identity() * (1.0 + u(rng)),
                             0.3 + u(rng), step == 0.0});
      d += step;
      t += 0.3 + 2.0 * u(rng);
    }
  }
  return in;
}

// A node as its identity (kind, vehicle, time) and values.
using NodeKey =
    std::tuple<int, int, double, double, double, double, bool, double, double>;
NodeKey Key(const Node& n) {
  return {static_cast<int>(n.kind),
          n.vehicle,
          n.t_s,
          n.world_T_node.x_m,
          n.world_T_node.y_m,
          n.world_T_node.yaw_rad,
          n.fixed,
          n.distance_m,
          n.value};
}

// Edges in a canonical form over node keys, sorted.
std::vector<std::string> CanonicalEdges(const std::vector<Edge>& edges,
                                        const std::map<int, NodeKey>& node_of) {
  std::vector<std::string> out;
  for (const Edge& e : edges) {
    char buf[512];
    auto k = [&](int id) {
      if (id < 0) return std::string("-");
      const NodeKey& n = node_of.at(id);
      return std::to_string(std::get<0>(n)) + ":" +
             std::to_string(std::get<1>(n)) + ":" +
             std::to_string(std::get<2>(n));
    };
    std::snprintf(
        buf, sizeof(buf),
        "%d %s %s %s %.17g %.17g %.17g %.17g %.17g %.17g %d %.17g %.17g",
        static_cast<int>(e.kind), k(e.from).c_str(), k(e.to).c_str(),
        k(e.bias).c_str(), e.from_T_to.x_m, e.from_T_to.y_m,
        e.from_T_to.yaw_rad, e.information(0, 0), e.information(1, 1),
        e.information(2, 2), static_cast<int>(e.loss), e.loss_scale,
        e.duration_s);
    out.push_back(buf);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(PoseGraphBuilderTest, InterleavedFeedAssemblesTheSameGraph) {
  for (GraphModel model : {GraphModel::kG1, GraphModel::kG2, GraphModel::kG3}) {
    SCOPED_TRACE(GraphModelName(model));
    const GraphInputs in = Inputs(11, 400);
    GraphOptions go;
    go.model = model;
    go.bias_segment_s = 30.0;
    const PoseGraph batch = BuildPoseGraph(in, go);

    PoseGraphBuilder b(go);
    std::map<int, NodeKey> streamed_nodes;
    std::vector<Edge> streamed_edges;
    int expected_first = 0;
    auto take = [&] {
      int first = -1;
      const PoseGraph g = b.TakeNew(&first);
      EXPECT_EQ(first, expected_first);  // ids are stable, never reused
      expected_first += static_cast<int>(g.nodes.size());
      for (size_t k = 0; k < g.nodes.size(); ++k)
        streamed_nodes[first + static_cast<int>(k)] = Key(g.nodes[k]);
      for (const Edge& e : g.edges) streamed_edges.push_back(e);
    };
    size_t next_gnss = 0;
    const int n = static_cast<int>(in.vehicle_initial.size());
    for (int v = 0; v < n; ++v) {
      EXPECT_EQ(b.AddVehicle(in.vehicle_t_s[v], in.vehicle_distance_m[v],
                             in.vehicle_initial[v]),
                v);
      if (v > 0) {
        b.AddOdometry(in.odometry[v - 1]);
        while (next_gnss < in.gnss.size() &&
               in.gnss[next_gnss].vehicle == v - 1)
          b.AddGnss(in.gnss[next_gnss++]);
        b.ForgetVehiclesBefore(v);  // only v is referred to from here on
      }
      take();
    }
    while (next_gnss < in.gnss.size()) b.AddGnss(in.gnss[next_gnss++]);
    take();
    EXPECT_EQ(b.num_nodes(), static_cast<int>(batch.nodes.size()));
    EXPECT_EQ(b.num_edges(), static_cast<int>(batch.edges.size()));

    std::map<int, NodeKey> batch_nodes;
    for (size_t id = 0; id < batch.nodes.size(); ++id)
      batch_nodes[static_cast<int>(id)] = Key(batch.nodes[id]);
    std::vector<NodeKey> a, c;
    for (const auto& [id, k] : batch_nodes) a.push_back(k);
    for (const auto& [id, k] : streamed_nodes) c.push_back(k);
    std::sort(a.begin(), a.end());
    std::sort(c.begin(), c.end());
    EXPECT_TRUE(a == c);
    EXPECT_EQ(CanonicalEdges(batch.edges, batch_nodes),
              CanonicalEdges(streamed_edges, streamed_nodes));
  }
}

TEST(PoseGraphBuilderTest, BatchOrderIsBuildPoseGraphWithVehicleIdsOneToN) {
  const GraphInputs in = Inputs(5, 50);
  GraphOptions go;
  const PoseGraph g = BuildPoseGraph(in, go);
  ASSERT_EQ(g.vehicle_nodes.size(), in.vehicle_initial.size());
  for (size_t i = 0; i < g.vehicle_nodes.size(); ++i)
    EXPECT_EQ(g.vehicle_nodes[i], static_cast<int>(i) + 1);
  EXPECT_EQ(g.nodes[0].kind, NodeKind::kOrigin);
  EXPECT_TRUE(g.nodes[0].fixed);
}

}  // namespace
}  // namespace pgloc
