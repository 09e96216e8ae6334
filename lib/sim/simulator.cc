#include "sim/simulator.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include "common/angles.h"
#include "common/pose2.h"
#include "io/drive/pgloc_writer.h"
#include "io/text/atomic_file.h"
#include "sim/random.h"
#include "sim/trajectory.h"

// Bit-reproducibility: no fused multiply-add contraction in this file (it
// changes results on FMA-capable targets, e.g. -march=native or ARM64). After
// the includes, so that system headers keep their own settings.
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

namespace pgloc {
namespace {

// ---------------------------------------------------------------------------
// Validation helpers: each appends nothing and returns true when fine.

bool Fail(std::string* error, const std::string& what) {
  if (error != nullptr) *error = what;
  return false;
}

bool CheckPositive(double v, const char* name, std::string* error) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    return Fail(error, std::string(name) + " must be > 0");
  }
  return true;
}

bool CheckNonNegative(double v, const char* name, std::string* error) {
  if (!(v >= 0.0) || !std::isfinite(v)) {
    return Fail(error, std::string(name) + " must be >= 0");
  }
  return true;
}

bool CheckProbability(double v, const char* name, std::string* error) {
  if (!(v >= 0.0 && v <= 1.0)) {
    return Fail(error, std::string(name) + " must be in [0, 1]");
  }
  return true;
}

bool CheckRange(double lo, double hi, const char* name, std::string* error) {
  if (!(lo <= hi) || !std::isfinite(lo) || !std::isfinite(hi)) {
    return Fail(error, std::string(name) + ": min must be <= max");
  }
  return true;
}

std::string Fmt(double value, int decimals) {
  char buf[64];
  if (value == 0.0) value = 0.0;
  const auto r = std::to_chars(buf, buf + sizeof(buf), value,
                               std::chars_format::fixed, decimals);
  return std::string(buf, r.ptr);
}

// UTM zone with its latitude band letter, e.g. "31U".
std::string ZoneWithBand(const UtmZone& zone, double lat_deg) {
  if (zone.is_ups()) return zone.ToString();  // "UPS-N": no band letter
  static constexpr char kBands[] = "CDEFGHJKLMNPQRSTUVWX";
  int band = static_cast<int>(std::floor((lat_deg + 80.0) / 8.0));
  band = std::min(std::max(band, 0), 19);
  return std::to_string(zone.zone) + kBands[band];
}

// First-order Gauss-Markov process, exactly discretised; starts stationary.
class GaussMarkov {
 public:
  GaussMarkov(double sigma, double tau_s, Rng* rng)
      : sigma_(sigma), tau_s_(tau_s), x_(rng->Gaussian(sigma)) {}
  double value() const { return x_; }
  void Step(double dt_s, Rng* rng) {
    const double phi = std::exp(-dt_s / tau_s_);
    x_ = phi * x_ + sigma_ * std::sqrt(1.0 - phi * phi) * rng->Gaussian();
  }

 private:
  double sigma_;
  double tau_s_;
  double x_;
};

// Rounds to a multiple of `resolution`. For decimal resolutions (1/r an
// integer, e.g. 0.01) the result is k / (1/r) correctly rounded, i.e. the
// double nearest to the decimal k * r, so the written text reads back to the
// same bits.
double Quantise(double value, double resolution) {
  if (!(resolution > 0.0)) return value;
  const double k = std::round(value / resolution);
  const double inverse = std::round(1.0 / resolution);
  if (inverse >= 1.0 && std::abs(inverse * resolution - 1.0) < 1e-12) {
    return k / inverse + 0.0;  // + 0.0: no -0
  }
  return k * resolution + 0.0;
}

// A slowly varying multipath offset: sin^2 bump or exponential decay, with a
// slowly rotating direction.
struct Episode {
  bool active = false;
  bool exponential = false;  // underpass exit (decay) vs canyon (bump)
  double t0_s = 0.0;
  double length_s = 0.0;  // bump duration or decay time constant
  double amplitude_m = 0.0;
  double phi0_rad = 0.0;
  double omega_radps = 0.0;

  // Offset at t; deactivates itself when over.
  bool Offset(double t_s, double* ex, double* ey) {
    if (!active) return false;
    const double tau = t_s - t0_s;
    double m;
    if (exponential) {
      m = amplitude_m * std::exp(-tau / length_s);
      if (m < 0.3) {
        active = false;
        return false;
      }
    } else {
      if (tau > length_s) {
        active = false;
        return false;
      }
      const double s = std::sin(kPi * tau / length_s);
      m = amplitude_m * s * s;
    }
    const double phi = phi0_rad + omega_radps * tau;
    *ex += m * std::cos(phi);
    *ey += m * std::sin(phi);
    return true;
  }
};

double Skewed(double lo, double hi, double skew, Rng* rng) {
  return lo + (hi - lo) * std::pow(rng->Uniform(), skew);
}

}  // namespace

const char* EnvironmentName(Environment environment) {
  switch (environment) {
    case Environment::kHighway:
      return "highway";
    case Environment::kRural:
      return "rural";
    case Environment::kUrban:
      return "urban";
    case Environment::kUrbanCanyon:
      return "urban canyon";
  }
  return "unknown";
}

// ---------------------------------------------------------------------------
// Defaults.

SimDrivingEnvironment SimDrivingEnvironment::Defaults(Environment environment) {
  SimDrivingEnvironment e;
  switch (environment) {
    case Environment::kHighway:
      // Dutch motorways: 100-130 km/h, long straights, wide curves.
      e.cruise_min_mps = 25.0;
      e.cruise_max_mps = 33.0;
      e.straight_min_m = 800.0;
      e.straight_max_m = 4000.0;
      e.curve_probability = 0.7;
      e.curve_radius_min_m = 700.0;
      e.curve_radius_max_m = 2500.0;
      e.curve_angle_min_deg = 8.0;
      e.curve_angle_max_deg = 45.0;
      e.clothoid_length_m = 150.0;
      e.home_radius_m = 12000.0;
      break;
    case Environment::kRural:
      // 60-80 km/h roads, winding, roundabouts at junctions.
      e.cruise_min_mps = 15.0;
      e.cruise_max_mps = 25.0;
      e.straight_min_m = 200.0;
      e.straight_max_m = 1500.0;
      e.curve_probability = 0.6;
      e.curve_radius_min_m = 120.0;
      e.curve_radius_max_m = 600.0;
      e.curve_angle_min_deg = 15.0;
      e.curve_angle_max_deg = 90.0;
      e.clothoid_length_m = 40.0;
      e.roundabout_probability = 0.15;
      e.home_radius_m = 6000.0;
      break;
    case Environment::kUrban:
      // 30-50 km/h, blocks of ~100-350 m, signalised intersections.
      e.cruise_min_mps = 8.0;
      e.cruise_max_mps = 14.0;
      e.straight_min_m = 80.0;
      e.straight_max_m = 350.0;
      e.curve_probability = 0.45;
      e.curve_radius_min_m = 8.0;
      e.curve_radius_max_m = 15.0;
      e.curve_angle_min_deg = 90.0;
      e.curve_angle_max_deg = 90.0;
      e.clothoid_length_m = 6.0;
      e.traffic_light_probability = 0.5;
      e.home_radius_m = 2500.0;
      break;
    case Environment::kUrbanCanyon:
      // City centre: short blocks, slow, many lights.
      e.cruise_min_mps = 8.0;
      e.cruise_max_mps = 12.0;
      e.straight_min_m = 60.0;
      e.straight_max_m = 200.0;
      e.curve_probability = 0.4;
      e.curve_radius_min_m = 8.0;
      e.curve_radius_max_m = 12.0;
      e.curve_angle_min_deg = 90.0;
      e.curve_angle_max_deg = 90.0;
      e.clothoid_length_m = 5.0;
      e.traffic_light_probability = 0.6;
      e.home_radius_m = 1500.0;
      break;
  }
  return e;
}

