// Regression gate against reference metrics (issue 8).
//
// A reference is a set of MetricRecords — one value per (suite, drive,
// method, metric) — kept under version control as CSV, one file per suite
// (e.g. results/reference/sim-short.csv):
//
//   # pgloc regression reference; regenerate with `pgloc regress --update`
//   suite,drive,method,metric,value
//   sim-short,short-03,g2,acc_m,0.3120
//   sim-short,short-03,g2,converged,1
//
// Rows are sorted by key so that git diffs are readable. Metres metrics
// (names ending in "_m") are written with 4 decimals (0.1 mm, far below any
// tolerance), integral values as integers, anything else with %.9g.
//
// CompareToReference() classifies every recomputed value:
//   - metres metrics ("max_m", "acc_m", ...): lower is better. Worse by more
//     than the tolerance fails, better by more than it is reported.
//   - "converged" (0/1): higher is better; 1 -> 0 fails, 0 -> 1 is better.
//   - counts ("n", "fixes_accepted", "fixes_rejected", "iterations") and any
//     other metric: no direction; any change beyond the tolerance (exact by
//     default) is a "changed" failure, because the pipeline is deterministic
//     and a changed count means behaviour changed.
// The tolerance is max(relative * |reference|, absolute); see
// ToleranceOptions.
#ifndef PGLOC_REPORT_REGRESS_H_
#define PGLOC_REPORT_REGRESS_H_

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"

namespace pgloc {

struct MetricRecord {
  std::string suite;   // e.g. "sim-short"
  std::string drive;   // e.g. "short-03"
  std::string method;  // "gnss", "g2", "g2-hopping-w1500-b40", ...
  std::string metric;  // "max_m", "acc_m", "prec_m", "rmse_m", "n",
                       // "fixes_accepted", "fixes_rejected", "converged",
                       // "iterations"
  double value = 0.0;  // metres for "*_m", a count or 0/1 otherwise
};

// "suite/drive/method", as printed in reports.
std::string RecordName(const MetricRecord& record);

enum class MetricDirection {
  kLowerIsBetter,   // metres metrics: name ends in "_m"
  kHigherIsBetter,  // "converged"
  kExact,           // counts and unknown metrics: any change is a change
};
MetricDirection DirectionOf(const std::string& metric);

// The value as WriteReferenceCsv() prints it ("0.4512", "812", ...).
std::string FormatMetricValue(const std::string& metric, double value);

// Checks that records can be written and compared: suite, drive, method and
// metric non-empty, without ',', line breaks, surrounding spaces or a
// leading '#'; values finite; no key (suite, drive, method, metric) twice.
// InvalidArgumentError naming the first offending record otherwise.
Status ValidateRecords(const std::vector<MetricRecord>& records);

// Writes `records` sorted by key as CSV via WriteFileAtomic (the directory
// must exist). Fails without writing if ValidateRecords() fails.
Status WriteReferenceCsv(const std::string& path,
                         std::vector<MetricRecord> records);

// Reads a reference CSV (columns suite, drive, method, metric, value in any
// order; '#' comments and blank lines skipped) in file order. DataError with
// "file:line: column 'c': reason" for a missing column or field, an empty
// name, a non-numeric or non-finite value, or a duplicated key;
// NotFoundError if the file does not exist.
StatusOr<std::vector<MetricRecord>> ReadReferenceCsv(const std::string& path);

struct ToleranceOptions {
  // Metres metrics: a value worse than the reference by more than
  // max(relative * |reference|, absolute_m) fails.
  double relative = 0.01;    // fraction of |reference|, 1 (0.01 = 1 %)
  double absolute_m = 0.02;  // m
  // Overrides by metric name -> (relative, absolute), for any metric. The
  // absolute part is in the metric's unit (m for "*_m", counts, 0/1 for
  // "converged"). Metrics that are not metres and not listed here are exact:
  // (0, 0).
  std::map<std::string, std::pair<double, double>> per_metric;  // 1, unit

  // Tolerance applied to `metric` when its reference value is `reference`,
  // in the metric's unit.
  double ToleranceFor(const std::string& metric, double reference) const;
  bool IsValid(std::string* error) const;
};

struct Diff {
  MetricRecord reference;  // the reference record (its value is the old one)
  double current = 0.0;    // recomputed value, same unit
  double tolerance = 0.0;  // the tolerance that was applied, same unit
};

struct RegressReport {
  std::vector<Diff> worse;    // beyond tolerance in the bad direction: fail
  std::vector<Diff> better;   // beyond tolerance in the good direction: pass
  std::vector<Diff> changed;  // exact metrics that changed: fail
  std::vector<MetricRecord> missing;  // in reference, not recomputed: fail
  std::vector<MetricRecord> added;    // recomputed, not in reference: pass
  int compared = 0;  // recomputed values that had a reference value, 1
  // No worse, no changed, no missing.
  bool passed() const;
};

// Compares every current record with the reference record of the same key.
// Each list of the report is sorted by key. A non-finite current value is
// "worse" for a directional metric and "changed" otherwise. Keys are meant
// to be unique (see ValidateRecords()); if the reference repeats a key the
// first record counts, and every current record is compared on its own.
RegressReport CompareToReference(const std::vector<MetricRecord>& reference,
                                 const std::vector<MetricRecord>& current,
                                 const ToleranceOptions& options);

// Fixed-width text table, worse rows first, then changed, missing, better
// (labelled "better: update the reference deliberately with --update") and
// added, ending with one line
// "regress: N metrics compared, W worse, C changed, M missing, B better:
// FAILED|passed". A failing row reads e.g.
// "FAIL     sim-short/short-03/g2  prec_m  ref 0.4512  now 0.6120
//  +0.1608 (+35.6 %)  tol 0.0200".
std::string FormatReport(const RegressReport& report);

// What `--update` changes: one line per value that changed, was added or
// was removed, in key order, then a summary line. Values are compared as
// written to the file, so differences below the printed precision do not
// show.
std::string FormatReferenceDiff(const std::vector<MetricRecord>& old_ref,
                                const std::vector<MetricRecord>& new_ref);

}  // namespace pgloc

#endif  // PGLOC_REPORT_REGRESS_H_
