// Deterministic drive simulator: the project's embedded default data. The
// paper's eight private drives around Eindhoven (Table 1) are replaced by
// simulated drives with the same environment mix: a smooth true path with
// per-environment speed profiles and traffic-light stops, 25 Hz CAN speed and
// yaw rate with automotive-grade errors, 1 Hz GNSS fixes with time-correlated
// bias, multipath outliers and outages, and 1 Hz RTK truth.
//
// Output is bit-identical for a seed on any IEEE-754 machine with the same
// libm (no std:: distributions are used; see sim/random.h).
//
// Conventions: the path is generated directly in UTM grid metres of the
// start's standard zone (x east, y north, yaw counter-clockwise from grid
// east) and converted with UtmProjector::Reverse, so truth and GNSS are
// consistent to the last bit of the projection. The vehicle's odometry is
// taken to measure grid motion: the UTM point scale factor (~0.99996 near
// Eindhoven in zone 31) and the change of meridian convergence along the
// drive are not simulated. The GNSS antenna is at the vehicle reference point.
#ifndef PGLOC_SIM_SIMULATOR_H_
#define PGLOC_SIM_SIMULATOR_H_

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "core/drive.h"
#include "geo/utm.h"

namespace pgloc {

enum class Environment {
  kHighway = 0,
  kRural = 1,
  kUrban = 2,
  kUrbanCanyon = 3,
};
constexpr int kNumEnvironments = 4;
// "highway", "rural", "urban", "urban canyon".
const char* EnvironmentName(Environment environment);

// How the vehicle drives in one environment (path geometry and speeds).
struct SimDrivingEnvironment {
  double cruise_min_mps = 8.0;        // m/s, cruise speed drawn per straight
  double cruise_max_mps = 14.0;       // m/s
  double straight_min_m = 80.0;       // m, straight length between curves or
  double straight_max_m = 350.0;      // m  intersections
  double curve_probability = 0.5;     // -, a straight ends in a curve/turn
  double curve_radius_min_m = 8.0;    // m, radius of curves and turns
  double curve_radius_max_m = 15.0;   // m
  double curve_angle_min_deg = 90.0;  // deg, heading change of one curve
  double curve_angle_max_deg = 90.0;  // deg
  double clothoid_length_m = 6.0;     // m, linear-curvature ramp into and out
                                      // of a curve (no curvature jumps)
  double traffic_light_probability = 0.0;  // -, a straight ends at a light
  double roundabout_probability = 0.0;     // -, a straight ends at a
                                           // roundabout (Dutch rural roads)
  double home_radius_m = 3000.0;  // m, beyond this distance from the start
                                  // turns prefer the way home (drives are
                                  // loops, and stay in one UTM zone)

  // Defaults per environment; values and reasons are in simulator.cc.
  static SimDrivingEnvironment Defaults(Environment environment);
  bool IsValid(std::string* error) const;
};

struct SimTrajectoryOptions {
  double path_step_m = 0.5;  // m, arc-length resolution of the true path
                             // (positions inside a step are exact to ~1e-9 m)
  double max_accel_mps2 = 1.2;  // m/s^2, longitudinal acceleration (normal
                                // driving, not the car's limit)
  double max_decel_mps2 = 1.8;  // m/s^2, comfortable braking
  double max_lateral_accel_mps2 = 2.0;  // m/s^2, limits speed in curves
                                        // (v <= sqrt(a_lat * radius))
  double red_light_probability = 0.6;   // -, a traffic light is red on arrival
  double red_wait_min_s = 20.0;         // s, standstill at a red light
  double red_wait_max_s = 60.0;         // s
  double roundabout_yield_probability = 0.2;  // -, stop before a roundabout
  double roundabout_wait_max_s = 8.0;     // s, longest yield at a roundabout
  double start_standstill_min_s = 15.0;   // s, parked before driving off
  double start_standstill_max_s = 30.0;   // s  (GNSS initialisation)
  double end_standstill_min_s = 10.0;     // s, parked at the end
  double end_standstill_max_s = 20.0;     // s
  double ramp_radius_min_m = 120.0;       // m, highway on/off ramp radius
  double ramp_radius_max_m = 250.0;       // m
  double ramp_angle_min_deg = 60.0;       // deg, heading change of a ramp
  double ramp_angle_max_deg = 120.0;      // deg
  double ramp_speed_mps = 16.0;           // m/s, speed limit on a ramp
  double underpass_length_min_m = 30.0;   // m, length of one underpass or
  double underpass_length_max_m = 900.0;  // m  tunnel (lengths skewed short;
                                          // GNSS outages of ~3-60 s)
  double hill_amplitude_m = 3.0;          // m, smooth terrain height variation
  double underpass_depth_m = 6.0;         // m, road dips under a bridge
  SimDrivingEnvironment highway =
      SimDrivingEnvironment::Defaults(Environment::kHighway);
  SimDrivingEnvironment rural =
      SimDrivingEnvironment::Defaults(Environment::kRural);
  SimDrivingEnvironment urban =
      SimDrivingEnvironment::Defaults(Environment::kUrban);
  SimDrivingEnvironment urban_canyon =
      SimDrivingEnvironment::Defaults(Environment::kUrbanCanyon);

