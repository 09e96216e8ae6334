#include "gnss/spp.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "common/angles.h"
#include "geo/ecef.h"
#include "io/gnss/smartloc_reader.h"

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
  o = SppOptions();
  o.fde_false_alarm = 1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("fde_false_alarm"), std::string::npos);
  o = SppOptions();
  o.model_a_m = o.model_b_m = o.model_cn0_m2hz = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("model_a_m"), std::string::npos);
  o = SppOptions();
  o.covariance_inflation = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("covariance_inflation"), std::string::npos);
  o = SppOptions();
  o.ep_floor_m = -1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("ep_floor_m"), std::string::npos);
  o = SppOptions();
  o.fde_robust_scale = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("fde_robust_scale"), std::string::npos);
  o = SppOptions();
  o.glonass_sigma_factor = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("glonass_sigma_factor"), std::string::npos);
  EXPECT_TRUE(SppOptions::Naive().IsValid(&error)) << error;
}

TEST(SppOptionsTest, NaiveIsTheOriginalSolver) {
  const SppOptions n = SppOptions::Naive();
  EXPECT_EQ(n.weighting, SppWeighting::kFile);
  EXPECT_FALSE(n.fde);
  EXPECT_TRUE(n.scale_by_variance_factor);
  EXPECT_EQ(n.min_variance_factor, 1.0);
  EXPECT_EQ(n.covariance_inflation, 1.0);
  EXPECT_EQ(n.ep_floor_m, 0.0);
  EXPECT_EQ(n.elevation_mask_deg, 0.0);
  EXPECT_EQ(n.min_cn0_dbhz, 0.0);
}

TEST(SppOptionsTest, NamesRoundTrip) {
  for (SppWeighting w : {SppWeighting::kFile, SppWeighting::kConstant,
                         SppWeighting::kModel, SppWeighting::kFilePlusModel}) {
    const auto parsed = ParseSppWeighting(SppWeightingName(w));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, w);
  }
  for (RobustStart r : {RobustStart::kNone, RobustStart::kCauchy,
                        RobustStart::kOneSidedCauchy}) {
    const auto parsed = ParseRobustStart(RobustStartName(r));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, r);
  }
  EXPECT_FALSE(ParseSppWeighting("elevation").ok());
  EXPECT_FALSE(ParseRobustStart("huber").ok());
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
  // Without exclusion: this tests the range model, not FDE.
  const SppOptions naive = SppOptions::Naive();
  const auto first =
      SolveSpp(MakeEpoch(GoodSky(), Sagnac::kFirstOrder), naive, nullptr, &why);
  ASSERT_TRUE(first.has_value()) << why;
  EXPECT_LT((first->ecef_m - Receiver()).norm(), 0.01);
  // Ranges without Earth rotation put the solution metres off: the
  // correction is really applied.
  const auto none =
      SolveSpp(MakeEpoch(GoodSky(), Sagnac::kNone), naive, nullptr, &why);
  ASSERT_TRUE(none.has_value()) << why;
  EXPECT_GT((none->ecef_m - Receiver()).norm(), 1.0);
}

