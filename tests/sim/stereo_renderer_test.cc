#include "sim/stereo_renderer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/angles.h"
#include "io/stereo/stereo_reader.h"
#include "sim/random.h"
#include "sim/simulator.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) {
  const std::string dir =
      (fs::temp_directory_path() / ("pgloc_stereo_renderer_test_" +
                                    std::to_string(::getpid()) + "_" + name))
          .string();
  fs::remove_all(dir);
  return dir;
}

StereoCalibration DefaultCalib() { return StereoRenderOptions().Calibration(); }

// A uniform texture with a bright n x n texel dot at texels (dx..dx+n-1,
// dy..dy+n-1); its centre is at texture coordinates (dx + n/2, dy + n/2).
cv::Mat DotTexture(int w, int h, int dx, int dy, int n) {
  cv::Mat t(h, w, CV_8UC1, cv::Scalar(60));
  t(cv::Rect(dx, dy, n, n)).setTo(cv::Scalar(250));
  return t;
}

// Centroid of (value - background) in a (2 half + 1)^2 window around the
// brightest pixel of rows [row0, rows).
bool BrightCentroid(const cv::Mat& img, double background, cv::Point2d* c,
                    int row0 = 0, int half = 6) {
  double max_v = 0.0;
  cv::Point max_p;
  cv::minMaxLoc(img.rowRange(row0, img.rows), nullptr, &max_v, nullptr, &max_p);
  max_p.y += row0;
  if (max_v < background + 50.0) return false;
  double sw = 0.0, sx = 0.0, sy = 0.0;
  for (int y = std::max(0, max_p.y - half);
       y <= std::min(img.rows - 1, max_p.y + half); ++y) {
    for (int x = std::max(0, max_p.x - half);
         x <= std::min(img.cols - 1, max_p.x + half); ++x) {
      const double w = std::max(0.0, img.at<uint8_t>(y, x) - background);
      sw += w;
      sx += w * x;
      sy += w * y;
    }
  }
  if (sw <= 0.0) return false;
  *c = cv::Point2d(sx / sw, sy / sw);
  return true;
}

cv::Point2d Project(const StereoCalibration& c, const Eigen::Vector3d& p_cam) {
  return {c.fx_px * p_cam.x() / p_cam.z() + c.cx_px,
          c.fy_px * p_cam.y() / p_cam.z() + c.cy_px};
}

Eigen::Isometry3d IsoOf(const Pose2& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() =
      Eigen::AngleAxisd(p.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.x_m, p.y_m, 0.0);
  return t;
}

StereoPairOptions NoiseFree() {
  StereoPairOptions o;
  o.noise_sigma = 0.0;
  return o;
}

TEST(StereoRendererTest, DotOnFrontoParallelPlaneProjectsAsPinhole) {
  const StereoCalibration calib = DefaultCalib();
  {
    RenderModel model;
    const StatusOr<int> tex =
        model.AddTexture(DotTexture(200, 200, 119, 79, 3));
    ASSERT_TRUE(tex.ok());
    // Camera frame = world frame; plane 4 m x 4 m at z = 6 m, 2 cm texels.
    ASSERT_TRUE(model
                    .AddRectangle(Eigen::Vector3d(-2.0, -2.0, 6.0),
                                  Eigen::Vector3d(4.0, 0.0, 0.0),
                                  Eigen::Vector3d(0.0, 4.0, 0.0), *tex)
                    .ok());
    StatusOr<cv::Mat> img = RenderView(
        {{&model, Eigen::Isometry3d::Identity(), 0}},
        Eigen::Isometry3d::Identity(), calib, RenderViewOptions(), nullptr);
    ASSERT_TRUE(img.ok()) << img.status().ToString();
    const Eigen::Vector3d dot(-2.0 + 120.5 * 0.02, -2.0 + 80.5 * 0.02, 6.0);
    const cv::Point2d expected = Project(calib, dot);
    cv::Point2d found;
    ASSERT_TRUE(BrightCentroid(*img, 60.0, &found));
    std::printf(
        "3x3 texel dot at 6 m: expected (%.3f, %.3f), found (%.3f, %.3f)\n",
        expected.x, expected.y, found.x, found.y);
    EXPECT_NEAR(found.x, expected.x, 1.0);
    EXPECT_NEAR(found.y, expected.y, 1.0);
    EXPECT_EQ(img->at<uint8_t>(240, 200), 60);  // the plane around it
  }
  // A smooth blob (sigma 8 texels) at distances that select mipmap levels
  // 0 to 3: no level shifts the image (< 0.1 px).
  cv::Mat blob(400, 400, CV_8UC1);
  const double bx = 250.3, by = 160.7;  // texture coordinates of its centre
  for (int r = 0; r < blob.rows; ++r) {
    for (int c = 0; c < blob.cols; ++c) {
      const double d2 =
          (c + 0.5 - bx) * (c + 0.5 - bx) + (r + 0.5 - by) * (r + 0.5 - by);
      blob.at<uint8_t>(r, c) =
          static_cast<uint8_t>(60.0 + 190.0 * std::exp(-d2 / 128.0) + 0.5);
    }
  }
  for (double z : {6.0, 15.0, 30.0, 60.0}) {
    RenderModel model;
    const int tex = *model.AddTexture(blob);
    ASSERT_TRUE(model
                    .AddRectangle(Eigen::Vector3d(-5.0, -3.0, z),
                                  Eigen::Vector3d(8.0, 0.0, 0.0),
                                  Eigen::Vector3d(0.0, 8.0, 0.0), tex)
                    .ok());
    StatusOr<cv::Mat> img = RenderView(
        {{&model, Eigen::Isometry3d::Identity(), 0}},
        Eigen::Isometry3d::Identity(), calib, RenderViewOptions(), nullptr);
    ASSERT_TRUE(img.ok());
    const cv::Point2d expected =
        Project(calib, Eigen::Vector3d(-5.0 + bx * 0.02, -3.0 + by * 0.02, z));
    cv::Point2d found;
    const int half = static_cast<int>(3.5 * 0.16 * calib.fx_px / z) + 3;
    ASSERT_TRUE(BrightCentroid(*img, 60.0, &found, 0, half));
    std::printf("blob at %.0f m: expected (%.3f, %.3f), found (%.3f, %.3f)\n",
                z, expected.x, expected.y, found.x, found.y);
    EXPECT_NEAR(found.x, expected.x, 0.1);
    EXPECT_NEAR(found.y, expected.y, 0.1);
  }
}

