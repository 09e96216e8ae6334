#include "io/drive/euroc_reader.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

const std::string kEuroc =
    std::string(PGLOC_SHARED_DIR) + "/datasets/euroc-micro-stereo";

TEST(EurocSharedTest, ReadsMicroStereo) {
  if (!fs::is_directory(kEuroc + "/mav0")) {
    GTEST_SKIP() << "EuRoC micro stereo not found at " << kEuroc;
  }
  std::vector<std::string> notes;
  StatusOr<StereoSequence> seq = ReadEurocStereo(kEuroc, &notes);
  ASSERT_TRUE(seq.ok()) << seq.status().message();
  EXPECT_TRUE(notes.empty());
  EXPECT_FALSE(seq->rectified);
  EXPECT_EQ(seq->source, kEuroc + "/mav0");
  ASSERT_EQ(seq->frames.size(), 30u);
  EXPECT_EQ(seq->frames.front().frame, "1403715273262142976");
  EXPECT_EQ(seq->frames.back().frame, "1403715274712143104");
  EXPECT_NEAR(seq->frames.front().t_s, 1403715273.262142976, 1e-6);
  EXPECT_NEAR(seq->frames.back().t_s - seq->frames.front().t_s, 1.450000128,
              1e-6);
  EXPECT_EQ(seq->frames.front().left_path,
            kEuroc + "/mav0/cam0/data/1403715273262142976.png");
  EXPECT_EQ(seq->frames.front().right_path,
            kEuroc + "/mav0/cam1/data/1403715273262142976.png");

  const RawCamera& l = seq->left_raw;
  EXPECT_EQ(l.width_px, 752);
  EXPECT_EQ(l.height_px, 480);
  EXPECT_DOUBLE_EQ(l.K(0, 0), 458.654);
  EXPECT_DOUBLE_EQ(l.K(1, 1), 457.296);
  EXPECT_DOUBLE_EQ(l.K(0, 2), 367.215);
  EXPECT_DOUBLE_EQ(l.K(1, 2), 248.375);
  EXPECT_DOUBLE_EQ(l.K(0, 1), 0.0);
  ASSERT_EQ(l.distortion.size(), 4u);
  EXPECT_DOUBLE_EQ(l.distortion[0], -0.28340811);
  EXPECT_DOUBLE_EQ(l.distortion[3], 1.76187114e-05);
  EXPECT_NEAR(l.body_T_camera.translation().x(), -0.0216401454975, 1e-12);
  EXPECT_NEAR(l.body_T_camera.linear()(0, 1), -0.999880929698, 1e-9);
  EXPECT_DOUBLE_EQ(seq->right_raw.K(0, 2), 379.999);
  EXPECT_DOUBLE_EQ(seq->right_raw.distortion[1], 0.07451284);

  // The right camera is ~11 cm along the left camera's +x (EuRoC: 0.1101 m).
  const Eigen::Vector3d right_in_left =
      seq->right_T_left.inverse().translation();
  EXPECT_NEAR(right_in_left.norm(), 0.1101, 0.0005);
  EXPECT_NEAR(right_in_left.x(), 0.1101, 0.0005);
  EXPECT_NEAR(right_in_left.y(), 0.0, 0.002);
  EXPECT_NEAR(right_in_left.z(), 0.0, 0.002);
  // right_T_left maps a left-camera point to right-camera coordinates: a
  // point 5 m ahead of the left camera is 11 cm to the right camera's -x.
  const Eigen::Vector3d p = seq->right_T_left * Eigen::Vector3d(0, 0, 5);
  EXPECT_NEAR(p.x(), -0.11, 0.02);
  EXPECT_NEAR(p.z(), 5.0, 0.01);
  // Identity-forward mount.
  EXPECT_EQ(seq->calibration.mount.x_m, 0.0);
  EXPECT_EQ(seq->calibration.mount.yaw_rad, 0.0);

  // mav0/ itself is accepted as well.
  StatusOr<StereoSequence> again = ReadEurocStereo(kEuroc + "/mav0");
  ASSERT_TRUE(again.ok()) << again.status().message();
  EXPECT_EQ(again->frames.size(), 30u);
  EXPECT_EQ(again->source, kEuroc + "/mav0");
}

TEST(EurocNsToSecondsTest, KeepsSubMicrosecondDigits) {
  EXPECT_DOUBLE_EQ(EurocNsToSeconds(1403715273262142976), 1403715273.262143);
  EXPECT_DOUBLE_EQ(EurocNsToSeconds(1500000000), 1.5);
  EXPECT_DOUBLE_EQ(EurocNsToSeconds(0), 0.0);
}

