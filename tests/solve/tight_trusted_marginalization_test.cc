// Issue 18, fifth attempt: "marginalise only what is trusted". The online
// window's slide classifies each leaving range at the window's estimate
// (TightOptions::fold_rule, TrustedForFold) and folds only the trusted ones
// (FoldTerms). Tested here: the rules; that FoldTerms with weight 1 is the
// fold of before bit for bit (the option off changes nothing) and that a
// weight scales a term's information; that on a small epoch the planted
// reflected range is the one the mixture rule leaves out, and that the
// prior built without it is centred on the truth while folding it shifts
// the prior; and, through RunTightOnline, that with the option off every
// leaving range is folded unclassified, and with it on the planted
// satellite's ranges are left out and the window still tracks. And the
// diagnostics on what the prior carries: IntegrateOut, AddRandomWalk (against
// the grown covariance), and online with the clock states out of the prior or a
// walk on its ISB.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "gnss/nlos_mixture.h"
#include "solve/factors/max_mixture_pseudorange_factor.h"
#include "solve/factors/relative_pose_factor.h"
#include "solve/factors/scalar_difference_factor.h"
#include "solve/marginalization.h"
#include "solve/pose2_manifold.h"
#include "solve/tight_coupling.h"
#include "tight_scenario.h"

namespace pgloc {
namespace {

using testing_util::ExpectInvalid;
using testing_util::ExpectOnlineTracks;
using testing_util::RunOnline;

TEST(TrustedFoldTest, RulesAndOptions) {
  // kAll trusts everything, kLos follows the mixture, kChi2 bounds
  // (e / sigma)^2 on both sides (inclusive).
  EXPECT_TRUE(TrustedForFold(FoldRule::kAll, 9.0, 1e3, 1.0, false));
  EXPECT_TRUE(TrustedForFold(FoldRule::kLos, 9.0, 1e3, 1.0, true));
  EXPECT_FALSE(TrustedForFold(FoldRule::kLos, 9.0, 0.0, 1.0, false));
  EXPECT_TRUE(TrustedForFold(FoldRule::kChi2, 9.0, 1.5, 0.5, false));
  EXPECT_FALSE(TrustedForFold(FoldRule::kChi2, 9.0, 1.51, 0.5, true));
  EXPECT_FALSE(TrustedForFold(FoldRule::kChi2, 9.0, -1.51, 0.5, true));
  EXPECT_TRUE(TrustedForFold(FoldRule::kChi2, 25.0, -2.5, 0.5, false));
  for (const char* name : {"all", "los", "chi2"}) {
    auto r = ParseFoldRule(name);
    ASSERT_TRUE(r.ok()) << name;
    EXPECT_EQ(FoldRuleName(*r), name);
  }
  auto bad = ParseFoldRule("trusted");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("all|los|chi2"), std::string::npos);
  TightOptions o;
  EXPECT_EQ(o.fold_rule, FoldRule::kAll);  // off by default
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.fold_untrusted_weight = 1.5;
  ExpectInvalid(o, "fold_untrusted_weight");
  o = TightOptions();
  o.fold_chi2 = 0.0;
  ExpectInvalid(o, "fold_chi2");
  o = TightOptions();
  o.fold_information_scale = 0.0;
  ExpectInvalid(o, "fold_information_scale");
}

// One epoch leaving the window: pose0, height0, clock0 dropped; pose1,
// height1, clock1 kept (linked by odometry, height and clock walks). Eight
// satellites in a flat local frame (ecef_J_local = I), ranges exact at the
// truth except satellite `planted`, +40 m. Everything is at the truth.
struct Epoch {
  double pose0[3] = {0.0, 0.0, 0.0}, height0 = 0.0, clock0 = 100.0;
  double pose1[3] = {10.0, 0.0, 0.0}, height1 = 0.0, clock1 = 100.0;
  std::vector<PseudorangeGeometry> geometry;
  MixtureState mixture;
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  static constexpr double kSigmaM = 0.5;
};

Epoch MakeEpoch(int planted) {
  Epoch ep;
  ep.mixture.mixture.los_weight = 0.9;
  ep.mixture.mixture.nlos_mean_m = 5.0;
  ep.mixture.mixture.nlos_sigma_m = 5.0;
  for (int i = 0; i < 8; ++i) {
    PseudorangeGeometry g;
    g.sat_minus_ref_m =
        testing_util::kSatelliteDistanceM * testing_util::SkyDirectionEnu(i);
    g.ecef_J_local = Eigen::Matrix3d::Identity();
    g.ref_local_shifted_m = Eigen::Vector3d::Zero();
    g.range_m = g.sat_minus_ref_m.norm() + ep.clock0 + (i == planted ? 40 : 0);
    ep.geometry.push_back(g);
  }
  for (const PseudorangeGeometry& g : ep.geometry)
    ep.costs.emplace_back(
        MaxMixturePseudorangeCost::Create(g, Epoch::kSigmaM, &ep.mixture));
  Eigen::Matrix3d info = Eigen::Matrix3d::Identity() * 1e2;
  info(2, 2) = 1e4;
  ep.costs.emplace_back(RelativePoseFactor::Create(Pose2(10, 0, 0), info));
  ep.costs.emplace_back(ScalarDifferenceCost::Create(0.0, 1e2));  // height
  ep.costs.emplace_back(ScalarDifferenceCost::Create(0.0, 1e2));  // clock
  return ep;
}

// The epoch's terms with the ranges of `weights` (0: left out).
std::vector<FoldTerm> Terms(Epoch* ep, const std::vector<double>& weights) {
  std::vector<FoldTerm> t;
  for (size_t i = 0; i < ep->geometry.size(); ++i) {
    if (weights[i] == 0.0) continue;
    t.push_back({ep->costs[i].get(),
                 nullptr,
                 {ep->pose0, &ep->height0, &ep->clock0},
                 weights[i]});
  }
  const size_t n = ep->geometry.size();
  t.push_back({ep->costs[n].get(), nullptr, {ep->pose0, ep->pose1}, 1.0});
  t.push_back(
      {ep->costs[n + 1].get(), nullptr, {&ep->height0, &ep->height1}, 1.0});
  t.push_back(
      {ep->costs[n + 2].get(), nullptr, {&ep->clock0, &ep->clock1}, 1.0});
  return t;
}

StatusOr<LinearSystem> Fold(Epoch* ep, const std::vector<double>& weights) {
  return FoldTerms(Terms(ep, weights), {ep->pose0, &ep->height0, &ep->clock0},
                   {ep->pose1, &ep->height1, &ep->clock1},
                   {ep->pose0, ep->pose1});
}

// The prior's mean relative to its linearisation point: -H^-1 g.
Eigen::VectorXd PriorMeanShift(const LinearSystem& s) {
  return -s.information.ldlt().solve(s.gradient);
}

TEST(TrustedFoldTest, WeightOneIsTheFoldOfBeforeBitForBit) {
  // The fold before the fifth attempt: one ceres::Problem of every leaving
  // factor, Pose2Manifold on the poses, LinearizeAndEliminate.
  Epoch ep = MakeEpoch(3);
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem p(po);
  for (const FoldTerm& t : Terms(&ep, std::vector<double>(8, 1.0)))
    p.AddResidualBlock(t.cost, nullptr, t.blocks);
  p.SetManifold(ep.pose0, new Pose2Manifold);
  p.SetManifold(ep.pose1, new Pose2Manifold);
  auto before = LinearizeAndEliminate(&p, {ep.pose0, &ep.height0, &ep.clock0},
                                      {ep.pose1, &ep.height1, &ep.clock1});
  auto now = Fold(&ep, std::vector<double>(8, 1.0));
  ASSERT_TRUE(before.ok() && now.ok());
  EXPECT_EQ(now->information, before->information);
  EXPECT_EQ(now->gradient, before->gradient);
}

// r = w (x1 - x0 - d).
class Linear : public ceres::SizedCostFunction<1, 1, 1> {
 public:
  Linear(double w, double d) : w_(w), d_(d) {}
  bool Evaluate(double const* const* x, double* r, double** j) const override {
    r[0] = w_ * (x[1][0] - x[0][0] - d_);
    if (j != nullptr) {
      if (j[0] != nullptr) j[0][0] = -w_;
      if (j[1] != nullptr) j[1][0] = w_;
    }
    return true;
  }

