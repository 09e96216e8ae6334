#include "solve/gauss_newton.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <memory>
#include <random>

#include "common/angles.h"
#include "solve/ceres_problem.h"

namespace pgloc {
namespace {

// Every back end: CHOLMOD (AMD), the time-order LDL^T, and it fused.
const std::pair<SolverOptions::Ordering, bool> kBackEnds[] = {
    {SolverOptions::Ordering::kAmd, false},
    {SolverOptions::Ordering::kTime, false},
    {SolverOptions::Ordering::kTime, true}};

// A curvy G2 drive with bias states, fixes (some far off, so that a Huber
// loss is active) and the start node fixed.
PoseGraph CurvyGraph(int n, LossKind loss, unsigned seed = 5) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01;
  GraphInputs in;
  Pose2 truth(500000.0, 4000000.0, 2.9);
  for (int i = 0; i < n; ++i) {
    in.vehicle_t_s.push_back(0.5 * i);
    in.vehicle_distance_m.push_back(5.0 * i);
    in.vehicle_initial.push_back(
        truth * Pose2(0.3 * n01(rng), 0.3 * n01(rng), 0.01 * n01(rng)));
    if (i % 2 == 0) {
      const double off = i % 10 == 0 ? 20.0 : 1.5;
      in.gnss.push_back(
          {i, truth.Translation() + off * Eigen::Vector2d(n01(rng), n01(rng)),
           GnssInformation(3.0, 3.0)});
    }
    const Pose2 motion(5.0, 0.0, 0.08 * std::sin(0.05 * i));
    if (i + 1 < n) {
      in.odometry.push_back(
          {i, i + 1,
           Pose2(5.0 + 0.02 * n01(rng), 0.01 * n01(rng),
                 motion.yaw_rad + 0.002 * n01(rng)),
           Eigen::DiagonalMatrix<double, 3>(2500.0, 1e4, 2.5e5).toDenseMatrix(),
           0.5, false});
    }
    truth = truth * motion;
  }
  GraphOptions go;
  go.gnss_loss = loss;
  go.gnss_loss_scale = 2.0;
  go.bias_segment_s = 20.0;
  PoseGraph g = BuildPoseGraph(in, go);
  g.nodes[g.vehicle_nodes[0]].fixed = true;
  return g;
}

// Ceres' Jacobian (autodiff, Problem::Evaluate) -> J^T J, J^T r, cost, over
// the nodes in `order`.
void CeresLinearization(const PoseGraph& g,
                        const std::vector<MarginalPrior>& priors,
                        const std::vector<int>& order, Eigen::MatrixXd* h,
                        Eigen::VectorXd* grad, double* cost) {
  ceres::Problem problem(CeresProblemOptions());
  CeresProblemState state;
  InitCeresBlocks(g, &state);
  for (const Edge& e : g.edges) AddEdgeResidual(g, e, &state, &problem);
  for (const MarginalPrior& p : priors)
    AddPriorResidual(g, p, &state, &problem);
  FinishCeresProblem(g, &state, &problem);
  ceres::Problem::EvaluateOptions eval;
  for (int id : order) eval.parameter_blocks.push_back(state.blocks[id].data());
  std::vector<double> r;
  ceres::CRSMatrix crs;
  ASSERT_TRUE(problem.Evaluate(eval, cost, &r, nullptr, &crs));
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row)
    for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k)
      j(row, crs.cols[k]) = crs.values[k];
  const Eigen::Map<const Eigen::VectorXd> rv(r.data(), r.size());
  *h = j.transpose() * j;
  *grad = j.transpose() * rv;
}

MarginalPrior PriorOn(const PoseGraph& g, int pose_node, int bias_node) {
  MarginalPrior p;
  p.nodes = {pose_node, bias_node};
  p.sizes = {3, 1};
  const Pose2& x = g.nodes[pose_node].world_T_node;
  p.x0.resize(4);
  p.x0 << x.x_m + 0.3, x.y_m - 0.2, x.yaw_rad + 0.01, 0.001;
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(4, 4);
  p.sqrt_information = a + 4 * Eigen::MatrixXd::Identity(4, 4);
  p.offset = Eigen::VectorXd::Random(4);
  return p;
}

