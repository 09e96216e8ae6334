// A receiver fix as the front end emits it and every back end uses it.
#ifndef PGLOC_FRONTEND_FIX_RECORD_H_
#define PGLOC_FRONTEND_FIX_RECORD_H_

#include <Eigen/Core>
#include <string>

#include "gnss/gate.h"

namespace pgloc {

struct FixRecord {
  double t_s = 0.0;
  Eigen::Vector2d utm_m;
  double epx_m = 0.0, epy_m = 0.0;
  // Where epx/epy come from (fixes.csv column sigma_source): "gst" / "gbs"
  // (NMEA 1-sigma errors), "receiver_ep" (epx/epy given by the log),
  // "uere_hdop" (RunOptions::uere_m x HDOP), "default" (default_epx_m).
  std::string sigma_source;
  int vehicle = -1;  // vehicle index, -1 = no odometry at that time
  GateDecision gate;
};

}  // namespace pgloc

#endif  // PGLOC_FRONTEND_FIX_RECORD_H_
