#include "eval/drift_metrics.h"

#include <cmath>

#include "common/angles.h"

namespace pgloc {

DriftResult ComputeDrift(const std::vector<Pose2>& estimate,
                         const std::vector<Pose2>& truth,
                         const DriftOptions& options) {
  DriftResult out;
  if (estimate.size() != truth.size() || truth.size() < 2) return out;
  const int step = options.step > 0 ? options.step : 1;
  // Cumulative true distance.
  std::vector<double> dist(truth.size(), 0.0);
  for (size_t i = 1; i < truth.size(); ++i) {
    dist[i] = dist[i - 1] +
              (truth[i].Translation() - truth[i - 1].Translation()).norm();
  }
  double t_sum = 0.0, r_sum = 0.0;
  for (size_t first = 0; first < truth.size(); first += step) {
    size_t last = first;
    for (double length : options.segment_lengths_m) {
      while (last < truth.size() && dist[last] - dist[first] < length) ++last;
      if (last >= truth.size()) break;
      const Pose2 true_motion = truth[first].Inverse() * truth[last];
      const Pose2 est_motion = estimate[first].Inverse() * estimate[last];
      const Pose2 error = est_motion.Inverse() * true_motion;
      t_sum += error.Translation().norm() / length;
      r_sum += std::abs(WrapAngle(error.yaw_rad)) / length;
      ++out.segments;
    }
  }
  if (out.segments > 0) {
    out.translation_percent = 100.0 * t_sum / out.segments;
    out.rotation_deg_per_m = RadToDeg(r_sum / out.segments);
  }
  return out;
}

}  // namespace pgloc