// The assembled normal equations equal Ceres' autodiff J^T J, J^T r and
// cost, with a robust loss, bias states, a fixed node and a dense prior.
TEST(GaussNewtonTest, NormalEquationsMatchCeres) {
  for (LossKind loss : {LossKind::kNone, LossKind::kHuber, LossKind::kCauchy}) {
    const PoseGraph g = CurvyGraph(60, loss);
    int bias_node = -1;
    for (size_t i = 0; i < g.nodes.size(); ++i)
      if (g.nodes[i].kind == NodeKind::kBias) bias_node = static_cast<int>(i);
    ASSERT_GE(bias_node, 0);
    const std::vector<MarginalPrior> priors = {
        PriorOn(g, g.vehicle_nodes[5], bias_node)};
    GaussNewtonSolver gn(SolverOptions::Ordering::kTime);
    gn.Extend(g);
    gn.AddPrior(priors[0]);
    Eigen::MatrixXd h, h_ceres;
    Eigen::VectorXd grad, grad_ceres;
    double cost = 0, cost_ceres = 0;
    std::vector<int> order;
    gn.Linearization(&h, &grad, &cost, &order);
    CeresLinearization(g, priors, order, &h_ceres, &grad_ceres, &cost_ceres);
    ASSERT_EQ(h.rows(), h_ceres.rows());
    EXPECT_NEAR(cost, cost_ceres, 1e-10 * cost_ceres) << LossKindName(loss);
    EXPECT_LT((h - h_ceres).cwiseAbs().maxCoeff(),
              1e-9 * h_ceres.cwiseAbs().maxCoeff())
        << LossKindName(loss);
    EXPECT_LT((grad - grad_ceres).cwiseAbs().maxCoeff(),
              1e-9 * grad_ceres.cwiseAbs().maxCoeff())
        << LossKindName(loss);
  }
}

// The graph's first `k` nodes and the edges among them, edges ordered by
// their last node so that every prefix extends the previous one.
PoseGraph Prefix(const PoseGraph& full, int k) {
  PoseGraph p;
  p.nodes.assign(full.nodes.begin(), full.nodes.begin() + k);
  std::vector<Edge> edges = full.edges;
  auto last = [](const Edge& e) { return std::max({e.from, e.to, e.bias}); };
  std::stable_sort(
      edges.begin(), edges.end(),
      [&](const Edge& a, const Edge& b) { return last(a) < last(b); });
  for (const Edge& e : edges)
    if (last(e) < k) p.edges.push_back(e);
  return p;
}

