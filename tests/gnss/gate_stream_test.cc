// GateStream, one fix at a time, decides as GateFixes on the whole list.
#include <gtest/gtest.h>

#include <random>

#include "gnss/gate.h"

namespace pgloc {
namespace {

TEST(GateStreamTest, SameDecisionsAsGateFixes) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<GateInput> fixes;
  Pose2 odo;
  double t = 0.0;
  for (int i = 0; i < 3000; ++i) {
    GateInput f;
    f.t_s = t;
    const double step = u(rng) < 0.1 ? 0.2 : 10.0 * u(rng);
    odo = odo * Pose2(step, 0.0, 0.05 * (u(rng) - 0.5));
    f.utm_m = odo.Translation() + Eigen::Vector2d(u(rng) - 0.5, u(rng) - 0.5) *
                                      (u(rng) < 0.1 ? 20.0 : 1.0);
    if (u(rng) > 0.05) f.odometry = odo;
    fixes.push_back(f);
    t += u(rng) < 0.05 ? 3.0 : 1.0;  // outages
  }
  for (GateMode mode : {GateMode::kAnd, GateMode::kOr, GateMode::kTranslation,
                        GateMode::kOff}) {
    GateOptions o;
    o.mode = mode;
    const auto batch = GateFixes(fixes, o);
    GateStream s(o);
    int accepted = 0;
    for (size_t k = 0; k < fixes.size(); ++k) {
      const GateDecision d = s.Next(fixes[k]);
      EXPECT_EQ(d.accepted, batch[k].accepted) << k;
      EXPECT_EQ(d.translation_diff_m, batch[k].translation_diff_m) << k;
      EXPECT_EQ(d.heading_diff_deg, batch[k].heading_diff_deg) << k;
      EXPECT_EQ(d.reason, batch[k].reason) << k;
      accepted += d.accepted;
    }
    EXPECT_GT(accepted, 0);
  }
}

}  // namespace
}  // namespace pgloc
