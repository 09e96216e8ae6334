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
#include "pipeline/ekf_back_end.h"

namespace pgloc {

struct EstimatorResult {
  std::string drive, method;
  Metrics metrics;
  double update_p50_ms = 0.0, update_p99_ms = 0.0;  // 0 = not an online method
  double compute_s = 0.0;
  double realtime_factor = 0.0;  // driving time / compute time
};

// One estimator over the drives of a compare: RMSE mean and median, Prec
// mean, the worst Max, and on how many drives its RMSE is above the raw
// GNSS's of the same drive (fusion made the drive worse). In first-seen
// order of `rows`.
struct EstimatorSummary {
  std::string method;
  int drives = 0;
  double mean_rmse_m = 0.0, median_rmse_m = 0.0, mean_prec_m = 0.0;
  double worst_max_m = 0.0;
  int worse_than_raw = 0;
};
std::vector<EstimatorSummary> SummariseEstimators(
    const std::vector<EstimatorResult>& rows);

// The EKF back end (pipeline/ekf_back_end.h; with ekf.gate_chi2 > 0, a
// chi-square gate) scored like the pose graph: at the fix epochs inside the
// CAN coverage, each before the filter's start by the fix itself.
StatusOr<EstimatorResult> RunEkfBaseline(const Drive& drive,
                                         const RunOptions& run,
                                         const EkfOptions& ekf);

// One CSV field: as is, or in double quotes (inner quotes doubled, RFC 4180)
// when it holds a comma, a quote or a line break.
std::string CsvField(const std::string& text);

CommandResult CompareCommand(const CommandOptions& options, std::ostream& log);

}  // namespace pgloc

#endif  // PGLOC_COMMANDS_COMPARE_H_