// The layout's two incremental branches against a fresh layout of the same
// graph: nodes and edges that only add new variables (old columns gain rows
// at their top, the old factors' slots move by a known shift), and an edge
// between two old nodes (a new pair of old variables: every slot is laid
// out again). After each, H, the gradient and the cost equal a fresh
// solver's, and one step equals the dense solve.
TEST(GaussNewtonTest, IncrementalRelayoutEqualsAFreshLayout) {
  PoseGraph g;
  Node origin;
  origin.fixed = true;
  g.AddNode(origin);
  Eigen::Matrix3d odo = Eigen::Vector3d(100.0, 400.0, 2500.0).asDiagonal();
  Eigen::Matrix3d fix = Eigen::Vector3d(0.25, 0.25, 0.0).asDiagonal();
  std::mt19937 rng(11);
  std::normal_distribution<double> n01;
  auto add_node = [&](int i) {
    Node n;
    n.world_T_node =
        Pose2(5.0 * i + 0.3 * n01(rng), 0.3 * n01(rng), 0.05 * n01(rng));
    const int id = g.AddNode(n);
    if (id > 1) {
      g.AddEdge({EdgeKind::kOdometry, id - 1, id, Pose2(5.0, 0.0, 0.0), odo});
    }
    if (i % 3 == 0) {
      g.AddEdge({EdgeKind::kGnss, 0, id, Pose2(5.0 * i, 0.0, 0.0), fix});
    }
  };
  for (int i = 0; i < 10; ++i) add_node(i);
  GaussNewtonSolver extended(SolverOptions::Ordering::kTime);
  extended.Extend(g);
  auto expect_fresh = [&](const char* stage) {
    extended.Extend(g);
    GaussNewtonSolver fresh(SolverOptions::Ordering::kTime);
    fresh.Extend(g);
    Eigen::MatrixXd h_e, h_f;
    Eigen::VectorXd g_e, g_f;
    double c_e = 0, c_f = 0;
    std::vector<int> o_e, o_f;
    extended.Linearization(&h_e, &g_e, &c_e, &o_e);
    fresh.Linearization(&h_f, &g_f, &c_f, &o_f);
    ASSERT_EQ(o_e, o_f) << stage;
    // Equal to rounding: after a solve the fresh solver reads the state
    // back from absolute coordinates (the extended one keeps its shifted
    // values); before the first solve they are bit-identical.
    EXPECT_NEAR(c_e, c_f, 1e-13 * c_f) << stage;
    EXPECT_LE((h_e - h_f).cwiseAbs().maxCoeff(),
              1e-13 * h_f.cwiseAbs().maxCoeff())
        << stage;
    EXPECT_LE((g_e - g_f).cwiseAbs().maxCoeff(),
              1e-12 * g_f.cwiseAbs().maxCoeff())
        << stage;
    // One step of the extended solver equals the dense solve.
    const Eigen::VectorXd dx = -h_f.ldlt().solve(g_f);
    PoseGraph work = g;
    SolverOptions so;
    so.max_iterations = 1;
    so.evaluate_final_cost = false;
    ASSERT_TRUE(extended.Solve(so, &work).usable) << stage;
    int c = 0;
    for (int id : o_f) {
      EXPECT_NEAR(
          work.nodes[id].world_T_node.x_m - g.nodes[id].world_T_node.x_m, dx[c],
          1e-9)
          << stage << " node " << id;
      c += 3;
    }
    g = work;  // the extended solver's state is the newer one
  };
  for (int i = 10; i < 15; ++i) add_node(i);
  expect_fresh("new variables only");
  // A loop closure between two old nodes: a new pair of old variables.
  const Pose2 rel = g.nodes[3].world_T_node.Inverse() * g.nodes[8].world_T_node;
  g.AddEdge({EdgeKind::kOdometry, 3, 8, rel * Pose2(0.5, -0.2, 0.01), odo});
  add_node(15);
  expect_fresh("an old pair");
  for (int i = 16; i < 20; ++i) add_node(i);
  expect_fresh("new variables after the re-layout");
}

// A persistent solver extended between updates gives what a fresh solve of
// the same graph gives (one iteration per update, as the hopping window).
TEST(GaussNewtonTest, ExtendedProblemEqualsFreshSolve) {
  const PoseGraph full = CurvyGraph(200, LossKind::kHuber);
  const int n = static_cast<int>(full.nodes.size());
  SolverOptions so;
  so.max_iterations = 1;
  so.evaluate_final_cost = false;
  GaussNewtonSolver gn(SolverOptions::Ordering::kTime);
  PoseGraph work = Prefix(full, 20);
  for (int k = 20; k <= n; k += 7) {
    const PoseGraph stage = Prefix(full, std::min(k, n));
    // New nodes at their initial values; old ones keep the solved ones.
    for (size_t i = work.nodes.size(); i < stage.nodes.size(); ++i)
      work.nodes.push_back(stage.nodes[i]);
    work.edges = stage.edges;
    PoseGraph fresh = work;
    const SolverReport a = gn.Solve(so, &work);
    const SolverReport b = SolvePoseGraph(so, &fresh);
    ASSERT_TRUE(a.usable) << a.message;
    ASSERT_TRUE(b.usable) << b.message;
    EXPECT_EQ(a.num_parameters, b.num_parameters);
    EXPECT_EQ(a.num_residuals, b.num_residuals);
    for (size_t i = 0; i < work.nodes.size(); ++i) {
      const Pose2& p = work.nodes[i].world_T_node;
      const Pose2& q = fresh.nodes[i].world_T_node;
      // Rounding only (UTM-sized values, a different shift and ordering),
      // carried through ~30 chained updates.
      ASSERT_NEAR(p.x_m, q.x_m, 1e-6) << i;
      ASSERT_NEAR(p.y_m, q.y_m, 1e-6) << i;
      ASSERT_NEAR(p.yaw_rad, q.yaw_rad, 1e-8) << i;
      ASSERT_NEAR(work.nodes[i].value, fresh.nodes[i].value, 1e-9) << i;
    }
  }
  // The normal equations the grown (re-laid-out) problem assembles are
  // those of the final graph.
  Eigen::MatrixXd h, h_ceres;
  Eigen::VectorXd grad, grad_ceres;
  double cost = 0, cost_ceres = 0;
  std::vector<int> order;
  gn.Linearization(&h, &grad, &cost, &order);
  CeresLinearization(work, {}, order, &h_ceres, &grad_ceres, &cost_ceres);
  ASSERT_EQ(h.rows(), h_ceres.rows());
  EXPECT_LT((h - h_ceres).cwiseAbs().maxCoeff(),
            1e-8 * h_ceres.cwiseAbs().maxCoeff());
  EXPECT_LT((grad - grad_ceres).cwiseAbs().maxCoeff(),
            1e-6 * grad_ceres.cwiseAbs().maxCoeff());
}

