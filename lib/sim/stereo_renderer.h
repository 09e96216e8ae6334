// Stereo renderer: rectified stereo sequences with exact ground truth, for
// testing the stereo visual odometry (lib/vo).
//
// A scene of textured planes is built around a vehicle path: road tiles
// (asphalt lanes with markings, brick parking strips, paved sidewalks),
// building fronts with side walls on both sides a few to tens of metres
// away, parked cars (boxes of five planes), poles and traffic signs, all with
// procedural textures from the seed (sim/render_textures.h). Views are
// rendered through exact homographies with a z-buffer (sim/render_model.h).
// A lorry (a textured box ~2.5 m wide, ~3 m high) can drive ahead of the
// vehicle at its own speed: it is static in the image while the background
// moves, so a VO that locks onto it estimates near-zero motion.
//
// The rendered world is flat (road at z = 0): the simulator's altitude is not
// rendered (WriteRenderedDrive simulates flat terrain by default), so the
// camera's only motion is the vehicle's planar motion.
//
// WriteRenderedDrive simulates a short drive (sim/simulator.h) and renders
// stereo/ along its exact true trajectory (the simulator's own path,
// evaluated at the frame times), so `pgloc run` can use the folder and the VO
// can be scored against stereo/truth.csv. Everything is deterministic for a
// seed: the same seed gives byte-identical PNGs.
#ifndef PGLOC_SIM_STEREO_RENDERER_H_
#define PGLOC_SIM_STEREO_RENDERER_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "common/pose2.h"
#include "common/status.h"
#include "core/stereo_sequence.h"
#include "sim/render_model.h"
#include "sim/render_textures.h"
#include "sim/simulator.h"

namespace pgloc {

// What is built along the path. Lateral layout (left positive, from the
// path): the vehicle drives in the middle of the right-hand lane, the
// oncoming lane is on its left, then a parking strip and a sidewalk on each
// side, then the buildings.
struct StereoSceneOptions {
  double lane_width_m = 3.5;          // m
  double parking_width_m = 2.3;       // m, parking strip beside each lane
  double sidewalk_width_m = 2.5;      // m
  double road_texel_m = 0.025;        // m, road texture resolution
  double facade_texel_m = 0.03;       // m, building textures
  double object_texel_m = 0.015;      // m, cars, signs and the lorry
  double verge_width_m = 22.0;        // m, textured ground (gardens, gravel)
                                      // beyond each sidewalk, under and between
                                      // the buildings; 0 = none (flat grey)
  double verge_texel_m = 0.05;        // m
  double facade_setback_min_m = 0.3;  // m, building front behind the
  double facade_setback_max_m = 10.0;      // m  sidewalk's outer edge
  double facade_length_min_m = 6.0;        // m, one building front
  double facade_length_max_m = 24.0;       // m
  double facade_height_min_m = 5.0;        // m
  double facade_height_max_m = 20.0;       // m
  double building_depth_m = 10.0;          // m, side walls reach this far back
  double building_gap_probability = 0.15;  // -, a 3-15 m gap instead of the
                                           // next building
  double parked_car_probability = 0.5;     // -, per 6 m parking slot (on
                                           // straight stretches only)
  double pole_spacing_m = 30.0;    // m, mean distance between poles (most with
                                   // a sign) per side; 0 = none
  double extend_before_m = 30.0;   // m, the road goes on straight behind the
  double extend_after_m = 150.0;   // m  path's start and beyond its end
  double truck_width_m = 2.5;      // m, lorry box
  double truck_height_m = 3.0;     // m
  double truck_length_m = 7.0;     // m
  double truck_clearance_m = 0.3;  // m, box bottom above the road

