#include "report/regress.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

MetricRecord Rec(const std::string& drive, const std::string& method,
                 const std::string& metric, double value) {
  return MetricRecord{"sim-short", drive, method, metric, value};
}

// Path(name) and Write(name, contents): the fixture's folder.
class RegressFileTest : public testutil::TempDirTest {};

TEST_F(RegressFileTest, RoundTripSortedWithFixedPrecision) {
  const std::vector<MetricRecord> records = {
      Rec("short-03", "g2", "prec_m", 0.45123456),
      Rec("short-01", "gnss", "max_m", 12.3),
      Rec("short-03", "g2", "fixes_accepted", 812),
      Rec("short-03", "g2", "converged", 1),
      Rec("short-01", "g2-hopping-w1500-b40", "acc_m", -0.00001),
      Rec("short-03", "g2", "final_cost", 1234.56789),
  };
  const std::string path = Path("sim-short.csv");
  ASSERT_TRUE(WriteReferenceCsv(path, records).ok());
  EXPECT_EQ(testutil::ReadFile(path),
            "# pgloc regression reference; regenerate with `pgloc regress "
            "--update`, do not edit by hand\n"
            "suite,drive,method,metric,value\n"
            "sim-short,short-01,g2-hopping-w1500-b40,acc_m,0.0000\n"
            "sim-short,short-01,gnss,max_m,12.3000\n"
            "sim-short,short-03,g2,converged,1\n"
            "sim-short,short-03,g2,final_cost,1234.56789\n"
            "sim-short,short-03,g2,fixes_accepted,812\n"
            "sim-short,short-03,g2,prec_m,0.4512\n");

  StatusOr<std::vector<MetricRecord>> read = ReadReferenceCsv(path);
  ASSERT_TRUE(read.ok()) << read.status().message();
  ASSERT_EQ(read->size(), 6u);
  const MetricRecord& last = read->back();
  EXPECT_EQ(last.suite, "sim-short");
  EXPECT_EQ(last.drive, "short-03");
  EXPECT_EQ(last.method, "g2");
  EXPECT_EQ(last.metric, "prec_m");
  EXPECT_DOUBLE_EQ(last.value, 0.4512);
  EXPECT_DOUBLE_EQ((*read)[1].value, 12.3);
  EXPECT_DOUBLE_EQ((*read)[4].value, 812);

  // Writing what was read gives the same bytes, and comparing the read
  // reference with the full-precision values passes.
  const std::string again = Path("again.csv");
  ASSERT_TRUE(WriteReferenceCsv(again, *read).ok());
  EXPECT_EQ(testutil::ReadFile(again), testutil::ReadFile(path));
  const RegressReport report =
      CompareToReference(*read, records, ToleranceOptions());
  EXPECT_TRUE(report.passed()) << FormatReport(report);
  EXPECT_EQ(report.compared, 6);
}

TEST_F(RegressFileTest, ColumnsInAnyOrderAndComments) {
  const std::string path = Write("r.csv",
                                 "# note\n"
                                 "value,metric,method,drive,suite\n"
                                 "\n"
                                 "0.5,acc_m,g2,d1,real\n");
  StatusOr<std::vector<MetricRecord>> read = ReadReferenceCsv(path);
  ASSERT_TRUE(read.ok()) << read.status().message();
  ASSERT_EQ(read->size(), 1u);
  EXPECT_EQ((*read)[0].suite, "real");
  EXPECT_EQ((*read)[0].drive, "d1");
  EXPECT_DOUBLE_EQ((*read)[0].value, 0.5);
}

TEST_F(RegressFileTest, NonNumericValueNamesFileLineAndColumn) {
  const std::string path = Write("bad.csv",
                                 "suite,drive,method,metric,value\n"
                                 "s,d,g2,acc_m,0.5\n"
                                 "s,d,g2,max_m,abc\n");
  StatusOr<std::vector<MetricRecord>> read = ReadReferenceCsv(path);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), StatusCode::kDataError);
  EXPECT_NE(read.status().message().find(path + ":3: column 'value':"),
            std::string::npos)
      << read.status().message();
  EXPECT_NE(read.status().message().find("abc"), std::string::npos);
}

TEST_F(RegressFileTest, NonFiniteValueIsAnError) {
  const std::string path = Write("nan.csv",
                                 "suite,drive,method,metric,value\n"
                                 "s,d,g2,acc_m,nan\n");
  StatusOr<std::vector<MetricRecord>> read = ReadReferenceCsv(path);
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.status().message().find(path + ":2: column 'value':"),
            std::string::npos)
      << read.status().message();
}

