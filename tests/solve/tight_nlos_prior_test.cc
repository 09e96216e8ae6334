// NlosFitOptions::nlos_prior_ranges, the MAP-EM prior on the NLOS
// component that TightOptions::online_nlos_prior_ranges gives the online
// window's refit (issue 18, ninth attempt).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gnss/nlos_mixture.h"

namespace pgloc {
namespace {

NlosMixture Start() {
  NlosMixture m;  // w 0.6, s 1, NLOS 20 / 30 m
  return m;
}

// 40 line-of-sight ranges of sigma 1 m, errors a fixed +-1 m pattern: no
// range is reflected.
void LosOnly(std::vector<double>* e, std::vector<double>* sigma) {
  for (int i = 0; i < 40; ++i) {
    e->push_back(i % 2 == 0 ? 1.0 : -1.0);
    sigma->push_back(1.0);
  }
}

TEST(TightNlosPriorTest, ZeroPriorIsTheMaximumLikelihoodFit) {
  std::vector<double> e, sigma;
  LosOnly(&e, &sigma);
  e.push_back(35.0);  // one reflected range
  sigma.push_back(1.0);
  NlosFitOptions ml, zero;
  zero.nlos_prior_ranges = 0.0;
  zero.nlos_prior_mean_m = 99.0;  // unused at 0
  NlosMixture a = Start(), b = Start();
  ASSERT_TRUE(FitNlosMixture(e, sigma, ml, &a));
  ASSERT_TRUE(FitNlosMixture(e, sigma, zero, &b));
  EXPECT_EQ(a.nlos_mean_m, b.nlos_mean_m);
  EXPECT_EQ(a.nlos_sigma_m, b.nlos_sigma_m);
  EXPECT_EQ(a.los_weight, b.los_weight);
}

TEST(TightNlosPriorTest, WithoutReflectedRangesThePriorHoldsTheComponent) {
  std::vector<double> e, sigma;
  LosOnly(&e, &sigma);
  // ML: the NLOS component collapses onto the LOS noise (sigma at the 2 m
  // floor, mean near 0): a narrow "NLOS" that any small offset fits.
  NlosFitOptions ml;
  NlosMixture m = Start();
  ASSERT_TRUE(FitNlosMixture(e, sigma, ml, &m));
  EXPECT_LT(m.nlos_mean_m, 1.5);
  EXPECT_LE(m.nlos_sigma_m, 2.0 + 1e-9);
  // MAP with one range's worth at (20, 30 m): the responsibilities of the
  // NLOS component are ~0 here, so mean and sigma stay at the prior's.
  NlosFitOptions map;
  map.nlos_prior_ranges = 1.0;
  NlosMixture p = Start();
  ASSERT_TRUE(FitNlosMixture(e, sigma, map, &p));
  EXPECT_NEAR(p.nlos_mean_m, 20.0, 1.0);
  EXPECT_NEAR(p.nlos_sigma_m, 30.0, 1.5);
  EXPECT_GT(p.los_weight, 0.95);
  // A LOS range is then LOS, a 30 m one NLOS.
  EXPECT_EQ(BestComponent(p, 2.0, 1.0), 0);
  EXPECT_EQ(BestComponent(p, 30.0, 1.0), 1);
}

TEST(TightNlosPriorTest, AReflectedGroupOutweighsThePrior) {
  // 40 LOS ranges and a group of 20 reflected ones at 40 +- 2 m: the ML fit
  // finds mean 40, sigma 2 (by hand: the +-2 pattern's RMS); one prior range
  // at (20, 30 m) moves them by its weight, 1 / 21: mean 40 - 20 / 21 =
  // 39.05 m, sigma^2 = (the group's sum of (e - mean)^2 + 1 x 30^2) / 21.
  std::vector<double> e, sigma;
  LosOnly(&e, &sigma);
  for (int i = 0; i < 20; ++i) {
    e.push_back(i % 2 == 0 ? 42.0 : 38.0);
    sigma.push_back(1.0);
  }
  NlosFitOptions ml, map;
  map.nlos_prior_ranges = 1.0;
  NlosMixture a = Start(), b = Start();
  ASSERT_TRUE(FitNlosMixture(e, sigma, ml, &a));
  ASSERT_TRUE(FitNlosMixture(e, sigma, map, &b));
  EXPECT_NEAR(a.nlos_mean_m, 40.0, 1e-3);
  EXPECT_NEAR(a.nlos_sigma_m, 2.0, 1e-3);
  EXPECT_NEAR(b.nlos_mean_m, 40.0 - 20.0 / 21.0, 1e-3);
  const double d = 40.0 - 20.0 / 21.0;
  // The group's sum of (e - mean)^2 = 20 (4 + 0.952^2).
  const double expected =
      std::sqrt((20.0 * (4.0 + (40.0 - d) * (40.0 - d)) + 900.0) / 21.0);
  EXPECT_NEAR(b.nlos_sigma_m, expected, 1e-3);
  EXPECT_NEAR(b.los_weight, a.los_weight, 1e-3);
}

}  // namespace
}  // namespace pgloc
