#include "io/export/g2o_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "common/angles.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

Eigen::Matrix3d Info(double xx, double xy, double xt, double yy, double yt,
                     double tt) {
  Eigen::Matrix3d m;
  m << xx, xy, xt, xy, yy, yt, xt, yt, tt;
  return m;
}

Eigen::Matrix3d GnssInfo(double epx, double epy) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  m(0, 0) = 1.0 / ((epx / 2) * (epx / 2));
  m(1, 1) = 1.0 / ((epy / 2) * (epy / 2));
  return m;
}

// A graph with every structure the graph models build (section 4): the
// fixed origin, vehicle nodes with odometry edges that turn (non-zero
// measured heading, full information), a G1 GNSS edge from the origin, a G2
// GNSS node with its identity edge, a G3 fixed GNSS node, a yaw-rate bias
// state with prior and random walk, robust losses. UTM-sized coordinates.
PoseGraph MixedGraph() {
  PoseGraph g;
  Node origin;
  origin.kind = NodeKind::kOrigin;
  origin.fixed = true;
  g.nodes.push_back(origin);
  const double x0 = 489136.123456789, y0 = 3891234.987654321;
  for (int i = 0; i < 5; ++i) {
    Node n;
    n.kind = NodeKind::kVehicle;
    n.world_T_node = Pose2(x0 + 1.5 * i, y0 + 0.1 * i * i, 0.3 + 0.05 * i);
    n.t_s = 553950.0 + 0.1 * i;
    n.distance_m = 1.5 * i;
    n.vehicle = i;
    g.vehicle_nodes.push_back(static_cast<int>(g.nodes.size()));
    g.nodes.push_back(n);
  }
  for (int i = 1; i < 5; ++i) {
    Edge e;
    e.kind = EdgeKind::kOdometry;
    e.from = i;
    e.to = i + 1;
    e.from_T_to = Pose2(1.5, 0.02 * i, 0.05 + 0.01 * i);
    e.information = Info(4000.0 + i, 120.0, -35.0, 9000.0, 250.5, 1.2e5);
    g.edges.push_back(e);
  }
  // G1: GNSS edge from the origin, Huber.
  Edge g1;
  g1.kind = EdgeKind::kGnss;
  g1.from = 0;
  g1.to = 2;
  g1.from_T_to = Pose2(x0 + 1.7, y0 - 0.4, 0.0);
  g1.information = GnssInfo(4.0832, 4.9444);
  g1.loss = LossKind::kHuber;
  g1.loss_scale = 3.0;
  g.edges.push_back(g1);
  // G2: optimised GNSS node + strong identity edge.
  Node gnss2;
  gnss2.kind = NodeKind::kGnss;
  gnss2.world_T_node = g.nodes[3].world_T_node;
  gnss2.t_s = g.nodes[3].t_s;
  gnss2.vehicle = 2;
  const int id2 = static_cast<int>(g.nodes.size());
  g.nodes.push_back(gnss2);
  Edge g2;
  g2.kind = EdgeKind::kGnss;
  g2.from = 0;
  g2.to = id2;
  g2.from_T_to = Pose2(x0 + 3.2, y0 + 0.9, 0.0);
  g2.information = GnssInfo(3.0, 7.0);
  g.edges.push_back(g2);
  Edge ident;
  ident.kind = EdgeKind::kIdentity;
  ident.from = id2;
  ident.to = 3;
  ident.information = Eigen::Matrix3d::Identity() * 1e6;
  g.edges.push_back(ident);
  // G3: fixed GNSS node at the reading; the identity edge carries the GNSS
  // information, Cauchy.
  Node gnss3;
  gnss3.kind = NodeKind::kGnss;
  gnss3.world_T_node = Pose2(x0 + 6.4, y0 + 1.3, 0.0);
  gnss3.fixed = true;
  gnss3.vehicle = 4;
  const int id3 = static_cast<int>(g.nodes.size());
  g.nodes.push_back(gnss3);
  Edge g3;
  g3.kind = EdgeKind::kIdentity;
  g3.from = id3;
  g3.to = 5;
  g3.information = GnssInfo(2.5, 3.5);
  g3.loss = LossKind::kCauchy;
  g3.loss_scale = 2.0;
  g.edges.push_back(g3);
  // Yaw-rate bias state.
  Node bias;
  bias.kind = NodeKind::kBias;
  bias.value = 1.25e-3;
  bias.t_s = 553950.0;
  bias.vehicle = 0;
  const int idb = static_cast<int>(g.nodes.size());
  g.nodes.push_back(bias);
  Edge prior;
  prior.kind = EdgeKind::kBiasPrior;
  prior.from = 0;
  prior.to = idb;
  prior.information = Eigen::Matrix3d::Zero();
  prior.information(0, 0) = 1.0 / (0.01 * 0.01);
  g.edges.push_back(prior);
  g.edges[0].bias = idb;
  g.edges[0].duration_s = 0.1;
  return g;
}

