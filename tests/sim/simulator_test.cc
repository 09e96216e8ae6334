#include "sim/simulator.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "common/angles.h"
#include "eval/metrics.h"
#include "geo/utm.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

uint64_t Bits(double v) {
  uint64_t b;
  std::memcpy(&b, &v, sizeof(b));
  return b;
}

// FNV-1a over the exact bits of everything a reader would see.
class Fingerprint {
 public:
  void Add(uint64_t v) {
    for (int i = 0; i < 8; ++i) {
      h_ ^= (v >> (8 * i)) & 0xFF;
      h_ *= 0x100000001B3ULL;
    }
  }
  void Add(double v) { Add(Bits(v)); }
  void Add(const std::string& s) {
    for (char c : s) Add(static_cast<uint64_t>(static_cast<unsigned char>(c)));
  }
  uint64_t value() const { return h_; }

 private:
  uint64_t h_ = 0xCBF29CE484222325ULL;
};

uint64_t DriveFingerprint(const Drive& d) {
  Fingerprint f;
  f.Add(d.name);
  f.Add(d.utm_zone.value_or(""));
  for (const auto& c : d.can) {
    f.Add(c.t_s);
    f.Add(c.speed_mps);
    f.Add(c.yaw_rate_radps);
  }
  for (const auto& g : d.gnss) {
    f.Add(g.t_s);
    f.Add(g.lat_deg);
    f.Add(g.lon_deg);
    f.Add(g.alt_m);
    f.Add(g.epx_m);
    f.Add(g.epy_m);
    f.Add(g.epv_m);
    f.Add(static_cast<uint64_t>(g.mode));
    f.Add(static_cast<uint64_t>(g.num_satellites));
  }
  for (const auto& s : d.truth) {
    f.Add(s.t_s);
    f.Add(s.lat_deg);
    f.Add(s.lon_deg);
    f.Add(s.alt_m);
  }
  for (const auto& m : d.vo) {
    f.Add(m.t0_s);
    f.Add(m.t1_s);
    f.Add(m.dx_m);
    f.Add(m.dy_m);
    f.Add(m.dyaw_rad);
    f.Add(static_cast<uint64_t>(m.valid));
  }
  for (const auto& n : d.notes) f.Add(n);
  return f.value();
}

// Bit-for-bit equality (NaN == NaN when the bits match).
void ExpectIdentical(const Drive& a, const Drive& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.utm_zone, b.utm_zone);
  EXPECT_EQ(a.notes, b.notes);
  ASSERT_EQ(a.can.size(), b.can.size());
  for (size_t i = 0; i < a.can.size(); ++i) {
    ASSERT_EQ(Bits(a.can[i].t_s), Bits(b.can[i].t_s)) << i;
    ASSERT_EQ(Bits(a.can[i].speed_mps), Bits(b.can[i].speed_mps)) << i;
    ASSERT_EQ(Bits(a.can[i].yaw_rate_radps), Bits(b.can[i].yaw_rate_radps));
  }
  ASSERT_EQ(a.gnss.size(), b.gnss.size());
  for (size_t i = 0; i < a.gnss.size(); ++i) {
    const GnssFix &x = a.gnss[i], &y = b.gnss[i];
    ASSERT_EQ(Bits(x.t_s), Bits(y.t_s)) << i;
    ASSERT_EQ(Bits(x.lat_deg), Bits(y.lat_deg)) << i;
    ASSERT_EQ(Bits(x.lon_deg), Bits(y.lon_deg)) << i;
    ASSERT_EQ(Bits(x.alt_m), Bits(y.alt_m)) << i;
    ASSERT_EQ(Bits(x.epx_m), Bits(y.epx_m)) << i;
    ASSERT_EQ(Bits(x.epy_m), Bits(y.epy_m)) << i;
    ASSERT_EQ(Bits(x.epv_m), Bits(y.epv_m)) << i;
    ASSERT_EQ(x.mode, y.mode) << i;
    ASSERT_EQ(x.num_satellites, y.num_satellites) << i;
  }
  ASSERT_EQ(a.truth.size(), b.truth.size());
  for (size_t i = 0; i < a.truth.size(); ++i) {
    ASSERT_EQ(Bits(a.truth[i].t_s), Bits(b.truth[i].t_s)) << i;
    ASSERT_EQ(Bits(a.truth[i].lat_deg), Bits(b.truth[i].lat_deg)) << i;
    ASSERT_EQ(Bits(a.truth[i].lon_deg), Bits(b.truth[i].lon_deg)) << i;
    ASSERT_EQ(Bits(a.truth[i].alt_m), Bits(b.truth[i].alt_m)) << i;
  }
}

