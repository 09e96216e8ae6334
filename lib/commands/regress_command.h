// `pgloc regress`: recompute the reference metrics and compare (issue 8).
// Suites: "sim-short" (the short simulated suite, in memory, seed 1),
// "real" (the real drives in ../shared/datasets, skipped when absent) and
// "sim-paper-car" (the short suite on the paper car, PaperCarDriveRecords)
// and "sim-canyon" (two simulated canyon drives with pseudoranges,
// CanyonDriveRecords; issue 18).
// Each drive runs twice: "g2" with the options given (the defaults unless flags
// change them) and "g2-paper" with the paper preset, so a change to either
// configuration is caught.
#ifndef PGLOC_COMMANDS_REGRESS_COMMAND_H_
#define PGLOC_COMMANDS_REGRESS_COMMAND_H_

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "commands/commands.h"
#include "pipeline/pipeline.h"
#include "report/regress.h"

namespace pgloc {

// The paper's settings exactly (configs/paper.flags says the same).
RunOptions PaperRunOptions();

struct RegressOptions {
  std::string reference_dir = "results/reference";
  std::string datasets_dir =
      "../shared/datasets";  // real drives; may be absent
  bool update = false;       // rewrite the reference files, print the diff
  uint64_t seed = 1;         // simulated suite seed
  int max_sim_drives = 8;    // drives of the short suite used (CI budget)
  RunOptions run;            // the "g2" configuration under test
  LoadOptions load;
  // Positioning metrics: the 1 % / 2 cm; counts exact, except
  // solver iterations, which move by one or two when round-off moves a
  // convergence test (e.g. a different factorisation): 25 % or 2.
  ToleranceOptions tolerance = [] {
    ToleranceOptions t;
    t.per_metric["iterations"] = {0.25, 2.0};
    return t;
  }();
};

// Records of one drive of the "sim-paper-car" suite (the short suite on the
// paper car, issue 19): GNSS; the paper preset's G1/G2/G3 global ("g1-paper"
// ...), online ("lo1-paper"), SVO + CAN global and online ("go2-paper",
// "lo2-paper"; when the drive has VO); `run` global ("g2") and online ("lo1").
std::vector<MetricRecord> PaperCarDriveRecords(const std::string& suite,
                                               const Drive& drive,
                                               const RunOptions& run,
                                               Status* status);

// Records of one drive of the "sim-canyon" suite: GNSS (pgloc's SPP), `run`
// global ("g2"), online ("g2-online"), the EKF ("ekf"), tightly coupled
// global ("g2-pseudorange") and online ("g2-pseudorange-online").
std::vector<MetricRecord> CanyonDriveRecords(const std::string& suite,
                                             const Drive& drive,
                                             const RunOptions& run,
                                             Status* status);

// Records of one drive: GNSS and both configurations.
std::vector<MetricRecord> DriveRecords(const std::string& suite,
                                       const Drive& drive,
                                       const RunOptions& run, Status* status);

struct SuiteRecords {
  std::string suite;
  std::vector<MetricRecord> records;
  std::string skipped;  // non-empty: why this suite was not computed
};

std::vector<SuiteRecords> ComputeRegressSuites(const RegressOptions& options,
                                               Status* status);

// passed: every computed suite within tolerance (or updated).
CommandResult RegressCommand(const RegressOptions& options, std::ostream& log,
                             bool* passed);

}  // namespace pgloc

#endif  // PGLOC_COMMANDS_REGRESS_COMMAND_H_
