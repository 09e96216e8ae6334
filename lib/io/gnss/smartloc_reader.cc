#include "io/gnss/smartloc_reader.h"

#include <Eigen/Core>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string_view>
#include <tuple>
#include <vector>

#include "geo/ecef.h"
#include "io/text/csv_table.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

// Column names as in the publishers' readme.txt (index = column - 1).
constexpr const char* kOdomColumns[] = {
    "odom3",
    "time stamp",
    "velocity X-Axis",
    "velocity Y-Axis",
    "velocity Z-Axis",
    "turn rate X-Axis",
    "turn rate Y-Axis",
    "turn rate Z-Axis",
    "covariance velocity X-Axis",
    "covariance velocity Y-Axis",
    "covariance velocity Z-Axis",
    "covariance turn rate X-Axis",
    "covariance turn rate Y-Axis",
    "covariance turn rate Z-Axis",
};
constexpr const char* kPseudorangeColumns[] = {
    "pseudorange3",
    "time stamp",
    "pseudorange mean",
    "pseudorange covariance",
    "satellite position ECEF-X",
    "satellite position ECEF-Y",
    "satellite position ECEF-Z",
    "satellite ID",
    "satellite System",
    "satellite elevation angle",
    "carrier-to-noise density ratio",
};
constexpr const char* kPointColumns[] = {
    "point3",
    "time stamp",
    "ego position ECEF-X",
    "ego position ECEF-Y",
    "ego position ECEF-Z",
    "covariance matrix 3x3 element 1",
    "covariance matrix 3x3 element 2",
    "covariance matrix 3x3 element 3",
    "covariance matrix 3x3 element 4",
    "covariance matrix 3x3 element 5",
    "covariance matrix 3x3 element 6",
    "covariance matrix 3x3 element 7",
    "covariance matrix 3x3 element 8",
    "covariance matrix 3x3 element 9",
};
constexpr int kOdomFields = sizeof(kOdomColumns) / sizeof(kOdomColumns[0]);
constexpr int kPseudorangeFields =
    sizeof(kPseudorangeColumns) / sizeof(kPseudorangeColumns[0]);
constexpr int kPointFields = sizeof(kPointColumns) / sizeof(kPointColumns[0]);

// Plausibility limits. Speed and turn rate as for CAN in pgloc_reader.cc.
constexpr double kMinSpeedMps = -20.0;
constexpr double kMaxSpeedMps = 100.0;
constexpr double kMaxTurnRateRadps = 5.0;
// GNSS satellites orbit 20,000-42,000 km from the Earth's centre, and no
// pseudorange from the ground exceeds ~42,000 km; the limits are generous.
constexpr double kMinSatelliteRadiusM = 1e7;
constexpr double kMaxSatelliteRadiusM = 1e8;
constexpr double kMaxPseudorangeM = 1e8;
// Ground truth of a car: within 1000 km of the surface (|ECEF| ~ 6371 km).
constexpr double kMinTruthRadiusM = 1e6;
constexpr double kMaxTruthRadiusM = 1e7;

// Known variant folders' infixes, excluded when the plain variant is asked.
constexpr const char* kKnownVariants[] = {"RTK"};

bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' ||
         c == '\f';
}