// The short suite simulated once for all tests of this file (~0.1 s).
const std::vector<SimulatedDrive>& ShortDrives() {
  static const std::vector<SimulatedDrive>* drives = [] {
    auto* v = new std::vector<SimulatedDrive>();
    const auto suite = ShortSuite();
    for (size_t i = 0; i < suite.size(); ++i) {
      StatusOr<SimulatedDrive> d = SimulateDriveWithTruth(
          suite[i], SimOptions(), SuiteDriveSeed(kDefaultSuiteSeed, i));
      EXPECT_TRUE(d.ok()) << d.status().message();
      if (d.ok()) v->push_back(std::move(*d));
    }
    return v;
  }();
  return *drives;
}

TEST(Suites, PaperSuiteMirrorsTheSection7Drives) {
  const auto suite = PaperSuite();
  ASSERT_EQ(suite.size(), 8u);
  double total_s = 0.0;
  for (const auto& p : suite) {
    std::string error;
    EXPECT_TRUE(p.IsValid(&error)) << error;
    EXPECT_GE(p.DurationS(), 30 * 60.0) << p.name;
    EXPECT_LE(p.DurationS(), 50 * 60.0) << p.name;
    total_s += p.DurationS();
  }
  EXPECT_NEAR(total_s, 310 * 60.0, 1e-6);  // 5 h 10 min of driving
  EXPECT_EQ(suite[0].environment, "Highway, Underpass");
  EXPECT_EQ(suite[7].environment, "Urban");
  const auto short_suite = ShortSuite();
  ASSERT_EQ(short_suite.size(), 8u);
  for (size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(short_suite[i].environment, suite[i].environment);
    EXPECT_EQ(short_suite[i].legs.size(), suite[i].legs.size());
    EXPECT_NEAR(short_suite[i].DurationS(), 240.0, 1e-6);
    EXPECT_NE(short_suite[i].name, suite[i].name);
  }
}

TEST(Simulator, SameSeedGivesBitIdenticalDrives) {
  const DriveProfile p = ShortSuite()[0];
  StatusOr<Drive> a = SimulateDrive(p, SimOptions(), 99);
  StatusOr<Drive> b = SimulateDrive(p, SimOptions(), 99);
  ASSERT_TRUE(a.ok()) << a.status().message();
  ASSERT_TRUE(b.ok());
  ExpectIdentical(*a, *b);
  EXPECT_EQ(DriveFingerprint(*a), DriveFingerprint(*b));
}

TEST(Simulator, DifferentSeedsGiveDifferentDrives) {
  const DriveProfile p = ShortSuite()[1];
  StatusOr<Drive> a = SimulateDrive(p, SimOptions(), 1);
  StatusOr<Drive> b = SimulateDrive(p, SimOptions(), 2);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE(DriveFingerprint(*a), DriveFingerprint(*b));
  ASSERT_FALSE(a->gnss.empty());
  ASSERT_FALSE(b->gnss.empty());
  EXPECT_NE(a->gnss[5].lat_deg, b->gnss[5].lat_deg);
  EXPECT_NE(SuiteDriveSeed(1, 0), SuiteDriveSeed(1, 1));
  EXPECT_NE(SuiteDriveSeed(1, 0), SuiteDriveSeed(2, 0));
}

