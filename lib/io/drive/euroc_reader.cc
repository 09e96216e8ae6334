#include "io/drive/euroc_reader.h"

#include <Eigen/SVD>
#include <cmath>
#include <filesystem>
#include <string_view>
#include <system_error>
#include <utility>

#include "io/text/csv_table.h"
#include "io/text/format_util.h"
#include "io/text/yaml_lite.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

constexpr double kMaxOrthonormalityError = 1e-6;

// Non-negative decimal integer that fits in int64.
bool ParseNanoseconds(std::string_view s, int64_t* out) {
  if (s.empty() || s.size() > 19) return false;
  int64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    const int64_t digit = c - '0';
    if (v > (INT64_MAX - digit) / 10) return false;
    v = v * 10 + digit;
  }
  *out = v;
  return true;
}

struct CamRow {
  int64_t ns = 0;
  std::string file;  // file name in data/
  int line = 0;
};

// Reads <cam_dir>/data.csv and checks that every image exists.
Status ReadCamCsv(const std::string& cam_dir, std::vector<CamRow>* rows) {
  const std::string path = JoinPath(cam_dir, "data.csv");
  // EuRoC's header is a '#' comment, so CsvReader (which takes the first
  // non-comment line as the header) does not fit; the fixed two columns are
  // split here.
  PGLOC_ASSIGN_OR_RETURN(LineReader reader, LineReader::Open(path));
  std::string line;
  Status status;
  while (reader.Next(&line, &status)) {
    const int n = reader.line_number();
    const std::string_view text = TrimBlanks(line);
    if (text.empty() || text.front() == '#') continue;
    const size_t comma = text.find(',');
    if (comma == std::string_view::npos ||
        text.find(',', comma + 1) != std::string_view::npos) {
      return DataError(
          FormatLocation(path, n, "",
                         "expected 2 fields 'timestamp,filename', got " +
                             QuoteForMessage(text)));
    }
    const std::string_view ts = TrimBlanks(text.substr(0, comma));
    const std::string_view file = TrimBlanks(text.substr(comma + 1));
    CamRow row;
    row.line = n;
    if (!ParseNanoseconds(ts, &row.ns)) {
      return DataError(
          FormatLocation(path, n, "timestamp",
                         "not a non-negative integer nanosecond time: " +
                             QuoteForMessage(ts)));
    }
    if (!rows->empty() && row.ns <= rows->back().ns) {
      return DataError(FormatLocation(
          path, n, "timestamp",
          "time not strictly increasing: " + QuoteForMessage(ts) +
              " is not after " + std::to_string(rows->back().ns) + " at line " +
              std::to_string(rows->back().line)));
    }
    bool bad_name = file.empty() || file == "." || file == "..";
    for (char c : file) {
      if (c == '/' || c == '\\' || static_cast<unsigned char>(c) < 0x20) {
        bad_name = true;
      }
    }
    if (bad_name) {
      return DataError(
          FormatLocation(path, n, "filename",
                         "not a plain file name: " + QuoteForMessage(file)));
    }
    row.file = std::string(file);
    const std::string image = JoinPath(cam_dir, "data/" + row.file);
    if (!IsRegularFile(image)) {
      return DataError(FormatLocation(
          path, n, "filename",
          "image not found: " +
              JoinPath(cam_dir, "data/" + NameForMessage(row.file))));
    }
    rows->push_back(std::move(row));
  }
  PGLOC_RETURN_IF_ERROR(status);
  if (rows->empty()) {
    return DataError(FormatLocation(path, 0, "", "file has no data rows"));
  }
  return Status::Ok();
}

