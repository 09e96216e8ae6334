#include "solve/marginalization.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

namespace pgloc {
namespace {

// A linear toy problem: a chain of scalar (bias) states with Gaussian priors
// on some and a random walk between neighbours. Its information matrix is
// tridiagonal and known in closed form.
struct Chain {
  PoseGraph graph;
  Eigen::MatrixXd information;  // joint, over nodes 1..n
  Eigen::VectorXd gradient;     // at the nodes' values
};

Chain MakeChain() {
  const std::vector<double> value = {0.3, -0.1, 0.7, 0.2, -0.4, 0.05};
  const std::vector<double> prior_mean = {0.1, 0.0, 0.5, 0.0, -0.2, 0.0};
  const std::vector<double> prior_info = {4.0, 0.0, 2.5, 0.0, 1.0, 0.5};
  const std::vector<double> walk_info = {3.0, 1.5, 6.0, 2.0, 0.8};
  const int n = static_cast<int>(value.size());
  Chain c;
  Node origin;
  origin.kind = NodeKind::kOrigin;
  origin.fixed = true;
  c.graph.AddNode(origin);
  c.information = Eigen::MatrixXd::Zero(n, n);
  c.gradient = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    Node b;
    b.kind = NodeKind::kBias;
    b.value = value[i];
    c.graph.AddNode(b);
    if (prior_info[i] > 0) {
      Edge e{EdgeKind::kBiasPrior, 0, i + 1, Pose2(prior_mean[i], 0, 0),
             Eigen::Matrix3d::Identity() * prior_info[i]};
      c.graph.AddEdge(e);
      c.information(i, i) += prior_info[i];
      c.gradient[i] += prior_info[i] * (value[i] - prior_mean[i]);
    }
  }
  for (int i = 0; i + 1 < n; ++i) {
    const double w = walk_info[i];
    c.graph.AddEdge({EdgeKind::kBiasWalk, i + 1, i + 2, Pose2(),
                     Eigen::Matrix3d::Identity() * w});
    c.information(i, i) += w;
    c.information(i + 1, i + 1) += w;
    c.information(i, i + 1) -= w;
    c.information(i + 1, i) -= w;
    const double d = value[i + 1] - value[i];
    c.gradient[i] -= w * d;
    c.gradient[i + 1] += w * d;
  }
  return c;
}

// The graph without the edges touching `drop` (those nodes fixed: they
// leave the problem).
PoseGraph Reduced(const PoseGraph& g, const std::vector<int>& drop) {
  PoseGraph r = g;
  std::vector<bool> d(g.nodes.size(), false);
  for (int id : drop) {
    d[id] = true;
    r.nodes[id].fixed = true;
  }
  r.edges.clear();
  for (const Edge& e : g.edges) {
    if (d[e.from] || d[e.to] || (e.bias >= 0 && d[e.bias])) continue;
    r.edges.push_back(e);
  }
  return r;
}

TEST(MarginalizationTest, DenseSchurIsTheInverseOfTheMarginalCovariance) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n01;
  Eigen::MatrixXd a(9, 9);
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j) a(i, j) = n01(rng);
  const Eigen::MatrixXd h = a * a.transpose() + Eigen::MatrixXd::Identity(9, 9);
  Eigen::VectorXd g(9);
  for (int i = 0; i < 9; ++i) g[i] = n01(rng);
  const std::vector<int> keep = {6, 2, 8};
  const LinearSystem s = SchurComplement(h, g, keep);
  const Eigen::MatrixXd cov = h.inverse();
  Eigen::MatrixXd cov_kk(3, 3);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) cov_kk(i, j) = cov(keep[i], keep[j]);
  EXPECT_LT((s.information - cov_kk.inverse()).norm(), 1e-9);
  // The mean of the kept part: -H^-1 g restricted equals -H_m^-1 g_m.
  const Eigen::VectorXd mean = -h.ldlt().solve(g);
  const Eigen::VectorXd mean_k = -s.information.ldlt().solve(s.gradient);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(mean_k[i], mean[keep[i]], 1e-9);
  // The sparse version (dropped indices first) agrees.
  std::vector<int> order = {0, 1, 3, 4, 5, 7, 6, 2, 8};
  Eigen::MatrixXd hp(9, 9);
  Eigen::VectorXd gp(9);
  for (int i = 0; i < 9; ++i) {
    gp[i] = g[order[i]];
    for (int j = 0; j < 9; ++j) hp(i, j) = h(order[i], order[j]);
  }
  const auto sparse = SchurComplementSparse(hp.sparseView(), gp, 6);
  ASSERT_TRUE(sparse.ok());
  EXPECT_LT((sparse->information - s.information).norm(), 1e-9);
  EXPECT_LT((sparse->gradient - s.gradient).norm(), 1e-9);
}

