// FrontEndOptions: defaults valid, each field's range checked with a message
// naming it; RunOptions derives from it, so a run checks the same ranges.
#include "frontend/front_end_options.h"

#include <gtest/gtest.h>

#include "pipeline/pipeline.h"

namespace pgloc {
namespace {

TEST(FrontEndOptionsTest, DefaultsAreValidAndEachRangeIsChecked) {
  std::string why;
  EXPECT_TRUE(FrontEndOptions().IsValid(&why)) << why;
  struct Case {
    void (*set)(FrontEndOptions*);
    const char* message;
  };
  const Case cases[] = {
      {[](FrontEndOptions* o) { o->anchor_neighbours = 0; },
       "anchor_neighbours must be in [1, 100]"},
      {[](FrontEndOptions* o) { o->anchor_window_s = 0.0; },
       "anchor_window_s must be in (0, 3600] s"},
      {[](FrontEndOptions* o) { o->anchor_tolerance_m = 2e4; },
       "anchor_tolerance_m must be in (0, 10000] m"},
      {[](FrontEndOptions* o) { o->anchor_tolerance_fraction = 1.5; },
       "anchor_tolerance_fraction must be in [0, 1]"},
      {[](FrontEndOptions* o) { o->init_heading_distance_m = 0.0; },
       "init_heading_distance_m must be > 0"},
  };
  for (const Case& c : cases) {
    FrontEndOptions o;
    c.set(&o);
    why.clear();
    EXPECT_FALSE(o.IsValid(&why));
    EXPECT_EQ(why, c.message);
    // The same field of a run's options, the same check.
    RunOptions run;
    c.set(&run);
    why.clear();
    EXPECT_FALSE(run.IsValid(&why));
    EXPECT_EQ(why, c.message);
  }
}

}  // namespace
}  // namespace pgloc
