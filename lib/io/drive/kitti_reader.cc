#include "io/drive/kitti_reader.h"

#include <Eigen/SVD>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <system_error>
#include <utility>
#include <vector>

#include "io/stereo/stereo_reader.h"
#include "io/text/csv_table.h"
#include "io/text/format_util.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

// KITTI writes calibration with 7 significant digits.
constexpr double kMaxOrthonormalityError = 1e-5;
constexpr int kOxtsFields = 30;
const char* const kOxtsNames[kOxtsFields] = {
    "lat",          "lon",     "alt",     "roll",    "pitch",   "yaw",
    "vn",           "ve",      "vf",      "vl",      "vu",      "ax",
    "ay",           "az",      "af",      "al",      "au",      "wx",
    "wy",           "wz",      "wf",      "wl",      "wu",      "pos_accuracy",
    "vel_accuracy", "navstat", "numsats", "posmode", "velmode", "orimode"};
enum OxtsField { kLat = 0, kLon = 1, kAlt = 2, kYaw = 5, kVf = 8, kWu = 22 };

std::string Index10(size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%010zu", i);
  return buf;
}

// Parses exactly `n` digits at s[*pos].
bool Digits(std::string_view s, size_t* pos, size_t n, int64_t* out) {
  if (*pos + n > s.size()) return false;
  int64_t v = 0;
  for (size_t i = 0; i < n; ++i) {
    const char c = s[*pos + i];
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  *pos += n;
  *out = v;
  return true;
}

bool Expect(std::string_view s, size_t* pos, char c) {
  if (*pos >= s.size() || s[*pos] != c) return false;
  ++*pos;
  return true;
}

// ---------------------------------------------------------------------------
// Calibration files: "key: v1 v2 ..." lines.

class CalibFile {
 public:
  static StatusOr<CalibFile> Read(const std::string& path) {
    PGLOC_ASSIGN_OR_RETURN(LineReader reader, LineReader::Open(path));
    CalibFile file;
    file.path_ = path;
    std::string line;
    Status status;
    while (reader.NextText(&line, &status)) {
      const int n = reader.line_number();
      if (TrimBlanks(line).empty()) continue;
      const size_t colon = line.find(':');
      if (colon == std::string::npos) {
        return DataError(FormatLocation(
            path, n, "",
            "expected 'key: values', got " + QuoteForMessage(line)));
      }
      const std::string key(
          TrimBlanks(std::string_view(line).substr(0, colon)));
      const auto [it, inserted] = file.entries_.emplace(
          key, Entry{n, std::string(std::string_view(line).substr(colon + 1))});
      if (!inserted) {
        return DataError(FormatLocation(path, n, NameForMessage(key),
                                        "duplicated key (also at line " +
                                            std::to_string(it->second.line) +
                                            ")"));
      }
    }
    PGLOC_RETURN_IF_ERROR(status);
    return file;
  }

  const std::string& path() const { return path_; }
  bool Has(const std::string& key) const { return entries_.count(key) > 0; }

  // Exactly `count` finite numbers.
  StatusOr<std::vector<double>> Numbers(const std::string& key,
                                        size_t count) const {
    const auto it = entries_.find(key);
    if (it == entries_.end()) {
      return DataError(FormatLocation(path_, 0, key, "required key not found"));
    }
    const std::vector<std::string_view> tokens =
        SplitWhitespace(it->second.value);
    if (tokens.size() != count) {
      return Error(key, "expected " + std::to_string(count) + " values, got " +
                            std::to_string(tokens.size()));
    }
    std::vector<double> out(count);
    for (size_t i = 0; i < count; ++i) {
      std::string reason;
      if (!ParseFiniteDouble(tokens[i], &out[i], &reason)) {
        return Error(key, "value " + std::to_string(i + 1) + ": " + reason);
      }
    }
    return out;
  }

  Status Error(const std::string& key, const std::string& reason) const {
    const auto it = entries_.find(key);
    return DataError(FormatLocation(
        path_, it == entries_.end() ? 0 : it->second.line, key, reason));
  }

 private:
  struct Entry {
    int line = 0;
    std::string value;
  };
  std::string path_;
  std::map<std::string, Entry> entries_;
};

StatusOr<Eigen::Matrix3d> Rotation(const CalibFile& file,
                                   const std::string& key) {
  PGLOC_ASSIGN_OR_RETURN(std::vector<double> v, file.Numbers(key, 9));
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = v[static_cast<size_t>(3 * i + j)];
  }
  const double error =
      (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(error <= kMaxOrthonormalityError) || r.determinant() < 0.0) {
    return file.Error(key,
                      "rotation is not orthonormal and proper (max "
                      "|R^T R - I| = " +
                          FormatShortest(error) +
                          ", det = " + FormatShortest(r.determinant()) + ")");
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return Eigen::Matrix3d(svd.matrixU() * svd.matrixV().transpose());
}

// "R: 9 values" + "T: 3 values" as a to_T_from transform.
StatusOr<Eigen::Isometry3d> RigidTransform(const CalibFile& file) {
  PGLOC_ASSIGN_OR_RETURN(Eigen::Matrix3d r, Rotation(file, "R"));
  PGLOC_ASSIGN_OR_RETURN(std::vector<double> t, file.Numbers("T", 3));
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = r;
  out.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
  return out;
}

StatusOr<Eigen::Matrix<double, 3, 4>> Projection(const CalibFile& file,
                                                 const std::string& key) {
  PGLOC_ASSIGN_OR_RETURN(std::vector<double> v, file.Numbers(key, 12));
  Eigen::Matrix<double, 3, 4> p;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) p(i, j) = v[static_cast<size_t>(4 * i + j)];
  }
  if (p.row(2) != Eigen::RowVector4d(0.0, 0.0, 1.0, 0.0)) {
    return file.Error(key, "last row must be 0 0 1 0 (a rectified camera)");
  }
  if (!(p(0, 0) > 0.0) || !(p(1, 1) > 0.0)) {
    return file.Error(key, "fx and fy must be > 0, got " +
                               FormatShortest(p(0, 0)) + ", " +
                               FormatShortest(p(1, 1)));
  }
  return p;
}

