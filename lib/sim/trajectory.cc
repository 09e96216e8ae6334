#include "sim/trajectory.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/angles.h"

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

constexpr double kInf = std::numeric_limits<double>::infinity();

// Smooth 0 -> 1 over [0, 1].
double SmoothStep(double u) {
  if (u <= 0.0) return 0.0;
  if (u >= 1.0) return 1.0;
  return u * u * (3.0 - 2.0 * u);
}

}  // namespace

Trajectory::Trajectory(double origin_x_m, double origin_y_m, double yaw_rad,
                       Environment environment, double step_m)
    : origin_x_m_(origin_x_m), origin_y_m_(origin_y_m), step_m_(step_m) {
  s_.push_back(0.0);
  x_.push_back(0.0);
  y_.push_back(0.0);
  yaw_.push_back(yaw_rad);
  kappa_.push_back(0.0);
  cruise_mps_.push_back(0.0);
  dwell_s_.push_back(-1.0);
  env_.push_back(static_cast<uint8_t>(environment));
}

void Trajectory::CellPose(size_t i, double sigma, double* x, double* y,
                          double* yaw, double* kappa) const {
  const double h = s_[i + 1] - s_[i];
  const double k0 = kappa_[i];
  const double dk = h > 0.0 ? (kappa_[i + 1] - k0) / h : 0.0;
  auto yaw_at = [&](double u) { return yaw_[i] + k0 * u + 0.5 * dk * u * u; };
  const double y0 = yaw_[i], ym = yaw_at(0.5 * sigma), y1 = yaw_at(sigma);
  *x = x_[i] + sigma / 6.0 * (std::cos(y0) + 4.0 * std::cos(ym) + std::cos(y1));
  *y = y_[i] + sigma / 6.0 * (std::sin(y0) + 4.0 * std::sin(ym) + std::sin(y1));
  *yaw = y1;
  *kappa = k0 + dk * sigma;
}

void Trajectory::AddSegment(double length_m, double kappa_end_1pm,
                            double cruise_mps, Environment environment) {
  if (!(length_m > 0.0)) return;
  const int n = std::max(1, static_cast<int>(std::ceil(length_m / step_m_)));
  const double k0 = kappa_.back();
  const double s0 = s_.back();
  for (int j = 1; j <= n; ++j) {
    const double kappa = k0 + (kappa_end_1pm - k0) * j / n;
    // Append the node first (with its curvature), then compute its pose from
    // the previous node through the cell.
    s_.push_back(s0 + length_m * j / n);
    kappa_.push_back(kappa);
    x_.push_back(0.0);
    y_.push_back(0.0);
    yaw_.push_back(0.0);
    const size_t i = s_.size() - 2;
    double x, y, yaw, k;
    // The cell length exactly as At() will see it.
    CellPose(i, s_[i + 1] - s_[i], &x, &y, &yaw, &k);
    x_.back() = x;
    y_.back() = y;
    yaw_.back() = yaw;
    cruise_mps_.push_back(cruise_mps);
    dwell_s_.push_back(-1.0);
    env_.push_back(static_cast<uint8_t>(environment));
  }
}

void Trajectory::AddStop(double dwell_s) {
  dwell_s_.back() = std::max(0.0, dwell_s);
}

void Trajectory::AddUnderpass(double s0_m, double s1_m) {
  underpasses_.emplace_back(s0_m, s1_m);
  std::sort(underpasses_.begin(), underpasses_.end());
}

void Trajectory::SetAltitude(double base_m, std::vector<double> amplitude_m,
                             std::vector<double> wavelength_m,
                             std::vector<double> phase_rad,
                             double underpass_depth_m) {
  alt_base_m_ = base_m;
  alt_amp_m_ = std::move(amplitude_m);
  alt_wavelength_m_ = std::move(wavelength_m);
  alt_phase_rad_ = std::move(phase_rad);
  underpass_depth_m_ = underpass_depth_m;
}