  const SimDrivingEnvironment& For(Environment environment) const;
  bool IsValid(std::string* error) const;
};

// In-vehicle speed and yaw-rate sensor errors (typical automotive ECU values).
struct SimCanOptions {
  double rate_hz = 25.0;         // Hz, CAN sample rate (paper section 7.1)
  double time_offset_s = 0.012;  // s, phase of the CAN samples after the PPS
                                 // second (the buses are not synchronised)
  double speed_scale_error_max = 0.01;  // -, per-drive speed scale error drawn
                                        // uniformly in +-this (tyre radius,
                                        // wear, pressure: typically ~1 %)
  double speed_noise_mps = 0.05;        // m/s, white noise per sample (1 sigma)
  double speed_resolution_mps = 0.01;   // m/s, CAN signal quantisation
  double speed_zero_below_mps = 0.1;    // m/s, wheel-speed sensors read exactly
                                        // 0 below this true speed
  double yaw_rate_bias_sigma_radps = 0.003;  // rad/s, initial bias (1 sigma;
                                             // ~0.17 deg/s, MEMS gyro)
  double yaw_rate_bias_walk_radps_per_sqrts = 1e-5;  // rad/s/sqrt(s), random
                                                     // walk of the bias
                                                     // (temperature drift)
  double yaw_rate_noise_radps = 0.003;      // rad/s, white noise per sample
  double yaw_rate_resolution_radps = 1e-4;  // rad/s, CAN quantisation
  // ECU offset compensation at standstill (the paper car): while the wheel
  // speeds read 0 for at least yaw_rate_compensation_min_s, the ECU takes the
  // mean of the yaw-rate signal over that standstill as the sensor's offset
  // and subtracts it from then on (until the next standstill). false: the
  // bias is never removed (the harsh car).
  bool yaw_rate_standstill_compensation = false;
  double yaw_rate_compensation_min_s = 1.0;  // s, >= 0; standstill needed
                                             // before the ECU learns
  // Temperature drift of the offset between standstills: per drive a
  // coefficient ~ N(0, sigma) and a sensor warm-up dT = U(0, max) *
  // (1 - exp(-t / tau)) after power-up; the offset moves by coefficient * dT.
  double yaw_rate_temp_coefficient_sigma_radps_per_k = 0.0;  // rad/s/K, >= 0
  double sensor_warmup_max_k = 0.0;    // K, >= 0, temperature rise per drive
  double sensor_warmup_tau_s = 900.0;  // s, > 0, warm-up time constant

  // The two cars (see SimCar): harsh = the defaults above.
  static SimCanOptions Harsh();
  static SimCanOptions Paper();
  bool IsValid(std::string* error) const;
};

// GNSS error behaviour in one environment.
struct SimGnssEnvironment {
  double white_sigma_m = 0.5;  // m, per-axis white noise (1 sigma) in open sky
                               // geometry (scaled by the DOP factor)
  double multipath_rate_per_min = 0.0;    // 1/min, start rate of multipath
                                          // episodes (slowly varying offsets)
  double multipath_min_m = 0.0;           // m, peak offset of an episode, drawn
  double multipath_max_m = 0.0;           // m  between these (skewed to small)
  double multipath_min_duration_s = 3.0;  // s, length of an episode
  double multipath_max_duration_s = 10.0;  // s
  double mode2_probability = 0.002;        // -, a fix is 2D only (mode 2)
  int satellites_min = 14;                 // -, reported satellites in use
  int satellites_max = 20;                 // -

