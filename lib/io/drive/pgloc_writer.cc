#include "io/drive/pgloc_writer.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <string>
#include <system_error>

#include "io/text/atomic_file.h"

namespace pgloc {
namespace {

// Fixed-point, locale-independent ("." always), no "-0".
void AppendFixed(double value, int decimals, std::string* out) {
  char buf[64];
  if (value == 0.0) value = 0.0;  // drop the sign of -0
  auto r = std::to_chars(buf, buf + sizeof(buf), value,
                         std::chars_format::fixed, decimals);
  if (r.ec != std::errc()) {
    // Only for absurdly large values; fall back to shortest round trip.
    r = std::to_chars(buf, buf + sizeof(buf), value);
  }
  std::string_view text(buf, static_cast<size_t>(r.ptr - buf));
  // "-0.000" for tiny negatives: print as positive zero.
  bool all_zero = true;
  for (char c : text) {
    if (c != '-' && c != '0' && c != '.') all_zero = false;
  }
  if (all_zero && !text.empty() && text.front() == '-') text.remove_prefix(1);
  out->append(text);
}

void AppendOptional(double value, int decimals, std::string* out) {
  if (std::isfinite(value)) AppendFixed(value, decimals, out);
}

// One CSV row into *out: the fields comma-separated, End() closes the line.
class CsvRow {
 public:
  explicit CsvRow(std::string* out) : out_(out) {}
  CsvRow& Fixed(double value, int decimals) {
    Separate();
    AppendFixed(value, decimals, out_);
    return *this;
  }
  // Time and position, as gnss.csv and rtk.csv start their rows.
  CsvRow& TimeLatLon(double t_s, double lat_deg, double lon_deg) {
    return Fixed(t_s, 4).Fixed(lat_deg, 10).Fixed(lon_deg, 10);
  }
  // Empty where the value is not finite (not known).
  CsvRow& Optional(double value, int decimals) {
    Separate();
    AppendOptional(value, decimals, out_);
    return *this;
  }
  CsvRow& Int(int value) {
    Separate();
    *out_ += std::to_string(value);
    return *this;
  }
  // Empty where the count is negative (not known).
  CsvRow& Count(int value) {
    Separate();
    if (value >= 0) *out_ += std::to_string(value);
    return *this;
  }
  void End() { *out_ += '\n'; }

 private:
  void Separate() {
    if (!first_) *out_ += ',';
    first_ = false;
  }
  std::string* out_;
  bool first_ = true;
};

std::string CommentBlock(const std::string& header_comment) {
  std::string out;
  if (header_comment.empty()) return out;
  size_t start = 0;
  while (start <= header_comment.size()) {
    size_t end = header_comment.find('\n', start);
    if (end == std::string::npos) end = header_comment.size();
    std::string line = header_comment.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    out += line.empty() ? "#\n" : "# " + line + "\n";
    if (end == header_comment.size()) break;
    start = end + 1;
  }
  return out;
}

// A YAML scalar: plain where that is unambiguous, double-quoted otherwise.
std::string YamlScalar(const std::string& value) {
  bool quote = value.empty() || value.front() == ' ' || value.back() == ' ' ||
               value.find(": ") != std::string::npos ||
               value.find(" #") != std::string::npos ||
               (!value.empty() && value.back() == ':') ||
               std::string("-?:,[]{}#&*!|>'\"%@`").find(value.front()) !=
                   std::string::npos;
  for (char c : value) {
    if (c == '\n' || c == '\t' || c == '\r') quote = true;
  }
  if (!quote) return value;
  // Prefer the forms a minimal reader takes literally: '...' (no escapes in
  // YAML) when there is no ' in the value, "..." when nothing needs escaping.
  const bool control = value.find_first_of("\n\t\r") != std::string::npos;
  if (!control && value.find('\'') == std::string::npos) {
    return "'" + value + "'";
  }
  if (!control && value.find_first_of("\"\\") == std::string::npos) {
    return "\"" + value + "\"";
  }
  std::string out = "\"";
  for (char c : value) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c != '\r') {
      out += c;
    }
  }
  return out + "\"";
}

