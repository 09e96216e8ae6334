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

Status CheckLatLon(const char* file, size_t row, double lat, double lon) {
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
    AppendFixed(m.t0_s, 4, &out);
    out += ',';
    AppendFixed(m.t1_s, 4, &out);
    out += ',';
    AppendFixed(m.dx_m, 5, &out);
    out += ',';
    AppendFixed(m.dy_m, 5, &out);
    out += ',';
    AppendFixed(m.dyaw_rad, 7, &out);
    out += m.valid ? ",1," : ",0,";
    if (m.inliers >= 0) out += std::to_string(m.inliers);
    out += '\n';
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
    AppendFixed(c.t_s, 4, &can);
    can += ',';
    AppendFixed(c.speed_mps, 4, &can);
    can += ',';
    AppendFixed(c.yaw_rate_radps, 7, &can);
    can += '\n';
  }

  std::string gnss = comments + "t,lat,lon,alt,epx,epy,epv,mode,ns\n";
  gnss.reserve(gnss.size() + drive.gnss.size() * 72);
  last = -INFINITY;
  for (size_t i = 0; i < drive.gnss.size(); ++i) {
    const GnssFix& g = drive.gnss[i];
    PGLOC_RETURN_IF_ERROR(CheckTime("gnss.csv", i, g.t_s, &last));
    PGLOC_RETURN_IF_ERROR(CheckLatLon("gnss.csv", i, g.lat_deg, g.lon_deg));
    AppendFixed(g.t_s, 4, &gnss);
    gnss += ',';
    AppendFixed(g.lat_deg, 10, &gnss);
    gnss += ',';
    AppendFixed(g.lon_deg, 10, &gnss);
    gnss += ',';
    AppendOptional(g.alt_m, 3, &gnss);
    gnss += ',';
    AppendOptional(g.epx_m, 3, &gnss);
    gnss += ',';
    AppendOptional(g.epy_m, 3, &gnss);
    gnss += ',';
    AppendOptional(g.epv_m, 3, &gnss);
    gnss += ',';
    gnss += std::to_string(g.mode);
    gnss += ',';
    if (g.num_satellites >= 0) gnss += std::to_string(g.num_satellites);
    gnss += '\n';
  }

  std::string rtk;
  if (!drive.truth.empty()) {
    rtk = comments + "t,lat,lon,alt\n";
    rtk.reserve(rtk.size() + drive.truth.size() * 48);
    last = -INFINITY;
    for (size_t i = 0; i < drive.truth.size(); ++i) {
      const TruthSample& s = drive.truth[i];
      PGLOC_RETURN_IF_ERROR(CheckTime("rtk.csv", i, s.t_s, &last));
      PGLOC_RETURN_IF_ERROR(CheckLatLon("rtk.csv", i, s.lat_deg, s.lon_deg));
      AppendFixed(s.t_s, 4, &rtk);
      rtk += ',';
      AppendFixed(s.lat_deg, 10, &rtk);
      rtk += ',';
      AppendFixed(s.lon_deg, 10, &rtk);
      rtk += ',';
      AppendOptional(s.alt_m, 3, &rtk);
      rtk += '\n';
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
