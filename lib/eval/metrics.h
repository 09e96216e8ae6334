// The paper's metrics (section 7.2, equations 3-8) on horizontal errors, and
// the association of a trajectory's PPS poses with interpolated truth.
#ifndef PGLOC_EVAL_METRICS_H_
#define PGLOC_EVAL_METRICS_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "common/status.h"
#include "core/drive.h"
#include "geo/utm.h"

namespace pgloc {

struct Metrics {
  double max_m = 0.0;   // eq. 3: largest horizontal error
  double acc_m = 0.0;   // eq. 4: norm of the mean error (structural offset)
  double prec_m = 0.0;  // eq. 7: std. deviation of distances to the mean
  double rmse_m = 0.0;  // beyond the paper: root mean square error
  double mean_east_m = 0.0;   // mu_X, eq. 5
  double mean_north_m = 0.0;  // mu_Y, eq. 6
  int n = 0;                  // number of PPS poses scored
  // n == 0: nothing was scored (no truth, or truth that does not overlap
  // the drive in time): the figures above are not defined, and reports show
  // them as "n/a" (null in JSON), never as a perfect 0.
  bool scored() const { return n > 0; }
};

// errors[i] = estimate_i - truth_i in UTM (east, north), metres.
// Needs n >= 2 for Prec (n - 1 in eq. 7); with n < 2, prec is 0.
Metrics ComputeMetrics(const std::vector<Eigen::Vector2d>& errors);

// Percentage improvement of `value` over `baseline` (positive = better).
double ImprovementPercent(double baseline, double value);

// Truth positions in UTM, interpolated linearly in time.
class TruthInterpolator {
 public:
  // max_gap_s: no interpolation across truth gaps longer than this.
  // Samples that cannot be projected in the projector's zone are left out
  // (counted in unprojected()); LoadDrive reports them as bad rows first.
  TruthInterpolator(const std::vector<TruthSample>& truth,
                    const UtmProjector& projector, double max_gap_s = 1.5);
  // False if t is outside the truth or inside a gap.
  bool At(double t_s, Eigen::Vector2d* utm_m) const;
  int unprojected() const { return unprojected_; }

 private:
  std::vector<double> t_s_;
  std::vector<Eigen::Vector2d> utm_m_;
  double max_gap_s_;
  int unprojected_ = 0;
};

struct ScoredTrack {
  Metrics metrics;
  int skipped_no_truth = 0;  // epochs without truth, not scored
  std::vector<double> t_s;   // scored epochs
  std::vector<Eigen::Vector2d> errors_m;
};

// Scores positions (UTM) at the given epochs against the truth.
ScoredTrack ScoreTrack(const std::vector<double>& t_s,
                       const std::vector<Eigen::Vector2d>& utm_m,
                       const TruthInterpolator& truth);

}  // namespace pgloc

#endif  // PGLOC_EVAL_METRICS_H_
