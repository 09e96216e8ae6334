#include "io/trajectory_writers.h"

#include <cmath>

#include "common/angles.h"
#include "io/format_util.h"

namespace pgloc {
namespace {

constexpr int kLatLonDecimals = 8;  // ~1 mm

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          static const char kHex[] = "0123456789abcdef";
          out += "\\u00";
          out += kHex[c >> 4];
          out += kHex[c & 0xf];
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

std::string JsonNumber(double v, int decimals) {
  return std::isfinite(v) ? FormatFixed(v, decimals) : "null";
}

std::string XmlEscape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        // XML 1.0 forbids other control characters.
        out += (c < 0x20 && ch != '\t' && ch != '\n' && ch != '\r') ? ' ' : ch;
    }
  }
  return out;
}

std::string OneLine(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return s;
}

std::string LonLat(const TrackPoint& p) {
  return "[" + FormatFixed(p.lon_deg, kLatLonDecimals) + "," +
         FormatFixed(p.lat_deg, kLatLonDecimals) + "]";
}

}  // namespace

std::string TrackRole(TrackKind kind) {
  switch (kind) {
    case TrackKind::kTruth:
      return "truth";
    case TrackKind::kGnss:
      return "gnss";
    default:
      return "fused";
  }
}

std::string TrackMethod(TrackKind kind) {
  switch (kind) {
    case TrackKind::kTruth:
      return "rtk";
    case TrackKind::kGnss:
      return "gnss";
    case TrackKind::kFusedGlobal:
      return "global";
    case TrackKind::kFusedHopping:
      return "hopping";
    case TrackKind::kFusedGlobalSvo:
      return "global_svo";
    case TrackKind::kFusedHoppingSvo:
      return "hopping_svo";
  }
  return "?";
}

std::string TrackColorRgb(TrackKind kind) {
  switch (kind) {
    case TrackKind::kTruth:
      return "#ff0000";  // red
    case TrackKind::kGnss:
      return "#ffff00";  // yellow
    case TrackKind::kFusedGlobal:
      return "#0000ff";  // blue
    case TrackKind::kFusedHopping:
      return "#00ff00";  // green
    case TrackKind::kFusedGlobalSvo:
      return "#ffa500";  // orange
    case TrackKind::kFusedHoppingSvo:
      return "#ffc0cb";  // pink
  }
  return "#000000";
}

std::string TrackColorKml(TrackKind kind) {
  const std::string rgb = TrackColorRgb(kind);  // "#rrggbb"
  return "ff" + rgb.substr(5, 2) + rgb.substr(3, 2) + rgb.substr(1, 2);
}

void YawToQuaternion(double yaw_rad, double* qx, double* qy, double* qz,
                     double* qw) {
  const double half = 0.5 * WrapAngle(yaw_rad);  // in [-pi/2, pi/2)
  *qx = 0.0;
  *qy = 0.0;
  *qz = std::sin(half);
  *qw = std::cos(half);
}

std::string WriteTum(const std::vector<TrackPoint>& track, const UtmZone& zone,
                     const std::string& description) {
  std::string out;
  out +=
      "# TUM trajectory: timestamp tx ty tz qx qy qz qw (s, m, unit "
      "quaternion)\n";
  out += "# frame: UTM zone " + zone.ToString() +
         " (EPSG:" + std::to_string(zone.EpsgCode()) +
         "), tx = easting, ty = northing, tz = 0; yaw about +z, "
         "counter-clockwise from grid east\n";
  if (!description.empty()) out += "# " + OneLine(description) + "\n";
  for (const TrackPoint& p : track) {
    double qx, qy, qz, qw;
    YawToQuaternion(p.yaw_rad, &qx, &qy, &qz, &qw);
    out += FormatFixed(p.t_s, 6) + " " + FormatFixed(p.utm_x_m, 4) + " " +
           FormatFixed(p.utm_y_m, 4) + " 0.0000 " + FormatFixed(qx, 9) + " " +
           FormatFixed(qy, 9) + " " + FormatFixed(qz, 9) + " " +
           FormatFixed(qw, 9) + "\n";
  }
  return out;
}

KittiFiles WriteKitti(const std::vector<TrackPoint>& track) {
  KittiFiles files;
  for (const TrackPoint& p : track) {
    const double c = std::cos(p.yaw_rad), s = std::sin(p.yaw_rad);
    const double m[12] = {c,   -s,  0.0, p.utm_x_m,  //
                          s,   c,   0.0, p.utm_y_m,  //
                          0.0, 0.0, 1.0, 0.0};
    for (int i = 0; i < 12; ++i) {
      // Rotation entries with 9 decimals, translations with 4.
      const bool translation = i % 4 == 3;
      files.poses += FormatFixed(m[i], translation ? 4 : 9);
      files.poses += i == 11 ? "\n" : " ";
    }
    files.times += FormatFixed(p.t_s, 6) + "\n";
  }
  return files;
}