TEST(SppTest, CovarianceIsGeometryInEnu) {
  // With exact ranges s0^2 ~ 0 and min_variance_factor = 1, the covariance
  // is the a-priori (H^T W H)^-1; rebuild it from the local az/el directly.
  const std::vector<Sat> sky = GoodSky();
  std::string why;
  const auto sol = SolveSpp(MakeEpoch(sky, Sagnac::kRotation),
                            SppOptions::Naive(), nullptr, &why);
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
  SppOptions opt = SppOptions::Naive();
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
  SppOptions scaled = SppOptions::Naive();
  SppOptions apriori = SppOptions::Naive();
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

  SppOptions equal = SppOptions::Naive();
  equal.weighting = SppWeighting::kConstant;
  equal.default_sigma_m = 3.0;
  equal.scale_by_variance_factor = false;
  std::vector<Sat> sky = GoodSky();
  for (Sat& s : sky) s.variance_m2 = 9.0;
  const auto e1 = SolveSpp(epoch, equal, nullptr, &why);
  const auto e2 = SolveSpp(MakeEpoch(sky, Sagnac::kRotation),
                           SppOptions::Naive(), nullptr, &why);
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

// ---- Weighting ------------------------------------------------------------

TEST(SppWeightingTest, ModelVariancesAreTheWeights) {
  // Different elevations, C/N0 and file variances; the covariance must be
  // (H^T W H)^-1 with W from the chosen variance source.
  std::vector<Sat> sky = GoodSky();
  PseudorangeEpoch epoch = MakeEpoch(sky, Sagnac::kRotation);
  const double cn0[] = {50, 44, 31, 47, 27, 35, 42, 38, 40, 46};
  for (std::size_t i = 0; i < sky.size(); ++i) {
    epoch.ranges[i].cn0_dbhz = cn0[i];
  }
  auto expected_cov = [&](auto variance_of) {
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(sky.size(), 5);
    Eigen::VectorXd w(sky.size());
    for (std::size_t i = 0; i < sky.size(); ++i) {
      h.row(i).head<3>() = -LosEnu(sky[i]).transpose();
      h(i, sky[i].system == 1 ? 3 : 4) = 1.0;
      w(i) = 1.0 / variance_of(i);
    }
    return Eigen::MatrixXd((h.transpose() * w.asDiagonal() * h).inverse());
  };
  SppOptions o;
  o.fde = false;
  o.scale_by_variance_factor = false;
  o.covariance_inflation = 1.0;
  o.ep_floor_m = 0.0;
  o.model_a_m = 0.8;
  o.model_b_m = 0.5;
  o.model_cn0_m2hz = 1.61e4;
  o.glonass_sigma_factor = 1.5;
  auto model = [&](std::size_t i) {
    const double s = std::sin(DegToRad(std::max(sky[i].el_deg, 5.0)));
    const double f = sky[i].system == 4 ? 1.5 : 1.0;
    return f * f *
           (0.64 + 0.25 / (s * s) + 1.61e4 * std::pow(10.0, -cn0[i] / 10.0));
  };
  std::string why;
  for (SppWeighting weighting :
       {SppWeighting::kModel, SppWeighting::kFilePlusModel}) {
    o.weighting = weighting;
    const auto sol = SolveSpp(epoch, o, nullptr, &why);
    ASSERT_TRUE(sol.has_value()) << why;
    const Eigen::MatrixXd cov = expected_cov([&](std::size_t i) {
      return model(i) + (weighting == SppWeighting::kFilePlusModel
                             ? sky[i].variance_m2
                             : 0.0);
    });
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(sol->enu_cov_m2(r, c), cov(r, c),
                    1e-4 * std::fabs(cov(0, 0)))
            << SppWeightingName(weighting) << " " << r << "," << c;
      }
    }
  }
}

// ---- Fault detection and exclusion ---------------------------------------

TEST(SppFdeTest, CleanEpochExcludesNothing) {
  // Exact ranges, and ranges with errors of half a model sigma.
  const std::vector<Sat> sky = GoodSky();
  std::vector<double> noise;
  for (std::size_t i = 0; i < sky.size(); ++i) {
    noise.push_back((i % 2 ? 0.35 : -0.35) * (sky[i].system == 4 ? 1.5 : 1.0));
  }
  for (const auto& errors : {std::vector<double>(), noise}) {
    for (RobustStart start : {RobustStart::kNone, RobustStart::kCauchy,
                              RobustStart::kOneSidedCauchy}) {
      SppOptions o;
      o.fde_robust_start = start;
      std::string why;
      const auto sol =
          SolveSpp(MakeEpoch(sky, Sagnac::kRotation, errors), o, nullptr, &why);
      ASSERT_TRUE(sol.has_value()) << why;
      EXPECT_TRUE(sol->excluded.empty()) << RobustStartName(start);
      EXPECT_TRUE(sol->test_passed);
      EXPECT_EQ(sol->num_used, 10);
      EXPECT_EQ(sol->redundancy, 5);
      EXPECT_LE(sol->test_statistic, sol->test_threshold);
      EXPECT_NEAR(sol->test_threshold, 20.515, 1e-3);  // chi2(0.999, 5)
      EXPECT_LT(HorizontalError(sol->ecef_m, Receiver()), 1.0);
    }
  }
}

