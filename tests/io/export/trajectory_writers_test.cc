#include "io/export/trajectory_writers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "common/angles.h"

namespace pgloc {
namespace {

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

// Whitespace-separated numbers of a line; fails the test on anything else.
std::vector<double> Numbers(const std::string& line) {
  std::vector<double> out;
  std::istringstream in(line);
  std::string token;
  while (in >> token) {
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    EXPECT_EQ(*end, '\0') << "not a number: " << token << " in " << line;
    out.push_back(v);
  }
  return out;
}

UtmZone Zone53N() {
  UtmZone z;
  z.zone = 53;
  z.north = true;
  return z;
}

std::vector<TrackPoint> SmallTrack() {
  TrackPoint a;
  a.t_s = 553950.0;
  a.lat_deg = 35.165318215;
  a.lon_deg = 136.881460576;
  a.utm_x_m = 489136.123456;
  a.utm_y_m = 3891234.98765;
  a.yaw_rad = 0.0;
  TrackPoint b = a;
  b.t_s = 553951.25;
  b.lat_deg = 35.1653;
  b.lon_deg = 136.8815;
  b.utm_x_m = 489137.5;
  b.utm_y_m = 3891235.5;
  b.yaw_rad = kPi / 2;
  TrackPoint c = b;
  c.t_s = 553952.5;
  c.yaw_rad = -3.0;  // beyond -pi/2 .. pi/2: w must stay >= 0
  return {a, b, c};
}

TEST(YawToQuaternionTest, UnitAndEncodesYaw) {
  for (double yaw = -10.0; yaw <= 10.0; yaw += 0.01) {
    double qx, qy, qz, qw;
    YawToQuaternion(yaw, &qx, &qy, &qz, &qw);
    EXPECT_EQ(qx, 0.0);
    EXPECT_EQ(qy, 0.0);
    EXPECT_NEAR(qx * qx + qy * qy + qz * qz + qw * qw, 1.0, 1e-15);
    EXPECT_GE(qw, 0.0);
    // Rotation matrix entry R(1,0) = 2 (qx qy + qw qz) = sin(yaw) and
    // R(0,0) = 1 - 2 (qy^2 + qz^2) = cos(yaw).
    EXPECT_NEAR(2 * (qx * qy + qw * qz), std::sin(yaw), 1e-12);
    EXPECT_NEAR(1 - 2 * (qy * qy + qz * qz), std::cos(yaw), 1e-12);
  }
}

TEST(WriteTumTest, ExactSmallOutput) {
  const std::string tum = WriteTum(SmallTrack(), Zone53N(), "fused\nG2");
  const std::string expected =
      "# TUM trajectory: timestamp tx ty tz qx qy qz qw (s, m, unit "
      "quaternion)\n"
      "# frame: UTM zone 53N (EPSG:32653), tx = easting, ty = northing, tz = "
      "0; yaw about +z, counter-clockwise from grid east\n"
      "# fused G2\n"
      "553950.000000 489136.1235 3891234.9877 0.0000 0.000000000 0.000000000 "
      "0.000000000 1.000000000\n"
      "553951.250000 489137.5000 3891235.5000 0.0000 0.000000000 0.000000000 "
      "0.707106781 0.707106781\n"
      "553952.500000 489137.5000 3891235.5000 0.0000 0.000000000 0.000000000 "
      "-0.997494987 0.070737202\n";
  EXPECT_EQ(tum, expected);
}

// The published TUM definition (vision.in.tum.de/data/datasets/rgbd-dataset/
// file_formats): "timestamp tx ty tz qx qy qz qw" per line, '#' comments.
TEST(WriteTumTest, ParsesBackPerTheFormatDefinition) {
  const std::vector<TrackPoint> track = SmallTrack();
  const std::vector<std::string> lines = Lines(WriteTum(track, Zone53N()));
  size_t pose = 0;
  for (const std::string& line : lines) {
    if (line.empty() || line[0] == '#') continue;
    const std::vector<double> v = Numbers(line);
    ASSERT_EQ(v.size(), 8u) << line;
    ASSERT_LT(pose, track.size());
    const TrackPoint& p = track[pose];
    EXPECT_NEAR(v[0], p.t_s, 5e-7);
    EXPECT_NEAR(v[1], p.utm_x_m, 5e-5);
    EXPECT_NEAR(v[2], p.utm_y_m, 5e-5);
    EXPECT_EQ(v[3], 0.0);
    EXPECT_NEAR(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7], 1.0,
                1e-8);
    EXPECT_NEAR(WrapAngle(2 * std::atan2(v[6], v[7]) - p.yaw_rad), 0.0, 1e-8);
    ++pose;
  }
  EXPECT_EQ(pose, track.size());
  EXPECT_NE(lines[1].find("EPSG:32653"), std::string::npos);
  UtmZone south;
  south.zone = 59;
  south.north = false;
  EXPECT_NE(WriteTum(track, south).find("UTM zone 59S (EPSG:32759)"),
            std::string::npos);
  EXPECT_EQ(Lines(WriteTum({}, Zone53N())).size(), 2u);  // comments only
}

TEST(WriteKittiTest, MatricesAndTimes) {
  const std::vector<TrackPoint> track = SmallTrack();
  const KittiFiles files = WriteKitti(track);
  const std::vector<std::string> poses = Lines(files.poses);
  const std::vector<std::string> times = Lines(files.times);
  ASSERT_EQ(poses.size(), track.size());
  ASSERT_EQ(times.size(), track.size());
  EXPECT_EQ(poses[0],
            "1.000000000 0.000000000 0.000000000 489136.1235 0.000000000 "
            "1.000000000 0.000000000 3891234.9877 0.000000000 0.000000000 "
            "1.000000000 0.0000");
  EXPECT_EQ(times[1], "553951.250000");
  for (size_t i = 0; i < track.size(); ++i) {
    const std::vector<double> m = Numbers(poses[i]);
    ASSERT_EQ(m.size(), 12u);
    // R = [m0 m1 m2; m4 m5 m6; m8 m9 m10] orthonormal, det 1, yaw about z.
    const double r[3][3] = {
        {m[0], m[1], m[2]}, {m[4], m[5], m[6]}, {m[8], m[9], m[10]}};
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        double dot = 0;
        for (int k = 0; k < 3; ++k) dot += r[a][k] * r[b][k];
        EXPECT_NEAR(dot, a == b ? 1.0 : 0.0, 1e-8);
      }
    }
    const double det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) -
                       r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0]) +
                       r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
    EXPECT_NEAR(det, 1.0, 1e-8);
    EXPECT_NEAR(WrapAngle(std::atan2(r[1][0], r[0][0]) - track[i].yaw_rad), 0.0,
                1e-8);
    EXPECT_NEAR(m[3], track[i].utm_x_m, 5e-5);
    EXPECT_NEAR(m[7], track[i].utm_y_m, 5e-5);
    EXPECT_EQ(m[11], 0.0);
    EXPECT_NEAR(Numbers(times[i])[0], track[i].t_s, 5e-7);
  }
}