SimGnssEnvironment SimGnssEnvironment::Defaults(Environment environment) {
  SimGnssEnvironment e;
  switch (environment) {
    case Environment::kHighway:
      // Open sky: white noise only (outliers come from underpasses).
      e.white_sigma_m = 0.45;
      e.mode2_probability = 0.001;
      e.satellites_min = 15;
      e.satellites_max = 22;
      break;
    case Environment::kRural:
      // Tree lines: rare, small reflections.
      e.white_sigma_m = 0.5;
      e.multipath_rate_per_min = 0.1;
      e.multipath_min_m = 1.0;
      e.multipath_max_m = 5.0;
      e.mode2_probability = 0.002;
      e.satellites_min = 13;
      e.satellites_max = 20;
      break;
    case Environment::kUrban:
      // Low-rise town: some reflections of a few metres.
      e.white_sigma_m = 0.55;
      e.multipath_rate_per_min = 0.2;
      e.multipath_min_m = 2.0;
      e.multipath_max_m = 8.0;
      e.mode2_probability = 0.005;
      e.satellites_min = 9;
      e.satellites_max = 16;
      break;
    case Environment::kUrbanCanyon:
      // High-rise: frequent non-line-of-sight fixes of 5-25 m (Table 1
      // drives 2, 5 and 8 reach 17-22 m).
      e.white_sigma_m = 1.1;
      e.multipath_rate_per_min = 1.2;
      e.multipath_min_m = 5.0;
      e.multipath_max_m = 25.0;
      e.multipath_min_duration_s = 3.0;
      e.multipath_max_duration_s = 12.0;
      e.mode2_probability = 0.03;
      e.satellites_min = 5;
      e.satellites_max = 11;
      break;
  }
  return e;
}

// ---------------------------------------------------------------------------
// Validation.

bool SimDrivingEnvironment::IsValid(std::string* error) const {
  return CheckPositive(cruise_min_mps, "cruise_min_mps", error) &&
         CheckRange(cruise_min_mps, cruise_max_mps, "cruise_mps", error) &&
         CheckPositive(straight_min_m, "straight_min_m", error) &&
         CheckRange(straight_min_m, straight_max_m, "straight_m", error) &&
         CheckProbability(curve_probability, "curve_probability", error) &&
         CheckPositive(curve_radius_min_m, "curve_radius_min_m", error) &&
         CheckRange(curve_radius_min_m, curve_radius_max_m, "curve_radius_m",
                    error) &&
         CheckPositive(curve_angle_min_deg, "curve_angle_min_deg", error) &&
         CheckRange(curve_angle_min_deg, curve_angle_max_deg, "curve_angle_deg",
                    error) &&
         (curve_angle_max_deg <= 180.0 ||
          Fail(error, "curve_angle_max_deg must be <= 180")) &&
         CheckNonNegative(clothoid_length_m, "clothoid_length_m", error) &&
         CheckProbability(traffic_light_probability,
                          "traffic_light_probability", error) &&
         CheckProbability(roundabout_probability, "roundabout_probability",
                          error) &&
         CheckPositive(home_radius_m, "home_radius_m", error);
}

const SimDrivingEnvironment& SimTrajectoryOptions::For(
    Environment environment) const {
  switch (environment) {
    case Environment::kHighway:
      return highway;
    case Environment::kRural:
      return rural;
    case Environment::kUrban:
      return urban;
    case Environment::kUrbanCanyon:
      return urban_canyon;
  }
  return urban;
}

bool SimTrajectoryOptions::IsValid(std::string* error) const {
  if (!(CheckPositive(path_step_m, "path_step_m", error) &&
        (path_step_m <= 5.0 || Fail(error, "path_step_m must be <= 5")) &&
        CheckPositive(max_accel_mps2, "max_accel_mps2", error) &&
        CheckPositive(max_decel_mps2, "max_decel_mps2", error) &&
        CheckPositive(max_lateral_accel_mps2, "max_lateral_accel_mps2",
                      error) &&
        CheckProbability(red_light_probability, "red_light_probability",
                         error) &&
        CheckNonNegative(red_wait_min_s, "red_wait_min_s", error) &&
        CheckRange(red_wait_min_s, red_wait_max_s, "red_wait_s", error) &&
        CheckProbability(roundabout_yield_probability,
                         "roundabout_yield_probability", error) &&
        CheckRange(1.0, roundabout_wait_max_s, "roundabout_wait_s (>= 1)",
                   error) &&
        CheckNonNegative(start_standstill_min_s, "start_standstill_min_s",
                         error) &&
        CheckRange(start_standstill_min_s, start_standstill_max_s,
                   "start_standstill_s", error) &&
        CheckNonNegative(end_standstill_min_s, "end_standstill_min_s", error) &&
        CheckRange(end_standstill_min_s, end_standstill_max_s,
                   "end_standstill_s", error) &&
        CheckPositive(ramp_radius_min_m, "ramp_radius_min_m", error) &&
        CheckRange(ramp_radius_min_m, ramp_radius_max_m, "ramp_radius_m",
                   error) &&
        CheckPositive(ramp_angle_min_deg, "ramp_angle_min_deg", error) &&
        CheckRange(ramp_angle_min_deg, ramp_angle_max_deg, "ramp_angle_deg",
                   error) &&
        CheckPositive(ramp_speed_mps, "ramp_speed_mps", error) &&
        CheckPositive(underpass_length_min_m, "underpass_length_min_m",
                      error) &&
        CheckRange(underpass_length_min_m, underpass_length_max_m,
                   "underpass_length_m", error) &&
        CheckNonNegative(hill_amplitude_m, "hill_amplitude_m", error) &&
        CheckNonNegative(underpass_depth_m, "underpass_depth_m", error))) {
    return false;
  }
  const std::pair<const SimDrivingEnvironment*, const char*> envs[] = {
      {&highway, "highway"},
      {&rural, "rural"},
      {&urban, "urban"},
      {&urban_canyon, "urban_canyon"}};
  for (const auto& [e, name] : envs) {
    std::string why;
    if (!e->IsValid(&why)) return Fail(error, std::string(name) + "." + why);
  }
  return true;
}

