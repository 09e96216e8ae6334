#include "io/drive/kitti_reader.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "support/kitti_fixtures.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

using kitti_fixtures::kCamToCam;
using kitti_fixtures::kImuToVelo;
using kitti_fixtures::kVeloToCam;

const char kImage00Times[] =
    "2011-09-26 13:02:25.964389445\n"
    "2011-09-26 13:02:26.068370048\n"
    "2011-09-26 13:02:26.172370385\n";
const char kImage01Times[] =
    "2011-09-26 13:02:25.964379213\n"
    "2011-09-26 13:02:26.068359734\n"
    "2011-09-26 13:02:26.172359963\n";
const char kOxtsTimes[] =
    "2011-09-26 13:02:25.951199337\n"
    "2011-09-26 13:02:26.061635020\n"
    "2011-09-26 13:02:26.154522857\n";

// One oxts line: lat lon alt roll pitch yaw vn ve vf vl vu ax ay az af al au
// wx wy wz wf wl wu pos_accuracy vel_accuracy navstat numsats posmode
// velmode orimode.
std::string OxtsLine(double lat, double lon, double alt, double vf, double wu) {
  std::ostringstream s;
  s.precision(17);
  s << lat << " " << lon << " " << alt << " 0.035752 0.00903 -2.6020 -3.5 -2.2 "
    << vf
    << " 0.01 -0.02 0.1 0.2 9.8 0.1 0.2 9.8 0.001 0.002 0.003 0.001 0.002 "
    << wu << " 0.35 0.02 4 10 4 4 0\n";
  return s.str();
}

class KittiReaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = tmp_.path();
    date_ = root_ / "2011_09_26";
    drive_ = date_ / "2011_09_26_drive_0001_sync";
    for (const char* d : {"image_00/data", "image_01/data", "oxts/data"}) {
      fs::create_directories(drive_ / d);
    }
  }
  static void WriteFile(const fs::path& path, const std::string& contents) {
    testutil::WriteFile(path.string(), contents);
  }
  void Write(const std::string& name, const std::string& contents) {
    WriteFile(drive_ / name, contents);
  }
  void WriteValid() {
    WriteFile(date_ / "calib_cam_to_cam.txt", kCamToCam);
    WriteFile(date_ / "calib_velo_to_cam.txt", kVeloToCam);
    WriteFile(date_ / "calib_imu_to_velo.txt", kImuToVelo);
    Write("image_00/timestamps.txt", kImage00Times);
    Write("image_01/timestamps.txt", kImage01Times);
    Write("oxts/timestamps.txt", kOxtsTimes);
    for (int i = 0; i < 3; ++i) {
      const std::string f = "000000000" + std::to_string(i);
      Write("image_00/data/" + f + ".png", "png");
      Write("image_01/data/" + f + ".png", "png");
      Write(
          "oxts/data/" + f + ".txt",
          OxtsLine(49.015003823272 + 1e-5 * i, 8.4342971002335 + 2e-5 * i,
                   116.43032836914 + 0.1 * i, 4.0 + 0.5 * i, 0.01 * i - 0.005));
    }
  }
  std::string drive() const { return drive_.string(); }

  void ExpectError(std::initializer_list<std::string> pieces) {
    StatusOr<KittiRaw> kitti = ReadKittiRaw(drive());
    ASSERT_FALSE(kitti.ok());
    for (const std::string& piece : pieces) {
      EXPECT_NE(kitti.status().message().find(piece), std::string::npos)
          << "missing '" << piece << "' in: " << kitti.status().message();
    }
  }

  testutil::TempDir tmp_{"pgloc_kitti_reader_test"};
  fs::path root_;
  fs::path date_;
  fs::path drive_;
};

Eigen::Isometry3d FromRt(const std::vector<double>& r,
                         const std::vector<double>& t) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out.linear()(i, j) = r[3 * i + j];
    if (!t.empty()) out.translation()(i) = t[i];
  }
  return out;
}

