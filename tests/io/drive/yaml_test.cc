// io/yaml_lite on yaml-cpp and the calibration files it opens to pgloc:
// Kalibr camchain.yaml (nested lists) and OpenCV FileStorage (%YAML:1.0,
// !!opencv-matrix), read through io/stereo/stereo_reader.h, with the EuRoC
// MH_01 rig (cam0/cam1 of EuRoC's sensor.yaml, whose Kalibr camchain is
// public).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "io/drive/euroc_reader.h"
#include "io/stereo/calib_fixtures.h"
#include "io/stereo/stereo_reader.h"
#include "io/text/yaml_lite.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;
using namespace calib_fixtures;  // NOLINT: the fixture texts

class YamlTest : public testutil::TempDirTest {
 protected:
  // `text` with the first occurrence of `from` replaced by `to`.
  static std::string With(std::string text, const std::string& from,
                          const std::string& to) {
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
  }
  // The rig from EuRoC's two sensor.yaml files (the reference).
  RawStereoRig EurocRig() {
    StatusOr<RawCamera> left =
        ReadEurocCameraYaml(Write("cam0.yaml", kEurocCam0));
    StatusOr<RawCamera> right =
        ReadEurocCameraYaml(Write("cam1.yaml", kEurocCam1));
    EXPECT_TRUE(left.ok() && right.ok());
    RawStereoRig rig;
    rig.left = *left;
    rig.right = *right;
    rig.right_T_left = right->body_T_camera.inverse() * left->body_T_camera;
    rig.left.body_T_camera = rig.right.body_T_camera =
        Eigen::Isometry3d::Identity();
    return rig;
  }
  static void ExpectSameRig(const RawStereoRig& a, const RawStereoRig& b,
                            double tol) {
    for (const auto& [ca, cb] :
         {std::pair{&a.left, &b.left}, std::pair{&a.right, &b.right}}) {
      EXPECT_EQ(ca->width_px, cb->width_px);
      EXPECT_EQ(ca->height_px, cb->height_px);
      EXPECT_LE((ca->K - cb->K).cwiseAbs().maxCoeff(), tol);
      ASSERT_EQ(ca->distortion.size(), cb->distortion.size());
      for (size_t i = 0; i < ca->distortion.size(); ++i) {
        EXPECT_NEAR(ca->distortion[i], cb->distortion[i], tol) << i;
      }
    }
    EXPECT_LE((a.right_T_left.matrix() - b.right_T_left.matrix())
                  .cwiseAbs()
                  .maxCoeff(),
              tol);
  }
  std::string Path(const std::string& name) const {
    return (dir_ / name).string();
  }
};

TEST_F(YamlTest, NestedListsKeepTheirRowsAndLines) {
  StatusOr<YamlLite> yaml = YamlLite::ReadFile(Write("c.yaml", kCamchain));
  ASSERT_TRUE(yaml.ok()) << yaml.status().message();
  const YamlEntry* t = yaml->Find("cam1.T_cn_cnm1");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->kind, YamlEntry::Kind::kList);
  EXPECT_EQ(t->line, 11);
  EXPECT_EQ(t->row_sizes, (std::vector<size_t>{4, 4, 4, 4}));
  ASSERT_EQ(t->items.size(), 16u);
  EXPECT_EQ(t->item_lines[0], 12);
  EXPECT_EQ(t->item_lines[15], 15);
  StatusOr<YamlMatrix> m = yaml->Matrix("cam1.T_cn_cnm1", 4, 4);
  ASSERT_TRUE(m.ok()) << m.status().message();
  EXPECT_EQ(m->at(0, 3), -0.11007380812716307);
  EXPECT_EQ(m->at(3, 3), 1.0);
  // A flow list spanning two lines, each item on its own line.
  const YamlEntry* d = yaml->Find("cam0.distortion_coeffs");
  ASSERT_NE(d, nullptr);
  EXPECT_TRUE(d->row_sizes.empty());
  EXPECT_EQ(d->item_lines, (std::vector<int>{4, 4, 4, 5}));
  EXPECT_EQ(*yaml->String("cam1.rostopic"), "/cam1/image_raw");
  // A list of lists is no flat list, and the other way round only as 1xN.
  EXPECT_EQ(yaml->DoubleList("cam1.T_cn_cnm1", 0).status().message(),
            Path("c.yaml") +
                ":11: column 'cam1.T_cn_cnm1': expected a list of values, got "
                "a list of lists");
  StatusOr<YamlMatrix> row = yaml->Matrix("cam0.intrinsics");
  ASSERT_TRUE(row.ok());
  EXPECT_EQ(row->rows, 1);
  EXPECT_EQ(row->cols, 4);
  EXPECT_EQ(yaml->Matrix("cam0.intrinsics", 3, 3).status().message(),
            Path("c.yaml") +
                ":7: column 'cam0.intrinsics': expected a 3x3 matrix, got 1x4");
}

