// What the batch run (RunDrive) and the streamed run (StreamHoppingRun)
// report alike, written once (issue 17, item 3): the front end's warnings,
// the hopping window's solver report and the scoring warnings.
#ifndef PGLOC_PIPELINE_RUN_REPORT_H_
#define PGLOC_PIPELINE_RUN_REPORT_H_

#include <string>
#include <vector>

#include "eval/metrics.h"
#include "pipeline/pipeline.h"
#include "solve/hopping_window.h"

namespace pgloc {

// Some fix had no epx/epy (the reader's or default_epx_m was used).
std::string DefaultedFixesWarning(const RunOptions& options);
// The gate accepted no fix.
extern const char kNoFixAcceptedWarning[];

// The solver report of the hopping window: `stats` null when the window
// never started (no two accepted fixes far enough apart; then a warning).
void ReportHopping(const HoppingResult* stats, const RunOptions& options,
                   DriveResult* result);

// A time range [first_s, last_s]; empty = none.
struct TimeRange {
  bool empty = true;
  double first_s = 0.0, last_s = 0.0;
};

// The warnings of the scoring at the PPS epochs (section 7.2), for every
// back end: nothing scored although there is truth (missing truth is not a
// perfect score, issue 16 item 5), a fused track worse than the raw fixes
// (never silent), fixes outside the CAN coverage. `truth`: the truth rows'
// times; `epochs`: the fix epochs with odometry.
void AddScoringWarnings(const TimeRange& truth, const TimeRange& epochs,
                        const Metrics& gnss, const Metrics& fused,
                        int no_odometry, std::vector<std::string>* warnings);

}  // namespace pgloc

#endif  // PGLOC_PIPELINE_RUN_REPORT_H_