TEST_F(RegressFileTest, MissingColumnInHeaderNamesFileLineAndColumn) {
  const std::string path = Write("nocol.csv",
                                 "# comment\n"
                                 "suite,drive,method,metric\n"
                                 "s,d,g2,acc_m\n");
  StatusOr<std::vector<MetricRecord>> read = ReadReferenceCsv(path);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().message(),
            path + ":2: column 'value': required column missing from header");
}

TEST_F(RegressFileTest, MissingFieldInRowNamesFileLineAndColumn) {
  const std::string path = Write("short.csv",
                                 "suite,drive,method,metric,value\n"
                                 "s,d,g2,acc_m,0.5\n"
                                 "s,d,g2,max_m\n");
  StatusOr<std::vector<MetricRecord>> read = ReadReferenceCsv(path);
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.status().message().find(path + ":3: column 'value':"),
            std::string::npos)
      << read.status().message();
}

TEST_F(RegressFileTest, EmptyNameIsAnError) {
  const std::string path = Write("empty.csv",
                                 "suite,drive,method,metric,value\n"
                                 "s,,g2,acc_m,0.5\n");
  StatusOr<std::vector<MetricRecord>> read = ReadReferenceCsv(path);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().message(),
            path + ":2: column 'drive': required value is empty");
}

TEST_F(RegressFileTest, DuplicatedKeyNamesFileLineColumnAndFirstLine) {
  const std::string path = Write("dup.csv",
                                 "suite,drive,method,metric,value\n"
                                 "s,d,g2,acc_m,0.5\n"
                                 "s,d,g2,max_m,1.5\n"
                                 "s,d,g2,acc_m,0.6\n");
  StatusOr<std::vector<MetricRecord>> read = ReadReferenceCsv(path);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), StatusCode::kDataError);
  EXPECT_EQ(read.status().message(),
            path +
                ":4: column 'metric': duplicated key 's/d/g2 acc_m' (first on "
                "line 2)");
}

TEST_F(RegressFileTest, MissingFileIsNotFound) {
  StatusOr<std::vector<MetricRecord>> read =
      ReadReferenceCsv(Path("absent.csv"));
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), StatusCode::kNotFound);
}

TEST_F(RegressFileTest, WriteRefusesInvalidRecordsAndLeavesNoFile) {
  const std::string path = Path("w.csv");
  Status s = WriteReferenceCsv(
      path, {Rec("d", "g2", "acc_m", 0.5), Rec("d", "g2", "acc_m", 0.6)});
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("duplicated key"), std::string::npos);
  EXPECT_FALSE(fs::exists(path));

  s = WriteReferenceCsv(path, {Rec("d,x", "g2", "acc_m", 0.5)});
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("drive"), std::string::npos) << s.message();
  s = WriteReferenceCsv(path, {Rec("d", "g2", "acc_m", std::nan(""))});
  EXPECT_FALSE(s.ok());
  s = WriteReferenceCsv(path, {MetricRecord{"#s", "d", "g2", "acc_m", 1}});
  EXPECT_FALSE(s.ok());
  s = WriteReferenceCsv(path, {Rec("d", "", "acc_m", 1)});
  EXPECT_FALSE(s.ok());
  EXPECT_FALSE(fs::exists(path));
}

RegressReport CompareOne(const std::string& metric, double ref, double now,
                         const ToleranceOptions& options = {}) {
  return CompareToReference({Rec("short-03", "g2", metric, ref)},
                            {Rec("short-03", "g2", metric, now)}, options);
}