Status Trajectory::Finalize(const SimTrajectoryOptions& options,
                            double start_time_s, double start_dwell_s,
                            double end_dwell_s) {
  const size_t n = s_.size();
  if (n < 2) return InvalidArgumentError("simulated path is empty");
  // Speed limit per node: cruise, curvature (v <= sqrt(a_lat / |kappa|)),
  // and 0 where the vehicle stops (dwell >= 0).
  std::vector<double> limit(n), dwell(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const double k = std::abs(kappa_[i]);
    const double curve =
        k > 0.0 ? std::sqrt(options.max_lateral_accel_mps2 / k) : kInf;
    limit[i] = dwell_s_[i] >= 0.0 ? 0.0 : std::min(cruise_mps_[i], curve);
    dwell[i] = std::max(0.0, dwell_s_[i]);
  }
  limit[0] = 0.0;
  dwell[0] = start_dwell_s;
  limit[n - 1] = 0.0;
  dwell[n - 1] = end_dwell_s;
  // Forward (acceleration) and backward (braking) passes.
  v_.assign(n, 0.0);
  for (size_t i = 0; i + 1 < n; ++i) {
    const double h = s_[i + 1] - s_[i];
    v_[i + 1] =
        std::min(limit[i + 1],
                 std::sqrt(v_[i] * v_[i] + 2.0 * options.max_accel_mps2 * h));
  }
  for (size_t i = n - 1; i > 0; --i) {
    const double h = s_[i] - s_[i - 1];
    v_[i - 1] = std::min(
        v_[i - 1], std::sqrt(v_[i] * v_[i] + 2.0 * options.max_decel_mps2 * h));
  }
  t_arrive_.assign(n, 0.0);
  t_depart_.assign(n, 0.0);
  t_arrive_[0] = start_time_s;
  t_depart_[0] = start_time_s + dwell[0];
  for (size_t i = 0; i + 1 < n; ++i) {
    const double h = s_[i + 1] - s_[i];
    const double vsum = v_[i] + v_[i + 1];
    if (!(vsum > 0.0)) {
      return InvalidArgumentError(
          "simulated path has two consecutive standstill nodes");
    }
    t_arrive_[i + 1] = t_depart_[i] + 2.0 * h / vsum;
    t_depart_[i + 1] =
        t_arrive_[i + 1] + (v_[i + 1] == 0.0 ? dwell[i + 1] : 0.0);
  }
  dwell_s_ = std::move(dwell);
  return Status::Ok();
}

double Trajectory::AltitudeAt(double s_m) const {
  double alt = alt_base_m_;
  for (size_t k = 0; k < alt_amp_m_.size(); ++k) {
    alt += alt_amp_m_[k] *
           std::sin(2.0 * kPi * s_m / alt_wavelength_m_[k] + alt_phase_rad_[k]);
  }
  constexpr double kRampM = 80.0;
  for (const auto& u : underpasses_) {
    if (s_m < u.first - kRampM || s_m > u.second + kRampM) continue;
    const double w = std::min(SmoothStep((s_m - (u.first - kRampM)) / kRampM),
                              SmoothStep(((u.second + kRampM) - s_m) / kRampM));
    alt -= underpass_depth_m_ * w;
  }
  return alt;
}

bool Trajectory::HasStopBetween(double s0_m, double s1_m) const {
  const size_t i0 = static_cast<size_t>(
      std::lower_bound(s_.begin(), s_.end(), s0_m) - s_.begin());
  for (size_t i = i0; i < s_.size() && s_[i] <= s1_m; ++i) {
    if (dwell_s_[i] >= 0.0) return true;
  }
  return false;
}

bool Trajectory::UnderStructure(double s_m) const {
  for (const auto& u : underpasses_) {
    if (s_m >= u.first && s_m <= u.second) return true;
  }
  return false;
}