TEST(Simulator, GoldenFingerprintPinsCrossMachineDeterminism) {
  // If this fails after an intentional change of the model or its defaults,
  // update the constant (and say so in the commit). If it fails on another
  // machine or compiler without a change, determinism is broken there (e.g.
  // -ffast-math, FMA contraction, or a libm whose exp/log/sin/cos round
  // differently).
  StatusOr<Drive> d = SimulateDrive(ShortSuite()[2], SimOptions(), 12345);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(DriveFingerprint(*d), 0xc4fa42a5fdefec15ULL)
      << std::hex << DriveFingerprint(*d);
}

TEST(Simulator, SensorRatesAndTimeOrder) {
  for (const auto& sd : ShortDrives()) {
    const Drive& d = sd.drive;
    SCOPED_TRACE(d.name);
    ASSERT_GT(d.can.size(), 1000u);
    ASSERT_EQ(sd.can_truth.size(), d.can.size());
    ASSERT_EQ(sd.yaw_rate_bias_radps.size(), d.can.size());
    ASSERT_EQ(sd.gnss_truth.size(), d.gnss.size());
    for (size_t i = 1; i < d.can.size(); ++i) {
      ASSERT_NEAR(d.can[i].t_s - d.can[i - 1].t_s, 0.04, 1e-9) << i;
    }
    EXPECT_NEAR(d.can.front().t_s, 0.012, 1e-12);
    for (size_t i = 0; i < d.gnss.size(); ++i) {
      // PPS epochs: whole seconds, strictly increasing, gaps = outages.
      EXPECT_EQ(d.gnss[i].t_s, std::round(d.gnss[i].t_s));
      if (i > 0) {
        ASSERT_GT(d.gnss[i].t_s, d.gnss[i - 1].t_s);
      }
      EXPECT_GE(d.gnss[i].mode, 2);
      EXPECT_GT(d.gnss[i].epx_m, 0.0);
      EXPECT_GT(d.gnss[i].epy_m, 0.0);
      EXPECT_GE(d.gnss[i].num_satellites, 4);
    }
    EXPECT_EQ(static_cast<int>(d.gnss.size()) + sd.gnss_outage_epochs,
              sd.gnss_epochs);
    // Truth every second without gaps, covering the whole drive.
    ASSERT_GT(d.truth.size(), 200u);
    for (size_t i = 1; i < d.truth.size(); ++i) {
      ASSERT_EQ(d.truth[i].t_s - d.truth[i - 1].t_s, 1.0);
    }
    EXPECT_LE(d.truth.front().t_s, d.can.front().t_s);
    EXPECT_GE(d.truth.back().t_s, d.can.back().t_s - 1.0);
    ASSERT_TRUE(d.utm_zone.has_value());
    EXPECT_EQ(*d.utm_zone, "31U");
    StatusOr<UtmZone> zone = ParseUtmZone(*d.utm_zone);
    ASSERT_TRUE(zone.ok());
    EXPECT_EQ(zone->zone, sd.zone.zone);
    EXPECT_NEAR(d.truth.front().lat_deg, 51.44, 1e-6);
    EXPECT_NEAR(d.truth.front().lon_deg, 5.47, 1e-6);
  }
}

TEST(Simulator, StandstillReadsExactlyZeroSpeedButKeepsTheYawBias) {
  int standstill_samples = 0;
  for (const auto& sd : ShortDrives()) {
    const Drive& d = sd.drive;
    double bias_error_sum = 0.0;
    int n = 0;
    for (size_t i = 0; i < d.can.size(); ++i) {
      const TrueState& st = sd.can_truth[i];
      ASSERT_GE(d.can[i].speed_mps, 0.0);
      if (st.speed_mps == 0.0) {
        ASSERT_EQ(d.can[i].speed_mps, 0.0);
        ASSERT_EQ(st.yaw_rate_radps, 0.0);
        bias_error_sum += d.can[i].yaw_rate_radps - sd.yaw_rate_bias_radps[i];
        ++n;
      }
    }
    ASSERT_GT(n, 250) << d.name << ": parked at start and end at least";
    // The mean standstill yaw rate is the bias (noise 0.003 / sqrt(n)).
    EXPECT_NEAR(bias_error_sum / n, 0.0, 4.0 * 0.003 / std::sqrt(n));
    standstill_samples += n;
    // The bias itself is typical of a MEMS gyro and drifts slowly.
    const auto [lo, hi] = std::minmax_element(sd.yaw_rate_bias_radps.begin(),
                                              sd.yaw_rate_bias_radps.end());
    EXPECT_LT(std::abs(*lo), 0.015);
    EXPECT_LT(std::abs(*hi), 0.015);
    EXPECT_LT(*hi - *lo, 0.002);
    EXPECT_GT(*hi - *lo, 0.0);
  }
  EXPECT_GT(standstill_samples, 8 * 1000);  // includes red lights
}