TEST_F(YamlTest, OpenCvMatricesAndHeader) {
  StatusOr<YamlLite> yaml = YamlLite::ReadFile(Write("o.yaml", kOpenCv));
  ASSERT_TRUE(yaml.ok()) << yaml.status().message();
  const YamlEntry* k1 = yaml->Find("K1");
  ASSERT_NE(k1, nullptr);
  EXPECT_EQ(k1->kind, YamlEntry::Kind::kMapping);
  EXPECT_EQ(k1->tag, "!!opencv-matrix");
  EXPECT_EQ(k1->line, 3);
  StatusOr<YamlMatrix> k = yaml->Matrix("K1", 3, 3);
  ASSERT_TRUE(k.ok()) << k.status().message();
  EXPECT_EQ(k->at(0, 0), 458.654);
  EXPECT_EQ(k->at(1, 2), 248.375);
  EXPECT_EQ(k->at(2, 2), 1.0);  // "1."
  StatusOr<YamlMatrix> t = yaml->Matrix("T");
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->rows, 3);
  EXPECT_EQ(t->cols, 1);
  // String() on the tagged matrix is a readable error, not a crash.
  EXPECT_EQ(yaml->String("K1").status().message(),
            Path("o.yaml") +
                ":3: column 'K1': expected a single value, got a mapping");
}

TEST_F(YamlTest, MatrixErrorsNameLineAndKey) {
  const std::string f = Path("m.yaml");
  auto matrix_error = [&](const std::string& text, const std::string& key) {
    Write("m.yaml", text);
    StatusOr<YamlLite> yaml = YamlLite::ReadFile(f);
    EXPECT_TRUE(yaml.ok()) << yaml.status().message();
    if (!yaml.ok()) return std::string();
    return yaml->Matrix(key).status().message();
  };
  EXPECT_EQ(matrix_error("a:\n  - [1, 2]\n  - [3]\n", "a"),
            f + ":3: column 'a': row 2 has 1 values, row 1 has 2");
  EXPECT_EQ(matrix_error("a: [[1, 2], [3, x]]\n", "a"),
            f + ":1: column 'a': row 2, column 2: not a number: 'x'");
  EXPECT_EQ(matrix_error("a: !!opencv-matrix\n  rows: 2\n  cols: 2\n"
                         "  dt: d\n  data: [1, 2, 3]\n",
                         "a"),
            f + ":5: column 'a.data': expected 4 values, got 3");
  EXPECT_EQ(matrix_error("a: !!opencv-matrix\n  rows: 1\n  cols: 1\n"
                         "  dt: 3d\n  data: [1]\n",
                         "a"),
            f + ":4: column 'a.dt': expected a one-channel type ('d', 'f', "
                "'i', 's', 'w', 'u' or 'c'), got '3d'");
  EXPECT_EQ(matrix_error("a: !!opencv-matrix\n  rows: 0\n  cols: 1\n", "a"),
            f + ":2: column 'a.rows': must be in [1, 1000], got 0");
  EXPECT_EQ(matrix_error("a: !!opencv-matrix\n  rows: 1\n", "a"),
            f + ": column 'a.cols': required key not found");
  EXPECT_EQ(matrix_error("a: 5\n", "a"),
            f + ":1: column 'a': expected a matrix (a list of rows '[[...], "
                "...]' or an !!opencv-matrix), got a single value");
  EXPECT_EQ(matrix_error("a: []\n", "a"), f + ":1: column 'a': empty matrix");
}

TEST_F(YamlTest, ReadsWhatTheOldSubsetReadAndMore) {
  // Flow mappings and block scalars are YAML; the old reader refused them.
  StatusOr<YamlLite> yaml =
      YamlLite::ReadFile(Write("f.yaml",
                               "m: {a: 1, b: [2, 3]}\nnote: |\n  two\n  lines\n"
                               "q: '12'\nn: ~\n"));
  ASSERT_TRUE(yaml.ok()) << yaml.status().message();
  EXPECT_EQ(*yaml->Double("m.a"), 1.0);
  EXPECT_EQ(*yaml->DoubleList("m.b", 2), (std::vector<double>{2, 3}));
  EXPECT_EQ(*yaml->String("note"), "two\nlines\n");
  EXPECT_EQ(*yaml->Double("q"), 12.0);
  EXPECT_EQ(yaml->Find("n")->kind, YamlEntry::Kind::kEmpty);
  EXPECT_EQ(yaml->Double("n").status().message(),
            Path("f.yaml") + ":6: column 'n': required value is empty");
}

