// Reader for one drive in the pgloc dataset format v1
// (spec/dataset-format.md): dataset.yaml, can.csv, gnss.csv (or gnss.json, a
// gpsd log), rtk.csv and vo.csv. stereo/ is read by io/stereo/stereo_reader.h.
#ifndef PGLOC_IO_DRIVE_PGLOC_READER_H_
#define PGLOC_IO_DRIVE_PGLOC_READER_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "core/drive.h"
#include "io/text/bad_rows.h"

namespace pgloc {

struct PglocReadOptions {
  // Expected error (95 %, metres) used for a GNSS fix whose epx / epy is not
  // given (column absent or field empty); the reader then adds one note.
  double default_epx_m = 5.0;
  double default_epy_m = 5.0;
  // What to do with a bad row of can.csv, gnss.csv (or gnss.json) and
  // rtk.csv: stop (default) or skip it and list it in Drive::skipped.
  BadRowPolicy bad_rows;

  // False (with a reason in *error if not null) unless both defaults are
  // finite and > 0 and bad_rows is valid.
  bool IsValid(std::string* error) const;
};

// Reads the drive in `folder`:
// - dataset.yaml (optional): top-level `key: value` lines; `name` (else the
//   folder's base name) and `utm_zone` (quotes stripped, checked with
//   ParseUtmZone) are used, other keys ignored.
// - can.csv (required): t, speed, yaw_rate.
// - gnss.csv: t, lat, lon required; alt, epx, epy, epv, mode, ns optional;
//   rows with mode < 2 are not fixes and are skipped (their lat/lon may be
//   empty). If gnss.csv is absent, gnss.json (a `gpspipe -w` log, see
//   gpsd_reader.h) is read instead; one of the two is required.
// - rtk.csv (optional): t, lat, lon required, alt optional.
// - vo.csv (optional): t0, t1, dx, dy, dyaw required, valid (0/1) and
//   inliers optional (a count in [0, 2^31 - 1]); t0 strictly increasing,
//   t1 > t0, |dx|, |dy| <= 1 km, |dyaw| <= 2 pi.
// Every file is checked; the first problem is returned as an error naming
// file, line and column: a missing required file (NotFoundError), a missing
// required column, a non-numeric / NaN / Inf value, time going backwards, a
// duplicated gnss.csv timestamp, |lat| > 90, |lon| > 180, epx/epy/epv <= 0,
// mode outside 0..3, ns < 0, speed < 0 or > 100 m/s, |yaw_rate| > 5 rad/s, a
// file without data rows (or without a single fix for gnss.csv); an absurd
// time (|t| > kMaxAbsTimeS, io/text/bad_rows.h); a row more than kFarTimeJumpS
// after the last row kept whose next row is earlier again (a wild time
// stamp: that row is the bad one, the rows after it are kept); an rtk.csv
// row further from the last row kept than 100 m/s times the time between
// them plus 1 km whose next row is back (a wild truth row). Each fix and
// truth row carries its line (GnssFix::line, TruthSample::line) and the
// drive its files (Drive::gnss_path, truth_path) so that later checks (the
// projection in the drive's UTM zone, pipeline.h) can name the row.
// With options.bad_rows.skip, a bad row (any of the row-level problems above,
// and a row with too few or too many fields) is skipped instead: counted and
// listed in Drive::skipped with the message it would have failed with, one
// note per file in Drive::notes. Times are checked against the last row
// kept. Still errors: a missing file or required column, a line over 1 MB,
// dataset.yaml problems, a file with no usable row.
StatusOr<Drive> ReadPglocDrive(const std::string& folder,
                               const PglocReadOptions& options);

// The same drive read row by row (the streamed front end,
// lib/pipeline/stream_run.h): dataset.yaml, can.csv, gnss.csv and rtk.csv
// with exactly ReadPglocDrive's checks and messages, one row of each in
// memory at a time. gnss.json is not streamed (Open fails with
// InvalidArgumentError naming the file); vo.csv is not read.
// Each Next*() returns false at the end of its file or on an error (then
// *status is set; at the end it holds the end-of-file checks, e.g. a file
// without rows). Rows come as ReadPglocDrive would store them (mode < 2
// rows skipped, epx/epy defaulted).
class PglocDriveStream {
 public:
  static StatusOr<std::unique_ptr<PglocDriveStream>> Open(
      const std::string& folder, const PglocReadOptions& options);
  ~PglocDriveStream();

  const std::string& name() const;
  const std::string& source() const;
  const std::optional<std::string>& utm_zone() const;
  bool has_truth() const;  // rtk.csv exists
  // The files GnssFix::line and TruthSample::line count in (as
  // Drive::gnss_path / truth_path of ReadPglocDrive).
  const std::string& gnss_path() const;
  std::string truth_path() const;

  bool NextCan(CanSample* sample, Status* status);
  bool NextFix(GnssFix* fix, Status* status);
  bool NextTruth(TruthSample* sample, Status* status);

  // After every file was read to its end: the notes and skipped rows
  // ReadPglocDrive would have put in Drive::notes and Drive::skipped, in
  // its order.
  void Finish(std::vector<std::string>* notes, SkippedRows* skipped) const;

 private:
  PglocDriveStream();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Reads a vo.csv (same rules as above) into drive->vo, replacing it; bad
// rows per `policy` (skipped ones land in drive->skipped and a note).
Status ReadVoCsv(const std::string& path, const BadRowPolicy& policy,
                 Drive* drive);

}  // namespace pgloc

#endif  // PGLOC_IO_DRIVE_PGLOC_READER_H_