// ---------------------------------------------------------------------------
// A small strict JSON parser (RFC 8259), enough to check the GeoJSON.

struct Json {
  enum class Type {
    kNull,
    kBool,
    kNumber,
    kString,
    kArray,
    kObject
  } type = Type::kNull;
  bool boolean = false;
  double number = 0;
  std::string text;
  std::vector<Json> items;
  std::vector<std::pair<std::string, Json>> members;
  const Json* Get(const std::string& key) const {
    for (const auto& [k, v] : members) {
      if (k == key) return &v;
    }
    return nullptr;
  }
};

class JsonParser {
 public:
  explicit JsonParser(std::string s) : s_(std::move(s)) {}
  bool Parse(Json* out) {
    if (!Value(out)) return false;
    Space();
    return pos_ == s_.size();
  }
  size_t pos() const { return pos_; }

 private:
  void Space() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\n' ||
                                s_[pos_] == '\r' || s_[pos_] == '\t')) {
      ++pos_;
    }
  }
  bool Literal(const char* word) {
    const std::string w(word);
    if (s_.compare(pos_, w.size(), w) != 0) return false;
    pos_ += w.size();
    return true;
  }
  bool String(std::string* out) {
    if (s_[pos_] != '"') return false;
    ++pos_;
    while (pos_ < s_.size() && s_[pos_] != '"') {
      const char c = s_[pos_++];
      if (static_cast<unsigned char>(c) < 0x20) return false;
      if (c != '\\') {
        *out += c;
        continue;
      }
      if (pos_ >= s_.size()) return false;
      const char e = s_[pos_++];
      if (e == 'u') {
        if (pos_ + 4 > s_.size()) return false;
        *out += static_cast<char>(
            std::strtol(s_.substr(pos_, 4).c_str(), nullptr, 16));
        pos_ += 4;
      } else if (e == 'n') {
        *out += '\n';
      } else if (e == 't') {
        *out += '\t';
      } else if (e == 'r') {
        *out += '\r';
      } else if (e == '"' || e == '\\' || e == '/') {
        *out += e;
      } else {
        return false;
      }
    }
    if (pos_ >= s_.size()) return false;
    ++pos_;
    return true;
  }
  bool Value(Json* out) {
    Space();
    if (pos_ >= s_.size()) return false;
    const char c = s_[pos_];
    if (c == '{') {
      out->type = Json::Type::kObject;
      ++pos_;
      Space();
      if (s_[pos_] == '}') return ++pos_, true;
      while (true) {
        Space();
        std::string key;
        if (!String(&key)) return false;
        Space();
        if (s_[pos_++] != ':') return false;
        Json v;
        if (!Value(&v)) return false;
        out->members.emplace_back(key, v);
        Space();
        if (s_[pos_] == ',') {
          ++pos_;
          continue;
        }
        return s_[pos_++] == '}';
      }
    }
    if (c == '[') {
      out->type = Json::Type::kArray;
      ++pos_;
      Space();
      if (s_[pos_] == ']') return ++pos_, true;
      while (true) {
        Json v;
        if (!Value(&v)) return false;
        out->items.push_back(v);
        Space();
        if (s_[pos_] == ',') {
          ++pos_;
          continue;
        }
        return s_[pos_++] == ']';
      }
    }
    if (c == '"') {
      out->type = Json::Type::kString;
      return String(&out->text);
    }
    if (Literal("true")) {
      out->type = Json::Type::kBool;
      out->boolean = true;
      return true;
    }
    if (Literal("false")) {
      out->type = Json::Type::kBool;
      return true;
    }
    if (Literal("null")) return true;
    // Number: -?(0|[1-9][0-9]*)(.[0-9]+)?([eE][+-]?[0-9]+)?
    const size_t start = pos_;
    if (s_[pos_] == '-') ++pos_;
    if (pos_ >= s_.size() ||
        !std::isdigit(static_cast<unsigned char>(s_[pos_]))) {
      return false;
    }
    if (s_[pos_] == '0' && pos_ + 1 < s_.size() &&
        std::isdigit(static_cast<unsigned char>(s_[pos_ + 1]))) {
      return false;  // leading zero
    }
    while (pos_ < s_.size() &&
           (std::isdigit(static_cast<unsigned char>(s_[pos_])) ||
            s_[pos_] == '.' || s_[pos_] == 'e' || s_[pos_] == 'E' ||
            s_[pos_] == '+' || s_[pos_] == '-')) {
      ++pos_;
    }
    out->type = Json::Type::kNumber;
    char* end = nullptr;
    const std::string num = s_.substr(start, pos_ - start);
    out->number = std::strtod(num.c_str(), &end);
    return *end == '\0';
  }
  std::string s_;
  size_t pos_ = 0;
};

