#include "gnss/spp.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "common/angles.h"
#include "geo/ecef.h"
#include "io/smartloc_reader.h"

namespace pgloc {
namespace {

constexpr double kLat = 52.5096, kLon = 13.3762, kAlt = 40.0;  // Berlin
constexpr double kGpsClock = 123456.789;                       // m
constexpr double kGlonassClock = 123494.321;  // m (inter-system bias 37.5 m)

struct Sat {
  double az_deg, el_deg;
  int system;
  double variance_m2;
};

enum class Sagnac { kNone, kRotation, kFirstOrder };

Eigen::Vector3d Receiver() { return GeodeticToEcef(kLat, kLon, kAlt); }

Eigen::Vector3d LosEnu(const Sat& s) {
  const double az = DegToRad(s.az_deg), el = DegToRad(s.el_deg);
  return Eigen::Vector3d(std::sin(az) * std::cos(el),
                         std::cos(az) * std::cos(el), std::sin(el));
}

// Satellite 21000 km from the receiver in direction (az, el); exact range
// with the chosen Earth-rotation model and the system's clock bias added.
PseudorangeEpoch MakeEpoch(const std::vector<Sat>& sats, Sagnac sagnac,
                           const std::vector<double>& errors_m = {}) {
  const Eigen::Vector3d rx = Receiver();
  const Eigen::Matrix3d ecef_from_enu =
      EnuFromEcefRotation(kLat, kLon).transpose();
  PseudorangeEpoch epoch;
  epoch.t_s = 12.5;
  for (std::size_t i = 0; i < sats.size(); ++i) {
    const Sat& s = sats[i];
    const Eigen::Vector3d sat = rx + 2.1e7 * ecef_from_enu * LosEnu(s);
    double geometric = (sat - rx).norm();
    if (sagnac == Sagnac::kRotation) {
      const double theta =
          kWgs84EarthRotationRadps * (sat - rx).norm() / kSpeedOfLightMps;
      const Eigen::Vector3d rotated =
          Eigen::AngleAxisd(-theta, Eigen::Vector3d::UnitZ()) * sat;
      geometric = (rotated - rx).norm();
    } else if (sagnac == Sagnac::kFirstOrder) {  // RTKLIB's geodist() term
      geometric += kWgs84EarthRotationRadps *
                   (sat.x() * rx.y() - sat.y() * rx.x()) / kSpeedOfLightMps;
    }
    Pseudorange pr;
    pr.range_m = geometric + (s.system == 1 ? kGpsClock : kGlonassClock) +
                 (i < errors_m.size() ? errors_m[i] : 0.0);
    pr.variance_m2 = s.variance_m2;
    pr.sat_ecef_m[0] = sat.x();
    pr.sat_ecef_m[1] = sat.y();
    pr.sat_ecef_m[2] = sat.z();
    pr.sat_id = static_cast<int>(i) + 1;
    pr.system = s.system;
    pr.elevation_deg = s.el_deg;
    pr.cn0_dbhz = 45.0;
    epoch.ranges.push_back(pr);
  }
  return epoch;
}

// 6 GPS + 4 GLONASS, spread over the sky.
std::vector<Sat> GoodSky() {
  return {{10, 75, 1, 25},  {95, 40, 1, 36},   {170, 25, 1, 64},
          {250, 55, 1, 25}, {310, 15, 1, 121}, {45, 20, 1, 100},
          {130, 60, 4, 49}, {210, 30, 4, 64},  {280, 35, 4, 81},
          {20, 45, 4, 49}};
}

double HorizontalError(const Eigen::Vector3d& ecef,
                       const Eigen::Vector3d& ref) {
  double lat, lon, alt;
  EcefToGeodetic(ref, &lat, &lon, &alt);
  return (EnuFromEcefRotation(lat, lon) * (ecef - ref)).head<2>().norm();
}

TEST(SppOptionsTest, DefaultsAreValidAndBadFieldsAreNamed) {
  std::string error;
  EXPECT_TRUE(SppOptions().IsValid(&error)) << error;
  SppOptions o;
  o.max_iterations = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("max_iterations"), std::string::npos);
  o = SppOptions();
  o.convergence_m = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("convergence_m"), std::string::npos);
  o = SppOptions();
  o.system_mask = 64;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("system_mask"), std::string::npos);
  o = SppOptions();
  o.elevation_mask_deg = 90.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("elevation_mask_deg"), std::string::npos);
}

