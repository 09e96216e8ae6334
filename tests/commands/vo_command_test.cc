// `pgloc vo` on real images: the EuRoC micro stereo cut (machine hall, the
// drone resting on the floor, then lifting off) through rectification and
// the stereo VO to vo.csv. No ground truth here: the motions must be finite,
// small and tracked with many inliers (skipped without ../shared).
#include "commands/vo_command.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>

#include "core/drive.h"
#include "io/drive/pgloc_reader.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

const std::string kEuroc =
    std::string(PGLOC_SHARED_DIR) + "/datasets/euroc-micro-stereo";

TEST(VoCommandTest, EurocPairsGiveFinitePlausibleMotion) {
  if (!std::filesystem::exists(kEuroc)) {
    GTEST_SKIP() << "SKIP: " << kEuroc << " not found";
  }
  std::string layout;
  std::vector<std::string> notes;
  auto seq = ReadAnyStereo(kEuroc, &layout, &notes);
  ASSERT_TRUE(seq.ok()) << seq.status().message();
  EXPECT_EQ(layout, "euroc");
  ASSERT_EQ(seq->frames.size(), 30u);
  StereoVoOptions o;
  auto r = RunStereoVo(*seq, o, 0, nullptr);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->motions.size(), 29u);
  EXPECT_EQ(r->valid, 29);
  double path_m = 0.0;
  for (const VoMotion& m : r->motions) {
    ASSERT_TRUE(std::isfinite(m.dx_m) && std::isfinite(m.dy_m) &&
                std::isfinite(m.dyaw_rad));
    // 20 Hz: a hand-held / slow drone moves millimetres to centimetres.
    EXPECT_LT(std::hypot(m.dx_m, m.dy_m), 0.05);
    EXPECT_LT(std::abs(m.dyaw_rad), 0.02);
    EXPECT_GT(m.inliers, 100);
    EXPECT_NEAR(m.t1_s - m.t0_s, 0.05, 1e-3);
    path_m += std::hypot(m.dx_m, m.dy_m);
  }
  // The first 1.45 s of MH_01: the drone barely moves.
  EXPECT_LT(path_m, 0.2);
}

TEST(VoCommandTest, WritesVoCsvThatTheReaderTakesBack) {
  if (!std::filesystem::exists(kEuroc)) {
    GTEST_SKIP() << "SKIP: " << kEuroc << " not found";
  }
  const std::string out =
      testutil::UniqueTempPath("pgloc_vo_command_test").string();
  std::filesystem::remove_all(out);
  VoCommandOptions o;
  o.data = kEuroc;
  o.out_dir = out;
  o.max_frames = 6;
  std::ostringstream log;
  ASSERT_TRUE(VoCommand(o, log).ok()) << log.str();
  EXPECT_NE(log.str().find("6 frames, 5 of 5 motions valid"), std::string::npos)
      << log.str();
  Drive d;
  ASSERT_TRUE(ReadVoCsv(out + "/vo.csv", BadRowPolicy(), &d).ok());
  ASSERT_EQ(d.vo.size(), 5u);
  EXPECT_TRUE(d.vo[0].valid);
  EXPECT_GT(d.vo[0].inliers, 100);
  // A second run refuses to overwrite without being asked.
  EXPECT_FALSE(VoCommand(o, log).ok());
  o.overwrite = true;
  EXPECT_TRUE(VoCommand(o, log).ok());
  std::filesystem::remove_all(out);
}

TEST(VoCommandTest, NoStereoIsAClearError) {
  const std::string dir = testutil::UniqueTempPath("pgloc_vo_nothing").string();
  std::filesystem::create_directories(dir);
  VoCommandOptions o;
  o.data = dir;
  o.out_dir = dir + "/out";
  std::ostringstream log;
  const Status s = VoCommand(o, log);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("no stereo images found"), std::string::npos);
  o.data = dir + "/missing";
  EXPECT_NE(VoCommand(o, log).message().find("not found"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace pgloc
