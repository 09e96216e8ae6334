// One recorded drive in memory: what every reader produces and the front end
// consumes. Times are seconds on the drive's single clock.
#ifndef PGLOC_CORE_DRIVE_H_
#define PGLOC_CORE_DRIVE_H_

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/skipped_rows.h"

namespace pgloc {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// In-vehicle speed and yaw-rate sensor sample (CAN).
struct CanSample {
  double t_s = 0.0;
  double speed_mps = 0.0;       // longitudinal, >= 0 driving forward
  double yaw_rate_radps = 0.0;  // counter-clockwise positive
};

// One GNSS receiver fix, fields as in gpsd's TPV report.
struct GnssFix {
  double t_s = 0.0;
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double alt_m = kNaN;
  double epx_m = kNaN;  // 95 % expected error east; NaN = not given
  double epy_m = kNaN;  // 95 % expected error north; NaN = not given
  double epv_m = kNaN;
  int mode = 3;  // gpsd mode: 2 = 2D, 3 = 3D (rows < 2 are dropped)
  int num_satellites = -1;
  // Horizontal dilution of precision (NMEA GGA/GSA, gpsd SKY); NaN = not
  // given. Where epx/epy are not given, sigma = UERE x HDOP (issue 16 #9).
  double hdop = kNaN;
  // Where a reader's epx/epy come from when it knows better than "the
  // receiver said so": "gst" / "gbs" (NMEA), "default" (a reader's default
  // filled in); "" = given by the file (fixes.csv says receiver_ep).
  std::string sigma_source;
  // 1-based line of the row in its file (Drive::gnss_path); 0 = not known
  // (a reader that does not track lines, a simulated fix). Lets a check made
  // after reading (the projection in the drive's UTM zone) name the row.
  int line = 0;
};

// Ground truth position (post-processed RTK or INS).
struct TruthSample {
  double t_s = 0.0;
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double alt_m = kNaN;
  int line = 0;  // 1-based line in Drive::truth_path; 0 = not known
  // Heading where the reference gives one (KITTI oxts yaw), rad,
  // counter-clockwise from true east; NaN = not given (rtk.csv has none).
  double yaw_rad = kNaN;
};

// One pseudorange of one satellite (atmosphere and satellite clock removed).
struct Pseudorange {
  double range_m = 0.0;
  double variance_m2 = 0.0;  // as given by the source; 0 = not given
  double sat_ecef_m[3] = {0.0, 0.0, 0.0};  // at transmission time
  int sat_id = 0;
  int system = 1;  // 1 GPS, 2 SBAS, 4 GLONASS, 8 Galileo, 16 QZSS, 32 BeiDou
  double elevation_deg = kNaN;
  double cn0_dbhz = kNaN;
};

struct PseudorangeEpoch {
  double t_s = 0.0;
  std::vector<Pseudorange> ranges;
};

// One visual-odometry relative motion (vo.csv): frame t1 in the vehicle frame
// at t0.
struct VoMotion {
  double t0_s = 0.0;
  double t1_s = 0.0;
  double dx_m = 0.0;      // forward
  double dy_m = 0.0;      // left
  double dyaw_rad = 0.0;  // counter-clockwise positive
  bool valid = true;      // false where the estimator reported a failure
  int inliers = -1;       // RANSAC inliers; -1 = not given
};

struct SppRun;  // gnss/spp.h

struct Drive {
  std::string name;
  std::string source;                   // folder or file it was read from
  std::optional<std::string> utm_zone;  // forced zone, e.g. "32U"
  // Files the fixes and the truth were read from (GnssFix::line and
  // TruthSample::line count in them); empty = `source`.
  std::string gnss_path;
  std::string truth_path;
  std::vector<CanSample> can;
  std::vector<GnssFix> gnss;
  std::vector<TruthSample> truth;
  // Raw pseudoranges where the source gives them instead of fixes (smartLoc).
  std::vector<PseudorangeEpoch> pseudoranges;
  // Where LoadDrive computed `gnss` from `pseudoranges` (smartLoc): that
  // single-point solution of every epoch, so that --gnss pseudorange's FDE
  // with the same options and epochs takes it instead of solving again
  // (gnss/spp.h, SppRun::Matches). Null otherwise.
  std::shared_ptr<const SppRun> spp;
  // Visual odometry where the drive has vo.csv (time ordered, t1 > t0).
  std::vector<VoMotion> vo;
  std::vector<std::string> notes;  // things a reader wants the user to know
  // Rows skipped as bad under BadRowPolicy::skip (io/text/bad_rows.h).
  SkippedRows skipped;
};

}  // namespace pgloc

#endif  // PGLOC_CORE_DRIVE_H_