bool SimCanOptions::IsValid(std::string* error) const {
  return CheckPositive(rate_hz, "can.rate_hz", error) &&
         CheckNonNegative(time_offset_s, "can.time_offset_s", error) &&
         (time_offset_s < 1.0 / rate_hz ||
          Fail(error, "can.time_offset_s must be < 1 / rate_hz")) &&
         CheckNonNegative(speed_scale_error_max, "can.speed_scale_error_max",
                          error) &&
         (speed_scale_error_max < 0.5 ||
          Fail(error, "can.speed_scale_error_max must be < 0.5")) &&
         CheckNonNegative(speed_noise_mps, "can.speed_noise_mps", error) &&
         CheckNonNegative(speed_resolution_mps, "can.speed_resolution_mps",
                          error) &&
         CheckNonNegative(speed_zero_below_mps, "can.speed_zero_below_mps",
                          error) &&
         CheckNonNegative(yaw_rate_bias_sigma_radps,
                          "can.yaw_rate_bias_sigma_radps", error) &&
         CheckNonNegative(yaw_rate_bias_walk_radps_per_sqrts,
                          "can.yaw_rate_bias_walk_radps_per_sqrts", error) &&
         CheckNonNegative(yaw_rate_noise_radps, "can.yaw_rate_noise_radps",
                          error) &&
         CheckNonNegative(yaw_rate_resolution_radps,
                          "can.yaw_rate_resolution_radps", error) &&
         CheckNonNegative(yaw_rate_compensation_min_s,
                          "can.yaw_rate_compensation_min_s", error) &&
         CheckNonNegative(yaw_rate_temp_coefficient_sigma_radps_per_k,
                          "can.yaw_rate_temp_coefficient_sigma_radps_per_k",
                          error) &&
         CheckNonNegative(sensor_warmup_max_k, "can.sensor_warmup_max_k",
                          error) &&
         CheckPositive(sensor_warmup_tau_s, "can.sensor_warmup_tau_s", error);
}

SimCanOptions SimCanOptions::Harsh() { return SimCanOptions(); }

SimCanOptions SimCanOptions::Paper() {
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  SimCanOptions o;
  o.rate_hz = 25.0;  // paper section 7.1: yaw rate and speed at 25 Hz
  // The paper's 1.1 % drift of the distance travelled (section 5.4) is the
  // one figure it gives for its odometry; with the yaw-rate offset learned
  // at every standstill the heading adds little, so the wheel-speed scale
  // error carries it: per drive uniform in +-2.2 %, i.e. a mean |scale
  // error| of 1.1 % (tyre wear and pressure; the harsh car has +-1 %).
  o.speed_scale_error_max = 0.022;
  // Bosch BMG160 datasheet (BST-BMG160-DS000-09): zero-rate offset +-1 deg/s
  // ("typical" = 1 sigma, Bosch Sensortec), before the ECU has learned it.
  o.yaw_rate_bias_sigma_radps = 1.0 * kDegToRad;
  // No random-walk figure in the datasheet: the offset moves only with
  // temperature (below).
  o.yaw_rate_bias_walk_radps_per_sqrts = 0.0;
  // Noise density 0.014 deg/s/sqrt(Hz) over the 12.5 Hz Nyquist band of
  // the 25 Hz CAN signal: 0.014 * sqrt(12.5) = 0.0495 deg/s per sample.
  o.yaw_rate_noise_radps = 0.014 * std::sqrt(12.5) * kDegToRad;
  // The ESP ECU learns the offset whenever the car stands (every series
  // ESP does; 1 s of wheel speeds at 0).
  o.yaw_rate_standstill_compensation = true;
  o.yaw_rate_compensation_min_s = 1.0;
  // Zero-rate offset over temperature 0.015 deg/s/K (datasheet), and a warm
  // up of the sensor by up to 10 K with a 15 min time constant after power
  // up (our assumption, not a datasheet figure: an in-cabin ECU after a
  // start).
  o.yaw_rate_temp_coefficient_sigma_radps_per_k = 0.015 * kDegToRad;
  o.sensor_warmup_max_k = 10.0;
  o.sensor_warmup_tau_s = 900.0;
  return o;
}

const char* SimCarName(SimCar car) {
  switch (car) {
    case SimCar::kHarsh:
      return "harsh";
    case SimCar::kPaper:
      return "paper";
  }
  return "?";
}

StatusOr<SimCar> ParseSimCar(const std::string& name) {
  if (name == "harsh") return SimCar::kHarsh;
  if (name == "paper") return SimCar::kPaper;
  return InvalidArgumentError("unknown car '" + name +
                              "' (expected paper | harsh)");
}

SimOptions SimOptionsForCar(SimCar car) {
  SimOptions o;
  o.can =
      car == SimCar::kPaper ? SimCanOptions::Paper() : SimCanOptions::Harsh();
  return o;
}

bool SimGnssEnvironment::IsValid(std::string* error) const {
  return CheckNonNegative(white_sigma_m, "white_sigma_m", error) &&
         CheckNonNegative(multipath_rate_per_min, "multipath_rate_per_min",
                          error) &&
         CheckNonNegative(multipath_min_m, "multipath_min_m", error) &&
         CheckRange(multipath_min_m, multipath_max_m, "multipath_m", error) &&
         CheckPositive(multipath_min_duration_s, "multipath_min_duration_s",
                       error) &&
         CheckRange(multipath_min_duration_s, multipath_max_duration_s,
                    "multipath_duration_s", error) &&
         CheckProbability(mode2_probability, "mode2_probability", error) &&
         (satellites_min >= 0 || Fail(error, "satellites_min must be >= 0")) &&
         (satellites_min <= satellites_max ||
          Fail(error, "satellites: min must be <= max"));
}

const SimGnssEnvironment& SimGnssOptions::For(Environment environment) const {
  switch (environment) {
    case Environment::kHighway:
      return highway;
    case Environment::kRural:
      return rural;
    case Environment::kUrban:
      return urban;
    case Environment::kUrbanCanyon:
      return urban_canyon;
  }
  return urban;
}