TEST(Simulator, SpeedsAndAccelerationsAreRealistic) {
  const SimOptions o;
  for (const auto& sd : ShortDrives()) {
    SCOPED_TRACE(sd.drive.name);
    double max_speed[kNumEnvironments] = {0, 0, 0, 0};
    for (const TrueState& st : sd.can_truth) {
      const int e = static_cast<int>(st.environment);
      max_speed[e] = std::max(max_speed[e], st.speed_mps);
      ASSERT_LE(st.accel_mps2, o.trajectory.max_accel_mps2 + 1e-6);
      ASSERT_GE(st.accel_mps2, -o.trajectory.max_decel_mps2 - 1e-6);
      // Lateral acceleration v * omega within the comfort limit (+ the small
      // excess inside one path step of a clothoid).
      ASSERT_LE(std::abs(st.speed_mps * st.yaw_rate_radps),
                o.trajectory.max_lateral_accel_mps2 * 1.05);
    }
    EXPECT_LE(max_speed[0], 33.0 + 1e-9);
    EXPECT_LE(max_speed[1], 25.0 + 1e-9);
    EXPECT_LE(max_speed[2], 14.0 + 1e-9);
    EXPECT_LE(max_speed[3], 12.0 + 1e-9);
    for (int e = 0; e < kNumEnvironments; ++e) {
      if (sd.environment_time_s[e] > 60.0) {
        const double lo[] = {25.0, 15.0, 8.0, 8.0};
        EXPECT_GE(max_speed[e], lo[e] * 0.9)
            << EnvironmentName(static_cast<Environment>(e));
      }
    }
    EXPECT_GT(sd.distance_m, 1000.0);
  }
}

TEST(Simulator, DeadReckoningOnCleanTruthFollowsTheTruth) {
  // Integrates the true 25 Hz speed and yaw rate from the true start pose:
  // only the integration scheme may separate it from the path.
  for (const auto& sd : ShortDrives()) {
    const auto& tr = sd.can_truth;
    double x = tr[0].x_m, y = tr[0].y_m, yaw = tr[0].yaw_rad;
    double max_err = 0.0, max_yaw_err = 0.0;
    for (size_t i = 1; i < tr.size(); ++i) {
      const double dt = tr[i].t_s - tr[i - 1].t_s;
      const double dyaw =
          0.5 * (tr[i].yaw_rate_radps + tr[i - 1].yaw_rate_radps) * dt;
      const double ds = 0.5 * (tr[i].speed_mps + tr[i - 1].speed_mps) * dt;
      x += ds * std::cos(yaw + 0.5 * dyaw);
      y += ds * std::sin(yaw + 0.5 * dyaw);
      yaw += dyaw;
      max_err = std::max(max_err, std::hypot(x - tr[i].x_m, y - tr[i].y_m));
      max_yaw_err =
          std::max(max_yaw_err, std::abs(WrapAngle(yaw - tr[i].yaw_rad)));
    }
    // 25 Hz trapezoidal integration: ~0.01 deg and ~1e-4 of the distance.
    EXPECT_LT(max_yaw_err, DegToRad(0.05)) << sd.drive.name;
    EXPECT_LT(max_err, 0.2 + 1e-4 * sd.distance_m) << sd.drive.name;
    // Integrated distance matches the path length.
    double dist = 0.0;
    for (size_t i = 1; i < tr.size(); ++i) {
      dist += 0.5 * (tr[i].speed_mps + tr[i - 1].speed_mps) *
              (tr[i].t_s - tr[i - 1].t_s);
    }
    EXPECT_NEAR(dist, tr.back().distance_m, 1e-6 * sd.distance_m + 0.01);
  }
}

