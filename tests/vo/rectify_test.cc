#include "vo/rectify.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "io/drive/euroc_reader.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

const std::string kEuroc =
    std::string(PGLOC_SHARED_DIR) + "/datasets/euroc-micro-stereo";

struct MatchStats {
  size_t matches = 0;
  double median_abs_dy = 0.0;
  size_t inliers = 0;           // |dy| < 1 px
  size_t inliers_positive = 0;  // ... with disparity x_left - x_right > 0
};

// ORB matches (cross-checked Hamming) between left and right, positions
// refined to sub-pixel with cv::cornerSubPix (ORB's are whole pixels of
// its pyramid levels, which would make the median |dy| 0 by quantisation).
MatchStats MatchRows(const cv::Mat& left, const cv::Mat& right) {
  cv::Ptr<cv::ORB> orb = cv::ORB::create(1500);
  std::vector<cv::KeyPoint> kl, kr;
  cv::Mat dl, dr;
  orb->detectAndCompute(left, cv::noArray(), kl, dl);
  orb->detectAndCompute(right, cv::noArray(), kr, dr);
  cv::BFMatcher matcher(cv::NORM_HAMMING, /*crossCheck=*/true);
  std::vector<cv::DMatch> matches;
  matcher.match(dl, dr, matches);
  std::vector<cv::Point2f> pl, pr;
  for (const cv::DMatch& m : matches) {
    pl.push_back(kl[static_cast<size_t>(m.queryIdx)].pt);
    pr.push_back(kr[static_cast<size_t>(m.trainIdx)].pt);
  }
  MatchStats s;
  s.matches = matches.size();
  if (matches.empty()) return s;
  const cv::TermCriteria criteria(
      cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01);
  cv::cornerSubPix(left, pl, cv::Size(3, 3), cv::Size(-1, -1), criteria);
  cv::cornerSubPix(right, pr, cv::Size(3, 3), cv::Size(-1, -1), criteria);
  std::vector<double> abs_dy;
  for (size_t i = 0; i < pl.size(); ++i) {
    const double dy = std::fabs(pl[i].y - pr[i].y);
    abs_dy.push_back(dy);
    if (dy < 1.0) {
      ++s.inliers;
      if (pl[i].x - pr[i].x > 0.0) ++s.inliers_positive;
    }
  }
  std::nth_element(abs_dy.begin(), abs_dy.begin() + abs_dy.size() / 2,
                   abs_dy.end());
  s.median_abs_dy = abs_dy[abs_dy.size() / 2];
  return s;
}

TEST(RectifyEurocTest, RectifiedRowsAlign) {
  if (!fs::is_directory(kEuroc + "/mav0")) {
    GTEST_SKIP() << "EuRoC micro stereo not found at " << kEuroc;
  }
  StatusOr<StereoSequence> seq = ReadEurocStereo(kEuroc);
  ASSERT_TRUE(seq.ok()) << seq.status().message();
  StatusOr<StereoRectifier> rectifier = StereoRectifier::Create(*seq);
  ASSERT_TRUE(rectifier.ok()) << rectifier.status().message();
  EXPECT_FALSE(rectifier->passthrough());
  const StereoCalibration& c = rectifier->calibration();
  EXPECT_GT(c.fx_px, 300.0);
  EXPECT_LT(c.fx_px, 600.0);
  EXPECT_EQ(c.fx_px, c.fy_px);
  EXPECT_NEAR(c.baseline_m, 0.1101, 0.0005);
  EXPECT_EQ(c.width_px, 752);
  EXPECT_EQ(c.height_px, 480);
  // R1: a small rotation (EuRoC's cameras are nearly parallel).
  const double r1_angle =
      Eigen::AngleAxisd(rectifier->left_rect_R_raw()).angle();
  EXPECT_LT(r1_angle, 0.05);
  std::cout << "EuRoC rectified: fx " << c.fx_px << " fy " << c.fy_px << " cx "
            << c.cx_px << " cy " << c.cy_px << " baseline " << c.baseline_m
            << " m, R1 angle " << r1_angle << " rad, mount"
            << " roll " << c.mount.roll_rad << " pitch " << c.mount.pitch_rad
            << " yaw " << c.mount.yaw_rad << "\n";

  StatusOr<std::pair<cv::Mat, cv::Mat>> pair =
      LoadStereoPair(*seq, 0, &*rectifier);
  ASSERT_TRUE(pair.ok()) << pair.status().message();
  ASSERT_EQ(pair->first.type(), CV_8UC1);
  ASSERT_EQ(pair->first.cols, 752);
  ASSERT_EQ(pair->first.rows, 480);
  const MatchStats rect = MatchRows(pair->first, pair->second);
  std::cout << "rectified: " << rect.matches << " matches, median |dy| "
            << rect.median_abs_dy << " px, " << rect.inliers
            << " with |dy| < 1 px, " << rect.inliers_positive
            << " of them with disparity > 0\n";
  // The machine hall's repeated structure makes ~35 % of plain ORB matches
  // wrong (|dy| > 2 px, in raw and rectified alike); the majority are on the
  // same row and all but a few of those have a positive disparity.
  ASSERT_GT(rect.matches, 100u);
  EXPECT_LT(rect.median_abs_dy, 0.5);
  EXPECT_GT(rect.inliers, rect.matches / 2);
  EXPECT_GE(rect.inliers_positive, rect.inliers * 98 / 100);

  // The raw pair does not line up: the check above can fail.
  const cv::Mat raw_left =
      cv::imread(seq->frames[0].left_path, cv::IMREAD_GRAYSCALE);
  const cv::Mat raw_right =
      cv::imread(seq->frames[0].right_path, cv::IMREAD_GRAYSCALE);
  const MatchStats raw = MatchRows(raw_left, raw_right);
  std::cout << "raw: " << raw.matches << " matches, median |dy| "
            << raw.median_abs_dy << " px\n";
  EXPECT_GT(raw.median_abs_dy, 2.0);
}

