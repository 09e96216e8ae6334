#include "sim/gnss_ranges.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <map>

#include "geo/ecef.h"
#include "gnss/spp.h"

namespace pgloc {
namespace {

// The canyon drive with (almost) no noise: sigma_cn0 at its lower bound
// gives ~1e-7 m of white noise, and no multipath.
SimRangeOptions NoiseFree() {
  SimRangeOptions o;
  o.sigma_cn0_m2hz = 1e-9;
  o.multipath_sigma_m = 0.0;
  return o;
}

StatusOr<SimulatedDrive> Canyon(const SimRangeOptions& o, uint64_t seed,
                                SimRangeReport* report) {
  return SimulateCanyonDrive(CanyonDriveProfile(), SimOptions(), o, seed,
                             report);
}

TEST(SimGnssRangesTest, OptionsAreValidatedWithTheFieldName) {
  SimRangeOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.bias_max_m = 5.0;  // below bias_min_m
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("bias_max_m"), std::string::npos) << why;
  o = SimRangeOptions();
  o.canyon_street_width_m = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("canyon_street_width_m"), std::string::npos) << why;
  SimulatedDrive sim;
  EXPECT_EQ(AddSimulatedPseudoranges(o, 1, &sim, nullptr).code(),
            StatusCode::kInvalidArgument);
}

TEST(SimGnssRangesTest, RangesAtTruthAreGeometryPlusClock) {
  SimRangeReport rep;
  auto sim = Canyon(NoiseFree(), 7, &rep);
  ASSERT_TRUE(sim.ok()) << sim.status().message();
  const Drive& d = sim->drive;
  ASSERT_GT(d.pseudoranges.size(), 200u);
  ASSERT_EQ(rep.truth.size(), d.pseudoranges.size());
  int los = 0, gps = 0, glo = 0;
  for (size_t k = 0; k < d.pseudoranges.size(); ++k) {
    const auto& ep = d.pseudoranges[k];
    ASSERT_EQ(rep.truth[k].size(), ep.ranges.size());
    std::map<int, double> clock;
    for (size_t j = 0; j < ep.ranges.size(); ++j) {
      const Pseudorange& pr = ep.ranges[j];
      const SimRangeTruth& tr = rep.truth[k][j];
      const Eigen::Vector3d sat(pr.sat_ecef_m[0], pr.sat_ecef_m[1],
                                pr.sat_ecef_m[2]);
      // The SPP's measurement model, recomputed here.
      const double geometric =
          (SagnacCorrectedSatellite(sat, tr.receiver_ecef_m) -
           tr.receiver_ecef_m)
              .norm();
      EXPECT_NEAR(geometric, tr.geometric_m, 1e-6);
      // Satellites are on their orbits: 20 000-26 600 km away.
      EXPECT_GT(geometric, 1.9e7);
      EXPECT_LT(geometric, 2.6e7);
      EXPECT_GE(pr.elevation_deg, 10.0);
      if (tr.episode < 0) {
        EXPECT_EQ(tr.nlos_bias_m, 0.0);
        // What is left is the recorded noise, ~1e-7 m here.
        EXPECT_NEAR(pr.range_m - tr.noise_m, geometric + tr.clock_m, 1e-6)
            << "epoch " << k << " satellite " << pr.sat_id;
        EXPECT_LT(std::abs(tr.noise_m), 1e-5);
        ++los;
      }
      if (clock.count(pr.system)) {
        EXPECT_EQ(clock[pr.system], tr.clock_m);  // one clock per system
      }
      clock[pr.system] = tr.clock_m;
      (pr.system == 4 ? glo : gps)++;
    }
    if (clock.count(1) && clock.count(4)) {
      // GLONASS = GPS + a constant inter-system bias within +-30 m.
      EXPECT_LE(std::abs(clock[4] - clock[1]), 30.0);
    }
  }
  EXPECT_GT(los, 1000);
  EXPECT_GT(gps, 500);
  EXPECT_GT(glo, 500);
  // The receiver is where the truth file says (RTK noise 1.5 cm).
  const SimRangeTruth& first = rep.truth.front().front();
  double lat, lon, alt;
  EcefToGeodetic(first.receiver_ecef_m, &lat, &lon, &alt);
  const TruthSample* ts = nullptr;
  for (const auto& t : d.truth) {
    if (t.t_s == d.pseudoranges.front().t_s) ts = &t;
  }
  ASSERT_NE(ts, nullptr);
  EXPECT_NEAR((lat - ts->lat_deg) * 111e3, 0.0, 0.1);
  EXPECT_NEAR((lon - ts->lon_deg) * 68e3, 0.0, 0.1);
  // The canyon hides satellites.
  EXPECT_GT(rep.blocked, 500);

  // A line-of-sight-only epoch: SPP lands on the truth.
  for (size_t k = 0; k < d.pseudoranges.size(); ++k) {
    bool clean = true;
    for (const auto& tr : rep.truth[k]) clean = clean && tr.episode < 0;
    if (!clean || d.pseudoranges[k].ranges.size() < 7) continue;
    auto sol =
        SolveSpp(d.pseudoranges[k], SppOptions::Naive(), nullptr, nullptr);
    ASSERT_TRUE(sol.has_value());
    EXPECT_LT((sol->ecef_m - rep.truth[k][0].receiver_ecef_m).norm(), 1e-3);
    break;
  }
}

