#include "geo/ecef.h"

#include <GeographicLib/Geocentric.hpp>
#include <cmath>

#include "common/angles.h"

namespace pgloc {

Eigen::Vector3d GeodeticToEcef(double lat_deg, double lon_deg, double alt_m) {
  Eigen::Vector3d e;
  GeographicLib::Geocentric::WGS84().Forward(lat_deg, lon_deg, alt_m, e.x(),
                                             e.y(), e.z());
  return e;
}

void EcefToGeodetic(const Eigen::Vector3d& ecef_m, double* lat_deg,
                    double* lon_deg, double* alt_m) {
  GeographicLib::Geocentric::WGS84().Reverse(ecef_m.x(), ecef_m.y(),
                                             ecef_m.z(), *lat_deg, *lon_deg,
                                             *alt_m);
}

Eigen::Matrix3d EnuFromEcefRotation(double lat_deg, double lon_deg) {
  const double sl = std::sin(DegToRad(lat_deg)), cl = std::cos(DegToRad(lat_deg));
  const double so = std::sin(DegToRad(lon_deg)), co = std::cos(DegToRad(lon_deg));
  Eigen::Matrix3d r;
  r << -so, co, 0.0,                 //
      -sl * co, -sl * so, cl,        //
      cl * co, cl * so, sl;
  return r;
}

}  // namespace pgloc