TEST(Simulator, TruthPositionsMoveWithTheTrueVelocity) {
  const auto& tr = ShortDrives()[0].can_truth;
  for (size_t i = 1; i + 1 < tr.size(); ++i) {
    const double dt = tr[i + 1].t_s - tr[i - 1].t_s;
    const double vx = (tr[i + 1].x_m - tr[i - 1].x_m) / dt;
    const double vy = (tr[i + 1].y_m - tr[i - 1].y_m) / dt;
    ASSERT_NEAR(vx, tr[i].speed_mps * std::cos(tr[i].yaw_rad), 0.05) << i;
    ASSERT_NEAR(vy, tr[i].speed_mps * std::sin(tr[i].yaw_rad), 0.05) << i;
  }
}

TEST(Simulator, NoisyCanShowsTheSpeedScaleError) {
  for (const auto& sd : ShortDrives()) {
    const Drive& d = sd.drive;
    double measured = 0.0, truth = 0.0;
    for (size_t i = 1; i < d.can.size(); ++i) {
      const double dt = d.can[i].t_s - d.can[i - 1].t_s;
      measured += d.can[i].speed_mps * dt;
      truth += sd.can_truth[i].speed_mps * dt;
    }
    EXPECT_GE(sd.speed_scale, 0.99);
    EXPECT_LE(sd.speed_scale, 1.01);
    EXPECT_NEAR(measured / truth, sd.speed_scale, 3e-4) << d.name;
  }
}

TEST(Simulator, NoisyCanDeadReckoningDriftsLikeAutomotiveOdometry) {
  // Restarted from the truth every 30 s, the heading error is dominated by
  // the yaw-rate bias (30 s * ~0.003 rad/s ~ 0.1 rad at most) and the
  // position error stays at a few percent of the distance.
  std::vector<double> ratios;
  for (const auto& sd : ShortDrives()) {
    const Drive& d = sd.drive;
    const auto& tr = sd.can_truth;
    const size_t window = 30 * 25;
    for (size_t s = 0; s + window < d.can.size(); s += window) {
      double x = tr[s].x_m, y = tr[s].y_m, yaw = tr[s].yaw_rad, dist = 0.0;
      for (size_t i = s + 1; i <= s + window; ++i) {
        const double dt = d.can[i].t_s - d.can[i - 1].t_s;
        const double dyaw = d.can[i - 1].yaw_rate_radps * dt;
        const double ds = d.can[i - 1].speed_mps * dt;
        x += ds * std::cos(yaw + 0.5 * dyaw);
        y += ds * std::sin(yaw + 0.5 * dyaw);
        yaw += dyaw;
        dist += ds;
      }
      if (dist < 100.0) continue;
      ratios.push_back(
          std::hypot(x - tr[s + window].x_m, y - tr[s + window].y_m) / dist);
    }
  }
  ASSERT_GT(ratios.size(), 20u);
  std::sort(ratios.begin(), ratios.end());
  const double median = ratios[ratios.size() / 2];
  EXPECT_GT(median, 0.001);  // the errors are there ...
  EXPECT_LT(median, 0.05);   // ... but small over 30 s
}

