// WGS84 <-> UTM with one zone fixed for a whole drive. The UTM tile origin
// (easting 0, northing 0 of that zone, hemisphere included) is the graph's
// fixed origin node, so graph coordinates are plain UTM metres.
#ifndef PGLOC_GEO_UTM_H_
#define PGLOC_GEO_UTM_H_

#include <Eigen/Core>
#include <string>

#include "common/status.h"

namespace pgloc {

struct UtmZone {
  int zone = 0;        // 1..60
  bool north = true;   // hemisphere
  std::string ToString() const;  // e.g. "32N" style: zone number + N/S
  int EpsgCode() const;          // 326xx (north) or 327xx (south)
};

// Parses "32U", "32N", "53S" ... Latitude-band letters C..X are accepted
// (C..M south, N..X north); a bare "N"/"S" suffix is taken as the
// hemisphere, but note that "S" is ambiguous (band S is north of the equator),
// so a band letter is always interpreted as a band: "53S" is Japan, north.
StatusOr<UtmZone> ParseUtmZone(const std::string& text);

// Standard zone of a point (with the Norway/Svalbard exceptions).
UtmZone StandardZone(double lat_deg, double lon_deg);

class UtmProjector {
 public:
  explicit UtmProjector(UtmZone zone) : zone_(zone) {}
  const UtmZone& zone() const { return zone_; }

  // Forward projection into this projector's zone, even if the point lies in
  // a neighbouring zone (a drive that crosses a boundary stays in one frame).
  Eigen::Vector2d Forward(double lat_deg, double lon_deg) const;
  void Reverse(const Eigen::Vector2d& utm_m, double* lat_deg,
               double* lon_deg) const;
  // Meridian convergence (grid north vs true north), radians, at a point.
  double ConvergenceRad(double lat_deg, double lon_deg) const;

 private:
  UtmZone zone_;
};

}  // namespace pgloc

#endif  // PGLOC_GEO_UTM_H_
