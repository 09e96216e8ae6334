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
// 1 / variance_i (SppWeighting).
//
// Weighting (SppWeighting): the file's variance, a constant, or the model
//   sigma^2 = f_sys^2 * (a^2 + b^2 / sin^2(el) + c * 10^(-C/N0 / 10)),
// RTKLIB's elevation form plus the SIGMA-epsilon C/N0 term (Hartinger and
// Brunner 1999, c = 1.61e4 m^2 Hz for GPS C/A; f_GLONASS = 1.5 as RTKLIB's
// EFACT_GLO), alone or on top of the file's variance.
//
// Fault detection and exclusion (RAIM-style, SppOptions::fde): the global
// test compares T = r^T W r with the chi-square quantile of the redundancy
// m - n at the false-alarm probability fde_false_alarm; while it fails, the
// satellite with the largest normalised residual |r_i| / sqrt(Q_rr,ii),
// Q_rr = W^-1 - H (H^T W H)^-1 H^T (Baarda's w-test; the studentised
// residual ranks the same), is excluded and the epoch solved again, until
// the test passes or the redundancy, fde_max_exclusions or
// fde_min_satellites stops it. Optionally (fde_robust_start), when the
// all-satellite solution fails the test, a robust solution comes first:
// IRLS with Cauchy weights, by default only on positive residuals since
// reflections (NLOS) only lengthen ranges; every range beyond the w-test
// critical value at that solution is excluded before the loop. In a canyon
// many ranges are reflected at once (on smartLoc Berlin about 40 % are more
// than 15 m long at the true position); they pull the clock and the
// least-squares solution together, so the classic loop alone often keeps a
// consistent but wrong subset.
//
// epx/epy (95 % per axis) = 2 sqrt(g * f * C_ee + floor^2), with C the
// a-priori covariance (H^T W H)^-1 in ENU, f = max(s0^2, min_variance_factor)
// the a-posteriori variance factor s0^2 = T / (m - n) of the ranges kept,
// g = covariance_inflation and floor = ep_floor_m (multipath common to the
// ranges kept, which no residual shows). Both grow with bad geometry (C) and
// bad residuals (s0^2).
//
// Measured on smartLoc Berlin Potsdamer Platz (gnss/spp_test.cc prints the
// figures; the default's fixes, n / RMSE / Max / p95 in m, and the share of
// epochs with |east| <= epx, |north| <= epy, both):
//   smartLoc:        Naive() 1372 / 34.57 / 79.40 / 61.95, 46 %;
//                    default 1372 / 21.66 / 65.59 / 45.58, 92 %
//   smartLoc-RTKLIB: Naive() 1375 / 35.58 / 86.11 / 66.72, 48 %;
//                    default 1375 / 20.77 / 64.66 / 46.33, 93 %
// SppRealDataTest.WhatEachPartAdds prints what each part adds. Tuned on
// this one drive (the only pseudorange data we have; ppc-nagoya gives
// fixes): fde_robust_scale (1 rather than 2.385, the Cauchy 95 %-efficiency
// constant: RMSE 21.7 vs 23.4 m, Max 66 vs 153 m), covariance_inflation and
// ep_floor_m (calibrated for 95 % per axis; the two halves of the drive
// agree within 4 points). ep_floor_m = 15 m is a deep-canyon figure: in open
// sky it makes epx/epy pessimistic and should be lowered. The literature
// constants (c, f_GLONASS, the 1e-3 false-alarm probability) are not tuned.
//
// SppOptions() is that measured configuration; SppOptions::Naive() the
// original naive WLS (file variances, no exclusion, epx = 2 sigma) that the
// dataset README quotes.
#ifndef PGLOC_GNSS_SPP_H_
#define PGLOC_GNSS_SPP_H_

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "core/drive.h"

namespace pgloc {

// Where each pseudorange's variance (weight 1 / variance) comes from.
enum class SppWeighting {
  kFile,           // the file's variance (default_sigma_m^2 where it has none)
  kConstant,       // default_sigma_m^2 for every range
  kModel,          // the elevation / C/N0 model of SppOptions (model_*)
  kFilePlusModel,  // the file's variance plus the model's
};
StatusOr<SppWeighting> ParseSppWeighting(const std::string& text);
std::string SppWeightingName(SppWeighting weighting);

// How FDE starts (SppOptions::fde_robust_start).
enum class RobustStart {
  // Classic RAIM: test and exclude from the least-squares solution of all
  // satellites.
  kNone,
  // Iteratively reweighted least squares with Cauchy weights
  // 1 / (1 + (u / s)^2) on the normalised residual u = r / sigma, then every
  // range with |u| above the screening threshold is excluded before the
  // test-and-exclude loop.
  kCauchy,
  // The same, but only positive residuals (ranges longer than the solution
  // predicts, as reflections make them) are down-weighted and screened.
  kOneSidedCauchy,
};
StatusOr<RobustStart> ParseRobustStart(const std::string& text);
std::string RobustStartName(RobustStart start);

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