// Gauss-Newton and Levenberg-Marquardt (Ceres) reach the same optimum (to
// LM's looser stopping point).
TEST(GaussNewtonTest, ConvergesToTheLevenbergMarquardtOptimum) {
  PoseGraph gn = CurvyGraph(120, LossKind::kNone);
  PoseGraph lm = gn;
  SolverOptions so;
  const SolverReport a = SolvePoseGraph(so, &gn);
  so.method = SolverMethod::kLevenbergMarquardt;
  const SolverReport b = SolvePoseGraph(so, &lm);
  ASSERT_TRUE(a.usable && a.converged) << a.message;
  ASSERT_TRUE(b.usable) << b.message;
  EXPECT_NEAR(a.final_cost, b.final_cost, 1e-6 * b.final_cost);
  for (size_t i = 0; i < gn.nodes.size(); ++i) {
    EXPECT_NEAR(gn.nodes[i].world_T_node.x_m, lm.nodes[i].world_T_node.x_m,
                1e-3);
    EXPECT_NEAR(gn.nodes[i].world_T_node.y_m, lm.nodes[i].world_T_node.y_m,
                1e-3);
  }
}

// One Gauss-Newton step of every ordering is the dense solution of the
// normal equations, dx = -H^-1 g, with a robust loss, bias states, a fixed
// node and a dense prior; and the solver's H after that solve (cleared by
// the factorisation, rebuilt by the next linearisation) is Ceres'.
TEST(GaussNewtonTest, EveryOrderingStepsAsTheDenseSolve) {
  const PoseGraph g = CurvyGraph(80, LossKind::kHuber);
  int bias_node = -1;
  for (size_t i = 0; i < g.nodes.size(); ++i)
    if (g.nodes[i].kind == NodeKind::kBias) bias_node = static_cast<int>(i);
  ASSERT_GE(bias_node, 0);
  const std::vector<MarginalPrior> priors = {
      PriorOn(g, g.vehicle_nodes[7], bias_node)};
  Eigen::MatrixXd h;
  Eigen::VectorXd grad;
  double cost = 0;
  std::vector<int> order;
  {
    GaussNewtonSolver gn(SolverOptions::Ordering::kAmd);
    gn.Extend(g);
    gn.AddPrior(priors[0]);
    gn.Linearization(&h, &grad, &cost, &order);
  }
  const Eigen::VectorXd dx = -h.ldlt().solve(grad);
  const double scale = dx.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 1e-3);  // a real step
  SolverOptions so;
  so.max_iterations = 1;
  so.evaluate_final_cost = false;
  for (const auto& [o, fused] : kBackEnds) {
    PoseGraph work = g;
    GaussNewtonSolver gn(o, fused);
    gn.Extend(work);
    gn.AddPrior(priors[0]);
    const SolverReport r = gn.Solve(so, &work);
    ASSERT_TRUE(r.usable) << r.message;
    int c = 0;
    for (int id : order) {
      const Node& before = g.nodes[id];
      const Node& after = work.nodes[id];
      if (before.kind == NodeKind::kBias) {
        EXPECT_NEAR(after.value - before.value, dx[c], 1e-9 * scale) << id;
        c += 1;
        continue;
      }
      const Pose2& p = before.world_T_node;
      const Pose2& q = after.world_T_node;
      // UTM-sized coordinates: the difference carries their rounding
      // (5e5 m x 2e-16), well below the tolerance.
      EXPECT_NEAR(q.x_m - p.x_m, dx[c], 1e-9 * scale) << id;
      EXPECT_NEAR(q.y_m - p.y_m, dx[c + 1], 1e-9 * scale) << id;
      EXPECT_NEAR(WrapAngle(q.yaw_rad - p.yaw_rad), dx[c + 2], 1e-9 * scale)
          << id;
      c += 3;
    }
    EXPECT_EQ(c, dx.size());
    Eigen::MatrixXd h2, h_ceres;
    Eigen::VectorXd grad2, grad_ceres;
    double cost2 = 0, cost_ceres = 0;
    std::vector<int> order2;
    gn.Linearization(&h2, &grad2, &cost2, &order2);
    CeresLinearization(work, priors, order2, &h_ceres, &grad_ceres,
                       &cost_ceres);
    EXPECT_LT((h2 - h_ceres).cwiseAbs().maxCoeff(),
              1e-9 * h_ceres.cwiseAbs().maxCoeff());
    // The gradient after a step: sums of large terms that cancel, computed
    // from states written back to UTM and read in again (as in
    // ExtendedProblemEqualsFreshSolve).
    EXPECT_LT((grad2 - grad_ceres).cwiseAbs().maxCoeff(),
              1e-6 * grad_ceres.cwiseAbs().maxCoeff());
  }
}

