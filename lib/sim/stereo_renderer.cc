#include "sim/stereo_renderer.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <unordered_map>
#include <utility>

#include "common/angles.h"
#include "geo/utm.h"
#include "io/drive/pgloc_writer.h"
#include "io/stereo/stereo_reader.h"
#include "io/text/atomic_file.h"
#include "io/text/format_util.h"
#include "sim/random.h"
#include "sim/trajectory.h"

namespace pgloc {
namespace {

constexpr double kMaxPathLengthM = 10000.0;  // road texture memory bound
constexpr int kTruckLabel = 1;

bool Fail(std::string* error, const std::string& why) {
  if (error != nullptr) *error = why;
  return false;
}

bool Finite(double v) { return std::isfinite(v); }

Eigen::Isometry3d Iso(const Pose2& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() =
      Eigen::AngleAxisd(p.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.x_m, p.y_m, 0.0);
  return t;
}

Eigen::Vector2d Dir(double yaw) { return {std::cos(yaw), std::sin(yaw)}; }
Eigen::Vector2d LeftNormal(double yaw) {
  return {-std::sin(yaw), std::cos(yaw)};
}
Eigen::Vector3d Lift(const Eigen::Vector2d& p, double z) {
  return {p.x(), p.y(), z};
}

// Adds gain and approximately Gaussian noise (sum of four 16-bit uniforms,
// unit variance) to an 8-bit image.
void ApplyGainAndNoise(double gain, double sigma, Rng* rng, cv::Mat* img) {
  if (sigma == 0.0 && gain == 1.0) return;
  const double k = sigma * std::sqrt(3.0) / 65535.0;
  const double offset = -2.0 * sigma * std::sqrt(3.0);
  for (int y = 0; y < img->rows; ++y) {
    uint8_t* row = img->ptr<uint8_t>(y);
    for (int x = 0; x < img->cols; ++x) {
      double n = 0.0;
      if (sigma > 0.0) {
        const uint64_t b = rng->NextU64();
        const double sum =
            static_cast<double>((b & 0xFFFF) + ((b >> 16) & 0xFFFF) +
                                ((b >> 32) & 0xFFFF) + (b >> 48));
        n = k * sum + offset;
      }
      const double v = std::floor(row[x] * gain + n + 0.5);
      row[x] = static_cast<uint8_t>(std::min(255.0, std::max(0.0, v)));
    }
  }
}

// Minimum distance between 2D segments ab and cd (0 if they cross).
double SegmentDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                       const Eigen::Vector2d& c, const Eigen::Vector2d& d) {
  auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
    return u.x() * v.y() - u.y() * v.x();
  };
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  if (((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0))) return 0.0;
  auto point_seg = [](const Eigen::Vector2d& p, const Eigen::Vector2d& s0,
                      const Eigen::Vector2d& s1) {
    const Eigen::Vector2d e = s1 - s0;
    const double l2 = e.squaredNorm();
    const double f =
        l2 > 0.0 ? std::clamp((p - s0).dot(e) / l2, 0.0, 1.0) : 0.0;
    return (p - (s0 + f * e)).norm();
  };
  return std::min(std::min(point_seg(a, c, d), point_seg(b, c, d)),
                  std::min(point_seg(c, a, b), point_seg(d, a, b)));
}

// Nearest-sample queries on the (extended) path, for keeping objects off the
// road.
class PathIndex {
 public:
  PathIndex(std::vector<Pose2> samples, double cell_m)
      : samples_(std::move(samples)), cell_(cell_m) {
    for (size_t i = 0; i < samples_.size(); ++i) {
      grid_[Key(Cell(samples_[i].x_m), Cell(samples_[i].y_m))].push_back(
          static_cast<int>(i));
    }
  }
  // Lateral offset (m, left positive) of q from its nearest path sample; false
  // if no sample is within cell_m.
  bool Lateral(const Eigen::Vector2d& q, double* lateral) const {
    const int64_t cx = Cell(q.x()), cy = Cell(q.y());
    double best = cell_ * cell_;
    int best_i = -1;
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = grid_.find(Key(cx + dx, cy + dy));
        if (it == grid_.end()) continue;
        for (int i : it->second) {
          const double d2 = (q - samples_[i].Translation()).squaredNorm();
          if (d2 < best) {
            best = d2;
            best_i = i;
          }
        }
      }
    }
    if (best_i < 0) return false;
    const Pose2& p = samples_[best_i];
    *lateral = (q - p.Translation()).dot(LeftNormal(p.yaw_rad));
    return true;
  }
  // True if q is not within [lo, hi] of lateral offset from the path.
  bool Outside(const Eigen::Vector2d& q, double lo, double hi) const {
    double y = 0.0;
    if (!Lateral(q, &y)) return true;
    return y < lo || y > hi;
  }
  // True if every point along ab (0.5 m apart) is outside [lo, hi].
  bool SegmentOutside(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                      double lo, double hi) const {
    const int n =
        std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.5)));
    for (int i = 0; i <= n; ++i) {
      if (!Outside(a + (b - a) * (static_cast<double>(i) / n), lo, hi)) {
        return false;
      }
    }
    return true;
  }

 private:
  int64_t Cell(double v) const {
    return static_cast<int64_t>(std::floor(v / cell_));
  }
  static int64_t Key(int64_t x, int64_t y) {
    return (x + (int64_t{1} << 30)) * (int64_t{1} << 31) +
           (y + (int64_t{1} << 30));
  }
  std::vector<Pose2> samples_;
  double cell_;
  std::unordered_map<int64_t, std::vector<int>> grid_;
};

// Adds a rectangle split into panels no wider than max_panel_m along u (long
// walls seen at grazing angles then pick their mipmap level per panel).
Status AddPanels(RenderModel* model, const Eigen::Vector3d& origin,
                 const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                 int texture, int tex_w, int tex_h, bool mirror,
                 double max_panel_m) {
  const int n =
      std::max(1, static_cast<int>(std::ceil(u.norm() / max_panel_m)));
  for (int k = 0; k < n; ++k) {
    const double f0 = static_cast<double>(k) / n;
    const double f1 = static_cast<double>(k + 1) / n;
    double x0 = f0 * tex_w, x1 = f1 * tex_w;
    if (mirror) {
      x0 = tex_w - x0;
      x1 = tex_w - x1;
    }
    PGLOC_RETURN_IF_ERROR(model->AddRectangle(origin + f0 * u, (f1 - f0) * u, v,
                                              texture, x0, 0.0, x1, tex_h));
  }
  return Status::Ok();
}