// A checkerboard with 20 px squares.
cv::Mat Checkerboard(int w, int h) {
  cv::Mat img(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      img.at<uint8_t>(y, x) = ((x / 20 + y / 20) % 2 == 0) ? 30 : 220;
    }
  }
  return img;
}

StereoSequence SyntheticRawPair(double fx, double cx, double cy) {
  StereoSequence seq;
  seq.source = "synthetic";
  seq.rectified = false;
  for (RawCamera* cam : {&seq.left_raw, &seq.right_raw}) {
    cam->width_px = 320;
    cam->height_px = 240;
    cam->K << fx, 0.0, cx, 0.0, fx, cy, 0.0, 0.0, 1.0;
  }
  seq.right_T_left = Eigen::Isometry3d::Identity();
  seq.right_T_left.translation() = Eigen::Vector3d(-0.2, 0.0, 0.0);
  return seq;
}

TEST(RectifySyntheticTest, AlreadyRectifiedPairIsUnchanged) {
  const StereoSequence seq = SyntheticRawPair(300.0, 159.5, 119.5);
  StatusOr<StereoRectifier> rectifier = StereoRectifier::Create(seq);
  ASSERT_TRUE(rectifier.ok()) << rectifier.status().message();
  const StereoCalibration& c = rectifier->calibration();
  EXPECT_NEAR(c.fx_px, 300.0, 1e-6);
  EXPECT_NEAR(c.fy_px, 300.0, 1e-6);
  EXPECT_NEAR(c.cx_px, 159.5, 1e-6);
  EXPECT_NEAR(c.cy_px, 119.5, 1e-6);
  EXPECT_NEAR(c.baseline_m, 0.2, 1e-12);
  EXPECT_NEAR(
      (rectifier->left_rect_R_raw() - Eigen::Matrix3d::Identity()).norm(), 0.0,
      1e-12);
  EXPECT_NEAR(c.mount.yaw_rad, 0.0, 1e-12);

  const cv::Mat board = Checkerboard(320, 240);
  cv::Mat left, right;
  ASSERT_TRUE(rectifier->Rectify(board, board, &left, &right).ok());
  ASSERT_EQ(left.size(), board.size());
  cv::Mat diff;
  cv::absdiff(left, board, diff);
  double max_diff = 0.0;
  cv::minMaxLoc(diff, nullptr, &max_diff);
  EXPECT_LT(cv::mean(diff)[0], 0.05);
  EXPECT_LE(max_diff, 2.0);
  cv::absdiff(right, board, diff);
  EXPECT_LT(cv::mean(diff)[0], 0.05);

  // A one-pixel shift of the board would be caught.
  cv::Mat shifted;
  board(cv::Rect(1, 0, 319, 240)).copyTo(shifted);
  cv::absdiff(shifted, board(cv::Rect(0, 0, 319, 240)), diff);
  EXPECT_GT(cv::mean(diff)[0], 5.0);
}

