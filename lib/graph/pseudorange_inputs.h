// Tightly-coupled GNSS (issue 10): the pseudoranges of each epoch, attached
// to the vehicle node the front end created at the epoch's time, with what a
// residual needs to predict a range from that node's UTM pose. Solver-
// agnostic, like PoseGraph; lat/lon and ECEF conversions happen when these
// are built (graph/pseudorange_builder.h), never inside a residual.
//
// The receiver's ECEF position is a linear function of the node's
// (east, north) and a per-epoch ellipsoidal height h, linearised at a
// reference point close to the node's initial guess:
//   x_ecef = ref_ecef + ecef_J_local * ((east, north, h) - ref_local)
// Over the tens of metres an estimate moves from its reference the
// neglected curvature is (d^2 / R_earth) < 1 mm.
#ifndef PGLOC_GRAPH_PSEUDORANGE_INPUTS_H_
#define PGLOC_GRAPH_PSEUDORANGE_INPUTS_H_

#include <Eigen/Core>
#include <vector>

namespace pgloc {

struct PseudorangeMeasurement {
  // Satellite position at transmission time, rotated into the ECEF frame of
  // the reception time at the reference point (Sagnac term) [m].
  Eigen::Vector3d sat_ecef_m = Eigen::Vector3d::Zero();
  double range_m = 0.0;  // atmosphere and satellite clock removed [m]
  double sigma_m = 1.0;  // line-of-sight standard deviation [m]
  int system = 1;        // Pseudorange::system (one receiver clock each)
  int sat_id = 0;
};

struct PseudorangeEpochInputs {
  double t_s = 0.0;
  int vehicle = 0;  // vehicle index whose node sits at t_s
  Eigen::Vector3d ref_ecef_m = Eigen::Vector3d::Zero();
  // (east, north) in the drive's UTM zone and ellipsoidal height [m].
  Eigen::Vector3d ref_local_m = Eigen::Vector3d::Zero();
  // d ecef / d (east, north, height) at the reference [-].
  Eigen::Matrix3d ecef_J_local = Eigen::Matrix3d::Identity();
  double height_guess_m = 0.0;  // initial ellipsoidal height [m]
  std::vector<PseudorangeMeasurement> ranges;
};

struct PseudorangeInputs {
  std::vector<PseudorangeEpochInputs> epochs;  // time ordered
};

}  // namespace pgloc

#endif  // PGLOC_GRAPH_PSEUDORANGE_INPUTS_H_