// The calibration file `name` in the drive folder, else in its parent.
StatusOr<CalibFile> FindCalib(const std::string& drive_dir,
                              const std::string& name) {
  const std::string here = JoinPath(drive_dir, name);
  if (IsRegularFile(here)) return CalibFile::Read(here);
  std::error_code ec;
  fs::path p = fs::absolute(fs::path(drive_dir), ec).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  const std::string parent = (p.parent_path() / name).string();
  if (IsRegularFile(parent)) return CalibFile::Read(parent);
  return NotFoundError(here + ": calibration file not found (nor " + parent +
                       ")");
}

Status ReadCalibration(const std::string& drive_dir, KittiRaw* kitti) {
  PGLOC_ASSIGN_OR_RETURN(CalibFile cam,
                         FindCalib(drive_dir, "calib_cam_to_cam.txt"));
  PGLOC_ASSIGN_OR_RETURN(CalibFile velo,
                         FindCalib(drive_dir, "calib_velo_to_cam.txt"));
  PGLOC_ASSIGN_OR_RETURN(CalibFile imu,
                         FindCalib(drive_dir, "calib_imu_to_velo.txt"));

  PGLOC_ASSIGN_OR_RETURN((Eigen::Matrix<double, 3, 4> p0),
                         Projection(cam, "P_rect_00"));
  PGLOC_ASSIGN_OR_RETURN((Eigen::Matrix<double, 3, 4> p1),
                         Projection(cam, "P_rect_01"));
  const Eigen::Matrix3d k0 = p0.leftCols<3>();
  const Eigen::Matrix3d k1 = p1.leftCols<3>();
  if ((k0 - k1).cwiseAbs().maxCoeff() > 1e-6 * p0(0, 0)) {
    return cam.Error("P_rect_01",
                     "intrinsics differ from P_rect_00's: not a rectified "
                     "pair");
  }
  StereoCalibration& c = kitti->stereo.calibration;
  c.fx_px = p0(0, 0);
  c.fy_px = p0(1, 1);
  c.cx_px = p0(0, 2);
  c.cy_px = p0(1, 2);
  c.baseline_m = -(p1(0, 3) - p0(0, 3)) / p1(0, 0);
  if (!(c.baseline_m > 0.0)) {
    return cam.Error("P_rect_01",
                     "baseline -P[0][3] / P[0][0] must be > 0 (right camera "
                     "at +x), got " +
                         FormatShortest(c.baseline_m) + " m");
  }
  if (!std::isfinite(c.baseline_m)) {
    return cam.Error("P_rect_01",
                     "baseline -(P_rect_01[0][3] - P_rect_00[0][3]) / "
                     "P_rect_01[0][0] is not a finite number");
  }
  if (cam.Has("S_rect_00")) {
    PGLOC_ASSIGN_OR_RETURN(std::vector<double> s, cam.Numbers("S_rect_00", 2));
    for (double v : s) {
      if (!(v >= 1.0 && v <= 1e6 && v == std::round(v))) {
        return cam.Error("S_rect_00",
                         "width and height must be positive "
                         "integers, got " +
                             FormatShortest(v));
      }
    }
    c.width_px = static_cast<int>(s[0]);
    c.height_px = static_cast<int>(s[1]);
  }
  if (cam.Has("R_rect_00")) {
    PGLOC_ASSIGN_OR_RETURN(Eigen::Matrix3d r, Rotation(cam, "R_rect_00"));
    kitti->rect_T_cam0.linear() = r;
  } else {
    kitti->drive.notes.push_back(
        cam.path() +
        ": no R_rect_00; the rectified left camera is taken as cam0");
  }
  PGLOC_ASSIGN_OR_RETURN(Eigen::Isometry3d cam0_T_velo, RigidTransform(velo));
  PGLOC_ASSIGN_OR_RETURN(Eigen::Isometry3d velo_T_imu, RigidTransform(imu));
  kitti->cam0_T_velo = cam0_T_velo;
  kitti->velo_T_imu = velo_T_imu;
  kitti->vehicle_T_camera =
      (kitti->rect_T_cam0 * kitti->cam0_T_velo * kitti->velo_T_imu).inverse();
  if (!kitti->vehicle_T_camera.matrix().allFinite()) {
    return imu.Error("T",
                     "translation too large: the camera pose in the "
                     "vehicle frame (with " +
                         velo.path() + ") is not finite");
  }
  c.mount = MountFromVehicleTCamera(kitti->vehicle_T_camera);
  return Status::Ok();
}