void SplitFields(const std::string& line, std::vector<std::string_view>* out) {
  out->clear();
  const std::size_t n = line.size();
  std::size_t i = 0;
  while (i < n) {
    while (i < n && IsSpace(line[i])) ++i;
    if (i >= n) break;
    const std::size_t start = i;
    while (i < n && !IsSpace(line[i])) ++i;
    out->emplace_back(line.data() + start, i - start);
  }
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Parses the records of one file, line by line, keeping the location for
// error messages.
class LineParser {
 public:
  explicit LineParser(std::string file) : file_(std::move(file)) {}

  void set_line(int line, const char* const* columns) {
    line_ = line;
    columns_ = columns;
  }

  Status Error(int field, const std::string& reason) const {
    return DataError(
        FormatLocation(file_, line_, field < 0 ? "" : columns_[field], reason));
  }

  // Finite double from fields[field].
  Status Number(const std::vector<std::string_view>& fields, int field,
                double* value) const {
    const std::string_view tok = fields[field];
    const char* end = tok.data() + tok.size();
    const auto res = std::from_chars(tok.data(), end, *value);
    if (res.ec == std::errc::result_out_of_range) {
      return Error(field, "number out of range: " + QuoteForMessage(tok));
    }
    if (res.ec != std::errc() || res.ptr != end) {
      return Error(field, "not a number: " + QuoteForMessage(tok));
    }
    if (!std::isfinite(*value)) {
      return Error(field, "not finite: " + QuoteForMessage(tok));
    }
    return Status::Ok();
  }

  // Integer-valued number (written as a decimal, e.g. "12").
  Status Integer(const std::vector<std::string_view>& fields, int field,
                 int* value) const {
    double v = 0.0;
    PGLOC_RETURN_IF_ERROR(Number(fields, field, &v));
    if (v != std::floor(v) || std::fabs(v) > 1e9) {
      return Error(field, "not an integer: " + QuoteForMessage(fields[field]));
    }
    *value = static_cast<int>(v);
    return Status::Ok();
  }

  Status NonNegative(const std::vector<std::string_view>& fields, int field,
                     double* value) const {
    PGLOC_RETURN_IF_ERROR(Number(fields, field, value));
    if (*value < 0.0) {
      return Error(field,
                   "negative variance: " + QuoteForMessage(fields[field]));
    }
    return Status::Ok();
  }

  // Number within [lo, hi]; `what` names the quantity in the message.
  Status InRange(const std::vector<std::string_view>& fields, int field,
                 double lo, double hi, const char* what, double* value) const {
    PGLOC_RETURN_IF_ERROR(Number(fields, field, value));
    if (*value < lo || *value > hi) {
      char range[64];
      std::snprintf(range, sizeof(range), " outside [%g, %g]: ", lo, hi);
      return Error(field,
                   what + std::string(range) + QuoteForMessage(fields[field]));
    }
    return Status::Ok();
  }

  Status FieldCount(const std::vector<std::string_view>& fields,
                    int expected) const {
    const int n = static_cast<int>(fields.size());
    if (n < expected) {
      return Error(n, "missing: " + std::string(columns_[0]) + " needs " +
                          std::to_string(expected) + " fields, line has " +
                          std::to_string(n));
    }
    if (n > expected) {
      return Error(-1, std::string(columns_[0]) + " has " +
                           std::to_string(expected) + " fields, line has " +
                           std::to_string(n));
    }
    return Status::Ok();
  }

  // Time stamp in field 1, not before the last one kept of the same kind
  // (at last_line; 0 = none yet).
  Status Time(const std::vector<std::string_view>& fields, double last_t,
              int last_line, double* t) const {
    PGLOC_RETURN_IF_ERROR(Number(fields, 1, t));
    const std::string absurd = AbsurdTimeReason(*t);
    if (!absurd.empty()) return Error(1, absurd);
    if (last_line > 0 && *t < last_t) {
      char buf[160];
      std::snprintf(buf, sizeof(buf),
                    "time goes backwards: %.17g after %.17g (previous %s at "
                    "line %d)",
                    *t, last_t, columns_[0], last_line);
      return Error(1, buf);
    }
    return Status::Ok();
  }

 private:
  std::string file_;
  int line_ = 0;
  const char* const* columns_ = kOdomColumns;
};

// Lines are read through LineReader: streamed through a fixed buffer, a BOM
// and '\r' stripped, and a line longer than 1 MB (binary garbage, a file
// without line ends) is an error instead of being read into memory whole.
StatusOr<LineReader> OpenForReading(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    return NotFoundError(FormatLocation(path, 0, "", "no such file"));
  }
  if (fs::is_directory(path, ec)) {
    return IoError(FormatLocation(path, 0, "", "is a directory"));
  }
  StatusOr<LineReader> reader = LineReader::Open(path);
  if (!reader.ok()) {
    return IoError(FormatLocation(path, 0, "", "cannot open"));
  }
  return reader;
}

