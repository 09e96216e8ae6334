// Reader for NMEA 0183 logs as a receiver writes them (one sentence per
// line, e.g. `cat /dev/ttyACM0 > drive.nmea`, or gpsd's regression .log
// files).
//
// What the reader does, and why:
// - Lines: a line without '$' (comments, blank lines, '!' AIS) is skipped;
//   otherwise the sentence starts at the first '$' (a logger's timestamp
//   prefix is ignored). The checksum "*hh" (XOR of the bytes between '$'
//   and '*') is verified; a sentence with a wrong checksum, or without one
//   when NmeaReadOptions::require_checksum, is skipped and counted in a note.
// - Sentences used, from any talker (GP, GN, GL, GA, GB, BD, GQ, QZ, ...):
//   GGA (position, fix quality, satellites, HDOP, altitude above mean sea
//   level, as gpsd's "alt"), RMC (date, position when valid, speed over
//   ground, course), GST (1-sigma latitude/longitude/altitude errors), GBS
//   (the same sigmas, used only when an epoch has no GST), ZDA (date) and
//   GSA (HDOP, for an epoch whose GGA gives none; GSA has no time and joins
//   the epoch it follows). HDOP 0 or >= 99 is no estimate. Other sentences
//   (GSV, VTG, GLL, TXT, proprietary $P...) are skipped and counted per type
//   in a note.
// - Binary frames (UBX, RTCM) on the same port: when the sentence at the
//   first '$' of a line fails its checksum, a later '$' of the line is tried,
//   so a sentence glued after a frame holding a '$' byte is still read.
// - Epochs: consecutive sentences with the same UTC time of day form one
//   epoch, merged into one fix; a sentence with another time starts the
//   next epoch. Position and altitude come from GGA when its quality is > 0,
//   else from RMC with status 'A' (mode 2, no altitude); an epoch with
//   neither is not a fix (counted). Quality 7 (manual input) and 8
//   (simulator) are not fixes either.
// - Time: UNIX seconds (UTC), from the time of day and the date of the
//   epoch's RMC or ZDA; an epoch without a date sentence uses the last date
//   seen, advanced by a day when the time of day wraps past midnight. Epochs
//   before the first date are skipped and counted (gpsd does the same: it
//   reports no time until it has seen a date). Times must increase. Receiver
//   quirks (io/gnss/receiver_quirks.h) cost only their epoch, under either
//   policy, counted in a note: an epoch stamped at most 1 s before the
//   previous one, or with the time of a recent epoch, is dropped. A step
//   back of more than 1 s is a bad row.
// - Errors: epx = f * sigma_lon, epy = f * sigma_lat, epv = f * sigma_alt,
//   with f = NmeaReadOptions::sigma_to_expected_error (default 2: pgloc's
//   epx/epy are 95 % bounds, GST gives 1 sigma). Without GST or GBS they are
//   NaN (the pipeline's default applies). Note that gpsd itself does not
//   derive its TPV epx/epy from GST: it copies GBS's 1-sigma values, or
//   models them from DOPs when no GBS has arrived yet. GnssFix::hdop is set
//   (the pipeline's UERE x HDOP rule applies without GST/GBS) and
//   GnssFix::sigma_source is "gst" or "gbs" when the sigmas come from one.
// - A checksum-valid sentence with a malformed field (latitude "12x", a
//   hemisphere other than N/S, an impossible date) is an error naming the
//   file, the line and the field, e.g. "log.nmea:12: column 'GGA latitude':
//   not a number: '12x'". A log that yields no fix is an error.
// - Bad rows (issue 6): a sentence failing the checksum is dropped under
//   either policy and, when a SkippedRows report is given, recorded there
//   ("log.nmea:7: column 'checksum': checksum mismatch: ..."). With
//   NmeaReadOptions::bad_rows.skip, a checksum-valid sentence with a
//   malformed field is skipped too (it does not change its epoch), and so is
//   an epoch whose time goes backwards (reported at its first line); both are
//   listed with the message they would have failed with.
#ifndef PGLOC_IO_GNSS_NMEA_READER_H_
#define PGLOC_IO_GNSS_NMEA_READER_H_

#include <string>
#include <vector>

#include "common/status.h"
#include "core/drive.h"
#include "io/text/bad_rows.h"

namespace pgloc {

struct NmeaReadOptions {
  // epx = factor * 1-sigma longitude error (GST), likewise epy, epv.
  double sigma_to_expected_error = 2.0;
  // Sentences without "*hh" are skipped (and counted) when true.
  bool require_checksum = true;
  // Stop at a malformed sentence (default) or skip it (see above).
  BadRowPolicy bad_rows;
  bool IsValid(std::string* error) const;
};

// One merged epoch.
struct NmeaEpoch {
  GnssFix fix;           // t_s in UNIX seconds
  int gga_quality = -1;  // GGA fix quality 0..8; -1 = no GGA
  double hdop = kNaN;
  double speed_mps = kNaN;   // RMC speed over ground
  double course_deg = kNaN;  // RMC course over ground, true north, clockwise
  double sigma_lat_m = kNaN, sigma_lon_m = kNaN, sigma_alt_m = kNaN;
  std::string sigma_source;  // "GST", "GBS" or "" (none)
  int line = 0;              // first line of the epoch
};

// Reads every epoch with a fix, in time order (replacing *epochs). Skipped
// sentences and epochs are added to *skipped if it is not null (it must not
// be null when options.bad_rows.skip).
Status ReadNmeaEpochs(const std::string& path, const NmeaReadOptions& options,
                      std::vector<NmeaEpoch>* epochs,
                      std::vector<std::string>* notes,
                      SkippedRows* skipped = nullptr);

// Same with default options but `bad_rows`, fixes only (replacing *fixes).
Status ReadNmea(const std::string& path, std::vector<GnssFix>* fixes,
                std::vector<std::string>* notes,
                const BadRowPolicy& bad_rows = BadRowPolicy(),
                SkippedRows* skipped = nullptr);

// NMEA checksum of the bytes between '$' and '*' of `sentence` (which must
// start with '$'); -1 if there is no '*'.
int NmeaChecksum(const std::string& sentence);

}  // namespace pgloc

#endif  // PGLOC_IO_GNSS_NMEA_READER_H_