TEST_F(YamlTest, DeepNestingAndAliasesAreRefusedNotExpanded) {
  std::string deep;
  for (int i = 0; i < 40; ++i) {
    deep += std::string(static_cast<size_t>(2 * i), ' ') + "k" +
            std::to_string(i) + ":\n";
  }
  StatusOr<YamlLite> yaml = YamlLite::ReadFile(Write("d.yaml", deep));
  ASSERT_FALSE(yaml.ok());
  EXPECT_NE(yaml.status().message().find(
                ":34: column 'k0.k1.k2.k3.k4.k5.k6.k7.k8.k9.k10.k11.k1...'"),
            std::string::npos)
      << yaml.status().message();
  EXPECT_NE(yaml.status().message().find(
                "mappings nested deeper than 32 levels are not supported"),
            std::string::npos);
  // A billion laughs would need aliases.
  yaml = YamlLite::ReadFile(
      Write("a.yaml", "a: &a [1, 1]\nb: &b [*a, *a]\nc: [*b, *b]\n"));
  ASSERT_FALSE(yaml.ok());
  EXPECT_EQ(
      yaml.status().message(),
      Path("a.yaml") + ":2: column 'b': aliases ('*name') are not supported");
  // yaml-cpp's own limits become data errors too.
  yaml = YamlLite::ReadFile(Write("b.yaml", "a: " + std::string(3000, '[')));
  ASSERT_FALSE(yaml.ok());
  EXPECT_EQ(yaml.status().code(), StatusCode::kDataError);
  EXPECT_EQ(yaml.status().message().rfind(Path("b.yaml") + ":1: ", 0), 0u)
      << yaml.status().message();
}

TEST_F(YamlTest, KalibrCamchainIsTheEurocRig) {
  StatusOr<RawStereoRig> rig = ReadKalibrCamchain(Write("c.yaml", kCamchain));
  ASSERT_TRUE(rig.ok()) << rig.status().message();
  ExpectSameRig(*rig, EurocRig(), 1e-12);
  EXPECT_NEAR(rig->right_T_left.translation().norm(), 0.11007784219173736,
              1e-15);
}

TEST_F(YamlTest, OpenCvFileStorageIsTheEurocRig) {
  StatusOr<RawStereoRig> rig = ReadOpenCvStereoCalib(Write("o.yaml", kOpenCv));
  ASSERT_TRUE(rig.ok()) << rig.status().message();
  ExpectSameRig(*rig, EurocRig(), 1e-12);
  // M1/M2 (OpenCV's stereo_calib sample), T as 1x3 rows of lists, size as
  // image_width / image_height, or none at all (width 0: the images tell).
  std::string other = With(With(kOpenCv, "K1:", "M1:"), "K2:", "M2:");
  other = With(other, "imageSize: [ 752, 480 ]",
               "image_width: 752\nimage_height: 480");
  rig = ReadOpenCvStereoCalib(Write("m.yaml", other));
  ASSERT_TRUE(rig.ok()) << rig.status().message();
  ExpectSameRig(*rig, EurocRig(), 1e-12);
  rig = ReadOpenCvStereoCalib(
      Write("n.yaml", With(kOpenCv, "imageSize: [ 752, 480 ]", "")));
  ASSERT_TRUE(rig.ok()) << rig.status().message();
  EXPECT_EQ(rig->left.width_px, 0);
  EXPECT_EQ(rig->right.height_px, 0);
}