TEST(SppTest, RecoversPositionAndClocksFromEarthCentreWithSagnac) {
  const PseudorangeEpoch epoch = MakeEpoch(GoodSky(), Sagnac::kRotation);
  std::string why;
  const auto sol = SolveSpp(epoch, SppOptions(), nullptr, &why);
  ASSERT_TRUE(sol.has_value()) << why;
  EXPECT_LT((sol->ecef_m - Receiver()).norm(), 1e-3);
  EXPECT_NEAR(sol->lat_deg, kLat, 1e-9);
  EXPECT_NEAR(sol->lon_deg, kLon, 1e-9);
  EXPECT_NEAR(sol->alt_m, kAlt, 1e-3);
  ASSERT_EQ(sol->clock_m.size(), 2u);
  EXPECT_NEAR(sol->clock_m.at(1), kGpsClock, 1e-6);
  EXPECT_NEAR(sol->clock_m.at(4), kGlonassClock, 1e-6);
  EXPECT_EQ(sol->num_used, 10);
  EXPECT_LT(sol->residual_rms_m, 1e-6);
  EXPECT_GT(sol->iterations, 2);  // from the Earth centre
  EXPECT_LE(sol->iterations, SppOptions().max_iterations_cold);
}

TEST(SppTest, WarmStartConvergesFaster) {
  const PseudorangeEpoch epoch = MakeEpoch(GoodSky(), Sagnac::kRotation);
  const Eigen::Vector3d guess =
      Receiver() + Eigen::Vector3d(150.0, -80.0, 60.0);
  std::string why;
  const auto warm = SolveSpp(epoch, SppOptions(), &guess, &why);
  const auto cold = SolveSpp(epoch, SppOptions(), nullptr, &why);
  ASSERT_TRUE(warm.has_value() && cold.has_value()) << why;
  EXPECT_LT((warm->ecef_m - Receiver()).norm(), 1e-3);
  EXPECT_LT(warm->iterations, cold->iterations);
  EXPECT_LE(warm->iterations, 4);
}

TEST(SppTest, SagnacModelMatters) {
  std::string why;
  // RTKLIB's first-order term agrees with the rotation to well below 1 cm.
  const auto first = SolveSpp(MakeEpoch(GoodSky(), Sagnac::kFirstOrder),
                              SppOptions(), nullptr, &why);
  ASSERT_TRUE(first.has_value()) << why;
  EXPECT_LT((first->ecef_m - Receiver()).norm(), 0.01);
  // Ranges without Earth rotation put the solution metres off: the
  // correction is really applied.
  const auto none = SolveSpp(MakeEpoch(GoodSky(), Sagnac::kNone), SppOptions(),
                             nullptr, &why);
  ASSERT_TRUE(none.has_value()) << why;
  EXPECT_GT((none->ecef_m - Receiver()).norm(), 1.0);
}

TEST(SppTest, CovarianceIsGeometryInEnu) {
  // With exact ranges s0^2 ~ 0 and min_variance_factor = 1, the covariance
  // is the a-priori (H^T W H)^-1; rebuild it from the local az/el directly.
  const std::vector<Sat> sky = GoodSky();
  std::string why;
  const auto sol =
      SolveSpp(MakeEpoch(sky, Sagnac::kRotation), SppOptions(), nullptr, &why);
  ASSERT_TRUE(sol.has_value()) << why;
  EXPECT_LT(sol->variance_factor, 1e-9);
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(sky.size(), 5);
  Eigen::VectorXd w(sky.size());
  for (std::size_t i = 0; i < sky.size(); ++i) {
    h.row(i).head<3>() = -LosEnu(sky[i]).transpose();
    h(i, sky[i].system == 1 ? 3 : 4) = 1.0;
    w(i) = 1.0 / sky[i].variance_m2;
  }
  const Eigen::MatrixXd cov = (h.transpose() * w.asDiagonal() * h).inverse();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(sol->enu_cov_m2(r, c), cov(r, c), 1e-4 * std::fabs(cov(0, 0)))
          << r << "," << c;
    }
  }
  EXPECT_NEAR(sol->epx_m, 2.0 * std::sqrt(cov(0, 0)), 1e-4 * sol->epx_m);
  EXPECT_NEAR(sol->epy_m, 2.0 * std::sqrt(cov(1, 1)), 1e-4 * sol->epy_m);
  EXPECT_NEAR(sol->epv_m, 2.0 * std::sqrt(cov(2, 2)), 1e-4 * sol->epv_m);
}