TEST_F(KittiReaderTest, ReadsFixture) {
  WriteValid();
  StatusOr<KittiRaw> kitti = ReadKittiRaw(drive());
  ASSERT_TRUE(kitti.ok()) << kitti.status().message();
  const StereoSequence& seq = kitti->stereo;
  EXPECT_TRUE(seq.rectified);
  ASSERT_EQ(seq.frames.size(), 3u);
  // 2011-09-26 13:02:25 is 1317042145 s after the UNIX epoch.
  EXPECT_NEAR(seq.frames[0].t_s, 1317042145.964389445, 1e-6);
  EXPECT_NEAR(seq.frames[2].t_s - seq.frames[0].t_s, 0.20798094, 1e-6);
  EXPECT_EQ(seq.frames[1].frame, "0000000001");
  EXPECT_EQ(seq.frames[1].left_path, drive() + "/image_00/data/0000000001.png");
  EXPECT_EQ(seq.frames[1].right_path,
            drive() + "/image_01/data/0000000001.png");

  const StereoCalibration& c = seq.calibration;
  EXPECT_DOUBLE_EQ(c.fx_px, 721.5377);
  EXPECT_DOUBLE_EQ(c.fy_px, 721.5377);
  EXPECT_DOUBLE_EQ(c.cx_px, 609.5593);
  EXPECT_DOUBLE_EQ(c.cy_px, 172.854);
  EXPECT_NEAR(c.baseline_m, 0.5372, 5e-5);
  EXPECT_DOUBLE_EQ(c.baseline_m, 387.5744 / 721.5377);
  EXPECT_EQ(c.width_px, 1242);
  EXPECT_EQ(c.height_px, 375);

  // Mount: vehicle (IMU) _T_ rectified left camera from the chain.
  const Eigen::Isometry3d rect_T_cam0 = FromRt(
      {9.999239e-01, 9.837760e-03, -7.445048e-03, -9.869795e-03, 9.999421e-01,
       -4.278459e-03, 7.402527e-03, 4.351614e-03, 9.999631e-01},
      {});
  const Eigen::Isometry3d cam_T_velo = FromRt(
      {7.533745e-03, -9.999714e-01, -6.166020e-04, 1.480249e-02, 7.280733e-04,
       -9.998902e-01, 9.998621e-01, 7.523790e-03, 1.480755e-02},
      {-4.069766e-03, -7.631618e-02, -2.717806e-01});
  const Eigen::Isometry3d velo_T_imu = FromRt(
      {9.999976e-01, 7.553071e-04, -2.035826e-03, -7.854027e-04, 9.998898e-01,
       -1.482298e-02, 2.024406e-03, 1.482454e-02, 9.998881e-01},
      {-8.086759e-01, 3.195559e-01, -7.997231e-01});
  const Eigen::Matrix4d expected =
      (rect_T_cam0 * cam_T_velo * velo_T_imu).matrix().inverse();
  const Eigen::Matrix4d from_mount = VehicleTCamera(c.mount).matrix();
  EXPECT_LT((from_mount - expected).cwiseAbs().maxCoeff(), 1e-5)
      << "mount:\n"
      << from_mount << "\nexpected:\n"
      << expected;
  EXPECT_LT((kitti->vehicle_T_camera.matrix() - expected).cwiseAbs().maxCoeff(),
            1e-5);
  // Sanity of the numbers: camera ~1.1 m ahead of and ~0.7 m above the IMU,
  // 0.32 m to its right, looking forward with small angles.
  EXPECT_NEAR(c.mount.x_m, 1.08, 0.02);
  EXPECT_NEAR(c.mount.y_m, -0.32, 0.02);
  EXPECT_NEAR(c.mount.z_m, 0.73, 0.02);
  EXPECT_LT(std::abs(c.mount.roll_rad), 0.03);
  EXPECT_LT(std::abs(c.mount.pitch_rad), 0.03);
  EXPECT_LT(std::abs(c.mount.yaw_rad), 0.03);

  // Drive from oxts.
  const Drive& d = kitti->drive;
  EXPECT_EQ(d.name, "2011_09_26_drive_0001_sync");
  EXPECT_TRUE(d.gnss.empty());
  ASSERT_EQ(d.can.size(), 3u);
  ASSERT_EQ(d.truth.size(), 3u);
  EXPECT_NEAR(d.can[0].t_s, 1317042145.951199337, 1e-6);
  EXPECT_DOUBLE_EQ(d.can[0].speed_mps, 4.0);
  EXPECT_DOUBLE_EQ(d.can[2].speed_mps, 5.0);
  EXPECT_DOUBLE_EQ(d.can[0].yaw_rate_radps, -0.005);
  EXPECT_DOUBLE_EQ(d.can[2].yaw_rate_radps, 0.015);
  EXPECT_DOUBLE_EQ(d.truth[1].lat_deg, 49.015003823272 + 1e-5);
  EXPECT_DOUBLE_EQ(d.truth[1].lon_deg, 8.4342971002335 + 2e-5);
  EXPECT_DOUBLE_EQ(d.truth[2].alt_m, 116.43032836914 + 0.2);
  EXPECT_EQ(d.truth[2].t_s, d.can[2].t_s);
  bool gnss_note = false;
  for (const std::string& n : d.notes) {
    if (n.find("no GNSS fixes") != std::string::npos) gnss_note = true;
  }
  EXPECT_TRUE(gnss_note);
}

