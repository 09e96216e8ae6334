// The pseudorange FDE of --gnss pseudorange (frontend/pseudorange_fde.h):
// the ranges the single-point solver's FDE excludes are dropped, the rest
// kept as they were; an epoch the solver cannot solve keeps every range.
#include "frontend/pseudorange_fde.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "geo/ecef.h"
#include "gnss/spp.h"

namespace pgloc {
namespace {

constexpr double kClockM = 1234.5;  // receiver clock bias, c * dt [m]

// A receiver near Berlin and GPS satellites at 20,200 km altitude seen at
// the given azimuths / elevations: ranges from the solver's own model
// (Sagnac-rotated geometric range plus the clock), each with a small
// deterministic error so the fit has residuals, C/N0 45 dB-Hz (sigma about
// 0.7 m in the default weighting).
class FdeEpochTest : public ::testing::Test {
 protected:
  const Eigen::Vector3d rx_ = GeodeticToEcef(52.509, 13.376, 50.0);

  Pseudorange Satellite(int sat_id, double az_deg, double el_deg,
                        double error_m) const {
    const double az = az_deg * M_PI / 180.0, el = el_deg * M_PI / 180.0;
    // Local ENU direction to ECEF; distance so the satellite is ~20,200 km
    // above the Earth (exactness does not matter, only consistency).
    const Eigen::Matrix3d ecef_from_enu =
        EnuFromEcefRotation(52.509, 13.376).transpose();
    const Eigen::Vector3d enu(std::cos(el) * std::sin(az),
                              std::cos(el) * std::cos(az), std::sin(el));
    const Eigen::Vector3d sat = rx_ + 2.2e7 * (ecef_from_enu * enu);
    Pseudorange pr;
    pr.sat_id = sat_id;
    pr.system = 1;
    for (int i = 0; i < 3; ++i) pr.sat_ecef_m[i] = sat(i);
    pr.range_m =
        (SagnacCorrectedSatellite(sat, rx_) - rx_).norm() + kClockM + error_m;
    pr.elevation_deg = el_deg;
    pr.cn0_dbhz = 45.0;
    return pr;
  }

  // Nine satellites all around the sky; `planted_m` is added to satellite
  // 5's range (0 = a clean epoch).
  PseudorangeEpoch Epoch(double t_s, double planted_m) const {
    const double az[] = {0, 40, 80, 120, 160, 200, 240, 280, 320};
    const double el[] = {70, 25, 45, 15, 60, 30, 50, 20, 35};
    const double noise[] = {0.3, -0.2, 0.1, -0.4, 0.2, 0.0, -0.1, 0.4, -0.3};
    PseudorangeEpoch e;
    e.t_s = t_s;
    for (int i = 0; i < 9; ++i)
      e.ranges.push_back(Satellite(i + 1, az[i], el[i],
                                   noise[i] + (i + 1 == 5 ? planted_m : 0.0)));
    return e;
  }
};

void ExpectSameRange(const Pseudorange& a, const Pseudorange& b) {
  EXPECT_EQ(a.sat_id, b.sat_id);
  EXPECT_EQ(a.system, b.system);
  EXPECT_EQ(a.range_m, b.range_m);
  EXPECT_EQ(a.cn0_dbhz, b.cn0_dbhz);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(a.sat_ecef_m[i], b.sat_ecef_m[i]);
}

TEST_F(FdeEpochTest, APlantedSixtyMetreRangeIsDroppedAndTheRestKept) {
  // The setting: SPP itself sees the planted range and excludes it.
  const PseudorangeEpoch planted = Epoch(10.0, 60.0);
  std::string why;
  const auto sol = SolveSpp(planted, SppOptions(), nullptr, &why);
  ASSERT_TRUE(sol.has_value()) << why;
  ASSERT_EQ(sol->excluded.size(), 1u);
  EXPECT_EQ(sol->excluded[0].sat_id, 5);

  const std::vector<PseudorangeEpoch> in = {Epoch(9.0, 0.0), planted};
  int dropped = -1;
  const std::vector<PseudorangeEpoch> out =
      DropFdeExcludedRanges(in, SppOptions(), &dropped);
  EXPECT_EQ(dropped, 1);
  ASSERT_EQ(out.size(), 2u);
  // The clean epoch is kept whole.
  EXPECT_EQ(out[0].t_s, 9.0);
  ASSERT_EQ(out[0].ranges.size(), 9u);
  for (size_t i = 0; i < 9; ++i)
    ExpectSameRange(out[0].ranges[i], in[0].ranges[i]);
  // The planted one loses satellite 5 only; the others in their order,
  // unchanged.
  EXPECT_EQ(out[1].t_s, 10.0);
  ASSERT_EQ(out[1].ranges.size(), 8u);
  size_t j = 0;
  for (const Pseudorange& pr : in[1].ranges) {
    if (pr.sat_id == 5) continue;
    ExpectSameRange(out[1].ranges[j++], pr);
  }
  for (const Pseudorange& pr : out[1].ranges) EXPECT_NE(pr.sat_id, 5);
}

TEST_F(FdeEpochTest, AnEpochSppCannotSolveKeepsAllItsRanges) {
  // Three satellites: too few for position and clock (and redundancy 1),
  // even with one of them 60 m long.
  PseudorangeEpoch few = Epoch(10.0, 60.0);
  few.ranges.erase(few.ranges.begin() + 5, few.ranges.end());
  few.ranges.erase(few.ranges.begin(), few.ranges.begin() + 2);
  ASSERT_EQ(few.ranges.size(), 3u);
  std::string why;
  EXPECT_FALSE(SolveSpp(few, SppOptions(), nullptr, &why).has_value());
  EXPECT_EQ(why.rfind("too few satellites", 0), 0u) << why;

  const std::vector<PseudorangeEpoch> in = {few, Epoch(11.0, 60.0)};
  int dropped = -1;
  const std::vector<PseudorangeEpoch> out =
      DropFdeExcludedRanges(in, SppOptions(), &dropped);
  ASSERT_EQ(out.size(), 2u);
  ASSERT_EQ(out[0].ranges.size(), 3u);
  for (size_t i = 0; i < 3; ++i)
    ExpectSameRange(out[0].ranges[i], few.ranges[i]);
  // Only the solvable epoch's planted range counts as dropped.
  EXPECT_EQ(out[1].ranges.size(), 8u);
  EXPECT_EQ(dropped, 1);
  // *dropped is optional.
  EXPECT_EQ(DropFdeExcludedRanges(in, SppOptions(), nullptr)[1].ranges.size(),
            8u);
}

TEST_F(FdeEpochTest, WithoutFdeNothingIsDropped) {
  SppOptions no_fde;
  no_fde.fde = false;
  int dropped = -1;
  const std::vector<PseudorangeEpoch> out =
      DropFdeExcludedRanges({Epoch(10.0, 60.0)}, no_fde, &dropped);
  EXPECT_EQ(dropped, 0);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].ranges.size(), 9u);
}

