// Column mapping for foreign CSV logs, so a user's own CAN or GNSS export
// loads without a converter:
//
//   --can_columns t=timestamp:ms,speed=vel_kmh:km/h,yaw_rate=-gyro_z:deg/s
//
// A spec is a comma-separated list of `field=column[:unit]`:
// - field: a pgloc field. CAN: t, speed, yaw_rate. GNSS: t, lat, lon, alt,
//   epx, epy, epv, mode, ns.
// - column: the header name in the foreign file (exact, case-sensitive). A
//   leading '-' negates the values (e.g. a clockwise-positive gyro).
// - unit: the unit the column is in; default the pgloc unit. Time: s, ms, us,
//   ns. Speed: m/s, km/h, mph, kn. Yaw rate: rad/s, deg/s. Latitude and
//   longitude: deg, rad. Lengths (alt, epx, epy, epv): m, cm, mm. mode and ns
//   take no unit.
// Fields the spec does not name are read from the column of their pgloc name
// in the pgloc unit, so `speed=vel_kmh:km/h` alone reads t and yaw_rate as in
// can.csv. Spaces around tokens are ignored. A bad spec (unknown field or
// unit, a unit of the wrong kind, a field named twice, an empty column) is an
// InvalidArgumentError that quotes the offending entry.
//
// The mapped readers use CsvReader (so '#' comments, any column order,
// BOM/CRLF and the "file:line: column 'c': reason" messages are as for
// pgloc files; the column named is the foreign one) and apply the same
// checks as the pgloc reader after unit conversion: time non-decreasing
// (CAN) or increasing (GNSS), speed in [-20, 100] m/s, |yaw_rate| <= 5 rad/s,
// |lat| <= 90, |lon| <= 180, epx/epy/epv > 0, mode 0..3 (rows with mode < 2
// are skipped), ns >= 0.
//
// With BadRowPolicy::skip, a row failing any of these checks (or with too
// few or too many fields) is skipped, counted and listed in *skipped (which
// must then not be null) with the message it would have failed with; times
// are checked against the last row kept. A missing file or column and a file
// with no usable row are errors under either policy.
#ifndef PGLOC_IO_TEXT_COLUMN_MAP_H_
#define PGLOC_IO_TEXT_COLUMN_MAP_H_

#include <map>
#include <string>
#include <vector>

#include "common/status.h"
#include "core/drive.h"
#include "io/text/bad_rows.h"

namespace pgloc {

enum class Unit {
  kNone,  // mode, ns
  kSecond,
  kMillisecond,
  kMicrosecond,
  kNanosecond,
  kMeterPerSecond,
  kKilometerPerHour,
  kMilePerHour,
  kKnot,
  kRadianPerSecond,
  kDegreePerSecond,
  kDegree,
  kRadian,
  kMeter,
  kCentimeter,
  kMillimeter,
};

// Text of a unit as written in specs ("km/h"); "" for kNone.
std::string UnitName(Unit unit);

struct ColumnBinding {
  std::string column;  // header name in the foreign file
  Unit unit = Unit::kNone;
  bool negate = false;
  // Value in the pgloc unit = scale * value in the file (scale < 0 if
  // negated).
  double scale = 1.0;
};

struct ColumnMap {
  // pgloc field -> binding, only the fields the spec names.
  std::map<std::string, ColumnBinding> fields;

  // Binding of `field`: the spec's, else the pgloc default (same column name,
  // pgloc unit). `field` must be a known field.
  ColumnBinding Get(const std::string& field) const;
};

StatusOr<ColumnMap> ParseColumnMap(const std::string& spec);
// The canonical spec of a map (fields in alphabetical order, units always
// written), e.g. for config_used.flags; ParseColumnMap reads it back.
std::string FormatColumnMap(const ColumnMap& map);

// Reads a CAN log through the map. Errors if the map names a non-CAN field.
StatusOr<std::vector<CanSample>> ReadCanCsvMapped(
    const std::string& path, const ColumnMap& map,
    const BadRowPolicy& bad_rows = BadRowPolicy(),
    SkippedRows* skipped = nullptr);
// Reads a GNSS log through the map (t, lat, lon required; alt, epx, epy,
// epv, mode, ns optional: used if the column exists). Notes (skipped rows
// with mode < 2) are appended to *notes if not null.
StatusOr<std::vector<GnssFix>> ReadGnssCsvMapped(
    const std::string& path, const ColumnMap& map,
    std::vector<std::string>* notes = nullptr,
    const BadRowPolicy& bad_rows = BadRowPolicy(),
    SkippedRows* skipped = nullptr);

}  // namespace pgloc

#endif  // PGLOC_IO_TEXT_COLUMN_MAP_H_
