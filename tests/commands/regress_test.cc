// The regression gate: deterministic records, and a deliberately degraded
// parameter (the outlier gate disabled) fails with a readable message.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <sstream>

#include "commands/regress_command.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

RegressOptions SmallOptions(const std::string& ref_dir) {
  RegressOptions o;
  o.reference_dir = ref_dir;
  o.datasets_dir = "/nonexistent-pgloc-datasets";  // real suite skipped
  o.max_sim_drives = 2;
  return o;
}

TEST(RegressTest, TwoRunsGiveIdenticalRecords) {
  Status s1, s2;
  const auto a = ComputeRegressSuites(SmallOptions("unused"), &s1);
  const auto b = ComputeRegressSuites(SmallOptions("unused"), &s2);
  ASSERT_TRUE(s1.ok()) << s1.message();
  ASSERT_TRUE(s2.ok());
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a[0].records.empty());
  EXPECT_FALSE(a[1].skipped.empty());  // the real suite says why it is absent
  for (size_t i = 0; i < a[0].records.size(); ++i) {
    EXPECT_EQ(a[0].records[i].value, b[0].records[i].value)  // bit-identical
        << RecordName(a[0].records[i]) << " " << a[0].records[i].metric;
  }
}

TEST(RegressTest, DisablingTheOutlierGateFailsWithReadableMessage) {
  const std::string dir =
      testutil::UniqueTempPath("pgloc_regress_test").string();
  std::filesystem::remove_all(dir);
  RegressOptions o = SmallOptions(dir);
  std::ostringstream log;
  bool passed = false;
  o.update = true;
  ASSERT_TRUE(RegressCommand(o, log, &passed).status.ok()) << log.str();
  o.update = false;
  log.str("");
  ASSERT_TRUE(RegressCommand(o, log, &passed).status.ok());
  EXPECT_TRUE(passed) << log.str();

  o.run.gate.mode = GateMode::kOff;  // the deliberate degradation
  log.str("");
  ASSERT_TRUE(RegressCommand(o, log, &passed).status.ok());
  EXPECT_FALSE(passed);
  const std::string text = log.str();
  // Names the drive, the configuration, the metric, and says FAIL.
  EXPECT_NE(text.find("FAIL"), std::string::npos) << text;
  EXPECT_NE(text.find("sim-short/short-01-highway-underpass/g2 "),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("max_m"), std::string::npos);
  EXPECT_NE(text.find("FAILED"), std::string::npos);
  // The paper configuration did not change, so it is not blamed.
  EXPECT_EQ(text.find("/g2-paper  max_m"), std::string::npos) << text;
  std::filesystem::remove_all(dir);
}

// Issue 19: the short suite on the paper car holds the paper preset's
// Table 2 (G1/G2/G3) and Table 4 (GO1/LO1/GO2/LO2) rows, and on that car the
// paper preset converges and beats raw GNSS on Max.
TEST(RegressTest, PaperCarSuiteHoldsTheTable2AndTable4Rows) {
  RegressOptions o = SmallOptions("unused");
  o.max_sim_drives = 1;
  Status status;
  const auto suites = ComputeRegressSuites(o, &status);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(suites.size(), 4u);
  ASSERT_EQ(suites[2].suite, "sim-paper-car");
  ASSERT_EQ(suites[3].suite, "sim-canyon");  // issue 18: one drive here
  EXPECT_EQ(suites[3].records.size(), 50u);  // gnss + 5 rows x (5 + 4)
  auto value = [&](const std::string& method, const std::string& metric) {
    for (const auto& r : suites[2].records) {
      if (r.method == method && r.metric == metric) return r.value;
    }
    ADD_FAILURE() << "no record " << method << " " << metric;
    return -1.0;
  };
  for (const char* m : {"g1-paper", "g2-paper", "g3-paper", "lo1-paper",
                        "go2-paper", "lo2-paper", "g2", "lo1"}) {
    EXPECT_GT(value(m, "n"), 100) << m;
  }
  EXPECT_EQ(value("g2-paper", "converged"), 1);
  EXPECT_LT(value("g2-paper", "max_m"), 0.5 * value("gnss", "max_m"));
  EXPECT_LT(value("go2-paper", "max_m"), 0.5 * value("gnss", "max_m"));
}

TEST(RegressTest, MissingReferenceIsAnError) {
  std::ostringstream log;
  bool passed = true;
  const auto r =
      RegressCommand(SmallOptions("/nonexistent-pgloc-ref"), log, &passed);
  EXPECT_FALSE(r.status.ok());
  EXPECT_NE(r.status.message().find("--update"), std::string::npos);
  EXPECT_FALSE(passed);
}

}  // namespace
}  // namespace pgloc