TEST(SppFdeTest, ExcludesExactlyTheBiasedSatellite) {
  // +80 m on each satellite in turn (a reflection), for the robust start
  // and for classic RAIM; then -80 m with the two-sided variants.
  const std::vector<Sat> sky = GoodSky();
  struct Case {
    RobustStart start;
    bool positive_only;
    double bias_m;
  };
  const Case cases[] = {{RobustStart::kOneSidedCauchy, true, 80.0},
                        {RobustStart::kNone, true, 80.0},
                        {RobustStart::kNone, false, 80.0},
                        {RobustStart::kCauchy, false, 80.0},
                        {RobustStart::kNone, false, -80.0},
                        {RobustStart::kCauchy, false, -80.0}};
  for (const Case& c : cases) {
    for (std::size_t bad = 0; bad < sky.size(); ++bad) {
      std::vector<double> errors(sky.size(), 0.0);
      errors[bad] = c.bias_m;
      const PseudorangeEpoch epoch = MakeEpoch(sky, Sagnac::kRotation, errors);
      SppOptions o;
      o.fde_robust_start = c.start;
      o.fde_positive_only = c.positive_only;
      std::string why;
      const auto sol = SolveSpp(epoch, o, nullptr, &why);
      ASSERT_TRUE(sol.has_value()) << why;
      const std::string label = RobustStartName(c.start) + " bias " +
                                std::to_string(c.bias_m) + " on " +
                                std::to_string(bad);
      ASSERT_EQ(sol->excluded.size(), 1u) << label;
      EXPECT_EQ(sol->excluded[0].sat_id, epoch.ranges[bad].sat_id) << label;
      EXPECT_EQ(sol->excluded[0].system, epoch.ranges[bad].system) << label;
      EXPECT_EQ(sol->num_used, 9);
      EXPECT_TRUE(sol->test_passed) << label;
      EXPECT_LT(HorizontalError(sol->ecef_m, Receiver()), 1.0) << label;
      EXPECT_LT((sol->ecef_m - Receiver()).norm(), 1.0) << label;
    }
  }
  // Without FDE the same bias moves the fix by metres.
  std::vector<double> errors(sky.size(), 0.0);
  errors[2] = 80.0;
  SppOptions off;
  off.fde = false;
  std::string why;
  const auto raw =
      SolveSpp(MakeEpoch(sky, Sagnac::kRotation, errors), off, nullptr, &why);
  ASSERT_TRUE(raw.has_value()) << why;
  EXPECT_TRUE(raw->excluded.empty());
  EXPECT_FALSE(raw->test_passed);
  EXPECT_GT(HorizontalError(raw->ecef_m, Receiver()), 3.0);
}

TEST(SppFdeTest, TwoReflectionsAreBothExcluded) {
  const std::vector<Sat> sky = GoodSky();
  std::vector<double> errors(sky.size(), 0.0);
  errors[1] = 45.0;  // GPS
  errors[7] = 70.0;  // GLONASS
  const PseudorangeEpoch epoch = MakeEpoch(sky, Sagnac::kRotation, errors);
  std::string why;
  const auto sol = SolveSpp(epoch, SppOptions(), nullptr, &why);
  ASSERT_TRUE(sol.has_value()) << why;
  ASSERT_EQ(sol->excluded.size(), 2u);
  std::vector<int> ids = {sol->excluded[0].sat_id, sol->excluded[1].sat_id};
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<int>{2, 8}));
  EXPECT_LT((sol->ecef_m - Receiver()).norm(), 1.0);
}