TEST(SppTest, EpxEpyRespondToGeometry) {
  SppOptions opt;
  std::string why;
  auto solve = [&](const std::vector<Sat>& sky) {
    auto s = SolveSpp(MakeEpoch(sky, Sagnac::kRotation), opt, nullptr, &why);
    EXPECT_TRUE(s.has_value()) << why;
    return s.value_or(SppSolution());
  };
  std::vector<Sat> good;
  for (const Sat& s : GoodSky()) good.push_back({s.az_deg, s.el_deg, 1, 25});
  const SppSolution all = solve(good);
  const SppSolution fewer =
      solve(std::vector<Sat>(good.begin(), good.begin() + 6));
  const SppSolution clustered = solve({{30, 50, 1, 25},
                                       {40, 65, 1, 25},
                                       {55, 45, 1, 25},
                                       {65, 60, 1, 25},
                                       {45, 55, 1, 25},
                                       {35, 40, 1, 25}});
  // Satellites only towards north and south: east is poorly determined.
  const SppSolution canyon = solve({{0, 20, 1, 25},
                                    {5, 60, 1, 25},
                                    {175, 30, 1, 25},
                                    {185, 70, 1, 25},
                                    {355, 40, 1, 25},
                                    {180, 50, 1, 25}});
  std::printf(
      "epx/epy [m]: all %.2f/%.2f, 6 of them %.2f/%.2f, clustered "
      "%.2f/%.2f, north-south canyon %.2f/%.2f\n",
      all.epx_m, all.epy_m, fewer.epx_m, fewer.epy_m, clustered.epx_m,
      clustered.epy_m, canyon.epx_m, canyon.epy_m);
  EXPECT_GT(all.epx_m, 0.0);
  EXPECT_GT(fewer.epx_m, all.epx_m);
  EXPECT_GT(fewer.epy_m, all.epy_m);
  EXPECT_GT(clustered.epx_m, 3.0 * all.epx_m);
  EXPECT_GT(clustered.epy_m, 3.0 * all.epy_m);
  EXPECT_GT(canyon.epx_m, 3.0 * canyon.epy_m);
}

TEST(SppTest, VarianceFactorScalesCovariance) {
  const std::vector<Sat> sky = GoodSky();
  const std::vector<double> errors = {30, -25, 18, -40, 22,
                                      35, -15, 28, -33, 12};
  const PseudorangeEpoch epoch = MakeEpoch(sky, Sagnac::kRotation, errors);
  SppOptions scaled;
  SppOptions apriori;
  apriori.scale_by_variance_factor = false;
  std::string why;
  const auto a = SolveSpp(epoch, scaled, nullptr, &why);
  const auto b = SolveSpp(epoch, apriori, nullptr, &why);
  ASSERT_TRUE(a.has_value() && b.has_value()) << why;
  // s0^2 = r^T W r / (m - n), recomputed from the returned solution.
  const Eigen::Vector3d x = a->ecef_m;
  double wrr = 0.0, rr = 0.0;
  for (const Pseudorange& pr : epoch.ranges) {
    const Eigen::Vector3d sat(pr.sat_ecef_m[0], pr.sat_ecef_m[1],
                              pr.sat_ecef_m[2]);
    const double theta =
        kWgs84EarthRotationRadps * (sat - x).norm() / kSpeedOfLightMps;
    const Eigen::Vector3d rot =
        Eigen::AngleAxisd(-theta, Eigen::Vector3d::UnitZ()) * sat;
    const double r = pr.range_m - (rot - x).norm() - a->clock_m.at(pr.system);
    wrr += r * r / pr.variance_m2;
    rr += r * r;
  }
  EXPECT_NEAR(a->variance_factor, wrr / (10 - 5), 1e-6 * a->variance_factor);
  EXPECT_NEAR(a->residual_rms_m, std::sqrt(rr / 10), 1e-6);
  ASSERT_GT(a->variance_factor, 1.0);
  EXPECT_NEAR(a->epx_m / b->epx_m, std::sqrt(a->variance_factor), 1e-9);
  EXPECT_NEAR(a->epy_m / b->epy_m, std::sqrt(a->variance_factor), 1e-9);
  EXPECT_GT(HorizontalError(a->ecef_m, Receiver()), 0.1);
}

