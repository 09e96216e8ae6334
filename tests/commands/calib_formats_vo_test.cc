// `pgloc vo --data DRIVE` where DRIVE/stereo/ holds the raw EuRoC images
// with a Kalibr camchain.yaml or an OpenCV FileStorage calib.yaml instead of
// EuRoC's sensor.yaml pair: the same images and the same rig must give the
// same visual odometry as the EuRoC layout (skipped without ../shared; the
// images are copied into a temporary folder, never into the repository).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "commands/vo_command.h"
#include "core/drive.h"
#include "io/drive/euroc_reader.h"
#include "io/drive/pgloc_reader.h"
#include "io/stereo/calib_fixtures.h"
#include "io/text/csv_table.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

const std::string kEuroc =
    std::string(PGLOC_SHARED_DIR) + "/datasets/euroc-micro-stereo";
constexpr int kFrames = 8;

class CalibFormatsVoTest : public testutil::TempDirTest {
 protected:
  // DRIVE/stereo/ with the first kFrames EuRoC pairs (times.csv, left/,
  // right/) and `name` = `calib`.
  std::string MakeDrive(const std::string& drive, const std::string& name,
                        const std::string& calib) {
    const fs::path stereo = dir_ / drive / "stereo";
    fs::create_directories(stereo / "left");
    fs::create_directories(stereo / "right");
    std::ofstream times(stereo / "times.csv");
    times << "frame,t\n";
    std::ifstream csv(kEuroc + "/mav0/cam0/data.csv");
    std::string line;
    int n = 0;
    while (n < kFrames && std::getline(csv, line)) {
      if (line.empty() || line[0] == '#') continue;
      const std::string ns = line.substr(0, line.find(','));
      fs::copy_file(kEuroc + "/mav0/cam0/data/" + ns + ".png",
                    stereo / "left" / (ns + ".png"));
      fs::copy_file(kEuroc + "/mav0/cam1/data/" + ns + ".png",
                    stereo / "right" / (ns + ".png"));
      char t[64];
      std::snprintf(t, sizeof(t), "%.9f", EurocNsToSeconds(std::stoll(ns)));
      times << ns << "," << t << "\n";
      ++n;
    }
    std::ofstream(stereo / name) << calib;
    return (dir_ / drive).string();
  }
  // vo.csv of `pgloc vo --data data --max_frames kFrames`.
  std::vector<VoMotion> RunVo(const std::string& data) {
    VoCommandOptions o;
    o.data = data;
    o.out_dir = (dir_ / ("out_" + fs::path(data).filename().string())).string();
    o.max_frames = kFrames;
    std::ostringstream log;
    const Status s = VoCommand(o, log);
    EXPECT_TRUE(s.ok()) << s.message() << "\n" << log.str();
    Drive d;
    EXPECT_TRUE(ReadVoCsv(o.out_dir + "/vo.csv", BadRowPolicy(), &d).ok());
    return d.vo;
  }
};

void ExpectSameMotions(const std::vector<VoMotion>& a,
                       const std::vector<VoMotion>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].valid, b[i].valid) << i;
    EXPECT_NEAR(a[i].dx_m, b[i].dx_m, 1e-6) << i;
    EXPECT_NEAR(a[i].dy_m, b[i].dy_m, 1e-6) << i;
    EXPECT_NEAR(a[i].dyaw_rad, b[i].dyaw_rad, 1e-6) << i;
    EXPECT_NEAR(a[i].inliers, b[i].inliers, 2) << i;
  }
}

TEST_F(CalibFormatsVoTest, KalibrAndOpenCvRunLikeEuroc) {
  if (!fs::exists(kEuroc)) GTEST_SKIP() << "SKIP: " << kEuroc << " not found";
  // The EuRoC layout, cut to the same frames.
  const std::vector<VoMotion> euroc = [&] {
    VoCommandOptions o;
    o.data = kEuroc;
    o.out_dir = (dir_ / "out_euroc").string();
    o.max_frames = kFrames;
    std::ostringstream log;
    EXPECT_TRUE(VoCommand(o, log).ok()) << log.str();
    Drive d;
    EXPECT_TRUE(ReadVoCsv(o.out_dir + "/vo.csv", BadRowPolicy(), &d).ok());
    return d.vo;
  }();
  ASSERT_EQ(euroc.size(), static_cast<size_t>(kFrames - 1));
  for (const VoMotion& m : euroc) EXPECT_TRUE(m.valid);

  const std::vector<VoMotion> kalibr =
      RunVo(MakeDrive("kalibr", "camchain.yaml", calib_fixtures::kCamchain));
  ExpectSameMotions(euroc, kalibr);
  // OpenCV's file without imageSize: the size comes from the PNGs.
  std::string opencv = calib_fixtures::kOpenCv;
  opencv.erase(opencv.find("imageSize"));
  ExpectSameMotions(euroc, RunVo(MakeDrive("opencv", "calib.yaml", opencv)));
}

TEST_F(CalibFormatsVoTest, BrokenCalibrationStopsWithFileAndLine) {
  if (!fs::exists(kEuroc)) GTEST_SKIP() << "SKIP: " << kEuroc << " not found";
  std::string camchain = calib_fixtures::kCamchain;
  camchain.replace(camchain.find("distortion_model: radtan"), 24,
                   "distortion_model: equidistant");
  const std::string data = MakeDrive("broken", "camchain.yaml", camchain);
  VoCommandOptions o;
  o.data = data;
  o.out_dir = (dir_ / "out_broken").string();
  std::ostringstream log;
  const Status s = VoCommand(o, log);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kDataError);
  EXPECT_NE(s.message().find(data + "/stereo/camchain.yaml:6: column "
                                    "'cam0.distortion_model': only 'radtan'"),
            std::string::npos)
      << s.message();
  EXPECT_FALSE(fs::exists(o.out_dir + "/vo.csv"));
}

}  // namespace
}  // namespace pgloc