bool SimGnssOptions::IsValid(std::string* error) const {
  if (!(CheckPositive(period_s, "gnss.period_s", error) &&
        CheckNonNegative(slow_bias_sigma_m, "gnss.slow_bias_sigma_m", error) &&
        CheckPositive(slow_bias_tau_s, "gnss.slow_bias_tau_s", error) &&
        CheckNonNegative(fast_bias_sigma_m, "gnss.fast_bias_sigma_m", error) &&
        CheckPositive(fast_bias_tau_s, "gnss.fast_bias_tau_s", error) &&
        CheckNonNegative(vertical_factor, "gnss.vertical_factor", error) &&
        CheckNonNegative(dop_log_sigma, "gnss.dop_log_sigma", error) &&
        CheckPositive(dop_tau_s, "gnss.dop_tau_s", error) &&
        CheckNonNegative(ep_jitter, "gnss.ep_jitter", error) &&
        (ep_jitter < 0.3 || Fail(error, "gnss.ep_jitter must be < 0.3")) &&
        CheckPositive(multipath_ep_factor, "gnss.multipath_ep_factor", error) &&
        CheckProbability(missing_fix_probability,
                         "gnss.missing_fix_probability", error) &&
        CheckNonNegative(mode2_extra_sigma_m, "gnss.mode2_extra_sigma_m",
                         error) &&
        CheckNonNegative(reacquisition_min_s, "gnss.reacquisition_min_s",
                         error) &&
        CheckRange(reacquisition_min_s, reacquisition_max_s,
                   "gnss.reacquisition_s", error) &&
        CheckNonNegative(underpass_exit_min_m, "gnss.underpass_exit_min_m",
                         error) &&
        CheckRange(underpass_exit_min_m, underpass_exit_max_m,
                   "gnss.underpass_exit_m", error) &&
        CheckPositive(underpass_exit_decay_min_s,
                      "gnss.underpass_exit_decay_min_s", error) &&
        CheckRange(underpass_exit_decay_min_s, underpass_exit_decay_max_s,
                   "gnss.underpass_exit_decay_s", error) &&
        CheckPositive(outlier_skew, "gnss.outlier_skew", error))) {
    return false;
  }
  const std::pair<const SimGnssEnvironment*, const char*> envs[] = {
      {&highway, "highway"},
      {&rural, "rural"},
      {&urban, "urban"},
      {&urban_canyon, "urban_canyon"}};
  for (const auto& [e, name] : envs) {
    std::string why;
    if (!e->IsValid(&why)) {
      return Fail(error, std::string("gnss.") + name + "." + why);
    }
  }
  return true;
}

bool SimRtkOptions::IsValid(std::string* error) const {
  return CheckPositive(period_s, "rtk.period_s", error) &&
         CheckNonNegative(sigma_m, "rtk.sigma_m", error) &&
         CheckNonNegative(alt_sigma_m, "rtk.alt_sigma_m", error);
}

bool SimVoOptions::IsValid(std::string* error) const {
  auto finite_nn = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!(rate_hz > 0.0 && rate_hz <= 1000.0)) {
    return Fail(error, "vo.rate_hz must be in (0, 1000]");
  }
  if (!finite_nn(time_offset_s) || time_offset_s >= 1.0 / rate_hz) {
    return Fail(error, "vo.time_offset_s must be >= 0 and below one frame");
  }
  if (!finite_nn(scale_error_max) || scale_error_max >= 0.5 ||
      !finite_nn(translation_noise_fraction) ||
      !finite_nn(translation_noise_m) || !finite_nn(yaw_noise_rad) ||
      !finite_nn(yaw_noise_rad_per_m)) {
    return Fail(error, "vo noise values must be finite and >= 0");
  }
  if (!finite_nn(silent_rate_urban_per_min) ||
      !finite_nn(silent_rate_highway_per_min) ||
      !finite_nn(failure_rate_highway_per_min)) {
    return Fail(error, "vo failure rates must be finite and >= 0");
  }
  if (!(silent_min_s > 0.0 && silent_max_s >= silent_min_s) ||
      !(failure_min_s > 0.0 && failure_max_s >= failure_min_s) ||
      !std::isfinite(silent_max_s) || !std::isfinite(failure_max_s)) {
    return Fail(error, "vo failure durations must satisfy 0 < min <= max");
  }
  if (!(silent_motion_min >= 0.0 && silent_motion_max >= silent_motion_min &&
        silent_motion_max <= 1.0)) {
    return Fail(error,
                "vo silent motion fractions must be in [0, 1], min <= max");
  }
  if (inliers_good < 0 || inliers_failed < 0) {
    return Fail(error, "vo inlier counts must be >= 0");
  }
  return true;
}

bool SimOptions::IsValid(std::string* error) const {
  if (!std::isfinite(start_time_s)) {
    return Fail(error, "start_time_s must be finite");
  }
  std::string why;
  if (!trajectory.IsValid(&why)) return Fail(error, "trajectory." + why);
  return can.IsValid(error) && gnss.IsValid(error) && rtk.IsValid(error) &&
         vo.IsValid(error);
}

double DriveProfile::DurationS() const {
  double total = 0.0;
  for (const auto& leg : legs) total += leg.duration_s;
  return total;
}

bool DriveProfile::IsValid(std::string* error) const {
  if (name.empty()) return Fail(error, "drive profile has no name");
  for (char c : name) {
    if (c == '/' || c == '\\' || c == '\0' || c == '\n') {
      return Fail(error, "drive profile name '" + name +
                             "' is not a valid folder name");
    }
  }
  if (name == "." || name == "..") {
    return Fail(error, "drive profile name '" + name + "' is reserved");
  }
  if (legs.empty())
    return Fail(error, "drive profile " + name + " has no legs");
  for (const auto& leg : legs) {
    if (!(leg.duration_s > 0.0) || !std::isfinite(leg.duration_s)) {
      return Fail(error,
                  "drive profile " + name + ": leg duration_s must be > 0");
    }
    if (leg.underpasses < 0) {
      return Fail(error,
                  "drive profile " + name + ": leg underpasses must be >= 0");
    }
    const int e = static_cast<int>(leg.environment);
    if (e < 0 || e >= kNumEnvironments) {
      return Fail(error, "drive profile " + name + ": bad environment");
    }
  }
  if (!(std::abs(start_lat_deg) <= 80.0) ||
      !(std::abs(start_lon_deg) <= 180.0) || !std::isfinite(start_alt_m)) {
    return Fail(error, "drive profile " + name +
                           ": start must be a valid UTM latitude/longitude "
                           "(|lat| <= 80 deg)");
  }
  return true;
}

// ---------------------------------------------------------------------------
// Suites.