// Solved to convergence, the time-ordered LDL^T of one-off solves and
// CHOLMOD's AMD ordering reach the same optimum.
TEST(GaussNewtonTest, TimeOrderAndAmdReachTheSameOptimum) {
  PoseGraph a = CurvyGraph(150, LossKind::kCauchy, 11);
  PoseGraph b = a;
  SolverOptions so;
  so.ordering = SolverOptions::Ordering::kTime;
  const SolverReport ra = SolvePoseGraph(so, &a);
  so.ordering = SolverOptions::Ordering::kAmd;
  const SolverReport rb = SolvePoseGraph(so, &b);
  ASSERT_TRUE(ra.usable && ra.converged) << ra.message;
  ASSERT_TRUE(rb.usable && rb.converged) << rb.message;
  EXPECT_EQ(ra.iterations, rb.iterations);
  EXPECT_NEAR(ra.final_cost, rb.final_cost, 1e-12 * rb.final_cost);
  for (size_t i = 0; i < a.nodes.size(); ++i) {
    const Pose2& p = a.nodes[i].world_T_node;
    const Pose2& q = b.nodes[i].world_T_node;
    EXPECT_NEAR(p.x_m, q.x_m, 1e-9) << i;
    EXPECT_NEAR(p.y_m, q.y_m, 1e-9) << i;
    EXPECT_NEAR(p.yaw_rad, q.yaw_rad, 1e-12) << i;
    EXPECT_NEAR(a.nodes[i].value, b.nodes[i].value, 1e-12) << i;
  }
}

// A rank-deficient problem is not usable and leaves the graph as it was,
// also for a persistent solver (its state is reset to the graph's).
TEST(GaussNewtonTest, SingularProblemLeavesTheGraphUnchanged) {
  PoseGraph g;
  Node a;
  a.world_T_node = Pose2(10.0, 20.0, 0.1);
  g.AddNode(a);
  a.world_T_node = Pose2(15.0, 21.0, 0.2);
  g.AddNode(a);
  Eigen::Matrix3d info = Eigen::Matrix3d::Identity();
  g.AddEdge({EdgeKind::kOdometry, 0, 1, Pose2(5.0, 0.0, 0.0), info});
  const PoseGraph before = g;
  for (const auto& [o, fused] : kBackEnds) {
    GaussNewtonSolver gn(o, fused);
    const SolverReport r = gn.Solve(SolverOptions(), &g);
    EXPECT_FALSE(r.usable);
    EXPECT_EQ(r.termination, SolverTermination::kFailure);
    EXPECT_NE(r.message.find("singular"), std::string::npos);
    for (size_t i = 0; i < g.nodes.size(); ++i) {
      EXPECT_EQ(g.nodes[i].world_T_node.x_m, before.nodes[i].world_T_node.x_m);
      EXPECT_EQ(g.nodes[i].world_T_node.yaw_rad,
                before.nodes[i].world_T_node.yaw_rad);
    }
  }
}

