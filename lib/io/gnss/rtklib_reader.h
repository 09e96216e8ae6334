// Reader for RTKLIB solution files (.pos, as written by rnx2rtkp / RTKPOST /
// rtknavi with "output solution format" lat/lon/height or x/y/z-ecef).
//
// Format (RTKLIB solution.c, outsolheads/outsols):
// - Header lines start with '%'. Two are used: the column line ("%  GPST
//   latitude(deg) longitude(deg) height(m) Q ns sdn(m) ..."), whose first word
//   is the time system (GPST, UTC or JST) and whose position columns give the
//   format (latitude(deg), latitude(d'") for deg-min-sec, or x-ecef(m)); and
//   "% obs start : 2024/07/20 09:52:30.0 GPST (week2323 553950.0s)", whose
//   GPS week is the reference week of the returned times (below).
// - Data lines: TIME lat lon height Q ns sdn sde sdu sdne sdeu sdun age ratio
//   [vn ve vu sdvn sdve sdvu sdvne sdveu sdvun], separated by spaces or
//   commas. TIME is "yyyy/mm/dd hh:mm:ss.sss" or "week tow". In the dms
//   format lat and lon are three tokens each (-35 09 55.14557). In the ECEF
//   format the position is x y z with sdx sdy sdz sdxy sdyz sdzx, converted
//   to latitude/longitude and to east/north sigmas (covariance rotated into
//   the local ENU frame; RTKLIB writes off-diagonal terms as
//   sign(q)*sqrt(|q|)). The e/n/u-baseline format is refused (it needs the
//   base position).
//
// Times. t_s is a GPS-time scale when the file is in GPST:
// - seconds of GPS week W (t_s = (week - W) * 604800 + tow, so it keeps
//   increasing across a week rollover) when the header names a week W (the
//   "obs start" line, as RTKLIB always writes for post-processed files);
// - seconds since the GPS epoch 1980-01-06 00:00:00 GPST otherwise.
// Files in UTC or JST carry no GPS week: t_s is then UNIX seconds (UTC; JST
// minus 9 h), like the NMEA and gpsd readers. RtklibPosFile::clock says which.
//
// Fixes: epx = 2 * sde, epy = 2 * sdn, epv = 2 * sdu (RTKLIB's sigmas are 1
// sigma; pgloc's epx/epy are 95 %, as gpsd's), mode 3, num_satellites = ns,
// alt = height (ellipsoidal or geodetic as the header says). Solutions with
// Q outside 1..6 (1 fix, 2 float, 3 sbas, 4 dgps, 5 single, 6 ppp) are
// skipped and counted in a note; the Q of every kept solution is in
// RtklibSolution::quality and the counts per Q are in a note.
//
// Errors name file, line and field ("rover.pos:17: column 'sde': not a
// number: 'x'"): a missing or non-numeric field, too few fields, a time that
// goes backwards or repeats, |lat| > 90, |lon| > 180, a negative sigma, a
// file without solutions.
//
// With BadRowPolicy::skip, a bad data line (any of the line errors above) is
// skipped, counted and listed in *skipped with the message it would have
// failed with; times are checked against the last solution kept. The
// e/n/u-baseline format, a line over 1 MB and a file with no usable solution
// are errors under either policy.
#ifndef PGLOC_IO_GNSS_RTKLIB_READER_H_
#define PGLOC_IO_GNSS_RTKLIB_READER_H_

#include <string>
#include <vector>

#include "common/status.h"
#include "core/drive.h"
#include "io/text/bad_rows.h"

namespace pgloc {

enum class RtklibTimeSystem { kGpst, kUtc, kJst };

struct RtklibSolution {
  GnssFix fix;
  int quality = 0;                                  // RTKLIB Q, 1..6
  double sdn_m = kNaN, sde_m = kNaN, sdu_m = kNaN;  // 1 sigma
  double age_s = kNaN;
  double ratio = kNaN;
  double vn_mps = kNaN, ve_mps = kNaN, vu_mps = kNaN;  // NaN if not written
  int line = 0;
};

struct RtklibPosFile {
  RtklibTimeSystem time_system = RtklibTimeSystem::kGpst;
  // GPS week the times count from; -1 if t_s counts from the GPS epoch
  // (GPST without a week in the header) or is UNIX time (UTC, JST).
  int reference_week = -1;
  std::string clock;  // e.g. "GPS seconds of week 2323"
  std::vector<RtklibSolution> solutions;
};

// Reads every solution of an RTKLIB .pos file. Notes (skipped solutions, Q
// counts, the clock) are appended to *notes if it is not null. Bad lines are
// handled as `bad_rows` says; *skipped must not be null when bad_rows.skip.
StatusOr<RtklibPosFile> ReadRtklibPosFile(
    const std::string& path, std::vector<std::string>* notes,
    const BadRowPolicy& bad_rows = BadRowPolicy(),
    SkippedRows* skipped = nullptr);

// Same, only the fixes (replacing the contents of *fixes).
Status ReadRtklibPos(const std::string& path, std::vector<GnssFix>* fixes,
                     std::vector<std::string>* notes,
                     const BadRowPolicy& bad_rows = BadRowPolicy(),
                     SkippedRows* skipped = nullptr);

}  // namespace pgloc

#endif  // PGLOC_IO_GNSS_RTKLIB_READER_H_
