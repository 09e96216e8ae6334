#include "frontend/front_end_options.h"

namespace pgloc {

bool FrontEndOptions::IsValid(std::string* error) const {
  if (!odometry.IsValid(error) || !gate.IsValid(error)) return false;
  if (anchor_neighbours < 1 || anchor_neighbours > 100) {
    if (error) *error = "anchor_neighbours must be in [1, 100]";
    return false;
  }
  if (!(anchor_window_s > 0 && anchor_window_s <= 3600)) {
    if (error) *error = "anchor_window_s must be in (0, 3600] s";
    return false;
  }
  if (!(anchor_tolerance_m > 0 && anchor_tolerance_m <= 1e4)) {
    if (error) *error = "anchor_tolerance_m must be in (0, 10000] m";
    return false;
  }
  if (!(anchor_tolerance_fraction >= 0 && anchor_tolerance_fraction <= 1)) {
    if (error) *error = "anchor_tolerance_fraction must be in [0, 1]";
    return false;
  }
  if (!(init_heading_distance_m > 0)) {
    if (error) *error = "init_heading_distance_m must be > 0";
    return false;
  }
  return true;
}

}  // namespace pgloc