// pgloc's residual (solve/relative_pose_error.h), no loss: the cost
// sum e^T Omega e over edges with a free end, SE(2) nodes only.
double PglocCost(const PoseGraph& g) {
  double cost = 0;
  for (const Edge& e : g.edges) {
    const Node& a = g.nodes[static_cast<size_t>(e.from)];
    const Node& b = g.nodes[static_cast<size_t>(e.to)];
    if (a.kind == NodeKind::kBias || b.kind == NodeKind::kBias) continue;
    if (a.fixed && b.fixed) continue;
    const Pose2& xi = a.world_T_node;
    const Pose2& xj = b.world_T_node;
    const Pose2& z = e.from_T_to;
    const double ci = std::cos(xi.yaw_rad), si = std::sin(xi.yaw_rad);
    const double dx = xj.x_m - xi.x_m, dy = xj.y_m - xi.y_m;
    const double lx = ci * dx + si * dy - z.x_m,
                 ly = -si * dx + ci * dy - z.y_m;
    const double cz = std::cos(z.yaw_rad), sz = std::sin(z.yaw_rad);
    Eigen::Vector3d r(cz * lx + sz * ly, -sz * lx + cz * ly,
                      WrapAngle(xj.yaw_rad - xi.yaw_rad - z.yaw_rad));
    cost += r.dot(e.information * r);
  }
  return cost;
}

// Ceres' examples/slam/pose_graph_2d: read exactly as its read_g2o.h and
// types.h do (operator>> on the stream, VERTEX_SE2 / EDGE_SE2 only, anything
// else fails), residual as pose_graph_2d_error_term.h:
// [R(yaw_a)^T (p_b - p_a) - p_ab; Normalize(yaw_b - yaw_a - yaw_ab)], cost
// r^T Omega r (with a proper square root of Omega).
struct CeresPose {
  double x, y, yaw;
};
struct CeresConstraint {
  int a, b;
  double x, y, yaw;
  Eigen::Matrix3d info;
};
bool CeresRead(const std::string& text, std::map<int, CeresPose>* poses,
               std::vector<CeresConstraint>* constraints) {
  std::istringstream in(text);
  std::string type;
  while (in.good()) {
    in >> type;
    if (type == "VERTEX_SE2") {
      int id;
      CeresPose p;
      in >> id >> p.x >> p.y >> p.yaw;
      if (poses->count(id)) return false;
      (*poses)[id] = p;
    } else if (type == "EDGE_SE2") {
      CeresConstraint c;
      in >> c.a >> c.b >> c.x >> c.y >> c.yaw >> c.info(0, 0) >> c.info(0, 1) >>
          c.info(0, 2) >> c.info(1, 1) >> c.info(1, 2) >> c.info(2, 2);
      c.info(1, 0) = c.info(0, 1);
      c.info(2, 0) = c.info(0, 2);
      c.info(2, 1) = c.info(1, 2);
      constraints->push_back(c);
    } else {
      return false;
    }
    in >> std::ws;
  }
  return !in.bad();
}
double CeresCost(const std::map<int, CeresPose>& poses,
                 const std::vector<CeresConstraint>& constraints) {
  double cost = 0;
  for (const CeresConstraint& c : constraints) {
    const CeresPose& a = poses.at(c.a);
    const CeresPose& b = poses.at(c.b);
    const double ca = std::cos(a.yaw), sa = std::sin(a.yaw);
    const double dx = b.x - a.x, dy = b.y - a.y;
    Eigen::Vector3d r(ca * dx + sa * dy - c.x, -sa * dx + ca * dy - c.y,
                      WrapAngle(b.yaw - a.yaw - c.yaw));
    cost += r.dot(c.info * r);
  }
  return cost;
}

class G2oTest : public testutil::TempDirTest {
 protected:
  std::string Write(const std::string& contents) {
    return TempDirTest::Write("graph.g2o", contents);
  }
  void ExpectError(const std::string& contents, const std::string& what) {
    StatusOr<PoseGraph> g = ReadG2o(Write(contents));
    ASSERT_FALSE(g.ok()) << "accepted: " << contents;
    EXPECT_NE(g.status().message().find(what), std::string::npos)
        << "message: " << g.status().message() << "\nexpected: " << what;
  }
};

