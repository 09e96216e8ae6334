// What a reader does with a bad row (issue 6, `--bad_rows=skip`).
//
// A bad row is one line of a data file that cannot be used: a non-numeric,
// NaN/Inf or absurd field, a row with the wrong number of fields, a malformed
// JSON line or NMEA sentence, a duplicated timestamp where one is not
// allowed, time going backwards. By default a reader stops at the first one
// with a DataError "file:line: column 'c': reason". With BadRowPolicy::skip
// it drops the row and goes on; every dropped row is counted in SkippedRows
// and listed there with exactly the message the default policy would have
// returned, so a run can report what it left out.
//
// Structural errors stay errors under either policy: a missing file, a
// missing header column, a line longer than the reader's limit (binary
// garbage), a read error, and a file with no usable row at all.
//
// Rows that are valid but hold no fix (gpsd mode < 2, RTKLIB Q outside 1..6,
// NMEA epochs without a position) are not bad rows: they are counted in the
// readers' notes as before.
#ifndef PGLOC_IO_TEXT_BAD_ROWS_H_
#define PGLOC_IO_TEXT_BAD_ROWS_H_

#include <string>
#include <vector>

#include "common/status.h"
#include "core/skipped_rows.h"

namespace pgloc {

struct BadRowPolicy {
  // False: stop at the first bad row (the default). True: skip and report.
  bool skip = false;
  // Rows listed in full in SkippedRows::listed; the rest are only counted.
  int max_listed = 100;

  // False (with a reason in *error if not null) if max_listed < 0.
  bool IsValid(std::string* error) const;
};

// InvalidArgumentError if the policy is invalid or asks to skip without a
// report to list the skipped rows in (skipped is null); else OK.
Status CheckBadRowArgs(const BadRowPolicy& policy, const SkippedRows* skipped);

// Applies a policy to the rows of one file.
class BadRowSink {
 public:
  // `skipped` may be null only under the default policy (CheckBadRowArgs);
  // rows are then counted here only.
  BadRowSink(const BadRowPolicy& policy, SkippedRows* skipped)
      : policy_(policy), skipped_(skipped) {}

  // A bad row whose error is `error` (a DataError naming file, line, column
  // and reason). Default policy: returns `error`, the reader stops. Skip:
  // records the row and returns OK, the reader goes on with the next row.
  Status Reject(const Status& error);
  // Records a row the reader drops under either policy (an NMEA sentence
  // whose checksum is wrong).
  void Record(const std::string& message);

  bool skip() const { return policy_.skip; }
  // Rows recorded through this sink.
  int count() const { return count_; }

 private:
  BadRowPolicy policy_;
  SkippedRows* skipped_;
  int count_ = 0;
};

// DataError "path: no usable rows: all 3 rows with data are bad (skipped)",
// for a file whose every row was skipped.
Status AllRowsBadError(const std::string& path, int count);

// "path: skipped 3 bad rows (bad_rows=skip)" for a reader's notes.
std::string SkippedRowsNote(const std::string& path, int count);

// --- Times every reader checks (issue 16, item 6) ---------------------------
//
// A time further than this from zero, on any epoch (UNIX, GPS, time since
// the start of the log), is absurd: 1e10 s is 317 years. Such a row
// (t = 1e50, 1e308) is a bad row in every reader, before any order check, so
// it cannot become the "last row kept" that every later good row would then
// be compared with. Times in ms or ns must be converted first (column maps
// have units; EuRoC's ns stamps are converted by its reader).
constexpr double kMaxAbsTimeS = 1e10;
// Empty if |t_s| <= kMaxAbsTimeS (and t_s is finite), else the reason for
// the bad-row message, e.g. "absurd time 1e+308 s: outside [-1e10, 1e10] s".
std::string AbsurdTimeReason(double t_s);

// A forward step in time larger than this, from the last row kept, is held
// back for one row: if the next good row is earlier than it (but not before
// the last kept row), the held row is the one out of place (a wild time
// stamp) and is the bad row; the rows after it are kept. If the next row is
// later, the step was a real gap (a tunnel, a receiver restart) and both
// rows are kept. Without this rule one wild stamp would be kept and the
// hundreds of good rows after it discarded as "time goes backwards".
// 60 s: longer than any sample spacing of a log, shorter than a wild stamp.
constexpr double kFarTimeJumpS = 60.0;
// True if t_s is more than kFarTimeJumpS after previous_t_s.
bool IsFarForwardJump(double previous_t_s, double t_s);
// The bad-row reason for a held row found out of place: "time jumps 1e+09 s
// forward from 1005 (line 7) and the next row (line 9) is back at 1006: a
// wild time stamp".
std::string WildTimeReason(double previous_t_s, int previous_line, double t_s,
                           double next_t_s, int next_line);

}  // namespace pgloc

#endif  // PGLOC_IO_TEXT_BAD_ROWS_H_
