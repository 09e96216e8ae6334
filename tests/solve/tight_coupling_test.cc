#include "solve/tight_coupling.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "factor_test_util.h"
#include "solve/factors/clock_drift_factor.h"
#include "solve/factors/dcs_loss.h"
#include "solve/factors/max_mixture_pseudorange_factor.h"
#include "solve/factors/pose_prior_factor.h"
#include "solve/factors/pseudorange_factor.h"
#include "solve/factors/scalar_difference_factor.h"
#include "solve/factors/scalar_prior_factor.h"
#include "tight_scenario.h"

namespace pgloc {
namespace {

using testing_util::ExpectInvalid;
using testing_util::ExpectOnlineTracks;
using testing_util::kGlonass;
using testing_util::kGps;
using testing_util::RunOnline;
using Scenario = testing_util::TightScenario;

// The drive of tight_scenario.h's defaults: near Berlin, 6 GPS and 3
// GLONASS satellites, known clocks (GPS 30 km - 50 m/s * t, GLONASS + 7 m),
// range noise `noise_m`; optionally satellite `biased_sat` reflected
// (+bias_m).
Scenario MakeScenario(int epochs, int biased_sat, double bias_m,
                      double noise_m = 0.3) {
  testing_util::TightScenarioOptions o;
  o.epochs = epochs;
  o.noise_m = noise_m;
  if (biased_sat >= 0) {
    o.sat_bias_m.assign(o.satellites, 0.0);
    o.sat_bias_m[biased_sat] = bias_m;
  }
  return testing_util::MakeTightScenario(o);
}

double MaxHorizontalError(const Scenario& s, const PoseGraph& g) {
  double worst = 0.0;
  for (size_t k = 0; k < s.truth_local.size(); ++k) {
    const Pose2& p = g.nodes[g.vehicle_nodes[k]].world_T_node;
    worst = std::max(worst, std::hypot(p.x_m - s.truth_local[k].x(),
                                       p.y_m - s.truth_local[k].y()));
  }
  return worst;
}

double ClockOf(const TightEpochState& st, int system) {
  for (const auto& [s, c] : st.clock_m)
    if (s == system) return c;
  return NAN;
}

// The tests' options: the defaults with pseudorange error model `model`;
// each test sets what else it varies.
TightOptions OptionsWith(PseudorangeErrorModel model) {
  TightOptions o;
  o.error_model = model;
  return o;
}

// The global solve on the drive's own graph, Ceres' default options.
SolverReport SolveGlobal(Scenario* s, const TightOptions& o,
                         TightReport* report) {
  return SolveTightGlobal(s->inputs, o, SolverOptions(), &s->graph, report);
}

// The online poses up to `last_epoch` of `h` (RunOnline(s, o)) do not
// depend on the data after it: the drive cut after `last_epoch` gives them
// bit for bit.
void ExpectNoLookAhead(const Scenario& s, const TightOptions& o,
                       const HoppingResult& h, int last_epoch) {
  Scenario cut = s;
  cut.inputs.epochs.resize(last_epoch + 1);
  const HoppingResult hc = RunOnline(cut, o, nullptr);
  for (int k = 0; k <= last_epoch; ++k) {
    EXPECT_EQ(hc.online[k].x_m, h.online[k].x_m) << k;
    EXPECT_EQ(hc.online[k].y_m, h.online[k].y_m) << k;
  }
}

TEST(PseudorangeCostTest, ZeroAtTruthAndHandComputedOffset) {
  Scenario s = MakeScenario(2, -1, 0.0, /*noise_m=*/0.0);
  const PseudorangeEpochInputs& ep = s.inputs.epochs[0];
  const Eigen::Vector2d shift(100.0, -50.0);
  const double pose[3] = {s.truth_local[0].x() - shift.x(),
                          s.truth_local[0].y() - shift.y(), 0.3};
  const double h = 60.0;
  for (const auto& m : ep.ranges) {
    const auto g = PseudorangeGeometry::Make(ep, m, shift);
    const double clock = s.gps_clock_m[0] + (m.system == kGlonass ? 7.0 : 0.0);
    EXPECT_NEAR(g.Error(pose, &h, &clock), 0.0, 2e-3);  // linearisation
    // A clock 2 m too large predicts ranges 2 m longer: e = -2.
    const double clock2 = clock + 2.0;
    EXPECT_NEAR(g.Error(pose, &h, &clock2), -2.0, 2e-3);
  }
}

// Autodiff Jacobians against central differences of the residual itself:
// step 1e-2, to 1e-6 relative to max(1, |difference quotient|).
void ExpectJacobiansMatchNumeric(const ceres::CostFunction& cost,
                                 std::vector<std::vector<double>> params) {
  testing_util::ExpectJacobiansMatchNumeric(cost, std::move(params), 1e-6, 1e-2,
                                            /*relative_tol=*/true);
}

TEST(PseudorangeCostTest, JacobiansMatchNumericDifferentiation) {
  Scenario s = MakeScenario(2, -1, 0.0);
  const PseudorangeEpochInputs& ep = s.inputs.epochs[0];
  const Eigen::Vector2d shift = s.truth_local[0].head<2>();
  MixtureState mixture;
  MixtureState robust;
  robust.robust_stage = true;
  for (const auto& m : ep.ranges) {
    const auto g = PseudorangeGeometry::Make(ep, m, shift);
    std::unique_ptr<ceres::CostFunction> plain(
        PseudorangeCost::Create(g, m.sigma_m));
    ExpectJacobiansMatchNumeric(*plain, {{3.0, -2.0, 0.4}, {61.0}, {29990.0}});
    std::unique_ptr<ceres::CostFunction> mm(
        MaxMixturePseudorangeCost::Create(g, m.sigma_m, &mixture));
    // Both sides of the component switch.
    ExpectJacobiansMatchNumeric(*mm, {{3.0, -2.0, 0.4}, {61.0}, {29990.0}});
    ExpectJacobiansMatchNumeric(*mm, {{3.0, -2.0, 0.4}, {61.0}, {29900.0}});
    std::unique_ptr<ceres::CostFunction> rs(
        MaxMixturePseudorangeCost::Create(g, m.sigma_m, &robust));
    ExpectJacobiansMatchNumeric(*rs, {{3.0, -2.0, 0.4}, {61.0}, {29990.0}});
  }
  std::unique_ptr<ceres::CostFunction> clock(ClockDriftCost::Create(0.2, 0.1));
  ExpectJacobiansMatchNumeric(*clock, {{100.0}, {90.0}, {-50.0}});
}

TEST(PseudorangeCostTest, ClockDriftAndMaxMixtureByHand) {
  std::unique_ptr<ceres::CostFunction> clock(ClockDriftCost::Create(0.2, 0.1));
  double c0 = 100.0, c1 = 90.5, d0 = -50.0, r;
  const double* p[3] = {&c0, &c1, &d0};
  ASSERT_TRUE(clock->Evaluate(p, &r, nullptr));
  EXPECT_NEAR(r, (90.5 - 100.0 + 10.0) / 0.1, 1e-9);  // 5

  // A range 60 m long: NLOS component, r0 = (60 - 20) / 30, and r1 from
  // the weights: c1 - c0 = -log(0.4 / 30) + log(0.6 / 1).
  Scenario s = MakeScenario(1, -1, 0.0, 0.0);
  const PseudorangeEpochInputs& ep = s.inputs.epochs[0];
  PseudorangeMeasurement m = ep.ranges[0];
  m.sigma_m = 1.0;
  m.range_m += 60.0;
  const Eigen::Vector2d shift(0.0, 0.0);
  const auto g = PseudorangeGeometry::Make(ep, m, shift);
  MixtureState mixture;
  std::unique_ptr<ceres::CostFunction> mm(
      MaxMixturePseudorangeCost::Create(g, m.sigma_m, &mixture));
  double pose[3] = {s.truth_local[0].x(), s.truth_local[0].y(), 0.0};
  double h = 60.0, clk = s.gps_clock_m[0];
  const double* q[3] = {pose, &h, &clk};
  double res[2];
  ASSERT_TRUE(mm->Evaluate(q, res, nullptr));
  EXPECT_NEAR(res[0], 40.0 / 30.0, 1e-3);
  EXPECT_NEAR(res[1],
              std::sqrt(2.0 * (-std::log(0.4 / 30.0) + std::log(0.6 / 1.0))),
              1e-9);
}

TEST(DcsLossTest, ContinuousWithTheRightSlope) {
  const DcsLoss loss(2.0);
  double lo[3], hi[3];
  loss.Evaluate(2.0 - 1e-9, lo);
  loss.Evaluate(2.0 + 1e-9, hi);
  EXPECT_NEAR(lo[0], hi[0], 1e-8);
  EXPECT_NEAR(lo[1], hi[1], 1e-8);
  for (double s : {0.5, 3.0, 10.0, 100.0}) {
    double r[3], rp[3], rm[3];
    loss.Evaluate(s, r);
    loss.Evaluate(s + 1e-6, rp);
    loss.Evaluate(s - 1e-6, rm);
    EXPECT_NEAR(r[1], (rp[0] - rm[0]) / 2e-6, 1e-6);
    EXPECT_NEAR(r[2], (rp[1] - rm[1]) / 2e-6, 1e-5);
    // The DCS weight: rho' = min(1, 2 phi / (phi + s))^2.
    const double scale = std::min(1.0, 4.0 / (2.0 + s));
    EXPECT_NEAR(r[1], scale * scale, 1e-12);
  }
}

TEST(TightCouplingTest, RecoversPositionAndClocks) {
  Scenario s = MakeScenario(30, -1, 0.0);
  const TightOptions o = OptionsWith(PseudorangeErrorModel::kGaussian);
  TightReport report;
  const SolverReport r = SolveGlobal(&s, o, &report);
  ASSERT_TRUE(r.usable) << r.message;
  EXPECT_LT(MaxHorizontalError(s, s.graph), 0.3);
  ASSERT_EQ(report.states.size(), 30u);
  for (int k = 0; k < 30; ++k) {
    EXPECT_NEAR(ClockOf(report.states[k], kGps), s.gps_clock_m[k], 0.5) << k;
    EXPECT_NEAR(
        ClockOf(report.states[k], kGlonass) - ClockOf(report.states[k], kGps),
        s.isb_m, 0.5)
        << k;
    EXPECT_NEAR(report.states[k].drift_mps, -50.0, 0.5) << k;
    EXPECT_NEAR(report.states[k].height_m, 60.0, 0.8) << k;
  }
}

TEST(TightCouplingTest, MixturePicksTheReflectedComponentForPlanted60m) {
  Scenario gauss = MakeScenario(30, 2, 60.0);
  const TightOptions og = OptionsWith(PseudorangeErrorModel::kGaussian);
  SolveGlobal(&gauss, og, nullptr);
  const double gauss_error = MaxHorizontalError(gauss, gauss.graph);

  Scenario s = MakeScenario(30, 2, 60.0);
  TightOptions o;  // max-mixture, self-tuning
  TightReport report;
  const SolverReport r = SolveGlobal(&s, o, &report);
  ASSERT_TRUE(r.usable) << r.message;
  const double mixture_error = MaxHorizontalError(s, s.graph);
  EXPECT_GT(gauss_error, 3.0);  // the reflection drags least squares off
  EXPECT_LT(mixture_error, 0.3);
  // Every range of the reflected satellite is NLOS, every other LOS.
  ASSERT_EQ(report.residual_m.size(), 30u * 9u);
  for (int k = 0; k < 30; ++k) {
    for (int i = 0; i < 9; ++i) {
      const double e = report.residual_m[k * 9 + i];
      EXPECT_EQ(BestComponent(report.mixture, e, 0.5), i == 2 ? 1 : 0)
          << "epoch " << k << " sat " << i << " e " << e;
    }
  }
  EXPECT_NEAR(report.mixture.nlos_mean_m, 60.0, 1.0);
  EXPECT_NEAR(report.nlos_share, 1.0 / 9.0, 1e-9);
}

TEST(TightCouplingTest, RobustKernelsBeatLeastSquaresOnTheReflection) {
  for (auto model :
       {PseudorangeErrorModel::kHuber, PseudorangeErrorModel::kCauchy,
        PseudorangeErrorModel::kDcs}) {
    Scenario s = MakeScenario(30, 2, 60.0);
    const TightOptions o = OptionsWith(model);
    const SolverReport r = SolveGlobal(&s, o, nullptr);
    ASSERT_TRUE(r.usable);
    // Huber still gives a reflection a linear pull; the redescending
    // kernels ignore it.
    EXPECT_LT(MaxHorizontalError(s, s.graph),
              model == PseudorangeErrorModel::kHuber ? 2.0 : 0.3)
        << PseudorangeErrorModelName(model);
  }
}

TEST(TightCouplingTest, OnlineWindowTracksWithoutLookAhead) {
  Scenario s = MakeScenario(40, 2, 60.0);
  TightOptions o;
  o.window_s = 10.0;
  TightReport report;
  const HoppingResult h = RunOnline(s, o, &report);
  EXPECT_EQ(h.updates, 40);
  EXPECT_EQ(h.unusable_iterations, 0);
  ExpectOnlineTracks(s, h, /*first_epoch=*/5);
  // The online pose at epoch 20 does not depend on data after it.
  ExpectNoLookAhead(s, o, h, /*last_epoch=*/20);
}

// Issue 18: the max-sum-mixture (--pr_error msm) finds the planted 60 m
// reflection globally as the max-mixture does.
TEST(TightCouplingTest, MaxSumMixtureGlobalClassifiesThePlanted60m) {
  Scenario s = MakeScenario(30, 2, 60.0);
  const TightOptions o = OptionsWith(PseudorangeErrorModel::kMaxSumMixture);
  TightReport report;
  const SolverReport r = SolveGlobal(&s, o, &report);
  ASSERT_TRUE(r.usable) << r.message;
  EXPECT_LT(MaxHorizontalError(s, s.graph), 0.3);
  EXPECT_NEAR(report.mixture.nlos_mean_m, 60.0, 1.0);
  EXPECT_NEAR(report.nlos_share, 1.0 / 9.0, 1e-9);
}

// Issue 18, third attempt: the variational K-component mixture
// (--pr_mixture_tuning vbi) finds the planted 60 m reflection globally: its
// LOS component is component 0 at mean 0, the reflected satellite's ranges
// are best explained by a component near +60 m, every other range by LOS.
TEST(TightCouplingTest, VbiMixtureGlobalClassifiesThePlanted60m) {
  for (const bool incremental : {false, true}) {
    Scenario s = MakeScenario(30, 2, 60.0);
    TightOptions o = OptionsWith(PseudorangeErrorModel::kMaxSumMixture);
    o.mixture_tuning = MixtureTuning::kVbi;
    o.vbi.incremental = incremental;
    TightReport report;
    const SolverReport r = SolveGlobal(&s, o, &report);
    ASSERT_TRUE(r.usable) << r.message;
    EXPECT_LT(MaxHorizontalError(s, s.graph), 0.3) << incremental;
    ASSERT_FALSE(report.components.empty());
    EXPECT_EQ(report.components[0].mean_m, 0.0);
    const int k60 = BestComponent(report.components, 60.0);
    EXPECT_NE(k60, 0);
    EXPECT_NEAR(report.components[k60].mean_m, 60.0, 2.0) << incremental;
    EXPECT_NEAR(report.nlos_share, 1.0 / 9.0, 1e-9) << incremental;
  }
}

TEST(TightCouplingTest, MixtureTuningParsesAndVbiOptionsAreChecked) {
  EXPECT_EQ(*ParseMixtureTuning("vbi"), MixtureTuning::kVbi);
  EXPECT_EQ(*ParseMixtureTuning("em"), MixtureTuning::kEm);
  const auto bad = ParseMixtureTuning("vb");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("em|vbi"), std::string::npos);
  TightOptions o;
  o.vbi.components = 11;
  ExpectInvalid(o, "components");
}

// ... and online (incremental, 10 s window) it tracks without look-ahead.
TEST(TightCouplingTest, VbiMixtureOnlineTracksWithoutLookAhead) {
  Scenario s = MakeScenario(40, 2, 60.0);
  TightOptions o = OptionsWith(PseudorangeErrorModel::kMaxSumMixture);
  o.mixture_tuning = MixtureTuning::kVbi;
  o.vbi.incremental = true;
  o.window_s = 10.0;
  TightReport report;
  const HoppingResult h = RunOnline(s, o, &report);
  EXPECT_EQ(h.updates, 40);
  ExpectOnlineTracks(s, h, /*first_epoch=*/5);
  EXPECT_NEAR(report.nlos_share, 1.0 / 9.0, 1e-9);
  ExpectNoLookAhead(s, o, h, /*last_epoch=*/20);
}

// Issue 18's online options: msm with refit rounds, per-satellite
// persistence, the lock-loss check (0.95 > the 8/9 LOS share: it fires at
// every update after the start; 0.5: never) and the lagged output track the
// drive, without look-ahead.
TEST(TightCouplingTest, OnlineMsmLockCheckAndLaggedOutputTrack) {
  Scenario s = MakeScenario(40, 2, 60.0);
  TightOptions o = OptionsWith(PseudorangeErrorModel::kMaxSumMixture);
  o.online_self_tune_rounds = 2;
  o.output_lag_s = 3.0;
  o.persist_odds = 10.0;  // per-satellite persistence, too
  for (const double share : {0.5, 0.95}) {
    SCOPED_TRACE(::testing::Message() << "share " << share);
    o.lock_los_share_min = share;
    TightReport report;
    const HoppingResult h = RunOnline(s, o, &report);
    EXPECT_EQ(h.updates, 40);
    EXPECT_EQ(h.unusable_iterations, 0);
    // The start is in the window for the first 10 updates (the Cauchy
    // stage runs anyway there; no check).
    if (share == 0.5) {
      EXPECT_EQ(report.lock_losses, 0);
    } else {
      EXPECT_EQ(report.lock_losses, 40 - 10);
    }
    ExpectOnlineTracks(s, h, /*first_epoch=*/5);
    ExpectNoLookAhead(s, o, h, /*last_epoch=*/20);
  }
}

// The lagged output is the anchor's estimate carried by the raw odometry.
// Noise-free ranges and exact odometry (10 m east per epoch): the window's
// estimates converge on the truth, so the node 3 s back plus 3 odometry
// steps must land on the newest node's estimate (a missing or doubled step
// would be 10 m off), and the lag must not change the window itself.
TEST(TightCouplingTest, LaggedOutputIsTheAnchorPlusOdometry) {
  Scenario s = MakeScenario(20, -1, 0.0, 0.0);
  TightOptions o;
  o.output_lag_s = 3.0;
  const HoppingResult lagged = RunOnline(s, o, nullptr, /*start_yaw_rad=*/0.0);
  o.output_lag_s = 0.0;
  const HoppingResult plain = RunOnline(s, o, nullptr, /*start_yaw_rad=*/0.0);
  for (int k = 0; k < 20; ++k)
    EXPECT_EQ(lagged.window_final[k].x_m, plain.window_final[k].x_m) << k;
  for (int k = 4; k < 20; ++k) {
    EXPECT_NEAR(lagged.online[k].x_m, plain.online[k].x_m, 1e-3) << k;
    EXPECT_NEAR(lagged.online[k].y_m, plain.online[k].y_m, 1e-3) << k;
    EXPECT_NEAR(plain.online[k].x_m, s.truth_local[k].x(), 1e-2) << k;
  }
}

// The marginalising window (no node held fixed, the leaving states folded
// into a prior) tracks the reflected-satellite drive as the fixed-anchor one
// does, and its prior is what keeps it there: no failure to linearise.
TEST(TightCouplingTest, MarginalizedWindowTracks) {
  Scenario s = MakeScenario(60, 2, 60.0);
  TightOptions o;
  o.window_s = 5.0;
  o.marginalize = true;
  const HoppingResult h = RunOnline(s, o, nullptr);
  EXPECT_EQ(h.marginalization_failures, 0);
  EXPECT_EQ(h.unusable_iterations, 0);
  ExpectOnlineTracks(s, h, /*first_epoch=*/5);
}

// The range gate in the online window: the planted +60 m reflection is
// rejected before it enters (it disagrees with the odometry's prediction),
// the line-of-sight ranges are kept, the window tracks, and the online pose
// still does not look ahead.
TEST(TightCouplingTest, RangeGateRejectsThePlantedReflectionOnline) {
  Scenario s = MakeScenario(40, 2, 60.0);
  TightOptions o;
  o.window_s = 10.0;
  o.gate.enabled = true;
  o.gate_settle_s = 5.0;
  TightReport report;
  const HoppingResult h = RunOnline(s, o, &report);
  EXPECT_EQ(h.unusable_iterations, 0);
  // Epochs 5..39 are gated: 35 x 9 ranges; satellite 2 fails each time
  // (35), a noisy LOS range at most rarely.
  EXPECT_EQ(report.gate.ranges, 35 * 9);
  EXPECT_GE(report.gate.rejected, 35);
  EXPECT_LE(report.gate.rejected, 38);
  EXPECT_EQ(report.gate.fallbacks, 0);
  ExpectOnlineTracks(s, h, /*first_epoch=*/5);
  ExpectNoLookAhead(s, o, h, /*last_epoch=*/20);
}

// The time-differenced gate: a reflection that appears at epoch 20 (+60 m
// on satellite 2) is a jump in the range change the odometry does not
// explain; with a long hold the satellite stays out from then on.
TEST(TightCouplingTest, DifferencedGateCatchesAReflectionThatAppears) {
  Scenario s = MakeScenario(40, -1, 0.0);
  for (int k = 20; k < 40; ++k) s.inputs.epochs[k].ranges[2].range_m += 60.0;
  TightOptions o;
  o.gate.enabled = true;
  o.gate.hold_s = 100.0;
  o.gate_settle_s = 5.0;
  o.gate_time_differenced = true;
  TightReport report;
  const HoppingResult h = RunOnline(s, o, &report);
  // Epoch 20's jump is rejected, epochs 21..39 are held; of the 34 x 9
  // gated LOS range changes (noise 0.42 m) a few fail the 3-sigma bound.
  EXPECT_GE(report.gate.rejected, 1);
  EXPECT_LE(report.gate.rejected, 8);
  EXPECT_GE(report.gate.held, 19);
  ExpectOnlineTracks(s, h, /*first_epoch=*/5);
}

// The online window on the one engine holds the global problem's factors:
// with a window longer than the drive (nothing leaves, nothing is fixed),
// least squares and enough iterations per update, the last update's pose
// and clocks are the global solve's (Ceres LM on the same factors), up to
// the start's weak pose prior (1 km, 0.2 rad) that only the online window
// has.
TEST(TightCouplingTest, OnlineWindowOverTheWholeDriveIsTheGlobalSolve) {
  Scenario s = MakeScenario(30, -1, 0.0);
  TightOptions o = OptionsWith(PseudorangeErrorModel::kGaussian);
  o.window_s = 1000.0;
  o.max_iterations_online = 50;
  TightReport online_report, global_report;
  const HoppingResult h = RunOnline(s, o, &online_report);
  EXPECT_EQ(h.unusable_iterations, 0);
  PoseGraph g = s.graph;
  SolverOptions so;
  so.function_tolerance = 1e-12;
  so.step_tolerance = 1e-12;
  const SolverReport r = SolveTightGlobal(s.inputs, o, so, &g, &global_report);
  ASSERT_TRUE(r.usable) << r.message;
  const Pose2& last = g.nodes[g.vehicle_nodes[29]].world_T_node;
  EXPECT_NEAR(h.online[29].x_m, last.x_m, 1e-3);
  EXPECT_NEAR(h.online[29].y_m, last.y_m, 1e-3);
  EXPECT_NEAR(h.online[29].yaw_rad, last.yaw_rad, 1e-4);
  EXPECT_NEAR(ClockOf(online_report.states[29], kGps),
              ClockOf(global_report.states[29], kGps), 1e-3);
  EXPECT_NEAR(online_report.states[29].height_m,
              global_report.states[29].height_m, 1e-3);
  // And both are right (0.3 m range noise).
  EXPECT_LT(std::hypot(last.x_m - s.truth_local[29].x(),
                       last.y_m - s.truth_local[29].y()),
            0.5);
}

// Issue 18, third attempt: libRSF's clock model (ClockModel::kIsb), one
// receiver clock per epoch and one constant GLONASS - GPS bias. The
// scenario's clocks are exactly that (GPS 30 km - 50 m/s t, GLONASS + a
// planted ISB), and its constant drift is what the constant-drift link
// expects.
TEST(TightCouplingTest, IsbClockModelRecoversThePlantedIsbGlobally) {
  for (double isb_m : {7.0, -25.0}) {
    Scenario s = MakeScenario(30, -1, 0.0);
    // Re-plant the ISB (the ranges were made with s.isb_m = 7 m).
    for (auto& ep : s.inputs.epochs)
      for (auto& m : ep.ranges)
        if (m.system == kGlonass) m.range_m += isb_m - s.isb_m;
    TightOptions o = OptionsWith(PseudorangeErrorModel::kGaussian);
    o.clock_model = ClockModel::kIsb;
    TightReport report;
    const SolverReport r = SolveGlobal(&s, o, &report);
    ASSERT_TRUE(r.usable) << r.message;
    EXPECT_LT(MaxHorizontalError(s, s.graph), 0.3) << isb_m;
    EXPECT_EQ(report.isb_reference_system, kGps);
    ASSERT_EQ(report.isb_m.size(), 1u);
    EXPECT_EQ(report.isb_m[0].first, kGlonass);
    EXPECT_NEAR(report.isb_m[0].second, isb_m, 0.1) << isb_m;
    for (int k = 0; k < 30; ++k) {
      EXPECT_NEAR(ClockOf(report.states[k], kGps), s.gps_clock_m[k], 0.5) << k;
      // Each system's reported clock is the receiver clock plus its ISB.
      EXPECT_NEAR(
          ClockOf(report.states[k], kGlonass) - ClockOf(report.states[k], kGps),
          report.isb_m[0].second, 1e-9)
          << k;
      EXPECT_NEAR(report.states[k].drift_mps, -50.0, 0.2) << k;
    }
    // libRSF's prior, N(0, 0.5 m), against 90 GLONASS ranges of sigma 0.5 m
    // (less what the clock and the geometry take) pulls the estimate about
    // 2 % towards 0 (measured: -25 m -> -24.47 m).
    PoseGraph g = MakeScenario(30, -1, 0.0).graph;
    o.isb_sigma_m = 0.5;
    TightReport tight_prior;
    ASSERT_TRUE(SolveTightGlobal(s.inputs, o, SolverOptions(), &g, &tight_prior)
                    .usable);
    const double pull = tight_prior.isb_m[0].second - isb_m;
    EXPECT_LT(pull * isb_m, 0.0) << "towards 0: " << pull;
    EXPECT_LT(std::abs(pull), 0.03 * std::abs(isb_m)) << pull;
    EXPECT_GT(std::abs(pull), 0.01 * std::abs(isb_m)) << pull;
  }
}

// ClockModel::kIsbPerSatellite: each GLONASS satellite (6, 7, 8) its own
// constant bias, as a receiver's inter-frequency biases make them. Planted
// 7 m +- 4 m, they are recovered one by one and the track stays within
// 0.3 m; the one system bias of kIsb cannot take them (its average, 7 m,
// roughly, and a worse track: the test fails if the model ignores the
// satellite).
TEST(TightCouplingTest, PerSatelliteIsbRecoversPlantedGlonassBiases) {
  Scenario s = MakeScenario(30, -1, 0.0);
  const double planted[9] = {0, 0, 0, 0, 0, 0, 3.0, 7.0, 11.0};
  for (auto& ep : s.inputs.epochs)
    for (auto& m : ep.ranges)
      if (m.system == kGlonass) m.range_m += planted[m.sat_id] - s.isb_m;
  TightOptions o = OptionsWith(PseudorangeErrorModel::kGaussian);
  o.clock_model = ClockModel::kIsbPerSatellite;
  TightReport report;
  ASSERT_TRUE(SolveGlobal(&s, o, &report).usable);
  const double per_satellite_error_m = MaxHorizontalError(s, s.graph);
  EXPECT_LT(per_satellite_error_m, 0.3);
  EXPECT_EQ(report.isb_reference_system, kGps);
  ASSERT_EQ(report.isb_m.size(), 3u);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(report.isb_m[j].first, 10000 * kGlonass + 6 + j);
    EXPECT_NEAR(report.isb_m[j].second, planted[6 + j], 0.15) << j;
  }
  // The system clock reported for GLONASS: receiver clock + the mean bias.
  EXPECT_NEAR(
      ClockOf(report.states[10], kGlonass) - ClockOf(report.states[10], kGps),
      7.0, 0.15);
  Scenario one = MakeScenario(30, -1, 0.0);
  one.inputs = s.inputs;
  o.clock_model = ClockModel::kIsb;
  TightReport system_report;
  ASSERT_TRUE(SolveGlobal(&one, o, &system_report).usable);
  ASSERT_EQ(system_report.isb_m.size(), 1u);
  EXPECT_NEAR(system_report.isb_m[0].second, 7.0, 1.0);
  EXPECT_GT(MaxHorizontalError(one, one.graph), per_satellite_error_m + 0.2);
}