void ExpectSameGraph(const PoseGraph& a, const PoseGraph& b) {
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (size_t i = 0; i < a.nodes.size(); ++i) {
    SCOPED_TRACE("node " + std::to_string(i));
    const Node& x = a.nodes[i];
    const Node& y = b.nodes[i];
    EXPECT_EQ(x.kind, y.kind);
    EXPECT_EQ(x.world_T_node.x_m, y.world_T_node.x_m);  // exact
    EXPECT_EQ(x.world_T_node.y_m, y.world_T_node.y_m);
    EXPECT_EQ(x.world_T_node.yaw_rad, y.world_T_node.yaw_rad);
    EXPECT_EQ(x.fixed, y.fixed);
    EXPECT_EQ(x.t_s, y.t_s);
    EXPECT_EQ(x.distance_m, y.distance_m);
    EXPECT_EQ(x.vehicle, y.vehicle);
    EXPECT_EQ(x.value, y.value);
  }
  ASSERT_EQ(a.edges.size(), b.edges.size());
  for (size_t i = 0; i < a.edges.size(); ++i) {
    SCOPED_TRACE("edge " + std::to_string(i));
    const Edge& x = a.edges[i];
    const Edge& y = b.edges[i];
    EXPECT_EQ(x.kind, y.kind);
    EXPECT_EQ(x.from, y.from);
    EXPECT_EQ(x.to, y.to);
    EXPECT_EQ(x.from_T_to.x_m, y.from_T_to.x_m);
    EXPECT_EQ(x.from_T_to.y_m, y.from_T_to.y_m);
    EXPECT_EQ(x.from_T_to.yaw_rad, y.from_T_to.yaw_rad);
    EXPECT_TRUE(x.information == y.information) << x.information << "\nvs\n"
                                                << y.information;
    EXPECT_EQ(x.loss, y.loss);
    EXPECT_EQ(x.loss_scale, y.loss_scale);
    EXPECT_EQ(x.bias, y.bias);
    EXPECT_EQ(x.duration_s, y.duration_s);
  }
  EXPECT_EQ(a.vehicle_nodes, b.vehicle_nodes);
}

TEST_F(G2oTest, RoundTripIsExact) {
  const PoseGraph g = MixedGraph();
  const std::string text = WriteG2o(g);
  std::vector<std::string> notes;
  StatusOr<PoseGraph> back = ReadG2o(Write(text), &notes);
  ASSERT_TRUE(back.ok()) << back.status().message();
  ExpectSameGraph(g, *back);
  EXPECT_EQ(PglocCost(g), PglocCost(*back));
  // Writing the re-read graph gives the same text.
  EXPECT_EQ(WriteG2o(*back), text);
}

TEST_F(G2oTest, NativeFileUsesG2oTags) {
  const std::string text = WriteG2o(MixedGraph());
  std::map<std::string, int> tags;
  std::istringstream in(text);
  std::string line;
  bool fix_after_vertices = true, seen_fix = false;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string tag;
    words >> tag;
    ++tags[tag];
    if (tag == "FIX") {
      seen_fix = true;
      EXPECT_EQ(line, "FIX 0 7");  // origin and the G3 GNSS node
    }
    if (tag == "VERTEX_SE2" && seen_fix) fix_after_vertices = false;
  }
  EXPECT_TRUE(fix_after_vertices);          // g2o needs the vertex before FIX
  EXPECT_EQ(tags["VERTEX_SE2"], 8);         // all but the bias state
  EXPECT_EQ(tags["EDGE_SE2"], 6);           // 4 odometry, 2 identity
  EXPECT_EQ(tags["EDGE_PRIOR_SE2_XY"], 2);  // G1 and G2 GNSS edges
  EXPECT_EQ(tags["#PGLOC"], 2);             // bias vertex and its prior
  EXPECT_EQ(tags["FIX"], 1);
  // The G1 GNSS edge: x y and the 2x2 upper triangle of its information.
  EXPECT_NE(text.find("EDGE_PRIOR_SE2_XY 2 489137.823456789 3891234.587654321 "
                      "0.23991570935820208 0 0.1636186465333355\n"),
            std::string::npos)
      << text;
  // An odometry edge: 3 measurement values and 6 information values.
  EXPECT_NE(text.find("EDGE_SE2 1 2 1.5 0.02 0.060000000000000005 4001 120 "
                      "-35 9000 250.5 120000\n"),
            std::string::npos)
      << text;
}