TEST(RegressCompareTest, DefaultToleranceIsMaxOfOnePercentAndTwoCm) {
  const ToleranceOptions options;
  EXPECT_DOUBLE_EQ(options.ToleranceFor("acc_m", 1.0), 0.02);
  EXPECT_DOUBLE_EQ(options.ToleranceFor("acc_m", 5.0), 0.05);
  EXPECT_DOUBLE_EQ(options.ToleranceFor("acc_m", -5.0), 0.05);
  EXPECT_DOUBLE_EQ(options.ToleranceFor("fixes_accepted", 800), 0.0);
  EXPECT_DOUBLE_EQ(options.ToleranceFor("converged", 1), 0.0);

  // Below 2 m the 2 cm absolute tolerance dominates.
  EXPECT_TRUE(CompareOne("prec_m", 1.0, 1.019).passed());
  EXPECT_TRUE(CompareOne("prec_m", 1.0, 1.02).passed());  // on the boundary
  EXPECT_FALSE(CompareOne("prec_m", 1.0, 1.021).passed());
  // Above 2 m the 1 % relative tolerance dominates.
  EXPECT_TRUE(CompareOne("max_m", 5.0, 5.049).passed());
  EXPECT_TRUE(CompareOne("max_m", 5.0, 5.05).passed());
  EXPECT_FALSE(CompareOne("max_m", 5.0, 5.051).passed());

  const RegressReport fail = CompareOne("max_m", 5.0, 5.051);
  ASSERT_EQ(fail.worse.size(), 1u);
  EXPECT_DOUBLE_EQ(fail.worse[0].tolerance, 0.05);
  EXPECT_DOUBLE_EQ(fail.worse[0].current, 5.051);
  EXPECT_DOUBLE_EQ(fail.worse[0].reference.value, 5.0);
  EXPECT_EQ(fail.worse[0].reference.metric, "max_m");
  EXPECT_EQ(fail.compared, 1);
}

TEST(RegressCompareTest, MetresLowerIsBetter) {
  RegressReport r = CompareOne("acc_m", 1.0, 0.9);
  EXPECT_TRUE(r.passed());
  EXPECT_EQ(r.better.size(), 1u);
  EXPECT_TRUE(r.worse.empty());

  r = CompareOne("acc_m", 1.0, 1.1);
  EXPECT_FALSE(r.passed());
  EXPECT_EQ(r.worse.size(), 1u);
  EXPECT_TRUE(r.better.empty());

  // Within tolerance either way: neither worse nor better.
  r = CompareOne("acc_m", 1.0, 0.985);
  EXPECT_TRUE(r.passed());
  EXPECT_TRUE(r.better.empty());
  EXPECT_TRUE(r.worse.empty());
}

TEST(RegressCompareTest, CountsAreExact) {
  for (const char* metric :
       {"n", "fixes_accepted", "fixes_rejected", "iterations"}) {
    SCOPED_TRACE(metric);
    EXPECT_TRUE(CompareOne(metric, 812, 812).passed());
    // Fewer rejected fixes is not "better": behaviour changed.
    for (double now : {811.0, 813.0}) {
      const RegressReport r = CompareOne(metric, 812, now);
      EXPECT_FALSE(r.passed());
      EXPECT_EQ(r.changed.size(), 1u);
      EXPECT_TRUE(r.worse.empty());
      EXPECT_TRUE(r.better.empty());
    }
  }
}

TEST(RegressCompareTest, ConvergedOneToZeroFailsZeroToOneIsBetter) {
  RegressReport r = CompareOne("converged", 1, 0);
  EXPECT_FALSE(r.passed());
  EXPECT_EQ(r.worse.size(), 1u);
  r = CompareOne("converged", 0, 1);
  EXPECT_TRUE(r.passed());
  EXPECT_EQ(r.better.size(), 1u);
  EXPECT_TRUE(CompareOne("converged", 1, 1).passed());
}

TEST(RegressCompareTest, NonFiniteCurrentFails) {
  EXPECT_EQ(CompareOne("acc_m", 1.0, std::nan("")).worse.size(), 1u);
  EXPECT_EQ(CompareOne("converged", 1, std::nan("")).worse.size(), 1u);
  EXPECT_EQ(CompareOne("n", 10, HUGE_VAL).changed.size(), 1u);
}

TEST(RegressCompareTest, PerMetricOverride) {
  ToleranceOptions options;
  options.per_metric["max_m"] = {0.05, 0.5};      // max error is noisy
  options.per_metric["iterations"] = {0.0, 2.0};  // allow +-2 iterations
  std::string error;
  ASSERT_TRUE(options.IsValid(&error)) << error;
  EXPECT_DOUBLE_EQ(options.ToleranceFor("max_m", 4.0), 0.5);
  EXPECT_DOUBLE_EQ(options.ToleranceFor("max_m", 20.0), 1.0);
  EXPECT_DOUBLE_EQ(options.ToleranceFor("acc_m", 4.0), 0.04);  // default

  EXPECT_TRUE(CompareOne("max_m", 4.0, 4.49, options).passed());
  EXPECT_FALSE(CompareOne("max_m", 4.0, 4.51, options).passed());
  EXPECT_FALSE(CompareOne("acc_m", 4.0, 4.05, options).passed());
  EXPECT_TRUE(CompareOne("iterations", 12, 14, options).passed());
  EXPECT_FALSE(CompareOne("iterations", 12, 15, options).passed());
  EXPECT_TRUE(CompareOne("iterations", 12, 10, options).passed());
}