TEST(WriteGeoJsonTest, ValidFeatureCollectionLonLatOrder) {
  Track fused;
  fused.name = "fused \"g2\"\nglobal";
  fused.kind = TrackKind::kFusedGlobal;
  fused.points = SmallTrack();
  Track truth;
  truth.name = "rtk";
  truth.kind = TrackKind::kTruth;
  truth.points = {SmallTrack()[0]};  // one point: a Point, not a LineString
  Track empty;
  empty.kind = TrackKind::kGnss;
  FixPoint ok;
  ok.t_s = 553950;
  ok.lat_deg = 35.1653;
  ok.lon_deg = 136.8815;
  ok.epx_m = 4.0832;
  ok.epy_m = 4.9444;
  FixPoint rejected = ok;
  rejected.accepted = false;
  rejected.reason = "translation 12.3 m > 10 m";
  rejected.epx_m = std::nan("");
  const std::string text = WriteGeoJson({fused, truth, empty}, {ok, rejected});

  Json root;
  JsonParser parser(text);
  ASSERT_TRUE(parser.Parse(&root))
      << "invalid JSON near byte " << parser.pos() << ":\n"
      << text;
  ASSERT_EQ(root.type, Json::Type::kObject);
  EXPECT_EQ(root.Get("type")->text, "FeatureCollection");
  const Json* features = root.Get("features");
  ASSERT_NE(features, nullptr);
  ASSERT_EQ(features->items.size(), 4u);  // empty track left out

  const Json& line = features->items[0];
  EXPECT_EQ(line.Get("type")->text, "Feature");
  const Json* geometry = line.Get("geometry");
  EXPECT_EQ(geometry->Get("type")->text, "LineString");
  const Json* coords = geometry->Get("coordinates");
  ASSERT_EQ(coords->items.size(), 3u);
  // RFC 7946 3.1.1: [longitude, latitude].
  EXPECT_NEAR(coords->items[0].items[0].number, 136.881460576, 5e-9);
  EXPECT_NEAR(coords->items[0].items[1].number, 35.165318215, 5e-9);
  const Json* props = line.Get("properties");
  EXPECT_EQ(props->Get("name")->text, "fused \"g2\"\nglobal");
  EXPECT_EQ(props->Get("role")->text, "fused");
  EXPECT_EQ(props->Get("method")->text, "global");
  EXPECT_EQ(props->Get("stroke")->text, "#0000ff");
  EXPECT_EQ(props->Get("points")->number, 3);

  const Json& point = features->items[1];
  EXPECT_EQ(point.Get("geometry")->Get("type")->text, "Point");
  EXPECT_EQ(point.Get("properties")->Get("role")->text, "truth");
  EXPECT_EQ(point.Get("properties")->Get("stroke")->text, "#ff0000");

  const Json& f0 = features->items[2];
  const Json* p0 = f0.Get("properties");
  EXPECT_EQ(p0->Get("kind")->text, "gnss_fix");
  EXPECT_TRUE(p0->Get("accepted")->boolean);
  EXPECT_EQ(p0->Get("reason")->text, "");
  EXPECT_NEAR(p0->Get("epx")->number, 4.083, 1e-9);
  EXPECT_NEAR(p0->Get("epy")->number, 4.944, 1e-9);
  EXPECT_NEAR(f0.Get("geometry")->Get("coordinates")->items[0].number, 136.8815,
              1e-12);
  const Json* p1 = features->items[3].Get("properties");
  EXPECT_EQ(p1->Get("accepted")->type, Json::Type::kBool);
  EXPECT_FALSE(p1->Get("accepted")->boolean);
  EXPECT_EQ(p1->Get("reason")->text, "translation 12.3 m > 10 m");
  EXPECT_EQ(p1->Get("epx")->type, Json::Type::kNull);  // NaN -> null

  // Nothing at all is still a valid, empty collection.
  Json none;
  const std::string empty_text = WriteGeoJson({}, {});
  JsonParser empty_parser(empty_text);
  ASSERT_TRUE(empty_parser.Parse(&none));
  EXPECT_TRUE(none.Get("features")->items.empty());
}