TEST(SppTest, MasksSelectSatellitesAndSystems) {
  const PseudorangeEpoch epoch = MakeEpoch(GoodSky(), Sagnac::kRotation);
  std::string why;
  SppOptions gps;
  gps.system_mask = 1;
  const auto g = SolveSpp(epoch, gps, nullptr, &why);
  ASSERT_TRUE(g.has_value()) << why;
  EXPECT_EQ(g->num_used, 6);
  ASSERT_EQ(g->clock_m.size(), 1u);
  EXPECT_NEAR(g->clock_m.at(1), kGpsClock, 1e-6);
  EXPECT_LT((g->ecef_m - Receiver()).norm(), 1e-3);

  SppOptions mask;
  mask.elevation_mask_deg = 22.0;  // drops 15 and 20 deg
  const auto m = SolveSpp(epoch, mask, nullptr, &why);
  ASSERT_TRUE(m.has_value()) << why;
  EXPECT_EQ(m->num_used, 8);

  SppOptions equal;
  equal.use_file_variance = false;
  equal.default_sigma_m = 3.0;
  equal.scale_by_variance_factor = false;
  std::vector<Sat> sky = GoodSky();
  for (Sat& s : sky) s.variance_m2 = 9.0;
  const auto e1 = SolveSpp(epoch, equal, nullptr, &why);
  const auto e2 =
      SolveSpp(MakeEpoch(sky, Sagnac::kRotation), SppOptions(), nullptr, &why);
  ASSERT_TRUE(e1.has_value() && e2.has_value()) << why;
  EXPECT_NEAR(e1->epx_m, e2->epx_m, 1e-6);
}

TEST(SppTest, RejectsDegenerateEpochsWithAReason) {
  std::string why;
  // 2 systems: 5 unknowns + redundancy 1 = 6 satellites needed.
  std::vector<Sat> sky = GoodSky();
  sky.erase(sky.begin() + 1, sky.begin() + 6);  // 1 GPS + 4 GLONASS
  EXPECT_FALSE(
      SolveSpp(MakeEpoch(sky, Sagnac::kRotation), SppOptions(), nullptr, &why)
          .has_value());
  EXPECT_EQ(why.rfind("too few satellites: 5 usable, need 6", 0), 0u) << why;
  EXPECT_FALSE(
      SolveSpp(PseudorangeEpoch(), SppOptions(), nullptr, &why).has_value());
  EXPECT_EQ(why.rfind("too few satellites", 0), 0u) << why;

  // Six ranges to one and the same satellite.
  const std::vector<Sat> same(6, Sat{40, 50, 1, 25});
  EXPECT_FALSE(
      SolveSpp(MakeEpoch(same, Sagnac::kRotation), SppOptions(), nullptr, &why)
          .has_value());
  EXPECT_EQ(why.rfind("singular geometry", 0), 0u) << why;

  SppOptions short_run;
  short_run.max_iterations_cold = 2;
  EXPECT_FALSE(SolveSpp(MakeEpoch(GoodSky(), Sagnac::kRotation), short_run,
                        nullptr, &why)
                   .has_value());
  EXPECT_EQ(why.rfind("not converged", 0), 0u) << why;

  SppOptions bad;
  bad.min_redundancy = -1;
  EXPECT_FALSE(
      SolveSpp(MakeEpoch(GoodSky(), Sagnac::kRotation), bad, nullptr, &why)
          .has_value());
  EXPECT_EQ(why.rfind("invalid options: min_redundancy", 0), 0u) << why;
}

