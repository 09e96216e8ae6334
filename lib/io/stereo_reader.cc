#include "io/stereo_reader.h"

#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <system_error>
#include <utility>

#include "io/atomic_file.h"
#include "io/csv_table.h"
#include "io/format_util.h"
#include "io/yaml_lite.h"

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

Status ReadTimes(const std::string& stereo_dir, StereoSequence* seq) {
  const std::string path = JoinPath(stereo_dir, "times.csv");
  StatusOr<CsvReader> csv = CsvReader::Open(path);
  if (!csv.ok()) return csv.status();
  StatusOr<int> frame_col = csv->RequireColumn("frame");
  if (!frame_col.ok()) return frame_col.status();
  StatusOr<int> t_col = csv->RequireColumn("t");
  if (!t_col.ok()) return t_col.status();

  std::map<std::string, int, std::less<>> frame_lines;
  int previous_line = 0;
  Status status;
  while (csv->Next(&status)) {
    const std::string_view frame = csv->Field(*frame_col);
    const std::string problem = FrameNameProblem(frame);
    if (!problem.empty()) return csv->ErrorAt(*frame_col, problem);
    const auto seen = frame_lines.find(frame);
    if (seen != frame_lines.end()) {
      return csv->ErrorAt(*frame_col, "duplicated frame " +
                                          QuoteForMessage(frame) +
                                          " (also at line " +
                                          std::to_string(seen->second) + ")");
    }
    StatusOr<double> t = csv->Double(*t_col);
    if (!t.ok()) return t.status();
    if (!seq->frames.empty() && !(*t > seq->frames.back().t_s)) {
      return csv->ErrorAt(
          *t_col, "time not strictly increasing: " +
                      QuoteForMessage(csv->Field(*t_col)) + " is not after " +
                      FormatShortest(seq->frames.back().t_s) + " at line " +
                      std::to_string(previous_line));
    }
    StereoFrame f;
    f.frame = std::string(frame);
    f.t_s = *t;
    f.left_path = JoinPath(stereo_dir, "left/" + f.frame + ".png");
    f.right_path = JoinPath(stereo_dir, "right/" + f.frame + ".png");
    if (!IsRegularFile(f.left_path)) {
      return csv->ErrorAt(
          *frame_col,
          "left image not found: " +
              JoinPath(stereo_dir, "left/" + NameForMessage(f.frame) + ".png"));
    }
    if (!IsRegularFile(f.right_path)) {
      return csv->ErrorAt(
          *frame_col,
          "right image not found: " +
              JoinPath(stereo_dir,
                       "right/" + NameForMessage(f.frame) + ".png"));
    }
    frame_lines.emplace(f.frame, csv->line());
    previous_line = csv->line();
    seq->frames.push_back(std::move(f));
  }
  if (!status.ok()) return status;
  if (seq->frames.empty()) {
    return DataError(FormatLocation(path, 0, "",
                                    "file has no frames (header at line " +
                                        std::to_string(csv->header_line()) +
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

StatusOr<StereoCalibration> ReadStereoCalibYaml(const std::string& path) {
  StatusOr<YamlLite> yaml = YamlLite::ReadFile(path);
  if (!yaml.ok()) return yaml.status();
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
    StatusOr<double> v = yaml->Double(key);
    if (!v.ok()) return v.status();
    *out = *v;
  }
  for (const auto& [key, out] :
       {std::pair<const char*, int*>{"width", &c.width_px},
        std::pair<const char*, int*>{"height", &c.height_px}}) {
    if (!yaml->Has(key)) continue;
    StatusOr<int> v = yaml->Int(key);
    if (!v.ok()) return v.status();
    if (*v <= 0) {
      return yaml->ErrorAt(key, "must be > 0, got " + std::to_string(*v));
    }
    *out = *v;
  }
  if (const std::optional<CalibProblem> p = CheckCalibration(c)) {
    return yaml->ErrorAt(p->key, p->reason);
  }
  return c;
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
  // calib.yaml first: a sequence without a usable calibration is useless,
  // and its errors are cheaper than checking every image.
  const std::string calib = JoinPath(stereo_dir, "calib.yaml");
  if (!IsRegularFile(calib)) {
    return NotFoundError(calib + ": required file calib.yaml not found");
  }
  StatusOr<StereoCalibration> c = ReadStereoCalibYaml(calib);
  if (!c.ok()) return c.status();
  seq.calibration = *c;
  const std::string times = JoinPath(stereo_dir, "times.csv");
  if (!IsRegularFile(times)) {
    return NotFoundError(times + ": required file times.csv not found");
  }
  PGLOC_RETURN_IF_ERROR(ReadTimes(stereo_dir, &seq));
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
