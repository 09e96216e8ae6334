#include "io/gnss/rtklib_reader.h"

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string_view>
#include <utility>

#include "geo/ecef.h"
#include "io/text/csv_table.h"
#include "io/text/format_util.h"

namespace pgloc {
namespace {

enum class PositionFormat { kLlhDeg, kLlhDms, kEcef, kEnu };

struct Header {
  RtklibTimeSystem time_system = RtklibTimeSystem::kGpst;
  bool time_system_seen = false;
  PositionFormat format = PositionFormat::kLlhDeg;
  int obs_start_week = -1;
};

std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  auto is_sep = [](char c) { return c == ' ' || c == '\t' || c == ','; };
  while (i < line.size()) {
    while (i < line.size() && is_sep(line[i])) ++i;
    const size_t start = i;
    while (i < line.size() && !is_sep(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

bool Contains(std::string_view s, std::string_view what) {
  return s.find(what) != std::string_view::npos;
}

// Parses one '%' header line into *header (lines it does not know are
// ignored).
void ParseHeaderLine(std::string_view line, Header* header) {
  std::string_view body = line.substr(1);
  const std::vector<std::string_view> words = SplitWhitespace(body);
  if (words.size() >= 2 &&
      (words[0] == "GPST" || words[0] == "UTC" || words[0] == "JST")) {
    header->time_system = words[0] == "GPST"  ? RtklibTimeSystem::kGpst
                          : words[0] == "UTC" ? RtklibTimeSystem::kUtc
                                              : RtklibTimeSystem::kJst;
    header->time_system_seen = true;
    if (Contains(body, "latitude(d'")) {
      header->format = PositionFormat::kLlhDms;
    } else if (Contains(body, "x-ecef")) {
      header->format = PositionFormat::kEcef;
    } else if (Contains(body, "e-baseline")) {
      header->format = PositionFormat::kEnu;
    } else {
      header->format = PositionFormat::kLlhDeg;
    }
    return;
  }
  // "% obs start : 2024/07/20 09:52:30.0 GPST (week2323 553950.0s)"
  if (Contains(body, "obs start") && Contains(body, "GPST")) {
    const size_t w = body.find("(week");
    if (w == std::string_view::npos) return;
    size_t i = w + 5;
    int week = 0;
    size_t digits = 0;
    while (i < body.size() && body[i] >= '0' && body[i] <= '9' && digits < 6) {
      week = week * 10 + (body[i] - '0');
      ++i;
      ++digits;
    }
    if (digits > 0) header->obs_start_week = week;
  }
}

// Time of one data line on its own scale: whole seconds since 1970-01-01 of
// that scale's calendar, plus a fraction, or GPS week / tow.
struct LineTime {
  bool is_week_tow = false;
  int64_t whole_s = 0;   // calendar: seconds since 1970-01-01 00:00:00
  double seconds = 0.0;  // calendar: seconds of minute; week/tow: tow
  int week = 0;
};

bool ParseCalendar(std::string_view date, std::string_view time, LineTime* out,
                   std::string* reason) {
  // yyyy/mm/dd hh:mm:ss.sss
  int y = 0, mo = 0, d = 0, h = 0, mi = 0;
  auto read_int = [](std::string_view s, size_t* pos, int n, int* v) {
    int value = 0;
    for (int k = 0; k < n; ++k) {
      if (*pos >= s.size() || s[*pos] < '0' || s[*pos] > '9') return false;
      value = value * 10 + (s[*pos] - '0');
      ++*pos;
    }
    *v = value;
    return true;
  };
  size_t p = 0;
  bool ok = read_int(date, &p, 4, &y) && p < date.size() && date[p++] == '/' &&
            read_int(date, &p, 2, &mo) && p < date.size() && date[p++] == '/' &&
            read_int(date, &p, 2, &d) && p == date.size();
  size_t q = 0;
  ok = ok && read_int(time, &q, 2, &h) && q < time.size() && time[q++] == ':' &&
       read_int(time, &q, 2, &mi) && q < time.size() && time[q++] == ':';
  if (!ok) {
    *reason = "not a time 'yyyy/mm/dd hh:mm:ss.sss': " +
              QuoteForMessage(std::string(date) + " " + std::string(time));
    return false;
  }
  double sec = 0.0;
  if (!ParseFiniteDouble(time.substr(q), &sec, reason) || sec < 0.0 ||
      sec >= 61.0) {
    *reason = "bad seconds in time: " + QuoteForMessage(time);
    return false;
  }
  if (!IsValidCivilDate(y, mo, d) || h > 23 || mi > 59) {
    *reason = "invalid date or time of day: " +
              QuoteForMessage(std::string(date) + " " + std::string(time));
    return false;
  }
  out->is_week_tow = false;
  out->whole_s = DaysFromCivil(y, mo, d) * kSecondsPerDay + h * 3600 + mi * 60;
  out->seconds = sec;
  return true;
}

std::string Plural(int n, const std::string& what) {
  return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

const char* QualityName(int q) {
  switch (q) {
    case 1:
      return "fix";
    case 2:
      return "float";
    case 3:
      return "sbas";
    case 4:
      return "dgps";
    case 5:
      return "single";
    case 6:
      return "ppp";
  }
  return "?";
}

// RTKLIB writes covariances as sign(q) * sqrt(|q|).
double SignedSquare(double v) { return v < 0 ? -v * v : v * v; }

class LineParser {
 public:
  LineParser(const std::string& path, int line,
             std::vector<std::string_view> tokens,
             std::vector<std::string> names)
      : path_(path),
        line_(line),
        tokens_(std::move(tokens)),
        names_(std::move(names)) {}

  size_t size() const { return tokens_.size(); }

  Status Error(size_t i, const std::string& reason) const {
    return DataError(FormatLocation(path_, line_, Name(i), reason));
  }

  std::string Name(size_t i) const {
    return i < names_.size() ? names_[i] : "field " + std::to_string(i + 1);
  }

  Status Double(size_t i, double* v) const {
    std::string reason;
    if (!ParseFiniteDouble(tokens_[i], v, &reason)) return Error(i, reason);
    return Status::Ok();
  }
  Status Int(size_t i, int* v) const {
    std::string reason;
    if (!ParseInt(tokens_[i], v, &reason)) return Error(i, reason);
    return Status::Ok();
  }
  Status Sigma(size_t i, double* v) const {
    PGLOC_RETURN_IF_ERROR(Double(i, v));
    if (*v < 0.0) {
      return Error(i, "standard deviation must be >= 0, got " +
                          QuoteForMessage(tokens_[i]));
    }
    return Status::Ok();
  }
  std::string_view Token(size_t i) const { return tokens_[i]; }

 private:
  const std::string& path_;
  int line_;
  std::vector<std::string_view> tokens_;
  std::vector<std::string> names_;
};

std::vector<std::string> FieldNames(PositionFormat format) {
  std::vector<std::string> names = {"date/week", "time/tow"};
  if (format == PositionFormat::kLlhDms) {
    for (const char* n :
         {"lat deg", "lat min", "lat sec", "lon deg", "lon min", "lon sec"}) {
      names.push_back(n);
    }
    names.push_back("height");
  } else if (format == PositionFormat::kEcef) {
    names.insert(names.end(), {"x-ecef", "y-ecef", "z-ecef"});
  } else {
    names.insert(names.end(), {"lat", "lon", "height"});
  }
  names.insert(names.end(), {"Q", "ns"});
  if (format == PositionFormat::kEcef) {
    names.insert(names.end(), {"sdx", "sdy", "sdz", "sdxy", "sdyz", "sdzx"});
  } else {
    names.insert(names.end(), {"sdn", "sde", "sdu", "sdne", "sdeu", "sdun"});
  }
  names.insert(names.end(), {"age", "ratio"});
  if (format == PositionFormat::kEcef) {
    names.insert(names.end(), {"vx", "vy", "vz"});
  } else {
    names.insert(names.end(), {"vn", "ve", "vu"});
  }
  return names;
}

// Degrees from "-35 09 55.14557" (sign on the degrees, or "-0").
Status ParseDms(const LineParser& p, size_t i, double* deg) {
  double d = 0.0, m = 0.0, s = 0.0;
  PGLOC_RETURN_IF_ERROR(p.Double(i, &d));
  PGLOC_RETURN_IF_ERROR(p.Double(i + 1, &m));
  PGLOC_RETURN_IF_ERROR(p.Double(i + 2, &s));
  if (m < 0 || m >= 60) return p.Error(i + 1, "minutes outside [0, 60)");
  if (s < 0 || s >= 60.0001) return p.Error(i + 2, "seconds outside [0, 60)");
  const bool negative = p.Token(i).front() == '-';
  *deg = (std::fabs(d) + m / 60.0 + s / 3600.0) * (negative ? -1.0 : 1.0);
  return Status::Ok();
}

}  // namespace

StatusOr<RtklibPosFile> ReadRtklibPosFile(const std::string& path,
                                          std::vector<std::string>* notes,
                                          const BadRowPolicy& bad_rows,
                                          SkippedRows* skipped) {
  PGLOC_RETURN_IF_ERROR(CheckBadRowArgs(bad_rows, skipped));
  PGLOC_ASSIGN_OR_RETURN(LineReader reader, LineReader::Open(path));
  BadRowSink sink(bad_rows, skipped);

  Header header;
  RtklibPosFile file;
  bool clock_fixed = false;  // decided at the first data line
  std::optional<double> previous_t;
  int previous_line = 0;
  int bad_quality = 0;
  int zero_sigma = 0;
  std::array<int, 7> per_quality = {0, 0, 0, 0, 0, 0, 0};
  std::string line;
  Status status;
  while (reader.Next(&line, &status)) {
    const int n = reader.line_number();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos) continue;
    if (line[first] == '%') {
      if (!clock_fixed)
        ParseHeaderLine(std::string_view(line).substr(first), &header);
      continue;
    }
    if (!clock_fixed) {
      clock_fixed = true;
      if (header.format == PositionFormat::kEnu) {
        return DataError(FormatLocation(
            path, n, "",
            "e/n/u-baseline solutions are not supported (they need the base "
            "position); export lat/lon/height or x/y/z-ecef from RTKLIB"));
      }
      file.time_system = header.time_system;
      if (header.time_system == RtklibTimeSystem::kGpst) {
        file.reference_week = header.obs_start_week;
        file.clock =
            file.reference_week >= 0
                ? "GPS seconds of week " + std::to_string(file.reference_week)
                : "GPS seconds since 1980-01-06 00:00:00 GPST";
      } else {
        file.reference_week = -1;
        file.clock = header.time_system == RtklibTimeSystem::kUtc
                         ? "UNIX seconds (file in UTC)"
                         : "UNIX seconds (file in JST, 9 h subtracted)";
      }
    }

    RtklibSolution sol;
    // Parses the line into sol; checks the time against the last solution
    // kept (a skipped bad line does not move it).
    auto parse_line = [&]() -> Status {
      LineParser p(path, n, SplitFields(std::string_view(line).substr(first)),
                   FieldNames(header.format));
      const size_t pos_tokens =
          header.format == PositionFormat::kLlhDms ? 7 : 3;
      const size_t required = 2 + pos_tokens + 2 + 6 + 2;
      if (p.size() < required) {
        return p.Error(p.size(), "missing field (line has " +
                                     std::to_string(p.size()) +
                                     " fields, a solution needs " +
                                     std::to_string(required) + ")");
      }

      // Time.
      LineTime time;
      const bool calendar = Contains(p.Token(0), "/");
      if (calendar) {
        std::string reason;
        if (!ParseCalendar(p.Token(0), p.Token(1), &time, &reason)) {
          return p.Error(0, reason);
        }
      } else {
        time.is_week_tow = true;
        PGLOC_RETURN_IF_ERROR(p.Int(0, &time.week));
        PGLOC_RETURN_IF_ERROR(p.Double(1, &time.seconds));
        if (time.week < 0 || time.week > 100000) {
          return p.Error(
              0, "GPS week out of range: " + QuoteForMessage(p.Token(0)));
        }
        if (time.seconds < 0.0 || time.seconds > kSecondsPerWeek + 1.0) {
          return p.Error(1, "time of week outside [0, 604800] s: " +
                                QuoteForMessage(p.Token(1)));
        }
      }
      // Whole seconds on the output scale (integer arithmetic keeps the
      // fraction exact), then the fraction.
      int64_t whole = 0;
      if (file.time_system == RtklibTimeSystem::kGpst) {
        whole = time.is_week_tow ? int64_t{time.week} * kSecondsPerWeek
                                 : time.whole_s - kGpsEpochUnixS;
        if (file.reference_week >= 0) {
          whole -= int64_t{file.reference_week} * kSecondsPerWeek;
        }
      } else {
        whole = time.is_week_tow
                    ? kGpsEpochUnixS + int64_t{time.week} * kSecondsPerWeek
                    : time.whole_s;
        if (file.time_system == RtklibTimeSystem::kJst) whole -= 9 * 3600;
      }
      const double t = static_cast<double>(whole) + time.seconds;
      const std::string absurd = AbsurdTimeReason(t);
      if (!absurd.empty()) return p.Error(0, absurd);
      if (previous_t && t <= *previous_t) {
        return p.Error(0, std::string(t < *previous_t ? "time goes backwards"
                                                      : "duplicated time") +
                              ": " +
                              QuoteForMessage(std::string(p.Token(0)) + " " +
                                              std::string(p.Token(1))) +
                              " (previous solution at line " +
                              std::to_string(previous_line) + ")");
      }

      sol.line = n;
      sol.fix.line = n;
      sol.fix.t_s = t;
      sol.fix.mode = 3;
      size_t i = 2;
      double sd[6] = {0, 0, 0, 0, 0, 0};
      if (header.format == PositionFormat::kEcef) {
        Eigen::Vector3d xyz;
        for (int k = 0; k < 3; ++k)
          PGLOC_RETURN_IF_ERROR(p.Double(i + k, &xyz[k]));
        if (xyz.norm() < 6.0e6 || xyz.norm() > 8.0e6) {
          return p.Error(i,
                         "ECEF position is not near the Earth's surface "
                         "(|r| = " +
                             FormatFixed(xyz.norm(), 1) + " m)");
        }
        EcefToGeodetic(xyz, &sol.fix.lat_deg, &sol.fix.lon_deg, &sol.fix.alt_m);
        i += 3;
      } else {
        if (header.format == PositionFormat::kLlhDms) {
          PGLOC_RETURN_IF_ERROR(ParseDms(p, i, &sol.fix.lat_deg));
          PGLOC_RETURN_IF_ERROR(ParseDms(p, i + 3, &sol.fix.lon_deg));
          i += 6;
        } else {
          PGLOC_RETURN_IF_ERROR(p.Double(i, &sol.fix.lat_deg));
          PGLOC_RETURN_IF_ERROR(p.Double(i + 1, &sol.fix.lon_deg));
          i += 2;
        }
        if (std::fabs(sol.fix.lat_deg) > 90.0) {
          return p.Error(2, "latitude outside [-90, 90]");
        }
        if (std::fabs(sol.fix.lon_deg) > 180.0) {
          return p.Error(header.format == PositionFormat::kLlhDms ? 5 : 3,
                         "longitude outside [-180, 180]");
        }
        PGLOC_RETURN_IF_ERROR(p.Double(i, &sol.fix.alt_m));
        i += 1;
      }
      PGLOC_RETURN_IF_ERROR(p.Int(i, &sol.quality));
      PGLOC_RETURN_IF_ERROR(p.Int(i + 1, &sol.fix.num_satellites));
      if (sol.fix.num_satellites < 0) {
        return p.Error(i + 1, "number of satellites must be >= 0");
      }
      i += 2;
      for (int k = 0; k < 3; ++k) PGLOC_RETURN_IF_ERROR(p.Sigma(i + k, &sd[k]));
      for (int k = 3; k < 6; ++k)
        PGLOC_RETURN_IF_ERROR(p.Double(i + k, &sd[k]));
      i += 6;
      PGLOC_RETURN_IF_ERROR(p.Double(i, &sol.age_s));
      PGLOC_RETURN_IF_ERROR(p.Double(i + 1, &sol.ratio));
      i += 2;
      double v[3] = {kNaN, kNaN, kNaN};
      if (p.size() >= i + 3) {
        for (int k = 0; k < 3; ++k)
          PGLOC_RETURN_IF_ERROR(p.Double(i + k, &v[k]));
      }

      if (header.format == PositionFormat::kEcef) {
        // Covariance in ECEF (xx yy zz xy yz zx) rotated into ENU.
        Eigen::Matrix3d q;
        q << sd[0] * sd[0], SignedSquare(sd[3]), SignedSquare(sd[5]),
            SignedSquare(sd[3]), sd[1] * sd[1], SignedSquare(sd[4]),
            SignedSquare(sd[5]), SignedSquare(sd[4]), sd[2] * sd[2];
        const Eigen::Matrix3d r =
            EnuFromEcefRotation(sol.fix.lat_deg, sol.fix.lon_deg);
        const Eigen::Matrix3d enu = r * q * r.transpose();
        sol.sde_m = std::sqrt(std::max(0.0, enu(0, 0)));
        sol.sdn_m = std::sqrt(std::max(0.0, enu(1, 1)));
        sol.sdu_m = std::sqrt(std::max(0.0, enu(2, 2)));
        if (std::isfinite(v[0])) {
          const Eigen::Vector3d venu = r * Eigen::Vector3d(v[0], v[1], v[2]);
          sol.ve_mps = venu[0];
          sol.vn_mps = venu[1];
          sol.vu_mps = venu[2];
        }
      } else {
        sol.sdn_m = sd[0];
        sol.sde_m = sd[1];
        sol.sdu_m = sd[2];
        sol.vn_mps = v[0];
        sol.ve_mps = v[1];
        sol.vu_mps = v[2];
      }
      return Status::Ok();
    };
    const Status parsed = parse_line();
    if (!parsed.ok()) {
      PGLOC_RETURN_IF_ERROR(sink.Reject(parsed));
      continue;
    }
    previous_t = sol.fix.t_s;
    previous_line = n;

    if (sol.quality < 1 || sol.quality > 6) {
      ++bad_quality;
      continue;
    }
    ++per_quality[static_cast<size_t>(sol.quality)];
    if (sol.sde_m > 0.0 && sol.sdn_m > 0.0) {
      sol.fix.epx_m = 2.0 * sol.sde_m;
      sol.fix.epy_m = 2.0 * sol.sdn_m;
    } else {
      ++zero_sigma;
    }
    if (sol.sdu_m > 0.0) sol.fix.epv_m = 2.0 * sol.sdu_m;
    file.solutions.push_back(sol);
  }
  PGLOC_RETURN_IF_ERROR(status);
  if (file.solutions.empty()) {
    if (bad_quality == 0 && sink.count() > 0) {
      return AllRowsBadError(path, sink.count());
    }
    return DataError(FormatLocation(
        path, 0, "",
        bad_quality > 0
            ? "file has no usable solutions (all " +
                  std::to_string(bad_quality) + " have Q outside 1..6" +
                  (sink.count() > 0
                       ? ", " + Plural(sink.count(), "bad line") + " skipped"
                       : std::string()) +
                  ")"
            : "file has no solutions (only '%' header lines)"));
  }
  if (notes != nullptr) {
    if (sink.count() > 0) notes->push_back(SkippedRowsNote(path, sink.count()));
    std::string counts;
    for (int q = 1; q <= 6; ++q) {
      if (per_quality[static_cast<size_t>(q)] == 0) continue;
      if (!counts.empty()) counts += ", ";
      counts += "Q=" + std::to_string(q) + " (" + QualityName(q) +
                "): " + std::to_string(per_quality[static_cast<size_t>(q)]);
    }
    notes->push_back(
        path + ": " +
        Plural(static_cast<int>(file.solutions.size()), "RTKLIB solution") +
        " (" + counts + "); t = " + file.clock + "; epx = 2*sde, epy = 2*sdn");
    if (bad_quality > 0) {
      notes->push_back(path + ": skipped " + Plural(bad_quality, "solution") +
                       " with Q outside 1..6");
    }
    if (zero_sigma > 0) {
      notes->push_back(path + ": " + Plural(zero_sigma, "solution") +
                       " with sdn or sde = 0: epx/epy left unset");
    }
    if (!header.time_system_seen) {
      notes->push_back(path +
                       ": no '%  GPST ...' column header; assumed GPST and "
                       "latitude/longitude in degrees");
    }
  }
  return file;
}

Status ReadRtklibPos(const std::string& path, std::vector<GnssFix>* fixes,
                     std::vector<std::string>* notes,
                     const BadRowPolicy& bad_rows, SkippedRows* skipped) {
  fixes->clear();
  PGLOC_ASSIGN_OR_RETURN(RtklibPosFile file,
                         ReadRtklibPosFile(path, notes, bad_rows, skipped));
  fixes->reserve(file.solutions.size());
  for (const RtklibSolution& s : file.solutions) fixes->push_back(s.fix);
  return Status::Ok();
}

}  // namespace pgloc
