#include "sim/gnss_ranges.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "common/range.h"
#include "geo/ecef.h"
#include "geo/utm.h"
#include "sim/random.h"

namespace pgloc {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kGmM3ps2 = 3.986004418e14;  // WGS84 GM
constexpr double kDeg = kPi / 180.0;

struct Orbit {
  int system = 1;
  int sat_id = 0;
  double radius_m = 0.0;
  double inclination_rad = 0.0;
  double raan_rad = 0.0;    // right ascension of the ascending node
  double phase0_rad = 0.0;  // argument of latitude at t = 0
  double mean_motion_radps = 0.0;
};

// Walker-like constellation: `planes` planes, `per_plane` slots each, the
// planes' slots staggered by `stagger` of a slot.
void AddConstellation(int system, int planes, int per_plane, double radius_m,
                      double inclination_deg, double raan0_rad,
                      double phase0_rad, std::vector<Orbit>* out) {
  const double n = std::sqrt(kGmM3ps2 / (radius_m * radius_m * radius_m));
  int id = 1;
  for (int p = 0; p < planes; ++p) {
    for (int s = 0; s < per_plane; ++s) {
      Orbit o;
      o.system = system;
      o.sat_id = id++;
      o.radius_m = radius_m;
      o.inclination_rad = inclination_deg * kDeg;
      o.raan_rad = raan0_rad + 2.0 * kPi * p / planes;
      o.phase0_rad = phase0_rad + 2.0 * kPi * s / per_plane +
                     2.0 * kPi * p / (planes * per_plane) * 1.5;
      o.mean_motion_radps = n;
      out->push_back(o);
    }
  }
}

// ECEF position at time t of an orbit, with the Earth's rotation angle
// theta0 at t = 0.
Eigen::Vector3d SatelliteEcef(const Orbit& o, double theta0_rad, double t_s) {
  const double u = o.phase0_rad + o.mean_motion_radps * t_s;
  const double cu = std::cos(u), su = std::sin(u);
  const double co = std::cos(o.raan_rad), so = std::sin(o.raan_rad);
  const double ci = std::cos(o.inclination_rad),
               si = std::sin(o.inclination_rad);
  const Eigen::Vector3d eci(o.radius_m * (co * cu - so * su * ci),
                            o.radius_m * (so * cu + co * su * ci),
                            o.radius_m * (su * si));
  const double th = theta0_rad + kWgs84EarthRotationRadps * t_s;
  const double c = std::cos(th), s = std::sin(th);
  return Eigen::Vector3d(c * eci.x() + s * eci.y(), -s * eci.x() + c * eci.y(),
                         eci.z());
}

// The satellite at transmission time for a receiver at rx at reception
// time t (light-time iteration), in the ECEF frame of transmission time.
Eigen::Vector3d SatelliteAtTransmission(const Orbit& o, double theta0_rad,
                                        double t_s, const Eigen::Vector3d& rx) {
  double tau = 0.07;
  Eigen::Vector3d sat = SatelliteEcef(o, theta0_rad, t_s - tau);
  for (int i = 0; i < 4; ++i) {
    tau = (SagnacCorrectedSatellite(sat, rx) - rx).norm() / kSpeedOfLightMps;
    sat = SatelliteEcef(o, theta0_rad, t_s - tau);
  }
  return sat;
}

// The range model of lib/gnss/spp.h, without the clock.
double ModelRange(const Eigen::Vector3d& sat, const Eigen::Vector3d& rx) {
  return (SagnacCorrectedSatellite(sat, rx) - rx).norm();
}

struct TruePoint {
  double x_m = 0.0, y_m = 0.0, alt_m = 0.0, yaw_rad = 0.0;
  Environment environment = Environment::kUrban;
  bool under_structure = false;
  double speed_mps = 0.0;
};

// The true state at t, linear between CAN samples (25 Hz: the chord of a
// 10 m curve over 0.04 s is 1e-4 m off the arc).
TruePoint TrueAt(const std::vector<TrueState>& s, double t_s) {
  TruePoint p;
  if (s.empty()) return p;
  auto it =
      std::lower_bound(s.begin(), s.end(), t_s,
                       [](const TrueState& a, double t) { return a.t_s < t; });
  if (it == s.begin() || it == s.end()) {
    const TrueState& e = it == s.end() ? s.back() : s.front();
    p = {e.x_m,      e.y_m,         e.alt_m,
         e.yaw_rad,  e.environment, e.under_structure,
         e.speed_mps};
    return p;
  }
  const TrueState& b = *it;
  const TrueState& a = *(it - 1);
  const double f = b.t_s > a.t_s ? (t_s - a.t_s) / (b.t_s - a.t_s) : 0.0;
  p.x_m = a.x_m + f * (b.x_m - a.x_m);
  p.y_m = a.y_m + f * (b.y_m - a.y_m);
  p.alt_m = a.alt_m + f * (b.alt_m - a.alt_m);
  p.yaw_rad = a.yaw_rad;
  p.environment = a.environment;
  p.under_structure = a.under_structure || b.under_structure;
  p.speed_mps = a.speed_mps;
  return p;
}

struct SkyDir {
  double az_rad = 0.0;  // from north, clockwise
  double el_rad = 0.0;
};

SkyDir Direction(const Eigen::Matrix3d& enu_R_ecef, const Eigen::Vector3d& rx,
                 const Eigen::Vector3d& sat) {
  const Eigen::Vector3d enu = enu_R_ecef * (sat - rx);
  SkyDir d;
  d.az_rad = std::atan2(enu.x(), enu.y());
  d.el_rad = std::atan2(enu.z(), std::hypot(enu.x(), enu.y()));
  return d;
}

}  // namespace