TEST(SppFdeTest, LimitsStopExclusionAndAreReported) {
  // 6 GPS satellites (4 unknowns, redundancy 2), two of them reflected:
  // fde_min_satellites = 6 forbids any exclusion, the test keeps failing.
  const std::vector<Sat> all = GoodSky();
  const std::vector<Sat> sky(all.begin(), all.begin() + 6);
  const std::vector<double> errors = {0, 60, 0, 0, 90, 0};
  const PseudorangeEpoch epoch = MakeEpoch(sky, Sagnac::kRotation, errors);
  SppOptions o;
  std::string why;
  auto sol = SolveSpp(epoch, o, nullptr, &why);
  ASSERT_TRUE(sol.has_value()) << why;
  EXPECT_TRUE(sol->excluded.empty());
  EXPECT_FALSE(sol->test_passed);
  EXPECT_GT(sol->variance_factor, 100.0);
  // Its epx/epy carry the variance factor: far beyond the floor.
  EXPECT_GT(sol->epx_m, 2.0 * (2.0 * o.ep_floor_m));

  o.fde_drop_unresolved = true;
  EXPECT_FALSE(SolveSpp(epoch, o, nullptr, &why).has_value());
  EXPECT_EQ(why.rfind("fault not excluded", 0), 0u) << why;

  o = SppOptions();
  o.fde_max_exclusions = 0;
  std::vector<double> one(10, 0.0);
  one[3] = 80.0;
  sol = SolveSpp(MakeEpoch(all, Sagnac::kRotation, one), o, nullptr, &why);
  ASSERT_TRUE(sol.has_value()) << why;
  EXPECT_TRUE(sol->excluded.empty());
  EXPECT_FALSE(sol->test_passed);
}

// ---- epx / epy ------------------------------------------------------------

TEST(SppEpxTest, GrowWithGeometryAndResidualsAboveTheFloor) {
  SppOptions o;
  o.fde = false;  // keep every range, so the residuals stay bad
  std::string why;
  auto solve = [&](const std::vector<Sat>& sky,
                   const std::vector<double>& errors) {
    auto s =
        SolveSpp(MakeEpoch(sky, Sagnac::kRotation, errors), o, nullptr, &why);
    EXPECT_TRUE(s.has_value()) << why;
    return s.value_or(SppSolution());
  };
  const SppSolution good = solve(GoodSky(), {});
  // Floor: 2 * 15 m at least, whatever the geometry.
  EXPECT_GE(good.epx_m, 2.0 * o.ep_floor_m);
  EXPECT_GE(good.epy_m, 2.0 * o.ep_floor_m);
  EXPECT_LT(good.epx_m, 2.0 * o.ep_floor_m + 1.0);
  // Satellites only towards north and south, C/N0 as in a canyon street.
  std::vector<Sat> canyon = {{0, 20, 1, 25},   {5, 60, 1, 25},
                             {175, 30, 1, 25}, {185, 70, 1, 25},
                             {355, 40, 1, 25}, {180, 50, 1, 25}};
  PseudorangeEpoch c = MakeEpoch(canyon, Sagnac::kRotation);
  for (Pseudorange& pr : c.ranges) pr.cn0_dbhz = 30.0;
  const auto street = SolveSpp(c, o, nullptr, &why);
  ASSERT_TRUE(street.has_value()) << why;
  EXPECT_GT(street->epx_m, 2.0 * street->epy_m);
  EXPECT_GT(street->epx_m, 1.5 * good.epx_m);
  // Residuals of tens of metres (the variance factor) widen them too.
  const SppSolution noisy =
      solve(GoodSky(), {30, -25, 18, -40, 22, 35, -15, 28, -33, 12});
  EXPECT_GT(noisy.variance_factor, 100.0);
  EXPECT_GT(noisy.epx_m, 2.0 * good.epx_m);
  EXPECT_GT(noisy.epy_m, 2.0 * good.epy_m);
  // The covariance carries inflation and floor: epx = 2 sqrt(cov(0, 0)).
  EXPECT_NEAR(noisy.epx_m, 2.0 * std::sqrt(noisy.enu_cov_m2(0, 0)), 1e-9);
}