// Each episode's group pulls naive SPP off towards the mirror image by what
// the built-in biases imply (the weighted least-squares response to them).
TEST(SimGnssRangesTest, ReflectedGroupPullsSppByTheBuiltInBias) {
  SimRangeReport rep;
  const SimRangeOptions o = NoiseFree();
  auto sim = Canyon(o, 7, &rep);
  ASSERT_TRUE(sim.ok()) << sim.status().message();
  const Drive& d = sim->drive;
  ASSERT_GE(rep.episodes.size(), 3u);
  for (const auto& e : rep.episodes) {
    EXPECT_GE(e.end_s - e.start_s, o.episode_min_s);
    EXPECT_LE(e.end_s - e.start_s, o.episode_max_s);
    EXPECT_GE(static_cast<int>(e.satellites.size()), o.group_min);
    EXPECT_LE(static_cast<int>(e.satellites.size()), o.group_max);
    EXPECT_GE(e.max_bias_m, o.bias_min_m);
    EXPECT_LE(e.max_bias_m, o.bias_max_m + 5.0);  // geometry moves a little
  }
  int checked = 0;
  double largest_pull = 0.0;
  for (size_t k = 0; k < d.pseudoranges.size(); ++k) {
    const auto& ep = d.pseudoranges[k];
    const auto& tr = rep.truth[k];
    int reflected = 0;
    for (const auto& t : tr) reflected += t.episode >= 0 ? 1 : 0;
    if (reflected == 0) continue;
    const Eigen::Vector3d rx = tr[0].receiver_ecef_m;
    double lat, lon, alt;
    EcefToGeodetic(rx, &lat, &lon, &alt);
    const Eigen::Matrix3d R = EnuFromEcefRotation(lat, lon);
    // Linear prediction: dx = (H^T W H)^-1 H^T W b.
    std::map<int, int> col;
    for (const auto& pr : ep.ranges) {
      if (!col.count(pr.system)) col[pr.system] = 3 + col.size();
    }
    const int n = 3 + static_cast<int>(col.size());
    const int m = static_cast<int>(ep.ranges.size());
    if (m < n + 1) continue;
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m, n);
    Eigen::VectorXd b(m), w(m);
    for (int j = 0; j < m; ++j) {
      const auto& pr = ep.ranges[j];
      const Eigen::Vector3d sat(pr.sat_ecef_m[0], pr.sat_ecef_m[1],
                                pr.sat_ecef_m[2]);
      const Eigen::Vector3d u =
          (SagnacCorrectedSatellite(sat, rx) - rx).normalized();
      H.block<1, 3>(j, 0) = -u.transpose();
      H(j, col[pr.system]) = 1.0;
      b(j) = tr[j].nlos_bias_m;
      w(j) = 1.0 / pr.variance_m2;
    }
    const Eigen::MatrixXd N = H.transpose() * w.asDiagonal() * H;
    const Eigen::VectorXd dx =
        N.ldlt().solve(H.transpose() * w.asDiagonal() * b);
    const Eigen::Vector3d predicted_enu = R * dx.head<3>();
    auto sol = SolveSpp(ep, SppOptions::Naive(), nullptr, nullptr);
    ASSERT_TRUE(sol.has_value()) << k;
    const Eigen::Vector3d err_enu = R * (sol->ecef_m - rx);
    const double pull = err_enu.head<2>().norm();
    largest_pull = std::max(largest_pull, pull);
    EXPECT_NEAR(err_enu.x(), predicted_enu.x(),
                0.05 * predicted_enu.norm() + 0.05)
        << "epoch " << k;
    EXPECT_NEAR(err_enu.y(), predicted_enu.y(),
                0.05 * predicted_enu.norm() + 0.05)
        << "epoch " << k;
    ++checked;
  }
  EXPECT_GT(checked, 30);
  // The groups are strong enough to matter: metres to tens of metres.
  EXPECT_GT(largest_pull, 5.0);
}

TEST(SimGnssRangesTest, SameSeedSameBytesOtherSeedOtherRanges) {
  auto a = Canyon(SimRangeOptions(), 3, nullptr);
  auto b = Canyon(SimRangeOptions(), 3, nullptr);
  auto c = Canyon(SimRangeOptions(), 4, nullptr);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  const auto& pa = a->drive.pseudoranges;
  const auto& pb = b->drive.pseudoranges;
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t k = 0; k < pa.size(); ++k) {
    ASSERT_EQ(pa[k].ranges.size(), pb[k].ranges.size());
    ASSERT_EQ(pa[k].t_s, pb[k].t_s);
    for (size_t j = 0; j < pa[k].ranges.size(); ++j) {
      ASSERT_EQ(std::memcmp(&pa[k].ranges[j].range_m, &pb[k].ranges[j].range_m,
                            sizeof(double)),
                0);
      ASSERT_EQ(std::memcmp(pa[k].ranges[j].sat_ecef_m,
                            pb[k].ranges[j].sat_ecef_m, 3 * sizeof(double)),
                0);
      ASSERT_EQ(pa[k].ranges[j].sat_id, pb[k].ranges[j].sat_id);
    }
  }
  ASSERT_EQ(a->drive.gnss.size(), b->drive.gnss.size());
  for (size_t k = 0; k < a->drive.gnss.size(); ++k) {
    ASSERT_EQ(a->drive.gnss[k].lat_deg, b->drive.gnss[k].lat_deg);
    ASSERT_EQ(a->drive.gnss[k].epx_m, b->drive.gnss[k].epx_m);
  }
  ASSERT_FALSE(c->drive.pseudoranges.empty());
  EXPECT_NE(c->drive.pseudoranges[0].ranges[0].range_m,
            pa[0].ranges[0].range_m);
}

}  // namespace
}  // namespace pgloc