TEST(StereoRendererTest, DotOnGroundProjectsThroughVehicleMount) {
  // Ground quad in the world frame, vehicle at a rotated pose, default mount
  // with a small pitch: checks VehicleTCamera and the homography together.
  StereoRenderOptions ro;
  ro.mount.pitch_rad = 0.03;
  const StereoCalibration calib = ro.Calibration();
  StereoScene scene = StereoScene::Empty(StereoSceneOptions(), 1);
  // 10 m x 6 m, 1 cm texels, a 12 cm dot centred at texture (606, 256).
  const StatusOr<int> tex =
      scene.mutable_model()->AddTexture(DotTexture(1000, 600, 600, 250, 12));
  ASSERT_TRUE(tex.ok());
  const Pose2 vehicle(100.0, -50.0, 0.7);
  const Eigen::Isometry3d w_T_v = IsoOf(vehicle);
  // Texture x along vehicle +x from 5 m ahead, texture y along vehicle -y.
  const Eigen::Vector3d origin = w_T_v * Eigen::Vector3d(5.0, 3.0, 0.0);
  const Eigen::Vector3d u = w_T_v.linear() * Eigen::Vector3d(10.0, 0.0, 0.0);
  const Eigen::Vector3d v = w_T_v.linear() * Eigen::Vector3d(0.0, -6.0, 0.0);
  ASSERT_TRUE(scene.mutable_model()->AddRectangle(origin, u, v, *tex).ok());
  StatusOr<StereoPair> pair = scene.RenderPair(vehicle, calib, NoiseFree());
  ASSERT_TRUE(pair.ok()) << pair.status().ToString();
  const Eigen::Vector3d dot_w =
      origin + u * (606.0 / 1000.0) + v * (256.0 / 600.0);
  const Eigen::Isometry3d w_T_left = w_T_v * VehicleTCamera(calib.mount);
  const Eigen::Isometry3d w_T_right =
      w_T_left * Eigen::Translation3d(calib.baseline_m, 0.0, 0.0);
  for (int cam = 0; cam < 2; ++cam) {
    const Eigen::Isometry3d& w_T_c = cam == 0 ? w_T_left : w_T_right;
    const cv::Point2d expected = Project(calib, w_T_c.inverse() * dot_w);
    cv::Point2d found;
    ASSERT_TRUE(BrightCentroid(cam == 0 ? pair->left : pair->right, 60.0,
                               &found, static_cast<int>(calib.cy_px) + 10));
    std::printf("ground dot (%s): expected (%.3f, %.3f), found (%.3f, %.3f)\n",
                cam == 0 ? "left" : "right", expected.x, expected.y, found.x,
                found.y);
    EXPECT_NEAR(found.x, expected.x, 1.0);
    EXPECT_NEAR(found.y, expected.y, 1.0);
  }
}

