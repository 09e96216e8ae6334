// The front end's options (odometry nodes, the GNSS gate, the online start,
// the initial guess's anchors). RunOptions (pipeline/pipeline.h) derives
// from this struct, so each field, its default and its range are defined
// once and a run's options are the front end's too.
#ifndef PGLOC_FRONTEND_FRONT_END_OPTIONS_H_
#define PGLOC_FRONTEND_FRONT_END_OPTIONS_H_

#include <string>

#include "gnss/gate.h"
#include "odometry/odometry.h"

namespace pgloc {

struct FrontEndOptions {
  OdometryOptions odometry;
  GateOptions gate;
  // Anchors of the initial guess in global mode (ConsistentAnchors): an
  // accepted fix anchors the dead reckoning when at least half of its
  // anchor_neighbours neighbours on each side (within anchor_window_s) lie
  // at the odometry's distance from it, within anchor_tolerance_m +
  // anchor_tolerance_fraction x that distance.
  int anchor_neighbours = 5;                // per side, [1, 100]
  double anchor_window_s = 30.0;            // s, (0, 3600]
  double anchor_tolerance_m = 10.0;         // m, (0, 1e4]
  double anchor_tolerance_fraction = 0.05;  // of the distance, [0, 1]
  // Start heading from the GNSS course (true), or the odometry frame's own
  // heading, i.e. east (false: a poor initial heading, for convergence
  // studies).
  bool init_heading_from_gnss = true;
  // Distance over which the start heading is taken from GNSS, m; > 0.
  double init_heading_distance_m = 20.0;
  bool IsValid(std::string* error) const;
};

}  // namespace pgloc

#endif  // PGLOC_FRONTEND_FRONT_END_OPTIONS_H_