TEST(SppFdeTest, ComputeFixesCountsExclusions) {
  std::vector<PseudorangeEpoch> epochs;
  epochs.push_back(MakeEpoch(GoodSky(), Sagnac::kRotation));
  epochs.back().t_s = 1.0;
  std::vector<double> errors(10, 0.0);
  errors[4] = 80.0;
  epochs.push_back(MakeEpoch(GoodSky(), Sagnac::kRotation, errors));
  epochs.back().t_s = 2.0;
  errors[4] = 0.0;
  errors[0] = 50.0;
  errors[8] = 65.0;
  epochs.push_back(MakeEpoch(GoodSky(), Sagnac::kRotation, errors));
  epochs.back().t_s = 3.0;
  epochs.push_back(PseudorangeEpoch());
  epochs.back().t_s = 4.0;
  SppStats stats;
  std::vector<SppEpochReport> reports;
  const std::vector<GnssFix> fixes =
      ComputeFixes(epochs, SppOptions(), &stats, &reports);
  ASSERT_EQ(fixes.size(), 3u);
  EXPECT_EQ(stats.solved, 3);
  EXPECT_EQ(stats.failed, 1);
  EXPECT_EQ(stats.excluded_satellites, 3);
  EXPECT_EQ(stats.epochs_with_exclusion, 2);
  EXPECT_EQ(stats.exclusions_per_epoch,
            (std::map<int, int>{{0, 1}, {1, 1}, {2, 1}}));
  EXPECT_EQ(stats.test_failed, 0);
  ASSERT_EQ(reports.size(), 4u);
  EXPECT_EQ(reports[1].t_s, 2.0);
  ASSERT_TRUE(reports[1].solution.has_value());
  ASSERT_EQ(reports[1].solution->excluded.size(), 1u);
  EXPECT_EQ(reports[1].solution->excluded[0].sat_id, 5);
  EXPECT_FALSE(reports[3].solution.has_value());
  EXPECT_EQ(reports[3].why_not.rfind("too few satellites", 0), 0u);
  EXPECT_EQ(fixes[1].num_satellites, 9);
  EXPECT_EQ(fixes[2].num_satellites, 8);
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
  double acc_m = 0.0, prec_m = 0.0;  // paper section 7.2: |mean|, std
  double median_epx_m = 0.0, median_epy_m = 0.0;
  // Shares of fixes with |east| <= epx, |north| <= epy, and both.
  double inside_east = 0.0, inside_north = 0.0, inside_both = 0.0;
  SppStats stats;
  double seconds = 0.0;
};

// The drive, read once per test binary.
const Drive* CachedDrive(const std::string& stem) {
  static std::map<std::string, Drive>* cache = new std::map<std::string, Drive>;
  auto it = cache->find(stem);
  if (it != cache->end()) return &it->second;
  StatusOr<Drive> drive = ReadSmartLoc(kSmartLocDir + "/" + stem + "_Input.txt",
                                       kSmartLocDir + "/" + stem + "_GT.txt");
  EXPECT_TRUE(drive.ok()) << drive.status().message();
  if (!drive.ok()) return nullptr;
  return &cache->emplace(stem, std::move(*drive)).first->second;
}