// The end of a file of `records` non-blank lines, sink.count() of them
// skipped: an error if none was good, else a note on the skipped ones.
Status FinishFile(const std::string& path, int records, const BadRowSink& sink,
                  Drive* drive) {
  if (records == 0) return DataError(FormatLocation(path, 0, "", "empty file"));
  if (records == sink.count()) return AllRowsBadError(path, sink.count());
  if (sink.count() > 0) {
    drive->notes.push_back(SkippedRowsNote(path, sink.count()));
  }
  return Status::Ok();
}

// Everything a skipped bad line must not change is changed only once the
// line is known to be good (the parse functions below write to locals).
Status ReadInput(const std::string& path, const BadRowPolicy& bad_rows,
                 Drive* drive) {
  PGLOC_ASSIGN_OR_RETURN(LineReader in, OpenForReading(path));
  BadRowSink sink(bad_rows, &drive->skipped);
  LineParser p(path);
  std::string line;
  std::vector<std::string_view> f;
  f.reserve(16);
  int line_no = 0;
  int records = 0;
  double last_odom_t = 0.0, last_pr_t = 0.0;
  int last_odom_line = 0, last_pr_line = 0;
  // (satellite ID, system, line) of the current epoch's pseudoranges.
  std::vector<std::tuple<int, int, int>> epoch_satellites;

  auto parse_odom = [&](CanSample* s) -> Status {
    p.set_line(line_no, kOdomColumns);
    PGLOC_RETURN_IF_ERROR(p.FieldCount(f, kOdomFields));
    double v[kOdomFields];
    PGLOC_RETURN_IF_ERROR(p.Time(f, last_odom_t, last_odom_line, &v[1]));
    PGLOC_RETURN_IF_ERROR(
        p.InRange(f, 2, kMinSpeedMps, kMaxSpeedMps, "speed (m/s)", &v[2]));
    for (int i = 3; i < 7; ++i) PGLOC_RETURN_IF_ERROR(p.Number(f, i, &v[i]));
    PGLOC_RETURN_IF_ERROR(p.InRange(f, 7, -kMaxTurnRateRadps, kMaxTurnRateRadps,
                                    "turn rate (rad/s)", &v[7]));
    for (int i = 8; i < kOdomFields; ++i) {
      PGLOC_RETURN_IF_ERROR(p.NonNegative(f, i, &v[i]));
    }
    s->t_s = v[1];
    s->speed_mps = v[2];
    s->yaw_rate_radps = v[7];
    return Status::Ok();
  };

  // *new_epoch: the line starts an epoch (its time differs from the last).
  auto parse_range = [&](double* t, Pseudorange* pr,
                         bool* new_epoch) -> Status {
    p.set_line(line_no, kPseudorangeColumns);
    PGLOC_RETURN_IF_ERROR(p.FieldCount(f, kPseudorangeFields));
    PGLOC_RETURN_IF_ERROR(p.Time(f, last_pr_t, last_pr_line, t));
    PGLOC_RETURN_IF_ERROR(p.Number(f, 2, &pr->range_m));
    if (pr->range_m <= 0.0) {
      return p.Error(2, "not positive: " + QuoteForMessage(f[2]));
    }
    if (pr->range_m > kMaxPseudorangeM) {
      return p.Error(
          2, "pseudorange longer than 100000 km: " + QuoteForMessage(f[2]));
    }
    PGLOC_RETURN_IF_ERROR(p.NonNegative(f, 3, &pr->variance_m2));
    for (int i = 0; i < 3; ++i) {
      PGLOC_RETURN_IF_ERROR(p.Number(f, 4 + i, &pr->sat_ecef_m[i]));
    }
    const double sat_radius =
        std::hypot(pr->sat_ecef_m[0], pr->sat_ecef_m[1], pr->sat_ecef_m[2]);
    if (!(sat_radius >= kMinSatelliteRadiusM &&
          sat_radius <= kMaxSatelliteRadiusM)) {
      return p.Error(4,
                     "satellite is not in a GNSS orbit (|ECEF| outside "
                     "10000..100000 km)");
    }
    PGLOC_RETURN_IF_ERROR(p.Integer(f, 7, &pr->sat_id));
    PGLOC_RETURN_IF_ERROR(p.Integer(f, 8, &pr->system));
    switch (pr->system) {
      case 1:
      case 2:
      case 4:
      case 8:
      case 16:
      case 32:
        break;
      default:
        return p.Error(8, "unknown system " + std::to_string(pr->system) +
                              " (1, 2, 4, 8, 16 or 32)");
    }
    PGLOC_RETURN_IF_ERROR(
        p.InRange(f, 9, -90.0, 90.0, "elevation (deg)", &pr->elevation_deg));
    PGLOC_RETURN_IF_ERROR(p.Number(f, 10, &pr->cn0_dbhz));
    // Time never decreases, so equal stamps are consecutive lines.
    *new_epoch =
        drive->pseudoranges.empty() || drive->pseudoranges.back().t_s != *t;
    // A satellite twice in one epoch (a duplicated line) would count twice
    // in the position fix.
    if (!*new_epoch) {
      for (const auto& [id, system, at] : epoch_satellites) {
        if (id == pr->sat_id && system == pr->system) {
          return p.Error(7, "satellite " + std::to_string(id) + " of system " +
                                std::to_string(system) +
                                " twice in one epoch (also at line " +
                                std::to_string(at) + ")");
        }
      }
    }
    return Status::Ok();
  };

  Status status;
  while (in.Next(&line, &status)) {
    line_no = in.line_number();
    SplitFields(line, &f);
    if (f.empty()) continue;
    ++records;
    Status row;
    if (f[0] == "odom3") {
      CanSample s;
      row = parse_odom(&s);
      if (row.ok()) {
        last_odom_t = s.t_s;
        last_odom_line = line_no;
        drive->can.push_back(s);
      }
    } else if (f[0] == "pseudorange3" || f[0] == "range3") {
      double t = 0.0;
      Pseudorange pr;
      bool new_epoch = false;
      row = parse_range(&t, &pr, &new_epoch);
      if (row.ok()) {
        last_pr_t = t;
        last_pr_line = line_no;
        if (new_epoch) {
          PseudorangeEpoch epoch;
          epoch.t_s = t;
          drive->pseudoranges.push_back(std::move(epoch));
          epoch_satellites.clear();
        }
        epoch_satellites.emplace_back(pr.sat_id, pr.system, line_no);
        drive->pseudoranges.back().ranges.push_back(pr);
      }
    } else {
      row = DataError(
          FormatLocation(path, line_no, "record type",
                         "unknown record type " + QuoteForMessage(f[0]) +
                             " (input files hold odom3 and pseudorange3)"));
    }
    if (!row.ok()) PGLOC_RETURN_IF_ERROR(sink.Reject(row));
  }
  PGLOC_RETURN_IF_ERROR(status);
  return FinishFile(path, records, sink, drive);
}

