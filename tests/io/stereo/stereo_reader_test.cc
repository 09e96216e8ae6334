#include "io/stereo/stereo_reader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>

#include "io/stereo/calib_fixtures.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

const char kTimes[] =
    "frame,t\n"
    "000000,10.0\n"
    "000001,10.1\n"
    "000002,10.2\n";

const char kCalib[] =
    "# rectified pair\n"
    "fx: 718.856\n"
    "fy: 718.5\n"
    "cx: 607.1928\n"
    "cy: 185.2157\n"
    "baseline: 0.537  # m\n"
    "x: 1.5\n"
    "y: -0.25\n"
    "z: 1.65\n"
    "roll: 0.01\n"
    "pitch: -0.02\n"
    "yaw: 0.03\n";

class StereoReaderTest : public testutil::TempDirTest {
 protected:
  StereoReaderTest() : TempDirTest("drive") {
    fs::create_directories(dir_ / "stereo" / "left");
    fs::create_directories(dir_ / "stereo" / "right");
  }
  std::string Write(const std::string& name, const std::string& contents) {
    return TempDirTest::Write("stereo/" + name, contents);
  }
  // Three frames with dummy image files (the reader only checks existence).
  void WriteValid() {
    Write("times.csv", kTimes);
    Write("calib.yaml", kCalib);
    for (const char* f : {"000000", "000001", "000002"}) {
      Write(std::string("left/") + f + ".png", "not really a png");
      Write(std::string("right/") + f + ".png", "not really a png");
    }
  }
  std::string drive() const { return dir_.string(); }
  std::string stereo() const { return (dir_ / "stereo").string(); }

  // Expects an error whose message contains every piece.
  void ExpectError(std::initializer_list<std::string> pieces) {
    StatusOr<StereoSequence> seq = ReadPglocStereo(drive());
    ASSERT_FALSE(seq.ok());
    for (const std::string& piece : pieces) {
      EXPECT_NE(seq.status().message().find(piece), std::string::npos)
          << "missing '" << piece << "' in: " << seq.status().message();
    }
  }
};

TEST_F(StereoReaderTest, ReadsFixture) {
  WriteValid();
  StatusOr<StereoSequence> seq = ReadPglocStereo(drive());
  ASSERT_TRUE(seq.ok()) << seq.status().message();
  EXPECT_TRUE(seq->rectified);
  EXPECT_EQ(seq->source, stereo());
  ASSERT_EQ(seq->frames.size(), 3u);
  EXPECT_EQ(seq->frames[0].frame, "000000");
  EXPECT_DOUBLE_EQ(seq->frames[0].t_s, 10.0);
  EXPECT_DOUBLE_EQ(seq->frames[2].t_s, 10.2);
  EXPECT_EQ(seq->frames[1].left_path, stereo() + "/left/000001.png");
  EXPECT_EQ(seq->frames[1].right_path, stereo() + "/right/000001.png");
  const StereoCalibration& c = seq->calibration;
  EXPECT_DOUBLE_EQ(c.fx_px, 718.856);
  EXPECT_DOUBLE_EQ(c.fy_px, 718.5);
  EXPECT_DOUBLE_EQ(c.cx_px, 607.1928);
  EXPECT_DOUBLE_EQ(c.cy_px, 185.2157);
  EXPECT_DOUBLE_EQ(c.baseline_m, 0.537);
  EXPECT_EQ(c.width_px, 0);
  EXPECT_EQ(c.height_px, 0);
  EXPECT_DOUBLE_EQ(c.mount.x_m, 1.5);
  EXPECT_DOUBLE_EQ(c.mount.y_m, -0.25);
  EXPECT_DOUBLE_EQ(c.mount.z_m, 1.65);
  EXPECT_DOUBLE_EQ(c.mount.roll_rad, 0.01);
  EXPECT_DOUBLE_EQ(c.mount.pitch_rad, -0.02);
  EXPECT_DOUBLE_EQ(c.mount.yaw_rad, 0.03);
}

