#include "io/stereo/stereo_reader.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string_view>
#include <system_error>
#include <utility>

#include "io/text/atomic_file.h"
#include "io/text/csv_table.h"
#include "io/text/format_util.h"
#include "io/text/yaml_lite.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

// Empty if `frame` can name an image file in left/ and right/, else why not.
std::string FrameNameProblem(std::string_view frame) {
  if (frame.empty()) return "frame name is empty";
  if (frame == "." || frame == "..") {
    return "frame name " + QuoteForMessage(frame) + " is not a file stem";
  }
  for (char ch : frame) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (ch == '/' || ch == '\\' || c < 0x20 || c == 0x7f) {
      return "frame name " + QuoteForMessage(frame) +
             " has a path separator or control character";
    }
  }
  return "";
}

// Why a calibration cannot be used: the calib.yaml key and the reason.
struct CalibProblem {
  std::string key;
  std::string reason;
};

std::optional<CalibProblem> CheckCalibration(const StereoCalibration& c) {
  const std::pair<const char*, double> finite[] = {{"fx", c.fx_px},
                                                   {"fy", c.fy_px},
                                                   {"cx", c.cx_px},
                                                   {"cy", c.cy_px},
                                                   {"baseline", c.baseline_m},
                                                   {"x", c.mount.x_m},
                                                   {"y", c.mount.y_m},
                                                   {"z", c.mount.z_m},
                                                   {"roll", c.mount.roll_rad},
                                                   {"pitch", c.mount.pitch_rad},
                                                   {"yaw", c.mount.yaw_rad}};
  for (const auto& [key, v] : finite) {
    if (!std::isfinite(v)) {
      return CalibProblem{key, "not a finite number: " + FormatShortest(v)};
    }
  }
  if (!(c.fx_px > 0.0)) {
    return CalibProblem{"fx", "must be > 0, got " + FormatShortest(c.fx_px)};
  }
  if (!(c.fy_px > 0.0)) {
    return CalibProblem{"fy", "must be > 0, got " + FormatShortest(c.fy_px)};
  }
  if (!(c.baseline_m > 0.0)) {
    return CalibProblem{"baseline", "must be > 0 (right camera at +x), got " +
                                        FormatShortest(c.baseline_m)};
  }
  if (c.width_px < 0) {
    return CalibProblem{"width",
                        "must be > 0, got " + std::to_string(c.width_px)};
  }
  if (c.height_px < 0) {
    return CalibProblem{"height",
                        "must be > 0, got " + std::to_string(c.height_px)};
  }
  return std::nullopt;
}

constexpr double kMaxOrthonormalityError = 1e-6;
// OpenCV gives T in the unit of the calibration board's squares; a stereo
// rig is at most a few metres wide, so a longer T is millimetres or the like.
constexpr double kMaxBaselineM = 10.0;