  static SimGnssEnvironment Defaults(Environment environment);
  bool IsValid(std::string* error) const;
};

// Automotive-grade (u-blox class, PPP) receiver error model. The error of a
// fix is: slow bias + fast bias (first-order Gauss-Markov per axis, the
// time-correlated non-zero-mean error of the paper's Figure 9) + white noise
// + multipath offsets. epx/epy are honest in open sky (2 sigma of bias plus
// white noise) but overconfident under multipath.
struct SimGnssOptions {
  double period_s = 1.0;             // s, fixes at the PPS epochs (paper: 1 Hz)
  double slow_bias_sigma_m = 0.6;    // m, per axis, hour-scale bias (residual
  double slow_bias_tau_s = 3600.0;   // s  ionosphere/orbits/PPP convergence);
                                     // sets the per-drive Acc (Table 1)
  double fast_bias_sigma_m = 0.45;   // m, per axis, minute-scale bias
  double fast_bias_tau_s = 300.0;    // s  (satellite geometry changes)
  double vertical_factor = 1.8;      // -, vertical error / horizontal error
  double dop_log_sigma = 0.2;        // -, log-normal spread of the DOP factor
  double dop_tau_s = 900.0;          // s, correlation time of the DOP factor
  double ep_jitter = 0.05;           // -, relative scatter of epx/epy/epv
  double multipath_ep_factor = 1.5;  // -, epx/epy inflation during multipath
                                     // (far below the real error: the
                                     // receiver is overconfident, section 5.5)
  double missing_fix_probability = 0.002;  // -, an epoch has no fix at all
  double mode2_extra_sigma_m = 0.8;        // m, extra white noise of a 2D fix
  double reacquisition_min_s = 1.0;    // s, no fix after leaving an underpass
  double reacquisition_max_s = 5.0;    // s  (tracking loops re-lock)
  double underpass_exit_min_m = 5.0;   // m, peak offset of the reflected-signal
  double underpass_exit_max_m = 65.0;  // m  fixes after an underpass
  double underpass_exit_decay_min_s = 1.0;  // s, exponential decay time of
  double underpass_exit_decay_max_s = 3.0;  // s  that offset
  double outlier_skew = 2.0;  // -, offsets are min + (max - min) * u^skew with
                              // u uniform: most small, a few large
  SimGnssEnvironment highway =
      SimGnssEnvironment::Defaults(Environment::kHighway);
  SimGnssEnvironment rural = SimGnssEnvironment::Defaults(Environment::kRural);
  SimGnssEnvironment urban = SimGnssEnvironment::Defaults(Environment::kUrban);
  SimGnssEnvironment urban_canyon =
      SimGnssEnvironment::Defaults(Environment::kUrbanCanyon);

  const SimGnssEnvironment& For(Environment environment) const;
  bool IsValid(std::string* error) const;
};

struct SimRtkOptions {
  double period_s = 1.0;      // s, truth at the PPS epochs
  double sigma_m = 0.015;     // m, per-axis noise of post-processed RTK
  double alt_sigma_m = 0.02;  // m, vertical noise

