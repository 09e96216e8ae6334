#include "io/export/trajectory_writers.h"

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <utility>

#include "common/angles.h"
#include "io/text/format_util.h"

namespace pgloc {
namespace {

constexpr int kLatLonDecimals = 8;  // ~1 mm

using Json = nlohmann::ordered_json;

// `v` rounded to `decimals` decimals, null if not finite (nlohmann writes
// the shortest text that reads back to it).
Json Fixed(double v, int decimals) {
  if (!std::isfinite(v)) return nullptr;
  return std::strtod(FormatFixed(v, decimals).c_str(), nullptr);
}

Json LonLatJson(double lon_deg, double lat_deg) {
  return Json::array(
      {Fixed(lon_deg, kLatLonDecimals), Fixed(lat_deg, kLatLonDecimals)});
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

bool HeadingFromTrack(std::vector<TrackPoint>* track, double baseline_m) {
  std::vector<TrackPoint>& t = *track;
  const size_t n = t.size();
  std::vector<double> s(n, 0.0);  // distance along the track, m
  for (size_t i = 1; i < n; ++i) {
    s[i] = s[i - 1] + std::hypot(t[i].utm_x_m - t[i - 1].utm_x_m,
                                 t[i].utm_y_m - t[i - 1].utm_y_m);
  }
  const double half = 0.5 * baseline_m;
  bool any = false;
  double held = 0.0;
  size_t first_valid = n;
  size_t j = 0, k = 0;  // behind / ahead, both move forward only
  for (size_t i = 0; i < n; ++i) {
    while (j + 1 <= i && s[i] - s[j + 1] >= half) ++j;
    if (k < i) k = i;
    while (k + 1 < n && s[k] - s[i] < half) ++k;
    const double dx = t[k].utm_x_m - t[j].utm_x_m;
    const double dy = t[k].utm_y_m - t[j].utm_y_m;
    if (std::hypot(dx, dy) >= half) {
      held = std::atan2(dy, dx);
      if (!any) first_valid = i;
      any = true;
    }
    t[i].yaw_rad = held;
  }
  if (!any) return false;
  for (size_t i = 0; i < first_valid; ++i)
    t[i].yaw_rad = t[first_valid].yaw_rad;
  return true;
}

std::vector<std::vector<std::pair<double, double>>> SplitAtAntimeridian(
    const std::vector<std::pair<double, double>>& lon_lat) {
  std::vector<std::vector<std::pair<double, double>>> parts(1);
  for (size_t i = 0; i < lon_lat.size(); ++i) {
    if (i > 0) {
      const auto [lon0, lat0] = lon_lat[i - 1];
      const auto [lon1, lat1] = lon_lat[i];
      // A step of more than 180 degrees of longitude is the short way
      // round, across +-180: end this part on the meridian, start the next
      // on the other side, at the latitude interpolated along the step.
      if (std::abs(lon1 - lon0) > 180.0) {
        const double east = lon0 > lon1 ? 180.0 : -180.0;  // lon0's side
        const double lon1_unwrapped = lon1 + 2.0 * east;
        const double f = (east - lon0) / (lon1_unwrapped - lon0);
        const double lat = lat0 + f * (lat1 - lat0);
        parts.back().push_back({east, lat});
        parts.emplace_back();
        parts.back().push_back({-east, lat});
      }
    }
    parts.back().push_back(lon_lat[i]);
  }
  return parts;
}

std::string WriteGeoJson(const std::vector<Track>& tracks,
                         const std::vector<FixPoint>& fixes) {
  std::vector<Json> features;
  for (const Track& track : tracks) {
    if (track.points.empty()) continue;
    Json geometry = Json::object();
    if (track.points.size() == 1) {
      geometry["type"] = "Point";
      geometry["coordinates"] =
          LonLatJson(track.points[0].lon_deg, track.points[0].lat_deg);
    } else {
      std::vector<std::pair<double, double>> lon_lat;
      for (const TrackPoint& p : track.points)
        lon_lat.push_back({p.lon_deg, p.lat_deg});
      const auto parts = SplitAtAntimeridian(lon_lat);
      auto line = [](const std::vector<std::pair<double, double>>& part) {
        Json coords = Json::array();
        for (const auto& [lon, lat] : part)
          coords.push_back(LonLatJson(lon, lat));
        return coords;
      };
      if (parts.size() == 1) {
        geometry["type"] = "LineString";
        geometry["coordinates"] = line(parts[0]);
      } else {
        // RFC 7946 3.1.9: a line across the antimeridian is cut there.
        geometry["type"] = "MultiLineString";
        Json lines = Json::array();
        for (const auto& part : parts) lines.push_back(line(part));
        geometry["coordinates"] = std::move(lines);
      }
    }
    Json props = Json::object();
    props["name"] = track.name;
    props["role"] = TrackRole(track.kind);
    props["method"] = TrackMethod(track.kind);
    props["points"] = track.points.size();
    props["t_start"] = Fixed(track.points.front().t_s, 3);
    props["t_end"] = Fixed(track.points.back().t_s, 3);
    props["stroke"] = TrackColorRgb(track.kind);
    props["stroke-width"] = 3;
    features.push_back(Json{{"type", "Feature"},
                            {"geometry", std::move(geometry)},
                            {"properties", std::move(props)}});
  }
  for (const FixPoint& f : fixes) {
    Json props = Json::object();
    props["kind"] = "gnss_fix";
    props["t"] = Fixed(f.t_s, 3);
    props["accepted"] = f.accepted;
    props["reason"] = f.reason;
    props["epx"] = Fixed(f.epx_m, 3);
    props["epy"] = Fixed(f.epy_m, 3);
    props["marker-color"] = f.accepted ? "#ffff00" : "#808080";
    props["marker-size"] = "small";
    features.push_back(
        Json{{"type", "Feature"},
             {"geometry",
              {{"type", "Point"},
               {"coordinates", LonLatJson(f.lon_deg, f.lat_deg)}}},
             {"properties", std::move(props)}});
  }
  // One feature a line, so the file diffs and greps well.
  std::string out = "{\"type\":\"FeatureCollection\",\"features\":[";
  for (size_t i = 0; i < features.size(); ++i) {
    out += i == 0 ? "\n" : ",\n";
    out += features[i].dump(-1, ' ', false, Json::error_handler_t::replace);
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