// Online, the ISB state stays in the window for the whole drive: with the
// marginalised prior the information of the epochs that left is kept, so
// a 5 s window ends with the ISB of the whole drive; the window tracks, and
// does not look ahead. With a planted reflection on a GPS satellite and the
// default mixture.
TEST(TightCouplingTest, IsbClockModelOnlineKeepsTheIsbThroughTheWindow) {
  Scenario s = MakeScenario(60, 2, 60.0);
  for (bool marginalize : {true, false}) {
    SCOPED_TRACE(::testing::Message() << "marginalize " << marginalize);
    TightOptions o;
    o.clock_model = ClockModel::kIsb;
    o.window_s = 5.0;
    o.marginalize = marginalize;
    TightReport report;
    const HoppingResult h = RunOnline(s, o, &report);
    EXPECT_EQ(h.marginalization_failures, 0);
    EXPECT_EQ(h.unusable_iterations, 0);
    ExpectOnlineTracks(s, h, /*first_epoch=*/5);
    ASSERT_EQ(report.isb_m.size(), 1u);
    // Copy-and-fix keeps only the window's information on the ISB (5 s of
    // GLONASS ranges, with the prior); the marginalised prior keeps all of
    // it.
    EXPECT_NEAR(report.isb_m[0].second, s.isb_m, marginalize ? 0.15 : 1.0)
        << "marginalize " << marginalize;
    EXPECT_NEAR(report.states[59].drift_mps, -50.0, 0.2);
    if (!marginalize) continue;
    ExpectNoLookAhead(s, o, h, /*last_epoch=*/30);
  }
}

// The option's checks and names.
TEST(TightCouplingTest, ClockModelParsesAndValidates) {
  EXPECT_EQ(*ParseClockModel("isb"), ClockModel::kIsb);
  EXPECT_EQ(*ParseClockModel("per_system"), ClockModel::kPerSystem);
  EXPECT_EQ(ClockModelName(ClockModel::kIsb), "isb");
  EXPECT_EQ(*ParseClockModel("isb_sat"), ClockModel::kIsbPerSatellite);
  EXPECT_EQ(ClockModelName(ClockModel::kIsbPerSatellite), "isb_sat");
  const StatusOr<ClockModel> bad = ParseClockModel("one");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("per_system|isb|isb_sat"),
            std::string::npos);
  TightOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.isb_sigma_m = 0.0;
  ExpectInvalid(o, "isb_sigma_m");
  o = TightOptions();
  o.clock_step_sigma_m = -1.0;
  ExpectInvalid(o, "clock_step_sigma_m");
  o = TightOptions();
  o.drift_step_sigma_mps = 1e9;
  ExpectInvalid(o, "drift_step_sigma_mps");
}

}  // namespace
}  // namespace pgloc