TEST(StereoRendererTest, DisparityOfFrontoParallelPlaneIsFxBOverZ) {
  const StereoCalibration calib = DefaultCalib();
  StereoScene scene = StereoScene::Empty(StereoSceneOptions(), 2);
  Rng rng(5);
  const StatusOr<int> tex = scene.mutable_model()->AddTexture(
      MakeFacadeTexture(400, 300, 0.03, &rng));
  ASSERT_TRUE(tex.ok());
  for (double z : {6.0, 12.0}) {
    StereoScene s = StereoScene::Empty(StereoSceneOptions(), 2);
    const StatusOr<int> t =
        s.mutable_model()->AddTexture(MakeFacadeTexture(800, 600, 0.03, &rng));
    ASSERT_TRUE(t.ok());
    // Plane at camera depth z: vehicle x = mount.x + z, 24 m x 18 m.
    const double x = calib.mount.x_m + z;
    ASSERT_TRUE(s.mutable_model()
                    ->AddRectangle(Eigen::Vector3d(x, 12.0, 10.0),
                                   Eigen::Vector3d(0.0, -24.0, 0.0),
                                   Eigen::Vector3d(0.0, 0.0, -18.0), *t)
                    .ok());
    StatusOr<StereoPair> pair = s.RenderPair(Pose2(), calib, NoiseFree());
    ASSERT_TRUE(pair.ok());
    const cv::Rect roi(192, 112, 256, 256);
    cv::Mat l, r;
    pair->left(roi).convertTo(l, CV_64F);
    pair->right(roi).convertTo(r, CV_64F);
    cv::Mat window;
    cv::createHanningWindow(window, roi.size(), CV_64F);
    const cv::Point2d shift = cv::phaseCorrelate(l, r, window);
    const double expected = calib.fx_px * calib.baseline_m / z;
    std::printf(
        "disparity at Z = %.1f m: expected %.3f px, measured %.3f px "
        "(dy %.3f)\n",
        z, expected, -shift.x, shift.y);
    EXPECT_NEAR(-shift.x, expected, 0.5);
    EXPECT_NEAR(shift.y, 0.0, 0.5);
  }
}

TEST(StereoRendererTest, DepthTestIsIndependentOfDrawingOrder) {
  const StereoCalibration calib = DefaultCalib();
  cv::Mat bright(64, 64, CV_8UC1, cv::Scalar(220));
  cv::Mat dark(64, 64, CV_8UC1, cv::Scalar(30));
  cv::Mat images[2];
  for (int order = 0; order < 2; ++order) {
    RenderModel m;
    const int tb = *m.AddTexture(bright), td = *m.AddTexture(dark);
    // Near small bright square at 5 m, far big dark square at 10 m.
    auto near = [&] {
      return m.AddRectangle(Eigen::Vector3d(-0.5, -0.5, 5.0),
                            Eigen::Vector3d(1.0, 0.0, 0.0),
                            Eigen::Vector3d(0.0, 1.0, 0.0), tb);
    };
    auto far = [&] {
      return m.AddRectangle(Eigen::Vector3d(-4.0, -4.0, 10.0),
                            Eigen::Vector3d(8.0, 0.0, 0.0),
                            Eigen::Vector3d(0.0, 8.0, 0.0), td);
    };
    ASSERT_TRUE((order == 0 ? near() : far()).ok());
    ASSERT_TRUE((order == 0 ? far() : near()).ok());
    StatusOr<cv::Mat> img = RenderView({{&m, Eigen::Isometry3d::Identity(), 0}},
                                       Eigen::Isometry3d::Identity(), calib,
                                       RenderViewOptions(), nullptr);
    ASSERT_TRUE(img.ok());
    images[order] = *img;
  }
  EXPECT_EQ(cv::countNonZero(images[0] != images[1]), 0);
  EXPECT_EQ(images[0].at<uint8_t>(240, 320), 220);  // near square in front
  EXPECT_EQ(images[0].at<uint8_t>(240, 440), 30);   // far square around it
}