  bool IsValid(std::string* error) const;
};

// Stereo visual odometry (vo.csv; paper section 5.1): less drift than CAN,
// but it fails in episodes. In dense traffic it locks onto the vehicle ahead
// and reports a fraction of the motion while claiming success (silent: the
// source selector must catch it); on highways a truck alongside does the
// same and motion blur / low texture make it report failures; under
// structures it is dark (failures).
struct SimVoOptions {
  bool enabled = true;             // write vo.csv
  double rate_hz = 10.0;           // Hz, camera frame rate (KITTI-like)
  double time_offset_s = 0.05;     // s, camera phase after the PPS second
  double scale_error_max = 0.002;  // -, per-drive scale error, uniform +-
                                   // (stereo baseline calibration)
  double translation_noise_fraction = 0.01;  // -, per-frame white noise,
                                             // 1 sigma, of the frame's motion
  double translation_noise_m = 0.002;        // m, per-frame floor (1 sigma)
  double yaw_noise_rad = 1e-4;               // rad, per-frame white noise
  double yaw_noise_rad_per_m = 2e-5;         // rad/m, per-frame, with motion
  // Silent failures (VO locked onto a moving vehicle): start rate per minute
  // of driving by environment, duration, and the fraction of the true
  // motion reported.
  double silent_rate_urban_per_min = 0.3;     // 1/min, urban and canyon
  double silent_rate_highway_per_min = 0.15;  // 1/min
  double silent_min_s = 3.0;                  // s
  double silent_max_s = 12.0;                 // s
  double silent_motion_min = 0.0;             // -, fraction of true motion
  double silent_motion_max = 0.6;             // -
  // Reported failures (blur, low texture): highway only, and under
  // structures always.
  double failure_rate_highway_per_min = 0.3;  // 1/min
  double failure_min_s = 2.0;                 // s
  double failure_max_s = 8.0;                 // s
  int inliers_good = 180;  // -, typical inlier count when tracking well
  int inliers_failed = 4;  // -, when failing

  bool IsValid(std::string* error) const;
};

struct SimOptions {
  double start_time_s = 0.0;  // s, clock value of the first sample (time
                              // since the start of the log)
  SimTrajectoryOptions trajectory;
  SimCanOptions can;
  SimGnssOptions gnss;
  SimRtkOptions rtk;
  SimVoOptions vo;

  bool IsValid(std::string* error) const;
};

// The simulated vehicle's in-vehicle odometry (`pgloc simulate --car`). Both
// cars share the path, the GNSS, the RTK and the VO; the yaw-rate sensor and
// the wheel-speed scale error differ.
//  - kHarsh: a MEMS gyro whose bias (0.003 rad/s, 1 sigma, random walk) is
//    never compensated, ~3 % median drift over 30 s: shows why the measured
//    defaults (correlated drift, anchored initial guess, bias states) exist.
//  - kPaper: a stand-in of the paper's car (section 5.4: 1.1 % average drift
//    of the distance travelled; section 7.1: 25 Hz CAN): an automotive MEMS
//    yaw-rate sensor with the Bosch BMG160 datasheet's figures (the gyro of
//    Bosch's automotive SMI130; BST-BMG160-DS000-09, 2014: zero-rate offset
//    +-1 deg/s, its temperature coefficient 0.015 deg/s/K, noise density
//    0.014 deg/s/sqrt(Hz)), whose offset the ECU learns at every standstill;
//    a wheel-speed scale error of mean magnitude 1.1 % (the paper's figure).
//    Values and derivations in SimCanOptions::Paper().
enum class SimCar { kHarsh = 0, kPaper = 1 };
// "harsh", "paper".
const char* SimCarName(SimCar car);
// Parses "harsh" | "paper"; anything else is InvalidArgument naming it.
StatusOr<SimCar> ParseSimCar(const std::string& name);
// The simulator options of a car (everything but `can` at the defaults).
SimOptions SimOptionsForCar(SimCar car);

// One stretch of a drive in one environment.
struct DriveLeg {
  Environment environment = Environment::kUrban;
  double duration_s = 600.0;  // s, target driving time of the leg, stops
                              // included (met to within a few percent)
  int underpasses = 0;        // -, underpasses/tunnels along the leg
};

struct DriveProfile {
  std::string name;              // drive folder and dataset name
  std::string environment;       // label, e.g. "Highway, Underpass" (Table 1)
  std::vector<DriveLeg> legs;    // driven in this order
  double start_lat_deg = 51.44;  // deg, WGS84 start (Eindhoven, NL; TU/e)
  double start_lon_deg = 5.47;   // deg
  double start_alt_m = 65.0;     // m, ellipsoidal height at the start
                                 // (~20 m above NAP + ~45 m geoid)