// LoadDrive's single-point solution (Drive::spp) is taken where it matches
// the epochs and the options, and only there.
TEST_F(FdeEpochTest, ASolutionOfTheSameEpochsAndOptionsIsReusedAndNoOther) {
  const std::vector<PseudorangeEpoch> in = {Epoch(10.0, 60.0),
                                            Epoch(11.0, 0.0)};
  SppRun run;
  run.options = SppOptions();
  ComputeFixes(in, run.options, nullptr, &run.reports);
  run.epochs_fingerprint = EpochsFingerprint(in);
  ASSERT_TRUE(run.Matches(in, SppOptions()));
  int dropped = -1;
  EXPECT_EQ(
      DropFdeExcludedRanges(in, SppOptions(), &dropped, &run)[0].ranges.size(),
      8u);
  EXPECT_EQ(dropped, 1);

  // Reused, not solved again: reports saying satellite 3 was excluded in
  // the clean epoch are what is applied.
  SppRun marked = run;
  ASSERT_TRUE(marked.reports[1].solution.has_value());
  marked.reports[1].solution->excluded = {{1, 3}};
  std::vector<PseudorangeEpoch> out =
      DropFdeExcludedRanges(in, SppOptions(), &dropped, &marked);
  EXPECT_EQ(dropped, 2);
  ASSERT_EQ(out[1].ranges.size(), 8u);
  for (const Pseudorange& pr : out[1].ranges) EXPECT_NE(pr.sat_id, 3);

  // Other options, or an epoch changed since: solved here, the marks unused.
  SppOptions other;
  other.fde_max_exclusions = 9;
  EXPECT_FALSE(marked.Matches(in, other));
  out = DropFdeExcludedRanges(in, other, &dropped, &marked);
  EXPECT_EQ(dropped, 1);
  EXPECT_EQ(out[1].ranges.size(), 9u);
  std::vector<PseudorangeEpoch> changed = in;
  changed[1].ranges[0].range_m += 1e-6;
  EXPECT_FALSE(marked.Matches(changed, SppOptions()));
  out = DropFdeExcludedRanges(changed, SppOptions(), &dropped, &marked);
  EXPECT_EQ(dropped, 1);
  EXPECT_EQ(out[1].ranges.size(), 9u);
  EXPECT_FALSE(marked.Matches({in[0]}, SppOptions()));
}

TEST(SameSppOptionsTest, EveryFieldCounts) {
  EXPECT_TRUE(SameSppOptions(SppOptions(), SppOptions()));
  EXPECT_FALSE(SameSppOptions(SppOptions(), SppOptions::Naive()));
  SppOptions a;
  a.ep_floor_m = 14.0;
  EXPECT_FALSE(SameSppOptions(SppOptions(), a));
  SppOptions b;
  b.fde_drop_unresolved = true;
  EXPECT_FALSE(SameSppOptions(SppOptions(), b));
  SppOptions c;
  c.min_redundancy = 2;
  EXPECT_FALSE(SameSppOptions(SppOptions(), c));
}

}  // namespace
}  // namespace pgloc
