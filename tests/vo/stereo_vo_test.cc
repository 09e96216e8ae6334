#include "vo/stereo_vo.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace pgloc {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

StereoCalibration TestCalibration() {
  StereoCalibration c;
  c.fx_px = 500.0;
  c.fy_px = 500.0;
  c.cx_px = 319.5;
  c.cy_px = 239.5;
  c.baseline_m = 0.5;
  c.width_px = 640;
  c.height_px = 480;
  return c;
}

// Random texture: uniform noise on a coarse grid, cubic upsampling and a
// light blur, so that the rendered blobs are a few pixels wide and bilinear
// rendering is close to exact.
cv::Mat RandomTexture(int width, int height, int upsample, unsigned seed) {
  cv::Mat coarse(height / upsample + 1, width / upsample + 1, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(coarse, cv::RNG::UNIFORM, 0, 256);
  cv::Mat fine;
  cv::resize(coarse, fine, cv::Size(width, height), 0, 0, cv::INTER_CUBIC);
  cv::GaussianBlur(fine, fine, cv::Size(0, 0), 1.0);
  return fine;
}

// A textured plane: world point = origin + s * s_dir + t * t_dir for texel
// (s, t); n . x = d is the plane equation.
struct Plane {
  cv::Mat texture;
  Eigen::Vector3d origin;
  Eigen::Vector3d s_dir;  // m per texel
  Eigen::Vector3d t_dir;
  Eigen::Vector3d normal;
  double d;
};

// Scene in the first camera's frame (x right, y down, z forward): ground
// 1.5 m below the camera and a wall 12 m ahead.
std::vector<Plane> TestScene() {
  constexpr double kTexel = 0.02;  // m
  std::vector<Plane> planes(2);
  planes[0].texture = RandomTexture(2000, 1000, 5, 1);
  planes[0].origin = Eigen::Vector3d(-20.0, 1.5, 0.0);
  planes[0].s_dir = Eigen::Vector3d(kTexel, 0.0, 0.0);
  planes[0].t_dir = Eigen::Vector3d(0.0, 0.0, kTexel);
  planes[0].normal = Eigen::Vector3d(0.0, 1.0, 0.0);
  planes[0].d = 1.5;
  planes[1].texture = RandomTexture(2000, 1000, 5, 2);
  planes[1].origin = Eigen::Vector3d(-20.0, -18.5, 12.0);
  planes[1].s_dir = Eigen::Vector3d(kTexel, 0.0, 0.0);
  planes[1].t_dir = Eigen::Vector3d(0.0, kTexel, 0.0);
  planes[1].normal = Eigen::Vector3d(0.0, 0.0, 1.0);
  planes[1].d = 12.0;
  return planes;
}

// Renders the scene for a camera at world_T_camera: each plane by
// cv::warpPerspective of its texture, then per pixel the nearest plane in
// front of the camera.
cv::Mat Render(const std::vector<Plane>& planes, const StereoCalibration& c,
               const Eigen::Isometry3d& world_T_camera) {
  Eigen::Matrix3d k;
  k << c.fx_px, 0.0, c.cx_px, 0.0, c.fy_px, c.cy_px, 0.0, 0.0, 1.0;
  const Eigen::Matrix3d r = world_T_camera.linear();
  const Eigen::Vector3d centre = world_T_camera.translation();
  const cv::Size size(c.width_px, c.height_px);
  cv::Mat out(size, CV_8UC1, cv::Scalar(0));
  cv::Mat depth(size, CV_64FC1,
                cv::Scalar(std::numeric_limits<double>::infinity()));
  const Eigen::Matrix3d k_inv = k.inverse();
  for (const Plane& p : planes) {
    Eigen::Matrix3d a;
    a << p.s_dir, p.t_dir, p.origin - centre;
    const Eigen::Matrix3d h = k * r.transpose() * a;  // texel -> pixel
    cv::Mat hcv(3, 3, CV_64FC1);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) hcv.at<double>(i, j) = h(i, j);
    }
    cv::Mat img;
    cv::warpPerspective(p.texture, img, hcv, size, cv::INTER_LINEAR,
                        cv::BORDER_CONSTANT, cv::Scalar(0));
    for (int v = 0; v < size.height; ++v) {
      for (int u = 0; u < size.width; ++u) {
        const Eigen::Vector3d ray = r * (k_inv * Eigen::Vector3d(u, v, 1.0));
        const double den = p.normal.dot(ray);
        if (std::abs(den) < 1e-12) continue;
        const double lambda = (p.d - p.normal.dot(centre)) / den;
        if (lambda <= 0.0 || lambda >= depth.at<double>(v, u)) continue;
        depth.at<double>(v, u) = lambda;
        out.at<uint8_t>(v, u) = img.at<uint8_t>(v, u);
      }
    }
  }
  return out;
}