// The rotation part of a rig transform: orthonormal and proper within
// kMaxOrthonormalityError, returned as the nearest rotation (U V^T of the
// SVD) so that right_T_left is an exact isometry.
StatusOr<Eigen::Matrix3d> CheckedRotation(const YamlLite& yaml,
                                          const std::string& key,
                                          const Eigen::Matrix3d& r) {
  const double error =
      (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(error <= kMaxOrthonormalityError) || r.determinant() < 0.0) {
    return yaml.ErrorAt(key,
                        "rotation is not orthonormal and proper (max |R^T R "
                        "- I| = " +
                            FormatShortest(error) +
                            ", det = " + FormatShortest(r.determinant()) + ")");
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return Eigen::Matrix3d(svd.matrixU() * svd.matrixV().transpose());
}

// One Kalibr camera block ("cam0" / "cam1").
StatusOr<RawCamera> ReadKalibrCamera(const YamlLite& yaml,
                                     const std::string& cam) {
  if (!yaml.Has(cam)) {
    return yaml.ErrorAt(cam,
                        "required camera block not found (Kalibr "
                        "camchain: cam0 is the left camera, cam1 the "
                        "right)");
  }
  RawCamera c;
  PGLOC_ASSIGN_OR_RETURN(std::string model, yaml.String(cam + ".camera_model"));
  if (model != "pinhole") {
    return yaml.ErrorAt(
        cam + ".camera_model",
        "only 'pinhole' is supported, got " + QuoteForMessage(model));
  }
  PGLOC_ASSIGN_OR_RETURN(std::vector<double> k,
                         yaml.DoubleList(cam + ".intrinsics", 4));
  if (!(k[0] > 0.0) || !(k[1] > 0.0)) {
    return yaml.ErrorAt(cam + ".intrinsics", "fu and fv must be > 0, got " +
                                                 FormatShortest(k[0]) + ", " +
                                                 FormatShortest(k[1]));
  }
  c.K << k[0], 0.0, k[2],  //
      0.0, k[1], k[3],     //
      0.0, 0.0, 1.0;
  PGLOC_ASSIGN_OR_RETURN(std::string dmodel,
                         yaml.String(cam + ".distortion_model"));
  const std::string dkey = cam + ".distortion_coeffs";
  if (dmodel == "radtan" || dmodel == "radial-tangential") {
    PGLOC_ASSIGN_OR_RETURN(std::vector<double> d, yaml.DoubleList(dkey, 4));
    c.distortion = d;
  } else if (dmodel == "none") {
    if (yaml.Has(dkey)) {
      PGLOC_ASSIGN_OR_RETURN(std::vector<double> d, yaml.DoubleList(dkey, 0));
      for (double v : d) {
        if (v != 0.0) {
          return yaml.ErrorAt(dkey,
                              "distortion_model none with a non-zero "
                              "coefficient " +
                                  FormatShortest(v));
        }
      }
    }
  } else {
    return yaml.ErrorAt(cam + ".distortion_model",
                        "only 'radtan' (radial-tangential) and 'none' are "
                        "supported, got " +
                            QuoteForMessage(dmodel));
  }
  PGLOC_ASSIGN_OR_RETURN(std::vector<int> res,
                         yaml.IntList(cam + ".resolution", 2));
  if (res[0] <= 0 || res[1] <= 0) {
    return yaml.ErrorAt(cam + ".resolution", "width and height must be > 0");
  }
  c.width_px = res[0];
  c.height_px = res[1];
  return c;
}

// An OpenCV camera matrix: 3x3, fx, fy > 0, last row 0 0 1.
StatusOr<Eigen::Matrix3d> ReadOpenCvK(const YamlLite& yaml,
                                      const std::string& key) {
  PGLOC_ASSIGN_OR_RETURN(YamlMatrix m, yaml.Matrix(key, 3, 3));
  Eigen::Matrix3d k;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) k(r, c) = m.at(r, c);
  }
  if (k(1, 0) != 0.0 || k(2, 0) != 0.0 || k(2, 1) != 0.0 || k(2, 2) != 1.0) {
    return yaml.ErrorAt(key,
                        "not a camera matrix (row 2 must start with 0, "
                        "row 3 must be 0 0 1)");
  }
  if (!(k(0, 0) > 0.0) || !(k(1, 1) > 0.0)) {
    return yaml.ErrorAt(key, "fx and fy must be > 0, got " +
                                 FormatShortest(k(0, 0)) + ", " +
                                 FormatShortest(k(1, 1)));
  }
  return k;
}

// An OpenCV distortion vector: 1xN or Nx1, N = 4, 5, 8, 12 or 14.
StatusOr<std::vector<double>> ReadOpenCvD(const YamlLite& yaml,
                                          const std::string& key) {
  PGLOC_ASSIGN_OR_RETURN(YamlMatrix m, yaml.Matrix(key));
  const size_t n = m.data.size();
  if ((m.rows != 1 && m.cols != 1) ||
      (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)) {
    return yaml.ErrorAt(key,
                        "expected 1xN or Nx1 with N = 4, 5, 8, 12 or 14 "
                        "(OpenCV's k1, k2, p1, p2[, k3, ...]), got " +
                            std::to_string(m.rows) + "x" +
                            std::to_string(m.cols));
  }
  return m.data;
}

// PNG size from its IHDR chunk (the first 24 bytes).
Status PngSize(const std::string& path, int* width, int* height) {
  std::ifstream in(path, std::ios::binary);
  unsigned char b[24] = {};
  in.read(reinterpret_cast<char*>(b), sizeof(b));
  const unsigned char kSignature[8] = {0x89, 'P',  'N',  'G',
                                       '\r', '\n', 0x1a, '\n'};
  if (!in || std::equal(kSignature, kSignature + 8, b) == false ||
      std::string_view(reinterpret_cast<const char*>(b + 12), 4) != "IHDR") {
    return DataError(path +
                     ": not a PNG image (its size is needed for the raw "
                     "calibration; or give image_width and image_height)");
  }
  auto be32 = [&b](int at) {
    return (uint32_t{b[at]} << 24) | (uint32_t{b[at + 1]} << 16) |
           (uint32_t{b[at + 2]} << 8) | uint32_t{b[at + 3]};
  };
  const uint32_t w = be32(16);
  const uint32_t h = be32(20);
  if (w == 0 || h == 0 || w > 1000000 || h > 1000000) {
    return DataError(path + ": PNG size " + std::to_string(w) + "x" +
                     std::to_string(h) + " is not usable");
  }
  *width = static_cast<int>(w);
  *height = static_cast<int>(h);
  return Status::Ok();
}