TEST(SppTest, ComputeFixesOnePerSolvableEpoch) {
  std::vector<PseudorangeEpoch> epochs;
  epochs.push_back(MakeEpoch(GoodSky(), Sagnac::kRotation));
  epochs.back().t_s = 1.0;
  epochs.push_back(
      MakeEpoch({{10, 75, 1, 25}, {95, 40, 1, 36}}, Sagnac::kRotation));
  epochs.back().t_s = 1.2;
  const std::vector<Sat> sky = GoodSky();
  const std::vector<Sat> gps_only(sky.begin(), sky.begin() + 6);
  epochs.push_back(MakeEpoch(gps_only, Sagnac::kRotation));
  epochs.back().t_s = 1.4;
  SppStats stats;
  const std::vector<GnssFix> fixes = ComputeFixes(epochs, SppOptions(), &stats);
  ASSERT_EQ(fixes.size(), 2u);
  EXPECT_EQ(stats.epochs, 3);
  EXPECT_EQ(stats.solved, 2);
  EXPECT_EQ(stats.failed, 1);
  EXPECT_EQ(stats.cold_restarts, 0);
  ASSERT_EQ(stats.failures.size(), 1u);
  EXPECT_EQ(stats.failures.at("too few satellites"), 1);
  EXPECT_EQ(fixes[0].t_s, 1.0);
  EXPECT_EQ(fixes[1].t_s, 1.4);
  EXPECT_EQ(fixes[0].mode, 3);
  EXPECT_EQ(fixes[0].num_satellites, 10);
  EXPECT_EQ(fixes[1].num_satellites, 6);
  EXPECT_NEAR(fixes[1].lat_deg, kLat, 1e-9);
  EXPECT_NEAR(fixes[1].lon_deg, kLon, 1e-9);
  EXPECT_NEAR(fixes[1].alt_m, kAlt, 1e-3);
  EXPECT_GT(fixes[1].epx_m, 0.0);
  EXPECT_GT(fixes[1].epy_m, 0.0);
  EXPECT_GT(fixes[1].epv_m, 0.0);
  EXPECT_TRUE(ComputeFixes({}, SppOptions(), nullptr).empty());
}

// ---- Real data: smartLoc Berlin Potsdamer Platz ---------------------------

const std::string kSmartLocDir =
    std::string(PGLOC_SHARED_DIR) + "/datasets/smartloc-berlin-potsdamer-platz";

double Median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t k = v.size() / 2;
  return v.size() % 2 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

struct DriveScore {
  int epochs = 0;
  int n = 0;
  double rmse_m = 0.0, max_m = 0.0, p95_m = 0.0;
  double median_epx_m = 0.0, median_epy_m = 0.0;
  double inside_epx_epy = 0.0;  // fraction with |east| <= epx, |north| <= epy
  SppStats stats;
  double seconds = 0.0;
};