TEST_F(YamlTest, MalformedKalibrGivesFileLineKey) {
  const std::string f = Path("c.yaml");
  auto error = [&](const std::string& text) {
    Write("c.yaml", text);
    StatusOr<RawStereoRig> rig = ReadKalibrCamchain(f);
    EXPECT_FALSE(rig.ok());
    EXPECT_EQ(rig.status().code(), StatusCode::kDataError);
    return rig.status().message();
  };
  EXPECT_EQ(error(With(kCamchain, "  - [0.0, 0.0, 0.0, 1.0]\n", "")),
            f + ":11: column 'cam1.T_cn_cnm1': expected a 4x4 matrix, got "
                "3x4");
  EXPECT_EQ(error(With(kCamchain, "[0.0, 0.0, 0.0, 1.0]", "[0.0, 0.0, 1.0]")),
            f + ":15: column 'cam1.T_cn_cnm1': row 4 has 3 values, row 1 has "
                "4");
  EXPECT_EQ(
      error(With(kCamchain, "[0.0, 0.0, 0.0, 1.0]", "[0.0, 0.0, 0.5, 1]")),
      f + ":11: column 'cam1.T_cn_cnm1': last row must be 0 0 0 1");
  EXPECT_EQ(error(With(kCamchain, "0.99999725647783888", "0.9")),
            f + ":11: column 'cam1.T_cn_cnm1': rotation is not orthonormal and "
                "proper (max |R^T R - I| = 0.18999451296320458, det = "
                "0.9000030178668507)");
  EXPECT_EQ(error(With(kCamchain, "0.014089835846669719", "abc")),
            f + ":13: column 'cam1.T_cn_cnm1': row 2, column 3: not a "
                "number: 'abc'");
  EXPECT_EQ(error(With(With(kCamchain, "radtan", "equidistant"), "radtan",
                       "equidistant")),
            f + ":6: column 'cam0.distortion_model': only 'radtan' "
                "(radial-tangential) and 'none' are supported, got "
                "'equidistant'");
  EXPECT_EQ(
      error(With(kCamchain, "camera_model: pinhole", "camera_model: omni")),
      f + ":3: column 'cam0.camera_model': only 'pinhole' is supported, "
          "got 'omni'");
  EXPECT_EQ(error(With(kCamchain, "1.76187114e-05]", "1.76187114e-05, 0.1]")),
            f + ":4: column 'cam0.distortion_coeffs': expected 4 values, got "
                "5");
  EXPECT_EQ(error(With(kCamchain, "[457.587, 456.134,", "[-457.587, 456.134,")),
            f + ":20: column 'cam1.intrinsics': fu and fv must be > 0, got "
                "-457.587, 456.134");
  EXPECT_EQ(error(std::string(kCamchain).substr(
                0, std::string(kCamchain).find("cam1:"))),
            f + ": column 'cam1': required camera block not found (Kalibr "
                "camchain: cam0 is the left camera, cam1 the right)");
  // Broken YAML: yaml-cpp's mark gives the line.
  EXPECT_EQ(error(With(kCamchain, "  resolution: [752, 480]\n  rostopic: /cam1",
                       "  resolution: [752, 480\n  rostopic: /cam1")),
            f + ":22: YAML syntax error at column 11: a list '[' is not closed "
                "with ']'");
}

TEST_F(YamlTest, MalformedOpenCvGivesFileLineKey) {
  const std::string f = Path("o.yaml");
  auto error = [&](const std::string& text) {
    Write("o.yaml", text);
    StatusOr<RawStereoRig> rig = ReadOpenCvStereoCalib(f);
    EXPECT_FALSE(rig.ok());
    EXPECT_EQ(rig.status().code(), StatusCode::kDataError);
    return rig.status().message();
  };
  EXPECT_EQ(error(With(kOpenCv,
                       "   rows: 3\n   cols: 3\n   dt: d\n   data: "
                       "[ 4.58",
                       "   rows: 2\n   cols: 3\n   dt: d\n   data: [ 4.58")),
            f + ":7: column 'K1.data': expected 6 values, got 9");
  EXPECT_EQ(error(With(kOpenCv, "0., 0., 1. ]", "0., 1., 1. ]")),
            f + ":3: column 'K1': not a camera matrix (row 2 must start with "
                "0, row 3 must be 0 0 1)");
  EXPECT_EQ(error(With(kOpenCv, "   cols: 4\n", "   cols: 3\n")),
            f + ":13: column 'D1.data': expected 3 values, got 4");
  EXPECT_EQ(
      error(With(kOpenCv, "-1.1007380812716307e-01", "-110.07380812716307")),
      f + ":36: column 'T': the cameras are 110.07380813119721 apart: "
          "pgloc wants T in metres (OpenCV gives it in the unit of the "
          "board's squares; divide by 1000 for mm)");
  EXPECT_EQ(
      error(With(kOpenCv, "9.9999725647783888e-01, 2.3",
                 "-9.9999725647783888e-01, 2.3")),
      f + ":27: column 'R': rotation is not orthonormal and proper (max "
          "|R^T R - I| = 0.0046241216984409415, det = -0.9999890259264096)");
  EXPECT_EQ(error(With(kOpenCv, "D2:", "X2:")),
            f + ": column 'D2': required key not found");
  EXPECT_EQ(
      error(With(kOpenCv, "imageSize: [ 752, 480 ]", "imageSize: [ 752 ]")),
      f + ":42: column 'imageSize': expected 2 values, got 1");
  EXPECT_EQ(error(With(kOpenCv, "K1: !!opencv-matrix\n",
                       "K1: !!opencv-matrix\n  rows: [\n")),
            f + ":6: YAML syntax error at column 8: a list '[' is not closed "
                "with ']'");
  EXPECT_EQ(error("%YAML:1.0\nfx: 1\n"),
            f + ": column 'K1': required key not found (an OpenCV stereo "
                "calibration has K1 D1 K2 D2 R T or M1 D1 M2 D2 R T)");
}

}  // namespace
}  // namespace pgloc
