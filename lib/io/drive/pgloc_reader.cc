#include "io/drive/pgloc_reader.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "geo/utm.h"
#include "io/gnss/gpsd_reader.h"
#include "io/text/csv_table.h"
#include "io/text/format_util.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

constexpr double kMaxSpeedMps = 100.0;
// Reversing is logged as negative speed (the spec: >= 0 driving forward);
// faster than this backwards is not a car.
constexpr double kMinSpeedMps = -20.0;
constexpr double kMaxYawRateRadps = 5.0;

std::string FormatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

std::string FolderBaseName(const std::string& folder) {
  std::error_code ec;
  fs::path p = fs::absolute(fs::path(folder), ec).lexically_normal();
  if (ec) p = fs::path(folder).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

// Value of a simple YAML scalar: quoted ('...' or "...") or plain with an
// optional " # comment". Returns false for an unterminated quote.
bool YamlScalar(std::string_view raw, std::string* value) {
  raw = TrimBlanks(raw);
  if (!raw.empty() && (raw.front() == '"' || raw.front() == '\'')) {
    const size_t close = raw.find(raw.front(), 1);
    if (close == std::string_view::npos) return false;
    *value = std::string(raw.substr(1, close - 1));
    return true;
  }
  const size_t comment = raw.find(" #");
  if (comment != std::string_view::npos) raw = raw.substr(0, comment);
  *value = std::string(TrimBlanks(raw));
  return true;
}

// Reads `name` and `utm_zone` from dataset.yaml; other keys are ignored.
Status ReadDatasetYaml(const std::string& path, Drive* drive) {
  PGLOC_ASSIGN_OR_RETURN(LineReader reader, LineReader::Open(path));
  // True if the value after the colon is not quoted.
  auto raw_is_plain = [](const std::string& text, size_t colon) {
    const std::string_view v =
        TrimBlanks(std::string_view(text).substr(colon + 1));
    return v.empty() || (v.front() != '"' && v.front() != '\'');
  };
  std::string line;
  Status status;
  while (reader.NextText(&line, &status)) {
    const int n = reader.line_number();
    // Only top-level "key: value" lines matter; indented lines belong to a
    // nested value or block scalar, '-' starts a list item.
    if (line.empty() || line[0] == ' ' || line[0] == '\t' || line[0] == '#' ||
        line[0] == '-') {
      continue;
    }
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key(TrimBlanks(std::string_view(line).substr(0, colon)));
    if (key != "name" && key != "utm_zone") continue;
    std::string value;
    if (!YamlScalar(std::string_view(line).substr(colon + 1), &value)) {
      return DataError(FormatLocation(path, n, key, "unterminated quote"));
    }
    if (!value.empty() && (value[0] == '|' || value[0] == '>') &&
        raw_is_plain(line, colon)) {
      return DataError(FormatLocation(
          path, n, key, "block scalars ('|', '>') are not supported here"));
    }
    if (key == "name") {
      if (!value.empty()) drive->name = value;
    } else if (!value.empty()) {
      StatusOr<UtmZone> zone = ParseUtmZone(value);
      if (!zone.ok()) {
        // ParseUtmZone echoes the value as is; garbage is quoted instead.
        const std::string quoted = QuoteForMessage(value);
        return DataError(FormatLocation(
            path, n, key,
            quoted == "'" + value + "'"
                ? zone.status().message()
                : "bad UTM zone " + quoted +
                      ": expected a number 1-60 and a latitude band letter"));
      }
      drive->utm_zone = value;
    }
  }
  return status;
}

Status NoRowsError(const CsvReader& csv) {
  return DataError(FormatLocation(csv.path(), 0, "",
                                  "file has no data rows (header at line " +
                                      std::to_string(csv.header_line()) +
                                      " only)"));
}

// Time of the last row kept; a skipped bad row does not move it.
struct TimeOrder {
  std::optional<double> previous;
  int previous_line = 0;

  // Checks time order against the last row kept. Equal times are allowed
  // unless `strict`.
  Status Check(const CsvReader& csv, int t_col, double t, bool strict) const {
    if (!previous.has_value()) return Status::Ok();
    if (t < *previous) {
      return csv.ErrorAt(
          t_col, "time goes backwards: " + QuoteForMessage(csv.Field(t_col)) +
                     " is before " + FormatNumber(*previous) + " at line " +
                     std::to_string(previous_line));
    }
    if (strict && t == *previous) {
      return csv.ErrorAt(
          t_col, "duplicated timestamp " + QuoteForMessage(csv.Field(t_col)) +
                     " (also at line " + std::to_string(previous_line) + ")");
    }
    return Status::Ok();
  }
  void Keep(double t, int line) {
    previous = t;
    previous_line = line;
  }
};

// Error for a file without a usable row, else adds the skipped-rows note.
Status FinishFile(const CsvReader& csv, const BadRowSink& bad_rows, bool empty,
                  std::vector<std::string>* notes) {
  if (empty) {
    return bad_rows.count() > 0 ? AllRowsBadError(csv.path(), bad_rows.count())
                                : NoRowsError(csv);
  }
  if (bad_rows.count() > 0) {
    notes->push_back(SkippedRowsNote(csv.path(), bad_rows.count()));
  }
  return Status::Ok();
}

// The time a row is ordered by: t of a sample, t0 of a VO interval.
inline double RowTime(const CanSample& s) { return s.t_s; }
inline double RowTime(const GnssFix& f) { return f.t_s; }
inline double RowTime(const TruthSample& s) { return s.t_s; }
inline double RowTime(const VoMotion& m) { return m.t0_s; }

// Truth is checked like every other input (issue 16, item 5): a truth row
// further from the last one kept than the car can drive plus this slack is
// a jump. 1 km: RTK float / INS glitches of metres to hundreds of metres
// are the reference's own noise and stay; "kilometres in one row" (one wild
// row gave a 3,894 km error) is damage.
constexpr double kTruthJumpSlackM = 1000.0;

// Distance in metres between two nearby points (equirectangular; within
// 1 % for the jumps it judges).
double ApproxDistanceM(double lat_a, double lon_a, double lat_b, double lon_b) {
  constexpr double kEarthRadiusM = 6371000.0;
  constexpr double kDeg = M_PI / 180.0;
  double dlon = std::fabs(lon_b - lon_a);
  if (dlon > 180.0) dlon = 360.0 - dlon;  // across the antimeridian
  const double x =
      dlon * kDeg * std::cos(0.5 * (lat_a + lat_b) * kDeg) * kEarthRadiusM;
  const double y = (lat_b - lat_a) * kDeg * kEarthRadiusM;
  return std::hypot(x, y);
}

// True if truth row b is further from a than the car can go in the time
// between them (kMaxSpeedMps) plus kTruthJumpSlackM. Other rows never jump.
template <typename T>
bool FarPositionJump(const T&, const T&) {
  return false;
}
template <>
bool FarPositionJump(const TruthSample& a, const TruthSample& b) {
  return ApproxDistanceM(a.lat_deg, a.lon_deg, b.lat_deg, b.lon_deg) >
         kTruthJumpSlackM + kMaxSpeedMps * std::fabs(b.t_s - a.t_s);
}

// One parsed row; is_row false for a gnss.csv row with mode < 2 (ordered in
// time, but not a fix).
template <typename T>
struct ParsedRow {
  T value;
  bool is_row = true;
  int line = 0;
};

// The rows of one file as a reader keeps them: parse's checks, the bad-row
// policy, and one row of look-ahead after a far jump (kFarTimeJumpS forward
// in time, or a truth row kilometres away): the jumping row is held until
// the next good row shows whether it was a real gap (kept) or the one row
// out of place (the bad row, named by its own line). The batch readers and
// the row stream both read through it, so they keep the same rows.
template <typename T>
class RowPuller {
 public:
  // parse(T*, bool* is_row) -> Status reads and checks csv's current row
  // against *order (the last row kept). False at the end of the file or on
  // an error (*status set).
  template <typename Parse>
  bool Next(CsvReader* csv, BadRowSink* bad_rows, TimeOrder* order,
            const Parse& parse, ParsedRow<T>* out, Status* status) {
    *status = Status::Ok();
    if (ready_) {
      *out = *ready_;
      ready_.reset();
      return true;
    }
    if (eof_) return false;
    while (csv->Next(status, bad_rows)) {
      ParsedRow<T> row;
      row.line = csv->line();
      Status st = parse(&row.value, &row.is_row);
      if (!st.ok()) {
        *status = bad_rows->Reject(st);
        if (!status->ok()) return false;
        continue;
      }
      if (held_) {
        const Status wild = HeldIsWild(*csv, row);
        if (!wild.ok()) {
          // The held row is the bad one; this row was checked against the
          // last row kept and is judged afresh below.
          held_.reset();
          *status = bad_rows->Reject(wild);
          if (!status->ok()) return false;
        } else {
          // A real gap: keep the held row, then check this one against it.
          const ParsedRow<T> h = *held_;
          held_.reset();
          Keep(h, order);
          *out = h;
          st = parse(&row.value, &row.is_row);
          if (!st.ok()) {
            *status = bad_rows->Reject(st);
            return status->ok();  // the held row goes out either way
          }
          if (IsJump(row)) {
            held_ = row;
          } else {
            Keep(row, order);
            ready_ = row;
          }
          return true;
        }
      }
      if (IsJump(row)) {
        held_ = row;
        continue;
      }
      Keep(row, order);
      *out = row;
      return true;
    }
    eof_ = true;
    if (!status->ok()) return false;
    if (held_) {  // the last row: nothing says it is out of place
      Keep(*held_, order);
      *out = *held_;
      held_.reset();
      return true;
    }
    return false;
  }

  void set_time_column(const std::string& name) { time_column_ = name; }

 private:
  bool IsJump(const ParsedRow<T>& row) const {
    if (!last_) return false;
    return IsFarForwardJump(RowTime(last_->value), RowTime(row.value)) ||
           (row.is_row && last_->is_row &&
            FarPositionJump(last_->value, row.value));
  }

  // DataError naming the held row if `next` shows it out of place.
  Status HeldIsWild(const CsvReader& csv, const ParsedRow<T>& next) const {
    const ParsedRow<T>& h = *held_;
    const double t_last = RowTime(last_->value), t_h = RowTime(h.value),
                 t_next = RowTime(next.value);
    if (IsFarForwardJump(t_last, t_h) && t_next < t_h) {
      return DataError(FormatLocation(
          csv.path(), h.line, time_column_,
          WildTimeReason(t_last, last_->line, t_h, t_next, next.line)));
    }
    if (h.is_row && next.is_row && last_->is_row &&
        FarPositionJump(last_->value, h.value) &&
        !FarPositionJump(last_->value, next.value)) {
      return DataError(FormatLocation(csv.path(), h.line, "lat/lon",
                                      PositionJumpReason(h, next)));
    }
    return Status::Ok();
  }

  std::string PositionJumpReason(const ParsedRow<T>& h,
                                 const ParsedRow<T>& next) const;

  void Keep(const ParsedRow<T>& row, TimeOrder* order) {
    order->Keep(RowTime(row.value), row.line);
    last_ = row;
  }

  std::string time_column_ = "t";
  std::optional<ParsedRow<T>> last_, held_, ready_;
  bool eof_ = false;
};

template <typename T>
std::string RowPuller<T>::PositionJumpReason(const ParsedRow<T>&,
                                             const ParsedRow<T>&) const {
  return "position jump";  // only truth rows jump in position
}

template <>
std::string RowPuller<TruthSample>::PositionJumpReason(
    const ParsedRow<TruthSample>& h, const ParsedRow<TruthSample>& next) const {
  const TruthSample& a = last_->value;
  const double d =
      ApproxDistanceM(a.lat_deg, a.lon_deg, h.value.lat_deg, h.value.lon_deg);
  return "position jumps " + FormatNumber(d / 1000.0) + " km in " +
         FormatNumber(h.value.t_s - a.t_s) + " s from the row at line " +
         std::to_string(last_->line) + " and the next row (line " +
         std::to_string(next.line) + ") is back: a wild truth row";
}

// Reads every row with parse_row; a bad row stops the read or, with
// --bad_rows=skip, is skipped without moving the time order.
template <typename T, typename Parse>
Status ReadRows(CsvReader* csv, BadRowSink* bad_rows, TimeOrder* order,
                const Parse& parse_row, std::vector<T>* out,
                std::vector<std::string>* notes,
                const std::string& time_column = "t") {
  RowPuller<T> puller;
  puller.set_time_column(time_column);
  auto parse = [&](T* s, bool* is_row) {
    *is_row = true;
    return parse_row(s);
  };
  ParsedRow<T> row;
  Status status;
  while (puller.Next(csv, bad_rows, order, parse, &row, &status))
    out->push_back(row.value);
  PGLOC_RETURN_IF_ERROR(status);
  return FinishFile(*csv, *bad_rows, out->empty(), notes);
}

// A time no log holds (issue 16, item 6), before the order check.
Status CheckTime(const CsvReader& csv, int t_col, double t) {
  const std::string why = AbsurdTimeReason(t);
  if (why.empty()) return Status::Ok();
  return csv.ErrorAt(t_col, why);
}

Status CheckLatLon(const CsvReader& csv, int lat_col, double lat, int lon_col,
                   double lon) {
  if (std::fabs(lat) > 90.0) {
    return csv.ErrorAt(lat_col, "latitude outside [-90, 90]: " +
                                    QuoteForMessage(csv.Field(lat_col)));
  }
  if (std::fabs(lon) > 180.0) {
    return csv.ErrorAt(lon_col, "longitude outside [-180, 180]: " +
                                    QuoteForMessage(csv.Field(lon_col)));
  }
  return Status::Ok();
}

// Optional expected error: must be > 0 when given.
Status OptionalPositive(const CsvReader& csv, int col, double* out) {
  PGLOC_ASSIGN_OR_RETURN(std::optional<double> v, csv.OptionalDouble(col));
  if (!v.has_value()) return Status::Ok();
  if (!(*v > 0.0)) {
    return csv.ErrorAt(col, "expected error must be > 0, got " +
                                QuoteForMessage(csv.Field(col)));
  }
  *out = *v;
  return Status::Ok();
}

// can.csv's columns and row checks, shared by ReadCan and the row stream.
struct CanColumns {
  int t = -1, speed = -1, yaw = -1;
};

Status FindCanColumns(const CsvReader& csv, CanColumns* c) {
  PGLOC_ASSIGN_OR_RETURN(int t_col, csv.RequireColumn("t"));
  PGLOC_ASSIGN_OR_RETURN(int speed_col, csv.RequireColumn("speed"));
  PGLOC_ASSIGN_OR_RETURN(int yaw_col, csv.RequireColumn("yaw_rate"));
  *c = {t_col, speed_col, yaw_col};
  return Status::Ok();
}

Status ParseCanRow(const CsvReader& csv, const CanColumns& c,
                   const TimeOrder& order, CanSample* s) {
  PGLOC_ASSIGN_OR_RETURN(double t, csv.Double(c.t));
  PGLOC_RETURN_IF_ERROR(CheckTime(csv, c.t, t));
  PGLOC_RETURN_IF_ERROR(order.Check(csv, c.t, t, false));
  PGLOC_ASSIGN_OR_RETURN(double speed, csv.Double(c.speed));
  if (speed < kMinSpeedMps || speed > kMaxSpeedMps) {
    return csv.ErrorAt(c.speed, "speed outside [-20, 100] m/s: " +
                                    QuoteForMessage(csv.Field(c.speed)));
  }
  PGLOC_ASSIGN_OR_RETURN(double yaw, csv.Double(c.yaw));
  if (std::fabs(yaw) > kMaxYawRateRadps) {
    return csv.ErrorAt(c.yaw, "yaw rate outside [-5, 5] rad/s: " +
                                  QuoteForMessage(csv.Field(c.yaw)));
  }
  s->t_s = t;
  s->speed_mps = speed;
  s->yaw_rate_radps = yaw;
  return Status::Ok();
}

Status ReadCan(const std::string& path, BadRowSink* bad_rows,
               std::vector<CanSample>* out, std::vector<std::string>* notes) {
  PGLOC_ASSIGN_OR_RETURN(CsvReader csv, CsvReader::Open(path));
  CanColumns cols;
  PGLOC_RETURN_IF_ERROR(FindCanColumns(csv, &cols));
  TimeOrder order;
  auto parse_row = [&](CanSample* s) -> Status {
    return ParseCanRow(csv, cols, order, s);
  };
  return ReadRows(&csv, bad_rows, &order, parse_row, out, notes);
}

// gnss.csv's columns and row checks, shared by ReadGnssCsv and the row
// stream.
struct GnssColumns {
  int t = -1, lat = -1, lon = -1;
  int alt = -1, epx = -1, epy = -1, epv = -1, mode = -1, ns = -1;
};

Status FindGnssColumns(const CsvReader& csv, GnssColumns* c) {
  PGLOC_ASSIGN_OR_RETURN(int t_col, csv.RequireColumn("t"));
  PGLOC_ASSIGN_OR_RETURN(int lat_col, csv.RequireColumn("lat"));
  PGLOC_ASSIGN_OR_RETURN(int lon_col, csv.RequireColumn("lon"));
  c->t = t_col;
  c->lat = lat_col;
  c->lon = lon_col;
  c->alt = csv.ColumnIndex("alt");
  c->epx = csv.ColumnIndex("epx");
  c->epy = csv.ColumnIndex("epy");
  c->epv = csv.ColumnIndex("epv");
  c->mode = csv.ColumnIndex("mode");
  c->ns = csv.ColumnIndex("ns");
  return Status::Ok();
}

// Reads the current row into *fix; *is_fix false for a row with mode < 2.
Status ParseGnssRow(const CsvReader& csv_ref, const GnssColumns& c,
                    const TimeOrder& order, GnssFix* fix, bool* is_fix) {
  // The names of ReadGnssCsv's former lambda, so its body reads as before.
  const CsvReader* csv = &csv_ref;
  const int* t_col = &c.t;
  const int* lat_col = &c.lat;
  const int* lon_col = &c.lon;
  const int alt_col = c.alt, epx_col = c.epx, epy_col = c.epy, epv_col = c.epv,
            mode_col = c.mode, ns_col = c.ns;
  PGLOC_ASSIGN_OR_RETURN(double t, csv->Double(*t_col));
  PGLOC_RETURN_IF_ERROR(CheckTime(*csv, *t_col, t));
  PGLOC_RETURN_IF_ERROR(order.Check(*csv, *t_col, t, true));
  fix->t_s = t;
  fix->line = csv->line();
  *is_fix = true;
  PGLOC_ASSIGN_OR_RETURN(std::optional<int> mode, csv->OptionalInt(mode_col));
  if (mode.has_value()) {
    if (*mode < 0 || *mode > 3) {
      return csv->ErrorAt(mode_col, "gpsd mode must be 0, 1, 2 or 3, got " +
                                        QuoteForMessage(csv->Field(mode_col)));
    }
    fix->mode = *mode;
    if (fix->mode < 2) {  // not a fix; lat/lon may be empty
      *is_fix = false;
      return Status::Ok();
    }
  }
  PGLOC_ASSIGN_OR_RETURN(double lat, csv->Double(*lat_col));
  PGLOC_ASSIGN_OR_RETURN(double lon, csv->Double(*lon_col));
  PGLOC_RETURN_IF_ERROR(CheckLatLon(*csv, *lat_col, lat, *lon_col, lon));
  fix->lat_deg = lat;
  fix->lon_deg = lon;
  PGLOC_ASSIGN_OR_RETURN(std::optional<double> alt,
                         csv->OptionalDouble(alt_col));
  if (alt.has_value()) fix->alt_m = *alt;
  PGLOC_RETURN_IF_ERROR(OptionalPositive(*csv, epx_col, &fix->epx_m));
  PGLOC_RETURN_IF_ERROR(OptionalPositive(*csv, epy_col, &fix->epy_m));
  PGLOC_RETURN_IF_ERROR(OptionalPositive(*csv, epv_col, &fix->epv_m));
  PGLOC_ASSIGN_OR_RETURN(std::optional<int> ns, csv->OptionalInt(ns_col));
  if (ns.has_value()) {
    if (*ns < 0) {
      return csv->ErrorAt(ns_col, "number of satellites must be >= 0, got " +
                                      QuoteForMessage(csv->Field(ns_col)));
    }
    fix->num_satellites = *ns;
  }
  return Status::Ok();
}

Status ReadGnssCsv(const std::string& path, BadRowSink* bad_rows,
                   std::vector<GnssFix>* out, std::vector<std::string>* notes) {
  PGLOC_ASSIGN_OR_RETURN(CsvReader csv, CsvReader::Open(path));
  GnssColumns cols;
  PGLOC_RETURN_IF_ERROR(FindGnssColumns(csv, &cols));
  TimeOrder order;
  int no_fix_rows = 0;
  auto parse_row = [&](GnssFix* fix, bool* is_fix) -> Status {
    *fix = GnssFix();
    return ParseGnssRow(csv, cols, order, fix, is_fix);
  };
  RowPuller<GnssFix> puller;
  puller.set_time_column(csv.header()[cols.t]);
  ParsedRow<GnssFix> row;
  Status status;
  while (puller.Next(&csv, bad_rows, &order, parse_row, &row, &status)) {
    if (row.is_row) {
      out->push_back(row.value);
    } else {
      ++no_fix_rows;
    }
  }
  PGLOC_RETURN_IF_ERROR(status);
  if (out->empty() && no_fix_rows == 0) {
    return FinishFile(csv, *bad_rows, true, notes);
  }
  if (out->empty()) {
    return DataError(
        FormatLocation(path, 0, "mode",
                       "file has no fixes: all " + std::to_string(no_fix_rows) +
                           " rows have mode < 2" +
                           (bad_rows->count() > 0
                                ? " (and " + std::to_string(bad_rows->count()) +
                                      " bad rows were skipped)"
                                : std::string())));
  }
  PGLOC_RETURN_IF_ERROR(FinishFile(csv, *bad_rows, false, notes));
  if (no_fix_rows > 0) {
    notes->push_back(path + ": skipped " + std::to_string(no_fix_rows) +
                     " rows with mode < 2 (no fix)");
  }
  return Status::Ok();
}

// An rtk.csv that is there but not a file (a directory, a FIFO) is an
// error, not a drive without truth (which would be scored as nothing).
Status CheckTruthIsAFile(const std::string& rtk) {
  std::error_code ec;
  const auto st = std::filesystem::status(rtk, ec);
  if (ec || !std::filesystem::exists(st) ||
      std::filesystem::is_regular_file(st)) {
    return Status::Ok();
  }
  return IoError(rtk + ": is " +
                 (std::filesystem::is_directory(st) ? "a directory"
                  : std::filesystem::is_fifo(st)    ? "a FIFO"
                                                    : "not a regular file") +
                 ", expected the truth CSV (or no rtk.csv at all)");
}

// rtk.csv's columns and row checks, shared by ReadRtk and the row stream.
struct TruthColumns {
  int t = -1, lat = -1, lon = -1, alt = -1;
};

Status FindTruthColumns(const CsvReader& csv, TruthColumns* c) {
  PGLOC_ASSIGN_OR_RETURN(int t_col, csv.RequireColumn("t"));
  PGLOC_ASSIGN_OR_RETURN(int lat_col, csv.RequireColumn("lat"));
  PGLOC_ASSIGN_OR_RETURN(int lon_col, csv.RequireColumn("lon"));
  *c = {t_col, lat_col, lon_col, csv.ColumnIndex("alt")};
  return Status::Ok();
}

Status ParseTruthRow(const CsvReader& csv, const TruthColumns& c,
                     const TimeOrder& order, TruthSample* s) {
  PGLOC_ASSIGN_OR_RETURN(double t, csv.Double(c.t));
  PGLOC_RETURN_IF_ERROR(CheckTime(csv, c.t, t));
  PGLOC_RETURN_IF_ERROR(order.Check(csv, c.t, t, false));
  PGLOC_ASSIGN_OR_RETURN(double lat, csv.Double(c.lat));
  PGLOC_ASSIGN_OR_RETURN(double lon, csv.Double(c.lon));
  PGLOC_RETURN_IF_ERROR(CheckLatLon(csv, c.lat, lat, c.lon, lon));
  PGLOC_ASSIGN_OR_RETURN(std::optional<double> alt, csv.OptionalDouble(c.alt));
  s->t_s = t;
  s->lat_deg = lat;
  s->lon_deg = lon;
  s->line = csv.line();
  if (alt.has_value()) s->alt_m = *alt;
  return Status::Ok();
}

Status ReadRtk(const std::string& path, BadRowSink* bad_rows,
               std::vector<TruthSample>* out, std::vector<std::string>* notes) {
  PGLOC_ASSIGN_OR_RETURN(CsvReader csv, CsvReader::Open(path));
  TruthColumns cols;
  PGLOC_RETURN_IF_ERROR(FindTruthColumns(csv, &cols));
  TimeOrder order;
  auto parse_row = [&](TruthSample* s) -> Status {
    return ParseTruthRow(csv, cols, order, s);
  };
  return ReadRows(&csv, bad_rows, &order, parse_row, out, notes);
}

// vo.csv: t0, t1, dx, dy, dyaw required, valid and inliers optional.
Status ReadVoRows(const std::string& path, BadRowSink* bad_rows,
                  std::vector<VoMotion>* out, std::vector<std::string>* notes) {
  PGLOC_ASSIGN_OR_RETURN(CsvReader csv, CsvReader::Open(path));
  int cols[5];
  const char* names[5] = {"t0", "t1", "dx", "dy", "dyaw"};
  for (int i = 0; i < 5; ++i) {
    PGLOC_ASSIGN_OR_RETURN(int c, csv.RequireColumn(names[i]));
    cols[i] = c;
  }
  const int valid_col = csv.ColumnIndex("valid");
  const int inliers_col = csv.ColumnIndex("inliers");
  TimeOrder order;
  auto parse_row = [&](VoMotion* m) -> Status {
    double v[5];
    for (int i = 0; i < 5; ++i) {
      PGLOC_ASSIGN_OR_RETURN(double d, csv.Double(cols[i]));
      v[i] = d;
    }
    PGLOC_RETURN_IF_ERROR(CheckTime(csv, cols[0], v[0]));
    PGLOC_RETURN_IF_ERROR(CheckTime(csv, cols[1], v[1]));
    PGLOC_RETURN_IF_ERROR(order.Check(csv, cols[0], v[0], true));
    if (!(v[1] > v[0])) {
      return csv.ErrorAt(cols[1], "t1 must be after t0, got " +
                                      QuoteForMessage(csv.Field(cols[1])));
    }
    if (std::fabs(v[2]) > 1e3 || std::fabs(v[3]) > 1e3) {
      return csv.ErrorAt(std::fabs(v[2]) > 1e3 ? cols[2] : cols[3],
                         "motion over 1 km between two frames");
    }
    if (std::fabs(v[4]) > 2.0 * M_PI) {
      return csv.ErrorAt(
          cols[4], "|dyaw| over 2 pi: " + QuoteForMessage(csv.Field(cols[4])));
    }
    m->t0_s = v[0];
    m->t1_s = v[1];
    m->dx_m = v[2];
    m->dy_m = v[3];
    m->dyaw_rad = v[4];
    if (valid_col >= 0) {
      PGLOC_ASSIGN_OR_RETURN(std::optional<double> f,
                             csv.OptionalDouble(valid_col));
      if (f.has_value()) {
        if (*f != 0.0 && *f != 1.0) {
          return csv.ErrorAt(valid_col,
                             "valid must be 0 or 1, got " +
                                 QuoteForMessage(csv.Field(valid_col)));
        }
        m->valid = *f == 1.0;
      }
    }
    if (inliers_col >= 0) {
      PGLOC_ASSIGN_OR_RETURN(std::optional<double> f,
                             csv.OptionalDouble(inliers_col));
      if (f.has_value()) {
        if (*f < 0.0 || *f != std::floor(*f)) {
          return csv.ErrorAt(inliers_col,
                             "inliers must be a count >= 0, got " +
                                 QuoteForMessage(csv.Field(inliers_col)));
        }
        // An int holds it (a larger count is no RANSAC inlier count).
        if (*f > 2147483647.0) {
          return csv.ErrorAt(inliers_col,
                             "inliers count too large for an int, got " +
                                 QuoteForMessage(csv.Field(inliers_col)));
        }
        m->inliers = static_cast<int>(*f);
      }
    }
    return Status::Ok();
  };
  return ReadRows(&csv, bad_rows, &order, parse_row, out, notes,
                  csv.header()[cols[0]]);
}

}  // namespace

