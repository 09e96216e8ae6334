// Issue 18: the tight online window's mixture refit, three ways to keep its
// NLOS component from collapsing (TightOptions::online_nlos_sigma_min_m,
// mixture_memory_s, online_nlos_prior_ranges), on a simulated canyon drive
// nobody tuned on (canyon-sim-11 of `pgloc compare --sim_canyon 40 --seed
// 7`). After a stretch with few satellites the window's 10 s EM refit has
// its NLOS component collapsed onto the LOS one (mean 0, sigma at the 2 m
// floor), so a reflection episode at t = 58 s (4 of 8 ranges, +17..25 m) is
// absorbed by a LOS scale of 5-7 and pulls the window 45 m off; from then
// the NLOS component (sigma 2 m) follows the good ranges' residuals, its
// mean 3 -> 15 m, and holds the window off for 80 s while the raw fixes are
// 1-4 m off. With a 5 m floor the NLOS component stays broad, the episode's
// ranges are classified reflected and the window holds.
// The figures are the g++ build's (see hopping_canyon_test.cc).
#include <gtest/gtest.h>

#include <string>

#include "pipeline/pipeline.h"
#include "sim/gnss_ranges.h"
#include "sim/simulator.h"
#include "solve/tight_coupling.h"

namespace pgloc {
namespace {

TEST(TightMixtureCanyonTest, BroadNlosComponentHoldsThroughTheEpisode) {
  DriveProfile profile = CanyonDriveProfile();
  profile.name = "canyon-sim-11";
  auto sim = SimulateCanyonDrive(profile, SimOptions(), SimRangeOptions(),
                                 SuiteDriveSeed(7, 310), nullptr);
  ASSERT_TRUE(sim.ok()) << sim.status().message();
  RunOptions o;
  o.gnss_input = GnssInput::kPseudorange;
  o.mode = BackEnd::kHopping;
  ASSERT_EQ(o.tight.online_nlos_sigma_min_m, 0.0);  // off by default
  RunOptions floored = o;
  floored.tight.online_nlos_sigma_min_m = 5.0;
  auto plain = RunDrive(sim->drive, o);
  auto broad = RunDrive(sim->drive, floored);
  ASSERT_TRUE(plain.ok()) << plain.status().message();
  ASSERT_TRUE(broad.ok()) << broad.status().message();
  // The raw fixes: 11.6 m RMSE.
  EXPECT_GT(plain->gnss.metrics.rmse_m, 8.0);
  EXPECT_GT(plain->fused.metrics.rmse_m, 15.0);  // 22.2 m
  EXPECT_GT(plain->fused.metrics.max_m, 40.0);   // 47 m
  EXPECT_LT(broad->fused.metrics.rmse_m, 5.0);   // 2.7 m
  EXPECT_LT(broad->fused.metrics.max_m, 20.0);
  // The global solve does not use the online floor.
  RunOptions global = o, global_floored = floored;
  global.mode = global_floored.mode = BackEnd::kGlobal;
  auto g = RunDrive(sim->drive, global);
  auto gf = RunDrive(sim->drive, global_floored);
  ASSERT_TRUE(g.ok() && gf.ok());
  EXPECT_EQ(g->fused.metrics.rmse_m, gf->fused.metrics.rmse_m);
}

// The mixture memory (TightOptions::mixture_memory_s) on the same drive:
// refitted on the last 30 s of ranges that left the window as well, the
// mixture does not collapse onto the window's 10 s, and the window holds
// through the episode (RMSE 22.2 -> 2.35 m).
TEST(TightMixtureCanyonTest, MixtureMemoryHoldsThroughTheEpisode) {
  DriveProfile profile = CanyonDriveProfile();
  profile.name = "canyon-sim-11";
  auto sim = SimulateCanyonDrive(profile, SimOptions(), SimRangeOptions(),
                                 SuiteDriveSeed(7, 310), nullptr);
  ASSERT_TRUE(sim.ok()) << sim.status().message();
  RunOptions o;
  o.gnss_input = GnssInput::kPseudorange;
  o.mode = BackEnd::kHopping;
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

// The MAP-EM prior on the NLOS component
// (TightOptions::online_nlos_prior_ranges) on the same drive: one range's
// worth at the start mixture's NLOS (20 / 30 m) keeps the component broad
// while few ranges are reflected (RMSE 22.2 -> 2.35 m).
TEST(TightMixtureCanyonTest, NlosPriorHoldsThroughTheEpisode) {
  DriveProfile profile = CanyonDriveProfile();
  profile.name = "canyon-sim-11";
  auto sim = SimulateCanyonDrive(profile, SimOptions(), SimRangeOptions(),
                                 SuiteDriveSeed(7, 310), nullptr);
  ASSERT_TRUE(sim.ok()) << sim.status().message();
  RunOptions o;
  o.gnss_input = GnssInput::kPseudorange;
  o.mode = BackEnd::kHopping;
  ASSERT_EQ(o.tight.online_nlos_prior_ranges, 0.0);  // off by default
  RunOptions map = o;
  map.tight.online_nlos_prior_ranges = 1.0;
  auto plain = RunDrive(sim->drive, o);
  auto with_prior = RunDrive(sim->drive, map);
  ASSERT_TRUE(plain.ok()) << plain.status().message();
  ASSERT_TRUE(with_prior.ok()) << with_prior.status().message();
  EXPECT_GT(plain->fused.metrics.rmse_m, 15.0);      // 22.2 m
  EXPECT_LT(with_prior->fused.metrics.rmse_m, 5.0);  // 2.35 m
  EXPECT_LT(with_prior->fused.metrics.max_m, 20.0);
  // The window's last fit keeps a broad NLOS component.
  EXPECT_GT(with_prior->tight.mixture.nlos_sigma_m, 4.0);
}

TEST(TightMixtureCanyonTest, NewOptionsAreRangeChecked) {
  TightOptions t;
  std::string error;
  EXPECT_TRUE(t.IsValid(&error)) << error;
  t.online_nlos_sigma_min_m = -1.0;
  EXPECT_FALSE(t.IsValid(&error));
  EXPECT_NE(error.find("online_nlos_sigma_min_m"), std::string::npos) << error;
  t.online_nlos_sigma_min_m = 5.0;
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
