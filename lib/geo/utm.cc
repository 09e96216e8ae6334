#include "geo/utm.h"

#include <GeographicLib/UTMUPS.hpp>
#include <cctype>
#include <cmath>
#include <exception>

#include "common/angles.h"

namespace pgloc {

std::string UtmZone::ToString() const {
  return std::to_string(zone) + (north ? "N" : "S");
}

int UtmZone::EpsgCode() const { return (north ? 32600 : 32700) + zone; }

StatusOr<UtmZone> ParseUtmZone(const std::string& text) {
  std::string t;
  for (char c : text)
    if (!std::isspace(static_cast<unsigned char>(c)) && c != '"' && c != '\'')
      t += c;
  size_t i = 0;
  while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i;
  if (i == 0 || i > 2 || i + 1 != t.size()) {
    return InvalidArgumentError("bad UTM zone '" + text +
                                "': expected a number 1-60 and a latitude "
                                "band letter, e.g. 32U");
  }
  UtmZone z;
  z.zone = std::stoi(t.substr(0, i));
  const char band = static_cast<char>(std::toupper(t[i]));
  if (z.zone < 1 || z.zone > 60 || band < 'C' || band > 'X' || band == 'I' ||
      band == 'O') {
    return InvalidArgumentError("bad UTM zone '" + text + "'");
  }
  z.north = band >= 'N';
  return z;
}

UtmZone StandardZone(double lat_deg, double lon_deg) {
  UtmZone z;
  z.zone = GeographicLib::UTMUPS::StandardZone(lat_deg, lon_deg);
  z.north = lat_deg >= 0.0;
  return z;
}

Eigen::Vector2d UtmProjector::Forward(double lat_deg, double lon_deg) const {
  int zone_out;
  bool north_out;
  double x, y, gamma, k;
  GeographicLib::UTMUPS::Forward(lat_deg, lon_deg, zone_out, north_out, x, y,
                                 gamma, k, zone_.zone);
  // GeographicLib picks the hemisphere from the latitude; keep ours so that
  // northings stay continuous across the equator.
  if (north_out != zone_.north) y += north_out ? 10000000.0 : -10000000.0;
  return {x, y};
}

void UtmProjector::Reverse(const Eigen::Vector2d& utm_m, double* lat_deg,
                           double* lon_deg) const {
  double gamma, k;
  GeographicLib::UTMUPS::Reverse(zone_.zone, zone_.north, utm_m.x(), utm_m.y(),
                                 *lat_deg, *lon_deg, gamma, k, false);
}

double UtmProjector::ConvergenceRad(double lat_deg, double lon_deg) const {
  int zone_out;
  bool north_out;
  double x, y, gamma, k;
  GeographicLib::UTMUPS::Forward(lat_deg, lon_deg, zone_out, north_out, x, y,
                                 gamma, k, zone_.zone);
  return DegToRad(gamma);
}

}  // namespace pgloc