TEST(RegressCompareTest, ToleranceValidation) {
  std::string error;
  EXPECT_TRUE(ToleranceOptions().IsValid(&error));
  ToleranceOptions o;
  o.relative = -0.1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("relative"), std::string::npos);
  o = ToleranceOptions();
  o.absolute_m = std::nan("");
  EXPECT_FALSE(o.IsValid(&error));
  o = ToleranceOptions();
  o.per_metric["acc_m"] = {0.01, -1.0};
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("acc_m"), std::string::npos);
  o = ToleranceOptions();
  o.per_metric[""] = {0.01, 0.01};
  EXPECT_FALSE(o.IsValid(nullptr));
}

TEST(RegressCompareTest, MissingAndAddedRecords) {
  const std::vector<MetricRecord> reference = {
      Rec("short-01", "g2", "acc_m", 0.3),
      Rec("short-02", "g2", "acc_m", 0.4),
  };
  const std::vector<MetricRecord> current = {
      Rec("short-01", "g2", "acc_m", 0.3),
      Rec("short-01", "g2-hopping-w1500-b40", "acc_m", 0.25),
  };
  const RegressReport r =
      CompareToReference(reference, current, ToleranceOptions());
  EXPECT_FALSE(r.passed());
  EXPECT_EQ(r.compared, 1);
  ASSERT_EQ(r.missing.size(), 1u);
  EXPECT_EQ(r.missing[0].drive, "short-02");
  ASSERT_EQ(r.added.size(), 1u);
  EXPECT_EQ(r.added[0].method, "g2-hopping-w1500-b40");

  // Added records alone do not fail the gate.
  const RegressReport only_added =
      CompareToReference({reference[0]}, current, ToleranceOptions());
  EXPECT_TRUE(only_added.passed());
  EXPECT_EQ(only_added.added.size(), 1u);
}

TEST(RegressCompareTest, ListsAreSortedByKey) {
  const std::vector<MetricRecord> reference = {Rec("b", "g2", "acc_m", 1.0),
                                               Rec("a", "g2", "acc_m", 1.0),
                                               Rec("c", "g2", "acc_m", 1.0)};
  const std::vector<MetricRecord> current = {Rec("c", "g2", "acc_m", 2.0),
                                             Rec("a", "g2", "acc_m", 2.0),
                                             Rec("b", "g2", "acc_m", 2.0)};
  const RegressReport r =
      CompareToReference(reference, current, ToleranceOptions());
  ASSERT_EQ(r.worse.size(), 3u);
  EXPECT_EQ(r.worse[0].reference.drive, "a");
  EXPECT_EQ(r.worse[1].reference.drive, "b");
  EXPECT_EQ(r.worse[2].reference.drive, "c");
}