TEST(StereoRendererTest, PlanesBehindOrCrossingTheCameraDoNotLeakAboveHorizon) {
  const StereoCalibration calib = DefaultCalib();
  const Pose2 vehicle(3.0, 4.0, 0.3);
  const Eigen::Isometry3d w_T_v = IsoOf(vehicle);
  StereoScene empty = StereoScene::Empty(StereoSceneOptions(), 3);
  StatusOr<StereoPair> base = empty.RenderPair(vehicle, calib, NoiseFree());
  ASSERT_TRUE(base.ok());
  const cv::Mat& bg = base->left;
  // Empty scene: sky above the horizon (row cy), ground grey below.
  const int horizon = static_cast<int>(calib.cy_px);
  EXPECT_GT(bg.at<uint8_t>(horizon - 5, 320), 180);
  EXPECT_EQ(bg.at<uint8_t>(horizon + 5, 320), 95);
  EXPECT_EQ(cv::countNonZero(bg.rowRange(horizon + 1, bg.rows) != 95), 0);

  Rng rng(11);
  auto add = [&](StereoScene* s, const Eigen::Vector3d& o,
                 const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    const StatusOr<int> t =
        s->mutable_model()->AddTexture(MakeFacadeTexture(400, 200, 0.05, &rng));
    ASSERT_TRUE(t.ok());
    ASSERT_TRUE(s->mutable_model()
                    ->AddRectangle(w_T_v * o, w_T_v.linear() * u,
                                   w_T_v.linear() * v, *t)
                    .ok());
  };
  {  // Entirely behind the vehicle: nothing changes.
    StereoScene s = StereoScene::Empty(StereoSceneOptions(), 3);
    add(&s, {-5.0, 10.0, 6.0}, {0.0, -20.0, 0.0}, {0.0, 0.0, -6.0});
    StatusOr<StereoPair> p = s.RenderPair(vehicle, calib, NoiseFree());
    ASSERT_TRUE(p.ok());
    EXPECT_EQ(cv::countNonZero(p->left != bg), 0);
  }
  {  // Ground crossing under the camera: only rows below the horizon change.
    StereoScene s = StereoScene::Empty(StereoSceneOptions(), 3);
    add(&s, {-20.0, 3.0, 0.0}, {60.0, 0.0, 0.0}, {0.0, -6.0, 0.0});
    StatusOr<StereoPair> p = s.RenderPair(vehicle, calib, NoiseFree());
    ASSERT_TRUE(p.ok());
    EXPECT_EQ(cv::countNonZero(p->left.rowRange(0, horizon) !=
                               bg.rowRange(0, horizon)),
              0);
    EXPECT_GT(cv::countNonZero(p->left.rowRange(horizon + 2, bg.rows) !=
                               bg.rowRange(horizon + 2, bg.rows)),
              20000);
  }
  {  // Wall on the right from behind to far ahead: only the right half.
    StereoScene s = StereoScene::Empty(StereoSceneOptions(), 3);
    add(&s, {-20.0, -3.0, 3.0}, {60.0, 0.0, 0.0}, {0.0, 0.0, -3.0});
    StatusOr<StereoPair> p = s.RenderPair(vehicle, calib, NoiseFree());
    ASSERT_TRUE(p.ok());
    const int cx = static_cast<int>(calib.cx_px);
    EXPECT_EQ(cv::countNonZero(p->left.colRange(0, cx) != bg.colRange(0, cx)),
              0);
    // At u = 600 the wall is ~5.9 m away; its top (1.4 m above the camera)
    // is ~120 px above the horizon, its foot ~137 px below it.
    const cv::Mat col = p->left.col(600);
    EXPECT_GT(
        cv::countNonZero(col.rowRange(horizon - 100, horizon + 120) !=
                         bg.col(600).rowRange(horizon - 100, horizon + 120)),
        150);
    EXPECT_EQ(cv::countNonZero(col.rowRange(0, horizon - 140) !=
                               bg.col(600).rowRange(0, horizon - 140)),
              0);
  }
}

TEST(StereoRendererTest, LorryAtTheVehiclesSpeedIsStaticInTheImage) {
  const StereoCalibration calib = DefaultCalib();
  StatusOr<StereoScene> scene =
      StereoScene::AlongPath(StraightPath(200.0, 0.5), StereoSceneOptions(), 8);
  ASSERT_TRUE(scene.ok()) << scene.status().ToString();
  const StereoSceneOptions so;
  cv::Mat images[2];
  double fraction[2];
  for (int i = 0; i < 2; ++i) {
    const double s = 40.0 + 7.0 * i;
    StereoPairOptions po = NoiseFree();
    po.truck = true;
    po.world_T_truck = scene->TruckPoseAhead(s, 10.0);
    EXPECT_NEAR(po.world_T_truck.x_m, s + 10.0, 1e-9);
    StatusOr<StereoPair> pair =
        scene->RenderPair(scene->PathPoseAt(s), calib, po);
    ASSERT_TRUE(pair.ok());
    images[i] = pair->left;
    fraction[i] = pair->truck_fraction;
  }
  // The rear face: 8.5 m from the camera, 2.5 m x 3 m, 0.3 m above the road
  // (camera x = -(vehicle y - mount y), camera y = mount z - height).
  const double z = 10.0 - calib.mount.x_m;
  const cv::Point2d tl =
      Project(calib, Eigen::Vector3d(-so.truck_width_m / 2 + calib.mount.y_m,
                                     calib.mount.z_m - so.truck_clearance_m -
                                         so.truck_height_m,
                                     z));
  const cv::Point2d br = Project(
      calib, Eigen::Vector3d(so.truck_width_m / 2 + calib.mount.y_m,
                             calib.mount.z_m - so.truck_clearance_m, z));
  const cv::Rect rear(
      cv::Point(static_cast<int>(tl.x) + 2, static_cast<int>(tl.y) + 2),
      cv::Point(static_cast<int>(br.x) - 2, static_cast<int>(br.y) - 2));
  const double expected_fraction =
      (br.x - tl.x) * (br.y - tl.y) / (calib.width_px * calib.height_px);
  std::printf("lorry rear at %.1f m: %d x %d px, %.1f %% of the image\n", z,
              rear.width, rear.height, 100.0 * fraction[0]);
  EXPECT_NEAR(fraction[0], expected_fraction, 0.01);
  EXPECT_NEAR(fraction[0], fraction[1], 1e-3);
  double max_diff = 0.0;
  cv::Mat diff;
  cv::absdiff(images[0](rear), images[1](rear), diff);
  cv::minMaxLoc(diff, nullptr, &max_diff);
  EXPECT_LE(max_diff, 1.0);  // the lorry did not move in the image
  EXPECT_GT(cv::countNonZero(images[0] != images[1]), 50000);  // the rest did
}

