// The online estimator never looks ahead: the online pose of every node
// before time T is identical whether or not the data after T exists.
#include <gtest/gtest.h>

#include "pipeline/pipeline.h"
#include "sim/simulator.h"

namespace pgloc {
namespace {

Drive Truncated(const Drive& d, double t_end) {
  Drive out = d;
  auto cut = [t_end](auto* v) {
    while (!v->empty() && v->back().t_s > t_end) v->pop_back();
  };
  cut(&out.can);
  cut(&out.gnss);
  cut(&out.truth);
  return out;
}

// Drive i of the short suite, seeded as in the suite of seed 1.
StatusOr<Drive> ShortSuiteDrive(size_t i) {
  return SimulateDrive(ShortSuite()[i], SimOptions(), SuiteDriveSeed(1, i));
}

TEST(HoppingOnlineTest, NoLookAhead) {
  auto drive = ShortSuiteDrive(4);
  ASSERT_TRUE(drive.ok());
  RunOptions o;
  o.mode = BackEnd::kHopping;
  o.hopping.window_m = 800.0;  // several windows within the drive
  o.hopping.kept_m = 200.0;
  auto full = RunDrive(*drive, o);
  ASSERT_TRUE(full.ok()) << full.status().message();
  ASSERT_GE(full->hopping.windows, 2);
  const double t_end = drive->can.front().t_s +
                       0.6 * (drive->can.back().t_s - drive->can.front().t_s);
  auto part = RunDrive(Truncated(*drive, t_end), o);
  ASSERT_TRUE(part.ok());
  int compared = 0;
  // The partial chain ends with a closing node at its last CAN sample.
  for (size_t i = 0; i + 1 < part->t_s.size() && part->t_s[i] < t_end; ++i) {
    ASSERT_EQ(part->t_s[i], full->t_s[i]);
    ASSERT_EQ(part->pose_valid[i], full->pose_valid[i]);
    if (!full->pose_valid[i]) continue;
    EXPECT_EQ(part->world_T_vehicle[i].x_m, full->world_T_vehicle[i].x_m) << i;
    EXPECT_EQ(part->world_T_vehicle[i].y_m, full->world_T_vehicle[i].y_m) << i;
    EXPECT_EQ(part->world_T_vehicle[i].yaw_rad,
              full->world_T_vehicle[i].yaw_rad);
    ++compared;
  }
  EXPECT_GT(compared, 1000);
  // The global solution, by contrast, does use later data.
  RunOptions g;
  auto gfull = RunDrive(*drive, g);
  auto gpart = RunDrive(Truncated(*drive, t_end), g);
  ASSERT_TRUE(gfull.ok() && gpart.ok());
  EXPECT_NE(gpart->world_T_vehicle[100].x_m, gfull->world_T_vehicle[100].x_m);
}

TEST(HoppingOnlineTest, WindowFinalCloseToGlobalOnSimulatedDrive) {
  auto drive = ShortSuiteDrive(1);
  ASSERT_TRUE(drive.ok());
  RunOptions hop;
  hop.mode = BackEnd::kHopping;
  auto h = RunDrive(*drive, hop);
  auto g = RunDrive(*drive, RunOptions());
  ASSERT_TRUE(h.ok() && g.ok());
  std::printf(
      "global Max %.2f Prec %.3f | window-final Max %.2f Prec %.3f | "
      "online Max %.2f Prec %.3f | GNSS Max %.2f Prec %.3f\n",
      g->fused.metrics.max_m, g->fused.metrics.prec_m,
      h->window_final.metrics.max_m, h->window_final.metrics.prec_m,
      h->fused.metrics.max_m, h->fused.metrics.prec_m, h->gnss.metrics.max_m,
      h->gnss.metrics.prec_m);
  // Measured margins (see README): window-final within 50 % of global on
  // Prec; both far better than raw GNSS on Max.
  EXPECT_LT(h->window_final.metrics.prec_m, 1.5 * g->fused.metrics.prec_m);
  EXPECT_LT(h->window_final.metrics.max_m, 0.5 * h->gnss.metrics.max_m);
  EXPECT_GT(h->hopping.iterations, 10);
}

}  // namespace
}  // namespace pgloc
