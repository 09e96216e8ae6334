// The stereo VO on rendered images with exact truth (lib/sim's renderer):
// motion recovery on one pair with a known motion, and a rendered drive with
// a lorry ahead, where plain VO is dragged off and the source selector keeps
// the fused odometry within CAN-only drift (issue 5).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "commands/vo_command.h"
#include "common/angles.h"
#include "io/drive/pgloc_reader.h"
#include "io/stereo/stereo_reader.h"
#include "sim/stereo_renderer.h"
#include "support/test_support.h"
#include "vo/camera_motion.h"
#include "vo/stereo_vo.h"

namespace pgloc {
namespace {

TEST(RenderedVoTest, RecoversAKnownMotionToMillimetres) {
  const StereoRenderOptions ro;
  const StereoCalibration calib = ro.Calibration();
  auto scene =
      StereoScene::AlongPath(StraightPath(300.0, 1.0), StereoSceneOptions(), 7);
  ASSERT_TRUE(scene.ok()) << scene.status().message();
  StereoVo vo(calib, StereoVoOptions());
  ASSERT_TRUE(vo.status().ok());
  // Three frames 0.1 s apart: 0.9 m forward and a 0.6 deg left turn each.
  const Pose2 step(0.9, 0.004, DegToRad(0.6));
  Pose2 pose(40.0, 0.0, 0.0);
  StereoPairOptions po;
  for (int k = 0; k < 3; ++k) {
    po.noise_seed = 11 + k;
    auto pair = scene->RenderPair(pose, calib, po);
    ASSERT_TRUE(pair.ok());
    const StereoVoResult r = vo.Process(pair->left, pair->right, 0.1 * k);
    if (k == 0) {
      EXPECT_FALSE(r.valid);
    } else {
      ASSERT_TRUE(r.valid) << r.failure;
      EXPECT_GT(r.inliers, 100);
      const Pose2 m =
          VehicleMotionSe2(r.camera_prev_T_cur, VehicleTCamera(calib.mount));
      std::printf("rendered pair %d: error %.2f mm, %.4f deg, %d inliers\n", k,
                  1e3 * std::hypot(m.x_m - step.x_m, m.y_m - step.y_m),
                  RadToDeg(std::abs(m.yaw_rad - step.yaw_rad)), r.inliers);
      EXPECT_LT(std::hypot(m.x_m - step.x_m, m.y_m - step.y_m), 0.005);
      // 0.02 deg: the g++ build recovers 0.0022 / 0.0007 deg, clang's (the
      // sanitizer build) 0.0043 / 0.0105 deg: the renderer's rounding.
      EXPECT_LT(RadToDeg(std::abs(m.yaw_rad - step.yaw_rad)), 0.02);
    }
    pose = pose * step;
  }
}

TEST(RenderedVoTest, LorryAheadDragsPlainVoAndTheSelectorCatchesIt) {
  const std::string dir =
      testutil::UniqueTempPath("pgloc_rendered_vo_test").string();
  std::filesystem::remove_all(dir);
  StereoRenderOptions ro;
  ro.drive_duration_s = 18.0;
  ro.truck_start_fraction = 0.35;
  ro.truck_end_fraction = 0.75;
  ro.truck_distance_m = 7.0;  // close: a large part of the image
  ro.png_compression = 0;
  auto frames = WriteRenderedDrive(ro, 5, dir);
  ASSERT_TRUE(frames.ok()) << frames.status().message();
  int truck = 0;
  for (const auto& f : *frames) truck += f.truck_active;
  ASSERT_GT(truck, 50);

  auto seq = ReadPglocStereo(dir);
  ASSERT_TRUE(seq.ok());
  auto run = RunStereoVo(*seq, StereoVoOptions(), 0, nullptr);
  ASSERT_TRUE(run.ok()) << run.status().message();
  auto truth = ReadFrameTruth(dir + "/stereo/truth.csv");
  ASSERT_TRUE(truth.ok());
  auto drive = ReadPglocDrive(dir, PglocReadOptions());
  ASSERT_TRUE(drive.ok());
  auto d = EvaluateVoDrift(run->motions, *truth, drive->can, SelectorOptions(),
                           OdometryOptions());
  ASSERT_TRUE(d.ok()) << d.status().message();
  std::printf(
      "rendered drive, %d frames (%d with the lorry): drift VO %.2f %% "
      "%.4f deg/m, CAN %.2f %% %.4f deg/m, selected %.2f %% %.4f deg/m, VO "
      "on %.0f %% of the frames\n",
      d->frames, truck, d->vo.translation_percent, d->vo.rotation_deg_per_m,
      d->can.translation_percent, d->can.rotation_deg_per_m,
      d->selected.translation_percent, d->selected.rotation_deg_per_m,
      100.0 * d->vo_share);
  ASSERT_GT(d->vo.segments, 20);
  // Plain VO fails visibly: it drifts far more than CAN.
  EXPECT_GT(d->vo.translation_percent, 2.0 * d->can.translation_percent);
  // The selector keeps the fused odometry within the CAN-only drift.
  EXPECT_LT(d->selected.translation_percent, d->can.translation_percent);
  EXPECT_LT(d->selected.rotation_deg_per_m, d->can.rotation_deg_per_m);
  // And it uses VO wherever the lorry is not in the way.
  EXPECT_GT(d->vo_share, 0.4);

  // Before the lorry pulls in, the VO itself meets the targets: < 2 % of
  // distance and < 0.01 deg/m (KITTI-style segments).
  size_t clear = 0;
  while (clear < frames->size() && !(*frames)[clear].truck_active) ++clear;
  ASSERT_GT(clear, 100u);
  const std::vector<VoMotion> before(run->motions.begin(),
                                     run->motions.begin() + (clear - 1));
  auto b = EvaluateVoDrift(before, *truth, drive->can, SelectorOptions(),
                           OdometryOptions());
  ASSERT_TRUE(b.ok()) << b.status().message();
  std::printf("before the lorry (%d frames): VO %.3f %% %.5f deg/m\n",
              b->frames, b->vo.translation_percent, b->vo.rotation_deg_per_m);
  ASSERT_GT(b->vo.segments, 20);
  EXPECT_LT(b->vo.translation_percent, 2.0);
  EXPECT_LT(b->vo.rotation_deg_per_m, 0.01);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace pgloc