TEST(StereoRendererTest, NoiseAndGainAreAsRequested) {
  const StereoCalibration calib = DefaultCalib();
  const StereoScene scene = StereoScene::Empty(StereoSceneOptions(), 4);
  StatusOr<StereoPair> clean = scene.RenderPair(Pose2(), calib, NoiseFree());
  ASSERT_TRUE(clean.ok());
  StereoPairOptions po;
  po.noise_sigma = 2.0;
  po.noise_seed = 99;
  StatusOr<StereoPair> noisy = scene.RenderPair(Pose2(), calib, po);
  ASSERT_TRUE(noisy.ok());
  for (int cam = 0; cam < 2; ++cam) {
    cv::Mat a, b;
    (cam == 0 ? clean->left : clean->right).convertTo(a, CV_64F);
    (cam == 0 ? noisy->left : noisy->right).convertTo(b, CV_64F);
    cv::Scalar mean, stddev;
    cv::meanStdDev(b - a, mean, stddev);
    std::printf("noise (%s): mean %.3f, sigma %.3f grey levels\n",
                cam == 0 ? "left" : "right", mean[0], stddev[0]);
    EXPECT_NEAR(mean[0], 0.0, 0.05);
    EXPECT_NEAR(stddev[0], 2.0, 0.1);  // rounding adds 1/12 to the variance
  }
  // Left and right noise are independent, and a seed repeats exactly.
  EXPECT_GT(cv::countNonZero((noisy->left - clean->left) !=
                             (noisy->right - clean->right)),
            100000);
  StatusOr<StereoPair> again = scene.RenderPair(Pose2(), calib, po);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(cv::countNonZero(again->left != noisy->left), 0);
  // Gain scales the grey levels.
  StereoPairOptions bright = NoiseFree();
  bright.gain = 1.1;
  StatusOr<StereoPair> g = scene.RenderPair(Pose2(), calib, bright);
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->left.at<uint8_t>(400, 320),
            static_cast<int>(
                std::floor(clean->left.at<uint8_t>(400, 320) * 1.1 + 0.5)));
}

TEST(StereoRendererTest, BadInputsAreErrors) {
  RenderModel m;
  EXPECT_FALSE(m.AddTexture(cv::Mat()).ok());
  EXPECT_FALSE(m.AddTexture(cv::Mat(8, 8, CV_8UC3)).ok());
  const int t = *m.AddTexture(cv::Mat(8, 8, CV_8UC1, cv::Scalar(1)));
  TexturedQuad q;
  q.texture = t;
  q.corners_m = {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0, 1),
                 Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(0, 1, 2)};
  q.texture_px = {Eigen::Vector2d(0, 0), Eigen::Vector2d(8, 0),
                  Eigen::Vector2d(8, 8), Eigen::Vector2d(0, 8)};
  EXPECT_FALSE(m.AddQuad(q).ok());  // not planar
  q.corners_m[3] = Eigen::Vector3d(0.9, 0.9, 1);
  EXPECT_FALSE(m.AddQuad(q).ok());  // not convex
  q.corners_m[3] = Eigen::Vector3d(0, 1, 1);
  q.texture = 7;
  EXPECT_FALSE(m.AddQuad(q).ok());  // unknown texture
  StereoCalibration bad = DefaultCalib();
  bad.fx_px = 0.0;
  EXPECT_FALSE(RenderView({}, Eigen::Isometry3d::Identity(), bad,
                          RenderViewOptions(), nullptr)
                   .ok());
  EXPECT_FALSE(StereoScene::AlongPath({Pose2()}, StereoSceneOptions(), 1).ok());
  EXPECT_FALSE(StereoScene::AlongPath({Pose2(), Pose2(10.0, 0.0, 0.0)},
                                      StereoSceneOptions(), 1)
                   .ok());  // points too far apart
  StereoRenderOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.frame_rate_hz = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(WriteRenderedDrive(o, 1, TempDir("bad")).status().code(),
            StatusCode::kInvalidArgument);
  o = StereoRenderOptions();
  o.truck_start_fraction = 0.7;
  EXPECT_FALSE(o.IsValid(&why));
  o = StereoRenderOptions();
  o.scene.facade_height_min_m = 30.0;
  EXPECT_FALSE(o.IsValid(&why));
  o = StereoRenderOptions();
  o.scene.facade_texel_m = 0.005;  // 20 m fronts: > 8192 texels
  EXPECT_FALSE(o.IsValid(&why));
  o = StereoRenderOptions();
  o.mount.z_m = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
}