// Fixes against the truth, linearly interpolated in ECEF at the fix time.
DriveScore ScoreDrive(const std::string& stem, const SppOptions& options,
                      const std::string& label) {
  DriveScore score;
  const Drive* drive = CachedDrive(stem);
  if (drive == nullptr) return score;
  const auto start = std::chrono::steady_clock::now();
  const std::vector<GnssFix> fixes =
      ComputeFixes(drive->pseudoranges, options, &score.stats);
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
  std::vector<Eigen::Vector2d> errors;
  std::vector<double> epx, epy;
  int east = 0, north = 0, both = 0;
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
    errors.push_back(enu.head<2>());
    epx.push_back(f.epx_m);
    epy.push_back(f.epy_m);
    const bool e = std::fabs(enu.x()) <= f.epx_m;
    const bool n = std::fabs(enu.y()) <= f.epy_m;
    east += e;
    north += n;
    both += e && n;
  }
  score.n = static_cast<int>(errors.size());
  if (score.n < 2) return score;
  double sum_sq = 0.0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  std::vector<double> norms;
  for (const Eigen::Vector2d& e : errors) {
    sum_sq += e.squaredNorm();
    mean += e;
    norms.push_back(e.norm());
    score.max_m = std::max(score.max_m, e.norm());
  }
  mean /= score.n;
  double spread = 0.0;
  for (const Eigen::Vector2d& e : errors) spread += (e - mean).squaredNorm();
  score.rmse_m = std::sqrt(sum_sq / score.n);
  score.acc_m = mean.norm();
  score.prec_m = std::sqrt(spread / (score.n - 1));
  std::sort(norms.begin(), norms.end());
  score.p95_m = norms[static_cast<std::size_t>(0.95 * (score.n - 1))];
  score.median_epx_m = Median(epx);
  score.median_epy_m = Median(epy);
  score.inside_east = static_cast<double>(east) / score.n;
  score.inside_north = static_cast<double>(north) / score.n;
  score.inside_both = static_cast<double>(both) / score.n;
  std::printf(
      "%s, %s: %d epochs, n=%d (failed %d), RMSE %.2f, Max %.2f, Acc %.2f, "
      "Prec %.2f, p95 %.2f m; median epx/epy %.1f/%.1f m, inside epx %.1f "
      "%%, epy %.1f %%, both %.1f %%; excluded %d in %d epochs, test still "
      "failing %d; %.3f s\n",
      stem.c_str(), label.c_str(), score.epochs, score.n, score.stats.failed,
      score.rmse_m, score.max_m, score.acc_m, score.prec_m, score.p95_m,
      score.median_epx_m, score.median_epy_m, 100.0 * score.inside_east,
      100.0 * score.inside_north, 100.0 * score.inside_both,
      score.stats.excluded_satellites, score.stats.epochs_with_exclusion,
      score.stats.test_failed, score.seconds);
  for (const auto& [reason, count] : score.stats.failures) {
    std::printf("  failed: %s x%d\n", reason.c_str(), count);
  }
  return score;
}

TEST(SppRealDataTest, NaiveReproducesTheDatasetReadme) {
  if (!std::filesystem::exists(kSmartLocDir)) {
    GTEST_SKIP() << "shared dataset not found: " << kSmartLocDir;
  }
  // The dataset README's naive WLS: n = 1372, RMSE 34.57 m, Max 79.40 m,
  // Acc 10.87 m, Prec 32.83 m (its p95 61.96 m takes another quantile).
  const DriveScore s =
      ScoreDrive("Berlin_Potsdamer_Platz", SppOptions::Naive(), "Naive()");
  EXPECT_EQ(s.n, 1372);
  EXPECT_NEAR(s.rmse_m, 34.57, 0.005);
  EXPECT_NEAR(s.max_m, 79.40, 0.005);
  EXPECT_NEAR(s.acc_m, 10.87, 0.005);
  EXPECT_NEAR(s.prec_m, 32.83, 0.005);
  EXPECT_NEAR(s.p95_m, 61.96, 0.05);
  EXPECT_EQ(s.stats.excluded_satellites, 0);
  // Its epx/epy are overconfident: fewer than half inside both.
  EXPECT_LT(s.inside_both, 0.5);
}

TEST(SppRealDataTest, NaiveReproducesTheDatasetReadmeRtklibVariant) {
  if (!std::filesystem::exists(kSmartLocDir)) {
    GTEST_SKIP() << "shared dataset not found: " << kSmartLocDir;
  }
  // README: n = 1375, RMSE 35.58 m, Max 86.10 m, Acc 10.57 m, Prec 33.98 m.
  const DriveScore s =
      ScoreDrive("Berlin_Potsdamer_Platz_RTK", SppOptions::Naive(), "Naive()");
  EXPECT_EQ(s.n, 1375);
  EXPECT_NEAR(s.rmse_m, 35.58, 0.005);
  EXPECT_NEAR(s.max_m, 86.10, 0.02);
  EXPECT_NEAR(s.acc_m, 10.57, 0.005);
  EXPECT_NEAR(s.prec_m, 33.98, 0.02);
  EXPECT_LT(s.inside_both, 0.5);
}