Status ReadVoCsv(const std::string& path, const BadRowPolicy& policy,
                 Drive* drive) {
  if (!IsRegularFile(path)) return NotFoundError(path + ": vo file not found");
  drive->vo.clear();
  BadRowSink bad_rows(policy, &drive->skipped);
  return ReadVoRows(path, &bad_rows, &drive->vo, &drive->notes);
}

bool PglocReadOptions::IsValid(std::string* error) const {
  auto bad = [error](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!std::isfinite(default_epx_m) || default_epx_m <= 0.0) {
    return bad("default_epx_m must be finite and > 0, got " +
               FormatNumber(default_epx_m));
  }
  if (!std::isfinite(default_epy_m) || default_epy_m <= 0.0) {
    return bad("default_epy_m must be finite and > 0, got " +
               FormatNumber(default_epy_m));
  }
  return bad_rows.IsValid(error);
}

StatusOr<Drive> ReadPglocDrive(const std::string& folder,
                               const PglocReadOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgumentError(why);
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    return NotFoundError(folder + ": drive folder not found");
  }

  Drive drive;
  drive.source = folder;
  const std::string yaml = JoinPath(folder, "dataset.yaml");
  if (IsRegularFile(yaml)) PGLOC_RETURN_IF_ERROR(ReadDatasetYaml(yaml, &drive));
  if (drive.name.empty()) drive.name = FolderBaseName(folder);

  const std::string can = JoinPath(folder, "can.csv");
  if (!IsRegularFile(can)) {
    return NotFoundError(can + ": required file can.csv not found");
  }
  BadRowSink can_bad_rows(options.bad_rows, &drive.skipped);
  PGLOC_RETURN_IF_ERROR(ReadCan(can, &can_bad_rows, &drive.can, &drive.notes));

  const std::string gnss_csv = JoinPath(folder, "gnss.csv");
  const std::string gnss_json = JoinPath(folder, "gnss.json");
  std::string gnss_file;
  if (IsRegularFile(gnss_csv)) {
    gnss_file = gnss_csv;
    BadRowSink gnss_bad_rows(options.bad_rows, &drive.skipped);
    PGLOC_RETURN_IF_ERROR(
        ReadGnssCsv(gnss_csv, &gnss_bad_rows, &drive.gnss, &drive.notes));
    if (IsRegularFile(gnss_json)) {
      drive.notes.push_back(gnss_json + ": ignored, gnss.csv is used");
    }
  } else if (IsRegularFile(gnss_json)) {
    gnss_file = gnss_json;
    PGLOC_RETURN_IF_ERROR(ReadGpsdJson(gnss_json, &drive.gnss, &drive.notes,
                                       options.bad_rows, &drive.skipped));
  } else {
    return NotFoundError(gnss_csv +
                         ": required file gnss.csv (or gnss.json) not found");
  }

  drive.gnss_path = gnss_file;
  int defaulted = 0;
  for (GnssFix& fix : drive.gnss) {
    if (std::isfinite(fix.hdop)) continue;  // the run's UERE x HDOP applies
    bool used_default = false;
    if (std::isnan(fix.epx_m)) {
      fix.epx_m = options.default_epx_m;
      used_default = true;
    }
    if (std::isnan(fix.epy_m)) {
      fix.epy_m = options.default_epy_m;
      used_default = true;
    }
    if (used_default) {
      ++defaulted;
      fix.sigma_source = "default";
    }
  }
  if (defaulted > 0) {
    drive.notes.push_back(
        gnss_file + ": epx/epy not given for " + std::to_string(defaulted) +
        " of " + std::to_string(drive.gnss.size()) +
        " fixes; using the default " + FormatNumber(options.default_epx_m) +
        " m east / " + FormatNumber(options.default_epy_m) + " m north (95 %)");
  }

  const std::string rtk = JoinPath(folder, "rtk.csv");
  PGLOC_RETURN_IF_ERROR(CheckTruthIsAFile(rtk));
  if (IsRegularFile(rtk)) {
    drive.truth_path = rtk;
    BadRowSink rtk_bad_rows(options.bad_rows, &drive.skipped);
    PGLOC_RETURN_IF_ERROR(
        ReadRtk(rtk, &rtk_bad_rows, &drive.truth, &drive.notes));
  }
  const std::string vo = JoinPath(folder, "vo.csv");
  if (IsRegularFile(vo)) {
    BadRowSink vo_bad_rows(options.bad_rows, &drive.skipped);
    PGLOC_RETURN_IF_ERROR(
        ReadVoRows(vo, &vo_bad_rows, &drive.vo, &drive.notes));
  }
  return drive;
}

