// `pgloc run --mode ekf`: the filter baseline through the same pipeline and
// outputs as the pose graph, on a seeded simulated drive.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "pipeline/outputs.h"
#include "pipeline/pipeline.h"
#include "sim/simulator.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

// Urban canyon: the gate earns its keep (measured: gated Max 1.95, Prec
// 0.84 against ungated 2.57 / 0.85 and raw GNSS 22.30 / 2.07).
TEST(EkfModeTest, RunsScoresAndWritesARunFolder) {
  auto drive =
      SimulateDrive(ShortSuite()[1], SimOptions(), SuiteDriveSeed(1, 1));
  ASSERT_TRUE(drive.ok());
  RunOptions o;
  o.mode = BackEnd::kEkf;
  auto ekf = RunDrive(*drive, o);
  ASSERT_TRUE(ekf.ok()) << ekf.status().message();
  EXPECT_EQ(ekf->solver.method, "ekf");
  EXPECT_EQ(ekf->accepted + ekf->rejected, static_cast<int>(ekf->fixes.size()));
  EXPECT_GT(ekf->rejected, 0);  // the chi-square gate does reject
  EXPECT_LT(ekf->fused.metrics.prec_m, ekf->gnss.metrics.prec_m);
  EXPECT_LT(ekf->fused.metrics.max_m, ekf->gnss.metrics.max_m);
  // The graph (global) is better than the filter on the same data.
  RunOptions g;
  auto global = RunDrive(*drive, g);
  ASSERT_TRUE(global.ok());
  EXPECT_LT(global->fused.metrics.prec_m, ekf->fused.metrics.prec_m);
  const std::string dir =
      testutil::UniqueTempPath("pgloc_ekf_mode_test").string();
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(WriteRunOutputs(*ekf, o, dir).ok());
  EXPECT_TRUE(std::filesystem::exists(dir + "/trajectory.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/metrics.json"));
  std::filesystem::remove_all(dir);
  // Without the gate every fix is used.
  o.ekf.gate_chi2 = 0.0;
  auto ungated = RunDrive(*drive, o);
  ASSERT_TRUE(ungated.ok());
  EXPECT_EQ(ungated->rejected, 0);
  EXPECT_LT(ekf->fused.metrics.max_m, ungated->fused.metrics.max_m);
  EXPECT_EQ(*ParseBackEnd("ekf"), BackEnd::kEkf);
}

// Time-correlated GNSS errors make the filter overconfident; its gate then
// throws good fixes away and the EKF ends up worse than the raw fixes
// (short-04, measured: Prec 2.52 against 1.19). That must be said, not hidden.
TEST(EkfModeTest, ADegradedDriveIsFlagged) {
  auto drive =
      SimulateDrive(ShortSuite()[3], SimOptions(), SuiteDriveSeed(1, 3));
  ASSERT_TRUE(drive.ok());
  RunOptions o;
  o.mode = BackEnd::kEkf;
  auto ekf = RunDrive(*drive, o);
  ASSERT_TRUE(ekf.ok());
  ASSERT_GT(ekf->fused.metrics.prec_m, ekf->gnss.metrics.prec_m);
  bool flagged = false;
  for (const auto& w : ekf->warnings)
    flagged |= w.find("WORSE") != std::string::npos;
  EXPECT_TRUE(flagged);
}

}  // namespace
}  // namespace pgloc
