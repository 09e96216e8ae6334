// The small simulated drive the tight-coupling tests solve
// (tests/solve/tight_coupling_test.cc, tight_trusted_marginalization_test.cc):
// a car driving east at 10 m/s, one epoch a second, its pose graph (model G1,
// odometry exactly 10 m east a second with sigma 0.05 m and 0.001 rad, the
// initial guess 4 m east, 3 m south and 0.02 rad off the truth) and one
// pseudorange epoch a second, the ranges from the true position to
// satellites of a fixed sky plus the receiver clock, Gaussian noise and a
// bias per satellite. Each test file sets what its drive differs in
// (TightScenarioOptions); the defaults are tight_coupling_test's drive.
// And what else both files use: the online run, its tracking check and the
// check that an option out of its range is rejected by name.
#ifndef PGLOC_TESTS_SOLVE_TIGHT_SCENARIO_H_
#define PGLOC_TESTS_SOLVE_TIGHT_SCENARIO_H_

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "common/angles.h"
#include "geo/ecef.h"
#include "geo/utm.h"
#include "graph/pose_graph.h"
#include "solve/tight_coupling.h"

namespace pgloc {
namespace testing_util {

inline constexpr int kGps = 1, kGlonass = 4;

// The fixed sky: satellite i's azimuth and elevation [deg], i in [0, 9).
inline constexpr int kSkySatellites = 9;
inline constexpr double kSkyAzimuthDeg[kSkySatellites] = {
    10, 60, 110, 170, 220, 280, 330, 40, 200};
inline constexpr double kSkyElevationDeg[kSkySatellites] = {70, 35, 50, 25, 45,
                                                            30, 60, 20, 75};
// How far the satellites are [m] (a GNSS orbit's order).
inline constexpr double kSatelliteDistanceM = 2.2e7;

// The unit vector [-] (east, north, up) towards satellite i of the sky.
inline Eigen::Vector3d SkyDirectionEnu(int i) {
  const double az = DegToRad(kSkyAzimuthDeg[i]);
  const double el = DegToRad(kSkyElevationDeg[i]);
  return Eigen::Vector3d(std::cos(el) * std::sin(az),
                         std::cos(el) * std::cos(az), std::sin(el));
}

// What a drive differs in. Valid: epochs >= 1, satellites in [1, 9],
// noise_m >= 0, sat_bias_m empty or `satellites` long (checked by
// MakeTightScenario).
struct TightScenarioOptions {
  int epochs = 30;  // [-] 1 Hz epochs (t = 0, 1, ... s)
  // true: the local frame is the UTM zone of 52.51 N, 13.38 E, the drive
  // starts there and ECEF is WGS84 (ecef_J_local by central differences);
  // false: a flat frame, ECEF = local (ecef_J_local = I), the drive starts
  // at flat_start_m.
  bool geodetic = true;
  Eigen::Vector2d flat_start_m{500.0, 200.0};  // [m] (east, north)
  double height_m = 60.0;                      // [m] the true height
  double height_guess_offset_m = 8.0;          // [m] each epoch's guess - truth
  int satellites = 9;                          // [-] the first ones of the sky
  int first_glonass = 6;     // [-] satellites from it on are GLONASS (none if
                             // >= satellites), the others GPS
  double clock_m = 30000.0;  // [m] GPS receiver clock at t = 0
  double clock_drift_mps = -50.0;  // [m/s] its constant drift
  double isb_m = 7.0;              // [m] GLONASS clock - GPS clock
  double range_sigma_m = 0.5;      // [m] each range's stated sigma
  double noise_m = 0.3;            // [m] the range noise's sigma, >= 0
  unsigned seed = 11;              // [-] std::mt19937's
  // [m] added to satellite i's every range after the noise (a reflection,
  // a hardware bias); empty: none.
  std::vector<double> sat_bias_m;
};

struct TightScenario {
  UtmProjector utm{StandardZone(52.51, 13.38)};  // the geodetic drive's frame
  std::vector<Eigen::Vector3d> truth_local;      // [m] (east, north, height)
  PoseGraph graph;
  PseudorangeInputs inputs;
  std::vector<double> gps_clock_m;  // [m] the true GPS clock per epoch
  double isb_m = 7.0;               // [m] the options' isb_m
};

// The point (east, north, height) [m] of `utm`'s zone in ECEF [m].
inline Eigen::Vector3d LocalToEcef(const UtmProjector& utm,
                                   const Eigen::Vector3d& local_m) {
  double lat, lon;
  utm.Reverse(local_m.head<2>(), &lat, &lon);
  return GeodeticToEcef(lat, lon, local_m.z());
}

inline TightScenario MakeTightScenario(const TightScenarioOptions& o) {
  EXPECT_GE(o.epochs, 1);
  EXPECT_TRUE(o.satellites >= 1 && o.satellites <= kSkySatellites)
      << o.satellites;
  EXPECT_GE(o.noise_m, 0.0);
  EXPECT_TRUE(o.sat_bias_m.empty() ||
              static_cast<int>(o.sat_bias_m.size()) == o.satellites)
      << o.sat_bias_m.size();
  TightScenario s;
  s.isb_m = o.isb_m;
  Eigen::Vector2d start = o.flat_start_m;
  if (o.geodetic) {
    EXPECT_TRUE(s.utm.Forward(52.51, 13.38, &start));
  }
  GraphInputs in;
  for (int k = 0; k < o.epochs; ++k) {
    const Eigen::Vector3d truth(start.x() + 10.0 * k, start.y(), o.height_m);
    s.truth_local.push_back(truth);
    in.vehicle_t_s.push_back(k);
    in.vehicle_distance_m.push_back(10.0 * k);
    in.vehicle_initial.push_back(Pose2(truth.x() + 4.0, truth.y() - 3.0, 0.02));
    if (k > 0) {
      Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
      info(0, 0) = info(1, 1) = 1.0 / (0.05 * 0.05);
      info(2, 2) = 1.0 / (0.001 * 0.001);
      in.odometry.push_back(
          {k - 1, k, Pose2(10.0, 0.0, 0.0), info, 1.0, false});
    }
  }
  GraphOptions go;
  go.model = GraphModel::kG1;
  go.estimate_yaw_rate_bias = false;
  s.graph = BuildPoseGraph(in, go);

  std::mt19937 rng(o.seed);
  std::normal_distribution<double> noise(0.0, o.noise_m);
  for (int k = 0; k < o.epochs; ++k) {
    PseudorangeEpochInputs ep;
    ep.t_s = k;
    ep.vehicle = k;
    const Pose2& guess = in.vehicle_initial[k];
    ep.height_guess_m = o.height_m + o.height_guess_offset_m;
    ep.ref_local_m = Eigen::Vector3d(guess.x_m, guess.y_m, ep.height_guess_m);
    // The receiver in ECEF and the rotation of ENU directions into ECEF
    // (none in the flat frame).
    Eigen::Vector3d rx = s.truth_local[k];
    Eigen::Matrix3d ecef_R_enu = Eigen::Matrix3d::Identity();
    if (o.geodetic) {
      ep.ref_ecef_m = LocalToEcef(s.utm, ep.ref_local_m);
      for (int c = 0; c < 3; ++c) {
        Eigen::Vector3d lo = ep.ref_local_m, hi = ep.ref_local_m;
        lo(c) -= 1.0;
        hi(c) += 1.0;
        ep.ecef_J_local.col(c) =
            0.5 * (LocalToEcef(s.utm, hi) - LocalToEcef(s.utm, lo));
      }
      rx = LocalToEcef(s.utm, s.truth_local[k]);
      double lat, lon;
      s.utm.Reverse(s.truth_local[k].head<2>(), &lat, &lon);
      ecef_R_enu = EnuFromEcefRotation(lat, lon).transpose();
    } else {
      ep.ref_ecef_m = ep.ref_local_m;
      ep.ecef_J_local = Eigen::Matrix3d::Identity();
    }
    const double gps_clock = o.clock_m + o.clock_drift_mps * k;
    s.gps_clock_m.push_back(gps_clock);
    for (int i = 0; i < o.satellites; ++i) {
      const Eigen::Vector3d enu = SkyDirectionEnu(i);
      PseudorangeMeasurement m;
      // Written as the two drives were, so that their ranges stay the same
      // to the bit (a product nested in the scalar product may be evaluated
      // in another order).
      if (o.geodetic) {
        m.sat_ecef_m = rx + kSatelliteDistanceM * (ecef_R_enu * enu);
      } else {
        m.sat_ecef_m = rx + kSatelliteDistanceM * enu;
      }
      m.system = i < o.first_glonass ? kGps : kGlonass;
      m.sat_id = i;
      m.sigma_m = o.range_sigma_m;
      const double clock = gps_clock + (m.system == kGlonass ? o.isb_m : 0.0);
      m.range_m = (m.sat_ecef_m - rx).norm() + clock + noise(rng) +
                  (o.sat_bias_m.empty() ? 0.0 : o.sat_bias_m[i]);
      ep.ranges.push_back(m);
    }
    s.inputs.epochs.push_back(ep);
  }
  return s;
}

// The online tests' run (RunTightOnline from the first vehicle): from 5 m
// east and 5 m north of the first true position, `start_yaw_rad` [rad] off.
inline HoppingResult RunOnline(const TightScenario& s, const TightOptions& o,
                               TightReport* report,
                               double start_yaw_rad = 0.05) {
  const Pose2 start(s.truth_local[0].x() + 5.0, s.truth_local[0].y() + 5.0,
                    start_yaw_rad);
  return RunTightOnline(s.graph, s.inputs, 0, start, o, report);
}

// Every online pose from `first_epoch` on is within 0.5 m (horizontal) of
// the truth (the first epochs still pull in from the start's 7 m offset).
inline void ExpectOnlineTracks(const TightScenario& s, const HoppingResult& h,
                               int first_epoch) {
  for (size_t k = first_epoch; k < s.truth_local.size(); ++k) {
    const double dx = h.online[k].x_m - s.truth_local[k].x();
    const double dy = h.online[k].y_m - s.truth_local[k].y();
    EXPECT_LT(std::hypot(dx, dy), 0.5)
        << "epoch " << k << " dx " << dx << " dy " << dy << " yaw "
        << h.online[k].yaw_rad;
  }
}

// `o` is rejected, and IsValid's message names `field` (the option the
// test set out of its range).
inline void ExpectInvalid(const TightOptions& o, const std::string& field) {
  std::string why;
  EXPECT_FALSE(o.IsValid(&why)) << field;
  EXPECT_NE(why.find(field), std::string::npos) << why;
}

}  // namespace testing_util
}  // namespace pgloc

#endif  // PGLOC_TESTS_SOLVE_TIGHT_SCENARIO_H_
