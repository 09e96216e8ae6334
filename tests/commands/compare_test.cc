// `pgloc compare`'s CSV: an estimator name with a comma ("ekf, chi2 gate
// 99 %", "online (paper scheme, marginalise)") is one quoted field, not two.
#include "commands/compare.h"

#include <gtest/gtest.h>

namespace pgloc {
namespace {

TEST(CompareTest, CsvFieldQuotesOnlyWhatNeedsIt) {
  EXPECT_EQ(CsvField("ekf"), "ekf");
  EXPECT_EQ(CsvField("online (pgloc defaults)"), "online (pgloc defaults)");
  EXPECT_EQ(CsvField("ekf, chi2 gate 99 %"), "\"ekf, chi2 gate 99 %\"");
  EXPECT_EQ(CsvField("a \"b\""), "\"a \"\"b\"\"\"");
  EXPECT_EQ(CsvField("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(CsvField(""), "");
}

}  // namespace
}  // namespace pgloc
