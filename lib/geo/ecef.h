// WGS84 geodetic <-> Earth-centred Earth-fixed, and local ENU rotations.
#ifndef PGLOC_GEO_ECEF_H_
#define PGLOC_GEO_ECEF_H_

#include <Eigen/Core>

namespace pgloc {

constexpr double kWgs84EarthRotationRadps = 7.2921151467e-5;
constexpr double kSpeedOfLightMps = 299792458.0;

Eigen::Vector3d GeodeticToEcef(double lat_deg, double lon_deg, double alt_m);
void EcefToGeodetic(const Eigen::Vector3d& ecef_m, double* lat_deg,
                    double* lon_deg, double* alt_m);
// Rows are the east, north and up unit vectors at (lat, lon): enu = R * ecef.
Eigen::Matrix3d EnuFromEcefRotation(double lat_deg, double lon_deg);

}  // namespace pgloc

#endif  // PGLOC_GEO_ECEF_H_