bool SimRangeOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "sim ranges: " + m;
    return false;
  };
  struct Check {
    const char* name;
    double value;
    ValueRange range;
  };
  const Check checks[] = {
      {"elevation_mask_deg", elevation_mask_deg, {0.0, 60.0, "deg"}},
      {"clock_initial_max_m", clock_initial_max_m, {0.0, 3e5, "m"}},
      {"clock_drift_sigma_mps", clock_drift_sigma_mps, {0.0, 1e3, "m/s"}},
      {"clock_drift_walk_mps_per_sqrts",
       clock_drift_walk_mps_per_sqrts,
       {0.0, 10.0, "m/s/sqrt(s)"}},
      {"glonass_isb_max_m", glonass_isb_max_m, {0.0, 1e3, "m"}},
      {"cn0_zenith_dbhz", cn0_zenith_dbhz, {10.0, 60.0, "dB-Hz"}},
      {"cn0_horizon_dbhz", cn0_horizon_dbhz, {10.0, 60.0, "dB-Hz"}},
      {"cn0_noise_db", cn0_noise_db, {0.0, 10.0, "dB"}},
      {"nlos_attenuation_db", nlos_attenuation_db, {0.0, 30.0, "dB"}},
      {"sigma_cn0_m2hz", sigma_cn0_m2hz, {1e-9, 1e6, "m^2 Hz"}},
      {"glonass_sigma_factor", glonass_sigma_factor, {1.0, 10.0, ""}},
      {"multipath_sigma_m", multipath_sigma_m, {0.0, 20.0, "m"}},
      {"multipath_tau_s", multipath_tau_s, {1e-3, 3600.0, "s"}},
      {"canyon_building_height_m", canyon_building_height_m, {0.0, 300.0, "m"}},
      {"canyon_street_width_m", canyon_street_width_m, {1e-3, 200.0, "m"}},
      {"urban_building_height_m", urban_building_height_m, {0.0, 300.0, "m"}},
      {"urban_street_width_m", urban_street_width_m, {1e-3, 200.0, "m"}},
      {"episode_gap_min_s", episode_gap_min_s, {0.0, 3600.0, "s"}},
      {"episode_gap_max_s", episode_gap_max_s, {0.0, 3600.0, "s"}},
      {"episode_min_s", episode_min_s, {1e-3, 600.0, "s"}},
      {"episode_max_s", episode_max_s, {1e-3, 600.0, "s"}},
      {"group_min", static_cast<double>(group_min), {1.0, 10.0, ""}},
      {"group_max", static_cast<double>(group_max), {1.0, 10.0, ""}},
      {"bias_min_m", bias_min_m, {1e-3, 500.0, "m"}},
      {"bias_max_m", bias_max_m, {1e-3, 500.0, "m"}},
      {"reflector_distance_min_m",
       reflector_distance_min_m,
       {1e-3, 500.0, "m"}},
      {"reflector_distance_max_m",
       reflector_distance_max_m,
       {1e-3, 500.0, "m"}},
  };
  for (const Check& c : checks) {
    if (!CheckRange(std::string("sim ranges ") + c.name, c.value, c.range,
                    error)) {
      return false;
    }
  }
  if (!gps && !glonass) return fail("at least one of gps, glonass");
  if (cn0_horizon_dbhz > cn0_zenith_dbhz)
    return fail("cn0_horizon_dbhz must be <= cn0_zenith_dbhz");
  if (episode_gap_max_s < episode_gap_min_s)
    return fail("episode_gap_max_s must be >= episode_gap_min_s");
  if (episode_max_s < episode_min_s)
    return fail("episode_max_s must be >= episode_min_s");
  if (group_max < group_min) return fail("group_max must be >= group_min");
  if (bias_max_m < bias_min_m) return fail("bias_max_m must be >= bias_min_m");
  if (reflector_distance_max_m < reflector_distance_min_m)
    return fail("reflector_distance_max_m must be >= reflector_distance_min_m");
  return true;
}