// Damping (SolverOptions::damping) acts only after a step that raised the
// cost: where every undamped step lowers it, as on this moving drive, the
// solve is undamped Gauss-Newton's to the last bit.
TEST(GaussNewtonTest, DampingLeavesDescendingSolvesBitIdentical) {
  for (LossKind loss : {LossKind::kNone, LossKind::kHuber}) {
    PoseGraph damped = CurvyGraph(200, loss, 11);
    PoseGraph undamped = damped;
    SolverOptions so;
    const SolverReport a = SolvePoseGraph(so, &damped);
    so.damping = false;
    const SolverReport b = SolvePoseGraph(so, &undamped);
    ASSERT_TRUE(a.converged && b.converged) << a.message << " " << b.message;
    EXPECT_EQ(a.rejected_steps, 0);
    EXPECT_EQ(a.damped_steps, 0);
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.final_cost, b.final_cost);
    for (size_t i = 0; i < damped.nodes.size(); ++i) {
      EXPECT_EQ(damped.nodes[i].world_T_node.x_m,
                undamped.nodes[i].world_T_node.x_m);
      EXPECT_EQ(damped.nodes[i].world_T_node.yaw_rad,
                undamped.nodes[i].world_T_node.yaw_rad);
      EXPECT_EQ(damped.nodes[i].value, undamped.nodes[i].value);
    }
  }
}

// A car parked for the whole log (issue 16, item 11): standstill edges
// (identity motion, 1e5 on every component, no bias term) and fixes
// scattered metres around the parked point, nodes initialised at their
// fixes as the GNSS-anchored guess does. No measurement sees the heading.
PoseGraph ParkedGraph(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01;
  GraphInputs in;
  const Eigen::Vector2d parked(500000.0, 4000000.0);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d fix =
        parked + 2.0 * Eigen::Vector2d(n01(rng), n01(rng));
    in.vehicle_t_s.push_back(1.0 * i);
    in.vehicle_distance_m.push_back(0.0);
    in.vehicle_initial.push_back(Pose2(fix.x(), fix.y(), 0.0));
    in.gnss.push_back({i, fix, GnssInformation(6.0, 6.0)});
    if (i + 1 < n)
      in.odometry.push_back(
          {i, i + 1, Pose2(), Eigen::Matrix3d::Identity() * 1e5, 1.0, true});
  }
  return BuildPoseGraph(in, GraphOptions());
}

