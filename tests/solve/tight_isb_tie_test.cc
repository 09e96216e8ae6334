// Issue 18, eighth attempt: the hierarchical GLONASS bias of
// TightOptions::isb_sat_tie_sigma_m (one system bias b plus each
// satellite's offset o_s with a zero-mean prior of sigma s), and why it is
// parametrised by offsets and not by satellite biases b_s tied to b by a
// stiff prior on b_s - b: the online window's Levenberg-Marquardt damps
// each state by lambda x its diagonal of H, and a tie of 1 / s^2 makes that
// diagonal huge while the curvature of moving b and every b_s together is
// only the ranges'. Within the window's 3 iterations that common move then
// barely happens (measured on the gate's canyon drives, README).
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "common/angles.h"
#include "geo/ecef.h"
#include "geo/utm.h"
#include "solve/factors/scalar_difference_factor.h"
#include "solve/factors/scalar_prior_factor.h"
#include "solve/gauss_newton.h"
#include "solve/tight_coupling.h"
#include "tight_scenario.h"

namespace pgloc {
namespace {

using testing_util::kGlonass;
using testing_util::kGps;
using testing_util::kSkySatellites;
using testing_util::MakeTightScenario;
using testing_util::TightScenario;
using testing_util::TightScenarioOptions;

// ---- The damping on a toy: three biases seen by their ranges ----

// b + o observed as `mean` with information w (a range's clock column).
struct SumObservation {
  SumObservation(double mean, double sqrt_w) : mean(mean), sqrt_w(sqrt_w) {}
  template <typename T>
  bool operator()(const T* b, const T* o, T* r) const {
    r[0] = T(sqrt_w) * (b[0] + o[0] - T(mean));
    return true;
  }
  double mean, sqrt_w;
};

// The optimum of both toys: b_i = 30 m each, as 10 ranges of sigma 5 m say
// (w = 0.4 per satellite), the 50 m prior on b pulling it by 0.04 %. From
// 0, `iterations` damped steps (the window's monotone LM); returns the
// fraction of the way to 30 m the mean of the satellites' biases went.
double CommonMoveFraction(bool tied_offsets, int iterations) {
  const double w = 0.4, tie = 1.0 / (0.001 * 0.001);
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  GaussNewtonSolver gn(SolverOptions::Ordering::kTime);
  double start = 0.0;
  const int b = gn.AddState(1, &start);
  costs.emplace_back(ScalarPriorCost::Create(0.0, 1.0 / (50.0 * 50.0)));
  gn.AddFactor(costs.back().get(), nullptr, {b});
  std::vector<int> sats;
  for (int i = 0; i < 3; ++i) {
    sats.push_back(gn.AddState(1, &start));
    if (tied_offsets) {
      // b_s = b + o_s, the range on both, the prior on o_s.
      costs.emplace_back(
          new ceres::AutoDiffCostFunction<SumObservation, 1, 1, 1>(
              new SumObservation(30.0, std::sqrt(w))));
      gn.AddFactor(costs.back().get(), nullptr, {b, sats.back()});
      costs.emplace_back(ScalarPriorCost::Create(0.0, tie));
      gn.AddFactor(costs.back().get(), nullptr, {sats.back()});
    } else {
      // b_s a state, the range on it, a stiff prior on b_s - b.
      costs.emplace_back(ScalarPriorCost::Create(30.0, w));
      gn.AddFactor(costs.back().get(), nullptr, {sats.back()});
      costs.emplace_back(ScalarDifferenceCost::Create(0.0, tie));
      gn.AddFactor(costs.back().get(), nullptr, {b, sats.back()});
    }
  }
  SolverOptions o;
  o.max_iterations = iterations;
  const SolverReport r = gn.SolveStates(o, /*monotone=*/true);
  EXPECT_TRUE(r.usable) << r.message;
  double mean = 0.0;
  for (int s : sats)
    mean += (tied_offsets ? gn.state(b)[0] : 0.0) + gn.state(s)[0];
  return mean / 3.0 / 30.0;
}

TEST(TightIsbTieTest, StiffTieFreezesTheCommonMoveUnderTheWindowsDamping) {
  // The tie on b_s - b: lambda = 1e-4, 3e-5, 1e-5 times a diagonal of ~1e6
  // against a curvature of 0.4 per satellite: 2.6 % of the way in the
  // window's 3 iterations (the rest creeps in over later updates).
  const double tied_3 = CommonMoveFraction(false, 3);
  EXPECT_GT(tied_3, 0.0);
  EXPECT_LT(tied_3, 0.05) << tied_3;
  // It is the damping, not the model: undamped (lambda below 1e-8 after
  // ~10 accepted steps) it reaches the optimum.
  EXPECT_NEAR(CommonMoveFraction(false, 30), 1.0, 1e-3);
  // Offsets as states: b carries the common move with its own diagonal
  // (1.2), the optimum to 0.03 % in the same 3 steps.
  EXPECT_NEAR(CommonMoveFraction(true, 3), 1.0, 1e-3);
}

// ---- The tightly-coupled back ends ----

// A car driving east at 10 m/s near Berlin, 6 GPS and 3 GLONASS
// satellites (ids 6, 7, 8), GPS clock 30 km - 50 m/s t, each GLONASS range
// + glonass_bias_m[sat], noise 0.3 m (tight_scenario.h's drive, with no
// system ISB and the three satellite biases).
TightScenario MakeScenario(int epochs, const double glonass_bias_m[3]) {
  TightScenarioOptions o;
  o.epochs = epochs;
  o.isb_m = 0.0;
  o.sat_bias_m.assign(kSkySatellites, 0.0);
  for (int j = 0; j < 3; ++j) o.sat_bias_m[6 + j] = glonass_bias_m[j];
  return MakeTightScenario(o);
}

double Bias(const TightReport& r, int key) {
  for (const auto& [k, b] : r.isb_m)
    if (k == key) return b;
  return NAN;
}

TightOptions Tied(double sigma_m) {
  TightOptions o;
  o.clock_model = ClockModel::kIsbPerSatellite;
  o.isb_sat_tie_sigma_m = sigma_m;
  return o;
}

// Globally: a loose tie (100 m) recovers planted 3 / 7 / 11 m biases one
// by one, as the independent biases of isb_sat do; a tight one (1 mm)
// holds them at one bias, the one isb estimates (7.6 m: with a 4 m spread
// the track gives a little), with isb's track.
TEST(TightIsbTieTest, GlobalTieSpansIndependentToOneSystemBias) {
  const double planted[3] = {3.0, 7.0, 11.0};
  auto solve = [&](const TightOptions& options, TightScenario* s,
                   TightReport* report) {
    TightOptions o = options;
    o.error_model = PseudorangeErrorModel::kGaussian;
    ASSERT_TRUE(
        SolveTightGlobal(s->inputs, o, SolverOptions(), &s->graph, report)
            .usable);
  };
  TightScenario loose = MakeScenario(30, planted);
  TightReport loose_report;
  solve(Tied(100.0), &loose, &loose_report);
  // The system's b and each satellite's b + o_s.
  ASSERT_EQ(loose_report.isb_m.size(), 4u);
  EXPECT_EQ(loose_report.isb_m[0].first, kGlonass);
  for (int j = 0; j < 3; ++j)
    EXPECT_NEAR(Bias(loose_report, 10000 * kGlonass + 6 + j), planted[j], 0.15)
        << j;

  TightScenario tight = MakeScenario(30, planted),
                one = MakeScenario(30, planted);
  TightReport tight_report, isb_report;
  solve(Tied(0.001), &tight, &tight_report);
  TightOptions isb;
  isb.clock_model = ClockModel::kIsb;
  solve(isb, &one, &isb_report);
  const double b = Bias(isb_report, kGlonass);
  EXPECT_NEAR(b, 7.0, 1.0);
  EXPECT_NEAR(Bias(tight_report, kGlonass), b, 1e-3);
  for (int j = 0; j < 3; ++j)
    EXPECT_NEAR(Bias(tight_report, 10000 * kGlonass + 6 + j), b, 1e-3) << j;
  for (size_t v = 0; v < tight.graph.vehicle_nodes.size(); ++v) {
    const Pose2& p =
        tight.graph.nodes[tight.graph.vehicle_nodes[v]].world_T_node;
    const Pose2& q = one.graph.nodes[one.graph.vehicle_nodes[v]].world_T_node;
    EXPECT_LT(std::hypot(p.x_m - q.x_m, p.y_m - q.y_m), 1e-3) << v;
  }
}

// Online, a 1 mm tie is the one system bias of isb: the same track to
// 1 mm, with and without the marginalised prior, and the same bias. (With
// satellite biases tied to b by a prior on b_s - b, the form this option
// replaced, the window's damping keeps them near their start for the first
// updates: the track differs by centimetres to metres, canyon-01 online RMSE
// 2.57 -> 4.41 m.)
TEST(TightIsbTieTest, OnlineTightTieIsTheSystemBias) {
  const double planted[3] = {7.0, 7.0, 7.0};
  const TightScenario s = MakeScenario(40, planted);
  // From 5 m east and north of the truth: the start values of the biases
  // (medians at the start pose) are off, and the window must move them.
  const Pose2 start(s.truth_local[0].x() + 5.0, s.truth_local[0].y() + 5.0,
                    0.05);
  for (bool marginalize : {true, false}) {
    SCOPED_TRACE(::testing::Message() << "marginalize " << marginalize);
    TightOptions isb;
    isb.window_s = 5.0;
    isb.marginalize = marginalize;
    TightOptions tied = Tied(0.001);
    tied.window_s = isb.window_s;
    tied.marginalize = marginalize;
    TightReport isb_report, tied_report;
    const HoppingResult a =
        RunTightOnline(s.graph, s.inputs, 0, start, isb, &isb_report);
    const HoppingResult b =
        RunTightOnline(s.graph, s.inputs, 0, start, tied, &tied_report);
    ASSERT_EQ(a.online.size(), b.online.size());
    double worst = 0.0;
    for (size_t k = 0; k < a.online.size(); ++k)
      worst = std::max(worst, std::hypot(a.online[k].x_m - b.online[k].x_m,
                                         a.online[k].y_m - b.online[k].y_m));
    EXPECT_LT(worst, 1e-3);
    EXPECT_NEAR(Bias(tied_report, kGlonass), Bias(isb_report, kGlonass), 1e-3);
    EXPECT_NEAR(Bias(tied_report, kGlonass), 7.0, 0.3);
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(Bias(tied_report, 10000 * kGlonass + 6 + j),
                  Bias(tied_report, kGlonass), 1e-3)
          << j;
  }
}

TEST(TightIsbTieTest, OptionValidates) {
  TightOptions o = Tied(0.5);
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.isb_sat_tie_sigma_m = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("isb_sat_tie_sigma_m"), std::string::npos) << why;
  o.isb_sat_tie_sigma_m = 2e3;
  EXPECT_FALSE(o.IsValid(&why));
  o = Tied(0.5);
  o.clock_model = ClockModel::kIsb;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("needs clock_model isb_sat"), std::string::npos) << why;
  o.isb_sat_tie_sigma_m = 0.0;
  EXPECT_TRUE(o.IsValid(&why)) << why;
}

}  // namespace
}  // namespace pgloc