std::vector<DriveProfile> PaperSuite() {
  using E = Environment;
  auto make = [](std::string name, std::string env,
                 std::vector<DriveLeg> legs) {
    DriveProfile p;
    p.name = std::move(name);
    p.environment = std::move(env);
    p.legs = std::move(legs);
    return p;
  };
  auto leg = [](E e, double minutes, int underpasses = 0) {
    DriveLeg l;
    l.environment = e;
    l.duration_s = minutes * 60.0;
    l.underpasses = underpasses;
    return l;
  };
  // Table 1 of the paper: environment of most of each drive, raw GNSS Max
  // 66 / 22 / 49 / 4.8 / 17 / 3.7 / 7.8 / 18 m. The underpass drives get the
  // large outliers, the urban-canyon drives the 15-25 m ones.
  return {
      make("sim-01-highway-underpass", "Highway, Underpass",
           {leg(E::kUrban, 8, 1), leg(E::kHighway, 10, 6), leg(E::kRural, 8),
            leg(E::kUrban, 14)}),
      make("sim-02-urban-canyon-rural", "Urban canyon, Rural",
           {leg(E::kUrban, 7), leg(E::kUrbanCanyon, 14), leg(E::kRural, 8),
            leg(E::kUrban, 11)}),
      make("sim-03-highway-underpass", "Highway, Underpass",
           {leg(E::kUrban, 11), leg(E::kHighway, 8, 5), leg(E::kUrban, 16, 1)}),
      make("sim-04-rural-urban", "Rural, Urban",
           {leg(E::kUrban, 15), leg(E::kRural, 9), leg(E::kUrban, 16)}),
      make("sim-05-urban-canyon-rural", "Urban canyon, Rural",
           {leg(E::kUrbanCanyon, 9), leg(E::kRural, 9), leg(E::kUrban, 17)}),
      make("sim-06-highway-rural", "Highway, Rural",
           {leg(E::kUrban, 5), leg(E::kRural, 8), leg(E::kHighway, 5),
            leg(E::kRural, 7), leg(E::kUrban, 5)}),
      make("sim-07-urban-highway", "Urban, Highway",
           {leg(E::kUrban, 18), leg(E::kHighway, 5), leg(E::kUrban, 17)}),
      make("sim-08-urban", "Urban",
           {leg(E::kUrban, 22), leg(E::kUrbanCanyon, 6), leg(E::kUrban, 22)}),
  };
}

DriveProfile KmDriveProfile(double km) {
  DriveProfile p;
  p.name = "drive-" + std::to_string(static_cast<int>(km)) + "km";
  p.environment = "Rural, Highway";
  double left_s = km * 1000.0 / 15.5;  // measured: ~15.5 m/s with stops
  bool highway = false;
  while (left_s > 0) {
    DriveLeg l;
    l.environment = highway ? Environment::kHighway : Environment::kRural;
    l.duration_s = std::min(left_s, 600.0);
    l.underpasses = highway ? 1 : 0;
    p.legs.push_back(l);
    left_s -= l.duration_s;
    highway = !highway;
  }
  return p;
}

std::vector<DriveProfile> ShortSuite() {
  std::vector<DriveProfile> suite = PaperSuite();
  constexpr double kTargetS = 240.0;  // s, driving (+ ~40 s parked)
  for (auto& p : suite) {
    const double f = kTargetS / p.DurationS();
    for (auto& l : p.legs) {
      l.duration_s *= f;
      // Two highway underpasses at most: the outliers, without outages
      // eating much of a 4-minute drive.
      l.underpasses = l.environment == Environment::kHighway
                          ? std::min(l.underpasses, 2)
                          : 0;
    }
    p.name = "short" + p.name.substr(3);  // "sim-01-..." -> "short-01-..."
  }
  return suite;
}

// ---------------------------------------------------------------------------
// Simulation.

uint64_t SuiteDriveSeed(uint64_t suite_seed, size_t index) {
  return DeriveSeed(suite_seed, 1000 + static_cast<uint64_t>(index));
}