  double DurationS() const;  // s, sum of the legs
  bool IsValid(std::string* error) const;
};

// The paper's eight drives (section 7: 30-50 min each, > 180 km, around
// Eindhoven), environments as in Table 1.
std::vector<DriveProfile> PaperSuite();
// The same eight environment mixes, 4 min of driving each (~5 min with the
// parking at both ends), highway underpasses capped at two, for CI and demos.
std::vector<DriveProfile> ShortSuite();
// Rural and highway legs of 10 min alternating, about `km` kilometres (at the
// ~15.5 m/s they average with stops): `pgloc bench` and
// `pgloc simulate --suite km --km 10,100`.
DriveProfile KmDriveProfile(double km);

// The true vehicle state at one instant.
struct TrueState {
  double t_s = 0.0;        // s, drive clock
  double x_m = 0.0;        // m, UTM easting of the reference point
  double y_m = 0.0;        // m, UTM northing
  double yaw_rad = 0.0;    // rad, heading, counter-clockwise from grid east,
                           // wrapped to [-pi, pi)
  double speed_mps = 0.0;  // m/s, exactly 0 at standstill
  double yaw_rate_radps = 0.0;  // rad/s, curvature * speed
  double accel_mps2 = 0.0;      // m/s^2, longitudinal
  double alt_m = 0.0;           // m, ellipsoidal height
  double distance_m = 0.0;      // m, driven since the start
  Environment environment = Environment::kUrban;
  bool under_structure = false;  // in an underpass/tunnel (no GNSS)
};

// What the simulator knows about one GNSS fix.
struct SimGnssFixTruth {
  Environment environment = Environment::kUrban;
  bool multipath = false;      // carries a multipath/underpass-exit offset
  double error_east_m = 0.0;   // fix - truth, UTM east
  double error_north_m = 0.0;  // fix - truth, UTM north
};

// A simulated drive with the hidden truth, for tests and diagnostics.
struct SimulatedDrive {
  Drive drive;
  UtmZone zone;                      // zone of the path (drive.utm_zone too)
  std::vector<TrueState> can_truth;  // true state at every drive.can sample
  std::vector<SimGnssFixTruth> gnss_truth;  // one per drive.gnss fix
  // [enter, leave] times (s, to the CAN sample) of every passage under a
  // structure, in order.
  std::vector<std::pair<double, double>> underpasses_s;
  std::vector<double> yaw_rate_bias_radps;  // rad/s, at every CAN sample
  // Per vo.csv row: 0 tracking, 1 silent failure (wrong motion, valid = 1),
  // 2 reported failure (valid = 0).
  std::vector<int> vo_failure;
  double vo_scale = 1.0;       // -, VO translation = vo_scale * true (+ noise)
  double speed_scale = 1.0;    // -, measured = speed_scale * true (+ noise)
  double distance_m = 0.0;     // m, total driven
  double duration_s = 0.0;     // s, first to last CAN sample
  double standstill_s = 0.0;   // s, time at speed 0
  int gnss_epochs = 0;         // PPS epochs (fixes + missing)
  int gnss_outage_epochs = 0;  // epochs without a fix (underpasses,
                               // reacquisition, random misses)
  int multipath_epochs = 0;    // fixes with a multipath offset
  double environment_time_s[kNumEnvironments] = {
      0.0, 0.0, 0.0, 0.0};  // s,
                            // by Environment (highway ramps count
                            // as highway)
};

// Suite seed of the embedded default data (the pgloc app's --seed default).
constexpr uint64_t kDefaultSuiteSeed = 1;

// Per-drive seed of drive `index` of a suite simulated with `suite_seed`.
uint64_t SuiteDriveSeed(uint64_t suite_seed, size_t index);

StatusOr<SimulatedDrive> SimulateDriveWithTruth(const DriveProfile& profile,
                                                const SimOptions& options,
                                                uint64_t seed);
StatusOr<Drive> SimulateDrive(const DriveProfile& profile,
                              const SimOptions& options, uint64_t seed);

// Simulates every profile (drive i with SuiteDriveSeed(seed, i)) and writes
// it in the pgloc format to out_dir/<profile.name>/. drive_dirs (optional)
// receives the folders in order.
Status WriteSuite(const std::vector<DriveProfile>& profiles,
                  const SimOptions& options, uint64_t seed,
                  const std::string& out_dir,
                  std::vector<std::string>* drive_dirs);

}  // namespace pgloc

#endif  // PGLOC_SIM_SIMULATOR_H_
