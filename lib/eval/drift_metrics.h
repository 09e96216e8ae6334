// Odometry drift in the KITTI odometry benchmark's way (Geiger et al. 2012):
// for every start pose and every segment length L, the relative motion
// estimated over the first L metres of truth is compared with the true one;
// translation error is reported as a percentage of L and rotation error in
// degrees per metre, averaged over all (start, L) pairs. SE(2) here: the
// vehicle's planar motion.
#ifndef PGLOC_EVAL_DRIFT_METRICS_H_
#define PGLOC_EVAL_DRIFT_METRICS_H_

#include <vector>

#include "common/pose2.h"

namespace pgloc {

struct DriftOptions {
  // Segment lengths, m (KITTI: 100, 200, ..., 800; shorter drives need
  // shorter segments).
  std::vector<double> segment_lengths_m = {100, 200, 300, 400,
                                           500, 600, 700, 800};
  int step = 10;  // -, every step-th pose is a segment start (KITTI: 10)
};

struct DriftResult {
  double translation_percent = 0.0;  // mean |t error| / L * 100
  double rotation_deg_per_m = 0.0;   // mean |yaw error| / L
  int segments = 0;                  // (start, L) pairs scored; 0 = drive
                                     // shorter than every L
};

// estimate[i] and truth[i] are poses at the same instants (any common
// frame per trajectory: only relative motions are compared).
DriftResult ComputeDrift(const std::vector<Pose2>& estimate,
                         const std::vector<Pose2>& truth,
                         const DriftOptions& options);

}  // namespace pgloc

#endif  // PGLOC_EVAL_DRIFT_METRICS_H_