// A reference without heading gets the direction of travel over 2 m, held
// through a standstill and back-filled before the first move.
TEST(HeadingFromTrackTest, DirectionOfTravelHeldThroughStandstill) {
  std::vector<TrackPoint> t;
  auto add = [&](double x, double y) {
    TrackPoint p;
    p.t_s = static_cast<double>(t.size());
    p.utm_x_m = x;
    p.utm_y_m = y;
    t.push_back(p);
  };
  add(0, 0);
  add(0.01, -0.01);  // jitter while parked
  for (int i = 1; i <= 10; ++i) add(0, i);      // north, 1 m a sample
  for (int i = 0; i < 5; ++i) add(0.005 * (i % 2), 10);  // stop
  for (int i = 1; i <= 10; ++i) add(-i, 10);    // west
  ASSERT_TRUE(HeadingFromTrack(&t));
  EXPECT_NEAR(t[0].yaw_rad, kPi / 2, 0.02);  // back-filled from the first move
  EXPECT_NEAR(t[6].yaw_rad, kPi / 2, 1e-9);
  for (int i = 12; i < 17; ++i) EXPECT_NEAR(t[i].yaw_rad, kPi / 2, 0.8) << i;
  EXPECT_NEAR(t[13].yaw_rad, t[12].yaw_rad, 0.8);
  EXPECT_NEAR(std::abs(t[24].yaw_rad), kPi, 1e-9);  // west
  // Parked throughout: no heading.
  std::vector<TrackPoint> parked(3);
  parked[1].utm_x_m = 0.01;
  EXPECT_FALSE(HeadingFromTrack(&parked));
  EXPECT_EQ(parked[1].yaw_rad, 0.0);
}