TEST(RectifySyntheticTest, RotatedRightCameraAndMount) {
  StereoSequence seq = SyntheticRawPair(300.0, 160.0, 120.0);
  // Right camera toed in by 0.04 rad about camera y.
  seq.right_T_left.linear() =
      Eigen::AngleAxisd(0.04, Eigen::Vector3d::UnitY()).toRotationMatrix();
  seq.calibration.mount.x_m = 1.5;
  seq.calibration.mount.z_m = 1.2;
  seq.calibration.mount.pitch_rad = 0.1;
  StatusOr<StereoRectifier> rectifier = StereoRectifier::Create(seq);
  ASSERT_TRUE(rectifier.ok()) << rectifier.status().message();
  const Eigen::Matrix3d r1 = rectifier->left_rect_R_raw();
  const Eigen::Matrix3d r2 = rectifier->right_rect_R_raw();
  EXPECT_GT(Eigen::AngleAxisd(r1).angle(), 0.01);
  // In rectified left coordinates the right camera centre is on +x.
  const Eigen::Vector3d right_centre =
      r1 * (seq.right_T_left.inverse().translation());
  EXPECT_NEAR(right_centre.x(), 0.2, 1e-9);
  EXPECT_NEAR(right_centre.y(), 0.0, 1e-9);
  EXPECT_NEAR(right_centre.z(), 0.0, 1e-9);
  EXPECT_NEAR(rectifier->calibration().baseline_m, 0.2, 1e-9);
  // Both rectified cameras are parallel: R2 * R * R1^T = I.
  EXPECT_NEAR((r2 * seq.right_T_left.linear() * r1.transpose() -
               Eigen::Matrix3d::Identity())
                  .norm(),
              0.0, 1e-9);
  // Mount: vehicle_T_rect = vehicle_T_raw * R1^T, same camera centre.
  Eigen::Isometry3d raw_T_rect = Eigen::Isometry3d::Identity();
  raw_T_rect.linear() = r1.transpose();
  const Eigen::Matrix4d expected =
      (VehicleTCamera(seq.calibration.mount) * raw_T_rect).matrix();
  const Eigen::Matrix4d got =
      VehicleTCamera(rectifier->calibration().mount).matrix();
  EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_DOUBLE_EQ(rectifier->calibration().mount.x_m, 1.5);
  EXPECT_GT(std::fabs(rectifier->calibration().mount.yaw_rad), 0.015);
}

TEST(RectifySyntheticTest, RefusesBadPairsAndInputs) {
  StereoSequence seq = SyntheticRawPair(300.0, 160.0, 120.0);
  seq.right_T_left.translation() = Eigen::Vector3d(0.2, 0.0, 0.0);
  StatusOr<StereoRectifier> r = StereoRectifier::Create(seq);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("swapped"), std::string::npos)
      << r.status().message();

  seq.right_T_left.translation() = Eigen::Vector3d(0.0, -0.2, 0.0);
  r = StereoRectifier::Create(seq);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("vertical"), std::string::npos)
      << r.status().message();

  seq = SyntheticRawPair(300.0, 160.0, 120.0);
  seq.right_raw.width_px = 640;
  r = StereoRectifier::Create(seq);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("sizes differ"), std::string::npos);

  seq = SyntheticRawPair(300.0, 160.0, 120.0);
  seq.left_raw.distortion = {0.1, 0.2, 0.3};
  r = StereoRectifier::Create(seq);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("left camera: distortion"),
            std::string::npos)
      << r.status().message();

  seq = SyntheticRawPair(300.0, 160.0, 120.0);
  StereoRectifierOptions options;
  options.alpha = 2.0;
  r = StereoRectifier::Create(seq, options);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);

  r = StereoRectifier::Create(seq);
  ASSERT_TRUE(r.ok()) << r.status().message();
  cv::Mat l, rr;
  EXPECT_FALSE(r->Rectify(cv::Mat::zeros(100, 100, CV_8UC1),
                          cv::Mat::zeros(100, 100, CV_8UC1), &l, &rr)
                   .ok());
  EXPECT_FALSE(r->Rectify(cv::Mat::zeros(240, 320, CV_16UC1),
                          cv::Mat::zeros(240, 320, CV_16UC1), &l, &rr)
                   .ok());
}

class LoadStereoPairTest : public testutil::TempDirTest {
 protected:
  std::string Path(const std::string& name) const { return tmp_.Path(name); }
};

