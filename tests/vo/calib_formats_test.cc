// One rig, four calibration files: EuRoC's sensor.yaml pair, a Kalibr
// camchain.yaml, an OpenCV FileStorage calib.yaml (cv::stereoCalibrate's K1
// D1 K2 D2 R T) and pgloc's own rectified calib.yaml. Read from disk as
// `pgloc vo` reads them, they must give the same rectified geometry (focal,
// principal point, baseline, rectifying rotations) to 1e-9.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "io/drive/euroc_reader.h"
#include "io/stereo/calib_fixtures.h"
#include "io/stereo/stereo_reader.h"
#include "support/test_support.h"
#include "vo/rectify.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

class CalibFormatsTest : public ::testing::Test {
 protected:
  void Write(const fs::path& path, const std::string& contents) {
    testutil::WriteFile(path.string(), contents);
  }
  // An EuRoC folder with two frames (the readers only check that the
  // images exist).
  std::string EurocFolder() {
    const fs::path mav0 = root_ / "euroc" / "mav0";
    for (const char* cam : {"cam0", "cam1"}) {
      Write(mav0 / cam / "data.csv",
            "#timestamp [ns],filename\n1403636579763555584,"
            "1403636579763555584.png\n1403636579813555456,"
            "1403636579813555456.png\n");
      Write(mav0 / cam / "data" / "1403636579763555584.png", "x");
      Write(mav0 / cam / "data" / "1403636579813555456.png", "x");
    }
    Write(mav0 / "cam0" / "sensor.yaml", calib_fixtures::kEurocCam0);
    Write(mav0 / "cam1" / "sensor.yaml", calib_fixtures::kEurocCam1);
    return (root_ / "euroc").string();
  }
  // A pgloc drive whose stereo/ holds `name` with `contents`.
  std::string PglocFolder(const std::string& drive, const std::string& name,
                          const std::string& contents) {
    const fs::path stereo = root_ / drive / "stereo";
    Write(stereo / "times.csv", "frame,t\n000000,10.0\n000001,10.05\n");
    for (const char* side : {"left", "right"}) {
      Write(stereo / side / "000000.png", "x");
      Write(stereo / side / "000001.png", "x");
    }
    Write(stereo / name, contents);
    return (root_ / drive).string();
  }

  static void ExpectSameGeometry(const StereoRectifier& a,
                                 const StereoRectifier& b) {
    const StereoCalibration& ca = a.calibration();
    const StereoCalibration& cb = b.calibration();
    EXPECT_NEAR(ca.fx_px, cb.fx_px, 1e-9);
    EXPECT_NEAR(ca.fy_px, cb.fy_px, 1e-9);
    EXPECT_NEAR(ca.cx_px, cb.cx_px, 1e-9);
    EXPECT_NEAR(ca.cy_px, cb.cy_px, 1e-9);
    EXPECT_NEAR(ca.baseline_m, cb.baseline_m, 1e-9);
    EXPECT_EQ(ca.width_px, cb.width_px);
    EXPECT_EQ(ca.height_px, cb.height_px);
    EXPECT_LE(
        (VehicleTCamera(ca.mount).matrix() - VehicleTCamera(cb.mount).matrix())
            .cwiseAbs()
            .maxCoeff(),
        1e-9);
  }

  testutil::TempDir tmp_{"pgloc_calib_formats_test"};
  const fs::path root_ = tmp_.path();
};

