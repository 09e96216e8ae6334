// The initial guess of the vehicle nodes (InitMode) and the fixes it may be
// anchored at: front-end algorithms on the dead reckoning and the gated
// fixes. The global solve from more than one of these starts is
// pipeline/multi_start.h.
#ifndef PGLOC_FRONTEND_INITIAL_GUESS_H_
#define PGLOC_FRONTEND_INITIAL_GUESS_H_

#include <string>
#include <vector>

#include "common/pose2.h"
#include "common/status.h"
#include "frontend/fix_record.h"
#include "frontend/front_end_options.h"

namespace pgloc {

// How vehicle nodes are initialised before optimisation.
enum class InitMode {
  // The paper: dead reckoning from the first accepted fix, heading from the
  // GNSS course at the start.
  kOdometry,
  // Dead reckoning re-anchored at every accepted fix (rotation from the GNSS
  // course, position error spread along each segment): robust to yaw-rate
  // bias, which turns plain dead reckoning hundreds of metres off.
  kGnssAnchored,
};
StatusOr<InitMode> ParseInitMode(const std::string& text);
std::string InitModeName(InitMode mode);

// Rotation that turns the dead-reckoned displacement between two fixes
// into the GNSS one; false when either is shorter than distance_m.
bool PairRotation(const FixRecord& fa, const FixRecord& fb,
                  const std::vector<Pose2>& dr, double distance_m,
                  double* rotation_rad);

// The accepted fixes (indices into `fixes`, in time order) fit to anchor
// the dead reckoning: a fix is kept when at least half of its neighbours
// (FrontEndOptions::anchor_neighbours on each side, within anchor_window_s) lie
// at the distance from it that the odometry travelled, within
// anchor_tolerance_m + anchor_tolerance_fraction x that distance. Distances
// do not depend on the heading, so a yaw-rate bias does not reject good
// fixes; a fix that jumped (a multipath reflection, a glitch) disagrees
// with all its neighbours. A fix without neighbours is kept. When no
// accepted fix passes, all accepted fixes are returned.
std::vector<int> ConsistentAnchors(const std::vector<FixRecord>& fixes,
                                   const std::vector<Pose2>& dr,
                                   const FrontEndOptions& options);

// Vehicle-node poses (UTM) from the dead reckoning `dr` (node times
// `chain_t`), anchored at `anchors` (ConsistentAnchors) as `mode` says.
// Without any anchor the odometry frame is returned, with a warning.
std::vector<Pose2> InitialGuess(const std::vector<Pose2>& dr,
                                const std::vector<double>& chain_t,
                                const std::vector<FixRecord>& fixes,
                                const std::vector<int>& anchors, InitMode mode,
                                const FrontEndOptions& options,
                                std::vector<std::string>* warnings);

}  // namespace pgloc

#endif  // PGLOC_FRONTEND_INITIAL_GUESS_H_
