#include "gnss/nlos_mixture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace pgloc {
namespace {

TEST(NlosMixtureTest, ComponentNegLogLikelihoodByHand) {
  NlosMixture m;
  m.los_weight = 0.75;
  m.los_scale = 2.0;
  m.nlos_mean_m = 20.0;
  m.nlos_sigma_m = 10.0;
  // LOS: sigma = 2 * 1.5 = 3, u = 6 / 3 = 2: 0.5 * 4 - log(0.75 / 3).
  EXPECT_NEAR(ComponentNegLogLikelihood(m, 0, 6.0, 1.5), 2.0 - std::log(0.25),
              1e-12);
  // NLOS: u = (6 - 20) / 10 = -1.4: 0.98 - log(0.25 / 10).
  EXPECT_NEAR(ComponentNegLogLikelihood(m, 1, 6.0, 1.5), 0.98 - std::log(0.025),
              1e-12);
}

TEST(NlosMixtureTest, PlantedReflectionPicksTheNlosComponent) {
  const NlosMixture m;  // defaults: LOS w 0.6, NLOS 20 +- 30 m
  EXPECT_EQ(BestComponent(m, 0.5, 2.0), 0);
  EXPECT_EQ(BestComponent(m, -3.0, 2.0), 0);
  EXPECT_EQ(BestComponent(m, 60.0, 2.0), 1);
}

TEST(NlosMixtureTest, EmRecoversAPlantedMixture) {
  std::mt19937 rng(7);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<double> e, sigma;
  for (int i = 0; i < 20000; ++i) {
    const double s = 1.0 + 2.0 * u01(rng);  // per-range sigma 1..3 m
    sigma.push_back(s);
    if (u01(rng) < 0.7) {
      e.push_back(1.5 * s * unit(rng));  // LOS, scale 1.5
    } else {
      e.push_back(35.0 + 12.0 * unit(rng));  // NLOS 35 +- 12 m
    }
  }
  NlosMixture m;  // starts far off: w 0.6, s 1, 20 +- 30 m
  NlosFitOptions o;
  o.iterations = 200;
  ASSERT_TRUE(FitNlosMixture(e, sigma, o, &m));
  EXPECT_NEAR(m.los_weight, 0.7, 0.01);
  EXPECT_NEAR(m.los_scale, 1.5, 0.03);
  EXPECT_NEAR(m.nlos_mean_m, 35.0, 0.5);
  EXPECT_NEAR(m.nlos_sigma_m, 12.0, 0.5);
}

TEST(NlosMixtureTest, TooFewResidualsKeepTheModel) {
  NlosMixture m;
  const NlosMixture before = m;
  EXPECT_FALSE(FitNlosMixture({1.0, 2.0}, {1.0, 1.0}, NlosFitOptions(), &m));
  EXPECT_EQ(m.nlos_mean_m, before.nlos_mean_m);
}

TEST(NlosMixtureTest, InvalidOptionsNamed) {
  NlosMixture m;
  m.los_weight = 1.0;
  std::string why;
  EXPECT_FALSE(m.IsValid(&why));
  EXPECT_NE(why.find("los_weight"), std::string::npos);
}

}  // namespace
}  // namespace pgloc