// ---------------------------------------------------------------------------
// Timestamps and oxts.

struct Stamp {
  double t_s = 0.0;
  int line = 0;
};

// Reads a timestamps.txt; strict: times strictly increasing, else only
// not going backwards.
Status ReadTimestamps(const std::string& path, bool strict,
                      std::vector<Stamp>* out) {
  PGLOC_ASSIGN_OR_RETURN(LineReader reader, LineReader::Open(path));
  std::string line;
  Status status;
  while (reader.Next(&line, &status)) {
    const int n = reader.line_number();
    if (TrimBlanks(line).empty()) {
      return DataError(FormatLocation(
          path, n, "timestamp",
          "blank line (line k must be the time of data file k - 1)"));
    }
    Stamp s;
    s.line = n;
    if (!ParseKittiTimestamp(line, &s.t_s)) {
      return DataError(
          FormatLocation(path, n, "timestamp",
                         "expected 'YYYY-MM-DD HH:MM:SS.fffffffff', got " +
                             QuoteForMessage(line)));
    }
    if (!out->empty()) {
      const Stamp& prev = out->back();
      if (s.t_s < prev.t_s || (strict && s.t_s == prev.t_s)) {
        return DataError(FormatLocation(
            path, n, "timestamp",
            std::string(strict ? "time not strictly increasing"
                               : "time goes backwards") +
                ": " + QuoteForMessage(TrimBlanks(line)) +
                " is not after line " + std::to_string(prev.line)));
      }
    }
    out->push_back(s);
  }
  PGLOC_RETURN_IF_ERROR(status);
  if (out->empty()) {
    return DataError(FormatLocation(path, 0, "", "file has no timestamps"));
  }
  return Status::Ok();
}

