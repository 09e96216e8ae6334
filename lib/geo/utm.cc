#include "geo/utm.h"

#include <GeographicLib/UTMUPS.hpp>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "common/angles.h"

namespace pgloc {
namespace {

bool ValidLatLon(double lat_deg, double lon_deg) {
  return std::isfinite(lat_deg) && std::isfinite(lon_deg) &&
         std::fabs(lat_deg) <= 90.0 && std::fabs(lon_deg) <= 180.0;
}

// A programmer error (the caller did not validate): CHECK semantics without
// pulling glog into the geo module.
[[noreturn]] void Fatal(const char* what, double lat_deg, double lon_deg) {
  std::fprintf(stderr, "pgloc: internal error: %s (%.17g, %.17g)\n", what,
               lat_deg, lon_deg);
  std::abort();
}

}  // namespace

std::string UtmZone::ToString() const {
  if (is_ups()) return north ? "UPS-N" : "UPS-S";
  return std::to_string(zone) + (north ? "N" : "S");
}

int UtmZone::EpsgCode() const {
  // EPSG:32661 is "WGS 84 / UPS North (N,E)", 32761 "WGS 84 / UPS South";
  // 32600 / 32700 do not exist.
  if (is_ups()) return north ? 32661 : 32761;
  return (north ? 32600 : 32700) + zone;
}

StatusOr<UtmZone> ParseUtmZone(const std::string& text) {
  std::string t;
  for (char c : text)
    if (!std::isspace(static_cast<unsigned char>(c)) && c != '"' && c != '\'')
      t += c;
  std::string upper;
  for (char c : t) upper += static_cast<char>(std::toupper(c));
  // UPS: "UPS-N", "UPSN", "UPS N" (blanks are gone), or a polar MGRS band.
  if (upper == "UPS-N" || upper == "UPSN" || upper == "Y" || upper == "Z") {
    return UtmZone{0, true};
  }
  if (upper == "UPS-S" || upper == "UPSS" || upper == "A" || upper == "B") {
    return UtmZone{0, false};
  }
  size_t i = 0;
  while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i;
  if (i == 0 || i > 2 || i + 1 != t.size()) {
    return InvalidArgumentError("bad UTM zone '" + text +
                                "': expected a number 1-60 and a latitude "
                                "band letter, e.g. 32U (or UPS-N / UPS-S)");
  }
  UtmZone z;
  z.zone =
      std::atoi(t.substr(0, i).c_str());  // 1-2 digits, checked above; no throw
  const char band = static_cast<char>(std::toupper(t[i]));
  if (z.zone < 1 || z.zone > 60 || band < 'C' || band > 'X' || band == 'I' ||
      band == 'O') {
    return InvalidArgumentError("bad UTM zone '" + text + "'");
  }
  z.north = band >= 'N';
  return z;
}

UtmZone StandardZone(double lat_deg, double lon_deg) {
  if (!ValidLatLon(lat_deg, lon_deg))
    Fatal("StandardZone of an invalid point", lat_deg, lon_deg);
  UtmZone z;
  try {
    z.zone = GeographicLib::UTMUPS::StandardZone(lat_deg, lon_deg);
  } catch (const std::exception&) {
    Fatal("GeographicLib rejected a valid point", lat_deg, lon_deg);
  }
  z.north = lat_deg >= 0.0;
  return z;
}

void ZoneVote::Add(double lat_deg, double lon_deg) {
  if (!ValidLatLon(lat_deg, lon_deg)) return;
  const UtmZone z = StandardZone(lat_deg, lon_deg);
  Count& c = counts_[{z.zone, z.north}];
  if (c.n == 0) c.first = added_;
  ++c.n;
  ++added_;
}

UtmZone ZoneVote::Winner() const {
  if (counts_.empty()) Fatal("ZoneVote::Winner without a point", 0.0, 0.0);
  auto best = counts_.begin();
  for (auto it = counts_.begin(); it != counts_.end(); ++it) {
    if (it->second.n > best->second.n ||
        (it->second.n == best->second.n &&
         it->second.first < best->second.first)) {
      best = it;
    }
  }
  return UtmZone{best->first.first, best->first.second};
}

namespace {

// GeographicLib's forward projection in `zone`; false (why set) where it
// throws or the point is invalid.
bool ForwardInZone(const UtmZone& zone, double lat_deg, double lon_deg,
                   double* x, double* y, double* gamma_deg, std::string* why) {
  if (!ValidLatLon(lat_deg, lon_deg)) {
    if (why != nullptr) *why = "not a valid latitude / longitude";
    return false;
  }
  int zone_out;
  bool north_out;
  double k;
  try {
    GeographicLib::UTMUPS::Forward(lat_deg, lon_deg, zone_out, north_out, *x,
                                   *y, *gamma_deg, k, zone.zone);
  } catch (const std::exception& e) {
    if (why != nullptr) *why = e.what();
    return false;
  }
  if (north_out != zone.north) {
    if (zone.is_ups()) {
      if (why != nullptr)
        *why = std::string("the other pole than UPS ") +
               (zone.north ? "north" : "south");
      return false;
    }
    // GeographicLib picks the hemisphere from the latitude; keep ours so
    // that northings stay continuous across the equator.
    *y += north_out ? 10000000.0 : -10000000.0;
  }
  return true;
}

}  // namespace

bool UtmProjector::Forward(double lat_deg, double lon_deg,
                           Eigen::Vector2d* utm_m, std::string* why) const {
  double x, y, gamma;
  if (!ForwardInZone(zone_, lat_deg, lon_deg, &x, &y, &gamma, why))
    return false;
  *utm_m = Eigen::Vector2d(x, y);
  return true;
}

bool UtmProjector::Reverse(const Eigen::Vector2d& utm_m, double* lat_deg,
                           double* lon_deg) const {
  if (!std::isfinite(utm_m.x()) || !std::isfinite(utm_m.y())) return false;
  double lat, lon, gamma, k;
  try {
    GeographicLib::UTMUPS::Reverse(zone_.zone, zone_.north, utm_m.x(),
                                   utm_m.y(), lat, lon, gamma, k, false);
  } catch (const std::exception&) {
    return false;
  }
  *lat_deg = lat;
  *lon_deg = lon;
  return true;
}

bool UtmProjector::ConvergenceRad(double lat_deg, double lon_deg,
                                  double* rad) const {
  double x, y, gamma;
  if (!ForwardInZone(zone_, lat_deg, lon_deg, &x, &y, &gamma, nullptr))
    return false;
  *rad = DegToRad(gamma);
  return true;
}

}  // namespace pgloc