struct StereoPair {
  cv::Mat left;
  cv::Mat right;
};

StereoPair RenderPair(const std::vector<Plane>& planes,
                      const StereoCalibration& c,
                      const Eigen::Isometry3d& world_T_left) {
  Eigen::Isometry3d left_T_right = Eigen::Isometry3d::Identity();
  left_T_right.translation() = Eigen::Vector3d(c.baseline_m, 0.0, 0.0);
  return {Render(planes, c, world_T_left),
          Render(planes, c, world_T_left * left_T_right)};
}

// 0.8 m forward and 1 deg yaw to the left (about camera -y, i.e. up).
Eigen::Isometry3d TestMotion() {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.linear() = Eigen::AngleAxisd(1.0 * kDegToRad, -Eigen::Vector3d::UnitY())
                   .toRotationMatrix();
  m.translation() = Eigen::Vector3d(0.0, 0.0, 0.8);
  return m;
}

double RotationErrorDeg(const Eigen::Isometry3d& a,
                        const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() /
         kDegToRad;
}

class StereoVoTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    calibration_ = new StereoCalibration(TestCalibration());
    const std::vector<Plane> planes = TestScene();
    frames_ = new std::vector<StereoPair>();
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    for (int i = 0; i < kFrames; ++i) {
      frames_->push_back(RenderPair(planes, *calibration_, pose));
      pose = pose * TestMotion();
    }
  }
  static void TearDownTestSuite() {
    delete frames_;
    delete calibration_;
  }
  static constexpr int kFrames = 6;
  static StereoCalibration* calibration_;
  static std::vector<StereoPair>* frames_;
};
StereoCalibration* StereoVoTest::calibration_ = nullptr;
std::vector<StereoPair>* StereoVoTest::frames_ = nullptr;

TEST_F(StereoVoTest, RecoversKnownMotion) {
  StereoVoOptions options;
  StereoVo vo(*calibration_, options);
  ASSERT_TRUE(vo.status().ok()) << vo.status().message();
  const Eigen::Isometry3d truth = TestMotion();
  for (int i = 0; i < kFrames; ++i) {
    const StereoVoResult r =
        vo.Process((*frames_)[i].left, (*frames_)[i].right, 0.1 * i);
    if (i == 0) {
      EXPECT_FALSE(r.valid);
      EXPECT_EQ(r.failure, "first frame");
      continue;
    }
    ASSERT_TRUE(r.valid) << r.failure;
    EXPECT_FALSE(r.bridged);
    const double t_err =
        (r.camera_prev_T_cur.translation() - truth.translation()).norm();
    const double r_err = RotationErrorDeg(r.camera_prev_T_cur, truth);
    std::printf(
        "frame %d: features %d/%d matches %d inliers %d rms %.3f px, "
        "translation error %.2f mm, rotation error %.4f deg\n",
        i, r.features_left, r.features_right, r.matches, r.inliers,
        r.reprojection_rms_px, 1e3 * t_err, r_err);
    EXPECT_LT(t_err, 0.01);
    EXPECT_LT(r_err, 0.05);
    EXPECT_GT(r.inliers, 100);
    EXPECT_DOUBLE_EQ(r.t_prev_s, 0.1 * (i - 1));
    EXPECT_DOUBLE_EQ(r.t_cur_s, 0.1 * i);
    EXPECT_TRUE(r.covariance.allFinite());
    EXPECT_GT(r.covariance.diagonal().minCoeff(), 0.0);
  }
}

