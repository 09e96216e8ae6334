// Writes a Drive as a pgloc v1 dataset folder (/work/shared/spec/
// dataset-format.md): dataset.yaml, can.csv, gnss.csv and, when the drive has
// truth, rtk.csv, and vo.csv when it has visual odometry. Each file is written
// atomically (write + rename).
//
// Number formats (fixed point, locale independent): t 1e-4 s, lat/lon
// 1e-10 deg (~0.01 mm), alt/epx/epy/epv 1e-3 m, speed 1e-4 m/s, yaw rate
// 1e-7 rad/s. NaN fields (alt, epx, epy, epv) and num_satellites < 0 are
// written as empty fields ("not given").
#ifndef PGLOC_IO_DRIVE_PGLOC_WRITER_H_
#define PGLOC_IO_DRIVE_PGLOC_WRITER_H_

#include <string>
#include <vector>

#include "common/status.h"
#include "core/drive.h"

namespace pgloc {

// dataset.yaml fields that a Drive does not carry. Empty = line omitted.
struct PglocDatasetInfo {
  std::string environment;  // free text, e.g. "Highway, Underpass"
  std::string clock;        // what t means, e.g. "seconds since log start"
  std::string licence;      // e.g. "CC0-1.0"
};

// header_comment (may be multi-line, may be empty) is written as '#' comment
// lines at the top of every file. dataset.yaml gets name, the info fields,
// utm_zone if drive.utm_zone is set, and drive.notes as a folded block.
// Fails (writing nothing) on non-finite times or coordinates, or rows out of
// time order, which a reader would reject. Without truth, a stale rtk.csv in
// the folder is removed.
Status WritePglocDrive(const Drive& drive, const std::string& folder,
                       const std::string& header_comment);
Status WritePglocDrive(const Drive& drive, const std::string& folder,
                       const std::string& header_comment,
                       const PglocDatasetInfo& info);

// vo.csv text (t0,t1,dx,dy,dyaw,valid,inliers; t 1e-4 s, dx/dy 1e-5 m, dyaw
// 1e-7 rad); fails on rows out of order or non-finite.
StatusOr<std::string> FormatVoCsv(const std::vector<VoMotion>& vo,
                                  const std::string& header_comment);

}  // namespace pgloc

#endif  // PGLOC_IO_DRIVE_PGLOC_WRITER_H_