  RoadLayout Layout() const;
  bool IsValid(std::string* error) const;
};

// Per-pair image effects.
struct StereoPairOptions {
  double noise_sigma = 2.0;  // grey levels, per-pixel noise (1 sigma;
                             // approximately Gaussian: a sum of four
                             // uniforms, bounded at 3.46 sigma); 0 = none
  double gain = 1.0;         // -, brightness factor of both images
  uint64_t noise_seed = 0;   // -, left and right use separate streams of it
  bool truck = false;        // -, draw the lorry at world_T_truck
  Pose2 world_T_truck;       // m, rad: centre of the lorry's rear face on
                             // the road, x pointing forward along the lorry

  bool IsValid(std::string* error) const;
};

struct StereoPair {
  cv::Mat left;                 // CV_8UC1, rectified
  cv::Mat right;                // CV_8UC1
  double truck_fraction = 0.0;  // -, share of the left image showing the
                                // lorry
  RenderWork work;              // what rendering both views took, counted
};

// A straight path along world x from (0, 0), `step_m` apart (for tests).
std::vector<Pose2> StraightPath(double length_m, double step_m);

// A static scene of textured quads plus a lorry model. Render and RenderPair
// are const and may be called from several threads at once.
class StereoScene {
 public:
  // Background only (no quads) with a lorry model (none if the options are
  // invalid); add quads through mutable_model() (unit tests). Its path is
  // the world x axis.
  static StereoScene Empty(const StereoSceneOptions& options, uint64_t seed);
  // Builds the scene around `path`: poses of the vehicle reference point in
  // the world frame (x, y in m, yaw = heading in rad), in driving order;
  // consecutive distinct points must be < 5 m apart (repeated points, e.g.
  // standstills, are skipped). The path's arc length starts at 0 at its first
  // pose. Fails on bad options or a path with < 2 distinct points.
  static StatusOr<StereoScene> AlongPath(const std::vector<Pose2>& path,
                                         const StereoSceneOptions& options,
                                         uint64_t seed);

  const RenderModel& model() const { return model_; }
  RenderModel* mutable_model() { return &model_; }
  const RenderModel& truck_model() const { return truck_; }
  RenderViewOptions& view_options() { return view_; }
  const RenderViewOptions& view_options() const { return view_; }

  // m, arc length of the input path (0 for Empty()).
  double path_length_m() const { return path_length_m_; }
  // Pose on the path at arc length s_m, extrapolated straight beyond both
  // ends ((s_m, 0, 0) for Empty()).
  Pose2 PathPoseAt(double s_m) const;
  // Pose of a lorry whose rear face is on the path `gap_m` ahead of arc
  // length s_m, its axis along the chord to its front end.
  Pose2 TruckPoseAhead(double s_m, double gap_m) const;

  // One noise-free view from world_T_camera (OpenCV camera axes; intrinsics,
  // width and height from calib). world_T_truck: the lorry's pose, nullptr
  // for none. truck_fraction (optional): share of pixels showing the lorry.
  // work (optional): the counts of what was drawn (RenderWork).
  StatusOr<cv::Mat> Render(const Eigen::Isometry3d& world_T_camera,
                           const StereoCalibration& calib,
                           const Pose2* world_T_truck, double* truck_fraction,
                           RenderWork* work = nullptr) const;
  // The rectified pair seen from a vehicle pose (world frame, planar):
  // left camera at world_T_vehicle * VehicleTCamera(calib.mount), right
  // camera calib.baseline_m further along the left camera's x axis, then
  // gain and noise.
  StatusOr<StereoPair> RenderPair(const Pose2& world_T_vehicle,
                                  const StereoCalibration& calib,
                                  const StereoPairOptions& options) const;

 private:
  struct PathSample {
    double s_m;
    Pose2 pose;
  };

  StereoScene() = default;
  Status Build(const StereoSceneOptions& options, uint64_t seed);
  Status BuildTruck(const StereoSceneOptions& options, Rng* rng);