TEST_F(StereoVoTest, OneAndTwoThreadsGiveIdenticalResults) {
  StereoVoOptions one;
  one.num_threads = 1;
  StereoVoOptions two;
  two.num_threads = 2;
  StereoVo vo1(*calibration_, one);
  StereoVo vo2(*calibration_, two);
  double ms1 = 0.0, ms2 = 0.0;
  for (int i = 0; i < kFrames; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const StereoVoResult a =
        vo1.Process((*frames_)[i].left, (*frames_)[i].right, 0.1 * i);
    const auto t1 = std::chrono::steady_clock::now();
    const StereoVoResult b =
        vo2.Process((*frames_)[i].left, (*frames_)[i].right, 0.1 * i);
    const auto t2 = std::chrono::steady_clock::now();
    if (i > 0) {
      ms1 += std::chrono::duration<double, std::milli>(t1 - t0).count();
      ms2 += std::chrono::duration<double, std::milli>(t2 - t1).count();
    }
    EXPECT_EQ(a.valid, b.valid);
    EXPECT_EQ(a.failure, b.failure);
    EXPECT_EQ(a.features_left, b.features_left);
    EXPECT_EQ(a.features_right, b.features_right);
    EXPECT_EQ(a.matches, b.matches);
    EXPECT_EQ(a.inliers, b.inliers);
    EXPECT_EQ(a.reprojection_rms_px, b.reprojection_rms_px);
    EXPECT_TRUE(a.camera_prev_T_cur.matrix() == b.camera_prev_T_cur.matrix());
    EXPECT_TRUE(a.covariance == b.covariance);
  }
  std::printf("640x480: %.1f ms/frame with 1 thread, %.1f ms/frame with 2\n",
              ms1 / (kFrames - 1), ms2 / (kFrames - 1));
}

TEST_F(StereoVoTest, BlankImagesGiveInvalidResultWithReason) {
  StereoVoOptions options;
  options.filter.enabled = false;
  StereoVo vo(*calibration_, options);
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(128));
  EXPECT_FALSE(vo.Process(blank, blank, 0.0).valid);
  const StereoVoResult r = vo.Process(blank, blank, 0.1);
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.failure.find("too few features"), std::string::npos) << r.failure;
  EXPECT_EQ(r.features_left, 0);

  // After valid frames, blank images are still rejected with the filter off.
  ASSERT_TRUE(vo.Process((*frames_)[0].left, (*frames_)[0].right, 0.2).valid ==
              false);
  EXPECT_TRUE(vo.Process((*frames_)[1].left, (*frames_)[1].right, 0.3).valid);
  EXPECT_FALSE(vo.Process(blank, blank, 0.4).valid);
}

TEST_F(StereoVoTest, FilterBridgesABlankFrame) {
  StereoVoOptions options;
  options.filter.max_bridged_frames = 1;
  StereoVo vo(*calibration_, options);
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(128));
  for (int i = 0; i < 3; ++i) {
    vo.Process((*frames_)[i].left, (*frames_)[i].right, 0.1 * i);
  }
  const StereoVoResult bridged = vo.Process(blank, blank, 0.3);
  EXPECT_TRUE(bridged.valid);
  EXPECT_TRUE(bridged.bridged);
  EXPECT_NE(bridged.failure.find("too few features"), std::string::npos);
  EXPECT_LT(
      (bridged.camera_prev_T_cur.translation() - TestMotion().translation())
          .norm(),
      0.01);
  // The bridging limit is one frame.
  const StereoVoResult second = vo.Process(blank, blank, 0.4);
  EXPECT_FALSE(second.valid);
}

TEST_F(StereoVoTest, BadInputsDoNotCrash) {
  StereoCalibration bad = *calibration_;
  bad.baseline_m = 0.0;
  StereoVo vo_bad(bad, StereoVoOptions());
  EXPECT_FALSE(vo_bad.status().ok());
  const StereoVoResult r =
      vo_bad.Process((*frames_)[0].left, (*frames_)[0].right, 0.0);
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.failure.find("baseline"), std::string::npos);

  StereoVoOptions bad_options;
  bad_options.num_threads = 3;
  EXPECT_FALSE(StereoVo(*calibration_, bad_options).status().ok());

  StereoVo vo(*calibration_, StereoVoOptions());
  const cv::Mat color(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_FALSE(vo.Process(color, color, 0.0).valid);
  EXPECT_FALSE(vo.Process(cv::Mat(), cv::Mat(), 0.0).valid);
  const cv::Mat small(240, 320, CV_8UC1, cv::Scalar(0));
  const StereoVoResult s = vo.Process(small, small, 0.0);
  EXPECT_FALSE(s.valid);
  EXPECT_NE(s.failure.find("calibration"), std::string::npos);
  // Time going backwards restarts instead of estimating.
  vo.Process((*frames_)[0].left, (*frames_)[0].right, 1.0);
  const StereoVoResult back =
      vo.Process((*frames_)[1].left, (*frames_)[1].right, 0.5);
  EXPECT_FALSE(back.valid);
  EXPECT_NE(back.failure.find("time"), std::string::npos);
}

}  // namespace
}  // namespace pgloc
