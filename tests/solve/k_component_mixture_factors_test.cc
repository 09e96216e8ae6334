// The mixture factors with K free components (MixtureState::components,
// gnss/vbi_mixture.h): the max-sum-mixture's 0.5 |r|^2 is the K-component
// mixture's exact -log p(e) up to a constant and its gradient that of
// -log p, the max-mixture picks the component of the largest weighted
// density, both Jacobians match central differences, the LOS odds act on
// component 0, and the two-component set is the LOS / NLOS pair's.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "factor_test_util.h"
#include "solve/factors/max_mixture_pseudorange_factor.h"
#include "solve/factors/max_sum_mixture_pseudorange_factor.h"

namespace pgloc {
namespace {

using testing_util::Evaluate;
using testing_util::ExpectJacobiansMatchNumeric;
using testing_util::ExpectSameMaxSumResiduals;
using testing_util::MixtureNegLogP;
using testing_util::TiltedSatelliteGeometry;

// Four components as a VB fit leaves them (LOS first, offset removed).
MixtureState FourComponents() {
  MixtureState s;
  s.components = {{0.55, 0.0, 0.8},
                  {0.25, 3.5, 4.0},
                  {0.15, 22.0, 6.0},
                  {0.05, -1.0, 60.0}};
  return s;
}

TEST(KComponentMixtureFactorTest, MaxSumIsTheExactNegLogLikelihood) {
  const MixtureState st = FourComponents();
  double offset = 0.0;
  bool first = true;
  for (const double e :
       {-150.0, -8.0, -1.0, 0.0, 0.4, 2.0, 3.5, 8.0, 15.0, 22.0, 35.0, 400.0}) {
    double r[2], dr[2], nll, dnll;
    // The range's own sigma (here 2 m) is not used by free components.
    MaxSumMixtureResidual(st, e, 2.0, r, dr);
    MixtureNegLogP(st.components, e, &nll, &dnll);
    const double half = 0.5 * (r[0] * r[0] + r[1] * r[1]);
    if (first) offset = half - nll;
    first = false;
    EXPECT_NEAR(half - nll, offset, 1e-8 * (1.0 + nll)) << "e " << e;
    if (r[1] > 1e-6) {
      EXPECT_NEAR(r[0] * dr[0] + r[1] * dr[1], dnll,
                  1e-7 * (1.0 + std::abs(dnll)))
          << "e " << e;
    }
    double r_sigma5[2], dr_sigma5[2];
    MaxSumMixtureResidual(st, e, 5.0, r_sigma5, dr_sigma5);
    EXPECT_EQ(r[0], r_sigma5[0]);
    EXPECT_EQ(r[1], r_sigma5[1]);
  }
  // The constant is log K - min_j log(s_j / w_j)... i.e. what the header
  // says: log 4 + min_j c_j with c_j = -log(w_j / s_j).
  double c_min = 1e300;
  for (const auto& c : st.components)
    c_min = std::min(c_min, -std::log(c.weight / c.sigma_m));
  EXPECT_NEAR(offset, std::log(4.0) - c_min, 1e-9);
}

TEST(KComponentMixtureFactorTest, MaxMixturePicksTheLargestDensity) {
  const PseudorangeGeometry g = TiltedSatelliteGeometry(/*clock_m=*/7.0);
  const MixtureState st = FourComponents();
  std::unique_ptr<ceres::CostFunction> f(
      MaxMixturePseudorangeCost::Create(g, 2.0, &st));
  // e = 7 - clock.
  for (const double clock : {7.0, 6.0, 2.0, -1.0, -15.0, -200.0}) {
    const double e = 7.0 - clock;
    const std::vector<std::vector<double>> p = {
        {0.0, 0.0, 0.0}, {0.0}, {clock}};
    // e at l = 0 with zero pose and height: the geometry's own error.
    double de[5];
    double* blocks[3] = {de, de + 3, de + 4};
    const double* params[3] = {p[0].data(), p[1].data(), p[2].data()};
    const double e_geo = g.ErrorAndJacobians(params, blocks, 1.0);
    const int k = BestComponent(st.components, e_geo);
    const auto& c = st.components[k];
    double c_min = 1e300;
    for (const auto& cj : st.components)
      c_min = std::min(c_min, -std::log(cj.weight / cj.sigma_m));
    const testing_util::Evaluation ev = Evaluate(*f, p);
    EXPECT_NEAR(ev.residuals[0], (e_geo - c.mean_m) / c.sigma_m, 1e-9) << e;
    EXPECT_NEAR(ev.residuals[1],
                std::sqrt(2.0 * (-std::log(c.weight / c.sigma_m) - c_min)),
                1e-9)
        << e;
  }
  // Which component: the narrow LOS one near 0, the broad one far out.
  EXPECT_EQ(BestComponent(st.components, 0.3), 0);
  EXPECT_EQ(BestComponent(st.components, 22.0), 2);
  EXPECT_EQ(BestComponent(st.components, -150.0), 3);
}

TEST(KComponentMixtureFactorTest, JacobiansMatchCentralDifferences) {
  const PseudorangeGeometry g = TiltedSatelliteGeometry(/*clock_m=*/7.0);
  for (const double wo : {0.0, 0.05}) {
    MixtureState st = FourComponents();
    // A LOS sigma of 2.5 m: with 0.8 m the central differences' roundoff
    // on a 2e7 m range (4e-9 m over 2 steps of 1e-4 m, times 1 / 0.8) is
    // above the 1e-5 tolerance.
    st.components[0].sigma_m = 2.5;
    st.outlier_weight = wo;
    st.outlier_sigma_m = 80.0;
    std::unique_ptr<ceres::CostFunction> msm(
        MaxSumMixturePseudorangeCost::Create(g, 2.0, &st));
    std::unique_ptr<ceres::CostFunction> mm(
        MaxMixturePseudorangeCost::Create(g, 2.0, &st));
    for (const double clock : {6.5, 4.0, 0.0, -13.0, -60.0}) {
      const std::vector<std::vector<double>> p = {
          {10.0, -5.0, 0.3}, {40.0}, {clock}};
      ExpectJacobiansMatchNumeric(*msm, p, 1e-5, 1e-4);
      ExpectJacobiansMatchNumeric(*mm, p, 1e-5, 1e-4);
    }
  }
}

// The LOS odds (persist_odds) act on component 0 only, the rest keeping
// their proportions: odds 3 on w0 = 0.55 is w0' = 1.65 / 2.1.
TEST(KComponentMixtureFactorTest, LosOddsActOnComponentZero) {
  const MixtureState st = FourComponents();
  MixtureState shifted = st;
  const double w0 = 1.65 / 2.1;
  const double rest = (1.0 - w0) / 0.45;
  shifted.components[0].weight = w0;
  for (size_t j = 1; j < 4; ++j) shifted.components[j].weight *= rest;
  ExpectSameMaxSumResiduals(st, /*los_odds=*/3.0, shifted, {0.0, 3.0, 20.0},
                            /*sigma_i_m=*/2.0);
}

// Two free components with LOS sigma = los_scale sigma_i give the LOS /
// NLOS pair's residuals (one definition of the factor for both).
TEST(KComponentMixtureFactorTest, TwoComponentsAreTheLosNlosPair) {
  MixtureState pair;
  pair.mixture.los_weight = 0.7;
  pair.mixture.los_scale = 1.5;
  pair.mixture.nlos_mean_m = 12.0;
  pair.mixture.nlos_sigma_m = 6.0;
  MixtureState free = pair;
  free.components = {{0.7, 0.0, 3.0}, {0.3, 12.0, 6.0}};
  ExpectSameMaxSumResiduals(pair, /*los_odds=*/1.0, free,
                            {-5.0, 0.0, 6.0, 12.0, 70.0}, /*sigma_i_m=*/2.0);
}

// Components in units of the range's sigma (TightOptions::vbi_in_sigmas):
// for a range of sigma 2.5 m they are the metre components 2.5 times as
// wide and as far out (GetMixtureComponents, which both factors read).
TEST(KComponentMixtureFactorTest, ComponentsInSigmasScaleWithTheRange) {
  MixtureState in_sigmas = FourComponents();
  in_sigmas.components_in_sigmas = true;
  const double sigma_i_m = 2.5;
  MixtureState metres = FourComponents();
  for (MixtureComponent& c : metres.components) {
    c.mean_m *= sigma_i_m;
    c.sigma_m *= sigma_i_m;
  }
  ExpectSameMaxSumResiduals(metres, /*los_odds=*/1.0, in_sigmas,
                            {-20.0, 0.0, 2.0, 9.0, 55.0, 300.0}, sigma_i_m);
  // The scaling is not the identity: at sigma_i 1 m the two differ.
  double a[2], b[2], da[2], db[2];
  MaxSumMixtureResidual(metres, 9.0, 1.0, a, da);
  MaxSumMixtureResidual(in_sigmas, 9.0, 1.0, b, db);
  EXPECT_GT(std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]), 0.1);
  // Component 2 (22 sigmas out, 6 wide) of a 2.5 m range: 55 m, 15 m.
  MixtureComponentSet set;
  GetMixtureComponents(in_sigmas, sigma_i_m, nullptr, &set);
  ASSERT_EQ(set.n, 4);
  EXPECT_DOUBLE_EQ(set.mean[2], 55.0);
  EXPECT_DOUBLE_EQ(set.sigma[2], 15.0);
  EXPECT_DOUBLE_EQ(set.weight[2], 0.15);
}

}  // namespace
}  // namespace pgloc
