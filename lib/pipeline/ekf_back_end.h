// The EKF baseline (lib/filter) as a back end of the one front end (issue
// 17): fed by FeedDrive like RunDrive's graph back ends, it sees the same
// CAN samples (FrontEndSink::OnCan), the same fixes (RunDrive's FixRecords:
// projected in the drive's one zone, DriveZone; expected errors by
// FixExpectedErrors floored at min_epx_m) in the same order. What stays the
// filter's own is its start rule and its chi-square gate: the front end's
// gate and online start need the odometry's dead reckoning, which the
// filter replaces by its own prediction.
#ifndef PGLOC_PIPELINE_EKF_BACK_END_H_
#define PGLOC_PIPELINE_EKF_BACK_END_H_

#include <Eigen/Core>
#include <deque>
#include <optional>
#include <vector>

#include "common/pose2.h"
#include "common/status.h"
#include "core/drive.h"
#include "filter/ekf.h"
#include "frontend/front_end.h"
#include "geo/utm.h"
#include "pipeline/pipeline.h"

namespace pgloc {

// Per fix, in the order the front end emitted them: what the EKF knew right
// after it.
struct EkfTrack {
  UtmZone zone;
  // As the front end emits them (vehicle set, gate not run: the filter
  // gates them itself).
  std::vector<FixRecord> fixes;
  std::vector<Pose2> world_T_vehicle;  // UTM; Pose2() before the start
  std::vector<bool> started;           // false: before the filter starts
  std::vector<bool> accepted;          // fix used (false: gated out)
  std::vector<double> chi2;            // innovation Mahalanobis^2, -1 = none
  std::vector<double> update_s;  // per fix after the start: predict + update
  double compute_s = 0.0;        // time spent in the filter, s
};

// The filter on the front end's stream. The start: the first fix b lying
// RunOptions::init_heading_distance_m from an earlier fix a within
// kCourseWindowS (GNSS only, every fix: the filter has no dead reckoning to
// compare with), at b's fix with the course a -> b as heading. Then each fix
// is predicted to with the CAN intervals (trapezoidal speed and yaw rate,
// zero across a gap longer than OdometryOptions::max_can_gap_s) and used as
// a position update with covariance diag(epx^2, epy^2) / 4 (95 % = 2
// sigma), through the filter's gate. A fix waits until a CAN sample after
// it (or the end of the CAN) has arrived, so it does not matter whether the
// front end emits it before or after that sample.
class EkfBackEnd : public FrontEndSink {
 public:
  // `track` receives one entry per fix; it must outlive the back end.
  EkfBackEnd(const RunOptions& run, const EkfOptions& ekf, EkfTrack* track);

  Status OnVehicle(int vehicle, const OdometryNode& node,
                   const OdometryEdge* edge) override;
  Status OnFix(const FixRecord& fix) override;
  void OnCan(const CanSample& sample) override;
  Status OnFinish() override;

 private:
  void Drain();
  void Process(const FixRecord& fix);

  double distance_m_, max_can_gap_s_;
  EkfOptions ekf_;
  EkfTrack* track_;
  std::deque<CanSample> can_;  // from the interval the filter is in
  bool can_done_ = false;
  std::deque<FixRecord> pending_;  // waiting for a later CAN sample
  std::deque<FixRecord> recent_;   // before the start: last kCourseWindowS
  std::optional<Ekf> filter_;
  double now_s_ = 0.0;  // time the filter state is at
};

// The EKF over `can` and `fixes` (RunDrive's FixRecords in `zone`, see
// DriveFixRecords) through FeedDrive. InvalidArgumentError for bad options;
// DataError (naming `source`) with fewer than 2 CAN samples.
StatusOr<EkfTrack> RunEkf(const std::vector<CanSample>& can,
                          const std::vector<FixRecord>& fixes,
                          const UtmZone& zone, const RunOptions& run,
                          const EkfOptions& ekf, const std::string& source);

// The same from a drive: its zone (DriveZone) and its fixes
// (DriveFixRecords; their warnings in *warnings, optional). DataError if
// the drive has no GNSS fix at all.
StatusOr<EkfTrack> RunEkfOnDrive(const Drive& drive, const RunOptions& run,
                                 const EkfOptions& ekf,
                                 std::vector<std::string>* warnings = nullptr);

}  // namespace pgloc

#endif  // PGLOC_PIPELINE_EKF_BACK_END_H_