  // ---- Weighting ----
  // Variance source [-]; see SppWeighting.
  SppWeighting weighting = SppWeighting::kModel;
  // Pseudorange standard deviation for kConstant, and where kFile finds no
  // (zero) variance or the model lacks the C/N0 it needs [m].
  double default_sigma_m = 5.0;
  // Model variance (kModel, kFilePlusModel), per satellite:
  //   sigma^2 = f_sys^2 * (a^2 + b^2 / sin^2(el) + c * 10^(-cn0 / 10))
  // the elevation form of RTKLIB's varerr() plus the SIGMA-epsilon C/N0 term
  // (Hartinger and Brunner 1999; c = 1.61e4 m^2 Hz is their GPS C/A value).
  // Any term can be switched off with 0. Default: C/N0 alone, which beat
  // every elevation form measured (a, b in {0, 0.3, 0.5, 1, 2} m).
  double model_a_m = 0.0;          // elevation-independent part a [m]
  double model_b_m = 0.0;          // elevation part b [m]
  double model_cn0_m2hz = 1.61e4;  // C/N0 coefficient c [m^2 Hz]
  // Elevations below this count as this in the b term (the term is
  // infinite at the horizon; also used where the file gives none) [deg].
  double model_min_elevation_deg = 5.0;
  // f_sys for GLONASS ranges (RTKLIB's EFACT_GLO is 1.5; 1 = same as the
  // other systems) [-].
  double glonass_sigma_factor = 1.5;

  // ---- Fault detection and exclusion ----
  // true: global chi-square test and iterative exclusion (header comment);
  // false: every selected satellite is used [-].
  bool fde = true;
  // False-alarm probability of the global test: the threshold is the
  // chi-square (1 - fde_false_alarm) quantile of the redundancy [-].
  double fde_false_alarm = 1e-3;
  // Robust start of FDE [-]; see RobustStart.
  RobustStart fde_robust_start = RobustStart::kOneSidedCauchy;
  // Cauchy scale s of the robust start, in a-priori sigmas [-] (measured on
  // smartLoc Berlin, RMSE of the fixes: 0.5 21.4 m, 1 21.7 m, 1.5 22.5 m,
  // 2 23.0 m; from 1.5 on single fixes go 150-200 m off).
  double fde_robust_scale = 1.0;
  // IRLS iterations of the robust start (it stops earlier once the position
  // moves by less than 1 cm) [iterations].
  int fde_robust_iterations = 10;
  // At most this many satellites are excluded per epoch [satellites].
  int fde_max_exclusions = 10;
  // No exclusion leaves fewer satellites than this (besides the redundancy
  // that min_redundancy requires) [satellites].
  int fde_min_satellites = 6;
  // true: only satellites with a positive residual (range longer than the
  // solution predicts) are candidates for exclusion, the largest normalised
  // one first. Reflected (NLOS) signals only ever lengthen the range, and
  // when several pull the common clock up, the line-of-sight satellites get
  // negative residuals that a two-sided rule would exclude instead [-].
  bool fde_positive_only = true;
  // true: an epoch whose test still fails when exclusion stops gives no fix
  // ("fault not excluded"); false: it gives its fix, the variance factor
  // inflating epx/epy [-].
  bool fde_drop_unresolved = false;

  // ---- epx / epy / epv ----
  // true: the a-priori covariance is multiplied by f = max(s0^2,
  // min_variance_factor), s0^2 = r^T W r / (m - n) over the ranges kept, so
  // epx/epy reflect both geometry and how well the ranges fit; false:
  // a-priori covariance only (geometry and variances) [-].
  bool scale_by_variance_factor = true;
  // Lower bound on the variance factor applied [-]: 1 keeps epx/epy from
  // claiming more than the a-priori variances (with little redundancy s0^2
  // is itself very uncertain and can come out near 0); 0 = no bound.
  double min_variance_factor = 1.0;
  // The covariance f * (H^T W H)^-1 is multiplied by this [-]: the
  // SIGMA-epsilon variances suit a geodetic receiver and are too small for
  // this automotive one. 9 (sigma x 3) with ep_floor_m = 15 m calibrates
  // smartLoc Berlin to 98.5 % east and 94 % north inside epx/epy.
  double covariance_inflation = 9.0;
  // Standard deviation added in quadrature to each ENU axis for errors the
  // residuals cannot reveal (multipath common to the satellites kept) [m].
  double ep_floor_m = 15.0;

  // Solutions farther than this above or below the ellipsoid are rejected as
  // implausible for a vehicle (e.g. a spurious far-away root) [m].
  double max_abs_altitude_m = 100000.0;

  // The original solver: file variances, no exclusion, epx = 2 sigma with
  // the variance factor bounded below by 1 (the dataset README's reference
  // figures: n = 1372, RMSE 34.57 m, Max 79.40 m on smartLoc Berlin).
  static SppOptions Naive();

  // False with a message naming the offending field.
  bool IsValid(std::string* error) const;
};

// Every field of a equal to b's (the options give the same solutions).
bool SameSppOptions(const SppOptions& a, const SppOptions& b);

