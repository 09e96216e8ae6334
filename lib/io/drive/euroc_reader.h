// Reader for the stereo cameras of an EuRoC MAV / ASL-format dataset:
//   mav0/cam0 (left) and mav0/cam1 (right), each with
//   - data.csv: "#timestamp [ns],filename" (the header is a '#' comment),
//     rows "<ns>,<file name>"; images in data/<file name>;
//   - sensor.yaml: T_BS (body_T_sensor, 4x4 row-major "data: [...]"),
//     resolution [w, h], camera_model pinhole, intrinsics [fu, fv, cu, cv],
//     distortion_model radial-tangential, distortion_coefficients
//     [k1, k2, p1, p2] (a fifth, k3, is accepted).
// The images are not rectified: the sequence has rectified = false, the raw
// cameras and right_T_left, and lib/vo's StereoRectifier fills its
// calibration.
#ifndef PGLOC_IO_DRIVE_EUROC_READER_H_
#define PGLOC_IO_DRIVE_EUROC_READER_H_

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "core/stereo_sequence.h"

namespace pgloc {

// One camera's sensor.yaml. Errors name the file, the line and the key: a
// missing key, T_BS not 4x4 (rows/cols, 16 values, last row 0 0 0 1), a
// rotation that is not orthonormal (max |R^T R - I| > 1e-6) or not proper, a
// sensor_type other than camera, a camera_model other than pinhole, a
// distortion_model other than radial-tangential (or Kalibr's "radtan"),
// resolution not two integers > 0, fu or fv <= 0, distortion not 4 or 5
// finite numbers. The rotation is re-orthonormalised (SVD) so that
// body_T_camera is an exact isometry.
StatusOr<RawCamera> ReadEurocCameraYaml(const std::string& path);

// Reads the stereo pair of `dir`, which is the dataset root (holding mav0/)
// or mav0/ itself; the sequence's source is the mav0 folder.
// - Frames pair cam0 and cam1 rows with exactly the same timestamp; rows of
//   either camera without a partner are skipped and counted in one note per
//   camera (appended to *notes if not null). No pair at all is an error.
// - StereoFrame: frame = cam0 file name without extension, t_s = timestamp
//   in seconds since the UNIX epoch (double: ~0.2 us resolution; the exact
//   nanoseconds stay in the frame name for EuRoC's own naming), paths
//   <mav0>/cam0|cam1/data/<file name>.
// - right_T_left = inverse(T_BS cam1) * T_BS cam0 (cam0 -> body -> cam1);
//   a non-finite result (huge T_BS translations) is an error.
// - calibration.mount is identity-forward (all zero): EuRoC is a drone in a
//   machine hall with no vehicle frame; the mount only serves to run the VO
//   front end, whose motion is then in "camera looking forward" axes.
// data.csv errors name the file, the line and the column (timestamp or
// filename): not two fields, a timestamp that is not a non-negative integer,
// timestamps not strictly increasing, an empty file name or one with a path
// separator, a listed image that does not exist, no rows at all.
StatusOr<StereoSequence> ReadEurocStereo(
    const std::string& dir, std::vector<std::string>* notes = nullptr);

// Seconds of an EuRoC nanosecond timestamp (rounded once to double).
double EurocNsToSeconds(int64_t ns);

}  // namespace pgloc

#endif  // PGLOC_IO_DRIVE_EUROC_READER_H_