TEST_F(CalibFormatsTest, SameRigSameRectifiedGeometry) {
  StatusOr<StereoSequence> euroc = ReadEurocStereo(EurocFolder());
  ASSERT_TRUE(euroc.ok()) << euroc.status().message();
  StatusOr<StereoSequence> kalibr = ReadPglocStereo(
      PglocFolder("kalibr", "camchain.yaml", calib_fixtures::kCamchain));
  ASSERT_TRUE(kalibr.ok()) << kalibr.status().message();
  StatusOr<StereoSequence> opencv = ReadPglocStereo(
      PglocFolder("opencv", "calib.yaml", calib_fixtures::kOpenCv));
  ASSERT_TRUE(opencv.ok()) << opencv.status().message();

  StatusOr<StereoRectifier> r_euroc = StereoRectifier::Create(*euroc);
  ASSERT_TRUE(r_euroc.ok()) << r_euroc.status().message();
  StatusOr<StereoRectifier> r_kalibr = StereoRectifier::Create(*kalibr);
  ASSERT_TRUE(r_kalibr.ok()) << r_kalibr.status().message();
  StatusOr<StereoRectifier> r_opencv = StereoRectifier::Create(*opencv);
  ASSERT_TRUE(r_opencv.ok()) << r_opencv.status().message();
  EXPECT_FALSE(r_kalibr->passthrough());
  EXPECT_FALSE(r_opencv->passthrough());

  // The EuRoC rig's rectified pair: 11 cm baseline, focal of the zoom that
  // keeps only valid pixels (alpha 0).
  const StereoCalibration& c = r_euroc->calibration();
  EXPECT_NEAR(c.baseline_m, 0.11007784219173736, 1e-9);
  EXPECT_GT(c.fx_px, 300.0);
  EXPECT_LT(c.fx_px, 460.0);
  ExpectSameGeometry(*r_euroc, *r_kalibr);
  ExpectSameGeometry(*r_euroc, *r_opencv);
  for (const StereoRectifier* r : {&*r_kalibr, &*r_opencv}) {
    EXPECT_LE((r->left_rect_R_raw() - r_euroc->left_rect_R_raw())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-9);
    EXPECT_LE((r->right_rect_R_raw() - r_euroc->right_rect_R_raw())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-9);
  }

  // pgloc's calib.yaml of that rectified pair (as a user would write it
  // after rectifying the images once) reads back the same geometry.
  const std::string pgloc = PglocFolder("pgloc", "calib.yaml", "");
  ASSERT_TRUE(WriteStereoCalibYaml(pgloc + "/stereo/calib.yaml", c).ok());
  StatusOr<StereoSequence> rectified = ReadPglocStereo(pgloc);
  ASSERT_TRUE(rectified.ok()) << rectified.status().message();
  EXPECT_TRUE(rectified->rectified);
  StatusOr<StereoRectifier> r_pgloc = StereoRectifier::Create(*rectified);
  ASSERT_TRUE(r_pgloc.ok()) << r_pgloc.status().message();
  EXPECT_TRUE(r_pgloc->passthrough());
  ExpectSameGeometry(*r_euroc, *r_pgloc);
}

TEST_F(CalibFormatsTest, MountYamlTurnsTheRawLeftCamera) {
  // A raw rig with mount.yaml: the rectified mount is the raw left camera's
  // turned by R1, as for every raw sequence (vo/rectify.h).
  const std::string drive =
      PglocFolder("kalibr", "camchain.yaml", calib_fixtures::kCamchain);
  Write(root_ / "kalibr" / "stereo" / "mount.yaml",
        "x: 1.5\ny: 0.2\nz: 1.6\nroll: 0\npitch: 0.05\nyaw: -0.1\n");
  StatusOr<StereoSequence> seq = ReadPglocStereo(drive);
  ASSERT_TRUE(seq.ok()) << seq.status().message();
  StatusOr<StereoRectifier> r = StereoRectifier::Create(*seq);
  ASSERT_TRUE(r.ok()) << r.status().message();
  Eigen::Isometry3d unrotate = Eigen::Isometry3d::Identity();
  unrotate.linear() = r->left_rect_R_raw().transpose();
  const Eigen::Isometry3d expected =
      VehicleTCamera(seq->calibration.mount) * unrotate;
  EXPECT_LE(
      (VehicleTCamera(r->calibration().mount).matrix() - expected.matrix())
          .cwiseAbs()
          .maxCoeff(),
      1e-9);
  EXPECT_NEAR(r->calibration().mount.x_m, 1.5, 1e-12);
}

}  // namespace
}  // namespace pgloc