// A satellite as the file names it.
struct SatelliteId {
  int system = 1;  // Pseudorange::system
  int sat_id = 0;  // Pseudorange::sat_id
  bool operator==(const SatelliteId& o) const {
    return system == o.system && sat_id == o.sat_id;
  }
};

struct SppSolution {
  Eigen::Vector3d ecef_m = Eigen::Vector3d::Zero();
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double alt_m = 0.0;
  // Position covariance in local east-north-up at the solution, including
  // the variance factor, covariance_inflation and ep_floor_m [m^2].
  Eigen::Matrix3d enu_cov_m2 = Eigen::Matrix3d::Zero();
  // 95 % east = 2 sqrt(enu_cov(0, 0)) [m]
  double epx_m = 0.0;
  // 95 % north = 2 sqrt(enu_cov(1, 1)) [m]
  double epy_m = 0.0;
  // 95 % up = 2 sqrt(enu_cov(2, 2)) [m]
  double epv_m = 0.0;
  int num_used = 0;  // satellites in the solution (after exclusion)
  std::map<int, double> clock_m;  // receiver clock bias per system, c*dt [m]
  double residual_rms_m = 0.0;    // unweighted RMS of the final residuals [m]
  // A-posteriori variance factor s0^2 (1 without redundancy) [-], before
  // min_variance_factor.
  double variance_factor = 1.0;
  int iterations = 0;  // Gauss-Newton steps taken, over all re-solves
  // Satellites excluded by FDE, in the order they were excluded.
  std::vector<SatelliteId> excluded;
  int redundancy = 0;  // m - n of the final solution [satellites]
  // Global test at the final solution: T = r^T W r [-] and the chi-square
  // threshold of the redundancy at fde_false_alarm [-] (0 when redundancy
  // is 0: nothing to test).
  double test_statistic = 0.0;
  double test_threshold = 0.0;
  // T <= threshold (true when there is nothing to test) [-].
  bool test_passed = true;
};

// The variance the options give one range (the weighting above) [m^2]:
// what the tightly-coupled mode (solve/tight_coupling.h) uses as the
// line-of-sight sigma.
double PseudorangeVariance(const Pseudorange& pr, const SppOptions& options);

// The satellite position at transmission time rotated into the ECEF frame
// of the reception time for a receiver near rx_ecef_m (Sagnac term) [m].
Eigen::Vector3d SagnacCorrectedSatellite(const Eigen::Vector3d& sat_ecef_m,
                                         const Eigen::Vector3d& rx_ecef_m);

// Solves one epoch. initial_ecef_m may be null (start at the Earth centre,
// max_iterations_cold) or a prior position (max_iterations). Returns nullopt
// with *why_not (if not null) set to "<reason>: <details>", the reason being
// one of: "invalid options", "too few satellites", "singular geometry",
// "not converged", "implausible solution", "fault not excluded" (only with
// fde_drop_unresolved).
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
  // FDE over the solved epochs:
  int excluded_satellites = 0;    // satellites excluded, summed [-]
  int epochs_with_exclusion = 0;  // epochs that excluded at least one [-]
  // Satellites excluded in one epoch -> number of such epochs [-].
  std::map<int, int> exclusions_per_epoch;
  // Epochs whose final global test still fails (fix kept, epx/epy inflated
  // by the variance factor) [-].
  int test_failed = 0;
};

// Per-epoch outcome for callers that want the exclusions (ComputeFixes).
struct SppEpochReport {
  double t_s = 0.0;
  std::optional<SppSolution> solution;  // nullopt: no fix
  std::string why_not;                  // SolveSpp's reason when no fix
};

// One GnssFix per solvable epoch (mode 3, num_satellites = num_used, epx/epy
// and epv from the solution), each warm-started from the previous solution
// (retried from the Earth centre if that fails). stats and reports may be
// null; reports, if given, receive one entry per epoch.
std::vector<GnssFix> ComputeFixes(
    const std::vector<PseudorangeEpoch>& epochs, const SppOptions& options,
    SppStats* stats, std::vector<SppEpochReport>* reports = nullptr);

// A 64-bit FNV-1a hash of every field of every range of `epochs` (and the
// epoch times), bit for bit: equal epochs give equal fingerprints, and a
// change anywhere changes it except with probability ~2^-64.
uint64_t EpochsFingerprint(const std::vector<PseudorangeEpoch>& epochs);

// One ComputeFixes over a drive's epochs, kept for a second user of the same
// solution (LoadDrive's fixes, then the pseudorange FDE of --gnss
// pseudorange, which would otherwise solve all 1372 smartLoc epochs again).
// ComputeFixes is deterministic, so the reports are exactly what it would
// return again for these options and epochs.
struct SppRun {
  SppOptions options;
  uint64_t epochs_fingerprint = 0;
  std::vector<SppEpochReport> reports;  // one per epoch (ComputeFixes)
  // True if ComputeFixes(epochs, options) gives `reports`: the same options
  // (SameSppOptions), as many epochs and the same fingerprint.
  bool Matches(const std::vector<PseudorangeEpoch>& epochs,
               const SppOptions& options) const;
};

}  // namespace pgloc

#endif  // PGLOC_GNSS_SPP_H_