TEST_F(StereoReaderTest, ColumnsInAnyOrderCommentsAndSize) {
  WriteValid();
  Write("times.csv", "# made by a test\nt,extra,frame\n5.5,x,000001\n");
  Write("calib.yaml", std::string("%YAML 1.2\n---\n") + kCalib +
                          "width: 1241\nheight: '376'\nnote: \"a # b\"\n");
  StatusOr<StereoSequence> seq = ReadPglocStereo(drive());
  ASSERT_TRUE(seq.ok()) << seq.status().message();
  ASSERT_EQ(seq->frames.size(), 1u);
  EXPECT_EQ(seq->frames[0].frame, "000001");
  EXPECT_DOUBLE_EQ(seq->frames[0].t_s, 5.5);
  EXPECT_EQ(seq->calibration.width_px, 1241);
  EXPECT_EQ(seq->calibration.height_px, 376);
}

TEST_F(StereoReaderTest, MissingFolderAndFiles) {
  fs::remove_all(dir_ / "stereo");
  StatusOr<StereoSequence> seq = ReadPglocStereo(drive());
  ASSERT_FALSE(seq.ok());
  EXPECT_EQ(seq.status().code(), StatusCode::kNotFound);
  EXPECT_NE(seq.status().message().find("stereo folder not found"),
            std::string::npos);

  fs::create_directories(dir_ / "stereo");
  Write("times.csv", kTimes);
  seq = ReadPglocStereo(drive());
  ASSERT_FALSE(seq.ok());
  EXPECT_EQ(seq.status().code(), StatusCode::kNotFound);
  EXPECT_NE(seq.status().message().find("calib.yaml"), std::string::npos);
}

TEST_F(StereoReaderTest, MissingTimeColumn) {
  WriteValid();
  Write("times.csv", "frame,time\n000000,10.0\n");
  ExpectError({"times.csv:1", "column 't'"});
}

TEST_F(StereoReaderTest, TimeNotIncreasing) {
  WriteValid();
  Write("times.csv", "frame,t\n000000,10.0\n000001,10.1\n000002,10.1\n");
  ExpectError(
      {"times.csv:4", "column 't'", "not strictly increasing", "at line 3"});
}

TEST_F(StereoReaderTest, NonNumericTime) {
  WriteValid();
  Write("times.csv", "frame,t\n000000,10.0\n000001,ten\n");
  ExpectError({"times.csv:3", "column 't'", "not a number: 'ten'"});
}

TEST_F(StereoReaderTest, MissingImage) {
  WriteValid();
  fs::remove(dir_ / "stereo" / "right" / "000001.png");
  ExpectError({"times.csv:3", "column 'frame'", "right image not found",
               "right/000001.png"});
  fs::remove(dir_ / "stereo" / "left" / "000000.png");
  ExpectError({"times.csv:2", "column 'frame'", "left image not found"});
}

TEST_F(StereoReaderTest, BadFrameNames) {
  WriteValid();
  Write("times.csv", "frame,t\n000000,1\n../000001,2\n");
  ExpectError({"times.csv:3", "column 'frame'", "path separator"});
  Write("times.csv", "frame,t\n000000,1\n,2\n");
  ExpectError({"times.csv:3", "column 'frame'", "empty"});
  Write("times.csv", "frame,t\n000000,1\n000001,2\n000000,3\n");
  ExpectError({"times.csv:4", "column 'frame'", "duplicated frame", "line 2"});
  Write("times.csv", "frame,t\n");
  ExpectError({"times.csv", "no frames"});
}

TEST_F(StereoReaderTest, MissingCalibKey) {
  WriteValid();
  std::string calib = kCalib;
  calib.erase(calib.find("cy:"),
              calib.find('\n', calib.find("cy:")) + 1 - calib.find("cy:"));
  Write("calib.yaml", calib);
  ExpectError({"calib.yaml", "column 'cy'", "required key not found"});
}

TEST_F(StereoReaderTest, NonNumericBaseline) {
  WriteValid();
  std::string calib = kCalib;
  calib.replace(calib.find("0.537"), 5, "half a metre");
  Write("calib.yaml", calib);
  ExpectError(
      {"calib.yaml:6", "column 'baseline'", "not a number: 'half a metre'"});
}