// One CSV file of a drive read row by row with a row parser (ReadRows'
// loop, one row per call).
struct PglocDriveStream::Impl {
  struct File {
    std::optional<CsvReader> csv;
    SkippedRows skipped;
    std::unique_ptr<BadRowSink> bad_rows;
    TimeOrder order;
    std::vector<std::string> notes;
    int rows = 0;
    bool done = false;
  };
  Drive info;  // name, source, utm_zone (and dataset.yaml's notes)
  PglocReadOptions options;
  File can, gnss, rtk;
  RowPuller<CanSample> can_rows;
  RowPuller<GnssFix> gnss_rows;
  RowPuller<TruthSample> rtk_rows;
  CanColumns can_cols;
  GnssColumns gnss_cols;
  TruthColumns rtk_cols;
  std::string gnss_file;
  bool gnss_json_ignored = false;
  bool has_truth = false;
  int no_fix_rows = 0;
  int defaulted = 0;

  Status OpenFile(const std::string& path, File* f) {
    PGLOC_ASSIGN_OR_RETURN(CsvReader csv, CsvReader::Open(path));
    f->csv.emplace(std::move(csv));
    f->bad_rows = std::make_unique<BadRowSink>(options.bad_rows, &f->skipped);
    return Status::Ok();
  }

  // ReadRows for one row: false at the end (FinishFile's checks in
  // *status) or on an error.
  template <typename T, typename Parse>
  bool Next(File* f, RowPuller<T>* puller, const Parse& parse_row, T* out,
            Status* status) {
    *status = Status::Ok();
    if (f->done) return false;
    auto parse = [&](T* s, bool* is_row) {
      *is_row = true;
      return parse_row(s);
    };
    ParsedRow<T> row;
    if (puller->Next(&*f->csv, f->bad_rows.get(), &f->order, parse, &row,
                     status)) {
      *out = row.value;
      ++f->rows;
      return true;
    }
    f->done = true;
    if (!status->ok()) return false;
    *status = FinishFile(*f->csv, *f->bad_rows, f->rows == 0, &f->notes);
    return false;
  }
};