TEST(Simulator, GnssErrorsMatchTheFixesAndEpxIsHonestInOpenSky) {
  int open = 0, open_inside = 0, reflected = 0, reflected_inside = 0;
  for (const auto& sd : ShortDrives()) {
    const UtmProjector proj(sd.zone);
    const TruthInterpolator truth(sd.drive.truth, proj);
    for (size_t i = 0; i < sd.drive.gnss.size(); ++i) {
      const GnssFix& g = sd.drive.gnss[i];
      const SimGnssFixTruth& info = sd.gnss_truth[i];
      Eigen::Vector2d t;
      ASSERT_TRUE(truth.At(g.t_s, &t));
      Eigen::Vector2d fix = Eigen::Vector2d::Zero();
      ASSERT_TRUE(proj.Forward(g.lat_deg, g.lon_deg, &fix));
      const Eigen::Vector2d e = fix - t;
      // rtk.csv carries 1.5 cm of noise.
      ASSERT_NEAR(e.x(), info.error_east_m, 0.1);
      ASSERT_NEAR(e.y(), info.error_north_m, 0.1);
      const bool inside = std::abs(info.error_east_m) < g.epx_m &&
                          std::abs(info.error_north_m) < g.epy_m;
      if (info.multipath &&
          std::hypot(info.error_east_m, info.error_north_m) > 8.0) {
        ++reflected;
        reflected_inside += inside;
      } else if (!info.multipath &&
                 (info.environment == Environment::kHighway ||
                  info.environment == Environment::kRural)) {
        ++open;
        open_inside += inside;
      }
    }
  }
  ASSERT_GT(open, 500);
  // Two axes each within their 95 % bound: ~90 %; the per-drive bias makes
  // this vary from drive to drive.
  EXPECT_GT(static_cast<double>(open_inside) / open, 0.75);
  EXPECT_LT(static_cast<double>(open_inside) / open, 0.995);
  // Multipath fixes are overconfident: the bound rarely holds.
  ASSERT_GT(reflected, 10);
  EXPECT_LT(static_cast<double>(reflected_inside) / reflected, 0.2);
}

TEST(Simulator, UnderpassesCauseOutagesAndLargeExitErrors) {
  const auto& drives = ShortDrives();
  const SimulatedDrive& sd = drives[0];  // highway with underpasses
  ASSERT_EQ(sd.underpasses_s.size(), 2u);
  for (const auto& [t0, t1] : sd.underpasses_s) {
    for (const GnssFix& g : sd.drive.gnss) {
      EXPECT_FALSE(g.t_s > t0 + 0.05 && g.t_s < t1 - 0.05)
          << "fix at " << g.t_s << " under a structure " << t0 << "-" << t1;
    }
  }
  // A gap of >= 3 s in the fixes somewhere (passage + re-acquisition).
  double longest_gap = 0.0;
  for (size_t i = 1; i < sd.drive.gnss.size(); ++i) {
    longest_gap =
        std::max(longest_gap, sd.drive.gnss[i].t_s - sd.drive.gnss[i - 1].t_s);
  }
  EXPECT_GE(longest_gap, 3.0);
  // mode-2 fixes and random misses exist somewhere in the suite.
  int mode2 = 0, outages = 0;
  for (const auto& d : drives) {
    for (const auto& g : d.drive.gnss) mode2 += g.mode == 2;
    outages += d.gnss_outage_epochs;
    for (const auto& g : d.drive.gnss) {
      if (g.mode == 2) {
        EXPECT_TRUE(std::isnan(g.alt_m));
        EXPECT_TRUE(std::isnan(g.epv_m));
      } else {
        EXPECT_TRUE(std::isfinite(g.alt_m));
      }
    }
  }
  EXPECT_GT(mode2, 0);
  EXPECT_GT(outages, 10);
}

struct SuiteMetrics {
  std::vector<Metrics> per_drive;
  Metrics average;
};

SuiteMetrics ScoreRawGnss(const std::vector<SimulatedDrive>& drives) {
  SuiteMetrics out;
  for (const auto& sd : drives) {
    const Drive& d = sd.drive;
    const UtmProjector proj(*ParseUtmZone(*d.utm_zone));
    const TruthInterpolator truth(d.truth, proj);
    std::vector<double> t;
    std::vector<Eigen::Vector2d> xy;
    for (const auto& g : d.gnss) {
      t.push_back(g.t_s);
      Eigen::Vector2d fix = Eigen::Vector2d::Zero();
      EXPECT_TRUE(proj.Forward(g.lat_deg, g.lon_deg, &fix));
      xy.push_back(fix);
    }
    const ScoredTrack track = ScoreTrack(t, xy, truth);
    EXPECT_EQ(track.skipped_no_truth, 0);
    out.per_drive.push_back(track.metrics);
    out.average.max_m += track.metrics.max_m / drives.size();
    out.average.acc_m += track.metrics.acc_m / drives.size();
    out.average.prec_m += track.metrics.prec_m / drives.size();
  }
  return out;
}