TEST_F(G2oTest, CeresCompatibleFileHasTheSameCost) {
  PoseGraph g = MixedGraph();
  // Move the free nodes away from the measurements so every residual is
  // non-zero, then compare the two costs at several states.
  for (int trial = 0; trial < 5; ++trial) {
    for (size_t i = 1; i < g.nodes.size(); ++i) {
      Node& n = g.nodes[i];
      if (n.fixed || n.kind == NodeKind::kBias) continue;
      n.world_T_node.x_m += 0.3 * std::sin(1.7 * i + trial);
      n.world_T_node.y_m += 0.2 * std::cos(2.3 * i - trial);
      n.world_T_node.yaw_rad += 0.05 * std::sin(0.9 * i * trial);
    }
    const std::string text = WriteG2o(g, /*ceres_compatible=*/true);
    EXPECT_EQ(text.find('#'), std::string::npos);
    EXPECT_EQ(text.find("FIX"), std::string::npos);
    std::map<int, CeresPose> poses;
    std::vector<CeresConstraint> constraints;
    ASSERT_TRUE(CeresRead(text, &poses, &constraints)) << text;
    // Ceres fixes the lowest id: vertex 0, the origin. The fixed G3 node and
    // the bias state are not in the file.
    EXPECT_EQ(poses.begin()->first, 0);
    EXPECT_EQ(poses.size(), 7u);
    EXPECT_EQ(poses.count(7), 0u);
    EXPECT_EQ(constraints.size(), 8u);
    const double ours = PglocCost(g);
    const double ceres = CeresCost(poses, constraints);
    EXPECT_GT(ours, 1.0);
    EXPECT_NEAR(ceres, ours, 1e-9 * ours) << "trial " << trial;
  }
}

TEST_F(G2oTest, CeresFileReadBackByPgloc) {
  const PoseGraph g = MixedGraph();
  std::vector<std::string> notes;
  StatusOr<PoseGraph> back =
      ReadG2o(Write(WriteG2o(g, /*ceres_compatible=*/true)), &notes);
  ASSERT_TRUE(back.ok()) << back.status().message();
  // Vertex 0 is fixed as the gauge (no FIX line) and is the origin.
  EXPECT_EQ(back->nodes.size(), 7u);
  EXPECT_EQ(back->nodes[0].kind, NodeKind::kOrigin);
  EXPECT_TRUE(back->nodes[0].fixed);
  EXPECT_EQ(back->edges.size(), 8u);
  std::string all;
  for (const std::string& n : notes) all += n + "\n";
  EXPECT_NE(all.find("no FIX line and no prior: vertex 0 fixed"),
            std::string::npos)
      << all;
}