Status ReadTruth(const std::string& path, const BadRowPolicy& bad_rows,
                 Drive* drive) {
  PGLOC_ASSIGN_OR_RETURN(LineReader in, OpenForReading(path));
  BadRowSink sink(bad_rows, &drive->skipped);
  LineParser p(path);
  std::string line;
  std::vector<std::string_view> f;
  f.reserve(16);
  int line_no = 0;
  int records = 0;
  double last_t = 0.0;
  int last_line = 0;
  auto parse_point = [&](TruthSample* s) -> Status {
    if (f[0] != "point3") {
      return DataError(FormatLocation(path, line_no, "record type",
                                      "unknown record type " +
                                          QuoteForMessage(f[0]) +
                                          " (ground truth files hold point3)"));
    }
    p.set_line(line_no, kPointColumns);
    PGLOC_RETURN_IF_ERROR(p.FieldCount(f, kPointFields));
    double v[kPointFields];
    PGLOC_RETURN_IF_ERROR(p.Time(f, last_t, last_line, &v[1]));
    for (int i = 2; i < kPointFields; ++i) {
      PGLOC_RETURN_IF_ERROR(p.Number(f, i, &v[i]));
    }
    const Eigen::Vector3d ecef(v[2], v[3], v[4]);
    const double radius = std::hypot(v[2], v[3], v[4]);  // no overflow
    if (radius < kMinTruthRadiusM) {
      return p.Error(2, "position is not on the Earth (|ECEF| < 1000 km)");
    }
    if (radius > kMaxTruthRadiusM) {
      return p.Error(2, "position is not on the Earth (|ECEF| > 10000 km)");
    }
    s->t_s = v[1];
    EcefToGeodetic(ecef, &s->lat_deg, &s->lon_deg, &s->alt_m);
    return Status::Ok();
  };
  Status status;
  while (in.Next(&line, &status)) {
    line_no = in.line_number();
    SplitFields(line, &f);
    if (f.empty()) continue;
    ++records;
    TruthSample s;
    const Status row = parse_point(&s);
    if (!row.ok()) {
      PGLOC_RETURN_IF_ERROR(sink.Reject(row));
      continue;
    }
    last_t = s.t_s;
    last_line = line_no;
    drive->truth.push_back(s);
  }
  PGLOC_RETURN_IF_ERROR(status);
  return FinishFile(path, records, sink, drive);
}

}  // namespace