// A small dataset written by the test.
class EurocFixtureTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = tmp_.path();
    fs::create_directories(root_ / "mav0" / "cam0" / "data");
    fs::create_directories(root_ / "mav0" / "cam1" / "data");
  }
  std::string Write(const std::string& name, const std::string& contents) {
    const std::string path = (root_ / "mav0" / name).string();
    testutil::WriteFile(path, contents);
    return path;
  }
  // Lines: 1 %YAML, 2 sensor_type, 3 T_BS, 4 cols, 5 rows, 6 data (as many
  // lines as tbs_data has), then rate_hz, resolution, camera_model,
  // intrinsics, distortion_model, distortion_coefficients.
  static std::string SensorYaml(const std::string& tbs_data,
                                const std::string& intrinsics) {
    std::string yaml =
        "%YAML:1.0\n"
        "sensor_type: camera\n"
        "T_BS:\n"
        "  cols: 4\n"
        "  rows: 4\n";
    yaml += "  data: [" + tbs_data + "]\n";
    yaml +=
        "rate_hz: 20\n"
        "resolution: [640, 480]\n"
        "camera_model: pinhole\n";
    yaml += "intrinsics: [" + intrinsics + "] #fu, fv, cu, cv\n";
    yaml +=
        "distortion_model: radial-tangential\n"
        "distortion_coefficients: [-0.1, 0.01, 0.001, -0.002]\n";
    return yaml;
  }
  // Both cameras rotated like EuRoC's (camera x = body +y); cam0 at the body
  // origin, cam1 at body y = +0.12 m, i.e. on the left camera's +x.
  void WriteValid() {
    const std::string r = "0, -1, 0, ";
    Write("cam0/sensor.yaml",
          SensorYaml("0, -1, 0, 0,\n          1, 0, 0, 0,\n"
                     "          0, 0, 1, 0,\n          0, 0, 0, 1",
                     "400, 401, 320, 240"));
    Write("cam1/sensor.yaml",
          SensorYaml(r + "0,\n 1, 0, 0, 0.12,\n 0, 0, 1, 0,\n 0, 0, 0, 1",
                     "410, 411, 322, 238"));
    Write("cam0/data.csv",
          "#timestamp [ns],filename\n"
          "1000000000,1000000000.png\n"
          "1050000000,1050000000.png\n"
          "1100000000,1100000000.png\n"
          "1150000000,1150000000.png\n");
    Write("cam1/data.csv",
          "#timestamp [ns],filename\n"
          "1000000000,1000000000.png\n"
          "1100000000,1100000000.png\n"
          "1120000000,1120000000.png\n"
          "1150000000,1150000000.png\n");
    for (const char* f :
         {"1000000000", "1050000000", "1100000000", "1150000000"}) {
      Write(std::string("cam0/data/") + f + ".png", "png");
    }
    for (const char* f :
         {"1000000000", "1100000000", "1120000000", "1150000000"}) {
      Write(std::string("cam1/data/") + f + ".png", "png");
    }
  }
  std::string root() const { return root_.string(); }

  void ExpectError(std::initializer_list<std::string> pieces) {
    StatusOr<StereoSequence> seq = ReadEurocStereo(root());
    ASSERT_FALSE(seq.ok());
    for (const std::string& piece : pieces) {
      EXPECT_NE(seq.status().message().find(piece), std::string::npos)
          << "missing '" << piece << "' in: " << seq.status().message();
    }
  }

  testutil::TempDir tmp_{"pgloc_euroc_reader_test"};
  fs::path root_;
};

TEST_F(EurocFixtureTest, PairsByExactTimestamp) {
  WriteValid();
  std::vector<std::string> notes;
  StatusOr<StereoSequence> seq = ReadEurocStereo(root(), &notes);
  ASSERT_TRUE(seq.ok()) << seq.status().message();
  ASSERT_EQ(seq->frames.size(), 3u);
  EXPECT_EQ(seq->frames[0].frame, "1000000000");
  EXPECT_EQ(seq->frames[1].frame, "1100000000");
  EXPECT_EQ(seq->frames[2].frame, "1150000000");
  EXPECT_DOUBLE_EQ(seq->frames[1].t_s, 1.1);
  EXPECT_DOUBLE_EQ(seq->frames[2].t_s, 1.15);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_NE(notes[0].find("cam0/data.csv: skipped 1 frames"), std::string::npos)
      << notes[0];
  EXPECT_NE(notes[1].find("cam1/data.csv: skipped 1 frames"), std::string::npos)
      << notes[1];

  EXPECT_DOUBLE_EQ(seq->left_raw.K(1, 1), 401.0);
  EXPECT_DOUBLE_EQ(seq->right_raw.K(0, 2), 322.0);
  EXPECT_EQ(seq->left_raw.width_px, 640);
  // The right camera sits at +0.12 on the left camera's x, so right_T_left
  // moves points by -0.12 along x.
  EXPECT_NEAR(seq->right_T_left.translation().x(), -0.12, 1e-12);
  EXPECT_NEAR(seq->right_T_left.translation().y(), 0.0, 1e-12);
  EXPECT_NEAR(seq->right_T_left.translation().z(), 0.0, 1e-12);
  EXPECT_NEAR((seq->right_T_left.linear() - Eigen::Matrix3d::Identity()).norm(),
              0.0, 1e-12);
}