int TexelsFor(double metres, double texel_m) {
  return std::max(2, static_cast<int>(std::lround(metres / texel_m)));
}

std::string Stem(size_t k) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06zu", k);
  return buf;
}

Status WriteBytes(const std::string& path, const void* data, size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    return IoError("cannot write " + path + ": " + std::strerror(errno));
  }
  const size_t n = size == 0 ? 0 : std::fwrite(data, 1, size, f);
  const bool closed = std::fclose(f) == 0;
  if (n != size || !closed) {
    return IoError("cannot write " + path + ": " + std::strerror(errno));
  }
  return Status::Ok();
}

Status WriteText(const std::string& path, const std::string& text) {
  return WriteBytes(path, text.data(), text.size());
}

}  // namespace

// ---------------------------------------------------------------------------
// Options.

RoadLayout StereoSceneOptions::Layout() const {
  RoadLayout l;
  l.lane_width_m = lane_width_m;
  l.parking_width_m = parking_width_m;
  l.sidewalk_width_m = sidewalk_width_m;
  return l;
}

bool StereoSceneOptions::IsValid(std::string* error) const {
  auto positive = [&](double v, const char* name) {
    return (Finite(v) && v > 0.0) ||
           Fail(error, std::string("scene.") + name + " must be > 0");
  };
  auto range = [&](double lo, double hi, const char* name) {
    return (Finite(lo) && Finite(hi) && lo <= hi) ||
           Fail(error, std::string("scene.") + name + ": min must be <= max");
  };
  auto probability = [&](double p, const char* name) {
    return (p >= 0.0 && p <= 1.0) ||
           Fail(error, std::string("scene.") + name + " must be in [0, 1]");
  };
  auto texel = [&](double v, const char* name) {
    return (v >= 0.005 && v <= 0.2) ||
           Fail(error,
                std::string("scene.") + name + " must be in [0.005, 0.2] m");
  };
  // Texture sides stay below 8192 texels (memory, and warpPerspective's
  // 16-bit source coordinates).
  auto texels = [&](double metres, double texel_m, const char* what) {
    return metres / texel_m <= 8192.0 ||
           Fail(error, std::string("scene: ") + what +
                           " would need a texture side > 8192 texels");
  };
  return (lane_width_m >= 2.0 ||
          Fail(error, "scene.lane_width_m must be >= 2")) &&
         (parking_width_m >= 0.5 ||
          Fail(error, "scene.parking_width_m must be >= 0.5")) &&
         (sidewalk_width_m >= 0.5 ||
          Fail(error, "scene.sidewalk_width_m must be >= 0.5")) &&
         (1.5 * lane_width_m + parking_width_m + sidewalk_width_m <= 30.0 ||
          Fail(error, "scene: the road is wider than 30 m on one side")) &&
         texel(road_texel_m, "road_texel_m") &&
         texel(facade_texel_m, "facade_texel_m") &&
         texel(object_texel_m, "object_texel_m") &&
         texel(verge_texel_m, "verge_texel_m") &&
         ((verge_width_m >= 0.0 && verge_width_m <= 100.0) ||
          Fail(error, "scene.verge_width_m must be in [0, 100]")) &&
         (facade_setback_min_m >= 0.0 ||
          Fail(error, "scene.facade_setback_min_m must be >= 0")) &&
         range(facade_setback_min_m, facade_setback_max_m, "facade_setback") &&
         (facade_length_min_m >= 3.0 ||
          Fail(error, "scene.facade_length_min_m must be >= 3")) &&
         range(facade_length_min_m, facade_length_max_m, "facade_length") &&
         (facade_length_max_m <= 100.0 ||
          Fail(error, "scene.facade_length_max_m must be <= 100")) &&
         (facade_height_min_m >= 2.0 ||
          Fail(error, "scene.facade_height_min_m must be >= 2")) &&
         range(facade_height_min_m, facade_height_max_m, "facade_height") &&
         (facade_height_max_m <= 100.0 ||
          Fail(error, "scene.facade_height_max_m must be <= 100")) &&
         positive(building_depth_m, "building_depth_m") &&
         probability(building_gap_probability, "building_gap_probability") &&
         probability(parked_car_probability, "parked_car_probability") &&
         ((Finite(pole_spacing_m) &&
           (pole_spacing_m == 0.0 || pole_spacing_m >= 2.0)) ||
          Fail(error, "scene.pole_spacing_m must be 0 or >= 2")) &&
         ((extend_before_m >= 0.0 && extend_before_m <= 1000.0) ||
          Fail(error, "scene.extend_before_m must be in [0, 1000]")) &&
         ((extend_after_m >= 0.0 && extend_after_m <= 1000.0) ||
          Fail(error, "scene.extend_after_m must be in [0, 1000]")) &&
         positive(truck_width_m, "truck_width_m") &&
         positive(truck_height_m, "truck_height_m") &&
         positive(truck_length_m, "truck_length_m") &&
         ((truck_clearance_m >= 0.0 && Finite(truck_clearance_m)) ||
          Fail(error, "scene.truck_clearance_m must be >= 0")) &&
         (std::max({truck_width_m, truck_height_m, truck_length_m}) <= 30.0 ||
          Fail(error, "scene: lorry dimensions must be <= 30 m")) &&
         texels(2.0 * (1.5 * lane_width_m + parking_width_m + sidewalk_width_m),
                road_texel_m, "the road's width") &&
         texels(verge_width_m, verge_texel_m, "the verge's width") &&
         texels(facade_length_max_m, facade_texel_m, "a building front") &&
         texels(facade_height_max_m, facade_texel_m, "a building's height") &&
         (facade_length_max_m * facade_height_max_m /
                  (facade_texel_m * facade_texel_m) <=
              8e6 ||
          Fail(error,
               "scene: a building front would need > 8 Mtexels (coarser "
               "facade_texel_m or smaller buildings)")) &&
         texels(1.3 * building_depth_m, facade_texel_m, "a side wall") &&
         texels(std::max({truck_width_m, truck_height_m, truck_length_m}),
                object_texel_m, "the lorry");
}

bool StereoPairOptions::IsValid(std::string* error) const {
  if (!(noise_sigma >= 0.0 && noise_sigma <= 50.0)) {
    return Fail(error, "noise_sigma must be in [0, 50] grey levels");
  }
  if (!(gain > 0.0 && gain <= 4.0))
    return Fail(error, "gain must be in (0, 4]");
  if (truck && !(Finite(world_T_truck.x_m) && Finite(world_T_truck.y_m) &&
                 Finite(world_T_truck.yaw_rad))) {
    return Fail(error, "world_T_truck must be finite");
  }
  return true;
}

