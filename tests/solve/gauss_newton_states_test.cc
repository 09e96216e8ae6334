// The own Gauss-Newton's generic states and factors (gauss_newton.h:
// AddState / AddFactor / RemoveFactors / SetFixed / SolveStates), the engine
// of the tightly-coupled online window, against Ceres on a small tight
// problem built from the same factor objects: per epoch a pose, a height,
// one clock per system and the shared drift; pseudorange factors (plain,
// Cauchy, max-mixture), odometry, clock-drift links, scalar walks, a pose
// prior and a dense prior on four states (the >3-block path).
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <memory>
#include <random>
#include <vector>

#include "solve/factors/clock_drift_factor.h"
#include "solve/factors/max_mixture_pseudorange_factor.h"
#include "solve/factors/pose_prior_factor.h"
#include "solve/factors/pseudorange_factor.h"
#include "solve/factors/relative_pose_factor.h"
#include "solve/factors/scalar_difference_factor.h"
#include "solve/gauss_newton.h"
#include "solve/marginalization.h"
#include "solve/pose2_manifold.h"

namespace pgloc {
namespace {

constexpr int kEpochs = 5;
constexpr int kSats = 7;

// The problem: states (values and sizes), factors (cost, loss, states).
struct TightFixture {
  std::vector<std::array<double, 3>> x;  // initial values
  std::vector<int> size;
  struct F {
    std::unique_ptr<ceres::CostFunction> cost;
    std::unique_ptr<ceres::LossFunction> loss;
    std::vector<int> states;
    int epoch;  // the earliest epoch it touches
  };
  std::vector<F> factors;
  std::vector<int> pose, height, clock_a, clock_b, drift;
  MixtureState mixture;

  int State(int n, std::array<double, 3> v) {
    x.push_back(v);
    size.push_back(n);
    return static_cast<int>(x.size()) - 1;
  }
  void Add(ceres::CostFunction* c, ceres::LossFunction* l,
           std::vector<int> states, int epoch) {
    factors.push_back({std::unique_ptr<ceres::CostFunction>(c),
                       std::unique_ptr<ceres::LossFunction>(l),
                       std::move(states), epoch});
  }

