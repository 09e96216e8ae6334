// Weighted-least-squares single-point positioning (SPP) from pseudoranges
// whose atmospheric delays and satellite clocks are already removed (the
// smartLoc format), producing receiver-like fixes with epx/epy.
//
// Model, per used satellite i of system s:
//   range_i = |R_z(-omega_e * tau_i) * sat_i - x| + clock_s + noise_i
// with sat_i the satellite ECEF position at transmission time, rotated into
// the ECEF frame of the reception time (Sagnac / Earth-rotation correction),
// tau_i = |sat_i - x| / c the signal travel time from the geometric range at
// the current estimate (the raw pseudorange would also contain the receiver
// clock bias, up to ~1 ms = 300 km here, i.e. metres of Sagnac error), and one
// receiver clock bias per constellation present (inter-system bias absorbed).
// Unknowns [x, y, z, clock_s...] are found by Gauss-Newton with weights
// 1 / variance; there is no outlier rejection.
#ifndef PGLOC_GNSS_SPP_H_
#define PGLOC_GNSS_SPP_H_

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/drive.h"

namespace pgloc {

struct SppOptions {
  // Satellites required beyond the number of unknowns (3 + one clock per
  // system used) [satellites]. The default 1 is the "4 + #systems" rule and
  // makes the a-posteriori variance factor defined.
  int min_redundancy = 1;
  // Gauss-Newton iteration limit when started from an initial guess
  // [iterations].
  int max_iterations = 10;
  // Gauss-Newton iteration limit when started from the Earth centre
  // [iterations].
  int max_iterations_cold = 20;
  // Converged when the norm of the state update (position and clocks) falls
  // below this [m].
  double convergence_m = 1e-4;
  // Satellites below this elevation (the file's value) are not used [deg];
  // 0 = use all. Satellites without an elevation are kept.
  double elevation_mask_deg = 0.0;
  // Satellites below this C/N0 are not used [dB-Hz]; 0 = use all.
  // Satellites without a C/N0 are kept.
  double min_cn0_dbhz = 0.0;
  // Systems to use, OR of Pseudorange::system values (1 GPS, 2 SBAS,
  // 4 GLONASS, 8 Galileo, 16 QZSS, 32 BeiDou) [bitmask].
  int system_mask = 0x3F;
  // true: weight 1 / variance from the file; false: all weights
  // 1 / default_sigma_m^2 [-].
  bool use_file_variance = true;
  // Pseudorange standard deviation used when use_file_variance is false or
  // the file gives no (zero) variance [m].
  double default_sigma_m = 5.0;
  // true: the covariance (H^T W H)^-1 is multiplied by the a-posteriori
  // variance factor s0^2 = r^T W r / (m - n) (needs redundancy m > n), so
  // epx/epy reflect both geometry and how well the ranges fit, like a
  // receiver's; false: a-priori covariance only (geometry and file
  // variances) [-].
  bool scale_by_variance_factor = true;
  // Lower bound on the variance factor applied [-]: 1 keeps epx/epy from
  // claiming more than the a-priori variances (with little redundancy s0^2
  // is itself very uncertain and can come out near 0); 0 = no bound.
  double min_variance_factor = 1.0;
  // Solutions farther than this above or below the ellipsoid are rejected as
  // implausible for a vehicle (e.g. a spurious far-away root) [m].
  double max_abs_altitude_m = 100000.0;

  // False with a message naming the offending field.
  bool IsValid(std::string* error) const;
};

struct SppSolution {
  Eigen::Vector3d ecef_m = Eigen::Vector3d::Zero();
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double alt_m = 0.0;
  // Position covariance in local east-north-up at the solution [m^2].
  Eigen::Matrix3d enu_cov_m2 = Eigen::Matrix3d::Zero();
  double epx_m = 0.0;  // 2-sigma east (95 %) = 2 sqrt(enu_cov(0, 0)) [m]
  double epy_m = 0.0;  // 2-sigma north (95 %) = 2 sqrt(enu_cov(1, 1)) [m]
  double epv_m = 0.0;  // 2-sigma up = 2 sqrt(enu_cov(2, 2)) [m]
  int num_used = 0;    // satellites in the solution
  std::map<int, double> clock_m;  // receiver clock bias per system, c*dt [m]
  double residual_rms_m = 0.0;    // unweighted RMS of the final residuals [m]
  // A-posteriori variance factor s0^2 (1 without redundancy) [-], before
  // min_variance_factor.
  double variance_factor = 1.0;
  int iterations = 0;  // Gauss-Newton steps taken
};

// Solves one epoch. initial_ecef_m may be null (start at the Earth centre,
// max_iterations_cold) or a prior position (max_iterations). Returns nullopt
// with *why_not (if not null) set to "<reason>: <details>", the reason being
// one of: "invalid options", "too few satellites", "singular geometry",
// "not converged", "implausible solution".
std::optional<SppSolution> SolveSpp(const PseudorangeEpoch& epoch,
                                    const SppOptions& options,
                                    const Eigen::Vector3d* initial_ecef_m,
                                    std::string* why_not);

struct SppStats {
  int epochs = 0;  // epochs given
  int solved = 0;  // epochs with a fix
  int failed = 0;  // epochs without a fix
  // Epochs whose warm start failed and were solved again from the Earth
  // centre (they count as solved or failed by the second attempt).
  int cold_restarts = 0;
  std::map<std::string, int> failures;  // reason (see SolveSpp) -> epochs
};

// One GnssFix per solvable epoch (mode 3, num_satellites = num_used, epx/epy
// and epv from the solution), each warm-started from the previous solution
// (retried from the Earth centre if that fails). stats may be null.
std::vector<GnssFix> ComputeFixes(const std::vector<PseudorangeEpoch>& epochs,
                                  const SppOptions& options, SppStats* stats);

}  // namespace pgloc

#endif  // PGLOC_GNSS_SPP_H_