TEST(RegressFormatTest, FailingRowNamesDriveMetricAndBothValues) {
  const RegressReport r = CompareOne("prec_m", 0.4512, 0.6120);
  const std::string text = FormatReport(r);
  EXPECT_NE(text.find("FAIL"), std::string::npos) << text;
  EXPECT_NE(text.find("sim-short/short-03/g2"), std::string::npos) << text;
  EXPECT_NE(text.find("prec_m"), std::string::npos) << text;
  EXPECT_NE(text.find("0.4512"), std::string::npos) << text;
  EXPECT_NE(text.find("0.6120"), std::string::npos) << text;
  EXPECT_NE(text.find("+0.1608 (+35.6 %)"), std::string::npos) << text;
  EXPECT_NE(text.find("tol 0.0200"), std::string::npos) << text;
  EXPECT_NE(text.find("FAIL  sim-short/short-03/g2  prec_m  ref 0.4512  now "
                      "0.6120  +0.1608 (+35.6 %)  tol 0.0200"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("regress: 1 metrics compared, 1 worse, 0 changed, 0 "
                      "missing, 0 better: FAILED"),
            std::string::npos)
      << text;
}

TEST(RegressFormatTest, SectionsInOrderAndAligned) {
  const std::vector<MetricRecord> reference = {
      Rec("short-01", "g2", "acc_m", 0.30),
      Rec("short-01", "g2", "fixes_accepted", 812),
      Rec("short-02", "gnss", "max_m", 9.5),
      Rec("short-03", "g2-hopping-w1500-b40", "prec_m", 0.45),
      Rec("short-04", "g2", "rmse_m", 0.0),
  };
  const std::vector<MetricRecord> current = {
      Rec("short-01", "g2", "acc_m", 0.20),                     // better
      Rec("short-01", "g2", "fixes_accepted", 809),             // changed
      Rec("short-03", "g2-hopping-w1500-b40", "prec_m", 0.61),  // worse
      Rec("short-04", "g2", "rmse_m", 0.1),                     // worse, ref 0
      Rec("short-05", "g2", "acc_m", 0.3),                      // added
  };
  const RegressReport r =
      CompareToReference(reference, current, ToleranceOptions());
  const std::string text = FormatReport(r);
  const size_t worse = text.find("FAIL ");
  const size_t changed = text.find("CHANGED");
  const size_t missing = text.find("MISSING");
  const size_t better =
      text.find("better: update the reference deliberately with --update");
  const size_t added = text.find("added ");
  const size_t summary = text.find(
      "regress: 4 metrics compared, 2 worse, 1 changed, 1 missing, 1 better: "
      "FAILED");
  ASSERT_NE(worse, std::string::npos) << text;
  ASSERT_NE(changed, std::string::npos) << text;
  ASSERT_NE(missing, std::string::npos) << text;
  ASSERT_NE(better, std::string::npos) << text;
  ASSERT_NE(added, std::string::npos) << text;
  ASSERT_NE(summary, std::string::npos) << text;
  EXPECT_LT(worse, changed);
  EXPECT_LT(changed, missing);
  EXPECT_LT(missing, better);
  EXPECT_LT(better, added);
  EXPECT_LT(added, summary);
  EXPECT_NE(text.find("812"), std::string::npos);
  EXPECT_NE(text.find("809"), std::string::npos);
  EXPECT_NE(text.find("-3"), std::string::npos);
  EXPECT_NE(text.find("(n/a)"), std::string::npos) << text;  // ref 0

  // Every row's metric column starts at the same offset.
  std::istringstream lines(text);
  std::string line;
  size_t column = std::string::npos;
  int rows = 0;
  while (std::getline(lines, line)) {
    const size_t pos = line.find("short-0");
    if (pos == std::string::npos) continue;
    const size_t metric = line.find("  ", line.find(' ', pos));
    const size_t start = line.find_first_not_of(' ', metric);
    if (column == std::string::npos) column = start;
    EXPECT_EQ(start, column) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 6);
}

TEST(RegressFormatTest, PassedSummary) {
  const RegressReport r = CompareOne("acc_m", 0.3, 0.3);
  EXPECT_EQ(FormatReport(r),
            "regress: 1 metrics compared, 0 worse, 0 changed, 0 missing, 0 "
            "better: passed\n");
}

TEST(RegressFormatTest, ReferenceDiff) {
  const std::vector<MetricRecord> old_ref = {
      Rec("short-01", "g2", "acc_m", 0.3000),
      Rec("short-01", "g2", "max_m", 2.5),
      Rec("short-02", "g2", "acc_m", 0.4),
      Rec("short-01", "g2", "fixes_accepted", 812),
  };
  const std::vector<MetricRecord> new_ref = {
      Rec("short-01", "g2", "acc_m", 0.25),
      Rec("short-01", "g2", "max_m", 2.500004),  // same as written
      Rec("short-01", "g2", "fixes_accepted", 809),
      Rec("short-03", "g2", "acc_m", 0.5),
  };
  const std::string text = FormatReferenceDiff(old_ref, new_ref);
  EXPECT_EQ(text,
            "changed  sim-short/short-01/g2  acc_m           0.3000 -> 0.2500"
            "  -0.0500 (-16.7 %)\n"
            "changed  sim-short/short-01/g2  fixes_accepted     812 ->    809"
            "       -3  (-0.4 %)\n"
            "removed  sim-short/short-02/g2  acc_m           0.4000 ->      -\n"
            "added    sim-short/short-03/g2  acc_m                     0.5000\n"
            "reference: 2 changed, 1 added, 1 removed, 1 unchanged\n");
  EXPECT_EQ(FormatReferenceDiff(old_ref, old_ref),
            "reference: 0 changed, 0 added, 0 removed, 4 unchanged\n");
}

}  // namespace
}  // namespace pgloc