  StereoSceneOptions options_;
  RenderModel model_;
  RenderModel truck_;
  RenderViewOptions view_;
  std::vector<PathSample> path_;  // input path by arc length
  double path_length_m_ = 0.0;
};

// The rendered drive: camera, images, the simulated drive and the lorry.
struct StereoRenderOptions {
  // Rectified pinhole pair (KITTI-like).
  int width_px = 640;        // px
  int height_px = 480;       // px
  double fx_px = 500.0;      // px
  double fy_px = 500.0;      // px
  double cx_px = -1.0;       // px, principal point; < 0 = image centre
  double cy_px = -1.0;       // px  ((width_px - 1) / 2, (height_px - 1) / 2)
  double baseline_m = 0.54;  // m, right camera on the left camera's +x
  CameraMount mount{1.5, 0.27, 1.6, 0.0, 0.0, 0.0};  // m, rad: left camera
                                                     // in the vehicle frame
  // Images.
  double frame_rate_hz = 10.0;     // Hz, frames from the first CAN sample on
  double noise_sigma = 2.0;        // grey levels, per-pixel noise (1 sigma)
  double brightness_sigma = 0.02;  // -, relative brightness change per frame
                                   // (1 sigma, both cameras alike, clamped
                                   // to 3 sigma); 0 = constant
  int png_compression = 1;         // -, 0-9 (zlib level of the PNGs)
  // The simulated drive: one leg, parked for a few seconds at both ends.
  std::string drive_name = "stereo_urban";  // dataset name
  Environment environment = Environment::kUrban;
  double drive_duration_s = 75.0;  // s, driving time of the leg
  SimOptions sim = StereoDriveSimOptions();
  // The lorry ahead (at the vehicle's own speed, on its path).
  bool truck = true;
  double truck_start_fraction = 0.3;  // -, window as fractions of the time
  double truck_end_fraction = 0.6;    // -  from the first to the last frame
  double truck_distance_m = 10.0;     // m, along the path from the vehicle
                                      // reference point to the lorry's rear
  StereoSceneOptions scene;
  RenderViewOptions view;

  // Simulator defaults for rendered drives: 2-3 s parked at both ends,
  // short red lights, flat terrain (the rendered world is flat), and short
  // urban blocks (50-160 m, 70 % ending in a turn) so that a one-minute
  // drive turns a few times.
  static SimOptions StereoDriveSimOptions();
  // The rectified calibration these options describe.
  StereoCalibration Calibration() const;
  bool IsValid(std::string* error) const;
};

// Truth of one rendered frame.
struct RenderedFrameTruth {
  std::string frame;       // file stem, "000000"
  double t_s = 0.0;        // s, drive clock (the simulator's CAN clock)
  Pose2 world_T_vehicle;   // m, rad: UTM easting, northing and heading of the
                           // vehicle reference point (drive's utm zone)
  double speed_mps = 0.0;  // m/s
  bool truck_active = false;    // -, inside the lorry's time window
  double truck_fraction = 0.0;  // -, share of the left image on the lorry
};

// Simulates a short drive with SimulateDriveWithTruth(profile, options.sim,
// seed) (one leg of options.environment lasting drive_duration_s), renders
// the stereo pairs along its true trajectory and writes out_dir/ (dataset
// .yaml, can.csv, gnss.csv, rtk.csv via WritePglocDrive) and out_dir/stereo/:
// times.csv (frame,t), left/<frame>.png, right/<frame>.png, calib.yaml
// (io/stereo/stereo_reader.h's WriteStereoCalibYaml: key: value lines fx, fy,
// cx, cy, baseline, width, height, x, y, z, roll, pitch, yaw) and truth.csv
// (frame, t, x, y, yaw, speed, truck, truck_fraction; UTM metres). stereo/ is
// written into a temporary folder and renamed into place (replacing an old
// one). Returns the frame truths.
StatusOr<std::vector<RenderedFrameTruth>> WriteRenderedDrive(
    const StereoRenderOptions& options, uint64_t seed,
    const std::string& out_dir);

}  // namespace pgloc

#endif  // PGLOC_SIM_STEREO_RENDERER_H_
