// The max-sum-mixture pseudorange factor (solve/factors/
// max_sum_mixture_pseudorange_factor.h): 0.5 |r|^2 is the mixture's exact
// -log p(e) up to the header's constant, its gradient is the
// responsibility-weighted pull of all components, the Jacobians match
// central differences, and the Cauchy stage is the max-mixture's.
#include "solve/factors/max_sum_mixture_pseudorange_factor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "factor_test_util.h"
#include "solve/factors/max_mixture_pseudorange_factor.h"

namespace pgloc {
namespace {

using testing_util::Evaluate;
using testing_util::ExpectJacobiansMatchNumeric;
using testing_util::ExpectSameAs;
using testing_util::ExpectSameMaxSumResiduals;
using testing_util::MixtureNegLogP;
using testing_util::TiltedSatelliteGeometry;

MixtureState State(double outlier_weight) {
  MixtureState s;
  s.mixture.los_weight = 0.7;
  s.mixture.los_scale = 1.5;
  s.mixture.nlos_mean_m = 12.0;
  s.mixture.nlos_sigma_m = 6.0;
  s.outlier_weight = outlier_weight;
  s.outlier_sigma_m = 80.0;
  return s;
}

// The components of State() for a range of sigma sigma_i: weight, mean,
// sigma.
std::vector<MixtureComponent> Components(const MixtureState& st,
                                         double sigma_i) {
  const double wo = st.outlier_weight;
  std::vector<MixtureComponent> c = {
      {(1 - wo) * st.mixture.los_weight, 0.0, st.mixture.los_scale * sigma_i},
      {(1 - wo) * (1 - st.mixture.los_weight), st.mixture.nlos_mean_m,
       st.mixture.nlos_sigma_m}};
  if (wo > 0) c.push_back({wo, 0.0, st.outlier_sigma_m});
  return c;
}

TEST(MaxSumMixtureFactorTest, HalfSquaredNormIsTheExactNegLogLikelihood) {
  const double sigma_i = 2.0;
  for (const double wo : {0.0, 0.05}) {
    const MixtureState st = State(wo);
    const std::vector<MixtureComponent> comps = Components(st, sigma_i);
    double c_min = 1e300;
    for (const MixtureComponent& c : comps)
      c_min = std::min(c_min, -std::log(c.weight / c.sigma_m));
    const double constant = std::log(double(comps.size())) - c_min;
    for (const double e :
         {-40.0, -5.0, 0.0, 0.5, 3.0, 6.0, 9.0, 12.0, 20.0, 60.0, 250.0}) {
      double r[2], dr[2];
      MaxSumMixtureResidual(st, e, sigma_i, r, dr);
      EXPECT_GE(r[1], 0.0);
      // -log p and d(-log p)/de = -(dp/de) / p from the density.
      double nll, dnll;
      MixtureNegLogP(comps, e, &nll, &dnll);
      EXPECT_NEAR(0.5 * (r[0] * r[0] + r[1] * r[1]), nll + constant,
                  1e-9 * (1.0 + nll))
          << "e " << e << " outlier weight " << wo;
      // The gradient of 0.5 |r|^2 is that of -log p: every component
      // pulls by its responsibility (a max-mixture's only its chosen one).
      if (r[1] > 1e-6) {
        EXPECT_NEAR(r[0] * dr[0] + r[1] * dr[1], dnll,
                    1e-7 * (1.0 + std::abs(dnll)))
            << "e " << e;
      }
    }
  }
}

TEST(MaxSumMixtureFactorTest, BetweenTheComponentsBothPull) {
  // At e = 6 m (LOS sigma 3 m, NLOS 12 +- 6 m) the max-mixture follows one
  // component only; the max-sum-mixture's gradient is smaller than the LOS
  // one's alone (the NLOS component pulls the other way).
  const MixtureState st = State(0.0);
  double r[2], dr[2];
  MaxSumMixtureResidual(st, 6.0, 2.0, r, dr);
  const double g = r[0] * dr[0] + r[1] * dr[1];
  const double g_los = 6.0 / (3.0 * 3.0);
  EXPECT_GT(g, 0.0);
  EXPECT_LT(g, 0.8 * g_los);
  // In the LOS component's domain (e = -6 m, NLOS responsibility 0.017)
  // the pull is nearly the LOS one alone.
  MaxSumMixtureResidual(st, -6.0, 2.0, r, dr);
  EXPECT_NEAR(r[0] * dr[0] + r[1] * dr[1], -6.0 / 9.0, 5e-3);
}

// The per-range prior odds (TightOptions::persist_odds) act as a changed
// LOS weight: odds 3 on w = 0.7 is w' = 2.1 / 2.4.
TEST(MaxSumMixtureFactorTest, LosOddsScaleTheLosWeight) {
  const MixtureState st = State(0.0);
  MixtureState shifted = st;
  shifted.mixture.los_weight = 2.1 / 2.4;
  ExpectSameMaxSumResiduals(st, /*los_odds=*/3.0, shifted, {0.0, 6.0, 15.0},
                            /*sigma_i_m=*/2.0);
  // Through the cost function: odds read at every evaluation.
  const PseudorangeGeometry g = TiltedSatelliteGeometry(/*clock_m=*/7.0);
  double odds = 1.0;
  std::unique_ptr<ceres::CostFunction> f(
      MaxSumMixturePseudorangeCost::Create(g, 2.0, &st, &odds));
  const std::vector<std::vector<double>> p = {{10.0, -5.0, 0.3}, {40.0}, {1.0}};
  const double r1_plain = Evaluate(*f, p).residuals[1];
  odds = 3.0;
  double r[2], dr[2];
  MaxSumMixtureResidual(st, 6.0, 2.0, r, dr, 3.0);
  EXPECT_NEAR(Evaluate(*f, p).residuals[1], r[1], 1e-6);
  EXPECT_GT(std::abs(r[1] - r1_plain), 1e-3);
}

TEST(MaxSumMixtureFactorTest, JacobiansMatchCentralDifferences) {
  const PseudorangeGeometry g = TiltedSatelliteGeometry(/*clock_m=*/7.0);
  for (const double wo : {0.0, 0.05}) {
    MixtureState st = State(wo);
    std::unique_ptr<ceres::CostFunction> f(
        MaxSumMixturePseudorangeCost::Create(g, 2.0, &st));
    // Clocks giving e = 7 - clock: LOS, between, NLOS, far.
    for (const double clock : {6.5, 2.0, -5.0, -60.0}) {
      const std::vector<std::vector<double>> p = {
          {10.0, -5.0, 0.3}, {40.0}, {clock}};
      const testing_util::Evaluation ev = Evaluate(*f, p);
      double r[2], dr[2];
      MaxSumMixtureResidual(st, 7.0 - clock, 2.0, r, dr);
      EXPECT_NEAR(ev.residuals[0], r[0], 1e-6);
      EXPECT_NEAR(ev.residuals[1], r[1], 1e-6);
      ExpectJacobiansMatchNumeric(*f, p, 1e-5, 1e-4);
      // de/dclock = -1.
      EXPECT_NEAR(ev.jacobians[2][0], -dr[0], 1e-12);
      EXPECT_NEAR(ev.jacobians[2][1], -dr[1], 1e-12);
    }
  }
}

TEST(MaxSumMixtureFactorTest, CauchyStageIsTheMaxMixtures) {
  const PseudorangeGeometry g = TiltedSatelliteGeometry(/*clock_m=*/7.0);
  MixtureState st = State(0.0);
  st.robust_stage = true;
  std::unique_ptr<ceres::CostFunction> f(
      MaxSumMixturePseudorangeCost::Create(g, 2.0, &st));
  std::unique_ptr<ceres::CostFunction> mm(
      MaxMixturePseudorangeCost::Create(g, 2.0, &st));
  for (const double clock : {7.0, 2.0, -53.0})
    ExpectSameAs(*f, *mm, {{12.0, -3.0, 0.1}, {38.0}, {clock}}, 0.0, 0.0);
}

}  // namespace
}  // namespace pgloc