TEST(MarginalizationTest, FactorReproducesInformationAndClampsRankDeficiency) {
  // Rank 2 in 3-D: an information with no heading content, say.
  Eigen::MatrixXd v(3, 2);
  v << 1, 0.5, -2, 1, 0.3, 0.2;
  LinearSystem s;
  s.information = v * v.transpose();
  s.gradient = v * Eigen::Vector2d(0.7, -1.1);  // in the range of H
  Eigen::MatrixXd sqrt_info;
  Eigen::VectorXd offset;
  FactorInformation(s, MarginalizationOptions(), &sqrt_info, &offset);
  EXPECT_EQ(sqrt_info.rows(), 2);  // the null direction was clamped
  EXPECT_LT((sqrt_info.transpose() * sqrt_info - s.information).norm(), 1e-9);
  EXPECT_LT((sqrt_info.transpose() * offset - s.gradient).norm(), 1e-9);
}

// Issue 11's test: on a linear toy problem, the prior equals the Schur
// complement of the dropped block.
TEST(MarginalizationTest,
     LinearChainPriorIsTheSchurComplementOfTheDroppedBlock) {
  const Chain c = MakeChain();
  const std::vector<int> drop = {1, 2};  // node ids; states 0 and 1
  auto m = MarginalizeNodes(c.graph, {}, drop, MarginalizationOptions());
  ASSERT_TRUE(m.ok()) << m.status().message();
  // Dropped: priors on 0, walks 0-1 and 1-2. Blanket: state 2 (node 3).
  EXPECT_EQ(m->dropped_factors, 3);
  ASSERT_EQ(m->prior.nodes, std::vector<int>({3}));
  ASSERT_EQ(m->prior.sizes, std::vector<int>({1}));
  EXPECT_EQ(m->prior.x0[0], 0.7);
  // (1) Against the Schur complement of only the dropped factors, by hand:
  // states 0, 1, 2 with prior 4 on 0, walks 3 (0-1) and 1.5 (1-2).
  Eigen::Matrix3d hd;
  hd << 4 + 3, -3, 0, -3, 3 + 1.5, -1.5, 0, -1.5, 1.5;
  const Eigen::Vector3d gd(4 * (0.3 - 0.1) - 3 * (-0.1 - 0.3),
                           3 * (-0.1 - 0.3) - 1.5 * (0.7 + 0.1),
                           1.5 * (0.7 + 0.1));
  const LinearSystem sd = SchurComplement(hd, gd, {2});
  EXPECT_NEAR(m->prior.Information()(0, 0), sd.information(0, 0), 1e-9);
  EXPECT_NEAR(m->prior.Gradient()[0], sd.gradient[0], 1e-9);
  // (2) Against the joint information: the remaining factors plus the prior
  // are the Schur complement of the dropped block of the whole problem.
  const LinearSystem full =
      SchurComplement(c.information, c.gradient, {2, 3, 4, 5});
  Eigen::MatrixXd rest = c.information.bottomRightCorner(4, 4);
  Eigen::VectorXd rest_g = c.gradient.tail(4);
  // The walk 1-2 and nothing else from the dropped factors acts on state 2.
  rest(0, 0) -= 1.5;
  rest_g[0] -= 1.5 * (0.7 + 0.1);
  rest(0, 0) += m->prior.Information()(0, 0);
  rest_g[0] += m->prior.Gradient()[0];
  EXPECT_LT((rest - full.information).norm(), 1e-9);
  EXPECT_LT((rest_g - full.gradient).norm(), 1e-9);
}

TEST(MarginalizationTest, LinearChainReducedSolveEqualsFullSolve) {
  const Chain c = MakeChain();
  SolverOptions so;
  so.max_iterations = 5;
  PoseGraph full = c.graph;
  ASSERT_TRUE(SolvePoseGraph(so, &full).usable);
  const std::vector<int> drop = {1, 2, 3};
  auto m = MarginalizeNodes(c.graph, {}, drop, MarginalizationOptions());
  ASSERT_TRUE(m.ok());
  PoseGraph reduced = Reduced(c.graph, drop);
  const SolverReport r = SolvePoseGraphWithPriors(so, {m->prior}, &reduced);
  ASSERT_TRUE(r.usable) << r.message;
  for (int id = 4; id <= 6; ++id)
    EXPECT_NEAR(reduced.nodes[id].value, full.nodes[id].value, 1e-9) << id;
}

// A small SE(2) drive: a curve, noisy odometry, a fix every other node.
PoseGraph SmallDrive(GraphModel model) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  GraphInputs in;
  Pose2 truth(350000.0, 3900000.0, 0.4);  // UTM-sized coordinates
  const int n = 16;
  for (int i = 0; i < n; ++i) {
    in.vehicle_t_s.push_back(2.0 * i);
    in.vehicle_distance_m.push_back(10.0 * i);
    in.vehicle_initial.push_back(truth);
    if (i % 2 == 0) {
      const Eigen::Vector2d fix =
          truth.Translation() + Eigen::Vector2d(n01(rng), n01(rng));
      in.gnss.push_back({i, fix, GnssInformation(2, 2)});
    }
    const Pose2 step(10.0, 0.0, 0.08 * std::sin(0.5 * i));
    const Pose2 measured(step.x_m + 0.05 * n01(rng), 0.02 * n01(rng),
                         step.yaw_rad + 0.005 * n01(rng));
    if (i + 1 < n) {
      in.odometry.push_back(
          {i, i + 1, measured,
           Eigen::DiagonalMatrix<double, 3>(400, 2500, 4e4).toDenseMatrix(),
           2.0, false});
    }
    truth = truth * step;
  }
  GraphOptions go;
  go.model = model;
  go.bias_segment_s = 12.0;  // several bias states
  return BuildPoseGraph(in, go);
}

