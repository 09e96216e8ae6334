// Odometry source selector (paper section 5.2): for every visual-odometry
// interval, the stereo VO motion is compared with the CAN motion integrated
// over the same time; VO is used where the two agree, CAN otherwise. The
// chosen motions then replace the CAN measurement of the odometry edges they
// cover, each source with its own drift model.
//
// Causal with a bounded latency: an edge ending at t uses the VO intervals
// that end by t + max_latency_s (the edge is emitted when that frame
// arrives), the part of an interval inside the edge taken at constant twist;
// whatever no accepted interval covers is CAN. max_latency_s = 0 makes it
// strictly causal (the end of each edge is then CAN).
#ifndef PGLOC_ODOMETRY_SOURCE_SELECTOR_H_
#define PGLOC_ODOMETRY_SOURCE_SELECTOR_H_

#include <string>
#include <vector>

#include "common/range.h"
#include "common/status.h"
#include "core/drive.h"
#include "odometry/odometry.h"

namespace pgloc {

enum class OdometrySource {
  kCan,     // CAN speed and yaw rate only (the paper's GO1/LO1)
  kSvoCan,  // stereo VO where it agrees with CAN, else CAN (GO2/LO2)
};
StatusOr<OdometrySource> ParseOdometrySource(const std::string& text);
std::string OdometrySourceName(OdometrySource source);

struct SelectorOptions {
  // Agreement test per VO interval: |VO translation - CAN translation| must
  // be below max_translation_diff_m + max_translation_diff_fraction * CAN
  // distance, and |VO yaw - CAN yaw| below max_yaw_diff_rad. CAN over one
  // frame (0.1 s) is good to ~1 cm and ~0.03 deg, VO to ~1 cm; a VO locked
  // onto a vehicle ahead misses most of the motion.
  double max_translation_diff_m = 0.05;        // m
  double max_translation_diff_fraction = 0.1;  // -, of the CAN distance
  double max_yaw_diff_rad = 0.0087;            // rad (0.5 deg)
  int min_inliers = 20;  // -, VO intervals with fewer are not used
                         // (where vo.csv gives inliers)
  double hold_s = 1.0;   // s, CAN only for this long after a
                         // disagreement (no flicker at failure edges)
  // How long an edge may wait for the next camera frame, s. One frame at
  // 10 Hz: nodes come every 1.5 m and frames every 1-3 m, so without
  // waiting 40 % (urban) to 60 % (highway) of the distance stays CAN
  // (measured on the short suite).
  double max_latency_s = 0.1;
  // VO drift model (1 sigma), the same form as OdometryOptions': variance
  // vo_drift_fraction^2 * d * max(d, vo_drift_correlation_m).
  double vo_drift_fraction = 0.005;        // -, of distance
  double vo_drift_correlation_m = 50.0;    // m
  double vo_yaw_sigma_rad_per_m = 1.5e-4;  // rad/m, heading drift per metre
  double vo_min_sigma_xy_m = 0.005;        // m, floor
  double vo_min_sigma_yaw_rad = 1e-4;      // rad, floor

  bool IsValid(std::string* error) const;
};

// Valid ranges of SelectorOptions' fields (IsValid, the command line,
// --help); the angles in degrees, as the flags take them.
struct SelectorRanges {
  static constexpr ValueRange max_translation_diff_m{0.0, 100.0, "m"};
  static constexpr ValueRange max_translation_diff_fraction{0.0, 10.0, ""};
  static constexpr ValueRange max_yaw_diff_deg{0.01, 180.0, "deg"};
  static constexpr ValueRange hold_s{0.0, 3600.0, "s"};
  static constexpr ValueRange min_inliers{0.0, 1e5, ""};
  static constexpr ValueRange vo_drift_fraction{1e-5, 1.0, ""};
  static constexpr ValueRange vo_yaw_sigma_deg_per_m{1e-5, 5.0, "deg/m"};
};

// One change of source, for the log.
struct SourceSwitch {
  double t_s = 0.0;
  bool to_vo = false;
  std::string reason;  // why VO was rejected (to CAN) or "agree" (to VO)
};

struct SelectionReport {
  int vo_intervals = 0;         // VO intervals in the drive
  int vo_accepted = 0;          // used
  int rejected_invalid = 0;     // estimator reported failure or few inliers
  int rejected_disagree = 0;    // disagreed with CAN
  int rejected_hold = 0;        // within hold_s after a disagreement
  double distance_vo_m = 0.0;   // odometry-edge distance measured by VO, m
  double distance_can_m = 0.0;  // by CAN (standstill and gaps excluded), m
  int edges_vo = 0;             // edges with any VO share
  std::vector<SourceSwitch> switches;
  std::vector<bool> vo_used;  // per VO interval: accepted by the selector
  double VoShare() const;     // distance_vo_m / (vo + can)
};

// Replaces, in `chain` (built from `can`), the measurement and information
// of every moving edge by the selected sources and re-integrates the chain's
// dead-reckoning poses. `vo` must be time ordered (readers guarantee it).
StatusOr<SelectionReport> ApplySourceSelection(
    const std::vector<CanSample>& can, const std::vector<VoMotion>& vo,
    const SelectorOptions& options, const OdometryOptions& odometry,
    OdometryChain* chain);

// Covariance of a VO stretch of length distance_m under the drift model.
Eigen::Matrix3d VoCovariance(double distance_m, const SelectorOptions& options);

}  // namespace pgloc

#endif  // PGLOC_ODOMETRY_SOURCE_SELECTOR_H_