TEST(GaussNewtonTest, ParkedCarConvergesDampedToTheLmCost) {
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    const PoseGraph start = ParkedGraph(150, seed);
    PoseGraph lm = start;
    SolverOptions so;
    so.method = SolverMethod::kLevenbergMarquardt;
    const SolverReport l = SolvePoseGraph(so, &lm);
    ASSERT_TRUE(l.converged) << l.message;
    for (const auto& [order, fused] : kBackEnds) {
      // Undamped: the step turns the unobserved heading by radians and the
      // cost jumps up and down until max_iterations.
      PoseGraph g = start;
      SolverOptions o;
      o.damping = false;
      const SolverReport u = GaussNewtonSolver(order, fused).Solve(o, &g);
      EXPECT_FALSE(u.converged) << seed << " " << u.message;
      EXPECT_EQ(u.termination, SolverTermination::kNoConvergence);
      g = start;
      o.damping = true;
      const SolverReport d = GaussNewtonSolver(order, fused).Solve(o, &g);
      EXPECT_TRUE(d.converged) << seed << " " << d.message;
      EXPECT_TRUE(d.usable);
      EXPECT_GT(d.rejected_steps, 0);
      EXPECT_LT(d.iterations, 40);
      EXPECT_LE(d.final_cost, d.initial_cost);
      EXPECT_NEAR(d.final_cost, l.final_cost, 1e-6 * l.final_cost) << seed;
      // The reported cost is that of the state written back (a rejected
      // step is undone, not left in the graph).
      GaussNewtonSolver check(order);
      check.Extend(g);
      Eigen::MatrixXd h;
      Eigen::VectorXd grad;
      double cost = 0.0;
      std::vector<int> columns;
      check.Linearization(&h, &grad, &cost, &columns);
      EXPECT_NEAR(cost, d.final_cost, 1e-9 * d.final_cost);
      // Parked: every node within millimetres of the first.
      const Pose2& p0 = g.nodes[g.vehicle_nodes[0]].world_T_node;
      for (int id : g.vehicle_nodes) {
        const Pose2& p = g.nodes[id].world_T_node;
        EXPECT_LT((p.Translation() - p0.Translation()).norm(), 0.05);
        EXPECT_LT(std::abs(WrapAngle(p.yaw_rad - p0.yaw_rad)), 0.01);
      }
    }
  }
}

}  // namespace
}  // namespace pgloc
namespace pgloc {
namespace {

// A drive with GNSS only in its first and last fifth and dead reckoning
// with a heading error as the initial guess: undamped Gauss-Newton climbs
// on its way (the cost after some step is above the one before) and still
// converges. Damping must leave that path alone, to the last bit.
PoseGraph OutageGraph(double heading_error_rad) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  GraphInputs in;
  const int n = 300;
  Pose2 truth(500000.0, 4000000.0, 0.3);
  Pose2 dr = truth * Pose2(0, 0, heading_error_rad);
  for (int i = 0; i < n; ++i) {
    in.vehicle_t_s.push_back(0.5 * i);
    in.vehicle_distance_m.push_back(5.0 * i);
    in.vehicle_initial.push_back(dr);
    if (i % 2 == 0 && (i < n / 5 || i > 4 * n / 5))
      in.gnss.push_back(
          {i, truth.Translation() + 1.5 * Eigen::Vector2d(n01(rng), n01(rng)),
           GnssInformation(3.0, 3.0)});
    const Pose2 motion(5.0, 0.0, 0.02 * std::sin(0.03 * i));
    if (i + 1 < n) {
      const Pose2 z(5.0 + 0.02 * n01(rng), 0.01 * n01(rng),
                    motion.yaw_rad + 0.002 * n01(rng));
      in.odometry.push_back(
          {i, i + 1, z,
           Eigen::DiagonalMatrix<double, 3>(2500.0, 1e4, 2.5e5).toDenseMatrix(),
           0.5, false});
      dr = dr * z;
    }
    truth = truth * motion;
  }
  return BuildPoseGraph(in, GraphOptions());
}

TEST(GaussNewtonTest, DampingKeepsAnUndampedClimbThatConverges) {
  for (double heading_error_rad : {1.2, 2.0}) {
    const PoseGraph start = OutageGraph(heading_error_rad);
    // The undamped path: the cost after each iteration.
    SolverOptions so;
    so.damping = false;
    std::vector<double> costs;
    SolverReport undamped;
    PoseGraph plain = start;
    for (int k = 1; k <= 30 && !undamped.converged; ++k) {
      plain = start;
      so.max_iterations = k;
      undamped = SolvePoseGraph(so, &plain);
      costs.push_back(undamped.final_cost);
    }
    ASSERT_TRUE(undamped.converged) << heading_error_rad;
    bool climbed = false;
    for (size_t k = 1; k < costs.size(); ++k)
      climbed = climbed || costs[k] > costs[k - 1];
    ASSERT_TRUE(climbed) << "no climb to keep: make the start worse";
    so.damping = true;
    PoseGraph damped = start;
    const SolverReport d = SolvePoseGraph(so, &damped);
    EXPECT_TRUE(d.converged) << d.message;
    EXPECT_EQ(d.rejected_steps, 0);
    EXPECT_EQ(d.iterations, undamped.iterations);
    EXPECT_EQ(d.final_cost, undamped.final_cost);
    for (size_t i = 0; i < damped.nodes.size(); ++i) {
      EXPECT_EQ(damped.nodes[i].world_T_node.x_m,
                plain.nodes[i].world_T_node.x_m);
      EXPECT_EQ(damped.nodes[i].world_T_node.yaw_rad,
                plain.nodes[i].world_T_node.yaw_rad);
    }
  }
}

}  // namespace
}  // namespace pgloc