SimOptions StereoRenderOptions::StereoDriveSimOptions() {
  SimOptions o;
  // vo.csv of a rendered drive comes from the VO on its images (pgloc vo),
  // not from the simulator's VO model.
  o.vo.enabled = false;
  o.trajectory.start_standstill_min_s = 2.0;
  o.trajectory.start_standstill_max_s = 3.0;
  o.trajectory.end_standstill_min_s = 2.0;
  o.trajectory.end_standstill_max_s = 3.0;
  o.trajectory.red_wait_min_s = 3.0;
  o.trajectory.red_wait_max_s = 8.0;
  o.trajectory.hill_amplitude_m = 0.0;
  // Short city blocks, so that a one-minute drive has a few turns.
  for (SimDrivingEnvironment* e :
       {&o.trajectory.urban, &o.trajectory.urban_canyon}) {
    e->straight_min_m = 50.0;
    e->straight_max_m = 160.0;
    e->curve_probability = 0.7;
    e->traffic_light_probability = 0.3;
  }
  return o;
}

StereoCalibration StereoRenderOptions::Calibration() const {
  StereoCalibration c;
  c.fx_px = fx_px;
  c.fy_px = fy_px;
  c.cx_px = cx_px < 0.0 ? (width_px - 1) / 2.0 : cx_px;
  c.cy_px = cy_px < 0.0 ? (height_px - 1) / 2.0 : cy_px;
  c.baseline_m = baseline_m;
  c.width_px = width_px;
  c.height_px = height_px;
  c.mount = mount;
  return c;
}

bool StereoRenderOptions::IsValid(std::string* error) const {
  if (width_px < 16 || height_px < 16 || width_px > 8192 || height_px > 8192) {
    return Fail(error, "width_px and height_px must be in [16, 8192]");
  }
  if (!(fx_px > 0.0 && fy_px > 0.0 && Finite(fx_px) && Finite(fy_px))) {
    return Fail(error, "fx_px and fy_px must be finite and > 0");
  }
  if (!Finite(cx_px) || !Finite(cy_px)) {
    return Fail(error, "cx_px and cy_px must be finite");
  }
  if (!(baseline_m > 0.0 && baseline_m <= 10.0)) {
    return Fail(error, "baseline_m must be in (0, 10]");
  }
  for (double v : {mount.x_m, mount.y_m, mount.z_m}) {
    if (!(std::abs(v) <= 100.0)) {
      return Fail(error, "mount x, y, z must be finite and within 100 m");
    }
  }
  if (!(mount.z_m > 0.0)) {
    return Fail(error, "mount.z_m must be > 0 (the camera above the road)");
  }
  for (double v : {mount.roll_rad, mount.pitch_rad, mount.yaw_rad}) {
    if (!(std::abs(v) <= kPi / 2)) {
      return Fail(error, "mount roll, pitch, yaw must be within +-pi/2 rad");
    }
  }
  if (!(frame_rate_hz > 0.0 && frame_rate_hz <= 100.0)) {
    return Fail(error, "frame_rate_hz must be in (0, 100]");
  }
  if (!(noise_sigma >= 0.0 && noise_sigma <= 50.0)) {
    return Fail(error, "noise_sigma must be in [0, 50] grey levels");
  }
  if (!(brightness_sigma >= 0.0 && brightness_sigma <= 0.2)) {
    return Fail(error, "brightness_sigma must be in [0, 0.2]");
  }
  if (png_compression < 0 || png_compression > 9) {
    return Fail(error, "png_compression must be in [0, 9]");
  }
  const int env = static_cast<int>(environment);
  if (env < 0 || env >= kNumEnvironments) return Fail(error, "bad environment");
  if (!(drive_duration_s > 0.0 && drive_duration_s <= 1800.0)) {
    return Fail(error, "drive_duration_s must be in (0, 1800]");
  }
  if (!(truck_start_fraction >= 0.0 &&
        truck_start_fraction < truck_end_fraction &&
        truck_end_fraction <= 1.0)) {
    return Fail(error, "truck fractions must satisfy 0 <= start < end <= 1");
  }
  if (!(truck_distance_m >= 2.0 && truck_distance_m <= 100.0)) {
    return Fail(error, "truck_distance_m must be in [2, 100]");
  }
  std::string why;
  if (!sim.IsValid(&why)) return Fail(error, "sim: " + why);
  if (!scene.IsValid(&why)) return Fail(error, why);
  if (!view.IsValid(&why)) return Fail(error, "view: " + why);
  return true;
}

std::vector<Pose2> StraightPath(double length_m, double step_m) {
  std::vector<Pose2> path;
  if (!(length_m > 0.0) || !(step_m > 0.0)) return path;
  const int n = static_cast<int>(std::ceil(length_m / step_m));
  for (int i = 0; i <= n; ++i) {
    path.emplace_back(std::min(length_m, i * step_m), 0.0, 0.0);
  }
  return path;
}

// ---------------------------------------------------------------------------
// Scene.

StereoScene StereoScene::Empty(const StereoSceneOptions& options,
                               uint64_t seed) {
  StereoScene scene;
  scene.options_ = options;
  Rng rng(DeriveSeed(seed, 6));
  // Options are not validated here; a failure leaves the lorry model empty.
  if (options.IsValid(nullptr)) (void)scene.BuildTruck(options, &rng);
  return scene;
}

StatusOr<StereoScene> StereoScene::AlongPath(const std::vector<Pose2>& path,
                                             const StereoSceneOptions& options,
                                             uint64_t seed) {
  std::string error;
  if (!options.IsValid(&error)) {
    return InvalidArgumentError("stereo scene option: " + error);
  }
  StereoScene scene;
  scene.options_ = options;
  double s = 0.0;
  for (const Pose2& p : path) {
    if (!Finite(p.x_m) || !Finite(p.y_m) || !Finite(p.yaw_rad)) {
      return InvalidArgumentError("stereo scene: non-finite path pose");
    }
    if (!scene.path_.empty()) {
      const double d =
          (p.Translation() - scene.path_.back().pose.Translation()).norm();
      if (d < 1e-6) continue;
      if (d >= 5.0) {
        return InvalidArgumentError(
            "stereo scene: path points must be < 5 m apart");
      }
      s += d;
    }
    scene.path_.push_back({s, p});
  }
  if (scene.path_.size() < 2) {
    return InvalidArgumentError("stereo scene: path has < 2 distinct points");
  }
  if (s > kMaxPathLengthM) {
    return InvalidArgumentError("stereo scene: path longer than 10 km");
  }
  scene.path_length_m_ = s;
  PGLOC_RETURN_IF_ERROR(scene.Build(options, seed));
  return scene;
}

