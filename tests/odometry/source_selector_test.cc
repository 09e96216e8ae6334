#include "odometry/source_selector.h"

#include <gtest/gtest.h>

#include <cmath>

namespace pgloc {
namespace {

// 25 Hz CAN: 10 m/s with a gentle left turn, for `duration_s`.
std::vector<CanSample> Can(double duration_s, double yaw_rate = 0.05) {
  std::vector<CanSample> can;
  for (int k = 0; k <= static_cast<int>(duration_s * 25.0); ++k) {
    can.push_back({k / 25.0, 10.0, yaw_rate});
  }
  return can;
}

// VO every 0.1 s that equals the CAN motion exactly (plus an offset).
std::vector<VoMotion> VoFromCan(const std::vector<CanSample>& can, double t_end,
                                const OdometryOptions& o) {
  std::vector<VoMotion> vo;
  for (int k = 0; (k + 1) * 0.1 + 0.05 <= t_end; ++k) {
    VoMotion m;
    m.t0_s = 0.05 + k * 0.1;
    m.t1_s = m.t0_s + 0.1;
    Pose2 p;
    EXPECT_TRUE(IntegrateCan(can, m.t0_s, m.t1_s, o, &p, nullptr));
    m.dx_m = p.x_m;
    m.dy_m = p.y_m;
    m.dyaw_rad = p.yaw_rad;
    m.inliers = 150;
    vo.push_back(m);
  }
  return vo;
}

TEST(IntegrateCan, EqualsTheChainsEdges) {
  const OdometryOptions o;
  const auto can = Can(10.0);
  auto chain = BuildOdometryChain(can, {2.0, 3.5, 7.25}, o);
  ASSERT_TRUE(chain.ok());
  ASSERT_GT(chain->edges.size(), 20u);
  for (const OdometryEdge& e : chain->edges) {
    Pose2 m;
    double d = 0.0;
    ASSERT_TRUE(IntegrateCan(can, chain->nodes[e.from].t_s,
                             chain->nodes[e.to].t_s, o, &m, &d));
    EXPECT_NEAR(m.x_m, e.from_T_to.x_m, 1e-9);
    EXPECT_NEAR(m.y_m, e.from_T_to.y_m, 1e-9);
    EXPECT_NEAR(m.yaw_rad, e.from_T_to.yaw_rad, 1e-12);
    EXPECT_NEAR(d,
                chain->nodes[e.to].distance_m - chain->nodes[e.from].distance_m,
                1e-9);
  }
  Pose2 m;
  EXPECT_FALSE(IntegrateCan(can, -1.0, 2.0, o, &m, nullptr));  // before CAN
  EXPECT_FALSE(IntegrateCan(can, 5.0, 11.0, o, &m, nullptr));  // after
}

TEST(SourceSelector, AgreeingVoReplacesCanWithItsOwnModel) {
  const OdometryOptions o;
  const SelectorOptions so;
  const auto can = Can(10.0);
  auto chain = BuildOdometryChain(can, {}, o);
  ASSERT_TRUE(chain.ok());
  const auto before = *chain;
  // VO that is 1 % shorter than CAN: still agrees, and must be what the
  // edges then measure.
  auto vo = VoFromCan(can, 10.0, o);
  for (VoMotion& m : vo) {
    m.dx_m *= 0.99;
    m.dy_m *= 0.99;
  }
  auto report = ApplySourceSelection(can, vo, so, o, &*chain);
  ASSERT_TRUE(report.ok()) << report.status().message();
  EXPECT_EQ(report->vo_accepted, report->vo_intervals);
  ASSERT_EQ(report->switches.size(), 1u);
  EXPECT_TRUE(report->switches[0].to_vo);
  // Everything between the first and the last frame is VO.
  EXPECT_GT(report->VoShare(), 0.98);
  int interior = 0;
  for (size_t k = 0; k < chain->edges.size(); ++k) {
    const OdometryEdge& e = chain->edges[k];
    const double ta = chain->nodes[e.from].t_s, tb = chain->nodes[e.to].t_s;
    if (ta < 0.1 || tb > 9.9) continue;
    ++interior;
    EXPECT_NEAR(e.vo_fraction, 1.0, 1e-9);
    EXPECT_NEAR(e.can_duration_s, 0.0, 1e-12);
    const Pose2& z0 = before.edges[k].from_T_to;
    EXPECT_NEAR(e.from_T_to.x_m, 0.99 * z0.x_m, 2e-4);
    EXPECT_NEAR(e.from_T_to.yaw_rad, z0.yaw_rad, 1e-9);
    // The CAN measurement is kept; information is the VO model's.
    EXPECT_NEAR(e.can_from_T_to.x_m, z0.x_m, 1e-12);
    const double length = std::hypot(e.from_T_to.x_m, e.from_T_to.y_m);
    EXPECT_NEAR(e.information(0, 0), 1.0 / VoCovariance(length, so)(0, 0),
                1e-5 * e.information(0, 0));
  }
  EXPECT_GT(interior, 50);
  // Dead reckoning re-integrated from the VO motions: 1 % shorter.
  EXPECT_NEAR(chain->nodes.back().world_T_vehicle.Translation().norm(),
              before.nodes.back().world_T_vehicle.Translation().norm(), 1.2);
  EXPECT_LT(chain->nodes.back().world_T_vehicle.Translation().norm(),
            before.nodes.back().world_T_vehicle.Translation().norm() - 0.7);
}

TEST(SourceSelector, DisagreementSwitchesToCanAndHolds) {
  const OdometryOptions o;
  SelectorOptions so;
  so.hold_s = 1.0;
  const auto can = Can(12.0);
  auto vo = VoFromCan(can, 12.0, o);
  // 3..5 s: VO locked onto a truck ahead reports 20 % of the motion.
  // 8..8.5 s: VO reports a failure.
  for (VoMotion& m : vo) {
    if (m.t0_s >= 3.0 && m.t1_s <= 5.0 + 1e-9) {
      m.dx_m *= 0.2;
      m.dy_m *= 0.2;
    }
    if (m.t0_s >= 8.0 && m.t1_s <= 8.5 + 1e-9) m.valid = false;
  }
  auto chain = BuildOdometryChain(can, {}, o);
  ASSERT_TRUE(chain.ok());
  const auto before = *chain;
  auto report = ApplySourceSelection(can, vo, so, o, &*chain);
  ASSERT_TRUE(report.ok());
  // Switches: on at the start, off at 3.05 s (disagree), on at 5.95 s (1 s
  // after the last bad frame ended), off at 8.05 s (failure), on at 8.45 s.
  ASSERT_EQ(report->switches.size(), 5u);
  EXPECT_NEAR(report->switches[1].t_s, 3.05, 1e-9);
  EXPECT_FALSE(report->switches[1].to_vo);
  EXPECT_NE(report->switches[1].reason.find("disagree"), std::string::npos);
  EXPECT_NEAR(report->switches[2].t_s, 5.95, 1e-9);
  EXPECT_TRUE(report->switches[2].to_vo);
  EXPECT_NEAR(report->switches[3].t_s, 8.05, 1e-9);
  EXPECT_NE(report->switches[3].reason.find("failure"), std::string::npos);
  EXPECT_NEAR(report->switches[4].t_s, 8.45, 1e-9);
  EXPECT_EQ(report->rejected_disagree, 19);  // t0 = 3.05 ... 4.85
  EXPECT_EQ(report->rejected_hold, 10);      // t0 = 4.95 ... 5.85
  EXPECT_EQ(report->rejected_invalid, 4);    // t0 = 8.05 ... 8.35
  // Edges inside the bad stretch keep the CAN measurement exactly.
  for (size_t k = 0; k < chain->edges.size(); ++k) {
    const double ta = chain->nodes[chain->edges[k].from].t_s;
    const double tb = chain->nodes[chain->edges[k].to].t_s;
    if (ta > 3.1 && tb < 5.9) {
      EXPECT_EQ(chain->edges[k].vo_fraction, 0.0);
      EXPECT_EQ(chain->edges[k].from_T_to.x_m, before.edges[k].from_T_to.x_m);
    }
  }
  // Fused dead reckoning stays with CAN's (the truck did not drag it).
  EXPECT_NEAR((chain->nodes.back().world_T_vehicle.Translation() -
               before.nodes.back().world_T_vehicle.Translation())
                  .norm(),
              0.0, 0.05);
}

TEST(SourceSelector, FewInliersAreNotUsed) {
  const OdometryOptions o;
  const auto can = Can(3.0);
  auto vo = VoFromCan(can, 3.0, o);
  for (VoMotion& m : vo) m.inliers = 5;
  auto chain = BuildOdometryChain(can, {}, o);
  auto report = ApplySourceSelection(can, vo, SelectorOptions(), o, &*chain);
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(report->vo_accepted, 0);
  EXPECT_EQ(report->edges_vo, 0);
  EXPECT_EQ(report->VoShare(), 0.0);
}

TEST(SourceSelector, NoEdgeUsesAFrameBeyondTheLatency) {
  const OdometryOptions o;
  SelectorOptions so;
  so.max_latency_s = 0.0;  // strictly causal
  const auto can = Can(10.0);
  const auto vo = VoFromCan(can, 10.0, o);
  auto full = BuildOdometryChain(can, {}, o);
  auto cut = *full;
  ASSERT_TRUE(ApplySourceSelection(can, vo, so, o, &*full).ok());
  // Only the frames that ended by 6 s.
  std::vector<VoMotion> early;
  for (const VoMotion& m : vo)
    if (m.t1_s <= 6.0) early.push_back(m);
  ASSERT_TRUE(ApplySourceSelection(can, early, so, o, &cut).ok());
  int compared = 0;
  for (size_t k = 0; k < full->edges.size(); ++k) {
    if (full->nodes[full->edges[k].to].t_s > 6.0) break;
    EXPECT_EQ(full->edges[k].from_T_to.x_m, cut.edges[k].from_T_to.x_m);
    EXPECT_EQ(full->edges[k].information(0, 0), cut.edges[k].information(0, 0));
    ++compared;
  }
  EXPECT_GT(compared, 30);
}

TEST(SourceSelector, OptionsAndParsing) {
  SelectorOptions so;
  std::string why;
  EXPECT_TRUE(so.IsValid(&why));
  so.max_yaw_diff_rad = 0.0;
  EXPECT_FALSE(so.IsValid(&why));
  EXPECT_EQ(*ParseOdometrySource("svo+can"), OdometrySource::kSvoCan);
  EXPECT_EQ(*ParseOdometrySource("can"), OdometrySource::kCan);
  EXPECT_FALSE(ParseOdometrySource("lidar").ok());
}

}  // namespace
}  // namespace pgloc
