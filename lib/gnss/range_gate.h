// Range-level odometry gate of the tightly-coupled online window (issue 18):
// the odometry-based outlier rejection of the paper's section 5.5 carried
// from fixes to pseudoranges. Before an epoch's ranges enter the window,
// each one is compared with the range predicted at the position the CAN
// odometry predicts from the last online estimate:
//
//   nu_i = rho_i - (|s_i - x_pred| + c_sys)
//   q_i  = (nu_i - o_sys)^2 / (sigma_los_i^2 + g_i^2 sigma_pos^2 + sigma_c^2)
//
// with g_i = |d nu_i / d(east, north)| (the cosine of the elevation),
// sigma_pos the predicted horizontal sigma (the estimate's, grown by the
// odometry's covariance since) and c_sys either the clock predicted by the
// drift model (sigma_c from the clock walk) or, for a system without one,
// the median of the system's raw innovations (o_sys; then sigma_c = 0). A
// range with q_i above a chi-square bound (1 degree of freedom) is rejected:
// a group of reflected ranges that agrees with itself does not agree with
// the car's own motion.
//
// Persistence: NLOS is time-correlated (a building keeps blocking the line
// of sight while the car passes it), so a rejected satellite stays rejected
// until its innovations have been consistent for hold_s seconds.
//
// Fallback: when fewer than min_accept_fraction of an epoch's ranges pass,
// the prediction itself is suspect (the estimate may have left the truth),
// and the epoch's ranges all pass to the window's robust error model.
#ifndef PGLOC_GNSS_RANGE_GATE_H_
#define PGLOC_GNSS_RANGE_GATE_H_

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "common/range.h"

namespace pgloc {

struct RangeGateOptions {
  bool enabled = false;  // off by default: worse on smartLoc (README)
  // Bound on q_i, 1 degree of freedom [-], (0.5, 1e4]: 9 is 3 sigma
  // (0.27 % of line-of-sight ranges rejected under the model).
  double chi2 = 9.0;
  // Horizontal sigma of the last online estimate before odometry growth
  // [m], (0, 1e3]: an urban-canyon estimate is good to a few metres.
  double position_sigma_m = 3.0;
  // A rejected satellite passes again after this long consistent [s],
  // [0, 600]; 0: no persistence.
  double hold_s = 3.0;
  // Below this share of passing ranges the epoch passes whole [-], [0, 1].
  double min_accept_fraction = 0.5;
  bool IsValid(std::string* error) const;
};

struct RangeGateRanges {
  static constexpr ValueRange chi2{0.5, 1e4, ""};
  static constexpr ValueRange position_sigma_m{1e-3, 1e3, "m"};
  static constexpr ValueRange hold_s{0.0, 600.0, "s"};
  static constexpr ValueRange min_accept_fraction{0.0, 1.0, ""};
};

// One range of the epoch at the predicted state.
struct RangeGateInput {
  int system = 1;
  int sat_id = 0;
  // rho - |s - x_pred| - c_pred [m] (c_pred = 0 where !clock_predicted).
  double innovation_m = 0.0;
  double los_sigma_m = 1.0;      // line-of-sight sigma of the range [m]
  double horizontal_gain = 1.0;  // |d innovation / d(east, north)| [-]
  bool clock_predicted = false;  // c_pred from the drift model
  double clock_sigma_m = 0.0;    // its sigma [m]
};

struct RangeGateCounts {
  long ranges = 0;     // ranges seen by Decide
  long rejected = 0;   // failed the bound
  long held = 0;       // passed the bound but still held (persistence)
  long fallbacks = 0;  // epochs passed whole
};

class RangeGate {
 public:
  explicit RangeGate(const RangeGateOptions& options);

  // Decides for the ranges of the epoch at t_s (non-decreasing over calls),
  // predicted horizontal sigma position_sigma_m: true = the range enters.
  std::vector<bool> Decide(double t_s,
                           const std::vector<RangeGateInput>& ranges,
                           double position_sigma_m);

  // The squared normalised innovations q_i of the last Decide [-].
  const std::vector<double>& last_q() const { return q_; }
  const RangeGateCounts& counts() const { return counts_; }

 private:
  struct SatelliteState {
    bool suspect = false;
    double consistent_since_s = 0.0;  // valid while suspect
    bool consistent = false;          // passed the bound since suspect
  };
  RangeGateOptions o_;
  std::map<std::pair<int, int>, SatelliteState> sats_;
  std::vector<double> q_;
  RangeGateCounts counts_;
};

}  // namespace pgloc

#endif  // PGLOC_GNSS_RANGE_GATE_H_
