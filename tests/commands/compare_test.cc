// `pgloc compare`'s CSV: an estimator name with a comma ("ekf, chi2 gate
// 99 %", "online (paper scheme, marginalise)") is one quoted field, not two;
// the summary over drives; --sim_canyon's simulated drives.
#include "commands/compare.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.h"

namespace pgloc {
namespace {

using testutil::ReadFile;
using testutil::TempDir;

TEST(CompareTest, CsvFieldQuotesOnlyWhatNeedsIt) {
  EXPECT_EQ(CsvField("ekf"), "ekf");
  EXPECT_EQ(CsvField("online (pgloc defaults)"), "online (pgloc defaults)");
  EXPECT_EQ(CsvField("ekf, chi2 gate 99 %"), "\"ekf, chi2 gate 99 %\"");
  EXPECT_EQ(CsvField("a \"b\""), "\"a \"\"b\"\"\"");
  EXPECT_EQ(CsvField("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(CsvField(""), "");
}

// Over drives: mean and median RMSE (the median of an even count is the
// mean of the middle two), mean Prec, worst Max, and how many drives an
// estimator made worse than the receiver's raw fixes.
TEST(CompareTest, SummaryOverDrives) {
  auto row = [](const std::string& drive, const std::string& method,
                double rmse, double prec, double max) {
    EstimatorResult r;
    r.drive = drive;
    r.method = method;
    r.metrics.rmse_m = rmse;
    r.metrics.prec_m = prec;
    r.metrics.max_m = max;
    return r;
  };
  const std::vector<EstimatorResult> rows = {
      row("a", "raw GNSS", 10, 9, 30),  row("a", "online", 12, 4, 40),
      row("b", "raw GNSS", 20, 18, 60), row("b", "online", 5, 3, 20),
      row("c", "raw GNSS", 30, 25, 90), row("c", "online", 7, 5, 25),
      row("d", "raw GNSS", 5, 4, 15),   row("d", "online", 6, 2, 35)};
  const std::vector<EstimatorSummary> s = SummariseEstimators(rows);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].method, "raw GNSS");
  EXPECT_EQ(s[0].drives, 4);
  EXPECT_DOUBLE_EQ(s[0].mean_rmse_m, 16.25);
  EXPECT_DOUBLE_EQ(s[0].median_rmse_m, 15.0);
  EXPECT_EQ(s[0].worse_than_raw, 0);
  EXPECT_EQ(s[1].method, "online");
  EXPECT_DOUBLE_EQ(s[1].mean_rmse_m, 7.5);
  EXPECT_DOUBLE_EQ(s[1].median_rmse_m, 6.5);
  EXPECT_DOUBLE_EQ(s[1].mean_prec_m, 3.5);
  EXPECT_DOUBLE_EQ(s[1].worst_max_m, 40.0);
  EXPECT_EQ(s[1].worse_than_raw, 2);  // a (12 > 10) and d (6 > 5)
}

// compare --sim_canyon: simulated canyon drives, every estimator on each,
// and the summary over them; the tightly-coupled global solve is the best
// and never worse than the raw fixes.
TEST(CompareTest, SimulatedCanyonDrivesWithSummary) {
  TempDir tmp;
  CommandOptions o;
  o.out_dir = tmp.Path("cmp");
  o.sim_canyon_drives = 2;
  std::ostringstream log;
  const CommandResult r = CompareCommand(o, log);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  const std::string csv = ReadFile(o.out_dir + "/compare_summary.csv");
  EXPECT_NE(csv.find("raw GNSS,2,"), std::string::npos) << csv;
  double raw_mean = 0.0, tight_mean = 0.0;
  int tight_worse = -1, lines = 0;
  std::istringstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    ++lines;
    double mean = 0.0;
    int worse = 0;
    const size_t comma = line.find(",2,");
    if (comma == std::string::npos) continue;
    ASSERT_EQ(std::sscanf(line.c_str() + comma + 3, "%lf,%*f,%*f,%*f,%d", &mean,
                          &worse),
              2)
        << line;
    if (line.rfind("raw GNSS,", 0) == 0) raw_mean = mean;
    if (line.rfind("tightly coupled, global,", 0) == 0 ||
        line.rfind("\"tightly coupled, global\",", 0) == 0) {
      tight_mean = mean;
      tight_worse = worse;
    }
  }
  EXPECT_EQ(lines, 11);  // header + 10 estimators
  EXPECT_GT(raw_mean, 5.0);
  EXPECT_GT(tight_mean, 0.0);
  EXPECT_LT(tight_mean, 0.5 * raw_mean);
  EXPECT_EQ(tight_worse, 0);
  const std::string md = ReadFile(o.out_dir + "/compare.md");
  EXPECT_NE(md.find("| canyon-sim-01 | raw GNSS |"), std::string::npos);
  EXPECT_NE(md.find("| canyon-sim-02 | tightly coupled, global |"),
            std::string::npos);
  EXPECT_NE(md.find("RMSE worse than raw GNSS"), std::string::npos);
}

// Nothing to compare is a user error.
TEST(CompareTest, NeedsDrivesOrSimulatedOnes) {
  TempDir tmp;
  CommandOptions o;
  o.out_dir = tmp.Path("cmp");
  std::ostringstream log;
  CommandResult r = CompareCommand(o, log);
  EXPECT_FALSE(r.status.ok());
  EXPECT_NE(r.status.message().find("--sim_canyon"), std::string::npos);
  o.sim_canyon_drives = 1001;
  r = CompareCommand(o, log);
  EXPECT_FALSE(r.status.ok());
  EXPECT_NE(r.status.message().find("[0, 1000]"), std::string::npos);
}

}  // namespace
}  // namespace pgloc
