// `pgloc vo`: stereo visual odometry over a drive's images (section 5.1),
// written as vo.csv (dataset format) for --odometry svo+can.
#ifndef PGLOC_COMMANDS_VO_COMMAND_H_
#define PGLOC_COMMANDS_VO_COMMAND_H_

#include <ostream>
#include <string>
#include <vector>

#include "common/status.h"
#include "core/drive.h"
#include "core/stereo_sequence.h"
#include "eval/drift_metrics.h"
#include "odometry/source_selector.h"
#include "vo/stereo_vo.h"

namespace pgloc {

struct VoCommandOptions {
  std::string data;     // drive folder (stereo/), EuRoC (mav0/) or KITTI raw
  std::string out_dir;  // vo.csv and vo_frames.csv go here
  StereoVoOptions vo;
  int max_frames = 0;        // 0 = all; else only the first N frames, count
  SelectorOptions selector;  // for the drift report on rendered drives
  OdometryOptions odometry;
  bool overwrite = false;
};

// A stereo sequence from any supported layout: <data>/stereo/ (pgloc),
// <data>/mav0 or <data>/cam0 (EuRoC/ASL), <data>/image_00 (KITTI raw).
// `layout` receives "pgloc", "euroc" or "kitti".
StatusOr<StereoSequence> ReadAnyStereo(const std::string& data,
                                       std::string* layout,
                                       std::vector<std::string>* notes);

struct VoRunResult {
  std::vector<VoMotion> motions;  // one per frame after the first
  int frames = 0;
  int valid = 0;
  double seconds = 0.0;       // wall time of the VO alone, s
  double mean_inliers = 0.0;  // over valid motions
  std::string layout;
};

// Runs the VO over `seq` (rectifying a raw sequence) and projects each
// camera motion to the vehicle's SE(2) with the calibrated mount.
StatusOr<VoRunResult> RunStereoVo(const StereoSequence& seq,
                                  const StereoVoOptions& options,
                                  int max_frames, std::ostream* progress);

// Drift of the VO against a frame-level truth (stereo/truth.csv of a
// rendered drive: frame, t, x, y, yaw), KITTI-style, next to CAN dead
// reckoning and the source selector's fused odometry over the same frames.
struct VoDriftReport {
  DriftResult vo;         // plain VO (a failed frame counts as no motion)
  DriftResult can;        // CAN dead reckoning
  DriftResult selected;   // VO where the selector accepts it, else CAN
  double vo_share = 0.0;  // of the frames, selected from VO
  int frames = 0;
  std::vector<double> segment_lengths_m;
};

// truth.csv rows: frame, t, x, y, yaw (m, rad). Errors name file and line.
StatusOr<std::vector<std::pair<double, Pose2>>> ReadFrameTruth(
    const std::string& path);

// motions[k] spans frames k and k + 1 of `truth`; `can` is the drive's.
StatusOr<VoDriftReport> EvaluateVoDrift(
    const std::vector<VoMotion>& motions,
    const std::vector<std::pair<double, Pose2>>& truth,
    const std::vector<CanSample>& can, const SelectorOptions& selector,
    const OdometryOptions& odometry);

Status VoCommand(const VoCommandOptions& options, std::ostream& log);

}  // namespace pgloc

#endif  // PGLOC_COMMANDS_VO_COMMAND_H_