Pose2 StereoScene::PathPoseAt(double s_m) const {
  if (path_.size() < 2) return Pose2(s_m, 0.0, 0.0);
  if (s_m <= path_.front().s_m) {
    const Pose2& p = path_.front().pose;
    const Eigen::Vector2d q =
        p.Translation() + (s_m - path_.front().s_m) * Dir(p.yaw_rad);
    return Pose2(q.x(), q.y(), p.yaw_rad);
  }
  if (s_m >= path_.back().s_m) {
    const Pose2& p = path_.back().pose;
    const Eigen::Vector2d q =
        p.Translation() + (s_m - path_.back().s_m) * Dir(p.yaw_rad);
    return Pose2(q.x(), q.y(), p.yaw_rad);
  }
  const auto it =
      std::upper_bound(path_.begin(), path_.end(), s_m,
                       [](double v, const PathSample& a) { return v < a.s_m; });
  const PathSample& b = *it;
  const PathSample& a = *(it - 1);
  const double f = (s_m - a.s_m) / (b.s_m - a.s_m);
  return Interpolate(a.pose, b.pose, f);
}

Pose2 StereoScene::TruckPoseAhead(double s_m, double gap_m) const {
  const Pose2 rear = PathPoseAt(s_m + gap_m);
  const Pose2 front = PathPoseAt(s_m + gap_m + options_.truck_length_m);
  const Eigen::Vector2d d = front.Translation() - rear.Translation();
  const double yaw = d.norm() > 1e-6 ? std::atan2(d.y(), d.x()) : rear.yaw_rad;
  return Pose2(rear.x_m, rear.y_m, yaw);
}

Status StereoScene::BuildTruck(const StereoSceneOptions& o, Rng* rng) {
  const double w = o.truck_width_m, h = o.truck_height_m, l = o.truck_length_m;
  const double z0 = o.truck_clearance_m, z1 = z0 + h, t = o.object_texel_m;
  const Eigen::Vector3d down(0.0, 0.0, -h);
  const int rw = TexelsFor(w, t), rh = TexelsFor(h, t), sw = TexelsFor(l, t);
  PGLOC_ASSIGN_OR_RETURN(
      int rear, truck_.AddTexture(MakeTruckRearTexture(rw, rh, t, rng)));
  PGLOC_RETURN_IF_ERROR(truck_.AddRectangle(Eigen::Vector3d(0.0, w / 2, z1),
                                            Eigen::Vector3d(0.0, -w, 0.0), down,
                                            rear));
  for (int side = 0; side < 2; ++side) {
    PGLOC_ASSIGN_OR_RETURN(
        int tex, truck_.AddTexture(MakeTruckSideTexture(sw, rh, t, rng)));
    // Seen from outside: left side from the left (texture x from the front),
    // right side from the right (from the rear).
    const Eigen::Vector3d origin = side == 0 ? Eigen::Vector3d(l, w / 2, z1)
                                             : Eigen::Vector3d(0.0, -w / 2, z1);
    const Eigen::Vector3d u = side == 0 ? Eigen::Vector3d(-l, 0.0, 0.0)
                                        : Eigen::Vector3d(l, 0.0, 0.0);
    PGLOC_RETURN_IF_ERROR(
        AddPanels(&truck_, origin, u, down, tex, sw, rh, false, 4.0));
  }
  PGLOC_ASSIGN_OR_RETURN(int roof,
                         truck_.AddTexture(MakeCarRoofTexture(
                             sw, rw, t, rng->Uniform(120.0, 200.0), rng)));
  return AddPanels(&truck_, Eigen::Vector3d(0.0, w / 2, z1),
                   Eigen::Vector3d(l, 0.0, 0.0), Eigen::Vector3d(0.0, -w, 0.0),
                   roof, sw, rw, false, 4.0);
}