TrueState Trajectory::At(double t_s) const {
  TrueState st;
  st.t_s = t_s;
  const size_t n = s_.size();
  t_s = std::min(std::max(t_s, t_arrive_.front()), t_depart_.back());
  // Last node that has been reached by t.
  const size_t j = static_cast<size_t>(
      std::upper_bound(t_arrive_.begin(), t_arrive_.end(), t_s) -
      t_arrive_.begin());
  const size_t i = j == 0 ? 0 : j - 1;
  double x, y, yaw, kappa, s, v, a;
  if (t_s <= t_depart_[i] || i + 1 >= n) {
    x = x_[i];
    y = y_[i];
    yaw = yaw_[i];
    kappa = kappa_[i];
    s = s_[i];
    v = t_s < t_depart_[i] ? 0.0 : v_[i];
    a = 0.0;
    st.environment = static_cast<Environment>(env_[i]);
  } else {
    const double h = s_[i + 1] - s_[i];
    a = (v_[i + 1] * v_[i + 1] - v_[i] * v_[i]) / (2.0 * h);
    const double tau = t_s - t_depart_[i];
    double sigma = v_[i] * tau + 0.5 * a * tau * tau;
    sigma = std::min(std::max(sigma, 0.0), h);
    v = std::max(0.0, v_[i] + a * tau);
    CellPose(i, sigma, &x, &y, &yaw, &kappa);
    s = s_[i] + sigma;
    st.environment = static_cast<Environment>(env_[i + 1]);
  }
  st.x_m = origin_x_m_ + x;
  st.y_m = origin_y_m_ + y;
  st.yaw_rad = WrapAngle(yaw);
  st.speed_mps = v;
  st.yaw_rate_radps = kappa * v;
  st.accel_mps2 = a;
  st.distance_m = s;
  st.alt_m = AltitudeAt(s);
  st.under_structure = UnderStructure(s);
  return st;
}

// ---------------------------------------------------------------------------
// Path generation.

namespace {

class PathBuilder {
 public:
  PathBuilder(const SimTrajectoryOptions& options, Trajectory* traj, Rng* rng)
      : o_(options), traj_(traj), rng_(rng) {}

  // Estimated driving time so far (used to end legs near their duration).
  double estimated_s() const { return est_s_; }

  void Straight(double length_m, double cruise_mps, Environment env) {
    traj_->AddSegment(length_m, 0.0, cruise_mps, env);
    est_s_ += length_m / cruise_mps;
    cruise_ = cruise_mps;
  }

  // Clothoid in, arc, clothoid out; sign +1 = left (counter-clockwise).
  void Turn(int sign, double radius_m, double angle_rad, double clothoid_m,
            double cruise_mps, Environment env) {
    const double lc = std::min(clothoid_m, 0.5 * radius_m * angle_rad);
    const double arc = radius_m * angle_rad - lc;  // two half-clothoids = lc/R
    const double kappa = sign / radius_m;
    traj_->AddSegment(lc, kappa, cruise_mps, env);
    traj_->AddSegment(arc, kappa, cruise_mps, env);
    traj_->AddSegment(lc, 0.0, cruise_mps, env);
    const double v_turn =
        std::min(cruise_mps, std::sqrt(o_.max_lateral_accel_mps2 * radius_m));
    const double length = arc + 2.0 * lc;
    est_s_ += length / v_turn + Loss(std::max(cruise_, cruise_mps), v_turn);
    cruise_ = cruise_mps;
  }

  void Stop(double dwell_s) {
    traj_->AddStop(dwell_s);
    est_s_ += dwell_s + Loss(cruise_, 0.0);
  }

  // +1 (left) or -1 (right); prefers the way home beyond home_radius_m.
  int TurnSign(double home_radius_m) {
    const double x = traj_->end_x(), y = traj_->end_y();
    const bool prefer = std::hypot(x, y) > home_radius_m;
    const double u = rng_->Uniform();
    const bool coin = rng_->Bernoulli(0.5);
    if (prefer && u < 0.85) {
      const double err = WrapAngle(std::atan2(-y, -x) - traj_->end_yaw());
      return err >= 0.0 ? 1 : -1;
    }
    return coin ? 1 : -1;
  }