TEST_F(LoadStereoPairTest, RectifiedSequenceAndErrors) {
  const cv::Mat board = Checkerboard(320, 240);
  cv::Mat colour;
  cv::cvtColor(board, colour, cv::COLOR_GRAY2BGR);
  ASSERT_TRUE(cv::imwrite(Path("l.png"), board));
  ASSERT_TRUE(cv::imwrite(Path("r.png"), colour));
  ASSERT_TRUE(cv::imwrite(Path("small.png"), Checkerboard(160, 120)));
  cv::Mat deep(240, 320, CV_16UC1, cv::Scalar(1000));
  ASSERT_TRUE(cv::imwrite(Path("deep.png"), deep));
  {
    std::ofstream out(Path("junk.png"), std::ios::binary);
    out << "not a png";
  }
  StereoSequence seq;
  seq.source = dir_.string();
  seq.rectified = true;
  seq.calibration.fx_px = 300.0;
  seq.calibration.fy_px = 300.0;
  seq.calibration.baseline_m = 0.2;
  seq.frames.push_back({"0", 0.0, Path("l.png"), Path("r.png")});
  seq.frames.push_back({"1", 0.1, Path("l.png"), Path("missing.png")});
  seq.frames.push_back({"2", 0.2, Path("l.png"), Path("small.png")});
  seq.frames.push_back({"3", 0.3, Path("deep.png"), Path("l.png")});
  seq.frames.push_back({"4", 0.4, Path("junk.png"), Path("l.png")});

  StatusOr<std::pair<cv::Mat, cv::Mat>> pair = LoadStereoPair(seq, 0);
  ASSERT_TRUE(pair.ok()) << pair.status().message();
  EXPECT_EQ(cv::norm(pair->first, board, cv::NORM_INF), 0.0);
  ASSERT_EQ(pair->second.type(), CV_8UC1);  // colour converted to grey
  EXPECT_LE(cv::norm(pair->second, board, cv::NORM_INF), 1.0);

  pair = LoadStereoPair(seq, 1);
  ASSERT_FALSE(pair.ok());
  EXPECT_EQ(pair.status().code(), StatusCode::kNotFound);
  EXPECT_NE(pair.status().message().find(Path("missing.png")),
            std::string::npos);
  pair = LoadStereoPair(seq, 2);
  ASSERT_FALSE(pair.ok());
  EXPECT_NE(pair.status().message().find(Path("small.png")), std::string::npos)
      << pair.status().message();
  pair = LoadStereoPair(seq, 3);
  ASSERT_FALSE(pair.ok());
  EXPECT_NE(pair.status().message().find("deep.png: left image is not 8-bit"),
            std::string::npos)
      << pair.status().message();
  pair = LoadStereoPair(seq, 4);
  ASSERT_FALSE(pair.ok());
  EXPECT_NE(pair.status().message().find("junk.png: cannot decode"),
            std::string::npos)
      << pair.status().message();
  pair = LoadStereoPair(seq, 5);
  ASSERT_FALSE(pair.ok());
  EXPECT_EQ(pair.status().code(), StatusCode::kInvalidArgument);

  // The calibration's size is enforced.
  seq.calibration.width_px = 640;
  seq.calibration.height_px = 480;
  pair = LoadStereoPair(seq, 0);
  ASSERT_FALSE(pair.ok());
  EXPECT_NE(pair.status().message().find("calibration is for 640x480"),
            std::string::npos)
      << pair.status().message();

  // A raw sequence needs its rectifier; with it the board comes back as is
  // (identity rectification).
  StereoSequence raw = SyntheticRawPair(300.0, 159.5, 119.5);
  raw.frames.push_back({"0", 0.0, Path("l.png"), Path("l.png")});
  pair = LoadStereoPair(raw, 0);
  ASSERT_FALSE(pair.ok());
  EXPECT_EQ(pair.status().code(), StatusCode::kInvalidArgument);
  StatusOr<StereoRectifier> rectifier = StereoRectifier::Create(raw);
  ASSERT_TRUE(rectifier.ok()) << rectifier.status().message();
  pair = LoadStereoPair(raw, 0, &*rectifier);
  ASSERT_TRUE(pair.ok()) << pair.status().message();
  cv::Mat diff;
  cv::absdiff(pair->first, board, diff);
  EXPECT_LT(cv::mean(diff)[0], 0.05);

  // Pass-through rectifier of a rectified sequence copies.
  seq.calibration.width_px = 0;
  seq.calibration.height_px = 0;
  StatusOr<StereoRectifier> pass = StereoRectifier::Create(seq);
  ASSERT_TRUE(pass.ok());
  EXPECT_TRUE(pass->passthrough());
  EXPECT_EQ(pass->calibration().baseline_m, 0.2);
  cv::Mat l, r;
  ASSERT_TRUE(pass->Rectify(board, board, &l, &r).ok());
  EXPECT_NE(l.data, board.data);
  EXPECT_EQ(cv::norm(l, board, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace pgloc