Status StereoScene::Build(const StereoSceneOptions& o, uint64_t seed) {
  const RoadLayout layout = o.Layout();
  const double y_left = layout.YLeft(), y_right = layout.YRight();
  const double lw = o.lane_width_m, pw = o.parking_width_m;
  const double s_begin = -o.extend_before_m;
  const double s_end = path_length_m_ + o.extend_after_m;

  // Dense samples of the extended path, for placement and clearance checks.
  std::vector<Pose2> dense;
  for (double s = s_begin; s <= s_end + 1e-9; s += 0.5)
    dense.push_back(PathPoseAt(s));
  const PathIndex index(dense,
                        std::max(15.0, std::max(-y_right, y_left) + 5.0));
  auto yaw_change = [&](double s0, double s1) {
    return std::abs(WrapAngle(PathPoseAt(s1).yaw_rad - PathPoseAt(s0).yaw_rad));
  };

  // --- Ground: road strip and the verges beyond the sidewalks --------------
  {
    // Tile boundaries: 4 m, shorter in curves (edges within ~3 cm of the
    // arc). At each, the lateral limits of a tight turn's inner side (90 % of
    // the turn radius) keep the tiles from folding over.
    struct Boundary {
      double s;
      Pose2 pose;
      double y_min, y_max;  // m, lateral limits
    };
    std::vector<Boundary> bounds;
    auto boundary = [&](double s) {
      Boundary b{s, PathPoseAt(s), -1e9, 1e9};
      const double kappa =
          WrapAngle(PathPoseAt(s + 0.5).yaw_rad - PathPoseAt(s - 0.5).yaw_rad);
      if (kappa > 1e-6) b.y_max = 0.9 / kappa;
      if (kappa < -1e-6) b.y_min = -0.9 / -kappa;
      return b;
    };
    bounds.push_back(boundary(s_begin));
    for (double s = s_begin; s < s_end - 1e-6;) {
      double len = std::min(4.0, s_end - s);
      for (int i = 0; i < 6; ++i) {
        const double turn = yaw_change(s, s + len);
        if (turn <= 0.08 || len <= 0.4) break;
        len = std::max(0.4, len * 0.08 / turn * 0.95);
      }
      s = std::min(s_end, s + len);
      bounds.push_back(boundary(s));
    }
    // Tiles of one strip texture covering lateral offsets [y0, y1]; texture
    // column col(y), row (s - s_begin) / texel.
    auto add_strip = [&](int tex, double texel, double y0, double y1,
                         const auto& col) {
      for (size_t i = 0; i + 1 < bounds.size(); ++i) {
        const Boundary& a = bounds[i];
        const Boundary& b = bounds[i + 1];
        const double a0 = std::clamp(y0, a.y_min, a.y_max);
        const double a1 = std::clamp(y1, a.y_min, a.y_max);
        const double b0 = std::clamp(y0, b.y_min, b.y_max);
        const double b1 = std::clamp(y1, b.y_min, b.y_max);
        if (a1 - a0 < 0.05 || b1 - b0 < 0.05) continue;
        auto at = [](const Boundary& e, double y) {
          return Lift(e.pose.Translation() + y * LeftNormal(e.pose.yaw_rad),
                      0.0);
        };
        TexturedQuad q;
        q.texture = tex;
        q.corners_m = {at(a, a1), at(b, b1), at(b, b0), at(a, a0)};
        const double ra = (a.s - s_begin) / texel, rb = (b.s - s_begin) / texel;
        q.texture_px = {
            Eigen::Vector2d(col(a1), ra), Eigen::Vector2d(col(b1), rb),
            Eigen::Vector2d(col(b0), rb), Eigen::Vector2d(col(a0), ra)};
        // A tile that cannot be built (degenerate in a hairpin) is left out.
        (void)model_.AddQuad(q);
      }
    };
    Rng rng(DeriveSeed(seed, 2));
    const double t = o.road_texel_m;
    const double road_texels = (s_end - s_begin) / t * ((y_left - y_right) / t);
    const double verge_texels = 2.0 * (s_end - s_begin) / o.verge_texel_m *
                                (o.verge_width_m / o.verge_texel_m);
    if (road_texels + verge_texels > 6e8) {
      return InvalidArgumentError(
          "stereo scene: the road textures would exceed 600 Mtexels; use a "
          "shorter path or coarser road_texel_m / verge_texel_m");
    }
    PGLOC_ASSIGN_OR_RETURN(int road, model_.AddTexture(MakeRoadStrip(
                                         layout, s_end - s_begin, t, &rng)));
    add_strip(road, t, y_right, y_left,
              [&](double y) { return (y_left - y) / t; });
    if (o.verge_width_m > 0.0) {
      const double tv = o.verge_texel_m, w = o.verge_width_m;
      PGLOC_ASSIGN_OR_RETURN(int left, model_.AddTexture(MakeVergeStrip(
                                           s_end - s_begin, w, tv, &rng)));
      add_strip(left, tv, y_left, y_left + w,
                [&](double y) { return (y - y_left) / tv; });
      PGLOC_ASSIGN_OR_RETURN(int right, model_.AddTexture(MakeVergeStrip(
                                            s_end - s_begin, w, tv, &rng)));
      add_strip(right, tv, y_right - w, y_right,
                [&](double y) { return (y_right - y) / tv; });
    }
  }

  // --- Buildings -----------------------------------------------------------
  {
    std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> walls;
    auto clear_of_walls = [&](const Eigen::Vector2d& a,
                              const Eigen::Vector2d& b) {
      for (const auto& w : walls) {
        if (SegmentDistance(a, b, w.first, w.second) < 0.3) return false;
      }
      return true;
    };
    const double t = o.facade_texel_m;
    for (int side : {1, -1}) {
      Rng rng(DeriveSeed(seed, side > 0 ? 3 : 4));
      const double y_edge = side > 0 ? y_left : y_right;
      double s = s_begin + rng.Uniform(0.0, 5.0);
      while (s < s_end) {
        if (rng.Bernoulli(o.building_gap_probability)) {
          s += rng.Uniform(3.0, 15.0);
          continue;
        }
        double len = rng.Uniform(o.facade_length_min_m, o.facade_length_max_m);
        const double setback =
            rng.Uniform(o.facade_setback_min_m, o.facade_setback_max_m);
        const double height =
            rng.Uniform(o.facade_height_min_m, o.facade_height_max_m);
        const double depth = o.building_depth_m * rng.Uniform(0.7, 1.3);
        const double y = y_edge + side * setback;
        bool placed = false;
        Eigen::Vector2d a, b, out;
        for (int attempt = 0; attempt < 3 && len >= 3.0;
             ++attempt, len *= 0.5) {
          const Pose2 pa = PathPoseAt(s), pb = PathPoseAt(s + len);
          a = pa.Translation() + y * LeftNormal(pa.yaw_rad);
          b = pb.Translation() + y * LeftNormal(pb.yaw_rad);
          const double ab = (b - a).norm();
          if (ab < 3.0) continue;
          const Eigen::Vector2d dir = (b - a) / ab;
          out = side * Eigen::Vector2d(-dir.y(), dir.x());
          const double lo = y_right - 0.2, hi = y_left + 0.2;
          if (index.SegmentOutside(a, b, lo, hi) &&
              index.SegmentOutside(a, a + depth * out, lo, hi) &&
              index.SegmentOutside(b, b + depth * out, lo, hi) &&
              clear_of_walls(a, b) && clear_of_walls(a, a + depth * out) &&
              clear_of_walls(b, b + depth * out)) {
            placed = true;
            break;
          }
        }
        if (!placed) {
          s += 2.0;
          continue;
        }
        walls.emplace_back(a, b);
        walls.emplace_back(a, a + depth * out);
        walls.emplace_back(b, b + depth * out);
        const Eigen::Vector3d down(0.0, 0.0, -height);
        const double ab = (b - a).norm();
        const int fw = TexelsFor(ab, t), fh = TexelsFor(height, t);
        PGLOC_ASSIGN_OR_RETURN(
            int front, model_.AddTexture(MakeFacadeTexture(fw, fh, t, &rng)));
        // Read from the road: left-side fronts run a -> b, right-side b -> a.
        const Eigen::Vector2d o0 = side > 0 ? a : b;
        const Eigen::Vector2d o1 = side > 0 ? b : a;
        PGLOC_RETURN_IF_ERROR(AddPanels(&model_, Lift(o0, height),
                                        Lift(o1 - o0, 0.0), down, front, fw, fh,
                                        false, 4.0));
        for (const Eigen::Vector2d& corner : {a, b}) {
          const int dw = TexelsFor(depth, t);
          PGLOC_ASSIGN_OR_RETURN(
              int wall,
              model_.AddTexture(MakeSideWallTexture(dw, fh, t, &rng)));
          PGLOC_RETURN_IF_ERROR(AddPanels(&model_, Lift(corner, height),
                                          Lift(depth * out, 0.0), down, wall,
                                          dw, fh, false, 4.0));
        }
        s += len + rng.Uniform(0.0, 1.5);
      }
    }
  }

  // --- Parked cars ---------------------------------------------------------
  {
    const double t = o.object_texel_m;
    for (int side : {1, -1}) {
      Rng rng(DeriveSeed(seed, side > 0 ? 5 : 7));
      const double y_c = side > 0 ? 1.5 * lw + pw / 2 : -0.5 * lw - pw / 2;
      for (double s = s_begin + rng.Uniform(0.0, 6.0); s < s_end; s += 6.0) {
        if (!rng.Bernoulli(o.parked_car_probability)) continue;
        const double len = rng.Uniform(3.8, 4.8);
        const double wid = std::min(rng.Uniform(1.65, 1.85), pw - 0.2);
        const double hgt = rng.Uniform(1.35, 1.6);
        const double sc = s + 3.0 + rng.Uniform(-0.4, 0.4);
        const double jitter = rng.Uniform(-0.03, 0.03);
        const double body = rng.Uniform(25.0, 230.0);
        if (wid < 1.0 || yaw_change(sc - 5.0, sc + 5.0) > 0.03) continue;
        const Pose2 p = PathPoseAt(sc);
        const Eigen::Vector2d c = p.Translation() + y_c * LeftNormal(p.yaw_rad);
        const double heading = p.yaw_rad + (side > 0 ? kPi : 0.0) + jitter;
        const Pose2 car(c.x(), c.y(), heading);
        bool clear = true;
        for (double fx : {-0.5, 0.5}) {
          for (double fy : {-0.5, 0.5}) {
            const Eigen::Vector2d q = car * Eigen::Vector2d(fx * len, fy * wid);
            if (!index.Outside(q, -0.5 * lw + 0.05, 1.5 * lw - 0.05))
              clear = false;
          }
        }
        if (!clear) continue;
        const Eigen::Isometry3d w_T_c = Iso(car);
        auto W = [&](double x, double yy, double z) {
          return Eigen::Vector3d(w_T_c * Eigen::Vector3d(x, yy, z));
        };
        auto V = [&](double x, double yy, double z) {
          return Eigen::Vector3d(w_T_c.linear() * Eigen::Vector3d(x, yy, z));
        };
        const int lp = TexelsFor(len, t), wp = TexelsFor(wid, t),
                  hp = TexelsFor(hgt, t);
        StatusOr<int> side_l =
            model_.AddTexture(MakeCarSideTexture(lp, hp, t, body, &rng));
        StatusOr<int> side_r =
            model_.AddTexture(MakeCarSideTexture(lp, hp, t, body, &rng));
        StatusOr<int> rear =
            model_.AddTexture(MakeCarEndTexture(wp, hp, t, body, true, &rng));
        StatusOr<int> front =
            model_.AddTexture(MakeCarEndTexture(wp, hp, t, body, false, &rng));
        StatusOr<int> roof =
            model_.AddTexture(MakeCarRoofTexture(lp, wp, t, body, &rng));
        for (const auto* r : {&side_l, &side_r, &rear, &front, &roof}) {
          if (!r->ok()) return r->status();
        }
        const double hl = len / 2, hw = wid / 2;
        const Eigen::Vector3d down = V(0.0, 0.0, -hgt);
        PGLOC_RETURN_IF_ERROR(model_.AddRectangle(
            W(-hl, hw, hgt), V(0.0, -wid, 0.0), down, *rear));
        PGLOC_RETURN_IF_ERROR(model_.AddRectangle(
            W(hl, -hw, hgt), V(0.0, wid, 0.0), down, *front));
        PGLOC_RETURN_IF_ERROR(AddPanels(&model_, W(hl, hw, hgt),
                                        V(-len, 0.0, 0.0), down, *side_l, lp,
                                        hp, false, 4.0));
        // Right side seen from the right: mirrored so its front is forward.
        PGLOC_RETURN_IF_ERROR(AddPanels(&model_, W(-hl, -hw, hgt),
                                        V(len, 0.0, 0.0), down, *side_r, lp, hp,
                                        true, 4.0));
        PGLOC_RETURN_IF_ERROR(model_.AddRectangle(
            W(-hl, hw, hgt), V(len, 0.0, 0.0), V(0.0, -wid, 0.0), *roof));
      }
    }
  }

  // --- Poles and signs -----------------------------------------------------
  if (o.pole_spacing_m > 0.0) {
    for (int side : {1, -1}) {
      Rng rng(DeriveSeed(seed, side > 0 ? 8 : 9));
      const double y_p = side > 0 ? 1.5 * lw + pw + 0.5 : -0.5 * lw - pw - 0.5;
      for (double s = s_begin + rng.Uniform(0.0, o.pole_spacing_m); s < s_end;
           s += o.pole_spacing_m * rng.Uniform(0.5, 1.5)) {
        const double h = rng.Uniform(2.8, 4.2);
        const bool sign = rng.Bernoulli(0.75);
        const Pose2 p = PathPoseAt(s);
        const Eigen::Vector2d n = LeftNormal(p.yaw_rad), d = Dir(p.yaw_rad);
        const Eigen::Vector2d base = p.Translation() + y_p * n;
        const cv::Mat pole_tex = MakePoleTexture(8, 128, &rng);
        const cv::Mat sign_tex = MakeSignTexture(64, &rng);
        if (!index.Outside(base, -0.5 * lw - pw, 1.5 * lw + pw)) continue;
        PGLOC_ASSIGN_OR_RETURN(int pt, model_.AddTexture(pole_tex));
        const Eigen::Vector3d down(0.0, 0.0, -h);
        PGLOC_RETURN_IF_ERROR(model_.AddRectangle(
            Lift(base - 0.06 * n, h), Lift(0.12 * n, 0.0), down, pt));
        PGLOC_RETURN_IF_ERROR(model_.AddRectangle(
            Lift(base - 0.06 * d, h), Lift(0.12 * d, 0.0), down, pt));
        if (sign) {
          PGLOC_ASSIGN_OR_RETURN(int st, model_.AddTexture(sign_tex));
          // Facing the oncoming vehicle (normal -d), read the right way round.
          const Eigen::Vector2d c = base - 0.07 * d;
          PGLOC_RETURN_IF_ERROR(model_.AddRectangle(
              Lift(c + 0.3 * n, h + 0.25), Lift(-0.6 * n, 0.0),
              Eigen::Vector3d(0.0, 0.0, -0.6), st));
        }
      }
    }
  }

  Rng truck_rng(DeriveSeed(seed, 6));
  return BuildTruck(o, &truck_rng);
}