PglocDriveStream::PglocDriveStream() : impl_(std::make_unique<Impl>()) {}
PglocDriveStream::~PglocDriveStream() = default;

StatusOr<std::unique_ptr<PglocDriveStream>> PglocDriveStream::Open(
    const std::string& folder, const PglocReadOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgumentError(why);
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    return NotFoundError(folder + ": drive folder not found");
  }
  std::unique_ptr<PglocDriveStream> s(new PglocDriveStream());
  Impl& m = *s->impl_;
  m.options = options;
  m.info.source = folder;
  const std::string yaml = JoinPath(folder, "dataset.yaml");
  if (IsRegularFile(yaml))
    PGLOC_RETURN_IF_ERROR(ReadDatasetYaml(yaml, &m.info));
  if (m.info.name.empty()) m.info.name = FolderBaseName(folder);

  const std::string can = JoinPath(folder, "can.csv");
  if (!IsRegularFile(can)) {
    return NotFoundError(can + ": required file can.csv not found");
  }
  PGLOC_RETURN_IF_ERROR(m.OpenFile(can, &m.can));
  PGLOC_RETURN_IF_ERROR(FindCanColumns(*m.can.csv, &m.can_cols));

  const std::string gnss_csv = JoinPath(folder, "gnss.csv");
  const std::string gnss_json = JoinPath(folder, "gnss.json");
  if (IsRegularFile(gnss_csv)) {
    m.gnss_file = gnss_csv;
    PGLOC_RETURN_IF_ERROR(m.OpenFile(gnss_csv, &m.gnss));
    PGLOC_RETURN_IF_ERROR(FindGnssColumns(*m.gnss.csv, &m.gnss_cols));
    m.gnss_rows.set_time_column(m.gnss.csv->header()[m.gnss_cols.t]);
    m.gnss_json_ignored = IsRegularFile(gnss_json);
  } else if (IsRegularFile(gnss_json)) {
    return InvalidArgumentError(gnss_json +
                                ": gpsd logs are not streamed; convert to "
                                "gnss.csv or run without --stream");
  } else {
    return NotFoundError(gnss_csv +
                         ": required file gnss.csv (or gnss.json) not found");
  }
  const std::string rtk = JoinPath(folder, "rtk.csv");
  PGLOC_RETURN_IF_ERROR(CheckTruthIsAFile(rtk));
  if (IsRegularFile(rtk)) {
    m.has_truth = true;
    PGLOC_RETURN_IF_ERROR(m.OpenFile(rtk, &m.rtk));
    PGLOC_RETURN_IF_ERROR(FindTruthColumns(*m.rtk.csv, &m.rtk_cols));
  }
  return s;
}