TEST_F(EurocFixtureTest, MissingFolders) {
  fs::remove_all(root_ / "mav0");
  StatusOr<StereoSequence> seq = ReadEurocStereo(root());
  ASSERT_FALSE(seq.ok());
  EXPECT_EQ(seq.status().code(), StatusCode::kNotFound);
  fs::create_directories(root_ / "mav0" / "cam0");
  ExpectError({"cam1", "right camera not found"});
}

TEST_F(EurocFixtureTest, MalformedSensorYaml) {
  WriteValid();
  Write("cam1/sensor.yaml",
        SensorYaml("0, -1, 0, 0,\n 1, 0, 0, 0,\n 0, 0, 1, 0,\n 0, 0, 1",
                   "400, 400, 320, 240"));
  ExpectError({"cam1/sensor.yaml:6", "column 'T_BS.data'",
               "expected 16 values, got 15"});
  Write("cam1/sensor.yaml",
        SensorYaml("0, -1, 0, 0,\n 1, 0, 0, 0,\n 0, 0, one, 0,\n 0, 0, 0, 1",
                   "400, 400, 320, 240"));
  ExpectError({"cam1/sensor.yaml:8", "column 'T_BS.data'", "item 11",
               "not a number: 'one'"});
  Write("cam1/sensor.yaml",
        SensorYaml("0, -1, 0, 0,\n 1, 0, 0, 0,\n 0, 0, 1.1, 0,\n 0, 0, 0, 1",
                   "400, 400, 320, 240"));
  ExpectError({"cam1/sensor.yaml:6", "not orthonormal"});
  Write("cam1/sensor.yaml",
        SensorYaml("0, -1, 0, 0,\n 1, 0, 0, 0,\n 0, 0, 1, 0,\n 0, 0, 0, 2",
                   "400, 400, 320, 240"));
  ExpectError({"cam1/sensor.yaml:6", "last row must be 0 0 0 1"});
  Write("cam1/sensor.yaml",
        SensorYaml("1, 0, 0, 0,\n 0, 1, 0, 0,\n 0, 0, 1, 0,\n 0, 0, 0, 1",
                   "-400, 400, 320, 240"));
  ExpectError(
      {"cam1/sensor.yaml:13", "column 'intrinsics'", "fu and fv must be > 0"});
  Write("cam1/sensor.yaml",
        SensorYaml("1, 0, 0, 0,\n 0, 1, 0, 0,\n 0, 0, 1, 0,\n 0, 0, 0, 1",
                   "400, 400, 320"));
  ExpectError({"cam1/sensor.yaml:13", "column 'intrinsics'",
               "expected 4 values, got 3"});

  std::string yaml = SensorYaml(
      "1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1", "400, 400, 320, 240");
  yaml.replace(yaml.find("radial-tangential"), 17, "equidistant");
  Write("cam1/sensor.yaml", yaml);
  ExpectError(
      {"cam1/sensor.yaml:11", "column 'distortion_model'", "'equidistant'"});
  yaml = SensorYaml("1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1",
                    "400, 400, 320, 240");
  yaml.erase(yaml.find("resolution"),
             yaml.find("camera_model") - yaml.find("resolution"));
  Write("cam1/sensor.yaml", yaml);
  ExpectError(
      {"cam1/sensor.yaml", "column 'resolution'", "required key not found"});
  fs::remove(root_ / "mav0" / "cam1" / "sensor.yaml");
  ExpectError({"cam1/sensor.yaml", "not found"});
}

TEST_F(EurocFixtureTest, MalformedDataCsv) {
  WriteValid();
  Write("cam0/data.csv",
        "#timestamp [ns],filename\n1000000000,1000000000.png\n"
        "1.05e9,1050000000.png\n");
  ExpectError(
      {"cam0/data.csv:3", "column 'timestamp'", "not a non-negative integer"});
  Write("cam0/data.csv",
        "#timestamp [ns],filename\n1100000000,1100000000.png\n"
        "1000000000,1000000000.png\n");
  ExpectError({"cam0/data.csv:3", "column 'timestamp'",
               "not strictly increasing", "line 2"});
  Write("cam0/data.csv", "#timestamp [ns],filename\n1000000000,nope.png\n");
  ExpectError({"cam0/data.csv:2", "column 'filename'", "image not found",
               "cam0/data/nope.png"});
  Write("cam0/data.csv", "#timestamp [ns],filename\n1000000000,../x.png\n");
  ExpectError({"cam0/data.csv:2", "column 'filename'", "not a plain file"});
  Write("cam0/data.csv", "#timestamp [ns],filename\n1000000000\n");
  ExpectError({"cam0/data.csv:2", "expected 2 fields"});
  Write("cam0/data.csv", "#timestamp [ns],filename\n");
  ExpectError({"cam0/data.csv", "no data rows"});
  Write("cam0/data.csv",
        "#timestamp [ns],filename\n1050000000,1050000000.png\n");
  ExpectError({"no stereo pair"});
}

}  // namespace
}  // namespace pgloc