TEST(StereoRendererTest, RenderSpeedAlongABuiltScene) {
  const StereoCalibration calib = DefaultCalib();
  // An L-shaped street: 150 m straight, a 10 m radius left turn, 100 m.
  std::vector<Pose2> path;
  for (double s = 0.0; s <= 150.0; s += 0.5) path.emplace_back(s, 0.0, 0.0);
  for (double a = 0.0; a <= kPi / 2; a += 0.05) {
    path.emplace_back(150.0 + 10.0 * std::sin(a), 10.0 - 10.0 * std::cos(a), a);
  }
  for (double s = 0.5; s <= 100.0; s += 0.5) {
    path.emplace_back(160.0, 10.0 + s, kPi / 2);
  }
  const auto t0 = std::chrono::steady_clock::now();
  StatusOr<StereoScene> scene =
      StereoScene::AlongPath(path, StereoSceneOptions(), 42);
  ASSERT_TRUE(scene.ok()) << scene.status().ToString();
  const auto t1 = std::chrono::steady_clock::now();
  EXPECT_GT(scene->model().num_quads(), 200u);
  const int pairs = 24;
  double truck_fraction = 0.0;
  RenderWork work;
  for (int i = 0; i < pairs; ++i) {
    const double s = 120.0 + i * 2.0;  // through the turn
    StereoPairOptions po;
    po.noise_seed = i;
    po.truck = true;
    po.world_T_truck = scene->TruckPoseAhead(s, 10.0);
    StatusOr<StereoPair> pair =
        scene->RenderPair(scene->PathPoseAt(s), calib, po);
    ASSERT_TRUE(pair.ok());
    truck_fraction += pair->truck_fraction / pairs;
    work.Add(pair->work);
    if (i == 0 && std::getenv("PGLOC_RENDER_DUMP") != nullptr) {
      cv::imwrite(std::string(std::getenv("PGLOC_RENDER_DUMP")) + "/left.png",
                  pair->left);
      cv::imwrite(std::string(std::getenv("PGLOC_RENDER_DUMP")) + "/right.png",
                  pair->right);
    }
  }
  const auto t2 = std::chrono::steady_clock::now();
  const double build_s = std::chrono::duration<double>(t1 - t0).count();
  const double ms_per_pair =
      std::chrono::duration<double, std::milli>(t2 - t1).count() / pairs;
  std::printf(
      "scene along %.0f m: %zu quads, %zu textures (%.1f MB) built in "
      "%.2f s; %.1f ms per 640x480 stereo pair; lorry covers %.1f %% "
      "of the left image\n",
      scene->path_length_m(), scene->model().num_quads(),
      scene->model().num_textures(), scene->model().texture_bytes() / 1e6,
      build_s, ms_per_pair, 100.0 * truck_fraction);
  EXPECT_GT(truck_fraction, 0.03);

  // The cost bounded by counted work, not by the clock (which a loaded
  // machine stretches): culling keeps most quads from being warped, the
  // warped bounding boxes and the depth-tested pixels stay a few times the
  // image area. Deterministic (fixed scene seed, poses and noise seeds).
  const double view_px = 2.0 * pairs * calib.width_px * calib.height_px;
  const double drawn = static_cast<double>(work.quads_drawn) / work.quads;
  const double warped = work.warped_px / view_px;
  const double tested = work.tested_px / view_px;
  const double written = work.written_px / view_px;
  std::printf(
      "work per view: %zu quads, %.1f %% drawn; warped %.2f, depth-tested "
      "%.2f, written %.2f image areas\n",
      work.quads / (2 * pairs), 100.0 * drawn, warped, tested, written);
  EXPECT_EQ(work.quads, 2u * pairs *
                            (scene->model().num_quads() +
                             scene->truck_model().num_quads()));
  // Measured (this scene, 24 pairs): 10.4 % of the quads drawn, 2.54 image
  // areas warped, 1.26 depth-tested, 1.00 written. The bounds leave room
  // for a changed scene and catch what a slower renderer would be: no far
  // or frustum culling (most of the 1450 quads drawn), no bounding-box clip
  // (warps of whole textures), heavy overdraw.
  EXPECT_LT(drawn, 0.2);
  EXPECT_LT(warped, 4.0);
  EXPECT_LT(tested, 2.0);
  // The street fills the view: about every pixel is written by some quad.
  EXPECT_GT(written, 0.5);
  EXPECT_LE(work.written_px, work.tested_px);
}

// key: value lines of calib.yaml.
std::map<std::string, std::string> ReadYaml(const std::string& path) {
  std::map<std::string, std::string> kv;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const size_t c = line.find(':');
    if (c == std::string::npos) continue;
    kv[line.substr(0, c)] = line.substr(c + 2);
  }
  return kv;
}

std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) fields.push_back(f);
    rows.push_back(fields);
  }
  return rows;
}

size_t CountPngs(const std::string& dir) {
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".png") ++n;
  }
  return n;
}

