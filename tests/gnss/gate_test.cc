#include "gnss/gate.h"

#include <gtest/gtest.h>

namespace pgloc {
namespace {

// A car driving east at 10 m/s; odometry is exact. Fix 5 is a 6 m jump
// north (a multipath outlier) and fix 8 a 1 m lateral wobble.
std::vector<GateInput> CraftedSequence() {
  std::vector<GateInput> in;
  for (int k = 0; k < 10; ++k) {
    GateInput g;
    g.t_s = k;
    g.utm_m = Eigen::Vector2d(500000.0 + 10.0 * k, 5700000.0);
    g.odometry = Pose2(10.0 * k, 0.0, 0.0);
    in.push_back(g);
  }
  in[5].utm_m.y() += 6.0;
  in[8].utm_m.y() += 1.0;
  return in;
}

TEST(GateTest, AndGateRejectsOutlierAndItsNeighbours) {
  GateOptions o;  // 3 m, 1.5 deg
  o.mode = GateMode::kAnd;
  const auto d = GateFixes(CraftedSequence(), o);
  EXPECT_FALSE(d[0].accepted);  // nothing to compare with
  EXPECT_EQ(d[0].reason, "no previous fix to check against");
  EXPECT_TRUE(d[1].accepted);   // translation only (no course yet)
  EXPECT_TRUE(d[2].accepted);
  EXPECT_TRUE(d[4].accepted);
  EXPECT_FALSE(d[5].accepted);  // the jump
  EXPECT_FALSE(d[6].accepted);  // compared against the outlier
  EXPECT_FALSE(d[7].accepted);  // course before it still bent by the outlier
  // A 1 m wobble bends the course by ~5.7 deg: the heading half rejects it.
  EXPECT_FALSE(d[8].accepted);
  EXPECT_NEAR(d[8].heading_diff_deg, 5.71, 0.01);
  EXPECT_NEAR(d[5].translation_diff_m, 6.0, 0.5);
}

TEST(GateTest, TranslationGateKeepsSmallWobbles) {
  GateOptions o;
  o.mode = GateMode::kTranslation;
  const auto d = GateFixes(CraftedSequence(), o);
  EXPECT_FALSE(d[5].accepted);
  EXPECT_FALSE(d[6].accepted);
  EXPECT_TRUE(d[8].accepted);
  EXPECT_TRUE(d[9].accepted);
  EXPECT_LT(d[8].translation_diff_m, 3.0);
}

TEST(GateTest, OrGateIsWeakerThanAnd) {
  GateOptions o_and, o_or;
  o_and.mode = GateMode::kAnd;
  o_or.mode = GateMode::kOr;
  const auto a = GateFixes(CraftedSequence(), o_and);
  const auto b = GateFixes(CraftedSequence(), o_or);
  int na = 0, nb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    na += a[i].accepted;
    nb += b[i].accepted;
    if (a[i].accepted) {
      EXPECT_TRUE(b[i].accepted) << i;
    }
  }
  EXPECT_LT(na, nb);
}

TEST(GateTest, OffKeepsEverythingWithOdometry) {
  GateOptions o;
  o.mode = GateMode::kOff;
  auto in = CraftedSequence();
  in[3].odometry.reset();
  const auto d = GateFixes(in, o);
  for (size_t i = 0; i < d.size(); ++i) EXPECT_EQ(d[i].accepted, i != 3) << i;
}

TEST(GateTest, StandstillComparesDistances) {
  // Parked: GNSS jitters 0.5 m, odometry says 0 m. Courses are undefined.
  std::vector<GateInput> in;
  for (int k = 0; k < 4; ++k) {
    GateInput g;
    g.t_s = k;
    g.utm_m = Eigen::Vector2d(0.5 * (k % 2), 0.0);
    g.odometry = Pose2();
    in.push_back(g);
  }
  in[3].utm_m.x() = 4.0;
  const auto d = GateFixes(in, GateOptions());
  EXPECT_TRUE(d[1].accepted);
  EXPECT_EQ(d[1].heading_diff_deg, -1.0);
  EXPECT_TRUE(d[2].accepted);
  EXPECT_FALSE(d[3].accepted);
}

TEST(GateTest, ParsesModes) {
  EXPECT_EQ(*ParseGateMode("or"), GateMode::kOr);
  EXPECT_FALSE(ParseGateMode("maybe").ok());
}

}  // namespace
}  // namespace pgloc
