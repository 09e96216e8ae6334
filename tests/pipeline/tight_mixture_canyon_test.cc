// Issue 18: the tight online window's mixture refit on a simulated canyon
// drive nobody tuned on (canyon-sim-11 of `pgloc compare --sim_canyon 40
// --seed 7`). After a stretch with few satellites the window's 10 s EM refit
// has its NLOS component collapsed onto the LOS noise (mean 0, sigma at the
// 2 m floor), so a reflection episode at t = 58 s (4 of 8 ranges, +17..25 m)
// is taken up by a LOS scale of 5-7 and pulls the window 45 m off; from then
// the narrow NLOS component follows the good ranges' residuals (its mean 3
// -> 15 m) and holds the window off for 80 s while the raw fixes are 1-4 m
// off. Two ways to keep the component from collapsing:
// TightOptions::online_nlos_prior_ranges (MAP-EM, a prior at the start
// mixture's NLOS) and mixture_memory_s (the refit takes the ranges that left
// the window as well). The figures are the g++ build's (see
// hopping_canyon_test.cc).
#include <gtest/gtest.h>

#include <string>

#include "pipeline/pipeline.h"
#include "sim/gnss_ranges.h"
#include "sim/simulator.h"
#include "solve/tight_coupling.h"

namespace pgloc {
namespace {

StatusOr<SimulatedDrive> CanyonSim11() {
  DriveProfile profile = CanyonDriveProfile();
  profile.name = "canyon-sim-11";
  return SimulateCanyonDrive(profile, SimOptions(), SimRangeOptions(),
                             SuiteDriveSeed(7, 310), nullptr);
}

RunOptions TightOnline() {
  RunOptions o;
  o.gnss_input = GnssInput::kPseudorange;
  o.mode = BackEnd::kHopping;
  return o;
}

TEST(TightMixtureCanyonTest, NlosPriorHoldsThroughTheEpisode) {
  auto sim = CanyonSim11();
  ASSERT_TRUE(sim.ok()) << sim.status().message();
  RunOptions o = TightOnline();
  ASSERT_EQ(o.tight.online_nlos_prior_ranges, 0.0);  // off by default
  RunOptions map = o;
  map.tight.online_nlos_prior_ranges = 1.0;
  auto plain = RunDrive(sim->drive, o);
  auto with_prior = RunDrive(sim->drive, map);
  ASSERT_TRUE(plain.ok()) << plain.status().message();
  ASSERT_TRUE(with_prior.ok()) << with_prior.status().message();
  EXPECT_GT(plain->gnss.metrics.rmse_m, 8.0);        // raw fixes 11.6 m
  EXPECT_GT(plain->fused.metrics.rmse_m, 15.0);      // 22.2 m
  EXPECT_GT(plain->fused.metrics.max_m, 40.0);       // 47 m
  EXPECT_LT(with_prior->fused.metrics.rmse_m, 5.0);  // 2.35 m
  EXPECT_LT(with_prior->fused.metrics.max_m, 20.0);
  // The window's last fit keeps a broad NLOS component.
  EXPECT_GT(with_prior->tight.mixture.nlos_sigma_m, 4.0);
  // The global solve does not use the online prior.
  RunOptions global = o, global_map = map;
  global.mode = global_map.mode = BackEnd::kGlobal;
  auto g = RunDrive(sim->drive, global);
  auto gm = RunDrive(sim->drive, global_map);
  ASSERT_TRUE(g.ok() && gm.ok());
  EXPECT_EQ(g->fused.metrics.rmse_m, gm->fused.metrics.rmse_m);
}

// Refitted on the last 30 s of ranges that left the window as well, the
// mixture does not collapse onto the window's 10 s either (RMSE 22.2 ->
// 2.35 m).
TEST(TightMixtureCanyonTest, MixtureMemoryHoldsThroughTheEpisode) {
  auto sim = CanyonSim11();
  ASSERT_TRUE(sim.ok()) << sim.status().message();
  RunOptions o = TightOnline();
  ASSERT_EQ(o.tight.mixture_memory_s, 0.0);  // off by default
  RunOptions memory = o;
  memory.tight.mixture_memory_s = 30.0;
  auto plain = RunDrive(sim->drive, o);
  auto with_memory = RunDrive(sim->drive, memory);
  ASSERT_TRUE(plain.ok()) << plain.status().message();
  ASSERT_TRUE(with_memory.ok()) << with_memory.status().message();
  EXPECT_GT(plain->fused.metrics.rmse_m, 15.0);       // 22.2 m
  EXPECT_LT(with_memory->fused.metrics.rmse_m, 5.0);  // 2.35 m
  EXPECT_LT(with_memory->fused.metrics.max_m, 20.0);
}

TEST(TightMixtureCanyonTest, NewOptionsAreRangeChecked) {
  TightOptions t;
  std::string error;
  EXPECT_TRUE(t.IsValid(&error)) << error;
  t.mixture_memory_s = -1.0;
  EXPECT_FALSE(t.IsValid(&error));
  EXPECT_NE(error.find("mixture_memory_s"), std::string::npos) << error;
  t.mixture_memory_s = 4000.0;
  EXPECT_FALSE(t.IsValid(&error));
  t.mixture_memory_s = 30.0;
  EXPECT_TRUE(t.IsValid(&error)) << error;
  t.online_nlos_prior_ranges = -0.5;
  EXPECT_FALSE(t.IsValid(&error));
  EXPECT_NE(error.find("online_nlos_prior_ranges"), std::string::npos) << error;
  t.online_nlos_prior_ranges = 1.0;
  EXPECT_TRUE(t.IsValid(&error)) << error;
}

}  // namespace
}  // namespace pgloc