TEST_F(G2oTest, ForeignFiles) {
  // Ceres-style ids that do not start at 0 and a first pose not at the
  // origin: a fixed origin is inserted; the lowest vertex is the gauge.
  std::vector<std::string> notes;
  StatusOr<PoseGraph> g =
      ReadG2o(Write("VERTEX_SE2 7 1 2 0.5\nVERTEX_SE2 5 0 0 0.1\n"
                    "VERTEX_SE2 9 3 4 -0.2\n"
                    "EDGE_SE2 5 7 1 2 0.4 10 0 0 10 0 100\n"
                    "EDGE_SE2 7 9 2 2 -0.7 10 1 0 10 0 100\n"),
              &notes);
  ASSERT_TRUE(g.ok()) << g.status().message();
  ASSERT_EQ(g->nodes.size(), 4u);
  EXPECT_EQ(g->nodes[0].kind, NodeKind::kOrigin);
  EXPECT_TRUE(g->nodes[0].fixed);
  EXPECT_TRUE(g->nodes[1].fixed);  // vertex 5, the gauge
  EXPECT_DOUBLE_EQ(g->nodes[1].world_T_node.yaw_rad, 0.1);
  EXPECT_DOUBLE_EQ(g->nodes[2].world_T_node.x_m, 1.0);  // vertex 7
  EXPECT_FALSE(g->nodes[3].fixed);
  EXPECT_EQ(g->edges[0].from, 1);
  EXPECT_EQ(g->edges[0].to, 2);
  EXPECT_EQ(g->edges[1].kind, EdgeKind::kOdometry);
  EXPECT_EQ(g->edges[1].information(0, 1), 1.0);
  EXPECT_EQ(g->edges[1].information(1, 0), 1.0);
  EXPECT_EQ(g->vehicle_nodes, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(notes.size(), 3u);

  // Unary priors of both kinds, comments, blank lines, CRLF, tabs.
  g =
      ReadG2o(Write("# a comment\r\n\r\nVERTEX_SE2\t0 10 20 0\r\n"
                    "VERTEX_SE2 1 11 20 0\r\n"
                    "EDGE_PRIOR_SE2_XY 0 10.5 19.5 4 0.5 9\r\n"
                    "EDGE_PRIOR_SE2 1 11 20 0.1 1 0 0 1 0 50\r\n"
                    "EDGE_SE2 0 1 1 0 0 100 0 0 100 0 1000\r\n"));
  ASSERT_TRUE(g.ok()) << g.status().message();
  ASSERT_EQ(g->nodes.size(), 3u);  // origin inserted (priors, nothing fixed)
  EXPECT_FALSE(g->nodes[1].fixed);
  ASSERT_EQ(g->edges.size(), 3u);
  EXPECT_EQ(g->edges[0].kind, EdgeKind::kGnss);
  EXPECT_EQ(g->edges[0].from, 0);
  EXPECT_EQ(g->edges[0].to, 1);
  EXPECT_DOUBLE_EQ(g->edges[0].from_T_to.x_m, 10.5);
  EXPECT_EQ(g->edges[0].from_T_to.yaw_rad, 0.0);
  EXPECT_EQ(g->edges[0].information, Info(4, 0.5, 0, 9, 0, 0));
  EXPECT_DOUBLE_EQ(g->edges[1].from_T_to.yaw_rad, 0.1);
  EXPECT_EQ(g->edges[1].information(2, 2), 50.0);
  EXPECT_EQ(g->edges[2].from, 1);
  EXPECT_EQ(g->edges[2].to, 2);
}

TEST_F(G2oTest, ErrorsNameFileLineAndField) {
  const std::string v = "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\n";
  ExpectError(v + "EDGE_SE3:QUAT 0 1 0 0 0 0 0 0 1\n",
              "graph.g2o:3: column 'EDGE_SE3:QUAT': unknown tag");
  ExpectError(v + "VERTEX_XY 2 1 1\n", "graph.g2o:3: column 'VERTEX_XY'");
  ExpectError("VERTEX_SE2 0 0 0\n",
              "graph.g2o:1: column 'VERTEX_SE2': expected 4 fields (id x y "
              "theta), found 3");
  ExpectError(v + "EDGE_SE2 0 1 1 0 0 1 0 0 1 0\n",
              "graph.g2o:3: column 'EDGE_SE2': expected 11 fields");
  ExpectError(v + "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1 7\n", "expected 11 fields");
  ExpectError(v + "EDGE_SE2 0 1 1 0 x 1 0 0 1 0 1\n",
              "graph.g2o:3: column 'EDGE_SE2 theta': not a number: 'x'");
  ExpectError(v + "EDGE_SE2 0 1 1 0 0 1 0 0 nan 0 1\n",
              "graph.g2o:3: column 'EDGE_SE2 I22': not a finite number");
  ExpectError(v + "EDGE_SE2 0 1 1 0 0 -1 0 0 1 0 1\n",
              "column 'EDGE_SE2 I11': information diagonal must be >= 0");
  ExpectError(v + "EDGE_SE2 0 3 1 0 0 1 0 0 1 0 1\n",
              "graph.g2o:3: column 'j': edge refers to unknown vertex 3");
  ExpectError(v + "EDGE_SE2 1 1 1 0 0 1 0 0 1 0 1\n",
              "graph.g2o:3: column 'EDGE_SE2 j': edge from a vertex to itself");
  ExpectError(v + "VERTEX_SE2 1 2 0 0\n",
              "graph.g2o:3: column 'VERTEX_SE2 id': duplicated vertex id 1 "
              "(first at line 2)");
  ExpectError(v + "FIX 4\n",
              "graph.g2o:3: column 'FIX id': FIX of unknown "
              "vertex 4");
  ExpectError(v + "FIX 1.5\n", "column 'FIX id': not an integer");
  ExpectError("VERTEX_SE2 -1 0 0 0\n", "vertex id must be >= 0");
  ExpectError("", "no VERTEX_SE2 in the file");
  ExpectError("# PGLOC_NODE robot 0 0 0 0\nVERTEX_SE2 0 0 0 0\n",
              "graph.g2o:1: column 'PGLOC_NODE kind': expected origin");
  ExpectError(std::string("\x7f"
                          "ELF\x02\x01\x01\0\0\0\0",
                          12),
              "graph.g2o:1: column '\x7f"
              "ELF");
  EXPECT_EQ(ReadG2o((dir_ / "missing.g2o").string()).status().code(),
            StatusCode::kNotFound);
}

TEST(WriteG2oTest, EmptyGraph) { EXPECT_EQ(WriteG2o(PoseGraph()), ""); }

}  // namespace
}  // namespace pgloc