TEST_F(StereoReaderTest, BadCalibValues) {
  WriteValid();
  std::string calib = kCalib;
  calib.replace(calib.find("0.537"), 5, "-0.5");
  Write("calib.yaml", calib);
  ExpectError({"calib.yaml:6", "column 'baseline'", "must be > 0"});

  calib = kCalib;
  calib.replace(calib.find("718.856"), 7, "nan");
  Write("calib.yaml", calib);
  ExpectError({"calib.yaml:2", "column 'fx'", "not a finite number"});

  calib = kCalib;
  calib.replace(calib.find("718.5"), 5, "0");
  Write("calib.yaml", calib);
  ExpectError({"calib.yaml:3", "column 'fy'", "must be > 0"});

  Write("calib.yaml", std::string(kCalib) + "width: 12.5\n");
  ExpectError({"calib.yaml:13", "column 'width'", "not an integer"});
  Write("calib.yaml", std::string(kCalib) + "height: 0\n");
  ExpectError({"calib.yaml:13", "column 'height'", "must be > 0"});
}

TEST_F(StereoReaderTest, YamlOutsideTheSubset) {
  WriteValid();
  Write("calib.yaml", std::string(kCalib) + "fx: 700\n");
  ExpectError({"calib.yaml:13", "column 'fx'", "duplicated key", "line 2"});
  Write("calib.yaml", std::string(kCalib) + "\tz2: 1\n");
  ExpectError({"calib.yaml:13", "tab in indentation"});
  Write("calib.yaml", std::string(kCalib) + "just words\n");
  ExpectError({"calib.yaml:13", "expected 'key: value'"});
  Write("calib.yaml", std::string(kCalib) + "extra: 'open\n");
  ExpectError({"calib.yaml:13", "unterminated quote"});
  Write("calib.yaml", std::string(kCalib) + "  deeper: 1\n");
  ExpectError({"calib.yaml:13", "illegal map value"});
  Write("calib.yaml", std::string(kCalib) + "m: [{a: 1}]\n");
  ExpectError({"calib.yaml:13", "column 'm'", "lists of mappings"});
  Write("calib.yaml", std::string(kCalib) + "l: [1, 2\n");
  ExpectError({"calib.yaml:13", "list '[' is not closed"});
  // A nested fx is a different key, so fx is still the top-level one, and a
  // list where a number is expected is refused.
  Write("calib.yaml", "sub:\n  fx: 1\n" + std::string(kCalib));
  EXPECT_TRUE(ReadPglocStereo(drive()).ok());
  std::string calib = kCalib;
  calib.replace(calib.find("0.537"), 5, "[0.5]");
  Write("calib.yaml", calib);
  ExpectError({"calib.yaml:6", "column 'baseline'", "got a list"});
}

TEST_F(StereoReaderTest, CalibRoundTripsExactly) {
  StereoCalibration c;
  c.fx_px = 0.1 + 0.2 + 700.0;
  c.fy_px = 1.0 / 3.0 * 2100.0;
  c.cx_px = -1e-17;
  c.cy_px = 123456.789012345678;
  c.baseline_m = 0.1 + 0.2;
  c.width_px = 752;
  c.height_px = 480;
  c.mount.x_m = 1.0 / 7.0;
  c.mount.y_m = -2.5e-300;
  c.mount.z_m = 1e21;
  c.mount.roll_rad = -M_PI;
  c.mount.pitch_rad = std::nextafter(0.0, 1.0);
  c.mount.yaw_rad = 2.0 / 3.0;
  const std::string path = (dir_ / "stereo" / "calib.yaml").string();
  ASSERT_TRUE(WriteStereoCalibYaml(path, c).ok());
  EXPECT_FALSE(fs::exists(path + ".tmp." + std::to_string(::getpid())));
  StatusOr<StereoCalibration> back = ReadStereoCalibYaml(path);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->fx_px, c.fx_px);
  EXPECT_EQ(back->fy_px, c.fy_px);
  EXPECT_EQ(back->cx_px, c.cx_px);
  EXPECT_EQ(back->cy_px, c.cy_px);
  EXPECT_EQ(back->baseline_m, c.baseline_m);
  EXPECT_EQ(back->width_px, 752);
  EXPECT_EQ(back->height_px, 480);
  EXPECT_EQ(back->mount.x_m, c.mount.x_m);
  EXPECT_EQ(back->mount.y_m, c.mount.y_m);
  EXPECT_EQ(back->mount.z_m, c.mount.z_m);
  EXPECT_EQ(back->mount.roll_rad, c.mount.roll_rad);
  EXPECT_EQ(back->mount.pitch_rad, c.mount.pitch_rad);
  EXPECT_EQ(back->mount.yaw_rad, c.mount.yaw_rad);

  // Without a size, no width/height lines and 0 back.
  c.width_px = 0;
  c.height_px = 0;
  ASSERT_TRUE(WriteStereoCalibYaml(path, c).ok());
  back = ReadStereoCalibYaml(path);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->width_px, 0);
  EXPECT_EQ(back->height_px, 0);
}

