#include "pipeline/run_report.h"

#include <cstdio>

namespace pgloc {

std::string DefaultedFixesWarning(const RunOptions& o) {
  return "some fixes have no epx/epy; used " + std::to_string(o.default_epx_m) +
         " m";
}

const char kNoFixAcceptedWarning[] =
    "no GNSS fix was accepted: the output is odometry only (dead reckoning "
    "anchored at the first fix), not a fused solution";

void ReportHopping(const HoppingResult* h, const RunOptions& o,
                   DriveResult* r) {
  r->solver.method = SolverMethodName(o.solver.method) + "-hopping";
  if (h == nullptr) {
    r->solver.message = "not started: no two accepted fixes far enough apart";
    r->solver.usable = true;
    r->warnings.push_back("hopping window never started: " + r->solver.message);
    return;
  }
  r->solver.iterations = h->iterations;
  r->solver.time_s = h->total_s;
  r->solver.usable = h->unusable_iterations == 0;
  // One iteration per batch never "converges"; it is complete when every
  // iteration produced a usable step.
  r->solver.converged = r->solver.usable;
  r->solver.message = std::to_string(h->windows) + " windows, " +
                      std::to_string(h->iterations) + " iterations, " +
                      std::to_string(h->unusable_iterations) + " unusable";
}

void AddScoringWarnings(const TimeRange& truth, const TimeRange& epochs,
                        const Metrics& gnss, const Metrics& fused,
                        int no_odometry, std::vector<std::string>* warnings) {
  if (!fused.scored() && !truth.empty) {
    char buf[256];
    if (epochs.empty) {
      std::snprintf(buf, sizeof(buf),
                    "truth covers t = %.3f .. %.3f s, but no fix epoch has "
                    "odometry: nothing scored; Max/Acc/Prec are n/a",
                    truth.first_s, truth.last_s);
    } else {
      std::snprintf(buf, sizeof(buf),
                    "truth covers t = %.3f .. %.3f s, the fix epochs t = "
                    "%.3f .. %.3f s: no overlap, nothing scored; "
                    "Max/Acc/Prec are n/a",
                    truth.first_s, truth.last_s, epochs.first_s, epochs.last_s);
    }
    warnings->push_back(buf);
  }
  if (fused.prec_m > gnss.prec_m || fused.max_m > gnss.max_m) {
    warnings->push_back(
        "fusion is WORSE than the raw GNSS on this drive (Max " +
        std::to_string(fused.max_m) + " vs " + std::to_string(gnss.max_m) +
        " m, Prec " + std::to_string(fused.prec_m) + " vs " +
        std::to_string(gnss.prec_m) + " m)");
  }
  if (no_odometry > 0) {
    warnings->push_back(std::to_string(no_odometry) +
                        " fixes lie outside the CAN coverage and are "
                        "not scored");
  }
}

}  // namespace pgloc