// RFC 7946 3.1.9: a line across the antimeridian is a MultiLineString cut at
// +-180, at the latitude interpolated along the crossing step.
TEST(WriteGeoJsonTest, LineAcrossTheAntimeridianIsSplit) {
  // Eastward across: 179.9 -> -179.9 (0.2 degrees, not 359.8).
  const auto east = SplitAtAntimeridian(
      {{179.8, -40.0}, {179.9, -40.0}, {-179.9, -41.0}, {-179.8, -41.0}});
  ASSERT_EQ(east.size(), 2u);
  ASSERT_EQ(east[0].size(), 3u);
  ASSERT_EQ(east[1].size(), 3u);
  EXPECT_EQ(east[0][2].first, 180.0);
  EXPECT_NEAR(east[0][2].second, -40.5, 1e-9);  // half way
  EXPECT_EQ(east[1][0].first, -180.0);
  EXPECT_NEAR(east[1][0].second, -40.5, 1e-9);
  EXPECT_EQ(east[1][1].first, -179.9);
  // Westward, twice (back and forth), off centre: 1/4 of the step.
  const auto west = SplitAtAntimeridian(
      {{-179.95, 10.0}, {179.85, 14.0}, {-179.9, 15.0}});
  ASSERT_EQ(west.size(), 3u);
  EXPECT_EQ(west[0].back().first, -180.0);
  EXPECT_NEAR(west[0].back().second, 11.0, 1e-9);
  EXPECT_EQ(west[1].front().first, 180.0);
  EXPECT_EQ(west[1].back().first, 180.0);
  EXPECT_NEAR(west[1].back().second, 14.6, 1e-9);  // 0.15 of 0.25 degrees
  EXPECT_EQ(west[2].front().first, -180.0);
  // Not across: one part, unchanged.
  const auto none = SplitAtAntimeridian({{170.0, 1.0}, {-170.0 + 340.0, 2.0}});
  ASSERT_EQ(none.size(), 1u);
  EXPECT_EQ(none[0].size(), 2u);

  Track t;
  t.name = "across";
  t.kind = TrackKind::kTruth;
  for (const auto& [lon, lat] : {std::pair<double, double>{179.9, -40.0},
                                 {-179.9, -41.0}}) {
    TrackPoint p;
    p.lon_deg = lon;
    p.lat_deg = lat;
    t.points.push_back(p);
  }
  const std::string text = WriteGeoJson({t}, {});
  Json root;
  JsonParser parser(text);
  ASSERT_TRUE(parser.Parse(&root)) << text;
  const Json* g = root.Get("features")->items[0].Get("geometry");
  EXPECT_EQ(g->Get("type")->text, "MultiLineString");
  const Json* lines = g->Get("coordinates");
  ASSERT_EQ(lines->items.size(), 2u);
  EXPECT_EQ(lines->items[0].items[1].items[0].number, 180.0);
  EXPECT_EQ(lines->items[1].items[0].items[0].number, -180.0);
  EXPECT_EQ(lines->items[1].items[1].items[0].number, -179.9);
  EXPECT_NE(text.find("[[[179.9,-40.0],[180.0,-40.5]],[[-180.0,-40.5],[-179.9,-41.0]]]"),
            std::string::npos)
      << text;
}

// ---------------------------------------------------------------------------
// A small XML well-formedness check: every element closed in order,
// attributes quoted, only the five predefined entities.