StatusOr<SimulatedDrive> SimulateDriveWithTruth(const DriveProfile& profile,
                                                const SimOptions& options,
                                                uint64_t seed) {
  std::string error;
  if (!profile.IsValid(&error)) return InvalidArgumentError(error);
  if (!options.IsValid(&error)) {
    return InvalidArgumentError("bad simulator option: " + error);
  }
  // Independent streams, so that e.g. changing a CAN option leaves the path
  // and the GNSS errors unchanged.
  Rng path_rng(DeriveSeed(seed, 1));
  Rng can_rng(DeriveSeed(seed, 2));
  Rng gnss_rng(DeriveSeed(seed, 3));
  Rng rtk_rng(DeriveSeed(seed, 4));
  Rng vo_rng(DeriveSeed(seed, 5));

  SimulatedDrive out;
  if (!(std::fabs(profile.start_lat_deg) <= 90.0) ||
      !(std::fabs(profile.start_lon_deg) <= 180.0)) {
    return InvalidArgumentError(profile.name +
                                ": start latitude / longitude out of range");
  }
  out.zone = StandardZone(profile.start_lat_deg, profile.start_lon_deg);
  const UtmProjector projector(out.zone);
  Eigen::Vector2d origin;
  std::string why;
  if (!projector.Forward(profile.start_lat_deg, profile.start_lon_deg, &origin,
                         &why)) {
    return InvalidArgumentError(profile.name + ": start point: " + why);
  }
  // A path that leaves the zone's legal range (thousands of km) is an
  // impossible profile, reported rather than thrown.
  const Status left_zone = InvalidArgumentError(
      profile.name + ": the simulated path leaves UTM zone " +
      out.zone.ToString() + "'s legal range");
  PGLOC_ASSIGN_OR_RETURN(
      Trajectory traj_or,
      GenerateTrajectory(profile, options.trajectory, origin.x(), origin.y(),
                         profile.start_alt_m, options.start_time_s, &path_rng));
  const Trajectory& traj = traj_or;
  const double t0 = traj.start_time_s(), t1 = traj.end_time_s();

  Drive& drive = out.drive;
  drive.name = profile.name;
  drive.source = "pgloc sim";
  drive.utm_zone = ZoneWithBand(out.zone, profile.start_lat_deg);

  // --- CAN ---------------------------------------------------------------
  const SimCanOptions& co = options.can;
  out.speed_scale = 1.0 + can_rng.Uniform(-co.speed_scale_error_max,
                                          co.speed_scale_error_max);
  double bias = can_rng.Gaussian(co.yaw_rate_bias_sigma_radps);
  const double can_dt = 1.0 / co.rate_hz;
  const double bias_step =
      co.yaw_rate_bias_walk_radps_per_sqrts * std::sqrt(can_dt);
  const double bias0 = bias;
  // Temperature drift and ECU compensation draw from their own stream, so
  // the harsh car's samples are unchanged by their existence.
  Rng ecu_rng(DeriveSeed(seed, 6));
  const double temp_coefficient =
      ecu_rng.Gaussian(co.yaw_rate_temp_coefficient_sigma_radps_per_k);
  const double warmup_k = ecu_rng.Uniform(0.0, co.sensor_warmup_max_k);
  double offset_estimate = 0.0;  // rad/s, what the ECU subtracts
  double still_sum = 0.0;        // rad/s, raw signal summed over a standstill
  uint64_t still_n = 0;          // samples of the current standstill
  for (uint64_t k = 0;; ++k) {
    const double t =
        t0 + co.time_offset_s + static_cast<double>(k) / co.rate_hz;
    if (t > t1) break;
    const TrueState st = traj.At(t);
    const double n_speed = can_rng.Gaussian(co.speed_noise_mps);
    const double n_yaw = can_rng.Gaussian(co.yaw_rate_noise_radps);
    const double n_bias = can_rng.Gaussian(bias_step);
    CanSample c;
    c.t_s = t;
    if (st.speed_mps >= co.speed_zero_below_mps) {
      c.speed_mps =
          std::max(0.0, Quantise(out.speed_scale * st.speed_mps + n_speed,
                                 co.speed_resolution_mps));
    } else {
      c.speed_mps = 0.0;
    }
    const double thermal = temp_coefficient * warmup_k *
                           (1.0 - std::exp(-(t - t0) / co.sensor_warmup_tau_s));
    const double raw_yaw = st.yaw_rate_radps + bias + thermal + n_yaw;
    if (co.yaw_rate_standstill_compensation) {
      if (c.speed_mps == 0.0) {
        still_sum += raw_yaw;
        ++still_n;
        if (static_cast<double>(still_n) / co.rate_hz >=
            co.yaw_rate_compensation_min_s) {
          offset_estimate = still_sum / static_cast<double>(still_n);
        }
      } else {
        still_sum = 0.0;
        still_n = 0;
      }
    }
    c.yaw_rate_radps =
        Quantise(raw_yaw - offset_estimate, co.yaw_rate_resolution_radps);
    drive.can.push_back(c);
    out.can_truth.push_back(st);
    out.yaw_rate_bias_radps.push_back(bias + thermal - offset_estimate);
    if (st.speed_mps == 0.0) out.standstill_s += can_dt;
    out.environment_time_s[static_cast<int>(st.environment)] += can_dt;
    bias += n_bias;
  }
  if (drive.can.empty())
    return InvalidArgumentError("simulated drive is empty");
  out.duration_s = drive.can.back().t_s - drive.can.front().t_s;
  out.distance_m = traj.length_m();

  // --- GNSS --------------------------------------------------------------
  const SimGnssOptions& go = options.gnss;
  // Time spans under structures (the path is monotonic in time).
  {
    bool under = false;
    double t_in = 0.0;
    for (const TrueState& st : out.can_truth) {
      if (st.under_structure && !under) t_in = st.t_s;
      if (!st.under_structure && under)
        out.underpasses_s.emplace_back(t_in, st.t_s);
      under = st.under_structure;
    }
    if (under) out.underpasses_s.emplace_back(t_in, out.can_truth.back().t_s);
  }
  // Every draw below is its own statement (or a loop), so the draw order is
  // fixed by the language, not by a compiler's argument evaluation order.
  std::vector<GaussMarkov> slow, fast;  // east, north, up
  for (int axis = 0; axis < 3; ++axis) {
    const double f = axis == 2 ? go.vertical_factor : 1.0;
    slow.emplace_back(go.slow_bias_sigma_m * f, go.slow_bias_tau_s, &gnss_rng);
  }
  for (int axis = 0; axis < 3; ++axis) {
    const double f = axis == 2 ? go.vertical_factor : 1.0;
    fast.emplace_back(go.fast_bias_sigma_m * f, go.fast_bias_tau_s, &gnss_rng);
  }
  GaussMarkov dop_z(1.0, go.dop_tau_s, &gnss_rng);
  Episode multipath, exit_offset;
  bool was_under = false;
  bool exit_pending = false;
  double reacquired_at = -INFINITY;
  for (uint64_t k = 0;; ++k) {
    const double t = t0 + static_cast<double>(k) * go.period_s;
    if (t > t1) break;
    if (k > 0) {
      for (auto& g : slow) g.Step(go.period_s, &gnss_rng);
      for (auto& g : fast) g.Step(go.period_s, &gnss_rng);
      dop_z.Step(go.period_s, &gnss_rng);
    }
    double w[3], w2[2], jitter[3];
    for (double& v : w) v = gnss_rng.Gaussian();
    for (double& v : w2) v = gnss_rng.Gaussian();
    for (double& v : jitter) v = gnss_rng.Gaussian();
    const double u_missing = gnss_rng.Uniform();
    const double u_mode2 = gnss_rng.Uniform();
    const double u_multipath = gnss_rng.Uniform();
    ++out.gnss_epochs;

    const TrueState st = traj.At(t);
    const SimGnssEnvironment& ge = go.For(st.environment);
    // Underpasses: no fix below the structure and while re-acquiring; the
    // first fixes after that carry a large decaying reflection offset.
    if (st.under_structure) {
      was_under = true;
      multipath.active = false;
      ++out.gnss_outage_epochs;
      continue;
    }
    if (was_under) {
      was_under = false;
      reacquired_at =
          t + gnss_rng.Uniform(go.reacquisition_min_s, go.reacquisition_max_s);
      exit_pending = true;
    }
    if (t < reacquired_at) {
      ++out.gnss_outage_epochs;
      continue;
    }
    if (exit_pending) {
      exit_pending = false;
      exit_offset.active = true;
      exit_offset.exponential = true;
      exit_offset.t0_s = t;
      exit_offset.amplitude_m =
          Skewed(go.underpass_exit_min_m, go.underpass_exit_max_m,
                 go.outlier_skew, &gnss_rng);
      exit_offset.length_s = gnss_rng.Uniform(go.underpass_exit_decay_min_s,
                                              go.underpass_exit_decay_max_s);
      exit_offset.phi0_rad = gnss_rng.Uniform(-kPi, kPi);
      exit_offset.omega_radps = gnss_rng.Uniform(-0.2, 0.2);
    }
    if (!multipath.active &&
        u_multipath < ge.multipath_rate_per_min / 60.0 * go.period_s) {
      multipath.active = true;
      multipath.exponential = false;
      multipath.t0_s = t;
      multipath.amplitude_m = Skewed(ge.multipath_min_m, ge.multipath_max_m,
                                     go.outlier_skew, &gnss_rng);
      multipath.length_s = gnss_rng.Uniform(ge.multipath_min_duration_s,
                                            ge.multipath_max_duration_s);
      multipath.phi0_rad = gnss_rng.Uniform(-kPi, kPi);
      multipath.omega_radps = gnss_rng.Uniform(-0.3, 0.3);
    }
    if (u_missing < go.missing_fix_probability) {
      ++out.gnss_outage_epochs;
      continue;
    }
    const bool mode2 = u_mode2 < ge.mode2_probability;
    const double dop = std::exp(go.dop_log_sigma * dop_z.value());
    const double white = ge.white_sigma_m * dop;
    double ex = slow[0].value() + fast[0].value() + white * w[0];
    double ey = slow[1].value() + fast[1].value() + white * w[1];
    const double ez =
        slow[2].value() + fast[2].value() + go.vertical_factor * white * w[2];
    if (mode2) {
      ex += go.mode2_extra_sigma_m * w2[0];
      ey += go.mode2_extra_sigma_m * w2[1];
    }
    bool reflected = multipath.Offset(t, &ex, &ey);
    reflected = exit_offset.Offset(t, &ex, &ey) || reflected;
    if (reflected) ++out.multipath_epochs;

    // Honest 95 % (2 sigma) in open sky; only mildly inflated under
    // multipath, i.e. overconfident there.
    const double sigma_h = std::sqrt(
        white * white + go.slow_bias_sigma_m * go.slow_bias_sigma_m +
        go.fast_bias_sigma_m * go.fast_bias_sigma_m +
        (mode2 ? go.mode2_extra_sigma_m * go.mode2_extra_sigma_m : 0.0));
    const double inflate = reflected ? go.multipath_ep_factor : 1.0;
    GnssFix fix;
    fix.t_s = t;
    const Eigen::Vector2d utm(st.x_m + ex, st.y_m + ey);
    if (!projector.Reverse(utm, &fix.lat_deg, &fix.lon_deg)) return left_zone;
    // Receiver-reported scatter of the bounds (never below half).
    auto jittered = [&](double z) {
      return std::max(0.5, 1.0 + go.ep_jitter * z);
    };
    fix.epx_m = 2.0 * sigma_h * inflate * jittered(jitter[0]);
    fix.epy_m = 2.0 * sigma_h * inflate * jittered(jitter[1]);
    if (mode2) {
      fix.mode = 2;  // no height solution
    } else {
      fix.mode = 3;
      fix.alt_m = st.alt_m + ez;
      fix.epv_m =
          2.0 * go.vertical_factor * sigma_h * inflate * jittered(jitter[2]);
    }
    // Fewer satellites when the geometry (DOP) is poor.
    const double mid = 0.5 * (ge.satellites_min + ge.satellites_max);
    const double half = 0.5 * (ge.satellites_max - ge.satellites_min);
    const double z = std::min(std::max(0.5 * dop_z.value(), -1.0), 1.0);
    fix.num_satellites = static_cast<int>(std::lround(mid - half * z));
    drive.gnss.push_back(fix);
    SimGnssFixTruth info;
    info.environment = st.environment;
    info.multipath = reflected;
    info.error_east_m = ex;
    info.error_north_m = ey;
    out.gnss_truth.push_back(info);
  }

  // --- RTK truth -----------------------------------------------------------
  const SimRtkOptions& ro = options.rtk;
  for (uint64_t k = 0;; ++k) {
    const double t = t0 + static_cast<double>(k) * ro.period_s;
    if (t > t1) break;
    const TrueState st = traj.At(t);
    const double nx = rtk_rng.Gaussian(ro.sigma_m);
    const double ny = rtk_rng.Gaussian(ro.sigma_m);
    const double nz = rtk_rng.Gaussian(ro.alt_sigma_m);
    TruthSample s;
    s.t_s = t;
    if (!projector.Reverse(Eigen::Vector2d(st.x_m + nx, st.y_m + ny),
                           &s.lat_deg, &s.lon_deg))
      return left_zone;
    s.alt_m = st.alt_m + nz;
    drive.truth.push_back(s);
  }

  // --- Visual odometry -----------------------------------------------------
  const SimVoOptions& vo = options.vo;
  if (vo.enabled) {
    out.vo_scale =
        1.0 + vo_rng.Uniform(-vo.scale_error_max, vo.scale_error_max);
    int mode = 0;  // 0 tracking, 1 silent, 2 reported failure
    double mode_until = 0.0;
    double fraction = 1.0;
    const double dt = 1.0 / vo.rate_hz;
    TrueState prev = traj.At(t0 + vo.time_offset_s);
    for (uint64_t k = 1;; ++k) {
      const double t = t0 + vo.time_offset_s + static_cast<double>(k) * dt;
      if (t > t1) break;
      const TrueState st = traj.At(t);
      const double u_start = vo_rng.Uniform();
      const double u_len = vo_rng.Uniform();
      const double u_kind = vo_rng.Uniform();
      const double u_frac = vo_rng.Uniform();
      const double nx = vo_rng.Gaussian();
      const double ny = vo_rng.Gaussian();
      const double nyaw = vo_rng.Gaussian();
      const bool highway = st.environment == Environment::kHighway;
      const bool dense = st.environment == Environment::kUrban ||
                         st.environment == Environment::kUrbanCanyon;
      const bool moving = st.speed_mps > 0.5;
      if (mode != 0 && t >= mode_until) mode = 0;
      if (mode == 0 && moving) {
        const double silent_rate = dense     ? vo.silent_rate_urban_per_min
                                   : highway ? vo.silent_rate_highway_per_min
                                             : 0.0;
        const double fail_rate =
            highway ? vo.failure_rate_highway_per_min : 0.0;
        const double p = (silent_rate + fail_rate) * dt / 60.0;
        if (u_start < p) {
          const bool silent = u_kind * (silent_rate + fail_rate) < silent_rate;
          mode = silent ? 1 : 2;
          mode_until =
              t + (silent ? vo.silent_min_s +
                                u_len * (vo.silent_max_s - vo.silent_min_s)
                          : vo.failure_min_s +
                                u_len * (vo.failure_max_s - vo.failure_min_s));
          fraction = vo.silent_motion_min +
                     u_frac * (vo.silent_motion_max - vo.silent_motion_min);
        }
      }
      const int failure = st.under_structure || prev.under_structure ? 2 : mode;
      const Pose2 a(prev.x_m, prev.y_m, prev.yaw_rad),
          b(st.x_m, st.y_m, st.yaw_rad);
      const Pose2 rel = a.Inverse() * b;
      const double d = std::hypot(rel.x_m, rel.y_m);
      const double s_xy =
          vo.translation_noise_fraction * d + vo.translation_noise_m;
      const double s_yaw = vo.yaw_noise_rad + vo.yaw_noise_rad_per_m * d;
      VoMotion m;
      m.t0_s = t - dt;
      m.t1_s = t;
      const double f = failure == 1 ? fraction : 1.0;
      const double still =
          moving || failure != 0 ? 1.0 : 0.1;  // at rest VO sees a static scene
      m.dx_m = out.vo_scale * f * rel.x_m + still * s_xy * nx;
      m.dy_m = out.vo_scale * f * rel.y_m + still * s_xy * ny;
      m.dyaw_rad =
          (failure == 1 ? f : 1.0) * rel.yaw_rad + still * s_yaw * nyaw;
      m.valid = failure != 2;
      m.inliers = failure == 2 ? vo.inliers_failed : vo.inliers_good;
      if (failure == 2) {
        m.dx_m = m.dy_m = m.dyaw_rad = 0.0;
      }
      drive.vo.push_back(m);
      out.vo_failure.push_back(failure);
      prev = st;
    }
  }

  // --- Notes ---------------------------------------------------------------
  drive.notes.push_back(
      "SIMULATED drive (pgloc sim), not a recording: profile " + profile.name +
      " (" + profile.environment + "), seed " + std::to_string(seed) + ", " +
      Fmt(out.distance_m / 1000.0, 2) + " km, " + Fmt(out.duration_s, 0) +
      " s, " + std::to_string(traj.underpasses().size()) + " underpasses.");
  drive.notes.push_back(
      "can.csv: " + Fmt(co.rate_hz, 0) + " Hz; speed = " +
      Fmt(out.speed_scale, 5) + " x true + N(0, " + Fmt(co.speed_noise_mps, 3) +
      "^2) m/s, quantised " + Fmt(co.speed_resolution_mps, 4) +
      " m/s, exactly 0 below " + Fmt(co.speed_zero_below_mps, 2) +
      " m/s true speed; yaw_rate = true + bias (" + Fmt(bias0, 5) +
      " rad/s at the start, random walk " +
      Fmt(co.yaw_rate_bias_walk_radps_per_sqrts * 1e6, 1) +
      (co.yaw_rate_standstill_compensation
           ? "e-6 rad/s/sqrt(s), until the ECU learns it) + N(0, "
           : "e-6 rad/s/sqrt(s), present at standstill) + N(0, ") +
      Fmt(co.yaw_rate_noise_radps,
          co.yaw_rate_standstill_compensation ? 6 : 4) +
      "^2) rad/s" +
      (co.yaw_rate_standstill_compensation
           ? "; temperature drift " + Fmt(temp_coefficient * 1e6, 1) +
                 "e-6 rad/s/K over a " + Fmt(warmup_k, 1) + " K warm-up (tau " +
                 Fmt(co.sensor_warmup_tau_s, 0) +
                 " s); offset learned by the ECU after " +
                 Fmt(co.yaw_rate_compensation_min_s, 1) +
                 " s of every standstill and subtracted"
           : std::string()) +
      ".");
  drive.notes.push_back(
      "gnss.csv: fixes every " + Fmt(go.period_s, 1) +
      " s at the PPS epochs; error = Gauss-Markov bias per axis (" +
      Fmt(go.slow_bias_sigma_m, 2) + " m / " + Fmt(go.slow_bias_tau_s, 0) +
      " s and " + Fmt(go.fast_bias_sigma_m, 2) + " m / " +
      Fmt(go.fast_bias_tau_s, 0) +
      " s) + white noise by environment + multipath offsets (urban canyon, "
      "underpass exits) with overconfident epx/epy; no fixes under "
      "structures and while re-acquiring; epx/epy/epv = 95 %.");
  drive.notes.push_back(
      "rtk.csv: true reference point (= GNSS antenna) + N(0, " +
      Fmt(ro.sigma_m, 3) + "^2) m per axis, every " + Fmt(ro.period_s, 1) +
      " s.");
  if (vo.enabled) {
    int silent = 0, failed = 0;
    for (int f : out.vo_failure) {
      silent += f == 1;
      failed += f == 2;
    }
    drive.notes.push_back(
        "vo.csv: stereo VO every " + Fmt(1.0 / vo.rate_hz, 2) +
        " s; translation = " + Fmt(out.vo_scale, 5) + " x true + N(0, (" +
        Fmt(vo.translation_noise_fraction, 3) + " d + " +
        Fmt(vo.translation_noise_m, 3) + ")^2) per frame; yaw noise " +
        Fmt(vo.yaw_noise_rad * 1e4, 1) + "e-4 rad + " +
        Fmt(vo.yaw_noise_rad_per_m * 1e5, 1) + "e-5 rad/m; " +
        std::to_string(silent) +
        " frames of silent failure (locked onto traffic: valid = 1, a "
        "fraction of the motion), " +
        std::to_string(failed) + " reported failures (valid = 0).");
  }
  return out;
}