  TightFixture() {
    std::mt19937 rng(11);
    std::normal_distribution<double> n01;
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    // Satellites ~20,000 km away in random directions above the horizon.
    std::vector<Eigen::Vector3d> sat;
    for (int s = 0; s < kSats; ++s) {
      Eigen::Vector3d d(u(rng), u(rng), 0.3 + std::abs(u(rng)));
      sat.push_back(2e7 * d.normalized());
    }
    Pose2 truth(0.0, 0.0, 0.4);
    const double clock_a_true = 12.0, clock_b_true = -30.0, drift_true = 0.5;
    for (int k = 0; k < kEpochs; ++k) {
      const double t = 0.5 * k;
      pose.push_back(
          State(3, {truth.x_m + 2.0 * n01(rng), truth.y_m + 2.0 * n01(rng),
                    truth.yaw_rad + 0.05 * n01(rng)}));
      height.push_back(State(1, {3.0 * n01(rng), 0, 0}));
      clock_a.push_back(State(1, {0.0, 0, 0}));
      clock_b.push_back(State(1, {0.0, 0, 0}));
      drift.push_back(State(1, {0.0, 0, 0}));
      for (int s = 0; s < kSats; ++s) {
        PseudorangeGeometry g;
        g.sat_minus_ref_m = sat[s];
        g.ecef_J_local = Eigen::Matrix3d::Identity();
        g.ref_local_shifted_m = Eigen::Vector3d::Zero();
        const Eigen::Vector3d l(truth.x_m, truth.y_m, 1.0);
        const bool b = s >= 4;
        const double reflection = s == 2 && k == 3 ? 25.0 : 0.0;
        g.range_m = (sat[s] - l).norm() + (b ? clock_b_true : clock_a_true) +
                    drift_true * t + reflection + 0.5 * n01(rng);
        const int c = b ? clock_b[k] : clock_a[k];
        const std::vector<int> st = {pose[k], height[k], c};
        if (s % 3 == 0) {
          Add(MaxMixturePseudorangeCost::Create(g, 1.0, &mixture), nullptr, st,
              k);
        } else if (s % 3 == 1) {
          Add(PseudorangeCost::Create(g, 1.0), new ceres::CauchyLoss(3.0), st,
              k);
        } else {
          Add(PseudorangeCost::Create(g, 1.0), nullptr, st, k);
        }
      }
      const Pose2 motion(4.0, 0.1, 0.05);
      if (k > 0) {
        const double dt = 0.5;
        Add(RelativePoseFactor::Create(
                motion, Eigen::DiagonalMatrix<double, 3>(100.0, 400.0, 1e4)
                            .toDenseMatrix()),
            nullptr, {pose[k - 1], pose[k]}, k - 1);
        Add(ClockDriftCost::Create(dt, 0.5 * std::sqrt(dt)), nullptr,
            {clock_a[k - 1], clock_a[k], drift[k - 1]}, k - 1);
        Add(ClockDriftCost::Create(dt, 0.5 * std::sqrt(dt)), nullptr,
            {clock_b[k - 1], clock_b[k], drift[k - 1]}, k - 1);
        Add(ScalarDifferenceCost::Create(0.0, 1.0 / (0.09 * dt)), nullptr,
            {drift[k - 1], drift[k]}, k - 1);
        Add(ScalarDifferenceCost::Create(0.0, 1.0 / (0.09 * dt)), nullptr,
            {height[k - 1], height[k]}, k - 1);
      }
      truth = truth * motion;
    }
    const double prior[3] = {0.0, 0.0, 0.4};
    Add(PosePriorCost::Create(prior, Eigen::Vector3d(1e3, 1e3, 0.2)), nullptr,
        {pose[0]}, 0);
    // A dense prior on epoch 1's pose, height, clock and drift.
    MarginalPrior dense;
    dense.sizes = {3, 1, 1, 1};
    dense.x0 = Eigen::VectorXd::Zero(6);
    dense.x0 << 4.0, 0.5, 0.45, 1.0, 12.0, 0.5;
    Eigen::MatrixXd a(6, 6);
    for (int i = 0; i < 36; ++i) a(i) = u(rng);
    dense.sqrt_information = 0.3 * (a + 3.0 * Eigen::MatrixXd::Identity(6, 6));
    dense.offset = 0.1 * Eigen::VectorXd::Ones(6);
    Add(MakeMarginalPriorCost(dense, Eigen::Vector2d::Zero()), nullptr,
        {pose[1], height[1], clock_a[1], drift[1]}, 1);
  }
};

// The same problem for both solvers: GN states from the fixture; a Ceres
// problem on its own copy of the values. Factors of epochs < `first_epoch`
// are left out, `fixed` states held constant.
struct Both {
  GaussNewtonSolver gn{SolverOptions::Ordering::kTime, false};
  std::vector<std::array<double, 3>> values;  // Ceres' blocks
  std::unique_ptr<ceres::Problem> problem;
  std::vector<int> handles;

  Both(const TightFixture& f, int first_epoch, const std::vector<int>& fixed) {
    values = f.x;
    for (size_t i = 0; i < f.x.size(); ++i) {
      const bool is_fixed =
          std::find(fixed.begin(), fixed.end(), i) != fixed.end();
      gn.AddState(f.size[i], f.x[i].data(), is_fixed);
    }
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem = std::make_unique<ceres::Problem>(po);
    for (const TightFixture::F& factor : f.factors) {
      handles.push_back(
          gn.AddFactor(factor.cost.get(), factor.loss.get(), factor.states));
      if (factor.epoch < first_epoch) continue;
      std::vector<double*> blocks;
      for (int s : factor.states) blocks.push_back(values[s].data());
      problem->AddResidualBlock(factor.cost.get(), factor.loss.get(), blocks);
    }
    for (size_t i = 0; i < f.x.size(); ++i) {
      double* b = values[i].data();
      if (!problem->HasParameterBlock(b)) continue;
      if (f.size[i] == 3) problem->SetManifold(b, new Pose2Manifold);
      if (std::find(fixed.begin(), fixed.end(), i) != fixed.end())
        problem->SetParameterBlockConstant(b);
    }
  }

