// Reader for gpsd JSON logs as written by `gpspipe -w` (one JSON object per
// line). Only "class":"TPV" reports are used; VERSION, DEVICES, WATCH, SKY,
// GST and any other class are ignored.
//
// What the reader does, and why:
// - Lines starting with '$' or '!' are NMEA/AIS sentences echoed into the log
//   (`gpspipe -w -r`, and gpsd's own regression .chk files, which interleave
//   each input sentence with the JSON it produced); they are skipped and
//   counted in a note. Blank lines are skipped. Any other line must be one
//   complete JSON object (parsed by nlohmann-json), else an error
//   "file:line: malformed JSON at byte N: what, found 'c'".
// - TPV fields used: time (ISO 8601 UTC "2005-06-08T10:34:48.283Z", or a
//   number of UNIX seconds as in gpsd protocol < 3.10), lat, lon, alt (if
//   absent: altMSL, which is what gpsd's deprecated "alt" means, else
//   altHAE), epx, epy, epv, mode.
// - A TPV with mode < 2, without mode, or without lat/lon is not a fix and is
//   skipped. A TPV without "time" cannot be placed on the drive's clock (gpsd
//   sends such TPVs before it has seen a date, e.g. GGA before the first RMC)
//   and is skipped; both are counted in a note.
// - gpsd reports one epoch incrementally: every NMEA sentence of the epoch
//   yields a TPV with the same time, each with more fields filled in (the
//   u-blox logs give mode 2 from RMC, then mode 3 and alt from GGA, epv from
//   GSA and finally epx/epy from GST). Consecutive TPVs with the same time are
//   therefore merged into one fix, later reports overriding earlier ones
//   field by field. Time must otherwise be increasing; receiver quirks
//   (receiver_quirks.h) cost only their TPV, under either policy, counted
//   in a note: a TPV stamped at most 1 s before the epoch being merged, or
//   with the time of a recent epoch, is dropped. A step back of more than 1 s
//   is a bad line.
// - SKY reports: "hdop" (when > 0 and < 99) becomes GnssFix::hdop of the
//   epoch with the SKY's time, or of the epoch being merged when the SKY has
//   no time (pipeline: sigma = UERE x HDOP where a fix has no epx/epy).
// - Values are checked: |lat| <= 90, |lon| <= 180, epx/epy/epv >= 0, all
//   finite; a violation is an error naming the file, line and key. An error
//   of exactly 0 is gpsd's "no estimate" (a u-blox log writes "epy":0.000):
//   read as not given and counted as a quirk.
// - A log that yields no fix at all is an error.
// - Bad lines (issue 6): a line that is not a complete JSON object, an object
//   without "class", a TPV with a bad value, a TPV whose time goes backwards
//   are errors by default. With BadRowPolicy::skip each is skipped, counted
//   and listed in *skipped (with the message it would have failed with), and
//   does not take part in merging or in the time order. A line over 1 MB
//   and a log with no fix left are errors under either policy.
#ifndef PGLOC_IO_GNSS_GPSD_READER_H_
#define PGLOC_IO_GNSS_GPSD_READER_H_

#include <string>
#include <vector>

#include "common/status.h"
#include "core/drive.h"
#include "io/text/bad_rows.h"

namespace pgloc {

// Reads the TPV fixes of a gpsd JSON log into *fixes (replacing its
// contents), in time order, times in UNIX seconds. Fields a TPV does not give
// are NaN (alt, epx, epy, epv). Appends human-readable notes (skipped lines,
// merged reports) to *notes if notes is not null. Bad lines are handled as
// `bad_rows` says and, when skipped, added to *skipped (which must not be
// null when bad_rows.skip).
Status ReadGpsdJson(const std::string& path, std::vector<GnssFix>* fixes,
                    std::vector<std::string>* notes,
                    const BadRowPolicy& bad_rows = BadRowPolicy(),
                    SkippedRows* skipped = nullptr);

// Parses an ISO 8601 UTC time "YYYY-MM-DDTHH:MM:SS[.fraction]Z" into UNIX
// seconds (proleptic Gregorian calendar, no leap seconds). Returns false with
// a reason for anything else, including a time without a date.
bool ParseIso8601Utc(const std::string& text, double* unix_s,
                     std::string* reason);

}  // namespace pgloc

#endif  // PGLOC_IO_GNSS_GPSD_READER_H_