// T_BS: 4x4 row-major, last row 0 0 0 1, orthonormal proper rotation.
StatusOr<Eigen::Isometry3d> ReadTbs(const YamlLite& yaml) {
  for (const char* key : {"T_BS.rows", "T_BS.cols"}) {
    if (!yaml.Has(key)) continue;
    PGLOC_ASSIGN_OR_RETURN(int v, yaml.Int(key));
    if (v != 4) {
      return yaml.ErrorAt(key, "T_BS must be 4x4, got " + std::to_string(v));
    }
  }
  PGLOC_ASSIGN_OR_RETURN(std::vector<double> data,
                         yaml.DoubleList("T_BS.data", 16));
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = data[static_cast<size_t>(4 * r + c)];
  }
  if (m.row(3) != Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)) {
    return yaml.ErrorAt("T_BS.data", "last row must be 0 0 0 1");
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const double error =
      (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(error <= kMaxOrthonormalityError) || r.determinant() < 0.0) {
    return yaml.ErrorAt("T_BS.data",
                        "rotation is not orthonormal and proper (max |R^T R "
                        "- I| = " +
                            FormatShortest(error) +
                            ", det = " + FormatShortest(r.determinant()) + ")");
  }
  // Nearest rotation: U V^T of the SVD.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = svd.matrixU() * svd.matrixV().transpose();
  t.translation() = m.topRightCorner<3, 1>();
  return t;
}

}  // namespace

double EurocNsToSeconds(int64_t ns) {
  const int64_t s = ns / 1000000000;
  const int64_t rem = ns % 1000000000;
  return static_cast<double>(s) + static_cast<double>(rem) * 1e-9;
}

StatusOr<RawCamera> ReadEurocCameraYaml(const std::string& path) {
  PGLOC_ASSIGN_OR_RETURN(YamlLite yaml, YamlLite::ReadFile(path));
  if (yaml.Has("sensor_type")) {
    PGLOC_ASSIGN_OR_RETURN(std::string type, yaml.String("sensor_type"));
    if (type != "camera") {
      return yaml.ErrorAt("sensor_type",
                          "expected 'camera', got " + QuoteForMessage(type));
    }
  }
  if (yaml.Has("camera_model")) {
    PGLOC_ASSIGN_OR_RETURN(std::string model, yaml.String("camera_model"));
    if (model != "pinhole") {
      return yaml.ErrorAt("camera_model", "only 'pinhole' is supported, got " +
                                              QuoteForMessage(model));
    }
  }
  RawCamera cam;
  PGLOC_ASSIGN_OR_RETURN(Eigen::Isometry3d tbs, ReadTbs(yaml));
  cam.body_T_camera = tbs;

  PGLOC_ASSIGN_OR_RETURN(std::vector<int> resolution,
                         yaml.IntList("resolution", 2));
  if (resolution[0] <= 0 || resolution[1] <= 0) {
    return yaml.ErrorAt("resolution", "width and height must be > 0");
  }
  cam.width_px = resolution[0];
  cam.height_px = resolution[1];

  PGLOC_ASSIGN_OR_RETURN(std::vector<double> k,
                         yaml.DoubleList("intrinsics", 4));
  if (!(k[0] > 0.0) || !(k[1] > 0.0)) {
    return yaml.ErrorAt("intrinsics", "fu and fv must be > 0, got " +
                                          FormatShortest(k[0]) + ", " +
                                          FormatShortest(k[1]));
  }
  cam.K << k[0], 0.0, k[2],  //
      0.0, k[1], k[3],       //
      0.0, 0.0, 1.0;

  PGLOC_ASSIGN_OR_RETURN(std::string model, yaml.String("distortion_model"));
  if (model != "radial-tangential" && model != "radtan") {
    return yaml.ErrorAt(
        "distortion_model",
        "only 'radial-tangential' is supported, got " + QuoteForMessage(model));
  }
  PGLOC_ASSIGN_OR_RETURN(std::vector<double> d,
                         yaml.DoubleList("distortion_coefficients", 0));
  if (d.size() != 4 && d.size() != 5) {
    return yaml.ErrorAt("distortion_coefficients",
                        "expected 4 (k1, k2, p1, p2) or 5 (..., k3) values, "
                        "got " +
                            std::to_string(d.size()));
  }
  cam.distortion = d;
  return cam;
}