Status ReadTimes(const std::string& stereo_dir, StereoSequence* seq) {
  const std::string path = JoinPath(stereo_dir, "times.csv");
  PGLOC_ASSIGN_OR_RETURN(CsvReader csv, CsvReader::Open(path));
  PGLOC_ASSIGN_OR_RETURN(int frame_col, csv.RequireColumn("frame"));
  PGLOC_ASSIGN_OR_RETURN(int t_col, csv.RequireColumn("t"));

  std::map<std::string, int, std::less<>> frame_lines;
  int previous_line = 0;
  Status status;
  while (csv.Next(&status)) {
    const std::string_view frame = csv.Field(frame_col);
    const std::string problem = FrameNameProblem(frame);
    if (!problem.empty()) return csv.ErrorAt(frame_col, problem);
    const auto seen = frame_lines.find(frame);
    if (seen != frame_lines.end()) {
      return csv.ErrorAt(frame_col, "duplicated frame " +
                                        QuoteForMessage(frame) +
                                        " (also at line " +
                                        std::to_string(seen->second) + ")");
    }
    PGLOC_ASSIGN_OR_RETURN(double t, csv.Double(t_col));
    if (!seq->frames.empty() && !(t > seq->frames.back().t_s)) {
      return csv.ErrorAt(
          t_col,
          "time not strictly increasing: " + QuoteForMessage(csv.Field(t_col)) +
              " is not after " + FormatShortest(seq->frames.back().t_s) +
              " at line " + std::to_string(previous_line));
    }
    StereoFrame f;
    f.frame = std::string(frame);
    f.t_s = t;
    f.left_path = JoinPath(stereo_dir, "left/" + f.frame + ".png");
    f.right_path = JoinPath(stereo_dir, "right/" + f.frame + ".png");
    if (!IsRegularFile(f.left_path)) {
      return csv.ErrorAt(
          frame_col,
          "left image not found: " +
              JoinPath(stereo_dir, "left/" + NameForMessage(f.frame) + ".png"));
    }
    if (!IsRegularFile(f.right_path)) {
      return csv.ErrorAt(
          frame_col, "right image not found: " +
                         JoinPath(stereo_dir,
                                  "right/" + NameForMessage(f.frame) + ".png"));
    }
    frame_lines.emplace(f.frame, csv.line());
    previous_line = csv.line();
    seq->frames.push_back(std::move(f));
  }
  PGLOC_RETURN_IF_ERROR(status);
  if (seq->frames.empty()) {
    return DataError(FormatLocation(path, 0, "",
                                    "file has no frames (header at line " +
                                        std::to_string(csv.header_line()) +
                                        " only)"));
  }
  return Status::Ok();
}

}  // namespace

CameraMount MountFromVehicleTCamera(const Eigen::Isometry3d& vehicle_T_camera) {
  // VehicleTCamera: R = Rz(yaw) * Ry(pitch) * Rx(roll) * forward, so the
  // Z-Y-X Euler angles are those of R * forward^T.
  const Eigen::Matrix3d forward = VehicleTCamera(CameraMount()).linear();
  const Eigen::Matrix3d m = vehicle_T_camera.linear() * forward.transpose();
  CameraMount mount;
  mount.x_m = vehicle_T_camera.translation().x();
  mount.y_m = vehicle_T_camera.translation().y();
  mount.z_m = vehicle_T_camera.translation().z();
  const double cos_pitch = std::hypot(m(2, 1), m(2, 2));
  mount.pitch_rad = std::atan2(-m(2, 0), cos_pitch);
  if (cos_pitch > 1e-9) {
    mount.roll_rad = std::atan2(m(2, 1), m(2, 2));
    mount.yaw_rad = std::atan2(m(1, 0), m(0, 0));
  } else {  // gimbal lock: only yaw - roll (or yaw + roll) is defined
    mount.roll_rad = 0.0;
    mount.yaw_rad = std::atan2(-m(0, 1), m(1, 1));
  }
  return mount;
}