// The default (robust) solver; bands around the measured figures (header
// comment of gnss/spp.h).
void ExpectRobustBands(const DriveScore& s, int epochs) {
  EXPECT_EQ(s.n, epochs);  // no epoch lost to FDE
  EXPECT_LT(s.rmse_m, 23.0);
  EXPECT_GT(s.rmse_m, 15.0);  // single epochs in a canyon: not magic
  EXPECT_LT(s.max_m, 75.0);
  EXPECT_LT(s.p95_m, 50.0);
  EXPECT_LT(s.acc_m, 7.0);
  // Honest epx/epy: ~95 % per axis.
  EXPECT_GE(s.inside_east, 0.95);
  EXPECT_GE(s.inside_north, 0.90);
  EXPECT_GE(s.inside_both, 0.88);
  EXPECT_GT(s.stats.excluded_satellites, 5000);
  // s.seconds is printed above, not asserted: speed is the benchmarks'
  // business (a sanitizer build on a loaded machine takes 4x as long).
}

TEST(SppRealDataTest, RobustDefault) {
  if (!std::filesystem::exists(kSmartLocDir)) {
    GTEST_SKIP() << "shared dataset not found: " << kSmartLocDir;
  }
  const DriveScore naive =
      ScoreDrive("Berlin_Potsdamer_Platz", SppOptions::Naive(), "Naive()");
  const DriveScore s =
      ScoreDrive("Berlin_Potsdamer_Platz", SppOptions(), "default");
  ExpectRobustBands(s, 1372);
  EXPECT_LT(s.rmse_m, 0.7 * naive.rmse_m);
  EXPECT_LT(s.max_m, naive.max_m);
}

TEST(SppRealDataTest, RobustDefaultRtklibVariant) {
  if (!std::filesystem::exists(kSmartLocDir)) {
    GTEST_SKIP() << "shared dataset not found: " << kSmartLocDir;
  }
  const DriveScore naive =
      ScoreDrive("Berlin_Potsdamer_Platz_RTK", SppOptions::Naive(), "Naive()");
  const DriveScore s =
      ScoreDrive("Berlin_Potsdamer_Platz_RTK", SppOptions(), "default");
  ExpectRobustBands(s, 1375);
  EXPECT_LT(s.rmse_m, 0.7 * naive.rmse_m);
  EXPECT_LT(s.max_m, naive.max_m);
}

TEST(SppRealDataTest, WhatEachPartAdds) {
  if (!std::filesystem::exists(kSmartLocDir)) {
    GTEST_SKIP() << "shared dataset not found: " << kSmartLocDir;
  }
  // Weighting alone, classic RAIM, the robust start; then the epx/epy
  // calibration on its own. Printed for the record; asserted only where
  // the ordering is the point.
  for (const std::string stem :
       {"Berlin_Potsdamer_Platz", "Berlin_Potsdamer_Platz_RTK"}) {
    SppOptions weighting = SppOptions();
    weighting.fde = false;
    SppOptions classic = SppOptions();
    classic.fde_robust_start = RobustStart::kNone;
    classic.fde_positive_only = false;
    SppOptions uncalibrated = SppOptions();
    uncalibrated.covariance_inflation = 1.0;
    uncalibrated.ep_floor_m = 0.0;
    SppOptions naive_calibrated = SppOptions::Naive();
    naive_calibrated.covariance_inflation = 9.0;
    naive_calibrated.ep_floor_m = 15.0;
    const DriveScore w = ScoreDrive(stem, weighting, "C/N0 weighting, no FDE");
    const DriveScore c = ScoreDrive(stem, classic, "C/N0 + classic RAIM");
    const DriveScore r = ScoreDrive(stem, SppOptions(), "default");
    const DriveScore u =
        ScoreDrive(stem, uncalibrated, "default, epx uncalibrated");
    ScoreDrive(stem, naive_calibrated, "Naive(), epx calibrated");
    EXPECT_LT(r.rmse_m, w.rmse_m);
    EXPECT_LT(r.rmse_m, c.rmse_m);
    EXPECT_EQ(w.stats.excluded_satellites, 0);
    // Same fixes, only the bounds differ.
    EXPECT_EQ(u.rmse_m, r.rmse_m);
    EXPECT_LT(u.inside_both, 0.5);
  }
}

}  // namespace
}  // namespace pgloc
