#include "gnss/range_gate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace pgloc {
namespace {

// Eight ranges of one system, LOS sigma 1 m, gain 0.8, innovations given.
std::vector<RangeGateInput> Epoch(const std::vector<double>& innovation_m,
                                  bool clock_predicted,
                                  double clock_sigma_m = 0.0) {
  std::vector<RangeGateInput> out;
  for (size_t i = 0; i < innovation_m.size(); ++i) {
    RangeGateInput r;
    r.system = 1;
    r.sat_id = static_cast<int>(i) + 1;
    r.innovation_m = innovation_m[i];
    r.los_sigma_m = 1.0;
    r.horizontal_gain = 0.8;
    r.clock_predicted = clock_predicted;
    r.clock_sigma_m = clock_sigma_m;
    out.push_back(r);
  }
  return out;
}

TEST(RangeGateTest, RejectsAConsistentReflectedGroupAgainstThePrediction) {
  RangeGateOptions o;
  o.enabled = true;
  o.position_sigma_m = 2.0;
  RangeGate gate(o);
  // Three reflections agreeing with each other (+25..+27 m) among five LOS
  // ranges; the clock is predicted (sigma 1 m).
  const std::vector<bool> a = gate.Decide(
      0.0, Epoch({0.5, -1.0, 25.0, 26.0, 27.0, 0.2, 1.5, -0.7}, true, 1.0),
      2.0);
  const std::vector<bool> want = {true,  true, false, false,
                                  false, true, true,  true};
  EXPECT_EQ(a, want);
  // var = 1 + (0.8 * 2)^2 + 1 = 4.56 m^2: q = 25^2 / 4.56.
  EXPECT_NEAR(gate.last_q()[2], 625.0 / 4.56, 1e-9);
  EXPECT_NEAR(gate.last_q()[0], 0.25 / 4.56, 1e-12);
  EXPECT_EQ(gate.counts().rejected, 3);
  EXPECT_EQ(gate.counts().ranges, 8);
}

TEST(RangeGateTest, MedianOffsetRemovesAnUnpredictedClock) {
  RangeGateOptions on;
  on.enabled = true;
  RangeGate gate(on);
  // A receiver clock of 1000 m common to all, one reflection of +40 m.
  const std::vector<bool> a = gate.Decide(
      0.0, Epoch({1000.3, 999.5, 1040.0, 1000.1, 999.8, 1000.6}, false), 3.0);
  const std::vector<bool> want = {true, true, false, true, true, true};
  EXPECT_EQ(a, want);
  // Median of the six: (1000.1 + 1000.3) / 2 = 1000.2; var = 1 + 2.4^2.
  EXPECT_NEAR(gate.last_q()[2], 39.8 * 39.8 / (1.0 + 2.4 * 2.4), 1e-9);
}

TEST(RangeGateTest, ARejectedSatelliteIsHeldUntilConsistentForHoldS) {
  RangeGateOptions o;
  o.enabled = true;
  o.hold_s = 3.0;
  RangeGate gate(o);
  const std::vector<double> reflected = {0.1, 30.0, -0.2, 0.3, 0.0, -0.1};
  const std::vector<double> clean = {0.1, 0.4, -0.2, 0.3, 0.0, -0.1};
  EXPECT_FALSE(gate.Decide(0.0, Epoch(reflected, true), 2.0)[1]);
  // Consistent from t = 1 s: held at 1, 2 and 3.9 s, back at 4 s.
  EXPECT_FALSE(gate.Decide(1.0, Epoch(clean, true), 2.0)[1]);
  EXPECT_FALSE(gate.Decide(2.0, Epoch(clean, true), 2.0)[1]);
  EXPECT_FALSE(gate.Decide(3.9, Epoch(clean, true), 2.0)[1]);
  EXPECT_TRUE(gate.Decide(4.0, Epoch(clean, true), 2.0)[1]);
  EXPECT_EQ(gate.counts().rejected, 1);
  EXPECT_EQ(gate.counts().held, 3);
  // A new reflection restarts the hold.
  EXPECT_FALSE(gate.Decide(5.0, Epoch(reflected, true), 2.0)[1]);
  EXPECT_FALSE(gate.Decide(6.0, Epoch(clean, true), 2.0)[1]);
  // No persistence with hold_s = 0.
  o.hold_s = 0.0;
  RangeGate no_hold(o);
  EXPECT_FALSE(no_hold.Decide(0.0, Epoch(reflected, true), 2.0)[1]);
  EXPECT_TRUE(no_hold.Decide(1.0, Epoch(clean, true), 2.0)[1]);
}

TEST(RangeGateTest, PassesTheEpochWholeWhenMostRangesDisagree) {
  RangeGateOptions on;
  on.enabled = true;
  RangeGate gate(on);
  // The prediction is 30 m off: four of six fail, so the prediction, not
  // the ranges, is suspect.
  const std::vector<bool> a =
      gate.Decide(0.0, Epoch({30.0, -28.0, 25.0, 31.0, 0.0, 0.5}, true), 1.0);
  EXPECT_EQ(a, std::vector<bool>(6, true));
  EXPECT_EQ(gate.counts().fallbacks, 1);
  EXPECT_EQ(gate.counts().rejected, 0);
  // Disabled: everything passes, nothing is counted as rejected.
  RangeGateOptions off;
  off.enabled = false;
  RangeGate none(off);
  EXPECT_EQ(none.Decide(0.0, Epoch({0.0, 90.0, 0.0}, true), 1.0),
            std::vector<bool>(3, true));
  EXPECT_EQ(none.counts().rejected, 0);
}

TEST(RangeGateTest, OptionsValidation) {
  RangeGateOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.chi2 = 0.1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("chi2"), std::string::npos) << why;
  o = RangeGateOptions();
  o.min_accept_fraction = 1.5;
  EXPECT_FALSE(o.IsValid(&why));
  o = RangeGateOptions();
  o.position_sigma_m = NAN;
  EXPECT_FALSE(o.IsValid(&why));
}

}  // namespace
}  // namespace pgloc