  // A curve or turn with the environment's random radius and angle.
  void RandomCurve(int sign, const SimDrivingEnvironment& e, double cruise_mps,
                   Environment env) {
    // Separate statements: argument evaluation order is unspecified, and the
    // draws must happen in the same order with every compiler.
    const double radius = Draw(e.curve_radius_min_m, e.curve_radius_max_m);
    const double angle =
        DegToRad(Draw(e.curve_angle_min_deg, e.curve_angle_max_deg));
    Turn(sign, radius, angle, e.clothoid_length_m, cruise_mps, env);
  }

  double Draw(double lo, double hi) { return rng_->Uniform(lo, hi); }
  Rng* rng() { return rng_; }

 private:
  // Time lost slowing from v to u and speeding up again.
  double Loss(double v, double u) const {
    if (v <= u || v <= 0.0) return 0.0;
    return (v - u) * (v - u) / (2.0 * v) *
           (1.0 / o_.max_accel_mps2 + 1.0 / o_.max_decel_mps2);
  }

  const SimTrajectoryOptions& o_;
  Trajectory* traj_;
  Rng* rng_;
  double est_s_ = 0.0;
  double cruise_ = 10.0;
};

void GenerateLeg(const DriveLeg& leg, const SimTrajectoryOptions& o,
                 PathBuilder* b) {
  const SimDrivingEnvironment& e = o.For(leg.environment);
  const Environment env = leg.environment;
  const double end_s = b->estimated_s() + leg.duration_s;
  const bool urban =
      env == Environment::kUrban || env == Environment::kUrbanCanyon;
  while (b->estimated_s() < end_s) {
    const double cruise = b->Draw(e.cruise_min_mps, e.cruise_max_mps);
    double length = b->Draw(e.straight_min_m, e.straight_max_m);
    // The last straight of a leg ends with the leg's time.
    length =
        std::min(length, std::max(30.0, (end_s - b->estimated_s()) * cruise));
    b->Straight(length, cruise, env);
    if (b->estimated_s() >= end_s) break;
    if (urban) {
      // Intersection: maybe a light, then maybe a turn.
      if (b->rng()->Bernoulli(e.traffic_light_probability) &&
          b->rng()->Bernoulli(o.red_light_probability)) {
        b->Stop(b->Draw(o.red_wait_min_s, o.red_wait_max_s));
      }
      if (b->rng()->Bernoulli(e.curve_probability)) {
        const int sign = b->TurnSign(e.home_radius_m);
        b->RandomCurve(sign, e, cruise, env);
      }
      continue;
    }
    if (b->rng()->Bernoulli(e.roundabout_probability)) {
      // Dutch roundabout (counter-clockwise): right deflection in, around to
      // the left, right deflection out. Net heading change phi - 80 deg.
      if (b->rng()->Bernoulli(o.roundabout_yield_probability)) {
        b->Stop(b->Draw(1.0, o.roundabout_wait_max_s));
      }
      const int sign = b->TurnSign(e.home_radius_m);
      const bool straight = b->rng()->Bernoulli(0.4);
      const double slow = std::min(cruise, 9.0);
      if (!straight && sign < 0) {
        b->Turn(-1, 14.0, DegToRad(90.0), 5.0, slow, env);
      } else {
        const double phi = straight ? 80.0 : 170.0;
        b->Turn(-1, 25.0, DegToRad(40.0), 5.0, slow, env);
        b->Turn(+1, 14.0, DegToRad(phi), 5.0, slow, env);
        b->Turn(-1, 25.0, DegToRad(40.0), 5.0, slow, env);
      }
      continue;
    }
    if (b->rng()->Bernoulli(e.curve_probability)) {
      const int sign = b->TurnSign(e.home_radius_m);
      b->RandomCurve(sign, e, cruise, env);
    }
  }
}

}  // namespace