TEST_F(StereoReaderTest, WriterRefusesWhatTheReaderWould) {
  const std::string path = (dir_ / "stereo" / "calib.yaml").string();
  StereoCalibration c;
  c.fx_px = 500.0;
  c.fy_px = 500.0;
  c.baseline_m = 0.0;
  Status s = WriteStereoCalibYaml(path, c);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("baseline"), std::string::npos) << s.message();
  c.baseline_m = 0.2;
  c.mount.yaw_rad = std::nan("");
  s = WriteStereoCalibYaml(path, c);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("yaw"), std::string::npos) << s.message();
  EXPECT_FALSE(fs::exists(path));
}

TEST(MountFromVehicleTCameraTest, InvertsVehicleTCamera) {
  const CameraMount mounts[] = {
      {0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {1.2, -0.3, 1.6, 0.05, -0.1, 0.2},
      {-2.0, 0.5, 0.9, -3.0, 1.2, 3.1},
      {0.0, 0.0, 0.0, 0.0, 0.0, M_PI / 2.0},  // looking left
  };
  for (const CameraMount& m : mounts) {
    const CameraMount back = MountFromVehicleTCamera(VehicleTCamera(m));
    EXPECT_NEAR(back.x_m, m.x_m, 1e-12);
    EXPECT_NEAR(back.y_m, m.y_m, 1e-12);
    EXPECT_NEAR(back.z_m, m.z_m, 1e-12);
    EXPECT_NEAR(back.roll_rad, m.roll_rad, 1e-12);
    EXPECT_NEAR(back.pitch_rad, m.pitch_rad, 1e-12);
    EXPECT_NEAR(back.yaw_rad, m.yaw_rad, 1e-12);
  }
  // Gimbal lock (camera looking straight down): the matrix still round-trips.
  const CameraMount down{0.0, 0.0, 2.0, 0.3, M_PI / 2.0, 0.4};
  const Eigen::Isometry3d t = VehicleTCamera(down);
  const CameraMount back = MountFromVehicleTCamera(t);
  EXPECT_NEAR(back.pitch_rad, M_PI / 2.0, 1e-9);
  EXPECT_NEAR((VehicleTCamera(back).matrix() - t.matrix()).norm(), 0.0, 1e-9);
}

// The first 24 bytes of a PNG (signature and IHDR with its size), enough for
// the size the raw calibrations may leave out.
std::string PngHeader(uint32_t width, uint32_t height) {
  std::string png("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR", 16);
  for (uint32_t v : {width, height}) {
    for (int shift = 24; shift >= 0; shift -= 8) {
      png += static_cast<char>((v >> shift) & 0xff);
    }
  }
  return png + std::string("\x08\x00\x00\x00\x00", 5);
}

TEST_F(StereoReaderTest, KalibrCamchainGivesARawSequence) {
  WriteValid();
  fs::remove(stereo() + "/calib.yaml");
  Write("camchain.yaml", calib_fixtures::kCamchain);
  StatusOr<StereoSequence> seq = ReadPglocStereo(drive());
  ASSERT_TRUE(seq.ok()) << seq.status().message();
  EXPECT_FALSE(seq->rectified);
  EXPECT_EQ(seq->frames.size(), 3u);
  EXPECT_EQ(seq->left_raw.width_px, 752);
  EXPECT_EQ(seq->right_raw.height_px, 480);
  EXPECT_EQ(seq->left_raw.K(0, 0), 458.654);
  EXPECT_EQ(seq->right_raw.K(1, 2), 255.238);
  EXPECT_EQ(seq->right_raw.distortion,
            (std::vector<double>{-0.28368365, 0.07451284, -0.00010473,
                                 -3.55590700e-05}));
  EXPECT_NEAR(seq->right_T_left.translation().x(), -0.11007380812716307, 1e-15);
  // No mount.yaml: the camera at the vehicle origin looking ahead.
  EXPECT_EQ(seq->calibration.mount.x_m, 0.0);
  EXPECT_EQ(seq->calibration.mount.yaw_rad, 0.0);
  Write("mount.yaml",
        "x: 1.5\ny: -0.25\nz: 1.65\nroll: 0.01\npitch: -0.02\n"
        "yaw: 0.03\n");
  seq = ReadPglocStereo(drive());
  ASSERT_TRUE(seq.ok()) << seq.status().message();
  EXPECT_EQ(seq->calibration.mount.x_m, 1.5);
  EXPECT_EQ(seq->calibration.mount.pitch_rad, -0.02);
  Write("mount.yaml", "x: 1.5\ny: -0.25\nz: 1.65\nroll: 0.01\npitch: -0.02\n");
  ExpectError({"mount.yaml: column 'yaw': required key not found"});
  fs::remove(stereo() + "/mount.yaml");
  // Damage in the camchain names it, its line and the key.
  Write("camchain.yaml", std::string(calib_fixtures::kCamchain) + "cam0: {}\n");
  ExpectError(
      {"camchain.yaml:23: column 'cam0': duplicated key (also at "
       "line 1)"});
  // calib.yaml and camchain.yaml together: which one is meant?
  Write("camchain.yaml", calib_fixtures::kCamchain);
  Write("calib.yaml", kCalib);
  ExpectError({stereo() + ": both calib.yaml and camchain.yaml: keep the one "
                          "that describes these images"});
}

TEST_F(StereoReaderTest, OpenCvCalibYamlGivesARawSequence) {
  WriteValid();
  Write("calib.yaml", calib_fixtures::kOpenCv);
  StatusOr<StereoSequence> seq = ReadPglocStereo(drive());
  ASSERT_TRUE(seq.ok()) << seq.status().message();
  EXPECT_FALSE(seq->rectified);
  EXPECT_EQ(seq->left_raw.width_px, 752);
  EXPECT_EQ(seq->left_raw.K(0, 2), 367.215);
  EXPECT_EQ(seq->left_raw.distortion.size(), 4u);
  EXPECT_NEAR(seq->right_T_left.translation().norm(), 0.11007784219173736,
              1e-15);
  // Without imageSize the size is the first pair's (PNG header), which
  // must be a PNG, and the same on both sides.
  std::string calib = calib_fixtures::kOpenCv;
  calib.erase(calib.find("imageSize"));
  Write("calib.yaml", calib);
  ExpectError({stereo() + "/left/000000.png: not a PNG image (its size is "
                          "needed for the raw calibration; or give "
                          "image_width and image_height)"});
  Write("left/000000.png", PngHeader(640, 400));
  Write("right/000000.png", PngHeader(640, 400));
  seq = ReadPglocStereo(drive());
  ASSERT_TRUE(seq.ok()) << seq.status().message();
  EXPECT_EQ(seq->left_raw.width_px, 640);
  EXPECT_EQ(seq->right_raw.height_px, 400);
  Write("right/000000.png", PngHeader(640, 480));
  ExpectError({stereo() + "/right/000000.png: size 640x480 differs from the "
                          "left image's 640x400"});
  // A pgloc calib.yaml damaged is still reported as pgloc's.
  Write("calib.yaml", "fx: 1\n");
  ExpectError({"calib.yaml: column 'fy': required key not found"});
}

}  // namespace
}  // namespace pgloc