std::string WriteGeoJson(const std::vector<Track>& tracks,
                         const std::vector<FixPoint>& fixes) {
  std::vector<std::string> features;
  for (const Track& track : tracks) {
    if (track.points.empty()) continue;
    std::string geometry;
    if (track.points.size() == 1) {
      geometry =
          "{\"type\":\"Point\",\"coordinates\":" + LonLat(track.points[0]) +
          "}";
    } else {
      geometry = "{\"type\":\"LineString\",\"coordinates\":[";
      for (size_t i = 0; i < track.points.size(); ++i) {
        if (i > 0) geometry += ",";
        geometry += LonLat(track.points[i]);
      }
      geometry += "]}";
    }
    std::string props =
        "{\"name\":" + JsonString(track.name) +
        ",\"role\":" + JsonString(TrackRole(track.kind)) +
        ",\"method\":" + JsonString(TrackMethod(track.kind)) +
        ",\"points\":" + std::to_string(track.points.size()) +
        ",\"t_start\":" + JsonNumber(track.points.front().t_s, 3) +
        ",\"t_end\":" + JsonNumber(track.points.back().t_s, 3) +
        ",\"stroke\":" + JsonString(TrackColorRgb(track.kind)) +
        ",\"stroke-width\":3}";
    features.push_back("{\"type\":\"Feature\",\"geometry\":" + geometry +
                       ",\"properties\":" + props + "}");
  }
  for (const FixPoint& f : fixes) {
    const std::string geometry = "{\"type\":\"Point\",\"coordinates\":[" +
                                 FormatFixed(f.lon_deg, kLatLonDecimals) + "," +
                                 FormatFixed(f.lat_deg, kLatLonDecimals) + "]}";
    const std::string props =
        "{\"kind\":\"gnss_fix\",\"t\":" + JsonNumber(f.t_s, 3) +
        ",\"accepted\":" + (f.accepted ? "true" : "false") +
        ",\"reason\":" + JsonString(f.reason) +
        ",\"epx\":" + JsonNumber(f.epx_m, 3) +
        ",\"epy\":" + JsonNumber(f.epy_m, 3) +
        ",\"marker-color\":" + JsonString(f.accepted ? "#ffff00" : "#808080") +
        ",\"marker-size\":\"small\"}";
    features.push_back("{\"type\":\"Feature\",\"geometry\":" + geometry +
                       ",\"properties\":" + props + "}");
  }
  std::string out = "{\"type\":\"FeatureCollection\",\"features\":[";
  for (size_t i = 0; i < features.size(); ++i) {
    out += i == 0 ? "\n" : ",\n";
    out += features[i];
  }
  out += "\n]}\n";
  return out;
}

std::string WriteKml(const std::vector<Track>& tracks,
                     const std::string& document_name) {
  std::string out =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n"
      "<Document>\n"
      "<name>" +
      XmlEscape(document_name) + "</name>\n";
  const TrackKind kinds[] = {
      TrackKind::kTruth,          TrackKind::kGnss,
      TrackKind::kFusedGlobal,    TrackKind::kFusedHopping,
      TrackKind::kFusedGlobalSvo, TrackKind::kFusedHoppingSvo};
  for (TrackKind kind : kinds) {
    out += "<Style id=\"" + TrackMethod(kind) + "\"><LineStyle><color>" +
           TrackColorKml(kind) +
           "</color><width>3</width></LineStyle></Style>\n";
  }
  for (const Track& track : tracks) {
    if (track.points.empty()) continue;
    out += "<Placemark>\n<name>" + XmlEscape(track.name) + "</name>\n";
    out += "<description>" +
           XmlEscape(TrackRole(track.kind) + ", " + TrackMethod(track.kind) +
                     ", " + std::to_string(track.points.size()) + " points") +
           "</description>\n";
    out += "<styleUrl>#" + TrackMethod(track.kind) + "</styleUrl>\n";
    if (track.points.size() == 1) {
      out += "<Point><coordinates>" +
             FormatFixed(track.points[0].lon_deg, kLatLonDecimals) + "," +
             FormatFixed(track.points[0].lat_deg, kLatLonDecimals) +
             ",0</coordinates></Point>\n";
    } else {
      out +=
          "<LineString>\n<tessellate>1</tessellate>\n"
          "<altitudeMode>clampToGround</altitudeMode>\n<coordinates>\n";
      for (const TrackPoint& p : track.points) {
        out += FormatFixed(p.lon_deg, kLatLonDecimals) + "," +
               FormatFixed(p.lat_deg, kLatLonDecimals) + ",0\n";
      }
      out += "</coordinates>\n</LineString>\n";
    }
    out += "</Placemark>\n";
  }
  out += "</Document>\n</kml>\n";
  return out;
}

}  // namespace pgloc