StatusOr<Trajectory> GenerateTrajectory(const DriveProfile& profile,
                                        const SimTrajectoryOptions& options,
                                        double origin_x_m, double origin_y_m,
                                        double start_alt_m, double start_time_s,
                                        Rng* rng) {
  std::string error;
  if (!profile.IsValid(&error)) return InvalidArgumentError(error);
  if (!options.IsValid(&error)) return InvalidArgumentError(error);
  const double yaw0 = rng->Uniform(-kPi, kPi);
  Trajectory traj(origin_x_m, origin_y_m, yaw0,
                  profile.legs.front().environment, options.path_step_m);
  PathBuilder b(options, &traj, rng);
  std::vector<std::pair<double, double>> leg_ranges;
  for (size_t k = 0; k < profile.legs.size(); ++k) {
    const DriveLeg& leg = profile.legs[k];
    const double s0 = traj.end_s();
    const bool highway = leg.environment == Environment::kHighway;
    if (k > 0 &&
        highway != (profile.legs[k - 1].environment == Environment::kHighway)) {
      // On- or off-ramp between the highway and the rest of the network
      // (part of the highway for the GNSS model and the statistics).
      const int sign = b.TurnSign(options.For(leg.environment).home_radius_m);
      // One draw per statement: the order of evaluation of function
      // arguments is unspecified (GCC and Clang differ).
      const double radius =
          b.Draw(options.ramp_radius_min_m, options.ramp_radius_max_m);
      const double angle = DegToRad(
          b.Draw(options.ramp_angle_min_deg, options.ramp_angle_max_deg));
      b.Turn(sign, radius, angle, 40.0, options.ramp_speed_mps,
             Environment::kHighway);
    }
    GenerateLeg(leg, options, &b);
    leg_ranges.emplace_back(s0, traj.end_s());
  }
  // Underpasses: stratified along each leg so they never overlap.
  for (size_t k = 0; k < profile.legs.size(); ++k) {
    const int n = profile.legs[k].underpasses;
    if (n <= 0) continue;
    const double a = leg_ranges[k].first, len = leg_ranges[k].second - a;
    const double stratum = len / n;
    for (int j = 0; j < n; ++j) {
      const double u = rng->Uniform();
      double l =
          options.underpass_length_min_m +
          (options.underpass_length_max_m - options.underpass_length_min_m) *
              u * u;
      // At most ~25 s of driving under it at the leg's top speed (slow
      // traffic and red lights can still make the outage longer).
      l = std::min(
          {l, 0.5 * stratum,
           25.0 * options.For(profile.legs[k].environment).cruise_max_mps});
      const double lo = a + j * stratum + 0.25 * stratum;
      const double hi = a + (j + 1) * stratum - 0.25 * stratum - l;
      // Prefer a place without a stop below the structure (a red light
      // there would stretch the outage far beyond the passage time).
      double s0 = lo;
      for (int attempt = 0; attempt < 10; ++attempt) {
        s0 = hi > lo ? rng->Uniform(lo, hi) : lo;
        if (!traj.HasStopBetween(s0, s0 + l)) break;
      }
      traj.AddUnderpass(s0, s0 + l);
    }
  }
  // Terrain: three gentle undulations (the Netherlands are flat).
  std::vector<double> amp, wavelength, phase;
  for (int k = 0; k < 3; ++k) {
    amp.push_back(options.hill_amplitude_m / 3.0 * rng->Uniform(0.5, 1.5));
    wavelength.push_back(rng->Uniform(1500.0, 8000.0));
    phase.push_back(rng->Uniform(0.0, 2.0 * kPi));
  }
  // Start at the given altitude.
  double a0 = 0.0;
  for (int k = 0; k < 3; ++k) a0 += amp[k] * std::sin(phase[k]);
  traj.SetAltitude(start_alt_m - a0, amp, wavelength, phase,
                   options.underpass_depth_m);
  const double start_dwell = rng->Uniform(options.start_standstill_min_s,
                                          options.start_standstill_max_s);
  const double end_dwell =
      rng->Uniform(options.end_standstill_min_s, options.end_standstill_max_s);
  PGLOC_RETURN_IF_ERROR(
      traj.Finalize(options, start_time_s, start_dwell, end_dwell));
  return traj;
}

}  // namespace pgloc
