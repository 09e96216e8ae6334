// Trajectory and map exports for the tools localization engineers use: TUM
// and KITTI for evo, GeoJSON (RFC 7946) for web maps and GIS, KML for Google
// Earth. Every writer returns the file contents as a string; the caller
// writes it with WriteFileAtomic. Inputs are plain structs, not pipeline
// types.
//
// Conventions: utm_x_m / utm_y_m are UTM easting / northing in the drive's
// zone (the pose graph frame); yaw_rad is the heading in that frame,
// counter-clockwise from grid east (Pose2::yaw_rad). lat/lon are WGS84
// degrees.
#ifndef PGLOC_IO_EXPORT_TRAJECTORY_WRITERS_H_
#define PGLOC_IO_EXPORT_TRAJECTORY_WRITERS_H_

#include <string>
#include <utility>
#include <vector>

#include "geo/utm.h"

namespace pgloc {

struct TrackPoint {
  double t_s = 0.0;
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double utm_x_m = 0.0;
  double utm_y_m = 0.0;
  double yaw_rad = 0.0;
};

// What a track shows; decides its colour (the paper's Figure 12: RTK red,
// GNSS yellow, GO1 blue, LO1 green, GO2 orange, LO2 pink) and its GeoJSON
// "role" / "method" properties.
enum class TrackKind {
  kTruth,            // RTK / INS reference
  kGnss,             // raw receiver fixes
  kFusedGlobal,      // offline global optimisation (GO1)
  kFusedHopping,     // hopping window (LO1)
  kFusedGlobalSvo,   // GO2 (with visual odometry)
  kFusedHoppingSvo,  // LO2
};

struct Track {
  std::string name;  // shown in viewers, e.g. "fused (g2, global)"
  TrackKind kind = TrackKind::kFusedGlobal;
  std::vector<TrackPoint> points;
};

// One GNSS fix with the outlier gate's decision.
struct FixPoint {
  double t_s = 0.0;
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  bool accepted = true;
  std::string reason;  // why rejected ("" if accepted)
  double epx_m = 0.0;  // NaN = not given (written as null)
  double epy_m = 0.0;
};

// "truth", "gnss" or "fused".
std::string TrackRole(TrackKind kind);
// "rtk", "gnss", "global", "hopping", "global_svo", "hopping_svo".
std::string TrackMethod(TrackKind kind);
// "#rrggbb" (GeoJSON simplestyle "stroke").
std::string TrackColorRgb(TrackKind kind);
// KML "aabbggrr", opaque.
std::string TrackColorKml(TrackKind kind);

// Quaternion (x, y, z, w) of a rotation by yaw about +z; w >= 0.
void YawToQuaternion(double yaw_rad, double* qx, double* qy, double* qz,
                     double* qw);

// TUM RGB-D format ("timestamp tx ty tz qx qy qz qw", one pose per line,
// space separated, '#' comments): t in seconds (6 decimals), x = easting,
// y = northing, z = 0 (metres, 4 decimals), quaternion from yaw (9
// decimals). The first lines are '#' comments naming the format, the UTM
// zone and its EPSG code, and `description` if not empty (one line,
// newlines replaced by spaces). Readable by `evo_traj tum` / `evo_ape tum`.
std::string WriteTum(const std::vector<TrackPoint>& track, const UtmZone& zone,
                     const std::string& description = "");

// KITTI odometry format: `poses` has one line per pose with the 12 numbers
// of the 3x4 matrix [R | t] row-major (R = rotation by yaw about z, t =
// (easting, northing, 0)), no comments (the devkit and evo's `kitti`
// reader take bare numbers); `times` has the matching time stamps, one per
// line (seconds, 6 decimals). The poses are absolute UTM, not relative to
// the first pose: use evo's --align / --align_origin as needed.
struct KittiFiles {
  std::string poses;
  std::string times;
};
KittiFiles WriteKitti(const std::vector<TrackPoint>& track);

// Heading of a reference track that has none, from its own motion: the
// direction from the position `baseline_m` / 2 behind to the one
// `baseline_m` / 2 ahead along the track (UTM, so counter-clockwise from
// grid east as Pose2::yaw_rad). Where the track moves less than that (a
// standstill, RTK jitter about one spot) the last heading is held; before
// the first move, the first heading is used. Sets yaw_rad of every point;
// returns false (all yaw 0) if the track never moves baseline_m / 2.
// 2 m suits RTK (cm noise: ~1 deg); points must be in time order.
bool HeadingFromTrack(std::vector<TrackPoint>* track, double baseline_m = 2.0);

// (lon, lat) degrees cut into parts at the antimeridian: between two
// positions more than 180 degrees of longitude apart the line goes the short
// way, across +-180; the part ends at (+-180, lat) and the next starts at
// (-+180, lat), lat interpolated along the step. One part if none crosses.
std::vector<std::vector<std::pair<double, double>>> SplitAtAntimeridian(
    const std::vector<std::pair<double, double>>& lon_lat);

// GeoJSON FeatureCollection (RFC 7946): one LineString Feature per track
// (coordinates [lon, lat], 8 decimals; properties name, role, method,
// points, t_start, t_end, stroke colour) and one Point Feature per fix
// (properties kind "gnss_fix", t, accepted, reason, epx, epy; marker
// colour: yellow if accepted, grey if rejected). A LineString needs two
// positions (RFC 7946 3.1.4): a one-point track is written as a Point, an
// empty one is left out. Non-finite numbers are written as null. A track
// that crosses the antimeridian (a step of more than 180 degrees of
// longitude) is a MultiLineString cut at +-180 (RFC 7946 3.1.9), each cut
// at the latitude interpolated along the step.
std::string WriteGeoJson(const std::vector<Track>& tracks,
                         const std::vector<FixPoint>& fixes);

// KML 2.2 document for Google Earth: one Style per track kind (line colour
// as TrackColorKml, width 3) and one Placemark with a clamped, tessellated
// LineString per track ("lon,lat,0" tuples, 8 decimals). Names are XML
// escaped.
std::string WriteKml(const std::vector<Track>& tracks,
                     const std::string& document_name);

}  // namespace pgloc

#endif  // PGLOC_IO_EXPORT_TRAJECTORY_WRITERS_H_
