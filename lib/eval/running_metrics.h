// The paper's metrics (metrics.h) from running sums, for a trajectory
// scored as it is produced (the streamed run): nothing per epoch is held.
#ifndef PGLOC_EVAL_RUNNING_METRICS_H_
#define PGLOC_EVAL_RUNNING_METRICS_H_

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "eval/metrics.h"

namespace pgloc {

// ComputeMetrics in one pass. n, the mean, Max and RMSE come from the same
// sums in the same order, so they are bit-identical; Prec needs the sum of
// squared distances to the mean, taken here from sums shifted by the first
// error (no cancellation when the mean is far from 0), equal to the
// two-pass value to rounding (~1e-12 relative).
class RunningMetrics {
 public:
  void Add(const Eigen::Vector2d& e) {
    if (n_ == 0) shift_ = e;
    ++n_;
    sum_ += e;
    max_ = std::max(max_, e.norm());
    sum_sq_ += e.squaredNorm();
    const Eigen::Vector2d d = e - shift_;
    sum_shifted_ += d;
    sum_shifted_sq_ += d.squaredNorm();
  }
  Metrics Get() const {
    Metrics m;
    m.n = n_;
    if (n_ == 0) return m;
    const Eigen::Vector2d mean = sum_ / n_;
    m.max_m = max_;
    m.mean_east_m = mean.x();
    m.mean_north_m = mean.y();
    m.acc_m = mean.norm();
    m.rmse_m = std::sqrt(sum_sq_ / n_);
    if (n_ >= 2) {
      const double d2 = sum_shifted_sq_ -
                        sum_shifted_.squaredNorm() / static_cast<double>(n_);
      m.prec_m = std::sqrt(std::max(0.0, d2) / (n_ - 1));
    }
    return m;
  }

 private:
  int n_ = 0;
  Eigen::Vector2d shift_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d sum_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d sum_shifted_ = Eigen::Vector2d::Zero();
  double max_ = 0.0, sum_sq_ = 0.0, sum_shifted_sq_ = 0.0;
};

}  // namespace pgloc

#endif  // PGLOC_EVAL_RUNNING_METRICS_H_