  // Ceres' H = J^T J, g = J^T r and cost over the GN's column order.
  void CeresLinearization(const std::vector<int>& columns, Eigen::MatrixXd* h,
                          Eigen::VectorXd* g, double* cost) {
    ceres::Problem::EvaluateOptions eo;
    for (int s : columns) eo.parameter_blocks.push_back(values[s].data());
    std::vector<double> residuals, gradient;
    ceres::CRSMatrix jac;
    problem->Evaluate(eo, cost, &residuals, &gradient, &jac);
    Eigen::MatrixXd j = Eigen::MatrixXd::Zero(jac.num_rows, jac.num_cols);
    for (int r = 0; r < jac.num_rows; ++r)
      for (int k = jac.rows[r]; k < jac.rows[r + 1]; ++k)
        j(r, jac.cols[k]) = jac.values[k];
    *h = j.transpose() * j;
    *g = Eigen::Map<Eigen::VectorXd>(gradient.data(), gradient.size());
  }
};

// Both solvers run to convergence with the same tight tolerances: the GN at
// most 50 iterations ...
SolverOptions ConvergedGnOptions() {
  SolverOptions o;
  o.max_iterations = 50;
  o.function_tolerance = 1e-14;
  o.step_tolerance = 1e-12;
  return o;
}

// ... Ceres (dense QR: the problem is small) at most 200, so that it stops on
// a tolerance and its minimum is the reference.
ceres::Solver::Summary SolveWithCeres(ceres::Problem* problem) {
  ceres::Solver::Options so;
  so.max_num_iterations = 200;
  so.function_tolerance = 1e-14;
  so.parameter_tolerance = 1e-14;
  so.gradient_tolerance = 1e-16;
  so.linear_solver_type = ceres::DENSE_QR;
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem, &summary);
  return summary;
}

void ExpectSameLinearization(Both* both, double tol) {
  Eigen::MatrixXd h, hc;
  Eigen::VectorXd g, gc;
  double cost = 0.0, cost_c = 0.0;
  std::vector<int> columns;
  both->gn.Linearization(&h, &g, &cost, &columns);
  both->CeresLinearization(columns, &hc, &gc, &cost_c);
  ASSERT_EQ(h.rows(), hc.rows());
  EXPECT_NEAR(cost, cost_c, tol * std::max(1.0, cost_c));
  EXPECT_LT((g - gc).norm(), tol * std::max(1.0, gc.norm()));
  EXPECT_LT((h - hc).norm(), tol * std::max(1.0, hc.norm()));
}

TEST(GaussNewtonStatesTest, LinearizationMatchesCeres) {
  const TightFixture f;
  for (bool robust_stage : {false, true}) {
    Both both(f, 0, {});
    const_cast<MixtureState&>(f.mixture).robust_stage = robust_stage;
    EXPECT_EQ(both.gn.num_states(), kEpochs * 5);
    EXPECT_EQ(both.gn.num_factors(), static_cast<int>(f.factors.size()));
    ExpectSameLinearization(&both, 1e-9);
    const_cast<MixtureState&>(f.mixture).robust_stage = false;
  }
}

TEST(GaussNewtonStatesTest, OneUndampedStepIsTheDenseGaussNewtonStep) {
  const TightFixture f;
  Both both(f, 0, {});
  Eigen::MatrixXd hc;
  Eigen::VectorXd gc;
  double cost_c = 0.0;
  std::vector<int> columns;
  {
    Eigen::MatrixXd h;
    Eigen::VectorXd g;
    double cost = 0.0;
    both.gn.Linearization(&h, &g, &cost, &columns);
  }
  both.CeresLinearization(columns, &hc, &gc, &cost_c);
  const Eigen::VectorXd dx = -hc.ldlt().solve(gc);
  SolverOptions o;
  o.max_iterations = 1;
  o.damping = false;
  const SolverReport r = both.gn.SolveStates(o, /*monotone=*/false);
  ASSERT_TRUE(r.usable) << r.message;
  EXPECT_NEAR(r.initial_cost, cost_c, 1e-9 * cost_c);
  int c = 0;
  for (int s : columns) {
    for (int k = 0; k < f.size[s]; ++k, ++c) {
      double expected = f.x[s][k] + dx(c);
      if (f.size[s] == 3 && k == 2)
        expected = std::remainder(expected, 2 * M_PI);
      EXPECT_NEAR(both.gn.state(s)[k], expected, 1e-7) << "state " << s;
    }
  }
  EXPECT_GT(dx.norm(), 1.0);  // the step is not trivial
}

// Levenberg-Marquardt (monotone) to convergence: Ceres' minimum (cost and
// every state). The undamped start (StepControl's default) jumps between the
// max-mixture's components and settles in a neighbouring minimum (cost
// 261.62 against 261.15 here): within 0.5 %, not the same point.
TEST(GaussNewtonStatesTest, ConvergesToCeresMinimum) {
  const TightFixture f;
  for (bool monotone : {true, false}) {
    Both both(f, 0, {});
    const SolverReport r = both.gn.SolveStates(ConvergedGnOptions(), monotone);
    ASSERT_TRUE(r.usable) << r.message;
    const ceres::Solver::Summary summary = SolveWithCeres(both.problem.get());
    EXPECT_LT(r.final_cost, 0.1 * r.initial_cost);
    if (!monotone) {
      EXPECT_NEAR(r.final_cost, summary.final_cost, 5e-3 * summary.final_cost);
      continue;
    }
    EXPECT_NEAR(r.final_cost, summary.final_cost, 1e-6 * summary.final_cost)
        << r.message << " after " << r.iterations;
    for (size_t s = 0; s < f.x.size(); ++s)
      for (int k = 0; k < f.size[s]; ++k)
        EXPECT_NEAR(both.gn.state(s)[k], both.values[s][k], 1e-4)
            << "state " << s;
  }
}

// The window slides: the first epochs' factors removed, the new first pose
// and height fixed (copy-and-fix), after a solve on the old layout; then the
// same as a Ceres problem built without them, and solving again matches.
TEST(GaussNewtonStatesTest, RemoveFactorsAndFixMatchCeres) {
  const TightFixture f;
  Both all(f, 0, {});
  SolverOptions o;
  o.max_iterations = 2;
  ASSERT_TRUE(all.gn.SolveStates(o, true).usable);
  std::vector<int> gone;
  for (size_t i = 0; i < f.factors.size(); ++i)
    if (f.factors[i].epoch < 2) gone.push_back(all.handles[i]);
  all.gn.RemoveFactors(gone);
  all.gn.SetFixed(f.pose[2], true);
  all.gn.SetFixed(f.height[2], true);
  EXPECT_EQ(all.gn.num_factors(),
            static_cast<int>(f.factors.size() - gone.size()));
  // The reference: the slid problem at the GN's current values.
  TightFixture g;  // same seed, same factors
  for (size_t s = 0; s < g.x.size(); ++s)
    for (int k = 0; k < 3; ++k) g.x[s][k] = all.gn.state(s)[k];
  Both slid(g, 2, {g.pose[2], g.height[2]});
  // Compare the GN that slid with Ceres on the slid problem (slid.problem
  // holds g's factors: equal to f's).
  all.problem = std::move(slid.problem);
  all.values.swap(slid.values);  // the blocks' storage moves with it
  ExpectSameLinearization(&all, 1e-9);
  const SolverReport r = all.gn.SolveStates(ConvergedGnOptions(), true);
  ASSERT_TRUE(r.usable) << r.message;
  const ceres::Solver::Summary summary = SolveWithCeres(all.problem.get());
  EXPECT_NEAR(r.final_cost, summary.final_cost, 1e-6 * summary.final_cost);
  for (int s : {g.pose[2], g.height[2]})
    for (int k = 0; k < g.size[s]; ++k)
      EXPECT_EQ(all.gn.state(s)[k], g.x[s][k]) << "fixed state moved";
  for (int k = 2; k < kEpochs; ++k)
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(all.gn.state(g.pose[k])[i], all.values[g.pose[k]][i], 1e-4);
  // The removed epochs' states are no longer free: untouched by the solve.
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(all.gn.state(g.pose[0])[i], g.x[g.pose[0]][i]);
}

TEST(GaussNewtonStatesDeathTest, SizeMismatchIsAProgrammerError) {
  const TightFixture f;
  GaussNewtonSolver gn;
  const double v[3] = {0, 0, 0};
  const int a = gn.AddState(1, v), b = gn.AddState(1, v);
  // A pseudorange factor wants (pose, height, clock): a scalar for the pose.
  EXPECT_DEATH(gn.AddFactor(f.factors[0].cost.get(), nullptr, {a, b, b}),
               "does not match");
}

}  // namespace
}  // namespace pgloc