StatusOr<cv::Mat> StereoScene::Render(const Eigen::Isometry3d& world_T_camera,
                                      const StereoCalibration& calib,
                                      const Pose2* world_T_truck,
                                      double* truck_fraction,
                                      RenderWork* work) const {
  std::vector<PlacedModel> models;
  models.push_back({&model_, Eigen::Isometry3d::Identity(), 0});
  if (world_T_truck != nullptr) {
    models.push_back({&truck_, Iso(*world_T_truck), kTruckLabel});
  }
  cv::Mat labels;
  PGLOC_ASSIGN_OR_RETURN(
      cv::Mat img,
      RenderView(models, world_T_camera, calib, view_,
                 truck_fraction != nullptr ? &labels : nullptr, work));
  if (truck_fraction != nullptr) {
    *truck_fraction = static_cast<double>(cv::countNonZero(labels)) /
                      static_cast<double>(labels.total());
  }
  return img;
}

StatusOr<StereoPair> StereoScene::RenderPair(
    const Pose2& world_T_vehicle, const StereoCalibration& calib,
    const StereoPairOptions& options) const {
  std::string error;
  if (!options.IsValid(&error)) {
    return InvalidArgumentError("stereo pair option: " + error);
  }
  if (!(calib.baseline_m > 0.0) || !Finite(calib.baseline_m)) {
    return InvalidArgumentError("stereo pair: baseline_m must be > 0");
  }
  if (!Finite(world_T_vehicle.x_m) || !Finite(world_T_vehicle.y_m) ||
      !Finite(world_T_vehicle.yaw_rad)) {
    return InvalidArgumentError("stereo pair: non-finite vehicle pose");
  }
  const Eigen::Isometry3d world_T_left =
      Iso(world_T_vehicle) * VehicleTCamera(calib.mount);
  const Eigen::Isometry3d world_T_right =
      world_T_left * Eigen::Translation3d(calib.baseline_m, 0.0, 0.0);
  const Pose2* truck = options.truck ? &options.world_T_truck : nullptr;
  StereoPair pair;
  RenderWork left_work, right_work;
  PGLOC_ASSIGN_OR_RETURN(
      cv::Mat left,
      Render(world_T_left, calib, truck, &pair.truck_fraction, &left_work));
  PGLOC_ASSIGN_OR_RETURN(
      cv::Mat right, Render(world_T_right, calib, truck, nullptr, &right_work));
  pair.work = left_work;
  pair.work.Add(right_work);
  pair.left = left;
  pair.right = right;
  Rng left_rng(DeriveSeed(options.noise_seed, 0));
  Rng right_rng(DeriveSeed(options.noise_seed, 1));
  ApplyGainAndNoise(options.gain, options.noise_sigma, &left_rng, &pair.left);
  ApplyGainAndNoise(options.gain, options.noise_sigma, &right_rng, &pair.right);
  return pair;
}