std::string OneLine(const std::string& text) {
  std::string out;
  for (char c : text) out += (c == '\n' || c == '\r' || c == '\t') ? ' ' : c;
  return out;
}

Status CheckTime(const char* file, size_t row, double t, double* last) {
  if (!std::isfinite(t)) {
    return InvalidArgumentError(std::string("cannot write ") + file + ": row " +
                                std::to_string(row) + " has a non-finite time");
  }
  if (t < *last) {
    return InvalidArgumentError(std::string("cannot write ") + file + ": row " +
                                std::to_string(row) +
                                " is earlier than the row before it");
  }
  *last = t;
  return Status::Ok();
}

// CheckTime, then a latitude and longitude that are numbers in range.
Status CheckTimeLatLon(const char* file, size_t row, double t, double lat,
                       double lon, double* last) {
  PGLOC_RETURN_IF_ERROR(CheckTime(file, row, t, last));
  if (!std::isfinite(lat) || !std::isfinite(lon) || std::abs(lat) > 90.0 ||
      std::abs(lon) > 360.0) {
    return InvalidArgumentError(std::string("cannot write ") + file + ": row " +
                                std::to_string(row) +
                                " has no valid latitude/longitude");
  }
  return Status::Ok();
}

}  // namespace

StatusOr<std::string> FormatVoCsv(const std::vector<VoMotion>& vo,
                                  const std::string& header_comment) {
  std::string out =
      CommentBlock(header_comment) + "t0,t1,dx,dy,dyaw,valid,inliers\n";
  out.reserve(out.size() + vo.size() * 64);
  double last = -INFINITY;
  for (size_t i = 0; i < vo.size(); ++i) {
    const VoMotion& m = vo[i];
    if (!(m.t0_s > last) && i > 0) {
      return InvalidArgumentError("cannot write vo.csv: row " +
                                  std::to_string(i) +
                                  " does not start after the row before it");
    }
    PGLOC_RETURN_IF_ERROR(CheckTime("vo.csv", i, m.t0_s, &last));
    if (!std::isfinite(m.t1_s) || !(m.t1_s > m.t0_s) ||
        !std::isfinite(m.dx_m) || !std::isfinite(m.dy_m) ||
        !std::isfinite(m.dyaw_rad)) {
      return InvalidArgumentError("cannot write vo.csv: row " +
                                  std::to_string(i) +
                                  " has a non-finite motion or t1 <= t0");
    }
    CsvRow(&out)
        .Fixed(m.t0_s, 4)
        .Fixed(m.t1_s, 4)
        .Fixed(m.dx_m, 5)
        .Fixed(m.dy_m, 5)
        .Fixed(m.dyaw_rad, 7)
        .Int(m.valid ? 1 : 0)
        .Count(m.inliers)
        .End();
  }
  return out;
}

Status WritePglocDrive(const Drive& drive, const std::string& folder,
                       const std::string& header_comment) {
  return WritePglocDrive(drive, folder, header_comment, PglocDatasetInfo());
}

