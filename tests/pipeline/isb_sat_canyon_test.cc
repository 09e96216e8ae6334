// Issue 18, eighth attempt: why `--pr_clock_model isb_sat` (a constant
// bias per GLONASS satellite, each with the 50 m prior) breaks the gate's
// simulated canyon-01 offline (RMSE 1.00 -> 33.3 m, a constant offset).
// The simulator plants one GLONASS - GPS bias (-28.97 m there), and each
// satellite's direction u_s changes little over the 4 min drive, so an
// offset d of the whole solution (east, north, up) and of the receiver
// clock (a) is absorbed by b_s = b + a + u_s . d: the GLONASS ranges stop
// fixing the absolute position, which is left to the 3-4 GPS ranges of the
// canyon. Checked on the satellites that are mostly line-of-sight (the
// others' biases also take up their reflections): their estimated biases
// follow b + a + u_s . d(t), with d the solution's own horizontal error at
// each epoch and a fitted vertical offset close to its height error.
// The figures are the g++ build's, as the gate's: the 33 m offset is one
// basin of the global solve, and under clang's last-bit differences the
// same solve finds the other one (RMSE 1.4 m), so scripts/test leaves this
// test out of the sanitized clang run.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <map>
#include <string>

#include "pipeline/pipeline.h"
#include "sim/gnss_ranges.h"
#include "sim/simulator.h"

namespace pgloc {
namespace {

constexpr int kGps = 1, kGlonass = 4;

// ECEF -> (east, north, up) at ECEF position x (geocentric latitude: the
// directions are good to 0.2 deg, plenty here).
Eigen::Matrix3d EnuRotation(const Eigen::Vector3d& x) {
  const double lon = std::atan2(x.y(), x.x());
  const double lat = std::atan2(x.z(), std::hypot(x.x(), x.y()));
  Eigen::Matrix3d r;
  r << -std::sin(lon), std::cos(lon), 0.0, -std::sin(lat) * std::cos(lon),
      -std::sin(lat) * std::sin(lon), std::cos(lat),
      std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon),
      std::sin(lat);
  return r;
}

// WGS84 ellipsoidal height of ECEF x (Bowring) [m].
double EllipsoidalHeight(const Eigen::Vector3d& x) {
  const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2.0 - f);
  const double b = a * (1.0 - f), ep2 = (a * a - b * b) / (b * b);
  const double p = std::hypot(x.x(), x.y());
  const double th = std::atan2(x.z() * a, p * b);
  const double lat = std::atan2(x.z() + ep2 * b * std::pow(std::sin(th), 3),
                                p - e2 * a * std::pow(std::cos(th), 3));
  const double n = a / std::sqrt(1.0 - e2 * std::sin(lat) * std::sin(lat));
  return p / std::cos(lat) - n;
}