TEST(MarginalizationTest, Se2ReducedSolveEqualsFullSolveAtTheOptimum) {
  for (GraphModel model : {GraphModel::kG1, GraphModel::kG2}) {
    const PoseGraph g = SmallDrive(model);
    SolverOptions so;
    so.max_iterations = 30;  // Gauss-Newton: quadratic convergence
    so.function_tolerance = 1e-14;
    so.step_tolerance = 1e-10;
    PoseGraph full = g;
    const SolverReport fr = SolvePoseGraph(so, &full);
    ASSERT_TRUE(fr.usable) << fr.message;
    // Drop the first 6 vehicles and their GNSS nodes.
    std::vector<int> drop;
    for (size_t id = 0; id < full.nodes.size(); ++id) {
      const Node& n = full.nodes[id];
      if (!n.fixed && n.kind != NodeKind::kBias && n.vehicle < 6)
        drop.push_back(static_cast<int>(id));
    }
    auto m = MarginalizeNodes(full, {}, drop, MarginalizationOptions());
    ASSERT_TRUE(m.ok()) << m.status().message();
    // The blanket: vehicle 6 and the bias state(s) its predecessors used.
    ASSERT_GE(m->prior.nodes.size(), 2u);
    EXPECT_EQ(m->prior.nodes[0], full.vehicle_nodes[6]);
    EXPECT_EQ(m->prior.sqrt_information.rows(), m->prior.dimension());
    PoseGraph reduced = Reduced(full, drop);
    // Start the reduced solve away from the optimum.
    for (Node& n : reduced.nodes) {
      if (n.fixed) continue;
      if (n.kind == NodeKind::kBias) {
        n.value += 1e-3;
      } else {
        n.world_T_node = n.world_T_node * Pose2(0.5, -0.3, 0.01);
      }
    }
    const SolverReport rr = SolvePoseGraphWithPriors(so, {m->prior}, &reduced);
    ASSERT_TRUE(rr.usable) << rr.message;
    for (size_t id = 0; id < full.nodes.size(); ++id) {
      if (reduced.nodes[id].fixed) continue;
      const Node& a = reduced.nodes[id];
      const Node& b = full.nodes[id];
      // 10 um at UTM northings of 3.9e6 m: both solves stop at the solver's
      // tolerance, and clang's and g++'s roundings differ by ~1.5 um there.
      EXPECT_NEAR(a.world_T_node.x_m, b.world_T_node.x_m, 1e-5) << id;
      EXPECT_NEAR(a.world_T_node.y_m, b.world_T_node.y_m, 1e-5) << id;
      EXPECT_NEAR(a.world_T_node.yaw_rad, b.world_T_node.yaw_rad, 1e-6) << id;
      EXPECT_NEAR(a.value, b.value, 1e-6) << id;
    }
  }
}

TEST(MarginalizationTest, WithoutPriorsTheSolveIsSolvePoseGraph) {
  const PoseGraph g = SmallDrive(GraphModel::kG2);
  SolverOptions so;
  so.max_iterations = 3;
  PoseGraph a = g, b = g;
  const SolverReport ra = SolvePoseGraph(so, &a);
  const SolverReport rb = SolvePoseGraphWithPriors(so, {}, &b);
  EXPECT_EQ(ra.iterations, rb.iterations);
  EXPECT_EQ(ra.final_cost, rb.final_cost);
  for (size_t id = 0; id < g.nodes.size(); ++id) {
    EXPECT_EQ(a.nodes[id].world_T_node.x_m, b.nodes[id].world_T_node.x_m);
    EXPECT_EQ(a.nodes[id].world_T_node.yaw_rad,
              b.nodes[id].world_T_node.yaw_rad);
    EXPECT_EQ(a.nodes[id].value, b.nodes[id].value);
  }
}

TEST(MarginalizationTest, SingularDroppedBlockIsADataError) {
  // The dropped pose's only factor carries no information.
  PoseGraph g;
  Node origin;
  origin.kind = NodeKind::kOrigin;
  origin.fixed = true;
  g.AddNode(origin);
  Node a;
  g.AddNode(a);
  g.AddNode(a);
  g.AddEdge(
      {EdgeKind::kOdometry, 1, 2, Pose2(1, 0, 0), Eigen::Matrix3d::Zero()});
  g.AddEdge(
      {EdgeKind::kGnss, 0, 2, Pose2(1, 0, 0), Eigen::Matrix3d::Identity()});
  auto m = MarginalizeNodes(g, {}, {1}, MarginalizationOptions());
  EXPECT_FALSE(m.ok());
}

}  // namespace
}  // namespace pgloc
