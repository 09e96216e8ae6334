// Reader and calib.yaml writer for the stereo/ folder of a drive in the pgloc
// dataset format v1 (spec/dataset-format.md, section stereo/):
//   stereo/times.csv   columns frame,t (frame = image file stem, t in s)
//   stereo/left/<frame>.png, stereo/right/<frame>.png
//                      rectified 8-bit grey images (existence is checked
//                      here; pixels are lib/vo's business)
//   stereo/calib.yaml  "key: value" lines: fx, fy, cx, cy (px) of the
//                      rectified pair, baseline (m), and the left camera's
//                      mount x, y, z (m), roll, pitch, yaw (rad) as in
//                      io/stereo_sequence.h; optional width, height (px).
#ifndef PGLOC_IO_STEREO_READER_H_
#define PGLOC_IO_STEREO_READER_H_

#include <Eigen/Geometry>
#include <string>

#include "common/status.h"
#include "io/stereo_sequence.h"

namespace pgloc {

// Reads <drive_dir>/stereo/. The sequence is rectified, its source is the
// stereo folder and image paths are <stereo>/left|right/<frame>.png (relative
// if drive_dir is). Errors (the first problem found, naming file, line and
// column / key):
// - NotFoundError: no stereo/ folder, no times.csv or no calib.yaml;
// - times.csv: a missing frame or t column, an empty or unusable frame name
//   (path separators, "." or ".."), a duplicated frame, a non-numeric t, t
//   not strictly increasing, a left or right image that does not exist, no
//   frames at all;
// - calib.yaml: a missing key, a non-numeric or non-finite value, fx, fy or
//   baseline <= 0, width / height given but not a positive integer (and any
//   YAML outside io/yaml_lite.h's subset).
StatusOr<StereoSequence> ReadPglocStereo(const std::string& drive_dir);

// Reads only a calib.yaml (same rules as above).
StatusOr<StereoCalibration> ReadStereoCalibYaml(const std::string& path);

// Writes calib.yaml atomically with every value in its shortest exact form,
// so ReadStereoCalibYaml returns the same numbers. width / height are
// written when > 0. InvalidArgumentError (nothing written) for a calibration
// the reader would refuse.
Status WriteStereoCalibYaml(const std::string& path,
                            const StereoCalibration& calibration);

// The mount whose VehicleTCamera() is `vehicle_T_camera` (inverse of
// VehicleTCamera; the rotation is taken as given, so it must be orthonormal).
// Angles are in (-pi, pi], pitch in [-pi/2, pi/2]; at pitch = +-pi/2 roll is
// set to 0.
CameraMount MountFromVehicleTCamera(const Eigen::Isometry3d& vehicle_T_camera);

}  // namespace pgloc

#endif  // PGLOC_IO_STEREO_READER_H_