namespace {

// pgloc's calib.yaml, already parsed.
StatusOr<StereoCalibration> PglocCalibration(const YamlLite& yaml) {
  StereoCalibration c;
  const std::pair<const char*, double*> keys[] = {{"fx", &c.fx_px},
                                                  {"fy", &c.fy_px},
                                                  {"cx", &c.cx_px},
                                                  {"cy", &c.cy_px},
                                                  {"baseline", &c.baseline_m},
                                                  {"x", &c.mount.x_m},
                                                  {"y", &c.mount.y_m},
                                                  {"z", &c.mount.z_m},
                                                  {"roll", &c.mount.roll_rad},
                                                  {"pitch", &c.mount.pitch_rad},
                                                  {"yaw", &c.mount.yaw_rad}};
  for (const auto& [key, out] : keys) {
    PGLOC_ASSIGN_OR_RETURN(double v, yaml.Double(key));
    *out = v;
  }
  for (const auto& [key, out] :
       {std::pair<const char*, int*>{"width", &c.width_px},
        std::pair<const char*, int*>{"height", &c.height_px}}) {
    if (!yaml.Has(key)) continue;
    PGLOC_ASSIGN_OR_RETURN(int v, yaml.Int(key));
    if (v <= 0) {
      return yaml.ErrorAt(key, "must be > 0, got " + std::to_string(v));
    }
    *out = v;
  }
  if (const std::optional<CalibProblem> p = CheckCalibration(c)) {
    return yaml.ErrorAt(p->key, p->reason);
  }
  return c;
}

// An OpenCV calib.yaml is told from pgloc's by its camera matrices.
bool IsOpenCvCalibration(const YamlLite& yaml) {
  return yaml.Has("K1") || yaml.Has("M1");
}

// OpenCV's stereo calibration, already parsed.
StatusOr<RawStereoRig> OpenCvRig(const YamlLite& yaml) {
  const bool k_names = yaml.Has("K1");
  const std::string k1 = k_names ? "K1" : "M1";
  const std::string k2 = k_names ? "K2" : "M2";
  RawStereoRig rig;
  PGLOC_ASSIGN_OR_RETURN(rig.left.K, ReadOpenCvK(yaml, k1));
  PGLOC_ASSIGN_OR_RETURN(rig.right.K, ReadOpenCvK(yaml, k2));
  PGLOC_ASSIGN_OR_RETURN(rig.left.distortion, ReadOpenCvD(yaml, "D1"));
  PGLOC_ASSIGN_OR_RETURN(rig.right.distortion, ReadOpenCvD(yaml, "D2"));

  PGLOC_ASSIGN_OR_RETURN(YamlMatrix r, yaml.Matrix("R", 3, 3));
  Eigen::Matrix3d rot;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) rot(i, j) = r.at(i, j);
  }
  PGLOC_ASSIGN_OR_RETURN(Eigen::Matrix3d checked,
                         CheckedRotation(yaml, "R", rot));
  PGLOC_ASSIGN_OR_RETURN(YamlMatrix t, yaml.Matrix("T"));
  if (t.data.size() != 3 || (t.rows != 1 && t.cols != 1)) {
    return yaml.ErrorAt("T", "expected 3x1 or 1x3, got " +
                                 std::to_string(t.rows) + "x" +
                                 std::to_string(t.cols));
  }
  const Eigen::Vector3d tv(t.data[0], t.data[1], t.data[2]);
  if (!(tv.norm() <= kMaxBaselineM)) {
    return yaml.ErrorAt("T", "the cameras are " + FormatShortest(tv.norm()) +
                                 " apart: pgloc wants T in metres (OpenCV "
                                 "gives it in the unit of the board's "
                                 "squares; divide by 1000 for mm)");
  }
  rig.right_T_left.linear() = checked;
  rig.right_T_left.translation() = tv;

  // Image size: image_width / image_height, or imageSize / image_size.
  int w = 0;
  int h = 0;
  if (yaml.Has("image_width") || yaml.Has("image_height")) {
    PGLOC_ASSIGN_OR_RETURN(w, yaml.Int("image_width"));
    PGLOC_ASSIGN_OR_RETURN(h, yaml.Int("image_height"));
    if (w <= 0 || h <= 0) {
      return yaml.ErrorAt(w <= 0 ? "image_width" : "image_height",
                          "must be > 0, got " + std::to_string(w <= 0 ? w : h));
    }
  } else {
    for (const char* key : {"imageSize", "image_size"}) {
      if (!yaml.Has(key)) continue;
      PGLOC_ASSIGN_OR_RETURN(std::vector<int> size, yaml.IntList(key, 2));
      if (size[0] <= 0 || size[1] <= 0) {
        return yaml.ErrorAt(key, "width and height must be > 0");
      }
      w = size[0];
      h = size[1];
      break;
    }
  }
  rig.left.width_px = rig.right.width_px = w;
  rig.left.height_px = rig.right.height_px = h;
  return rig;
}

}  // namespace