Status WritePglocDrive(const Drive& drive, const std::string& folder,
                       const std::string& header_comment,
                       const PglocDatasetInfo& info) {
  const std::string comments = CommentBlock(header_comment);

  // Format everything first, so that bad data writes nothing at all.
  std::string can = comments + "t,speed,yaw_rate\n";
  can.reserve(can.size() + drive.can.size() * 32);
  double last = -INFINITY;
  for (size_t i = 0; i < drive.can.size(); ++i) {
    const CanSample& c = drive.can[i];
    PGLOC_RETURN_IF_ERROR(CheckTime("can.csv", i, c.t_s, &last));
    if (!std::isfinite(c.speed_mps) || !std::isfinite(c.yaw_rate_radps)) {
      return InvalidArgumentError("cannot write can.csv: row " +
                                  std::to_string(i) +
                                  " has a non-finite speed or yaw rate");
    }
    CsvRow(&can)
        .Fixed(c.t_s, 4)
        .Fixed(c.speed_mps, 4)
        .Fixed(c.yaw_rate_radps, 7)
        .End();
  }

  std::string gnss = comments + "t,lat,lon,alt,epx,epy,epv,mode,ns\n";
  gnss.reserve(gnss.size() + drive.gnss.size() * 72);
  last = -INFINITY;
  for (size_t i = 0; i < drive.gnss.size(); ++i) {
    const GnssFix& g = drive.gnss[i];
    PGLOC_RETURN_IF_ERROR(
        CheckTimeLatLon("gnss.csv", i, g.t_s, g.lat_deg, g.lon_deg, &last));
    CsvRow(&gnss)
        .TimeLatLon(g.t_s, g.lat_deg, g.lon_deg)
        .Optional(g.alt_m, 3)
        .Optional(g.epx_m, 3)
        .Optional(g.epy_m, 3)
        .Optional(g.epv_m, 3)
        .Int(g.mode)
        .Count(g.num_satellites)
        .End();
  }

  std::string rtk;
  if (!drive.truth.empty()) {
    rtk = comments + "t,lat,lon,alt\n";
    rtk.reserve(rtk.size() + drive.truth.size() * 48);
    last = -INFINITY;
    for (size_t i = 0; i < drive.truth.size(); ++i) {
      const TruthSample& s = drive.truth[i];
      PGLOC_RETURN_IF_ERROR(
          CheckTimeLatLon("rtk.csv", i, s.t_s, s.lat_deg, s.lon_deg, &last));
      CsvRow(&rtk)
          .TimeLatLon(s.t_s, s.lat_deg, s.lon_deg)
          .Optional(s.alt_m, 3)
          .End();
    }
  }

  std::string vo;
  if (!drive.vo.empty()) {
    PGLOC_ASSIGN_OR_RETURN(std::string formatted,
                           FormatVoCsv(drive.vo, header_comment));
    vo = std::move(formatted);
  }

  std::string yaml = comments;
  yaml += "name: " + YamlScalar(drive.name) + "\n";
  if (!info.environment.empty()) {
    yaml += "environment: " + YamlScalar(info.environment) + "\n";
  }
  if (!info.clock.empty()) yaml += "clock: " + YamlScalar(info.clock) + "\n";
  if (drive.utm_zone.has_value()) {
    // Always quoted, as in the shared datasets ("53S" is a zone, not a word).
    std::string zone = "\"";
    for (char c : *drive.utm_zone) {
      if (c != '"' && c != '\\' && c != '\n') zone += c;
    }
    yaml += "utm_zone: " + zone + "\"\n";
  }
  if (!info.licence.empty()) {
    yaml += "licence: " + YamlScalar(info.licence) + "\n";
  }
  if (!drive.notes.empty()) {
    yaml += "notes: >\n";
    for (size_t i = 0; i < drive.notes.size(); ++i) {
      if (i > 0) yaml += "\n";  // blank line: the notes stay paragraphs
      yaml += "  " + OneLine(drive.notes[i]) + "\n";
    }
  }

  PGLOC_RETURN_IF_ERROR(MakeDirectories(folder));
  PGLOC_RETURN_IF_ERROR(WriteFileAtomic(folder + "/dataset.yaml", yaml));
  PGLOC_RETURN_IF_ERROR(WriteFileAtomic(folder + "/can.csv", can));
  PGLOC_RETURN_IF_ERROR(WriteFileAtomic(folder + "/gnss.csv", gnss));
  if (!drive.vo.empty()) {
    PGLOC_RETURN_IF_ERROR(WriteFileAtomic(folder + "/vo.csv", vo));
  }
  if (!drive.truth.empty()) {
    PGLOC_RETURN_IF_ERROR(WriteFileAtomic(folder + "/rtk.csv", rtk));
  } else {
    // A truth file left from an earlier drive must not pair with this one.
    std::error_code ec;
    std::filesystem::remove(folder + "/rtk.csv", ec);
    if (ec) {
      return IoError("cannot remove stale " + folder +
                     "/rtk.csv: " + ec.message());
    }
  }
  return Status::Ok();
}

}  // namespace pgloc