const std::string& PglocDriveStream::name() const { return impl_->info.name; }
const std::string& PglocDriveStream::source() const {
  return impl_->info.source;
}
const std::optional<std::string>& PglocDriveStream::utm_zone() const {
  return impl_->info.utm_zone;
}
bool PglocDriveStream::has_truth() const { return impl_->has_truth; }
const std::string& PglocDriveStream::gnss_path() const {
  return impl_->gnss_file;
}
std::string PglocDriveStream::truth_path() const {
  return JoinPath(impl_->info.source, "rtk.csv");
}

bool PglocDriveStream::NextCan(CanSample* sample, Status* status) {
  Impl& m = *impl_;
  auto parse = [&](CanSample* s) {
    return ParseCanRow(*m.can.csv, m.can_cols, m.can.order, s);
  };
  return m.Next(&m.can, &m.can_rows, parse, sample, status);
}

bool PglocDriveStream::NextFix(GnssFix* fix, Status* status) {
  Impl& m = *impl_;
  *status = Status::Ok();
  Impl::File& f = m.gnss;
  if (f.done) return false;
  // ReadGnssCsv's loop, one fix per call.
  auto parse = [&](GnssFix* out, bool* is_fix) -> Status {
    *out = GnssFix();
    return ParseGnssRow(*f.csv, m.gnss_cols, f.order, out, is_fix);
  };
  ParsedRow<GnssFix> row;
  while (m.gnss_rows.Next(&*f.csv, f.bad_rows.get(), &f.order, parse, &row,
                          status)) {
    GnssFix row_fix = row.value;
    if (!row.is_row) {
      ++m.no_fix_rows;
      continue;
    }
    ++f.rows;
    // ReadPglocDrive's defaults for a fix without epx / epy.
    bool used_default = false;
    if (std::isnan(row_fix.epx_m)) {
      row_fix.epx_m = m.options.default_epx_m;
      used_default = true;
    }
    if (std::isnan(row_fix.epy_m)) {
      row_fix.epy_m = m.options.default_epy_m;
      used_default = true;
    }
    if (used_default) {
      ++m.defaulted;
      row_fix.sigma_source = "default";
    }
    *fix = row_fix;
    return true;
  }
  f.done = true;
  if (!status->ok()) return false;
  const std::string& path = m.gnss_file;
  if (f.rows == 0 && m.no_fix_rows == 0) {
    *status = FinishFile(*f.csv, *f.bad_rows, true, &f.notes);
    return false;
  }
  if (f.rows == 0) {
    *status = DataError(FormatLocation(
        path, 0, "mode",
        "file has no fixes: all " + std::to_string(m.no_fix_rows) +
            " rows have mode < 2" +
            (f.bad_rows->count() > 0
                 ? " (and " + std::to_string(f.bad_rows->count()) +
                       " bad rows were skipped)"
                 : std::string())));
    return false;
  }
  *status = FinishFile(*f.csv, *f.bad_rows, false, &f.notes);
  if (!status->ok()) return false;
  if (m.no_fix_rows > 0) {
    f.notes.push_back(path + ": skipped " + std::to_string(m.no_fix_rows) +
                      " rows with mode < 2 (no fix)");
  }
  return false;
}