StatusOr<StereoSequence> ReadEurocStereo(const std::string& dir,
                                         std::vector<std::string>* notes) {
  std::string mav0;
  if (IsDirectory(JoinPath(dir, "mav0"))) {
    mav0 = JoinPath(dir, "mav0");
  } else if (IsDirectory(JoinPath(dir, "cam0"))) {
    mav0 = dir;
  } else {
    return NotFoundError(dir +
                         ": not an EuRoC dataset (neither mav0/ nor "
                         "cam0/ found)");
  }
  const std::string cam0 = JoinPath(mav0, "cam0");
  const std::string cam1 = JoinPath(mav0, "cam1");
  if (!IsDirectory(cam1))
    return NotFoundError(cam1 + ": right camera not found");

  StereoSequence seq;
  seq.source = mav0;
  seq.rectified = false;
  PGLOC_ASSIGN_OR_RETURN(RawCamera left,
                         ReadEurocCameraYaml(JoinPath(cam0, "sensor.yaml")));
  PGLOC_ASSIGN_OR_RETURN(RawCamera right,
                         ReadEurocCameraYaml(JoinPath(cam1, "sensor.yaml")));
  seq.left_raw = left;
  seq.right_raw = right;
  // cam0 coordinates -> body -> cam1 coordinates.
  seq.right_T_left =
      seq.right_raw.body_T_camera.inverse() * seq.left_raw.body_T_camera;
  if (!seq.right_T_left.matrix().allFinite()) {
    return DataError(
        FormatLocation(JoinPath(cam1, "sensor.yaml"), 0, "T_BS.data",
                       "translation too large: right_T_left (with " +
                           JoinPath(cam0, "sensor.yaml") + ") is not finite"));
  }
  // EuRoC has no vehicle: identity-forward mount (see the header).
  seq.calibration.mount = CameraMount();

  std::vector<CamRow> rows0;
  std::vector<CamRow> rows1;
  PGLOC_RETURN_IF_ERROR(ReadCamCsv(cam0, &rows0));
  PGLOC_RETURN_IF_ERROR(ReadCamCsv(cam1, &rows1));
  size_t i = 0;
  size_t j = 0;
  size_t unmatched0 = 0;
  size_t unmatched1 = 0;
  while (i < rows0.size() && j < rows1.size()) {
    if (rows0[i].ns < rows1[j].ns) {
      ++unmatched0;
      ++i;
    } else if (rows1[j].ns < rows0[i].ns) {
      ++unmatched1;
      ++j;
    } else {
      StereoFrame f;
      const std::string& file = rows0[i].file;
      const size_t dot = file.rfind('.');
      f.frame =
          dot == std::string::npos || dot == 0 ? file : file.substr(0, dot);
      f.t_s = EurocNsToSeconds(rows0[i].ns);
      f.left_path = JoinPath(cam0, "data/" + file);
      f.right_path = JoinPath(cam1, "data/" + rows1[j].file);
      seq.frames.push_back(std::move(f));
      ++i;
      ++j;
    }
  }
  unmatched0 += rows0.size() - i;
  unmatched1 += rows1.size() - j;
  if (seq.frames.empty()) {
    return DataError(JoinPath(cam0, "data.csv") + " and " +
                     JoinPath(cam1, "data.csv") +
                     ": no stereo pair (no timestamp is in both files)");
  }
  if (notes != nullptr) {
    if (unmatched0 > 0) {
      notes->push_back(JoinPath(cam0, "data.csv") + ": skipped " +
                       std::to_string(unmatched0) +
                       " frames without a cam1 frame of the same timestamp");
    }
    if (unmatched1 > 0) {
      notes->push_back(JoinPath(cam1, "data.csv") + ": skipped " +
                       std::to_string(unmatched1) +
                       " frames without a cam0 frame of the same timestamp");
    }
  }
  return seq;
}

}  // namespace pgloc