// Fixes against the truth, linearly interpolated in ECEF at the fix time.
DriveScore ScoreDrive(const std::string& stem) {
  DriveScore score;
  const auto start = std::chrono::steady_clock::now();
  StatusOr<Drive> drive = ReadSmartLoc(kSmartLocDir + "/" + stem + "_Input.txt",
                                       kSmartLocDir + "/" + stem + "_GT.txt");
  EXPECT_TRUE(drive.ok()) << drive.status().message();
  if (!drive.ok()) return score;
  const std::vector<GnssFix> fixes =
      ComputeFixes(drive->pseudoranges, SppOptions(), &score.stats);
  score.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  score.epochs = static_cast<int>(drive->pseudoranges.size());

  std::vector<double> truth_t;
  std::vector<Eigen::Vector3d> truth_ecef;
  for (const TruthSample& s : drive->truth) {
    truth_t.push_back(s.t_s);
    truth_ecef.push_back(GeodeticToEcef(s.lat_deg, s.lon_deg, s.alt_m));
  }
  std::vector<double> errors, epx, epy;
  int inside = 0;
  for (const GnssFix& f : fixes) {
    const auto it = std::lower_bound(truth_t.begin(), truth_t.end(), f.t_s);
    if (it == truth_t.end()) continue;
    const std::size_t k = it - truth_t.begin();
    Eigen::Vector3d truth = truth_ecef[k];
    if (*it != f.t_s) {
      if (k == 0) continue;
      const double a = (f.t_s - truth_t[k - 1]) / (truth_t[k] - truth_t[k - 1]);
      truth = (1.0 - a) * truth_ecef[k - 1] + a * truth_ecef[k];
    }
    double lat, lon, alt;
    EcefToGeodetic(truth, &lat, &lon, &alt);
    const Eigen::Vector3d enu =
        EnuFromEcefRotation(lat, lon) *
        (GeodeticToEcef(f.lat_deg, f.lon_deg, f.alt_m) - truth);
    errors.push_back(enu.head<2>().norm());
    epx.push_back(f.epx_m);
    epy.push_back(f.epy_m);
    inside += std::fabs(enu.x()) <= f.epx_m && std::fabs(enu.y()) <= f.epy_m;
  }
  score.n = static_cast<int>(errors.size());
  if (score.n == 0) return score;
  double sum_sq = 0.0;
  for (double e : errors) {
    sum_sq += e * e;
    score.max_m = std::max(score.max_m, e);
  }
  score.rmse_m = std::sqrt(sum_sq / score.n);
  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  score.p95_m = sorted[static_cast<std::size_t>(0.95 * (score.n - 1))];
  score.median_epx_m = Median(epx);
  score.median_epy_m = Median(epy);
  score.inside_epx_epy = static_cast<double>(inside) / score.n;
  std::printf(
      "%s: %d epochs, n=%d (failed %d, cold restarts %d), RMSE %.2f m, Max "
      "%.2f m, p95 %.2f m, median epx %.2f m, median epy %.2f m, inside "
      "epx/epy %.1f %%, read+solve %.3f s\n",
      stem.c_str(), score.epochs, score.n, score.stats.failed,
      score.stats.cold_restarts, score.rmse_m, score.max_m, score.p95_m,
      score.median_epx_m, score.median_epy_m, 100.0 * score.inside_epx_epy,
      score.seconds);
  for (const auto& [reason, count] : score.stats.failures) {
    std::printf("  failed: %s x%d\n", reason.c_str(), count);
  }
  return score;
}

TEST(SppRealDataTest, BerlinPotsdamerPlatzNaiveWlsMatchesReference) {
  if (!std::filesystem::exists(kSmartLocDir)) {
    GTEST_SKIP() << "shared dataset not found: " << kSmartLocDir;
  }
  // README reference (naive WLS): n = 1372, RMSE 34.57 m, Max 79.40 m.
  const DriveScore s = ScoreDrive("Berlin_Potsdamer_Platz");
  EXPECT_GE(s.n, 1300);
  EXPECT_LT(s.rmse_m, 40.0);
  EXPECT_GT(s.rmse_m, 25.0);  // no outlier rejection: must not be "too good"
  EXPECT_LT(s.max_m, 120.0);
  EXPECT_GT(s.median_epx_m, 1.0);
  EXPECT_GT(s.median_epy_m, 1.0);
  EXPECT_LT(s.median_epx_m, 200.0);
}

TEST(SppRealDataTest, BerlinPotsdamerPlatzRtklibVariant) {
  if (!std::filesystem::exists(kSmartLocDir)) {
    GTEST_SKIP() << "shared dataset not found: " << kSmartLocDir;
  }
  // README reference (naive WLS): n = 1375, RMSE 35.58 m, Max 86.10 m.
  const DriveScore s = ScoreDrive("Berlin_Potsdamer_Platz_RTK");
  EXPECT_GE(s.n, 1300);
  EXPECT_LT(s.rmse_m, 41.0);
  EXPECT_GT(s.rmse_m, 25.0);
  EXPECT_LT(s.max_m, 130.0);
  EXPECT_GT(s.median_epx_m, 1.0);
  EXPECT_LT(s.median_epx_m, 200.0);
}

}  // namespace
}  // namespace pgloc
