// Small text helpers shared by the ecosystem readers and writers (RTKLIB,
// NMEA, g2o, TUM/KITTI/GeoJSON/KML): locale-independent number formatting,
// whitespace splitting and the civil / GPS calendar.
#ifndef PGLOC_IO_TEXT_FORMAT_UTIL_H_
#define PGLOC_IO_TEXT_FORMAT_UTIL_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace pgloc {

// GPS time starts at 1980-01-06 00:00:00 (UNIX 315964800 s, no leap seconds
// counted on either scale).
constexpr int64_t kGpsEpochUnixS = 315964800;
constexpr int64_t kSecondsPerWeek = 604800;
constexpr int64_t kSecondsPerDay = 86400;

// Shortest decimal text that reads back to exactly `v` (std::to_chars);
// "nan" / "inf" / "-inf" for non-finite values. Never uses the locale.
std::string FormatShortest(double v);
// Fixed-point with `decimals` digits after the point ("%.*f" in the C
// locale); "-0.000" is written as "0.000". Never truncated, whatever the
// value (1e308 with 3 decimals is 313 characters).
std::string FormatFixed(double v, int decimals);
// Exactly snprintf's "%.*f" (so "-0.000", "nan", "inf" as printf writes
// them), for any double and any decimals in [0, 1000] (clamped): the
// buffer is sized from the formatted length, so a value is never written
// cut off. The C locale is assumed (pgloc never calls setlocale).
std::string FormatPrintfFixed(double v, int decimals);

// Splits on spaces and tabs, dropping empty tokens.
std::vector<std::string_view> SplitWhitespace(std::string_view text);

// Without leading and trailing blanks (spaces and tabs).
std::string_view TrimBlanks(std::string_view s);

// Filesystem queries that never throw (false on any error).
bool IsDirectory(const std::string& path);
bool IsRegularFile(const std::string& path);

// folder + "/" + name (no doubled slash; an empty folder gives name).
std::string JoinPath(const std::string& folder, const std::string& name);

// Days since 1970-01-01 of a proleptic Gregorian date (any year).
int64_t DaysFromCivil(int64_t year, int month, int day);
bool IsValidCivilDate(int64_t year, int month, int day);

}  // namespace pgloc

#endif  // PGLOC_IO_TEXT_FORMAT_UTIL_H_