StatusOr<StereoCalibration> ReadStereoCalibYaml(const std::string& path) {
  PGLOC_ASSIGN_OR_RETURN(YamlLite yaml, YamlLite::ReadFile(path));
  return PglocCalibration(yaml);
}

StatusOr<RawStereoRig> ReadOpenCvStereoCalib(const std::string& path) {
  PGLOC_ASSIGN_OR_RETURN(YamlLite yaml, YamlLite::ReadFile(path));
  if (!IsOpenCvCalibration(yaml)) {
    return yaml.ErrorAt("K1",
                        "required key not found (an OpenCV stereo "
                        "calibration has K1 D1 K2 D2 R T or M1 D1 M2 D2 R T)");
  }
  return OpenCvRig(yaml);
}

StatusOr<RawStereoRig> ReadKalibrCamchain(const std::string& path) {
  PGLOC_ASSIGN_OR_RETURN(YamlLite yaml, YamlLite::ReadFile(path));
  RawStereoRig rig;
  PGLOC_ASSIGN_OR_RETURN(rig.left, ReadKalibrCamera(yaml, "cam0"));
  PGLOC_ASSIGN_OR_RETURN(rig.right, ReadKalibrCamera(yaml, "cam1"));
  const std::string key = "cam1.T_cn_cnm1";
  PGLOC_ASSIGN_OR_RETURN(YamlMatrix m, yaml.Matrix(key, 4, 4));
  if (m.at(3, 0) != 0.0 || m.at(3, 1) != 0.0 || m.at(3, 2) != 0.0 ||
      m.at(3, 3) != 1.0) {
    return yaml.ErrorAt(key, "last row must be 0 0 0 1");
  }
  Eigen::Matrix3d rot;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) rot(i, j) = m.at(i, j);
  }
  PGLOC_ASSIGN_OR_RETURN(Eigen::Matrix3d checked,
                         CheckedRotation(yaml, key, rot));
  rig.right_T_left.linear() = checked;
  rig.right_T_left.translation() =
      Eigen::Vector3d(m.at(0, 3), m.at(1, 3), m.at(2, 3));
  if (!(rig.right_T_left.translation().norm() <= kMaxBaselineM)) {
    return yaml.ErrorAt(
        key, "the cameras are " +
                 FormatShortest(rig.right_T_left.translation().norm()) +
                 " m apart (more than 10 m)");
  }
  return rig;
}

StatusOr<CameraMount> ReadCameraMountYaml(const std::string& path) {
  PGLOC_ASSIGN_OR_RETURN(YamlLite yaml, YamlLite::ReadFile(path));
  CameraMount mount;
  const std::pair<const char*, double*> keys[] = {
      {"x", &mount.x_m},           {"y", &mount.y_m},
      {"z", &mount.z_m},           {"roll", &mount.roll_rad},
      {"pitch", &mount.pitch_rad}, {"yaw", &mount.yaw_rad}};
  for (const auto& [key, out] : keys) {
    PGLOC_ASSIGN_OR_RETURN(double v, yaml.Double(key));
    *out = v;
  }
  return mount;
}