TEST(StereoRendererTest, WriteRenderedDriveShortDrive) {
  StereoRenderOptions o;
  o.drive_duration_s = 8.0;
  o.frame_rate_hz = 2.0;
  const uint64_t seed = 17;
  const std::string dir = TempDir("drive");
  const auto t0 = std::chrono::steady_clock::now();
  StatusOr<std::vector<RenderedFrameTruth>> truths =
      WriteRenderedDrive(o, seed, dir);
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  ASSERT_TRUE(truths.ok()) << truths.status().ToString();
  const size_t n = truths->size();
  std::printf(
      "rendered drive: %zu stereo frames written in %.2f s "
      "(%.1f ms per frame incl. simulation, scene and PNGs)\n",
      n, secs, 1000.0 * secs / n);
  ASSERT_GE(n, 16u);

  // Drive files and stereo/ layout.
  for (const char* f :
       {"/dataset.yaml", "/can.csv", "/gnss.csv", "/rtk.csv",
        "/stereo/times.csv", "/stereo/calib.yaml", "/stereo/truth.csv"}) {
    EXPECT_TRUE(fs::exists(dir + f)) << f;
  }
  EXPECT_EQ(CountPngs(dir + "/stereo/left"), n);
  EXPECT_EQ(CountPngs(dir + "/stereo/right"), n);
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().rfind(".stereo", 0),
              std::string::npos)
        << "left-over " << e.path();
  }
  const auto times = ReadCsv(dir + "/stereo/times.csv");
  ASSERT_EQ(times.size(), n + 1);
  EXPECT_EQ(times[0], (std::vector<std::string>{"frame", "t"}));
  for (size_t k = 0; k < n; ++k) {
    EXPECT_EQ(times[k + 1][0], (*truths)[k].frame);
    EXPECT_EQ(std::stod(times[k + 1][1]), (*truths)[k].t_s);
    if (k > 0) {
      EXPECT_NEAR((*truths)[k].t_s - (*truths)[k - 1].t_s, 0.5, 1e-6);
    }
  }
  const cv::Mat img =
      cv::imread(dir + "/stereo/left/000003.png", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.type(), CV_8UC1);
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.rows, 480);

  // calib.yaml round trip.
  const StereoCalibration c = o.Calibration();
  const auto kv = ReadYaml(dir + "/stereo/calib.yaml");
  const std::map<std::string, double> want = {{"fx", c.fx_px},
                                              {"fy", c.fy_px},
                                              {"cx", c.cx_px},
                                              {"cy", c.cy_px},
                                              {"baseline", c.baseline_m},
                                              {"width", 640},
                                              {"height", 480},
                                              {"x", c.mount.x_m},
                                              {"y", c.mount.y_m},
                                              {"z", c.mount.z_m},
                                              {"roll", c.mount.roll_rad},
                                              {"pitch", c.mount.pitch_rad},
                                              {"yaw", c.mount.yaw_rad}};
  for (const auto& [key, value] : want) {
    ASSERT_EQ(kv.count(key), 1u) << key;
    EXPECT_EQ(std::stod(kv.at(key)), value) << key;
  }

  // The project's reader accepts the folder and sees the same frames.
  StatusOr<StereoSequence> seq = ReadPglocStereo(dir);
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  ASSERT_EQ(seq->frames.size(), n);
  EXPECT_TRUE(seq->rectified);
  for (size_t k = 0; k < n; ++k) {
    EXPECT_EQ(seq->frames[k].frame, (*truths)[k].frame);
    EXPECT_EQ(seq->frames[k].t_s, (*truths)[k].t_s);
  }
  const StereoCalibration& rc = seq->calibration;
  EXPECT_EQ(rc.fx_px, c.fx_px);
  EXPECT_EQ(rc.cx_px, c.cx_px);
  EXPECT_EQ(rc.cy_px, c.cy_px);
  EXPECT_EQ(rc.baseline_m, c.baseline_m);
  EXPECT_EQ(rc.width_px, 640);
  EXPECT_EQ(rc.mount.y_m, c.mount.y_m);
  EXPECT_EQ(rc.mount.z_m, c.mount.z_m);

  // Truth equals the simulator's truth (same profile, options and seed).
  DriveProfile profile;
  profile.name = o.drive_name;
  profile.environment = "x";
  DriveLeg leg;
  leg.environment = o.environment;
  leg.duration_s = o.drive_duration_s;
  profile.legs = {leg};
  StatusOr<SimulatedDrive> sim = SimulateDriveWithTruth(profile, o.sim, seed);
  ASSERT_TRUE(sim.ok());
  const auto& ct = sim->can_truth;
  EXPECT_DOUBLE_EQ((*truths)[0].t_s, std::round(ct.front().t_s * 1e6) / 1e6);
  double moved = 0.0;
  for (const RenderedFrameTruth& f : *truths) {
    size_t j = 0;
    while (j + 1 < ct.size() && ct[j + 1].t_s <= f.t_s + 1e-9) ++j;
    const size_t j1 = std::min(j + 1, ct.size() - 1);
    const double span = ct[j1].t_s - ct[j].t_s;
    const double a = span > 0.0 ? (f.t_s - ct[j].t_s) / span : 0.0;
    const double x = ct[j].x_m + a * (ct[j1].x_m - ct[j].x_m);
    const double y = ct[j].y_m + a * (ct[j1].y_m - ct[j].y_m);
    const bool on_sample = std::abs(f.t_s - ct[j].t_s) < 1e-6;
    const double tol = on_sample ? 1e-4 : 5e-3;
    EXPECT_NEAR(f.world_T_vehicle.x_m, x, tol) << f.frame;
    EXPECT_NEAR(f.world_T_vehicle.y_m, y, tol) << f.frame;
    EXPECT_NEAR(WrapAngle(f.world_T_vehicle.yaw_rad - ct[j].yaw_rad), 0.0,
                on_sample ? 1e-5 : 0.05)
        << f.frame;
    moved = std::max(moved, (f.world_T_vehicle.Translation() -
                             (*truths)[0].world_T_vehicle.Translation())
                                .norm());
  }
  EXPECT_GT(moved, 20.0);  // the vehicle actually drove

  // truth.csv matches, and the lorry is there exactly in its window.
  const auto truth_csv = ReadCsv(dir + "/stereo/truth.csv");
  ASSERT_EQ(truth_csv.size(), n + 1);
  EXPECT_EQ(truth_csv[0][0], "frame");
  // The window is a fraction of the CAN clock span (first to last sample).
  const double t_first = ct.front().t_s, t_last = ct.back().t_s;
  size_t with_truck = 0;
  for (size_t k = 0; k < n; ++k) {
    const RenderedFrameTruth& f = (*truths)[k];
    EXPECT_NEAR(std::stod(truth_csv[k + 1][2]), f.world_T_vehicle.x_m, 1e-6);
    EXPECT_NEAR(std::stod(truth_csv[k + 1][3]), f.world_T_vehicle.y_m, 1e-6);
    const double frac = (f.t_s - t_first) / (t_last - t_first);
    if (frac > 0.3 + 1e-6 && frac < 0.6 - 1e-6) {
      EXPECT_TRUE(f.truck_active) << f.frame;
    }
    if (frac < 0.3 - 1e-6 || frac > 0.6 + 1e-6) {
      EXPECT_FALSE(f.truck_active) << f.frame;
    }
    EXPECT_EQ(truth_csv[k + 1][6], f.truck_active ? "1" : "0");
    if (f.truck_active) {
      ++with_truck;
      EXPECT_GT(f.truck_fraction, 0.03) << f.frame;
    } else {
      EXPECT_EQ(f.truck_fraction, 0.0) << f.frame;
    }
  }
  EXPECT_GE(with_truck, 3u);

  // Same seed: byte-identical PNGs; another seed: different images.
  const std::string dir2 = TempDir("drive2");
  StereoRenderOptions o2 = o;
  o2.drive_duration_s = 8.0;
  ASSERT_TRUE(WriteRenderedDrive(o2, seed, dir2).ok());
  for (size_t k = 0; k < n; ++k) {
    for (const char* cam : {"/stereo/left/", "/stereo/right/"}) {
      const std::string f = std::string(cam) + (*truths)[k].frame + ".png";
      ASSERT_EQ(testutil::ReadFile(dir + f), testutil::ReadFile(dir2 + f)) << f;
    }
  }
  EXPECT_EQ(testutil::ReadFile(dir + "/stereo/truth.csv"),
            testutil::ReadFile(dir2 + "/stereo/truth.csv"));
  // Rewriting into the same folder replaces stereo/ cleanly.
  ASSERT_TRUE(WriteRenderedDrive(o2, seed + 1, dir2).ok());
  EXPECT_NE(testutil::ReadFile(dir + "/stereo/left/000000.png"),
            testutil::ReadFile(dir2 + "/stereo/left/000000.png"));
  fs::remove_all(dir);
  fs::remove_all(dir2);
}