Status ReadOxtsFile(const std::string& path, double values[kOxtsFields]) {
  PGLOC_ASSIGN_OR_RETURN(LineReader reader, LineReader::Open(path));
  std::string line;
  Status status;
  bool found = false;
  while (reader.Next(&line, &status)) {
    if (!TrimBlanks(line).empty()) {
      found = true;
      break;
    }
  }
  PGLOC_RETURN_IF_ERROR(status);
  if (!found) return DataError(FormatLocation(path, 0, "", "empty oxts file"));
  const int n = reader.line_number();
  const std::vector<std::string_view> tokens = SplitWhitespace(line);
  if (tokens.size() != kOxtsFields) {
    return DataError(FormatLocation(
        path, n, "",
        "expected 30 space-separated values (lat lon alt ... orimode), got " +
            std::to_string(tokens.size())));
  }
  for (int i = 0; i < kOxtsFields; ++i) {
    std::string reason;
    if (!ParseFiniteDouble(tokens[static_cast<size_t>(i)], &values[i],
                           &reason)) {
      return DataError(FormatLocation(path, n, kOxtsNames[i], reason));
    }
  }
  if (std::fabs(values[kLat]) > 90.0) {
    return DataError(FormatLocation(
        path, n, "lat",
        "latitude outside [-90, 90]: " + QuoteForMessage(tokens[kLat])));
  }
  if (std::fabs(values[kLon]) > 180.0) {
    return DataError(FormatLocation(
        path, n, "lon",
        "longitude outside [-180, 180]: " + QuoteForMessage(tokens[kLon])));
  }
  // One oxts record per file: anything after it is not silently dropped.
  while (reader.Next(&line, &status)) {
    if (!TrimBlanks(line).empty()) {
      return DataError(FormatLocation(
          path, reader.line_number(), "",
          "expected one line of oxts values, got another line (the values "
          "are at line " +
              std::to_string(n) + "): " + QuoteForMessage(line)));
    }
  }
  return status;
}

Status ReadOxts(const std::string& drive_dir, Drive* drive) {
  const std::string dir = JoinPath(drive_dir, "oxts");
  std::vector<Stamp> stamps;
  PGLOC_RETURN_IF_ERROR(
      ReadTimestamps(JoinPath(dir, "timestamps.txt"), false, &stamps));
  for (size_t i = 0; i < stamps.size(); ++i) {
    const std::string file = JoinPath(dir, "data/" + Index10(i) + ".txt");
    if (!IsRegularFile(file)) {
      return NotFoundError(FormatLocation(JoinPath(dir, "timestamps.txt"),
                                          stamps[i].line, "",
                                          "oxts file not found: " + file));
    }
    double v[kOxtsFields];
    PGLOC_RETURN_IF_ERROR(ReadOxtsFile(file, v));
    TruthSample truth;
    truth.t_s = stamps[i].t_s;
    truth.lat_deg = v[kLat];
    truth.lon_deg = v[kLon];
    truth.alt_m = v[kAlt];
    truth.yaw_rad = v[kYaw];  // oxts: 0 = east, counter-clockwise
    drive->truth.push_back(truth);
    CanSample can;
    can.t_s = stamps[i].t_s;
    can.speed_mps = v[kVf];
    can.yaw_rate_radps = v[kWu];
    drive->can.push_back(can);
  }
  return Status::Ok();
}

Status ReadImages(const std::string& drive_dir, const char* camera,
                  std::vector<Stamp>* stamps) {
  const std::string dir = JoinPath(drive_dir, camera);
  const std::string ts = JoinPath(dir, "timestamps.txt");
  PGLOC_RETURN_IF_ERROR(ReadTimestamps(ts, true, stamps));
  for (size_t i = 0; i < stamps->size(); ++i) {
    const std::string image = JoinPath(dir, "data/" + Index10(i) + ".png");
    if (!IsRegularFile(image)) {
      return NotFoundError(FormatLocation(ts, (*stamps)[i].line, "",
                                          "image not found: " + image));
    }
  }
  return Status::Ok();
}

}  // namespace

