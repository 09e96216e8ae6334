// Reader for the TU Chemnitz smartLoc text format (libRSF datasets/smartLoc
// and datasets/smartLoc-RTKLIB). One measurement per line, whitespace
// separated, the first token naming the record type (columns in the
// publishers' readme.txt):
//
//   odom3        t vx vy vz wx wy wz var(vx) var(vy) var(vz) var(wx)...
//   pseudorange3 t range var sat_x sat_y sat_z sat_id system elev cn0
//   point3       t X Y Z c11..c33                       (ground truth file)
//
// odom3 becomes CanSample{t, speed = vx, yaw_rate = wz}; pseudorange3 lines
// with identical time stamps become one PseudorangeEpoch; point3 (ECEF) is
// converted to geodetic TruthSample. There are no receiver fixes in this
// format: Drive::gnss stays empty, run gnss/spp.h on Drive::pseudoranges.
// "range3" (the identifier named in the RTKLIB variant's readme) is accepted
// as an alias of pseudorange3.
//
// Errors are DataError with FormatLocation(file, line, column, reason),
// column named as in readme.txt, e.g.
//   ".../x_Input.txt:12: column 'pseudorange mean': not a number: '1.2.3'".
#ifndef PGLOC_IO_GNSS_SMARTLOC_READER_H_
#define PGLOC_IO_GNSS_SMARTLOC_READER_H_

#include <string>

#include "common/status.h"
#include "core/drive.h"
#include "io/text/bad_rows.h"

namespace pgloc {

// Reads an *_Input.txt and, if gt_path is not empty, its *_GT.txt.
// Lines are streamed (at most 1 MB each; a UTF-8 BOM is stripped). Absurd
// values are errors naming file, line and field: speed outside [-20, 100]
// m/s, turn rate beyond 5 rad/s, elevation beyond 90 deg, a pseudorange
// over 100,000 km, a satellite outside 10,000-100,000 km of the Earth's centre
// (position), truth more than 10,000 km from it, a satellite twice in one
// epoch.
// Drive::name is "smartloc-" + the input file's stem; Drive::source is
// input_path. Time must not decrease within one record type (the files list
// all odom3 first, then all pseudorange3). Blank lines are skipped; a file
// without any record is an error.
// With bad_rows.skip, a bad line (any of the problems above, a wrong number
// of fields, an unknown record type) is skipped, counted and listed in
// Drive::skipped with the message it would have failed with, and one note per
// file is added; times are checked against the last line kept. A line over
// 1 MB, a missing or empty file, and a file whose every line is bad are
// errors under either policy.
StatusOr<Drive> ReadSmartLoc(const std::string& input_path,
                             const std::string& gt_path,
                             const BadRowPolicy& bad_rows = BadRowPolicy());

// Finds <prefix>_Input.txt (variant "") or <prefix>_<variant>_Input.txt
// (e.g. variant "RTK") in `folder` and the matching *_GT.txt beside it.
// With variant "", files of the known variants ("RTK") are not candidates.
// Exactly one input file must match (NotFound / InvalidArgument otherwise);
// a missing GT file is not an error, it is recorded in Drive::notes.
// Drive::source is the folder.
StatusOr<Drive> ReadSmartLocFolder(
    const std::string& folder, const std::string& variant,
    const BadRowPolicy& bad_rows = BadRowPolicy());

}  // namespace pgloc

#endif  // PGLOC_IO_GNSS_SMARTLOC_READER_H_