bool WellFormedXml(const std::string& s, std::string* error,
                   std::multimap<std::string, std::string>* texts) {
  std::vector<std::string> stack;
  size_t i = 0;
  std::string text;
  while (i < s.size()) {
    if (s[i] == '&') {
      bool ok = false;
      for (const char* e : {"&amp;", "&lt;", "&gt;", "&quot;", "&apos;"}) {
        if (s.compare(i, std::string(e).size(), e) == 0) ok = true;
      }
      if (!ok) return *error = "bad entity at " + std::to_string(i), false;
    }
    if (s[i] != '<') {
      text += s[i++];
      continue;
    }
    const size_t close = s.find('>', i);
    if (close == std::string::npos) return *error = "unclosed tag", false;
    const std::string tag = s.substr(i + 1, close - i - 1);
    i = close + 1;
    if (tag[0] == '?') continue;  // declaration
    if (tag[0] == '/') {
      if (stack.empty() || stack.back() != tag.substr(1)) {
        return *error = "mismatched </" + tag.substr(1) + ">", false;
      }
      texts->emplace(stack.back(), text);
      stack.pop_back();
      text.clear();
      continue;
    }
    const bool self_closing = tag.back() == '/';
    const std::string name = tag.substr(0, tag.find_first_of(" /"));
    size_t quotes = 0;
    for (char c : tag) quotes += c == '"';
    if (quotes % 2 != 0) return *error = "unbalanced quotes in <" + name, false;
    if (!self_closing) stack.push_back(name);
    text.clear();
  }
  if (!stack.empty()) return *error = "unclosed <" + stack.back() + ">", false;
  return true;
}

TEST(WriteKmlTest, WellFormedWithFigure12Colours) {
  Track truth{"rtk <reference> & co", TrackKind::kTruth, SmallTrack()};
  Track gnss{"gnss", TrackKind::kGnss, SmallTrack()};
  Track global{"global", TrackKind::kFusedGlobal, SmallTrack()};
  Track hopping{"hopping", TrackKind::kFusedHopping, SmallTrack()};
  const std::string kml =
      WriteKml({truth, gnss, global, hopping}, "drive \"nagoya\"");
  std::string error;
  std::multimap<std::string, std::string> texts;
  ASSERT_TRUE(WellFormedXml(kml, &error, &texts)) << error << "\n" << kml;
  EXPECT_EQ(kml.find("<kml xmlns=\"http://www.opengis.net/kml/2.2\">"),
            std::string("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n").size());
  // KML colours are aabbggrr: RTK red, GNSS yellow, GO1 blue, LO1 green.
  EXPECT_NE(kml.find("<Style id=\"rtk\"><LineStyle><color>ff0000ff</color>"),
            std::string::npos);
  EXPECT_NE(kml.find("<Style id=\"gnss\"><LineStyle><color>ff00ffff</color>"),
            std::string::npos);
  EXPECT_NE(kml.find("<Style id=\"global\"><LineStyle><color>ffff0000</color>"),
            std::string::npos);
  EXPECT_NE(
      kml.find("<Style id=\"hopping\"><LineStyle><color>ff00ff00</color>"),
      std::string::npos);
  EXPECT_EQ(TrackColorKml(TrackKind::kFusedGlobalSvo), "ff00a5ff");   // orange
  EXPECT_EQ(TrackColorKml(TrackKind::kFusedHoppingSvo), "ffcbc0ff");  // pink
  EXPECT_NE(kml.find("<name>rtk &lt;reference&gt; &amp; co</name>"),
            std::string::npos);
  EXPECT_NE(kml.find("<name>drive &quot;nagoya&quot;</name>"),
            std::string::npos);
  EXPECT_NE(kml.find("<styleUrl>#hopping</styleUrl>"), std::string::npos);
  // Coordinates: "lon,lat,0" tuples.
  EXPECT_EQ(texts.count("coordinates"), 4u);
  const std::string coords = texts.find("coordinates")->second;
  std::istringstream in(coords);
  std::string tuple;
  int n = 0;
  while (in >> tuple) {
    double lon = 0, lat = 0, alt = 1;
    ASSERT_EQ(std::sscanf(tuple.c_str(), "%lf,%lf,%lf", &lon, &lat, &alt), 3)
        << tuple;
    EXPECT_NEAR(lon, SmallTrack()[static_cast<size_t>(n)].lon_deg, 5e-9);
    EXPECT_NEAR(lat, SmallTrack()[static_cast<size_t>(n)].lat_deg, 5e-9);
    EXPECT_EQ(alt, 0.0);
    ++n;
  }
  EXPECT_EQ(n, 3);
}

}  // namespace
}  // namespace pgloc
