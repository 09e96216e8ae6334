// `pgloc compare`: pgloc's online estimators against an EKF baseline and the
// global optimum, on the same drives (issue 11): Max/Acc/Prec/RMSE at the
// PPS epochs, update cost p50/p99 and the real-time factor.
#ifndef PGLOC_COMMANDS_COMPARE_H_
#define PGLOC_COMMANDS_COMPARE_H_

#include <ostream>
#include <string>
#include <vector>

#include "commands/commands.h"
#include "filter/ekf.h"

namespace pgloc {

struct EstimatorResult {
  std::string drive, method;
  Metrics metrics;
  double update_p50_ms = 0.0, update_p99_ms = 0.0;  // 0 = not an online method
  double compute_s = 0.0;
  double realtime_factor = 0.0;  // driving time / compute time
};

// Per fix epoch, what the EKF knew right after it (for `run --mode ekf`).
struct EkfTrack {
  std::vector<double> t_s;
  std::vector<Pose2> world_T_vehicle;  // UTM
  std::vector<bool> started;           // false: before the filter starts
  std::vector<bool> accepted;          // fix used (false: gated out)
  std::vector<double> chi2;            // innovation Mahalanobis^2, -1 = none
  std::vector<Eigen::Vector2d> fix_utm_m;
  std::vector<double> epx_m, epy_m;
  std::vector<std::string> sigma_source;  // FixRecord::sigma_source
  UtmZone zone;
};

// The EKF on every fix (with ekf.gate_chi2 > 0, a chi-square gate), started
// like the hopping window once two fixes 20 m apart give the heading; before
// that the fix itself is scored. `track` (optional) receives the per-fix
// states.
StatusOr<EstimatorResult> RunEkfBaseline(const Drive& drive,
                                         const RunOptions& run,
                                         const EkfOptions& ekf,
                                         EkfTrack* track = nullptr);

CommandResult CompareCommand(const CommandOptions& options, std::ostream& log);

}  // namespace pgloc

#endif  // PGLOC_COMMANDS_COMPARE_H_
