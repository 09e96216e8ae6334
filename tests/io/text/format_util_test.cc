#include "io/text/format_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

namespace pgloc {
namespace {

TEST(FormatShortestTest, ReadsBackExactly) {
  const double values[] = {0.0,
                           1.5,
                           -2.25,
                           0.1,
                           1e-300,
                           1e300,
                           489136.123456789,
                           3891234.987654321,
                           0.060000000000000005,
                           1.0 / 3.0,
                           std::numeric_limits<double>::denorm_min()};
  for (double v : values) {
    const std::string s = FormatShortest(v);
    EXPECT_EQ(std::strtod(s.c_str(), nullptr), v) << s;
  }
  EXPECT_EQ(FormatShortest(1.5), "1.5");
  EXPECT_EQ(FormatShortest(1e6), "1e+06");
  EXPECT_EQ(FormatShortest(std::nan("")), "nan");
  EXPECT_EQ(FormatShortest(-HUGE_VAL), "-inf");
}

TEST(FormatFixedTest, DecimalsAndNegativeZero) {
  EXPECT_EQ(FormatFixed(1.23456, 3), "1.235");
  EXPECT_EQ(FormatFixed(-0.0001, 3), "0.000");
  EXPECT_EQ(FormatFixed(-0.0, 2), "0.00");
  EXPECT_EQ(FormatFixed(-1.5, 1), "-1.5");
  EXPECT_EQ(FormatFixed(553950.0, 6), "553950.000000");
}

TEST(SplitWhitespaceTest, Tokens) {
  const auto t = SplitWhitespace("  a\tbb  c ");
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0], "a");
  EXPECT_EQ(t[1], "bb");
  EXPECT_EQ(t[2], "c");
  EXPECT_TRUE(SplitWhitespace(" \t ").empty());
}

TEST(CivilDateTest, DaysAndValidity) {
  EXPECT_EQ(DaysFromCivil(1970, 1, 1), 0);
  EXPECT_EQ(DaysFromCivil(1980, 1, 6) * kSecondsPerDay, kGpsEpochUnixS);
  EXPECT_EQ(DaysFromCivil(2024, 7, 20) * kSecondsPerDay, 1721433600);
  EXPECT_TRUE(IsValidCivilDate(2024, 2, 29));
  EXPECT_FALSE(IsValidCivilDate(2023, 2, 29));
  EXPECT_FALSE(IsValidCivilDate(2100, 2, 29));
  EXPECT_TRUE(IsValidCivilDate(2000, 2, 29));
  EXPECT_FALSE(IsValidCivilDate(2024, 13, 1));
  EXPECT_FALSE(IsValidCivilDate(2024, 4, 31));
  EXPECT_FALSE(IsValidCivilDate(2024, 1, 0));
}

// Issue 16, item 6: numbers are never written cut off.
TEST(FormatPrintfFixedTest, AnyDoubleInFullAsPrintfWritesIt) {
  const std::string big = FormatPrintfFixed(1e308, 3);
  ASSERT_EQ(big.size(), 313u);  // 309 digits, the point, 3 decimals
  EXPECT_EQ(big.substr(big.size() - 4), ".000");
  EXPECT_EQ(std::strtod(big.c_str(), nullptr), 1e308);
  const std::string lowest =
      FormatPrintfFixed(-std::numeric_limits<double>::max(), 9);
  EXPECT_EQ(lowest.size(), 1u + 309u + 1u + 9u);
  EXPECT_EQ(FormatPrintfFixed(1.5, 3), "1.500");
  EXPECT_EQ(FormatPrintfFixed(-0.0001, 3), "-0.000");  // as "%.3f"
  EXPECT_EQ(FormatPrintfFixed(std::nan(""), 3), "nan");
  EXPECT_EQ(FormatPrintfFixed(-HUGE_VAL, 3), "-inf");
  EXPECT_EQ(FormatFixed(1e308, 3), big);
  EXPECT_EQ(FormatFixed(-0.0001, 3), "0.000");
}

}  // namespace
}  // namespace pgloc