TEST(IsbSatCanyonTest, PerSatelliteBiasesAbsorbTheSolutionsOffset) {
  DriveProfile profile = CanyonDriveProfile();
  profile.name = "canyon-01";
  SimRangeReport truth;
  // The gate's seeds (ComputeRegressSuites): suite seed 1, drive 100.
  auto sim = SimulateCanyonDrive(profile, SimOptions(), SimRangeOptions(),
                                 SuiteDriveSeed(1, 100), &truth);
  ASSERT_TRUE(sim.ok()) << sim.status().message();
  const Drive& d = sim->drive;
  RunOptions o;
  o.gnss_input = GnssInput::kPseudorange;
  o.mode = BackEnd::kGlobal;
  o.tight.clock_model = ClockModel::kIsbPerSatellite;
  auto r = RunDrive(d, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  // The offset: 32 m north, and the height 32 m up (Acc 32.2 m).
  EXPECT_GT(r->fused.metrics.rmse_m, 25.0);
  EXPECT_GT(r->fused.metrics.acc_m, 0.9 * r->fused.metrics.rmse_m);
  std::map<double, Eigen::Vector2d> error_at;  // horizontal, by time
  for (size_t i = 0; i < r->fused.t_s.size(); ++i)
    error_at[r->fused.t_s[i]] = r->fused.errors_m[i];

  // Per GLONASS satellite over its epochs: mean u_s . d_h(t), the share
  // of its ranges reflected and its mean direction's up component; the
  // true GLONASS - GPS bias; the solution's mean height error.
  struct Satellite {
    double ud_sum = 0.0, up_sum = 0.0;
    int n = 0, scored = 0, reflected = 0;
  };
  std::map<int, Satellite> sats;
  double isb_sum = 0.0, height_error_sum = 0.0;
  int isb_n = 0, height_n = 0;
  ASSERT_EQ(r->tight.states.size() + 1, d.pseudoranges.size());
  for (size_t k = 0; k < d.pseudoranges.size(); ++k) {
    const PseudorangeEpoch& ep = d.pseudoranges[k];
    const auto it = error_at.lower_bound(ep.t_s - 0.5);
    const bool scored =
        it != error_at.end() && std::abs(it->first - ep.t_s) < 0.5;
    double gps_clock = NAN, glonass_clock = NAN;
    for (size_t j = 0; j < ep.ranges.size(); ++j) {
      const Pseudorange& p = ep.ranges[j];
      const SimRangeTruth& t = truth.truth[k][j];
      if (p.system == kGps) gps_clock = t.clock_m;
      if (p.system != kGlonass) continue;
      glonass_clock = t.clock_m;
      const Eigen::Vector3d u =
          EnuRotation(t.receiver_ecef_m) *
          (Eigen::Vector3d(p.sat_ecef_m[0], p.sat_ecef_m[1], p.sat_ecef_m[2]) -
           t.receiver_ecef_m)
              .normalized();
      Satellite& s = sats[p.sat_id];
      ++s.n;
      s.up_sum += u.z();
      s.reflected += t.nlos_bias_m != 0.0;
      if (!scored) continue;
      ++s.scored;
      s.ud_sum += u.x() * it->second.x() + u.y() * it->second.y();
    }
    if (std::isfinite(gps_clock) && std::isfinite(glonass_clock)) {
      isb_sum += glonass_clock - gps_clock;
      ++isb_n;
    }
    // The back end's epochs are the drive's from the second on.
    if (k >= 1 && !ep.ranges.empty()) {
      height_error_sum += r->tight.states[k - 1].height_m -
                          EllipsoidalHeight(truth.truth[k][0].receiver_ecef_m);
      ++height_n;
    }
  }
  ASSERT_GT(isb_n, 100);
  const double b_true = isb_sum / isb_n;
  EXPECT_NEAR(b_true, -28.97, 0.05);
  const double height_error_m = height_error_sum / height_n;
  EXPECT_GT(height_error_m, 25.0);  // 31.7 m

  // Fit b_s - b_true - mean u_s . d_h = a + up_s dU over the satellites
  // with under 20 % of their ranges reflected.
  std::vector<double> y, raw, up;
  for (const auto& [key, b] : r->tight.isb_m) {
    if (key < 10000 * kGlonass) continue;
    const Satellite& s = sats[key - 10000 * kGlonass];
    if (s.n == 0 || s.reflected >= 0.2 * s.n || s.scored == 0) continue;
    raw.push_back(b - b_true);
    y.push_back(b - b_true - s.ud_sum / s.scored);
    up.push_back(s.up_sum / s.n);
  }
  const int n = static_cast<int>(y.size());
  ASSERT_GE(n, 4);  // 5 of the 7 satellites
  Eigen::MatrixXd a(n, 2);
  Eigen::VectorXd yv(n), rawv(n);
  for (int i = 0; i < n; ++i) {
    a.row(i) << 1.0, up[i];
    yv[i] = y[i];
    rawv[i] = raw[i];
  }
  const Eigen::Vector2d x = a.colPivHouseholderQr().solve(yv);
  const double spread = (rawv.array() - rawv.mean()).square().sum();
  const double left = (yv - a * x).squaredNorm();
  // Their biases spread by 14.6 m (sd) around the truth; the offset
  // explains 99 % of it (1.4 m left), the fitted vertical offset (34.6 m)
  // within 3 m of the height error, the clock's share a = -30.2 m.
  EXPECT_GT(std::sqrt(spread / n), 10.0);
  EXPECT_GT(1.0 - left / spread, 0.95);
  EXPECT_LT(std::sqrt(left / n), 2.5);
  EXPECT_NEAR(x[1], height_error_m, 5.0);

  // With one bias for the system the offset has nowhere to go.
  o.tight.clock_model = ClockModel::kIsb;
  auto one = RunDrive(d, o);
  ASSERT_TRUE(one.ok()) << one.status().message();
  EXPECT_LT(one->fused.metrics.rmse_m, 1.5);  // 1.00 m
}

}  // namespace
}  // namespace pgloc
