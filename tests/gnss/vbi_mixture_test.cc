#include "gnss/vbi_mixture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace pgloc {
namespace {

// Draws n samples of the mixture (seeded).
std::vector<double> Draw(const std::vector<MixtureComponent>& mixture, int n,
                         unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<double> w;
  for (const auto& c : mixture) w.push_back(c.weight);
  std::discrete_distribution<int> pick(w.begin(), w.end());
  std::vector<double> e(n);
  for (int i = 0; i < n; ++i) {
    const auto& c = mixture[pick(rng)];
    e[i] = std::normal_distribution<double>(c.mean_m, c.sigma_m)(rng);
  }
  return e;
}

// Mixture density at x.
double Density(const std::vector<MixtureComponent>& m, double x) {
  double p = 0.0;
  for (const auto& c : m) {
    const double u = (x - c.mean_m) / c.sigma_m;
    p += c.weight * std::exp(-0.5 * u * u) / (std::sqrt(2 * M_PI) * c.sigma_m);
  }
  return p;
}

TEST(VbiMixtureTest, DigammaKnownValues) {
  EXPECT_NEAR(Digamma(1.0), -0.5772156649015329, 1e-10);
  EXPECT_NEAR(Digamma(0.5), -1.9635100260214235, 1e-10);
  EXPECT_NEAR(Digamma(10.0), 2.251752589066721, 1e-10);
  EXPECT_NEAR(Digamma(1e4), std::log(1e4) - 0.5e-4, 1e-9);
}

TEST(VbiMixtureTest, ComponentNllAndBestComponentByHand) {
  const std::vector<MixtureComponent> m = {{0.75, 0.0, 3.0},
                                           {0.25, 20.0, 10.0}};
  EXPECT_NEAR(ComponentNll(m[0], 6.0), 2.0 - std::log(0.25), 1e-12);
  EXPECT_NEAR(ComponentNll(m[1], 6.0), 0.98 - std::log(0.025), 1e-12);
  EXPECT_EQ(BestComponent(m, 1.0), 0);
  EXPECT_EQ(BestComponent(m, 25.0), 1);
}

TEST(VbiMixtureTest, SpreadStartIsLibRsfs) {
  const auto m = SpreadMixture(3, 5.0);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_DOUBLE_EQ(m[0].sigma_m, 5.0);
  EXPECT_DOUBLE_EQ(m[1].sigma_m, 50.0);
  EXPECT_DOUBLE_EQ(m[2].sigma_m, 500.0);
  EXPECT_NEAR(m[2].weight, 1.0 / 3.0, 1e-15);
}

// LOS N(0, 2^2) w 0.7 and a reflected N(25, 6^2) w 0.3: recovered
// weights, means and sigmas (2000 draws: standard errors ~0.01, 0.05 m,
// 0.3 m). The offset removal keeps the LOS mean where it is (near 0).
TEST(VbiMixtureTest, RecoversAKnownTwoComponentMixture) {
  const std::vector<MixtureComponent> truth = {{0.7, 0.0, 2.0},
                                               {0.3, 25.0, 6.0}};
  const auto e = Draw(truth, 2000, 7);
  VbiMixtureOptions o;
  o.components = 2;
  o.remove_offset = false;
  VbiMixtureFitter fit(o);
  ASSERT_TRUE(fit.Fit(e));
  const auto& m = fit.mixture();
  ASSERT_EQ(m.size(), 2u);
  EXPECT_NEAR(m[0].weight, 0.7, 0.03);
  EXPECT_NEAR(m[0].mean_m, 0.0, 0.25);
  EXPECT_NEAR(m[0].sigma_m, 2.0, 0.2);
  EXPECT_NEAR(m[1].weight, 0.3, 0.03);
  EXPECT_NEAR(m[1].mean_m, 25.0, 0.8);
  EXPECT_NEAR(m[1].sigma_m, 6.0, 0.6);
  EXPECT_GT(fit.last_iterations(), 1);
}

// With three components on the two-mode data, the fit still describes the
// two modes: the density matches the truth's within 10 % of its peak.
TEST(VbiMixtureTest, ThreeComponentsOnTwoModesMatchTheDensity) {
  const std::vector<MixtureComponent> truth = {{0.7, 0.0, 2.0},
                                               {0.3, 25.0, 6.0}};
  const auto e = Draw(truth, 3000, 11);
  VbiMixtureFitter fit(VbiMixtureOptions{});
  ASSERT_TRUE(fit.Fit(e));
  const double peak = Density(truth, 0.0);
  for (double x = -10.0; x <= 45.0; x += 0.5)
    EXPECT_NEAR(Density(fit.mixture(), x), Density(truth, x), 0.1 * peak)
        << "x = " << x;
  // Component 0 is the LOS one (lowest mean of the heavy components).
  EXPECT_NEAR(fit.mixture()[0].mean_m, 0.0, 1e-12);
  EXPECT_NEAR(fit.mixture()[0].sigma_m, 2.0, 0.5);
}

// One mode: no spurious second mode. The components the incremental fit
// keeps (libRSF's alpha0 = 1 keeps spare ones; pruning only removes those
// under 2 samples) all sit on the one mode, so the max-sum-mixture sees one
// Gaussian: each component of weight > 5 % has its mean within the mode's
// sigma (4 m) of its mean (overlapping parts of the one mode, no separate
// mode), and the density is the Gaussian's within the sampling noise.
TEST(VbiMixtureTest, OneModeCollapsesToOneComponent) {
  const std::vector<MixtureComponent> truth = {{1.0, 3.0, 4.0}};
  VbiMixtureOptions o;
  o.incremental = true;
  o.remove_offset = false;
  VbiMixtureFitter dense(o);
  for (unsigned s = 0; s < 5; ++s) ASSERT_TRUE(dense.Fit(Draw(truth, 500, s)));
  for (const auto& c : dense.mixture()) {
    if (c.weight > 0.05) {
      EXPECT_NEAR(c.mean_m, 3.0, 4.0) << c.sigma_m;
    }
  }
  const double peak = Density(truth, 3.0);
  for (double x = -10.0; x <= 16.0; x += 0.5)
    EXPECT_NEAR(Density(dense.mixture(), x), Density(truth, x), 0.1 * peak)
        << "x = " << x;
  // The batch fit with three components keeps them, but the spare ones
  // cannot make the density differ from the Gaussian by more than the
  // sampling noise of 500 draws (10 % of its peak).
  VbiMixtureOptions bo;
  bo.remove_offset = false;
  VbiMixtureFitter batch(bo);
  ASSERT_TRUE(batch.Fit(Draw(truth, 500, 99)));
  for (double x = -10.0; x <= 16.0; x += 0.5)
    EXPECT_NEAR(Density(batch.mixture(), x), Density(truth, x), 0.1 * peak)
        << "x = " << x;
}

// Incremental vs batch: fed the same stationary two-mode data window after
// window, the incremental fit settles on the batch fit's mixture.
TEST(VbiMixtureTest, IncrementalAgreesWithBatchOnStationaryData) {
  const std::vector<MixtureComponent> truth = {{0.7, 0.0, 2.0},
                                               {0.3, 25.0, 6.0}};
  VbiMixtureOptions o;
  o.remove_offset = false;
  o.components = 2;
  VbiMixtureFitter batch(o);
  o.incremental = true;
  VbiMixtureFitter inc(o);
  std::vector<double> e;
  for (unsigned s = 0; s < 8; ++s) {
    e = Draw(truth, 1500, 100 + s);
    ASSERT_TRUE(inc.Fit(e));
  }
  ASSERT_TRUE(batch.Fit(e));
  // Both describe the same density on the last window.
  const double peak = Density(truth, 0.0);
  for (double x = -10.0; x <= 45.0; x += 0.5)
    EXPECT_NEAR(Density(inc.mixture(), x), Density(batch.mixture(), x),
                0.05 * peak)
        << "x = " << x;
  const int k_los = BestComponent(inc.mixture(), 0.0);
  EXPECT_NEAR(inc.mixture()[k_los].sigma_m, 2.0, 0.25);
  const int k_nlos = BestComponent(inc.mixture(), 25.0);
  EXPECT_NEAR(inc.mixture()[k_nlos].mean_m, 25.0, 1.5);
  EXPECT_LE(inc.mixture().size(), 10u);
}

// The fast kernel against the reference transcription on a seeded urban-
// canyon-like sample (LOS 2 m, a reflected group at 25 m, a broad tail at
// 60 m): the same components to 1e-9 (relative to the sigma for the means)
// and the same iteration count, batch and over a chain of incremental fits
// (each fit's birth and pruning decisions depend on the last, so a chain
// shows any drift). Measured: differences under 1e-12.
TEST(VbiMixtureTest, FastKernelGivesTheReferenceMixture) {
  const std::vector<MixtureComponent> truth = {
      {0.65, 0.0, 2.0}, {0.25, 25.0, 5.0}, {0.10, 60.0, 30.0}};
  for (const bool incremental : {false, true}) {
    VbiMixtureOptions o;
    o.incremental = incremental;
    VbiMixtureFitter fast(o);
    o.reference_kernel = true;
    VbiMixtureFitter reference(o);
    for (unsigned s = 0; s < (incremental ? 12u : 3u); ++s) {
      const auto e = Draw(truth, 400, 300 + s);
      ASSERT_TRUE(fast.Fit(e));
      ASSERT_TRUE(reference.Fit(e));
      EXPECT_EQ(fast.last_iterations(), reference.last_iterations());
      EXPECT_GT(fast.last_iterations(), 1);
      const auto& a = fast.mixture();
      const auto& b = reference.mixture();
      ASSERT_EQ(a.size(), b.size()) << "fit " << s;
      for (size_t k = 0; k < a.size(); ++k) {
        EXPECT_NEAR(a[k].weight, b[k].weight, 1e-9) << s << " " << k;
        EXPECT_NEAR(a[k].mean_m, b[k].mean_m, 1e-9 * b[k].sigma_m) << s;
        EXPECT_NEAR(a[k].sigma_m, b[k].sigma_m, 1e-9 * b[k].sigma_m) << s;
      }
    }
  }
}

// The caps (--pr_vbi_iterations, --pr_vbi_max_components): a capped fit
// stops at its cap and keeps at most max_components; incremental, the next
// fit starts where the last stopped, so on stationary data (the same canyon-
// like sample, window after window) the capped fit reaches the uncapped
// one's density: the fit is spread over updates, not cut short.
TEST(VbiMixtureTest, CappedIncrementalFitsReachTheUncappedDensity) {
  const std::vector<MixtureComponent> truth = {
      {0.65, 0.0, 2.0}, {0.25, 25.0, 5.0}, {0.10, 60.0, 30.0}};
  VbiMixtureOptions o;
  o.incremental = true;
  VbiMixtureFitter full(o);
  o.max_iterations = 5;
  o.max_components = 3;
  VbiMixtureFitter capped(o);
  for (unsigned s = 0; s < 30; ++s) {
    const auto e = Draw(truth, 400, 500 + s);
    ASSERT_TRUE(full.Fit(e));
    ASSERT_TRUE(capped.Fit(e));
    EXPECT_LE(capped.last_iterations(), 5);
    EXPECT_LE(capped.mixture().size(), 3u);
  }
  // The uncapped fit needed more than the cap (else the test shows nothing).
  EXPECT_GT(full.last_iterations(), 5);
  const double peak = Density(truth, 0.0);
  for (double x = -10.0; x <= 80.0; x += 0.5)
    EXPECT_NEAR(Density(capped.mixture(), x), Density(full.mixture(), x),
                0.05 * peak)
        << "x = " << x;
  // The same LOS component (component 0, mean 0 after the offset removal):
  // measured 2.37 and 2.37 m (the truth's 2 m widened by the reflected
  // group's near tail).
  EXPECT_NEAR(capped.mixture()[0].sigma_m, full.mixture()[0].sigma_m, 0.1);
  EXPECT_NEAR(full.mixture()[0].sigma_m, 2.0, 0.5);
}

TEST(VbiMixtureTest, TooFewOrNonFiniteResidualsLeaveTheMixture) {
  VbiMixtureFitter fit(VbiMixtureOptions{});
  const auto before = fit.mixture();
  EXPECT_FALSE(fit.Fit(std::vector<double>(10, 1.0)));
  std::vector<double> e(50, 1.0);
  e[3] = std::nan("");
  EXPECT_FALSE(fit.Fit(e));
  ASSERT_EQ(fit.mixture().size(), before.size());
  EXPECT_EQ(fit.mixture()[1].sigma_m, before[1].sigma_m);
}

TEST(VbiMixtureTest, OptionsValidity) {
  std::string why;
  EXPECT_TRUE(VbiMixtureOptions{}.IsValid(&why)) << why;
  VbiMixtureOptions o;
  o.components = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("components"), std::string::npos);
  o = VbiMixtureOptions{};
  o.init_sigma_m = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("init_sigma_m"), std::string::npos);
  o = VbiMixtureOptions{};
  o.max_iterations = 1001;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_iterations must be in [1, 1000]"), std::string::npos);
  o = VbiMixtureOptions{};
  o.min_likelihood_change = 1.5;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("min_likelihood_change"), std::string::npos);
  o = VbiMixtureOptions{};
  o.max_components = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_components"), std::string::npos);
}

}  // namespace
}  // namespace pgloc