// The default 75 s drive, only when PGLOC_RENDER_FULL_DRIVE names an output
// folder (kept): prints the rendering speed of a full sequence.
TEST(StereoRendererTest, FullDefaultDriveOnRequest) {
  const char* dir = std::getenv("PGLOC_RENDER_FULL_DRIVE");
  if (dir == nullptr) GTEST_SKIP() << "set PGLOC_RENDER_FULL_DRIVE=<folder>";
  const auto t0 = std::chrono::steady_clock::now();
  StatusOr<std::vector<RenderedFrameTruth>> truths =
      WriteRenderedDrive(StereoRenderOptions(), 1, dir);
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  ASSERT_TRUE(truths.ok()) << truths.status().ToString();
  size_t truck = 0;
  double fraction = 0.0;
  for (const auto& f : *truths) {
    if (!f.truck_active) continue;
    ++truck;
    fraction += f.truck_fraction;
  }
  std::printf(
      "full drive: %zu stereo frames (%zu with the lorry, mean %.1f %% "
      "of the image) written to %s in %.1f s (%.1f ms per frame)\n",
      truths->size(), truck, truck ? 100.0 * fraction / truck : 0.0, dir, secs,
      1000.0 * secs / truths->size());
}

}  // namespace
}  // namespace pgloc