TEST_F(KittiReaderTest, CalibrationInTheDriveFolderWins) {
  WriteValid();
  std::string cam = kCamToCam;
  cam.replace(cam.find("-3.875744e+02"), 13, "-3.607600e+02");
  Write("calib_cam_to_cam.txt", cam);
  StatusOr<KittiRaw> kitti = ReadKittiRaw(drive() + "/");
  ASSERT_TRUE(kitti.ok()) << kitti.status().message();
  EXPECT_DOUBLE_EQ(kitti->stereo.calibration.baseline_m, 360.76 / 721.5377);
  EXPECT_EQ(kitti->drive.name, "2011_09_26_drive_0001_sync");
}

TEST_F(KittiReaderTest, OxtsDriveNeedsNoImagesNorCalibration) {
  WriteValid();
  fs::remove_all(drive_ / "image_00");
  fs::remove(date_ / "calib_cam_to_cam.txt");
  ASSERT_FALSE(ReadKittiRaw(drive()).ok());
  StatusOr<Drive> d = ReadKittiOxtsDrive(drive());
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->name, "2011_09_26_drive_0001_sync");
  ASSERT_EQ(d->can.size(), 3u);
  EXPECT_DOUBLE_EQ(d->can[1].speed_mps, 4.5);
  EXPECT_DOUBLE_EQ(d->can[1].yaw_rate_radps, 0.005);
  ASSERT_EQ(d->truth.size(), 3u);
  EXPECT_DOUBLE_EQ(d->truth[0].lat_deg, 49.015003823272);
  EXPECT_TRUE(d->gnss.empty());
  ASSERT_EQ(d->notes.size(), 1u);
  EXPECT_NE(d->notes[0].find("no GNSS fixes"), std::string::npos);
}

TEST_F(KittiReaderTest, MalformedOxts) {
  WriteValid();
  // vf (the 9th value) not a number.
  std::string bad =
      "49.0 8.4 116.0 0.03 0.009 -2.6 -3.5 -2.2 fast 0.01 "
      "-0.02 0.1 0.2 9.8 0.1 0.2 9.8 0.001 0.002 0.003 0.001 "
      "0.002 0.01 0.35 0.02 4 10 4 4 0\n";
  Write("oxts/data/0000000001.txt", bad);
  ExpectError(
      {"oxts/data/0000000001.txt:1", "column 'vf'", "not a number: 'fast'"});
  // wu (the 23rd) not finite.
  bad =
      "49.0 8.4 116.0 0.03 0.009 -2.6 -3.5 -2.2 4 0.01 -0.02 0.1 0.2 9.8 "
      "0.1 0.2 9.8 0.001 0.002 0.003 0.001 0.002 nan 0.35 0.02 4 10 4 4 0\n";
  Write("oxts/data/0000000001.txt", bad);
  ExpectError(
      {"oxts/data/0000000001.txt:1", "column 'wu'", "not a finite number"});
  Write("oxts/data/0000000002.txt", "49.0 8.4 116.0\n");
  Write("oxts/data/0000000001.txt", OxtsLine(49.0, 8.4, 116.0, 4.0, 0.0));
  ExpectError({"oxts/data/0000000002.txt:1", "expected 30", "got 3"});
  Write("oxts/data/0000000002.txt", OxtsLine(91.0, 8.4, 116.0, 4.0, 0.0));
  ExpectError({"oxts/data/0000000002.txt:1", "column 'lat'", "latitude"});
  fs::remove(drive_ / "oxts" / "data" / "0000000002.txt");
  ExpectError({"oxts/timestamps.txt:3", "oxts file not found"});
}

