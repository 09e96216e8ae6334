#include "io/text/column_map.h"

#include <cmath>
#include <optional>
#include <string_view>

#include "common/angles.h"
#include "io/text/csv_table.h"
#include "io/text/format_util.h"

namespace pgloc {
namespace {

enum class Kind { kTime, kSpeed, kRate, kAngle, kLength, kCount };

struct UnitInfo {
  Unit unit;
  const char* name;
  Kind kind;
  double scale;  // to the pgloc unit of its kind
};

constexpr double kMile = 1609.344;

const UnitInfo kUnits[] = {
    {Unit::kSecond, "s", Kind::kTime, 1.0},
    {Unit::kMillisecond, "ms", Kind::kTime, 1e-3},
    {Unit::kMicrosecond, "us", Kind::kTime, 1e-6},
    {Unit::kNanosecond, "ns", Kind::kTime, 1e-9},
    {Unit::kMeterPerSecond, "m/s", Kind::kSpeed, 1.0},
    {Unit::kKilometerPerHour, "km/h", Kind::kSpeed, 1.0 / 3.6},
    {Unit::kMilePerHour, "mph", Kind::kSpeed, kMile / 3600.0},
    {Unit::kKnot, "kn", Kind::kSpeed, 1852.0 / 3600.0},
    {Unit::kRadianPerSecond, "rad/s", Kind::kRate, 1.0},
    {Unit::kDegreePerSecond, "deg/s", Kind::kRate, kPi / 180.0},
    {Unit::kDegree, "deg", Kind::kAngle, 1.0},
    {Unit::kRadian, "rad", Kind::kAngle, 180.0 / kPi},
    {Unit::kMeter, "m", Kind::kLength, 1.0},
    {Unit::kCentimeter, "cm", Kind::kLength, 1e-2},
    {Unit::kMillimeter, "mm", Kind::kLength, 1e-3},
};

struct FieldInfo {
  const char* name;
  Kind kind;
  Unit default_unit;
  bool can;
  bool gnss;
};

const FieldInfo kFields[] = {
    {"t", Kind::kTime, Unit::kSecond, true, true},
    {"speed", Kind::kSpeed, Unit::kMeterPerSecond, true, false},
    {"yaw_rate", Kind::kRate, Unit::kRadianPerSecond, true, false},
    {"lat", Kind::kAngle, Unit::kDegree, false, true},
    {"lon", Kind::kAngle, Unit::kDegree, false, true},
    {"alt", Kind::kLength, Unit::kMeter, false, true},
    {"epx", Kind::kLength, Unit::kMeter, false, true},
    {"epy", Kind::kLength, Unit::kMeter, false, true},
    {"epv", Kind::kLength, Unit::kMeter, false, true},
    {"mode", Kind::kCount, Unit::kNone, false, true},
    {"ns", Kind::kCount, Unit::kNone, false, true},
};

const FieldInfo* FindField(std::string_view name) {
  for (const FieldInfo& f : kFields) {
    if (name == f.name) return &f;
  }
  return nullptr;
}

const UnitInfo* FindUnit(Unit unit) {
  for (const UnitInfo& u : kUnits) {
    if (u.unit == unit) return &u;
  }
  return nullptr;
}

std::string UnitsOfKind(Kind kind) {
  std::string out;
  for (const UnitInfo& u : kUnits) {
    if (u.kind != kind) continue;
    if (!out.empty()) out += ", ";
    out += u.name;
  }
  return out;
}

std::string FieldList(bool can, bool gnss) {
  std::string out;
  for (const FieldInfo& f : kFields) {
    if (!((can && f.can) || (gnss && f.gnss))) continue;
    if (!out.empty()) out += ", ";
    out += f.name;
  }
  return out;
}

ColumnBinding MakeBinding(std::string column, Unit unit, bool negate) {
  ColumnBinding b;
  b.column = std::move(column);
  b.unit = unit;
  b.negate = negate;
  const UnitInfo* info = FindUnit(unit);
  b.scale = (info ? info->scale : 1.0) * (negate ? -1.0 : 1.0);
  return b;
}

// A column of the foreign file with its binding.
struct MappedColumn {
  int col = -1;
  ColumnBinding binding;
};

Status CheckFields(const ColumnMap& map, bool can) {
  for (const auto& [field, binding] : map.fields) {
    const FieldInfo* f = FindField(field);
    if (f == nullptr || (can ? !f->can : !f->gnss)) {
      return InvalidArgumentError("column map: field '" + field +
                                  "' is not a " + (can ? "CAN" : "GNSS") +
                                  " field (expected " + FieldList(can, !can) +
                                  ")");
    }
  }
  return Status::Ok();
}

StatusOr<MappedColumn> Require(const CsvReader& csv, const ColumnMap& map,
                               const std::string& field) {
  MappedColumn m;
  m.binding = map.Get(field);
  StatusOr<int> col = csv.RequireColumn(m.binding.column);
  if (!col.ok()) {
    return DataError(col.status().message() + " (pgloc field '" + field + "')");
  }
  m.col = *col;
  return m;
}

MappedColumn Optional(const CsvReader& csv, const ColumnMap& map,
                      const std::string& field) {
  MappedColumn m;
  m.binding = map.Get(field);
  m.col = csv.ColumnIndex(m.binding.column);
  return m;
}

std::string Converted(const ColumnBinding& b, const std::string& pgloc_unit) {
  if (b.scale == 1.0) return "";
  return " " + pgloc_unit + " after conversion from " + (b.negate ? "-" : "") +
         UnitName(b.unit);
}

StatusOr<double> Value(const CsvReader& csv, const MappedColumn& m) {
  PGLOC_ASSIGN_OR_RETURN(double v, csv.Double(m.col));
  return v * m.binding.scale;
}

StatusOr<std::optional<double>> OptionalValue(const CsvReader& csv,
                                              const MappedColumn& m) {
  PGLOC_ASSIGN_OR_RETURN(std::optional<double> v, csv.OptionalDouble(m.col));
  if (!v.has_value()) return std::optional<double>();
  return std::optional<double>(*v * m.binding.scale);
}

// Checks t against the last row kept (previous, at previous_line); a skipped
// bad row does not move it.
Status CheckTime(const CsvReader& csv, const MappedColumn& m, double t,
                 const std::optional<double>& previous, int previous_line,
                 bool strict) {
  // An absurd time is the bad row, before it can become the last one kept.
  const std::string absurd = AbsurdTimeReason(t);
  if (!absurd.empty()) return csv.ErrorAt(m.col, absurd);
  if (previous.has_value()) {
    if (t < *previous || (strict && t == *previous)) {
      return csv.ErrorAt(
          m.col, std::string(t < *previous ? "time goes backwards: "
                                           : "duplicated timestamp ") +
                     QuoteForMessage(csv.Field(m.col)) +
                     " (previous row at line " + std::to_string(previous_line) +
                     ")");
    }
  }
  return Status::Ok();
}

Status NoRows(const CsvReader& csv) {
  return DataError(FormatLocation(csv.path(), 0, "",
                                  "file has no data rows (header at line " +
                                      std::to_string(csv.header_line()) +
                                      " only)"));
}

}  // namespace

std::string UnitName(Unit unit) {
  const UnitInfo* info = FindUnit(unit);
  return info ? info->name : "";
}

ColumnBinding ColumnMap::Get(const std::string& field) const {
  const auto it = fields.find(field);
  if (it != fields.end()) return it->second;
  const FieldInfo* f = FindField(field);
  return MakeBinding(field, f ? f->default_unit : Unit::kNone, false);
}

StatusOr<ColumnMap> ParseColumnMap(const std::string& spec) {
  ColumnMap map;
  const std::string_view all(spec);
  if (TrimBlanks(all).empty()) {
    return InvalidArgumentError(
        "column map is empty (expected e.g. "
        "'t=timestamp:ms,speed=vel:km/h')");
  }
  size_t start = 0;
  while (start <= all.size()) {
    const size_t comma = all.find(',', start);
    const size_t stop = comma == std::string_view::npos ? all.size() : comma;
    const std::string_view entry = TrimBlanks(all.substr(start, stop - start));
    const std::string quoted = QuoteForMessage(entry);
    auto error = [&](const std::string& why) {
      return InvalidArgumentError("column map entry " + quoted + ": " + why);
    };
    if (entry.empty()) return error("empty entry (two commas in a row?)");
    const size_t eq = entry.find('=');
    if (eq == std::string_view::npos) {
      return error("expected field=column[:unit]");
    }
    const std::string field(TrimBlanks(entry.substr(0, eq)));
    std::string_view rest = TrimBlanks(entry.substr(eq + 1));
    const FieldInfo* f = FindField(field);
    if (f == nullptr) {
      return error("unknown field '" + field +
                   "' (CAN: " + FieldList(true, false) +
                   "; GNSS: " + FieldList(false, true) + ")");
    }
    if (map.fields.count(field) > 0) {
      return error("field '" + field + "' is mapped twice");
    }
    // The unit follows the last ':' ("gyro:z:deg/s" keeps "gyro:z").
    std::string_view column = rest;
    std::string_view unit_text;
    const size_t colon = rest.rfind(':');
    if (colon != std::string_view::npos) {
      column = TrimBlanks(rest.substr(0, colon));
      unit_text = TrimBlanks(rest.substr(colon + 1));
      if (unit_text.empty()) return error("empty unit after ':'");
    }
    bool negate = false;
    if (!column.empty() && column.front() == '-') {
      negate = true;
      column = TrimBlanks(column.substr(1));
    }
    if (column.empty()) return error("empty column name");
    Unit unit = f->default_unit;
    if (!unit_text.empty()) {
      const UnitInfo* found = nullptr;
      for (const UnitInfo& u : kUnits) {
        if (unit_text == u.name) found = &u;
      }
      if (f->kind == Kind::kCount) {
        return error("field '" + field + "' takes no unit");
      }
      if (found == nullptr || found->kind != f->kind) {
        return error((found == nullptr ? "unknown unit '" : "unit '") +
                     std::string(unit_text) +
                     (found == nullptr ? "'" : "' does not fit") +
                     " for field '" + field + "' (expected " +
                     UnitsOfKind(f->kind) + ")");
      }
      unit = found->unit;
    }
    if (negate && f->kind == Kind::kCount) {
      return error("field '" + field + "' cannot be negated");
    }
    map.fields[field] = MakeBinding(std::string(column), unit, negate);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return map;
}

std::string FormatColumnMap(const ColumnMap& map) {
  std::string out;
  for (const auto& [field, b] : map.fields) {
    if (!out.empty()) out += ",";
    out += field + "=" + (b.negate ? "-" : "") + b.column;
    if (b.unit != Unit::kNone) out += ":" + UnitName(b.unit);
  }
  return out;
}

StatusOr<std::vector<CanSample>> ReadCanCsvMapped(const std::string& path,
                                                  const ColumnMap& map,
                                                  const BadRowPolicy& bad_rows,
                                                  SkippedRows* skipped) {
  PGLOC_RETURN_IF_ERROR(CheckFields(map, /*can=*/true));
  PGLOC_RETURN_IF_ERROR(CheckBadRowArgs(bad_rows, skipped));
  PGLOC_ASSIGN_OR_RETURN(CsvReader csv, CsvReader::Open(path));
  PGLOC_ASSIGN_OR_RETURN(MappedColumn t, Require(csv, map, "t"));
  PGLOC_ASSIGN_OR_RETURN(MappedColumn speed, Require(csv, map, "speed"));
  PGLOC_ASSIGN_OR_RETURN(MappedColumn yaw, Require(csv, map, "yaw_rate"));

  std::vector<CanSample> out;
  BadRowSink sink(bad_rows, skipped);
  std::optional<double> previous_t;
  int previous_line = 0;
  auto parse_row = [&](CanSample* s) -> Status {
    PGLOC_ASSIGN_OR_RETURN(double tv, Value(csv, t));
    PGLOC_RETURN_IF_ERROR(
        CheckTime(csv, t, tv, previous_t, previous_line, false));
    PGLOC_ASSIGN_OR_RETURN(double v, Value(csv, speed));
    if (v < -20.0 || v > 100.0) {
      return csv.ErrorAt(
          speed.col,
          "speed outside [-20, 100] m/s: " +
              QuoteForMessage(csv.Field(speed.col)) +
              Converted(speed.binding, "is " + FormatFixed(v, 3) + " m/s"));
    }
    PGLOC_ASSIGN_OR_RETURN(double w, Value(csv, yaw));
    if (std::fabs(w) > 5.0) {
      return csv.ErrorAt(
          yaw.col,
          "yaw rate outside [-5, 5] rad/s: " +
              QuoteForMessage(csv.Field(yaw.col)) +
              Converted(yaw.binding, "is " + FormatFixed(w, 3) + " rad/s"));
    }
    s->t_s = tv;
    s->speed_mps = v;
    s->yaw_rate_radps = w;
    return Status::Ok();
  };
  Status status;
  while (csv.Next(&status, &sink)) {
    CanSample s;
    const Status row = parse_row(&s);
    if (!row.ok()) {
      PGLOC_RETURN_IF_ERROR(sink.Reject(row));
      continue;
    }
    previous_t = s.t_s;
    previous_line = csv.line();
    out.push_back(s);
  }
  PGLOC_RETURN_IF_ERROR(status);
  if (out.empty()) {
    return sink.count() > 0 ? AllRowsBadError(path, sink.count()) : NoRows(csv);
  }
  return out;
}

StatusOr<std::vector<GnssFix>> ReadGnssCsvMapped(
    const std::string& path, const ColumnMap& map,
    std::vector<std::string>* notes, const BadRowPolicy& bad_rows,
    SkippedRows* skipped) {
  PGLOC_RETURN_IF_ERROR(CheckFields(map, /*can=*/false));
  PGLOC_RETURN_IF_ERROR(CheckBadRowArgs(bad_rows, skipped));
  PGLOC_ASSIGN_OR_RETURN(CsvReader csv, CsvReader::Open(path));
  PGLOC_ASSIGN_OR_RETURN(MappedColumn t, Require(csv, map, "t"));
  PGLOC_ASSIGN_OR_RETURN(MappedColumn lat, Require(csv, map, "lat"));
  PGLOC_ASSIGN_OR_RETURN(MappedColumn lon, Require(csv, map, "lon"));
  const MappedColumn alt = Optional(csv, map, "alt");
  const MappedColumn epx = Optional(csv, map, "epx");
  const MappedColumn epy = Optional(csv, map, "epy");
  const MappedColumn epv = Optional(csv, map, "epv");
  const MappedColumn mode = Optional(csv, map, "mode");
  const MappedColumn ns = Optional(csv, map, "ns");
  // A column the spec names explicitly must exist.
  for (const char* f : {"alt", "epx", "epy", "epv", "mode", "ns"}) {
    if (map.fields.count(f) > 0) {
      PGLOC_ASSIGN_OR_RETURN(MappedColumn m, Require(csv, map, f));
    }
  }

  std::vector<GnssFix> out;
  BadRowSink sink(bad_rows, skipped);
  std::optional<double> previous_t;
  int previous_line = 0;
  int no_fix = 0;
  auto positive = [&](const MappedColumn& m, double* dst) -> Status {
    PGLOC_ASSIGN_OR_RETURN(std::optional<double> v, OptionalValue(csv, m));
    if (!v.has_value()) return Status::Ok();
    if (!(*v > 0.0)) {
      return csv.ErrorAt(m.col, "expected error must be > 0, got " +
                                    QuoteForMessage(csv.Field(m.col)));
    }
    *dst = *v;
    return Status::Ok();
  };
  // Reads the current row into *fix; *is_fix false for a row with mode < 2.
  auto parse_row = [&](GnssFix* out_fix, bool* is_fix) -> Status {
    GnssFix& fix = *out_fix;
    PGLOC_ASSIGN_OR_RETURN(double tv, Value(csv, t));
    PGLOC_RETURN_IF_ERROR(
        CheckTime(csv, t, tv, previous_t, previous_line, true));
    fix.t_s = tv;
    fix.line = csv.line();
    *is_fix = true;
    PGLOC_ASSIGN_OR_RETURN(std::optional<int> m, csv.OptionalInt(mode.col));
    if (m.has_value()) {
      if (*m < 0 || *m > 3) {
        return csv.ErrorAt(mode.col, "gpsd mode must be 0, 1, 2 or 3, got " +
                                         QuoteForMessage(csv.Field(mode.col)));
      }
      fix.mode = *m;
      if (fix.mode < 2) {
        *is_fix = false;
        return Status::Ok();
      }
    }
    PGLOC_ASSIGN_OR_RETURN(double la, Value(csv, lat));
    PGLOC_ASSIGN_OR_RETURN(double lo, Value(csv, lon));
    if (std::fabs(la) > 90.0) {
      return csv.ErrorAt(
          lat.col,
          "latitude outside [-90, 90]: " + QuoteForMessage(csv.Field(lat.col)) +
              Converted(lat.binding, "is " + FormatFixed(la, 9) + " deg"));
    }
    if (std::fabs(lo) > 180.0) {
      return csv.ErrorAt(
          lon.col,
          "longitude outside [-180, 180]: " +
              QuoteForMessage(csv.Field(lon.col)) +
              Converted(lon.binding, "is " + FormatFixed(lo, 9) + " deg"));
    }
    fix.lat_deg = la;
    fix.lon_deg = lo;
    PGLOC_ASSIGN_OR_RETURN(std::optional<double> a, OptionalValue(csv, alt));
    if (a.has_value()) fix.alt_m = *a;
    PGLOC_RETURN_IF_ERROR(positive(epx, &fix.epx_m));
    PGLOC_RETURN_IF_ERROR(positive(epy, &fix.epy_m));
    PGLOC_RETURN_IF_ERROR(positive(epv, &fix.epv_m));
    PGLOC_ASSIGN_OR_RETURN(std::optional<int> n, csv.OptionalInt(ns.col));
    if (n.has_value()) {
      if (*n < 0) {
        return csv.ErrorAt(ns.col, "number of satellites must be >= 0, got " +
                                       QuoteForMessage(csv.Field(ns.col)));
      }
      fix.num_satellites = *n;
    }
    return Status::Ok();
  };
  Status status;
  while (csv.Next(&status, &sink)) {
    GnssFix fix;
    bool is_fix = true;
    const Status row = parse_row(&fix, &is_fix);
    if (!row.ok()) {
      PGLOC_RETURN_IF_ERROR(sink.Reject(row));
      continue;
    }
    previous_t = fix.t_s;
    previous_line = csv.line();
    if (is_fix) {
      out.push_back(fix);
    } else {
      ++no_fix;
    }
  }
  PGLOC_RETURN_IF_ERROR(status);
  if (out.empty() && no_fix == 0) {
    return sink.count() > 0 ? AllRowsBadError(path, sink.count()) : NoRows(csv);
  }
  if (out.empty()) {
    return DataError(FormatLocation(
        path, 0, mode.binding.column,
        "file has no fixes: all " + std::to_string(no_fix) +
            " rows have mode < 2" +
            (sink.count() > 0 ? " (and " + std::to_string(sink.count()) +
                                    " bad rows were skipped)"
                              : std::string())));
  }
  if (sink.count() > 0 && notes != nullptr) {
    notes->push_back(SkippedRowsNote(path, sink.count()));
  }
  if (no_fix > 0 && notes != nullptr) {
    notes->push_back(path + ": skipped " + std::to_string(no_fix) +
                     " rows with mode < 2 (no fix)");
  }
  return out;
}

}  // namespace pgloc