// ---------------------------------------------------------------------------
// Rendered drive.

StatusOr<std::vector<RenderedFrameTruth>> WriteRenderedDrive(
    const StereoRenderOptions& options, uint64_t seed,
    const std::string& out_dir) {
  std::string error;
  if (!options.IsValid(&error)) {
    return InvalidArgumentError("stereo render option: " + error);
  }
  if (out_dir.empty()) return InvalidArgumentError("empty output folder");
  DriveProfile profile;
  profile.name = options.drive_name;
  profile.environment =
      std::string(EnvironmentName(options.environment)) + ", rendered stereo";
  DriveLeg leg;
  leg.environment = options.environment;
  leg.duration_s = options.drive_duration_s;
  leg.underpasses = 0;
  profile.legs = {leg};
  if (!profile.IsValid(&error)) return InvalidArgumentError(error);

  PGLOC_ASSIGN_OR_RETURN(SimulatedDrive sim,
                         SimulateDriveWithTruth(profile, options.sim, seed));
  // The simulator's exact path (same seed stream and origin as inside
  // SimulateDriveWithTruth), checked against its truth at every CAN sample.
  const UtmProjector projector(
      StandardZone(profile.start_lat_deg, profile.start_lon_deg));
  Eigen::Vector2d origin;
  // SimulateDriveWithTruth projected the same start point.
  if (!projector.Forward(profile.start_lat_deg, profile.start_lon_deg,
                         &origin)) {
    return InvalidArgumentError(profile.name + ": start point not projectable");
  }
  Rng path_rng(DeriveSeed(seed, 1));
  PGLOC_ASSIGN_OR_RETURN(
      Trajectory traj_or,
      GenerateTrajectory(profile, options.sim.trajectory, origin.x(),
                         origin.y(), profile.start_alt_m,
                         options.sim.start_time_s, &path_rng));
  const Trajectory& traj = traj_or;
  for (const TrueState& truth : sim.can_truth) {
    const TrueState st = traj.At(truth.t_s);
    if (std::abs(st.x_m - truth.x_m) > 1e-6 ||
        std::abs(st.y_m - truth.y_m) > 1e-6 ||
        std::abs(WrapAngle(st.yaw_rad - truth.yaw_rad)) > 1e-9) {
      return Status(StatusCode::kInternal,
                    "stereo renderer: the regenerated path differs from the "
                    "simulator's truth (sim/simulator.cc changed how it "
                    "builds the path?)");
    }
  }

  // Scene along the path, in local metres (UTM minus the start).
  std::vector<Pose2> path;
  double last_s = -1.0;
  for (double t = traj.start_time_s();; t += 0.02) {
    const bool end = t >= traj.end_time_s();
    const TrueState st = traj.At(std::min(t, traj.end_time_s()));
    if (path.empty() || st.distance_m - last_s >= 0.25 || end) {
      path.emplace_back(st.x_m - origin.x(), st.y_m - origin.y(), st.yaw_rad);
      last_s = st.distance_m;
    }
    if (end) break;
  }
  PGLOC_ASSIGN_OR_RETURN(
      StereoScene scene_or,
      StereoScene::AlongPath(path, options.scene, DeriveSeed(seed, 7001)));
  StereoScene& scene = scene_or;
  scene.view_options() = options.view;
  const StereoCalibration calib = options.Calibration();

  // Output goes to a temporary folder first.
  PGLOC_RETURN_IF_ERROR(MakeDirectories(out_dir));
  namespace fs = std::filesystem;
  const std::string pid = std::to_string(::getpid());
  const std::string tmp = out_dir + "/.stereo.tmp." + pid;
  std::error_code ec;
  fs::remove_all(tmp, ec);
  PGLOC_RETURN_IF_ERROR(MakeDirectories(tmp + "/left"));
  PGLOC_RETURN_IF_ERROR(MakeDirectories(tmp + "/right"));
  auto fail = [&](Status st) {
    std::error_code ignored;
    fs::remove_all(tmp, ignored);
    return st;
  };

  const Drive& drive = sim.drive;
  const double t_first = drive.can.front().t_s, t_last = drive.can.back().t_s;
  const double span = t_last - t_first;
  const size_t frames =
      static_cast<size_t>(std::floor(span * options.frame_rate_hz + 1e-9)) + 1;
  const double truck_t0 = t_first + options.truck_start_fraction * span;
  const double truck_t1 = t_first + options.truck_end_fraction * span;
  const uint64_t noise_seed = DeriveSeed(seed, 7002);
  Rng brightness(DeriveSeed(seed, 7003));
  const std::vector<int> png_params = {cv::IMWRITE_PNG_COMPRESSION,
                                       options.png_compression};

  std::vector<RenderedFrameTruth> truths;
  truths.reserve(frames);
  std::string times = "frame,t\n";
  std::string truth_csv =
      "# SIMULATED ground truth of the rendered frames: vehicle reference "
      "point in UTM zone " +
      drive.utm_zone.value_or(sim.zone.ToString()) +
      " (m), heading counter-clockwise from grid east (rad), speed (m/s), "
      "truck = lorry ahead in its window, truck_fraction = share of the left "
      "image on it\n"
      "frame,t,x,y,yaw,speed,truck,truck_fraction\n";
  std::vector<uchar> png;
  for (size_t k = 0; k < frames; ++k) {
    const double t =
        std::round((t_first + static_cast<double>(k) / options.frame_rate_hz) *
                   1e6) /
        1e6;
    const TrueState st = traj.At(t);
    const double g = brightness.Gaussian(options.brightness_sigma);
    const double lim = 3.0 * options.brightness_sigma;
    StereoPairOptions po;
    po.noise_sigma = options.noise_sigma;
    po.gain = 1.0 + std::min(lim, std::max(-lim, g));
    po.noise_seed = DeriveSeed(noise_seed, k);
    po.truck = options.truck && t >= truck_t0 && t <= truck_t1;
    if (po.truck) {
      po.world_T_truck =
          scene.TruckPoseAhead(st.distance_m, options.truck_distance_m);
    }
    const Pose2 local(st.x_m - origin.x(), st.y_m - origin.y(), st.yaw_rad);
    StatusOr<StereoPair> pair = scene.RenderPair(local, calib, po);
    if (!pair.ok()) return fail(pair.status());
    RenderedFrameTruth truth;
    truth.frame = Stem(k);
    truth.t_s = t;
    truth.world_T_vehicle = Pose2(st.x_m, st.y_m, st.yaw_rad);
    truth.speed_mps = st.speed_mps;
    truth.truck_active = po.truck;
    truth.truck_fraction = pair->truck_fraction;
    for (int cam = 0; cam < 2; ++cam) {
      const cv::Mat& img = cam == 0 ? pair->left : pair->right;
      png.clear();
      if (!cv::imencode(".png", img, png, png_params)) {
        return fail(IoError("cannot encode frame " + truth.frame + " as PNG"));
      }
      const std::string path =
          tmp + (cam == 0 ? "/left/" : "/right/") + truth.frame + ".png";
      Status w = WriteBytes(path, png.data(), png.size());
      if (!w.ok()) return fail(w);
    }
    times += truth.frame + "," + FormatFixed(t, 6) + "\n";
    truth_csv +=
        truth.frame + "," + FormatFixed(t, 6) + "," + FormatFixed(st.x_m, 6) +
        "," + FormatFixed(st.y_m, 6) + "," + FormatFixed(st.yaw_rad, 9) + "," +
        FormatFixed(st.speed_mps, 6) + "," + (truth.truck_active ? "1" : "0") +
        "," + FormatFixed(truth.truck_fraction, 6) + "\n";
    truths.push_back(truth);
  }
  for (const auto& [name, text] :
       {std::pair<const char*, const std::string&>{"/times.csv", times},
        {"/truth.csv", truth_csv}}) {
    Status w = WriteText(tmp + name, text);
    if (!w.ok()) return fail(w);
  }
  {
    Status w = WriteStereoCalibYaml(tmp + "/calib.yaml", calib);
    if (!w.ok()) return fail(w);
  }

  // The drive itself, then stereo/ swapped into place.
  Drive out = drive;
  char note[256];
  std::snprintf(note, sizeof(note),
                "stereo/ rendered by the pgloc stereo renderer: %zu frames at "
                "%g Hz, %dx%d px, lorry ahead from %.1f s to %.1f s",
                frames, options.frame_rate_hz, calib.width_px, calib.height_px,
                options.truck ? truck_t0 : 0.0, options.truck ? truck_t1 : 0.0);
  out.notes.push_back(note);
  PglocDatasetInfo info;
  info.environment = profile.environment + " (simulated)";
  info.clock = "seconds since the start of the log (all files)";
  info.licence = "generated by pgloc sim; no third-party data";
  const std::string header =
      "SIMULATED by pgloc sim (deterministic), not a real recording.\n"
      "rendered stereo drive " +
      profile.name + ", seed " + std::to_string(seed) + ".";
  {
    Status w = WritePglocDrive(out, out_dir, header, info);
    if (!w.ok()) return fail(w);
  }
  const std::string final_dir = out_dir + "/stereo";
  const std::string old_dir = out_dir + "/.stereo.old." + pid;
  fs::remove_all(old_dir, ec);
  const bool had_old = fs::exists(final_dir, ec);
  if (had_old) {
    fs::rename(final_dir, old_dir, ec);
    if (ec)
      return fail(
          IoError("cannot move " + final_dir + " aside: " + ec.message()));
  }
  fs::rename(tmp, final_dir, ec);
  if (ec) {
    const std::string why = ec.message();
    if (had_old) fs::rename(old_dir, final_dir, ec);
    return fail(
        IoError("cannot rename " + tmp + " to " + final_dir + ": " + why));
  }
  if (had_old) fs::remove_all(old_dir, ec);
  return truths;
}

}  // namespace pgloc