TEST_F(KittiReaderTest, MalformedTimestamps) {
  WriteValid();
  Write("image_00/timestamps.txt",
        "2011-09-26 13:02:25.964389445\n2011-09-26 13:62:26.068370048\n"
        "2011-09-26 13:02:26.172370385\n");
  ExpectError({"image_00/timestamps.txt:2", "column 'timestamp'",
               "expected 'YYYY-MM-DD HH:MM:SS"});
  Write("image_00/timestamps.txt",
        "2011-09-26 13:02:25.964389445\n2011-09-26 13:02:25.964389445\n"
        "2011-09-26 13:02:26.172370385\n");
  ExpectError({"image_00/timestamps.txt:2", "not strictly increasing"});
  Write("image_00/timestamps.txt", kImage00Times);
  Write("oxts/timestamps.txt",
        "2011-09-26 13:02:25.951199337\n2011-09-26 13:02:25.951199337\n"
        "2011-09-26 13:02:24.0\n");
  ExpectError({"oxts/timestamps.txt:3", "time goes backwards"});
  Write("oxts/timestamps.txt", kOxtsTimes);
  Write("image_01/timestamps.txt", "2011-09-26 13:02:25.964379213\n");
  ExpectError({"image_00/timestamps.txt has 3 frames", "has 1"});
  Write("image_01/timestamps.txt", kImage01Times);
  fs::remove(drive_ / "image_01" / "data" / "0000000002.png");
  ExpectError({"image_01/timestamps.txt:3", "image not found",
               "image_01/data/0000000002.png"});
}

TEST_F(KittiReaderTest, MalformedCalibration) {
  WriteValid();
  std::string cam = kCamToCam;
  cam.replace(cam.find(" 0.000000e+00\n", cam.find("P_rect_01")), 13, "");
  WriteFile(date_ / "calib_cam_to_cam.txt", cam);
  ExpectError({"calib_cam_to_cam.txt:7", "column 'P_rect_01'",
               "expected 12 values, got 11"});
  cam = kCamToCam;
  cam.replace(cam.find("-3.875744e+02"), 13, "3.875744e+02");
  WriteFile(date_ / "calib_cam_to_cam.txt", cam);
  ExpectError({"calib_cam_to_cam.txt:7", "column 'P_rect_01'", "baseline",
               "must be > 0"});
  cam = kCamToCam;
  cam.replace(cam.find("9.999421e-01"), 12, "9.0e-01");
  WriteFile(date_ / "calib_cam_to_cam.txt", cam);
  ExpectError(
      {"calib_cam_to_cam.txt:5", "column 'R_rect_00'", "not orthonormal"});
  WriteFile(date_ / "calib_cam_to_cam.txt", kCamToCam);
  std::string velo = kVeloToCam;
  velo.replace(velo.find("-7.631618e-02"), 13, "-7.6e-02abc");
  WriteFile(date_ / "calib_velo_to_cam.txt", velo);
  ExpectError(
      {"calib_velo_to_cam.txt:3", "column 'T'", "value 2", "not a number"});
  fs::remove(date_ / "calib_velo_to_cam.txt");
  ExpectError({"calib_velo_to_cam.txt", "calibration file not found"});
}

TEST(ParseKittiTimestampTest, AcceptsKittiFormOnly) {
  double t = 0.0;
  ASSERT_TRUE(ParseKittiTimestamp("2011-09-26 13:02:25.964389445", &t));
  EXPECT_NEAR(t, 1317042145.964389445, 1e-6);
  ASSERT_TRUE(ParseKittiTimestamp(" 1970-01-01 00:00:01 ", &t));
  EXPECT_DOUBLE_EQ(t, 1.0);
  ASSERT_TRUE(ParseKittiTimestamp("2012-02-29 23:59:59.5", &t));
  EXPECT_DOUBLE_EQ(t, 1330559999.5);
  for (const char* bad :
       {"", "2011-09-26", "2011-09-26 13:02", "2011-13-26 13:02:25",
        "2011-02-30 13:02:25", "2011-09-26 24:00:00", "2011-09-26 13:02:25.",
        "2011-09-26 13:02:25.1234567890", "2011-09-26T13:02:25",
        "2011-09-26 13:02:25.96x", "2011-9-26 13:02:25"}) {
    EXPECT_FALSE(ParseKittiTimestamp(bad, &t)) << bad;
  }
}

}  // namespace
}  // namespace pgloc