bool ParseKittiTimestamp(std::string_view text, double* seconds) {
  const std::string_view s = TrimBlanks(text);
  size_t pos = 0;
  int64_t year = 0, month = 0, day = 0, hour = 0, minute = 0, second = 0;
  if (!Digits(s, &pos, 4, &year) || !Expect(s, &pos, '-') ||
      !Digits(s, &pos, 2, &month) || !Expect(s, &pos, '-') ||
      !Digits(s, &pos, 2, &day) || !Expect(s, &pos, ' ') ||
      !Digits(s, &pos, 2, &hour) || !Expect(s, &pos, ':') ||
      !Digits(s, &pos, 2, &minute) || !Expect(s, &pos, ':') ||
      !Digits(s, &pos, 2, &second)) {
    return false;
  }
  if (!IsValidCivilDate(year, static_cast<int>(month), static_cast<int>(day)) ||
      hour > 23 || minute > 59 || second > 60) {
    return false;
  }
  double fraction = 0.0;
  if (pos < s.size()) {
    if (!Expect(s, &pos, '.')) return false;
    const size_t digits = s.size() - pos;
    if (digits == 0 || digits > 9) return false;
    int64_t f = 0;
    if (!Digits(s, &pos, digits, &f)) return false;
    fraction =
        static_cast<double>(f) / std::pow(10.0, static_cast<double>(digits));
  }
  const int64_t whole =
      DaysFromCivil(year, static_cast<int>(month), static_cast<int>(day)) *
          kSecondsPerDay +
      hour * 3600 + minute * 60 + second;
  *seconds = static_cast<double>(whole) + fraction;
  return true;
}

StatusOr<Drive> ReadKittiOxtsDrive(const std::string& drive_dir) {
  if (!IsDirectory(drive_dir)) {
    return NotFoundError(drive_dir + ": KITTI drive folder not found");
  }
  Drive drive;
  drive.source = drive_dir;
  std::error_code ec;
  fs::path p = fs::absolute(fs::path(drive_dir), ec).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  drive.name = p.filename().string();
  PGLOC_RETURN_IF_ERROR(ReadOxts(drive_dir, &drive));
  drive.notes.push_back(
      JoinPath(drive_dir, "oxts") +
      ": KITTI's oxts is the RTK/INS solution, used as truth and for CAN "
      "(speed = vf, yaw rate = wu); the drive has no GNSS fixes");
  return drive;
}

StatusOr<KittiRaw> ReadKittiRaw(const std::string& drive_dir) {
  if (!IsDirectory(drive_dir)) {
    return NotFoundError(drive_dir + ": KITTI drive folder not found");
  }
  KittiRaw kitti;
  StereoSequence& seq = kitti.stereo;
  seq.source = drive_dir;
  seq.rectified = true;
  PGLOC_RETURN_IF_ERROR(ReadCalibration(drive_dir, &kitti));

  std::vector<Stamp> left;
  std::vector<Stamp> right;
  PGLOC_RETURN_IF_ERROR(ReadImages(drive_dir, "image_00", &left));
  PGLOC_RETURN_IF_ERROR(ReadImages(drive_dir, "image_01", &right));
  if (left.size() != right.size()) {
    return DataError(JoinPath(drive_dir, "image_00/timestamps.txt") + " has " +
                     std::to_string(left.size()) + " frames but " +
                     JoinPath(drive_dir, "image_01/timestamps.txt") + " has " +
                     std::to_string(right.size()) +
                     ": not a synced drive (the _sync download)");
  }
  for (size_t i = 0; i < left.size(); ++i) {
    StereoFrame f;
    f.frame = Index10(i);
    f.t_s = left[i].t_s;
    f.left_path = JoinPath(drive_dir, "image_00/data/" + f.frame + ".png");
    f.right_path = JoinPath(drive_dir, "image_01/data/" + f.frame + ".png");
    seq.frames.push_back(std::move(f));
  }

  PGLOC_ASSIGN_OR_RETURN(Drive drive, ReadKittiOxtsDrive(drive_dir));
  // Calibration notes first.
  drive.notes.insert(drive.notes.begin(), kitti.drive.notes.begin(),
                     kitti.drive.notes.end());
  kitti.drive = std::move(drive);
  const std::string& name = kitti.drive.name;
  if (name.size() < 5 || name.compare(name.size() - 5, 5, "_sync") != 0) {
    kitti.drive.notes.push_back(drive_dir +
                                ": folder name does not end in _sync; the "
                                "images are assumed synced and rectified");
  }
  return kitti;
}

}  // namespace pgloc