 private:
  double w_, d_;
};

TEST(TrustedFoldTest, WeightScalesTheTermsInformation) {
  // A term of weight w adds w J^T J and w J^T r: weight 0.25 on a factor of
  // sqrt-information 3 is the factor of sqrt-information 1.5.
  double x[3] = {0.5, 2.0, 6.5};
  Linear a(3.0, 1.0), a_half(1.5, 1.0), b(2.0, 4.0);
  auto weighted = FoldTerms(
      {{&a, nullptr, {&x[0], &x[1]}, 0.25}, {&b, nullptr, {&x[1], &x[2]}, 1.0}},
      {&x[1]}, {&x[0], &x[2]}, {});
  auto scaled = FoldTerms({{&a_half, nullptr, {&x[0], &x[1]}, 1.0},
                           {&b, nullptr, {&x[1], &x[2]}, 1.0}},
                          {&x[1]}, {&x[0], &x[2]}, {});
  ASSERT_TRUE(weighted.ok() && scaled.ok());
  EXPECT_TRUE(weighted->information.isApprox(scaled->information, 1e-12))
      << weighted->information << "\nvs\n"
      << scaled->information;
  EXPECT_TRUE(weighted->gradient.isApprox(scaled->gradient, 1e-12));
  // In series: 1 / (1/2.25 + 1/4) on the (x0, x2) difference.
  EXPECT_NEAR(weighted->information(0, 0), 1.0 / (1.0 / 2.25 + 0.25), 1e-12);
}

TEST(TrustedFoldTest, ThePlantedReflectionIsLeftOutAndThePriorStaysTrue) {
  Epoch ep = MakeEpoch(3);
  // The slide's rule at the estimate (the truth): only satellite 3 is not
  // LOS, by the mixture (kLos) and by the chi-square bound (kChi2, 9).
  std::vector<double> weights;
  for (const PseudorangeGeometry& g : ep.geometry) {
    const double e = g.Error(ep.pose0, &ep.height0, &ep.clock0);
    const double los_sigma = ep.mixture.mixture.los_scale * Epoch::kSigmaM;
    const bool los = BestComponent(ep.mixture.mixture, e, Epoch::kSigmaM) == 0;
    const bool trusted = TrustedForFold(FoldRule::kLos, 9.0, e, los_sigma, los);
    EXPECT_EQ(trusted, TrustedForFold(FoldRule::kChi2, 9.0, e, los_sigma, los));
    weights.push_back(trusted ? 1.0 : 0.0);
  }
  EXPECT_EQ(weights, std::vector<double>({1, 1, 1, 0, 1, 1, 1, 1}));
  auto trusted = Fold(&ep, weights);
  auto all = Fold(&ep, std::vector<double>(8, 1.0));
  // The prior built on an epoch that never had satellite 3.
  Epoch clean = MakeEpoch(-1);
  clean.geometry.erase(clean.geometry.begin() + 3);
  clean.costs.erase(clean.costs.begin() + 3);
  auto without = Fold(&clean, std::vector<double>(7, 1.0));
  ASSERT_TRUE(trusted.ok() && all.ok() && without.ok());
  EXPECT_TRUE(trusted->information.isApprox(without->information, 1e-12));
  EXPECT_LT((trusted->gradient - without->gradient).norm(), 1e-9);
  // Without it the prior is centred on the truth; folded, the reflection
  // moves the prior's mean of pose1 and clock1.
  const Eigen::VectorXd clean_shift = PriorMeanShift(*trusted);
  const Eigen::VectorXd wrong_shift = PriorMeanShift(*all);
  EXPECT_LT(clean_shift.norm(), 1e-9) << clean_shift.transpose();
  EXPECT_GT(wrong_shift.head<2>().norm() + std::abs(wrong_shift[4]), 0.05)
      << wrong_shift.transpose();
  // Down-weighted (kLos with weight 0.1): between the two.
  weights[3] = 0.1;
  auto soft = Fold(&ep, weights);
  ASSERT_TRUE(soft.ok());
  const double soft_shift = PriorMeanShift(*soft).norm();
  EXPECT_GT(soft_shift, 1e-6);
  EXPECT_LT(soft_shift, wrong_shift.norm());
}

TEST(TrustedFoldTest, IntegrateOutIsTheSchurComplementAndToleratesSingular) {
  LinearSystem s;
  s.information = (Eigen::Matrix3d() << 4, 1, 0, 1, 2, 0, 0, 0, 0).finished();
  s.gradient = Eigen::Vector3d(1, 2, 0);
  // Index 1 out: 4 - 1 / 2, gradient 1 - 2 / 2; index 2 carries nothing
  // (a zero block: pseudo-inverted, no CHECK).
  const LinearSystem r = IntegrateOut(s, {0});
  EXPECT_NEAR(r.information(0, 0), 3.5, 1e-12);
  EXPECT_NEAR(r.gradient[0], 0.0, 1e-12);
}

TEST(TrustedFoldTest, RandomWalkIsTheCovarianceGrown) {
  // (H^-1 + q e_i e_i^T)^-1 and the same mean: H'^-1 g' = H^-1 g.
  LinearSystem s;
  s.information =
      (Eigen::Matrix3d() << 4, 1, 0.5, 1, 3, 0.2, 0.5, 0.2, 2).finished();
  s.gradient = Eigen::Vector3d(1, -2, 0.5);
  LinearSystem w = s;
  AddRandomWalk(1, 0.7, &w);
  Eigen::Matrix3d cov = s.information.inverse();
  cov(1, 1) += 0.7;
  EXPECT_TRUE(w.information.isApprox(cov.inverse(), 1e-12))
      << w.information << "\nvs\n"
      << cov.inverse();
  EXPECT_TRUE(w.information.ldlt()
                  .solve(w.gradient)
                  .isApprox(s.information.ldlt().solve(s.gradient), 1e-12));
  LinearSystem same = s;
  AddRandomWalk(1, 0.0, &same);
  EXPECT_EQ(same.information, s.information);
}

// A flat drive (tight_scenario.h: ECEF = local, ecef_J_local = I, truth
// height 0) of `epochs` s from (500, 200) m: 8 satellites, a constant clock
// of 50 m, range noise 0.3 m (seed 5); satellite 2 reflected (+60 m)
// throughout; optionally 6 and 7 GLONASS with an inter-system bias.
testing_util::TightScenario MakeDrive(int epochs, double glonass_isb_m = 0.0) {
  testing_util::TightScenarioOptions o;
  o.epochs = epochs;
  o.geodetic = false;
  o.height_m = 0.0;
  o.satellites = 8;
  o.first_glonass = glonass_isb_m != 0.0 ? 6 : o.satellites;
  o.clock_m = 50.0;
  o.clock_drift_mps = 0.0;
  o.isb_m = glonass_isb_m;
  o.seed = 5;
  o.sat_bias_m = {0.0, 0.0, 60.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  return testing_util::MakeTightScenario(o);
}

TEST(TrustedFoldTest, OnlineWindowLeavesOutThePlantedSatellite) {
  const testing_util::TightScenario d = MakeDrive(40);
  TightOptions o;
  o.window_s = 5.0;
  ASSERT_TRUE(o.marginalize);
  TightReport all_report, los_report;
  const HoppingResult all = RunOnline(d, o, &all_report);
  // Off (kAll): every leaving range folded, none classified.
  EXPECT_EQ(all_report.fold_untrusted, 0);
  // Epochs 0..34 leave the 5 s window by the last update (35..39 stay).
  EXPECT_EQ(all_report.fold_trusted, 35 * 8);
  o.fold_rule = FoldRule::kLos;
  const HoppingResult los = RunOnline(d, o, &los_report);
  EXPECT_EQ(los.marginalization_failures, 0);
  EXPECT_EQ(los.unusable_iterations, 0);
  EXPECT_EQ(los_report.fold_trusted + los_report.fold_untrusted, 35 * 8);
  // Satellite 2's 35 leaving ranges are left out, a noisy LOS range rarely.
  EXPECT_GE(los_report.fold_untrusted, 35);
  EXPECT_LE(los_report.fold_untrusted, 38);
  ExpectOnlineTracks(d, los, /*first_epoch=*/5);
  // And it is a different prior: the tracks differ once it acts.
  double moved = 0.0;
  for (int k = 0; k < 40; ++k)
    moved = std::max(moved, std::hypot(los.online[k].x_m - all.online[k].x_m,
                                       los.online[k].y_m - all.online[k].y_m));
  EXPECT_GT(moved, 1e-6);
}

// The diagnostics on which states the prior carries: with the clock, drift
// and ISB integrated out of it (copy-and-fix's memory), or a random walk on
// its ISB, the window still tracks and finds the planted 7 m ISB from its
// own ranges.
TEST(TrustedFoldTest, PriorWithoutClockOrWithIsbWalkStillTracks) {
  const testing_util::TightScenario d = MakeDrive(40, 7.0);
  for (int variant = 0; variant < 3; ++variant) {
    SCOPED_TRACE(::testing::Message() << "variant " << variant);
    TightOptions o;
    o.window_s = 5.0;
    if (variant == 1)
      o.fold_out_clock = o.fold_out_drift = o.fold_out_isb = true;
    if (variant == 2) o.fold_isb_walk_m_per_sqrt_s = 0.3;
    TightReport report;
    const HoppingResult h = RunOnline(d, o, &report);
    EXPECT_EQ(h.marginalization_failures, 0) << variant;
    ASSERT_EQ(report.isb_m.size(), 1u);
    EXPECT_NEAR(report.isb_m[0].second, 7.0, 0.3) << variant;
    ExpectOnlineTracks(d, h, /*first_epoch=*/5);
  }
  TightOptions bad;
  bad.fold_isb_walk_m_per_sqrt_s = -0.1;
  ExpectInvalid(bad, "fold_isb_walk_m_per_sqrt_s");
}

}  // namespace
}  // namespace pgloc