Status AddSimulatedPseudoranges(const SimRangeOptions& o, uint64_t seed,
                                SimulatedDrive* sim, SimRangeReport* report) {
  std::string error;
  if (!o.IsValid(&error)) return InvalidArgumentError(error);
  SimRangeReport local;
  SimRangeReport& rep = report ? *report : local;
  rep = SimRangeReport();
  Drive& drive = sim->drive;
  // Independent streams: the sky, the clock, the noise, the episodes.
  Rng sky_rng(DeriveSeed(seed, 1));
  Rng clock_rng(DeriveSeed(seed, 2));
  Rng noise_rng(DeriveSeed(seed, 3));
  Rng episode_rng(DeriveSeed(seed, 4));

  const double theta0 = sky_rng.Uniform(0.0, 2.0 * kPi);
  std::vector<Orbit> orbits;
  if (o.gps) {
    AddConstellation(1, 6, 4, 26559.7e3, 55.0, sky_rng.Uniform(0.0, 2 * kPi),
                     sky_rng.Uniform(0.0, 2 * kPi), &orbits);
  }
  if (o.glonass) {
    AddConstellation(4, 3, 8, 25508.0e3, 64.8, sky_rng.Uniform(0.0, 2 * kPi),
                     sky_rng.Uniform(0.0, 2 * kPi), &orbits);
  }

  double gps_clock =
      clock_rng.Uniform(-o.clock_initial_max_m, o.clock_initial_max_m);
  double drift = clock_rng.Gaussian(o.clock_drift_sigma_mps);
  const double isb =
      clock_rng.Uniform(-o.glonass_isb_max_m, o.glonass_isb_max_m);
  std::map<int, double> multipath;  // per orbit index, m

  const UtmProjector projector(sim->zone);
  std::vector<PseudorangeEpoch> epochs;
  double last_t = drive.truth.empty() ? 0.0 : drive.truth.front().t_s;
  bool have_last = false;
  double next_episode_s = -1.0;  // set at the first moving epoch
  int active = -1;               // episode index
  for (const TruthSample& ts : drive.truth) {
    const double t = ts.t_s;
    const double dt = have_last ? t - last_t : 0.0;
    have_last = true;
    last_t = t;
    // Clock: bias integrates the drift, the drift walks.
    gps_clock += drift * dt;
    drift += clock_rng.Gaussian(o.clock_drift_walk_mps_per_sqrts *
                                std::sqrt(std::max(dt, 0.0)));
    const double phi_mp = dt > 0 ? std::exp(-dt / o.multipath_tau_s) : 0.0;

    const TruePoint p = TrueAt(sim->can_truth, t);
    if (p.under_structure) continue;
    double lat = 0, lon = 0;
    if (!projector.Reverse(Eigen::Vector2d(p.x_m, p.y_m), &lat, &lon)) {
      return DataError("sim ranges: true position outside the UTM zone");
    }
    const Eigen::Vector3d rx = GeodeticToEcef(lat, lon, p.alt_m);
    const Eigen::Matrix3d enu_R_ecef = EnuFromEcefRotation(lat, lon);
    const bool canyon = p.environment == Environment::kUrbanCanyon;
    const bool urban = p.environment == Environment::kUrban;
    const double H = canyon  ? o.canyon_building_height_m
                     : urban ? o.urban_building_height_m
                             : 0.0;
    const double W = canyon  ? o.canyon_street_width_m
                     : urban ? o.urban_street_width_m
                             : 1.0;
    // Street axis azimuth (from north, clockwise); yaw is from east, CCW.
    const double street_az = 0.5 * kPi - p.yaw_rad;

    // Episodes: scheduled on urban and canyon legs once the car moves.
    if (next_episode_s < 0 && p.speed_mps > 0) {
      next_episode_s =
          t + episode_rng.Uniform(o.episode_gap_min_s, o.episode_gap_max_s);
    }
    if (active >= 0 && t > rep.episodes[active].end_s) {
      next_episode_s =
          rep.episodes[active].end_s +
          episode_rng.Uniform(o.episode_gap_min_s, o.episode_gap_max_s);
      active = -1;
    }

    struct Candidate {
      size_t orbit;
      Eigen::Vector3d sat;
      SkyDir dir;
      bool los;
    };
    std::vector<Candidate> sky;
    for (size_t i = 0; i < orbits.size(); ++i) {
      const Eigen::Vector3d sat =
          SatelliteAtTransmission(orbits[i], theta0, t, rx);
      const SkyDir d = Direction(enu_R_ecef, rx, sat);
      if (d.el_rad < o.elevation_mask_deg * kDeg) {
        multipath.erase(static_cast<int>(i));
        continue;
      }
      const double across = std::abs(std::sin(d.az_rad - street_az));
      const double mask = H > 0 ? std::atan2(2.0 * H * across, W) : 0.0;
      sky.push_back({i, sat, d, d.el_rad > mask});
    }

    if (active < 0 && next_episode_s >= 0 && t >= next_episode_s &&
        (canyon || urban)) {
      // A facade on one side of the street; the satellites on the other
      // side reach the receiver by reflection off it.
      SimReflectionEpisode ep;
      ep.start_s = t;
      ep.end_s = t + episode_rng.Uniform(o.episode_min_s, o.episode_max_s);
      ep.reflector_distance_m = episode_rng.Uniform(o.reflector_distance_min_m,
                                                    o.reflector_distance_max_m);
      const double side = episode_rng.Bernoulli(0.5) ? 1.0 : -1.0;
      const double normal_az = street_az + side * 0.5 * kPi;
      ep.image_offset_en_m =
          2.0 * ep.reflector_distance_m *
          Eigen::Vector2d(std::sin(normal_az), std::cos(normal_az));
      const int want =
          o.group_min +
          static_cast<int>(episode_rng.Below(o.group_max - o.group_min + 1));
      // Members: on the far side (bias 2 D cos(el) |cos(az - normal)|
      // within the bounds), the blocked ones first, then the largest bias.
      struct Pick {
        size_t orbit;
        bool los;
        double bias;
      };
      std::vector<Pick> picks;
      for (const Candidate& c : sky) {
        const double proj =
            std::cos(c.dir.el_rad) * std::cos(c.dir.az_rad - normal_az);
        if (proj >= 0) continue;  // same side as the facade: no reflection
        const double bias = 2.0 * ep.reflector_distance_m * -proj;
        if (bias < o.bias_min_m || bias > o.bias_max_m) continue;
        picks.push_back({c.orbit, c.los, bias});
      }
      std::sort(picks.begin(), picks.end(), [](const Pick& a, const Pick& b) {
        if (a.los != b.los) return !a.los;
        if (a.bias != b.bias) return a.bias > b.bias;
        return a.orbit < b.orbit;
      });
      if (static_cast<int>(picks.size()) >= o.group_min) {
        for (int k = 0; k < want && k < static_cast<int>(picks.size()); ++k) {
          const Orbit& orb = orbits[picks[k].orbit];
          ep.satellites.push_back({orb.system, orb.sat_id});
        }
        rep.episodes.push_back(ep);
        active = static_cast<int>(rep.episodes.size()) - 1;
      } else {
        // Too few satellites on the far side now: try again in a second.
        next_episode_s = t + 1.0;
      }
    }

    PseudorangeEpoch epoch;
    epoch.t_s = t;
    std::vector<SimRangeTruth> truth;
    const Eigen::Vector3d image =
        active >= 0
            ? Eigen::Vector3d(
                  rx + enu_R_ecef.transpose() *
                           Eigen::Vector3d(
                               rep.episodes[active].image_offset_en_m.x(),
                               rep.episodes[active].image_offset_en_m.y(), 0))
            : rx;
    for (const Candidate& c : sky) {
      const Orbit& orb = orbits[c.orbit];
      bool member = false;
      if (active >= 0) {
        for (const SatelliteId& s : rep.episodes[active].satellites) {
          member = member || (s.system == orb.system && s.sat_id == orb.sat_id);
        }
      }
      if (!c.los && !member) {
        ++rep.blocked;
        multipath.erase(static_cast<int>(c.orbit));
        continue;
      }
      SimRangeTruth tr;
      tr.receiver_ecef_m = rx;
      tr.geometric_m = ModelRange(c.sat, rx);
      tr.clock_m = orb.system == 4 ? gps_clock + isb : gps_clock;
      if (member) {
        // The range to the mirror image: the group agrees with itself.
        tr.nlos_bias_m = ModelRange(c.sat, image) - tr.geometric_m;
        tr.episode = active;
        ++rep.reflected;
        auto& e = rep.episodes[active];
        e.max_bias_m = std::max(e.max_bias_m, tr.nlos_bias_m);
      }
      const double sin_el = std::sin(c.dir.el_rad);
      double cn0 = o.cn0_horizon_dbhz +
                   (o.cn0_zenith_dbhz - o.cn0_horizon_dbhz) * sin_el +
                   noise_rng.Gaussian(o.cn0_noise_db);
      if (member) cn0 -= o.nlos_attenuation_db;
      const double f = orb.system == 4 ? o.glonass_sigma_factor : 1.0;
      const double sigma =
          f * std::sqrt(o.sigma_cn0_m2hz * std::pow(10.0, -cn0 / 10.0));
      const int key = static_cast<int>(c.orbit);
      auto mp = multipath.find(key);
      double m;
      if (mp == multipath.end()) {
        m = noise_rng.Gaussian(o.multipath_sigma_m);
      } else {
        m = phi_mp * mp->second +
            noise_rng.Gaussian(o.multipath_sigma_m *
                               std::sqrt(1.0 - phi_mp * phi_mp));
      }
      multipath[key] = m;
      tr.noise_m = noise_rng.Gaussian(sigma) + m;

      Pseudorange pr;
      pr.range_m = tr.geometric_m + tr.clock_m + tr.nlos_bias_m + tr.noise_m;
      pr.variance_m2 = sigma * sigma;
      for (int a = 0; a < 3; ++a) pr.sat_ecef_m[a] = c.sat[a];
      pr.sat_id = orb.sat_id;
      pr.system = orb.system;
      pr.elevation_deg = c.dir.el_rad / kDeg;
      pr.cn0_dbhz = cn0;
      epoch.ranges.push_back(pr);
      truth.push_back(tr);
    }
    if (epoch.ranges.empty()) continue;
    epochs.push_back(std::move(epoch));
    rep.truth.push_back(std::move(truth));
  }

  // The fixes: pgloc's own SPP, as LoadDrive computes them for smartLoc.
  drive.pseudoranges = std::move(epochs);
  drive.gnss = ComputeFixes(drive.pseudoranges, SppOptions(), nullptr);
  sim->gnss_truth.clear();
  sim->multipath_epochs = 0;
  for (const GnssFix& fix : drive.gnss) {
    SimGnssFixTruth g;
    const TruePoint p = TrueAt(sim->can_truth, fix.t_s);
    g.environment = p.environment;
    Eigen::Vector2d utm;
    if (projector.Forward(fix.lat_deg, fix.lon_deg, &utm)) {
      g.error_east_m = utm.x() - p.x_m;
      g.error_north_m = utm.y() - p.y_m;
    }
    for (const auto& e : rep.episodes) {
      g.multipath = g.multipath || (fix.t_s >= e.start_s && fix.t_s <= e.end_s);
    }
    sim->multipath_epochs += g.multipath ? 1 : 0;
    sim->gnss_truth.push_back(g);
  }
  sim->gnss_epochs = static_cast<int>(drive.truth.size());
  sim->gnss_outage_epochs =
      sim->gnss_epochs - static_cast<int>(drive.gnss.size());
  drive.notes.push_back(
      "simulated pseudoranges: " + std::to_string(drive.pseudoranges.size()) +
      " epochs, " + std::to_string(rep.episodes.size()) +
      " reflected-group episodes; fixes from pgloc's SPP");
  return Status::Ok();
}

DriveProfile CanyonDriveProfile() {
  DriveProfile p;
  p.name = "canyon-01";
  p.environment = "Urban canyon, Urban";
  p.legs = {{Environment::kUrbanCanyon, 120.0, 0},
            {Environment::kUrban, 60.0, 0},
            {Environment::kUrbanCanyon, 60.0, 0}};
  p.start_lat_deg = 52.51;
  p.start_lon_deg = 13.38;
  p.start_alt_m = 80.0;
  return p;
}

StatusOr<SimulatedDrive> SimulateCanyonDrive(const DriveProfile& profile,
                                             const SimOptions& options,
                                             const SimRangeOptions& ranges,
                                             uint64_t seed,
                                             SimRangeReport* report) {
  auto sim = SimulateDriveWithTruth(profile, options, DeriveSeed(seed, 1));
  if (!sim.ok()) return sim.status();
  Status s =
      AddSimulatedPseudoranges(ranges, DeriveSeed(seed, 2), &*sim, report);
  if (!s.ok()) return s;
  return sim;
}

}  // namespace pgloc
