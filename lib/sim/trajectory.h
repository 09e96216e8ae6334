// The simulator's true vehicle path: a chain of constant-step cells with
// linearly varying curvature (straights, clothoids, arcs), a speed profile
// with bounded longitudinal and lateral acceleration and standstills, and an
// exact (constant acceleration per cell) time parameterisation, so the state
// can be evaluated at any instant.
#ifndef PGLOC_SIM_TRAJECTORY_H_
#define PGLOC_SIM_TRAJECTORY_H_

#include <cstdint>
#include <utility>
#include <vector>

#include "common/status.h"
#include "sim/random.h"
#include "sim/simulator.h"

namespace pgloc {

class Trajectory {
 public:
  // Starts at local (x, y) = (0, 0) with the given heading; `origin_*` are
  // added to every output position (UTM of the start).
  Trajectory(double origin_x_m, double origin_y_m, double yaw_rad,
             Environment environment, double step_m);

  // Appends a segment of `length_m` whose curvature goes linearly from the
  // current end curvature to `kappa_end_1pm`, driven at up to `cruise_mps`.
  void AddSegment(double length_m, double kappa_end_1pm, double cruise_mps,
                  Environment environment);
  // The vehicle stands still for `dwell_s` at the current end of the path.
  void AddStop(double dwell_s);
  // The stretch [s0, s1] of arc length runs under a structure (no GNSS).
  void AddUnderpass(double s0_m, double s1_m);
  // Smooth terrain: alt(s) = base + sum a_k sin(2 pi s / l_k + p_k), minus
  // `depth_m` (smoothly) under each underpass.
  void SetAltitude(double base_m, std::vector<double> amplitude_m,
                   std::vector<double> wavelength_m,
                   std::vector<double> phase_rad, double underpass_depth_m);

  // Local end state while building.
  double end_x() const { return x_.back(); }
  double end_y() const { return y_.back(); }
  double end_yaw() const { return yaw_.back(); }
  double end_s() const { return s_.back(); }
  double end_kappa() const { return kappa_.back(); }

  // Computes speeds and times. The vehicle starts and ends at rest.
  Status Finalize(const SimTrajectoryOptions& options, double start_time_s,
                  double start_dwell_s, double end_dwell_s);

  double start_time_s() const { return t_arrive_.front(); }
  double end_time_s() const { return t_depart_.back(); }
  double length_m() const { return s_.back(); }
  const std::vector<std::pair<double, double>>& underpasses() const {
    return underpasses_;
  }

  // State at time t (clamped to [start, end]). Needs Finalize().
  TrueState At(double t_s) const;
  double AltitudeAt(double s_m) const;
  bool UnderStructure(double s_m) const;
  // True if a stop was added (AddStop) at a node in [s0, s1]. Only for use
  // while building, before Finalize().
  bool HasStopBetween(double s0_m, double s1_m) const;

 private:
  // Pose at arc length sigma into cell i (exact yaw, Simpson position).
  void CellPose(size_t i, double sigma, double* x, double* y, double* yaw,
                double* kappa) const;

  double origin_x_m_;
  double origin_y_m_;
  double step_m_;
  // Nodes; cell i joins node i and node i + 1.
  std::vector<double> s_, x_, y_, yaw_, kappa_;
  std::vector<double> cruise_mps_;  // speed limit of the cell ending here
  std::vector<double> dwell_s_;     // standstill at the node; < 0 = no stop
                                    // (after Finalize: >= 0 everywhere)
  std::vector<uint8_t> env_;  // environment of the cell ending at the node
  std::vector<double> v_, t_arrive_, t_depart_;
  std::vector<std::pair<double, double>> underpasses_;
  double alt_base_m_ = 0.0;
  std::vector<double> alt_amp_m_, alt_wavelength_m_, alt_phase_rad_;
  double underpass_depth_m_ = 0.0;
};

// Builds the path of a drive: legs in order, each a random sequence of the
// environment's straights, curves, intersections (traffic lights) and
// roundabouts, highway ramps between highway and other legs, and the legs'
// underpasses. Uses only `rng` for randomness.
StatusOr<Trajectory> GenerateTrajectory(const DriveProfile& profile,
                                        const SimTrajectoryOptions& options,
                                        double origin_x_m, double origin_y_m,
                                        double start_alt_m, double start_time_s,
                                        Rng* rng);

}  // namespace pgloc

#endif  // PGLOC_SIM_TRAJECTORY_H_