StatusOr<StereoSequence> ReadPglocStereo(const std::string& drive_dir) {
  const std::string stereo_dir = JoinPath(drive_dir, "stereo");
  std::error_code ec;
  if (!fs::is_directory(stereo_dir, ec)) {
    return NotFoundError(stereo_dir + ": stereo folder not found");
  }
  StereoSequence seq;
  seq.source = stereo_dir;
  seq.rectified = true;
  // The calibration first: a sequence without a usable calibration is
  // useless, and its errors are cheaper than checking every image.
  const std::string calib = JoinPath(stereo_dir, "calib.yaml");
  const std::string camchain = JoinPath(stereo_dir, "camchain.yaml");
  const bool has_calib = IsRegularFile(calib);
  const bool has_camchain = IsRegularFile(camchain);
  if (has_calib && has_camchain) {
    return DataError(stereo_dir +
                     ": both calib.yaml and camchain.yaml: keep the one that "
                     "describes these images");
  }
  if (!has_calib && !has_camchain) {
    return NotFoundError(calib +
                         ": required file calib.yaml not found (nor a "
                         "Kalibr camchain.yaml)");
  }
  std::optional<RawStereoRig> rig;
  if (has_camchain) {
    PGLOC_ASSIGN_OR_RETURN(RawStereoRig r, ReadKalibrCamchain(camchain));
    rig = r;
  } else {
    PGLOC_ASSIGN_OR_RETURN(YamlLite yaml, YamlLite::ReadFile(calib));
    if (IsOpenCvCalibration(yaml)) {
      PGLOC_ASSIGN_OR_RETURN(RawStereoRig r, OpenCvRig(yaml));
      rig = r;
    } else {
      PGLOC_ASSIGN_OR_RETURN(StereoCalibration c, PglocCalibration(yaml));
      seq.calibration = c;
    }
  }
  if (rig) {
    seq.rectified = false;
    seq.left_raw = rig->left;
    seq.right_raw = rig->right;
    seq.right_T_left = rig->right_T_left;
    const std::string mount = JoinPath(stereo_dir, "mount.yaml");
    if (IsRegularFile(mount)) {
      PGLOC_ASSIGN_OR_RETURN(CameraMount m, ReadCameraMountYaml(mount));
      seq.calibration.mount = m;
    }
  }
  const std::string times = JoinPath(stereo_dir, "times.csv");
  if (!IsRegularFile(times)) {
    return NotFoundError(times + ": required file times.csv not found");
  }
  PGLOC_RETURN_IF_ERROR(ReadTimes(stereo_dir, &seq));
  if (!seq.rectified && seq.left_raw.width_px == 0) {
    // OpenCV's calibration without a size: that of the images.
    PGLOC_RETURN_IF_ERROR(PngSize(seq.frames[0].left_path,
                                  &seq.left_raw.width_px,
                                  &seq.left_raw.height_px));
    PGLOC_RETURN_IF_ERROR(PngSize(seq.frames[0].right_path,
                                  &seq.right_raw.width_px,
                                  &seq.right_raw.height_px));
    if (seq.right_raw.width_px != seq.left_raw.width_px ||
        seq.right_raw.height_px != seq.left_raw.height_px) {
      return DataError(seq.frames[0].right_path + ": size " +
                       std::to_string(seq.right_raw.width_px) + "x" +
                       std::to_string(seq.right_raw.height_px) +
                       " differs from the left image's " +
                       std::to_string(seq.left_raw.width_px) + "x" +
                       std::to_string(seq.left_raw.height_px));
    }
  }
  return seq;
}

Status WriteStereoCalibYaml(const std::string& path,
                            const StereoCalibration& c) {
  if (const std::optional<CalibProblem> p = CheckCalibration(c)) {
    return InvalidArgumentError("stereo calibration for " + path + ": " +
                                p->key + " " + p->reason);
  }
  std::string out =
      "# pgloc stereo calibration of the rectified pair (dataset format v1)\n"
      "# fx, fy, cx, cy: px; baseline: m; x, y, z: m; roll, pitch, yaw: rad\n";
  auto line = [&out](const char* key, double v) {
    out += key;
    out += ": ";
    out += FormatShortest(v);
    out += "\n";
  };
  line("fx", c.fx_px);
  line("fy", c.fy_px);
  line("cx", c.cx_px);
  line("cy", c.cy_px);
  line("baseline", c.baseline_m);
  if (c.width_px > 0) out += "width: " + std::to_string(c.width_px) + "\n";
  if (c.height_px > 0) out += "height: " + std::to_string(c.height_px) + "\n";
  line("x", c.mount.x_m);
  line("y", c.mount.y_m);
  line("z", c.mount.z_m);
  line("roll", c.mount.roll_rad);
  line("pitch", c.mount.pitch_rad);
  line("yaw", c.mount.yaw_rad);
  return WriteFileAtomic(path, out);
}

}  // namespace pgloc
