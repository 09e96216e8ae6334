// End to end on the real drives in ../shared (skipped without it). The raw
// GNSS figures are checked against the dataset README's independent script,
// which validates readers, UTM and metrics together.
#include <gtest/gtest.h>

#include <filesystem>

#include "pipeline/pipeline.h"

namespace pgloc {
namespace {

std::string Shared(const std::string& rel) {
  return std::string(PGLOC_SHARED_DIR) + "/datasets/" + rel;
}

TEST(RealDrivesTest, NagoyaGnssMatchesIndependentScriptAndFusionImproves) {
  const std::string path = Shared("ppc-nagoya/pgloc");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no ../shared: " << path;
  auto drive = LoadDrive(path, LoadOptions());
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  auto r = RunDrive(*drive, RunOptions());
  ASSERT_TRUE(r.ok()) << r.status().message();
  // README: n=1107, Max 184.29, Acc 1.29, Prec 9.76, RMSE 9.84.
  EXPECT_EQ(r->gnss.metrics.n, 1107);
  EXPECT_NEAR(r->gnss.metrics.max_m, 184.29, 0.02);
  EXPECT_NEAR(r->gnss.metrics.acc_m, 1.29, 0.01);
  EXPECT_NEAR(r->gnss.metrics.prec_m, 9.76, 0.01);
  EXPECT_NEAR(r->gnss.metrics.rmse_m, 9.84, 0.01);
  EXPECT_TRUE(r->solver.converged) << r->solver.message;
  EXPECT_LT(r->fused.metrics.max_m, 0.5 * r->gnss.metrics.max_m);
  EXPECT_LT(r->fused.metrics.prec_m, r->gnss.metrics.prec_m);
}

TEST(RealDrivesTest, SmartLocSppMatchesReferenceAndFusionImproves) {
  const std::string path = Shared("smartloc-berlin-potsdamer-platz");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no ../shared: " << path;
  LoadOptions naive;
  naive.spp = SppOptions::Naive();
  auto drive = LoadDrive(path, naive);
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  auto r = RunDrive(*drive, RunOptions());
  ASSERT_TRUE(r.ok()) << r.status().message();
  // README's naive WLS SPP: n=1372, Max 79.40, Acc 10.87, Prec 32.83.
  EXPECT_EQ(r->gnss.metrics.n, 1372);
  EXPECT_NEAR(r->gnss.metrics.max_m, 79.40, 0.1);
  EXPECT_NEAR(r->gnss.metrics.acc_m, 10.87, 0.05);
  EXPECT_NEAR(r->gnss.metrics.prec_m, 32.83, 0.05);
  EXPECT_TRUE(r->solver.converged) << r->solver.message;
  EXPECT_LT(r->fused.metrics.max_m, 0.7 * r->gnss.metrics.max_m);
  EXPECT_LT(r->fused.metrics.prec_m, 0.8 * r->gnss.metrics.prec_m);
}

TEST(RealDrivesTest, SmartLocRobustSppAndHonestEpxImproveTheFusion) {
  const std::string path = Shared("smartloc-berlin-potsdamer-platz");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no ../shared: " << path;
  auto drive = LoadDrive(path, LoadOptions());  // robust SPP (gnss/spp.h)
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  auto r = RunDrive(*drive, RunOptions());
  ASSERT_TRUE(r.ok()) << r.status().message();
  // Measured (issue 10): GNSS 65.57 / 5.16 / 21.04, fused 10.81 / 5.35 / 4.76.
  EXPECT_EQ(r->gnss.metrics.n, 1372);
  EXPECT_LT(r->gnss.metrics.rmse_m, 24.0);
  EXPECT_LT(r->gnss.metrics.max_m, 70.0);
  EXPECT_TRUE(r->solver.converged) << r->solver.message;
  EXPECT_LT(r->fused.metrics.max_m, 15.0);
  EXPECT_LT(r->fused.metrics.prec_m, 6.0);
  EXPECT_LT(r->fused.metrics.rmse_m, 8.0);
}

TEST(RealDrivesTest, SmartLocTightlyCoupledBeatsTheRawFixes) {
  const std::string path = Shared("smartloc-berlin-potsdamer-platz");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no ../shared: " << path;
  auto drive = LoadDrive(path, LoadOptions());
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  RunOptions o;
  o.gnss_input = GnssInput::kPseudorange;
  auto r = RunDrive(*drive, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  // Measured (issue 10, README): global max-mixture after the SPP's FDE,
  // RMSE 7.45, Max 12.15 against the robust fixes' 21.65 / 65.57; about a
  // fifth of the ranges kept are NLOS.
  EXPECT_GT(r->tight.ranges, 9000);   // 10947 measured
  EXPECT_LT(r->tight.ranges, 20038);  // FDE dropped some
  EXPECT_TRUE(r->solver.usable) << r->solver.message;
  EXPECT_LT(r->fused.metrics.rmse_m, 8.5);
  EXPECT_LT(r->fused.metrics.max_m, 16.0);
  EXPECT_GT(r->tight.nlos_share, 0.1);
  EXPECT_LT(r->tight.nlos_share, 0.4);
  // Online (sliding window): RMSE 9.88, Max 26.36.
  o.mode = BackEnd::kHopping;
  auto h = RunDrive(*drive, o);
  ASSERT_TRUE(h.ok()) << h.status().message();
  EXPECT_EQ(h->hopping.unusable_iterations, 0);
  EXPECT_LT(h->fused.metrics.rmse_m, 11.0);
  EXPECT_LT(h->fused.metrics.rmse_m, 0.65 * h->gnss.metrics.rmse_m);
}

TEST(RealDrivesTest, PseudorangeModeNeedsPseudoranges) {
  const std::string path = Shared("ppc-nagoya/pgloc");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no ../shared: " << path;
  auto drive = LoadDrive(path, LoadOptions());
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  RunOptions o;
  o.gnss_input = GnssInput::kPseudorange;
  auto r = RunDrive(*drive, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("needs raw pseudoranges"),
            std::string::npos)
      << r.status().message();
}

}  // namespace
}  // namespace pgloc