bool PglocDriveStream::NextTruth(TruthSample* sample, Status* status) {
  Impl& m = *impl_;
  if (!m.has_truth) {
    *status = Status::Ok();
    return false;
  }
  auto parse = [&](TruthSample* s) {
    return ParseTruthRow(*m.rtk.csv, m.rtk_cols, m.rtk.order, s);
  };
  return m.Next(&m.rtk, &m.rtk_rows, parse, sample, status);
}

void PglocDriveStream::Finish(std::vector<std::string>* notes,
                              SkippedRows* skipped) const {
  const Impl& m = *impl_;
  for (const auto& n : m.info.notes) notes->push_back(n);
  for (const auto& n : m.can.notes) notes->push_back(n);
  for (const auto& n : m.gnss.notes) notes->push_back(n);
  if (m.gnss_json_ignored) {
    notes->push_back(JoinPath(m.info.source, "gnss.json") +
                     ": ignored, gnss.csv is used");
  }
  if (m.defaulted > 0) {
    notes->push_back(
        m.gnss_file + ": epx/epy not given for " + std::to_string(m.defaulted) +
        " of " + std::to_string(m.gnss.rows) + " fixes; using the default " +
        FormatNumber(m.options.default_epx_m) + " m east / " +
        FormatNumber(m.options.default_epy_m) + " m north (95 %)");
  }
  if (m.has_truth)
    for (const auto& n : m.rtk.notes) notes->push_back(n);
  // One list over the files in ReadPglocDrive's reading order, with its cap.
  for (const Impl::File* f : {&m.can, &m.gnss, &m.rtk}) {
    skipped->count += f->skipped.count;
    for (const auto& row : f->skipped.listed) {
      if (static_cast<int>(skipped->listed.size()) <
          m.options.bad_rows.max_listed)
        skipped->listed.push_back(row);
    }
  }
}

}  // namespace pgloc