StatusOr<Drive> ReadSmartLoc(const std::string& input_path,
                             const std::string& gt_path,
                             const BadRowPolicy& bad_rows) {
  std::string why;
  if (!bad_rows.IsValid(&why)) return InvalidArgumentError(why);
  Drive drive;
  drive.name = "smartloc-" + fs::path(input_path).stem().string();
  drive.source = input_path;
  PGLOC_RETURN_IF_ERROR(ReadInput(input_path, bad_rows, &drive));
  if (!gt_path.empty()) {
    PGLOC_RETURN_IF_ERROR(ReadTruth(gt_path, bad_rows, &drive));
  }
  std::size_t num_ranges = 0;
  for (const auto& e : drive.pseudoranges) num_ranges += e.ranges.size();
  drive.notes.push_back("smartLoc: no receiver fixes; " +
                        std::to_string(drive.pseudoranges.size()) +
                        " pseudorange epochs (" + std::to_string(num_ranges) +
                        " pseudoranges) for single-point "
                        "positioning");
  return drive;
}

StatusOr<Drive> ReadSmartLocFolder(const std::string& folder,
                                   const std::string& variant,
                                   const BadRowPolicy& bad_rows) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    return NotFoundError(FormatLocation(folder, 0, "", "no such folder"));
  }
  const std::string suffix =
      variant.empty() ? "_Input.txt" : "_" + variant + "_Input.txt";
  std::vector<fs::path> matches;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (!entry.is_regular_file(ec)) continue;
    const std::string name = entry.path().filename().string();
    if (!EndsWith(name, suffix) || name.size() == suffix.size()) continue;
    bool other_variant = false;
    if (variant.empty()) {
      for (const char* v : kKnownVariants) {
        if (EndsWith(name, "_" + std::string(v) + "_Input.txt")) {
          other_variant = true;
        }
      }
    }
    if (!other_variant) matches.push_back(entry.path());
  }
  if (ec) {
    return IoError(
        FormatLocation(folder, 0, "", "cannot list: " + ec.message()));
  }
  if (matches.empty()) {
    return NotFoundError(
        FormatLocation(folder, 0, "",
                       "no file ending in '" + suffix + "'" +
                           (variant.empty() ? " (plain variant)" : "")));
  }
  if (matches.size() > 1) {
    std::string names;
    for (const auto& m : matches) {
      names += (names.empty() ? "" : ", ") + m.filename().string();
    }
    return InvalidArgumentError(FormatLocation(
        folder, 0, "",
        "more than one file ending in '" + suffix + "': " + names));
  }
  const std::string input = matches.front().string();
  const std::string gt =
      input.substr(0, input.size() - std::string("_Input.txt").size()) +
      "_GT.txt";
  const bool have_gt = fs::is_regular_file(gt, ec);
  StatusOr<Drive> drive = ReadSmartLoc(input, have_gt ? gt : "", bad_rows);
  if (!drive.ok()) return drive;
  drive->source = folder;
  if (!have_gt) drive->notes.push_back("no ground truth: " + gt + " missing");
  return drive;
}

}  // namespace pgloc