TEST(Simulator, RawGnssMetricsOfTheShortSuiteResembleTable1) {
  // Paper Table 1 (full drives): average Max 23.5, Acc 0.72, Prec 1.63 m.
  // The 4-minute drives see fewer outliers (lower Max) and average the bias
  // less (higher Acc); the bands leave room for retuning.
  const SuiteMetrics m = ScoreRawGnss(ShortDrives());
  ASSERT_EQ(m.per_drive.size(), 8u);
  EXPECT_GT(m.average.max_m, 8.0);
  EXPECT_LT(m.average.max_m, 35.0);
  EXPECT_GT(m.average.acc_m, 0.3);
  EXPECT_LT(m.average.acc_m, 1.5);
  EXPECT_GT(m.average.prec_m, 1.0);
  EXPECT_LT(m.average.prec_m, 2.8);
  // Underpass and urban-canyon drives have the outliers, the highway/rural
  // drive has none (Table 1: 66, 49, 22, 17 vs 3.7 m).
  EXPECT_GT(m.per_drive[0].max_m, 10.0);
  EXPECT_GT(m.per_drive[1].max_m, 10.0);
  EXPECT_LT(m.per_drive[5].max_m, 6.0);
  for (const Metrics& d : m.per_drive) {
    EXPECT_GT(d.prec_m, 0.5);
    EXPECT_LT(d.prec_m, 5.0);
    EXPECT_LT(d.acc_m, 2.5);
  }
}

TEST(Simulator, RejectsInvalidInput) {
  SimOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.can.rate_hz = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("rate_hz"), std::string::npos);
  EXPECT_FALSE(SimulateDrive(ShortSuite()[0], o, 1).ok());
  o = SimOptions();
  o.trajectory.urban.cruise_max_mps = 1.0;  // < min
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("urban"), std::string::npos);
  o = SimOptions();
  o.gnss.urban_canyon.mode2_probability = 2.0;
  EXPECT_FALSE(o.IsValid(&error));
  DriveProfile p = ShortSuite()[0];
  p.name = "a/b";
  EXPECT_FALSE(p.IsValid(&error));
  StatusOr<Drive> d = SimulateDrive(p, SimOptions(), 1);
  EXPECT_FALSE(d.ok());
  EXPECT_EQ(d.status().code(), StatusCode::kInvalidArgument);
  p = ShortSuite()[0];
  p.legs.clear();
  EXPECT_FALSE(p.IsValid(&error));
  p = ShortSuite()[0];
  p.legs[0].duration_s = -1.0;
  EXPECT_FALSE(p.IsValid(&error));
}

TEST(Simulator, WriteSuiteWritesOneFolderPerDrive) {
  namespace fs = std::filesystem;
  const fs::path dir = testutil::UniqueTempPath("pgloc_sim_suite_test");
  fs::remove_all(dir);
  std::vector<DriveProfile> suite = ShortSuite();
  suite.resize(2);
  for (auto& p : suite) {
    for (auto& l : p.legs) l.duration_s *= 0.25;  // ~1 min each
  }
  std::vector<std::string> dirs;
  ASSERT_TRUE(WriteSuite(suite, SimOptions(), 7, dir.string(), &dirs).ok());
  ASSERT_EQ(dirs.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(dirs[i], (dir / suite[i].name).string());
    for (const char* f : {"dataset.yaml", "can.csv", "gnss.csv", "rtk.csv"}) {
      EXPECT_TRUE(fs::exists(fs::path(dirs[i]) / f)) << dirs[i] << "/" << f;
    }
  }
  // Duplicate names are refused before anything is simulated.
  suite[1].name = suite[0].name;
  EXPECT_FALSE(WriteSuite(suite, SimOptions(), 7, dir.string(), &dirs).ok());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pgloc