StatusOr<Drive> SimulateDrive(const DriveProfile& profile,
                              const SimOptions& options, uint64_t seed) {
  PGLOC_ASSIGN_OR_RETURN(SimulatedDrive sim,
                         SimulateDriveWithTruth(profile, options, seed));
  return std::move(sim.drive);
}

Status WriteSuite(const std::vector<DriveProfile>& profiles,
                  const SimOptions& options, uint64_t seed,
                  const std::string& out_dir,
                  std::vector<std::string>* drive_dirs) {
  std::string error;
  if (!options.IsValid(&error)) {
    return InvalidArgumentError("bad simulator option: " + error);
  }
  std::set<std::string> names;
  for (const auto& p : profiles) {
    if (!p.IsValid(&error)) return InvalidArgumentError(error);
    if (!names.insert(p.name).second) {
      return InvalidArgumentError("two drive profiles are named " + p.name);
    }
  }
  PGLOC_RETURN_IF_ERROR(MakeDirectories(out_dir));
  if (drive_dirs != nullptr) drive_dirs->clear();
  for (size_t i = 0; i < profiles.size(); ++i) {
    const uint64_t drive_seed = SuiteDriveSeed(seed, i);
    PGLOC_ASSIGN_OR_RETURN(Drive drive,
                           SimulateDrive(profiles[i], options, drive_seed));
    const std::string dir = out_dir + "/" + profiles[i].name;
    PglocDatasetInfo info;
    info.environment = profiles[i].environment + " (simulated)";
    info.clock = "seconds since the start of the log (all files)";
    info.licence = "generated by pgloc sim; no third-party data";
    const std::string header =
        "SIMULATED by pgloc sim (deterministic), not a real recording.\n"
        "profile " +
        profiles[i].name + ", drive " + std::to_string(i) + " of suite seed " +
        std::to_string(seed) + " (drive seed " + std::to_string(drive_seed) +
        "); error model in dataset.yaml notes.";
    PGLOC_RETURN_IF_ERROR(WritePglocDrive(drive, dir, header, info));
    if (drive_dirs != nullptr) drive_dirs->push_back(dir);
  }
  return Status::Ok();
}

}  // namespace pgloc
