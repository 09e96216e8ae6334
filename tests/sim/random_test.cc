#include "sim/random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <set>
#include <vector>

namespace pgloc {
namespace {

TEST(SplitMix64, MatchesReferenceOutput) {
  // Reference values of Vigna's splitmix64.c seeded with 0.
  uint64_t state = 0;
  EXPECT_EQ(SplitMix64(&state), 0xE220A8397B1DCDAFULL);
  EXPECT_EQ(SplitMix64(&state), 0x6E789E6AA1B965F4ULL);
  EXPECT_EQ(SplitMix64(&state), 0x06C45D188009454FULL);
}

TEST(Rng, GoldenValuesPinTheStream) {
  // The simulator's bit-reproducibility rests on these exact values; they
  // must be the same with every compiler, standard library and CPU. The raw
  // outputs were checked against an independent Python xoshiro256** seeded
  // with SplitMix64.
  Rng rng(42);
  EXPECT_EQ(rng.NextU64(), 0x15780B2E0C2EC716ULL);
  EXPECT_EQ(rng.NextU64(), 0x6104D9866D113A7EULL);
  EXPECT_EQ(rng.NextU64(), 0xAE17533239E499A1ULL);
  Rng a(7);
  EXPECT_EQ(a.Uniform(), 0x1.66b1f5ee9df2ep-1);
  // The polar method: the exact bits depend on sqrt (IEEE, exact) and log.
  EXPECT_EQ(a.Gaussian(), -0x1.00123db8e278dp-1);
  EXPECT_EQ(a.Gaussian(), 0x1.8914e688e2efbp-1);
  EXPECT_EQ(DeriveSeed(1, 2), 1698008731344627790ULL);
}

TEST(Rng, UniformIsInRangeWithTheRightMoments) {
  Rng rng(1);
  const int n = 200000;
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
  }
  EXPECT_NEAR(sum / n, 0.5, 0.005);
  EXPECT_NEAR(sum2 / n - (sum / n) * (sum / n), 1.0 / 12.0, 0.002);
  for (int i = 0; i < 1000; ++i) {
    const double v = rng.Uniform(-3.0, 5.0);
    ASSERT_GE(v, -3.0);
    ASSERT_LT(v, 5.0);
  }
}

TEST(Rng, GaussianHasUnitVarianceAndNormalTails) {
  Rng rng(2);
  const int n = 200000;
  double sum = 0.0, sum2 = 0.0;
  int beyond2 = 0;
  for (int i = 0; i < n; ++i) {
    const double g = rng.Gaussian();
    sum += g;
    sum2 += g * g;
    if (std::abs(g) > 2.0) ++beyond2;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.015);
  EXPECT_NEAR(static_cast<double>(beyond2) / n, 0.0455, 0.003);
  EXPECT_NEAR(rng.Gaussian(0.0), 0.0, 0.0);
}

TEST(Rng, BelowCoversTheRangeEvenly) {
  Rng rng(3);
  std::vector<int> count(7, 0);
  for (int i = 0; i < 70000; ++i) {
    const uint64_t k = rng.Below(7);
    ASSERT_LT(k, 7u);
    ++count[k];
  }
  for (int c : count) EXPECT_NEAR(c, 10000, 400);
  EXPECT_EQ(rng.Below(1), 0u);
  EXPECT_EQ(rng.Below(0), 0u);
}

TEST(DeriveSeed, IsDeterministicAndSpreads) {
  EXPECT_EQ(DeriveSeed(5, 3), DeriveSeed(5, 3));
  std::set<uint64_t> seen;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    for (uint64_t index = 0; index < 20; ++index) {
      seen.insert(DeriveSeed(seed, index));
    }
  }
  EXPECT_EQ(seen.size(), 400u);
}

}  // namespace
}  // namespace pgloc
