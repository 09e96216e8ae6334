// CAN odometry front end (paper Algorithm 1, lines 2-13; sections 5.3, 5.4):
// preintegrates speed and yaw rate, creates a vehicle node whenever the
// vehicle has travelled node_distance_m or turned node_heading_deg since the
// last node, and at every requested time (GNSS fixes), and attaches the
// drift-model information to each odometry edge.
#ifndef PGLOC_ODOMETRY_ODOMETRY_H_
#define PGLOC_ODOMETRY_ODOMETRY_H_

#include <Eigen/Core>
#include <deque>
#include <string>
#include <vector>

#include "common/pose2.h"
#include "common/range.h"
#include "common/status.h"
#include "core/drive.h"

namespace pgloc {

struct OdometryOptions {
  double node_distance_m = 1.5;   // Δd_thr: distance between nodes, m
  double node_heading_deg = 5.0;  // Δa_thr: heading change between nodes, deg
  // Odometry drift, 1 sigma, as a fraction of distance travelled (1.1 %).
  double drift_fraction = 0.011;
  // Length over which drift errors are correlated, m. 0 = the paper: each
  // edge's sigma is drift_fraction * length, independently, so the drift of a
  // long stretch grows only as sqrt(N). With L > 0 each edge gets variance
  // (drift_fraction)^2 * d * max(d, L): a stretch of length L then has sigma
  // drift_fraction * L, as the 1.1 % figure means.
  // Measured default 100 m (paper: 0, configs/paper.flags); see README,
  // "Measured defaults".
  double drift_correlation_m = 100.0;
  // Heading drift, 1 sigma, as a fraction of the heading change (rad/rad).
  double yaw_drift_fraction = 0.011;
  // Yaw-rate error that is not a heading-change fraction (bias residue and
  // noise), 1 sigma, rad/s; adds (yaw_rate_sigma_radps * dt)^2 per edge.
  double yaw_rate_sigma_radps = 0.002;
  // Same idea as drift_correlation_m for the yaw-rate term, s: a yaw-rate
  // bias is correlated over minutes. Measured default 10 s (paper: 0).
  double yaw_correlation_s = 10.0;
  double min_sigma_xy_m = 0.005;    // floor on translation sigma, m
  double min_sigma_yaw_rad = 1e-4;  // floor on heading sigma, rad
  // Section 5.4: at zero speed the vehicle cannot move or rotate; such edges
  // get this information on every component (1e5) and an identity motion.
  double standstill_information = 1e5;
  double standstill_speed_mps = 1e-3;  // |speed| below this is standstill, m/s
  // CAN gaps longer than this are not bridged by extrapolation, s: the edge
  // across them carries gap_information only (it says almost nothing).
  double max_can_gap_s = 1.0;
  double gap_information = 1e-6;  // information across a CAN gap

  bool IsValid(std::string* error) const;
};

// Valid ranges of OdometryOptions' fields (IsValid, the command line and its
// --help read these). Node spacing below 5 cm makes millions of nodes on a
// long drive (1e-6 m used 4.6 GB in 60 s); above 1 km, no node between fixes.
struct OdometryRanges {
  static constexpr ValueRange node_distance_m{0.05, 1000.0, "m"};
  static constexpr ValueRange node_heading_deg{0.1, 180.0, "deg"};
  static constexpr ValueRange drift_fraction{1e-5, 1.0, ""};
  static constexpr ValueRange drift_correlation_m{0.0, 1e5, "m"};
  static constexpr ValueRange yaw_drift_fraction{0.0, 1.0, ""};
  static constexpr ValueRange yaw_rate_sigma_radps{0.0, 1.0, "rad/s"};
  static constexpr ValueRange yaw_correlation_s{0.0, 3600.0, "s"};
  // Information (1/sigma^2 on every component) of a standstill edge.
  static constexpr ValueRange standstill_information{1e-3, 1e12, ""};
};

struct OdometryNode {
  double t_s = 0.0;
  Pose2 world_T_vehicle;    // dead reckoning from the first CAN sample (0,0,0)
  double distance_m = 0.0;  // cumulative distance travelled
};

struct OdometryEdge {
  int from = 0;  // node index
  int to = 0;
  Pose2 from_T_to;              // measured relative motion
  Eigen::Matrix3d information;  // (x, y, yaw) in the frame of `from`
  bool standstill = false;
  bool across_gap = false;
  // Source selector (odometry/source_selector.h): the share of the edge's
  // length measured by visual odometry (0 = CAN only) and the time over which
  // CAN yaw rate was integrated (what a yaw-rate bias acts on), s; < 0 = the
  // whole edge.
  double vo_fraction = 0.0;
  double can_duration_s = -1.0;
  // Where vo_fraction > 0: the CAN measurement the VO replaced, kept so the
  // back end can still use CAN's heading change (it makes the yaw-rate bias
  // observable against VO's heading, which dead reckoning in a GNSS outage
  // with VO down depends on).
  Pose2 can_from_T_to;
  Eigen::Matrix3d can_information = Eigen::Matrix3d::Zero();
};

struct OdometryChain {
  std::vector<OdometryNode> nodes;
  std::vector<OdometryEdge> edges;  // edges[k] links nodes k and k+1
  // For each requested time: the index of the node created at that time, or
  // -1 when the time lies outside the CAN coverage (before the first or after
  // the last sample, or inside a gap longer than max_can_gap_s).
  std::vector<int> node_of_request;
  int standstill_edges = 0;
  int gap_edges = 0;
  double distance_m = 0.0;
};

// `can` must be time ordered (readers guarantee it); `request_times_s` must be
// non-decreasing. Returns a data error when there are fewer than 2 samples.
StatusOr<OdometryChain> BuildOdometryChain(
    const std::vector<CanSample>& can,
    const std::vector<double>& request_times_s, const OdometryOptions& options);

// BuildOdometryChain fed one CAN sample and one requested time at a time
// (the streamed front end, lib/pipeline/stream_run.h): the same node rules,
// the same arithmetic in the same order, so the same nodes and edges, but
// only the state since the last node is held, never the chain.
//
// Contract: requests come in non-decreasing time order, and every request at
// or before a sample's time is added before that sample (a time-ordered
// merge of the GNSS and CAN streams does this). Results come out as events,
// in the order BuildOdometryChain decides them: a node (with the edge from
// the previous node) as soon as it exists; a request as soon as it is
// resolved (to the newest node, or -1 outside the CAN coverage).
class OdometryStream {
 public:
  struct Event {
    enum class Kind { kNode, kRequest };
    Kind kind = Kind::kNode;
    int node = -1;       // kNode: index of the new node; kRequest: its node, -1
    int request = -1;    // kRequest: index of the request (order of AddRequest)
    OdometryNode value;  // kNode
    OdometryEdge edge;   // kNode with node > 0: edge node - 1 -> node
  };

  explicit OdometryStream(const OdometryOptions& options);

  // Index of the request (0, 1, ...).
  int AddRequest(double t_s);
  // Data error if the options are invalid or CAN time goes backwards.
  Status AddSample(const CanSample& sample);
  // Closes the chain at the last sample; requests still pending lie after
  // the CAN coverage and resolve to -1. Data error with fewer than 2
  // samples (as BuildOdometryChain).
  Status Finish();

  // Moves the events since the last call into *events (cleared first).
  void TakeEvents(std::vector<Event>* events);

  int nodes() const { return nodes_; }
  int standstill_edges() const { return standstill_edges_; }
  int gap_edges() const { return gap_edges_; }
  double distance_m() const { return distance_; }

 private:
  void Advance(double v, double w, double dt, bool gap);
  int EmitNode(double t_s);
  void Resolve(int node);

  OdometryOptions o_;
  Status status_;
  struct Request {
    double t_s;
    int index;
  };
  std::deque<Request> pending_;
  int next_request_ = 0;
  std::vector<Event> events_;
  int samples_ = 0;
  CanSample previous_;
  // The chain builder's state.
  int nodes_ = 0;
  Pose2 last_node_pose_;
  Pose2 pose_;
  Pose2 since_node_;
  double dist_since_node_ = 0.0;
  double yaw_since_node_ = 0.0;
  double distance_ = 0.0;
  double last_node_t_ = 0.0;
  bool moving_ = false;
  bool gap_ = false;
  int standstill_edges_ = 0;
  int gap_edges_ = 0;
};

// The CAN motion integrated over [t0_s, t1_s] exactly as BuildOdometryChain
// integrates it (trapezoidal speed per sample interval, arcs, no turning at
// standstill). False where the span leaves the CAN coverage or crosses a gap.
bool IntegrateCan(const std::vector<CanSample>& can, double t0_s, double t1_s,
                  const OdometryOptions& options, Pose2* motion,
                  double* distance_m);

// The information matrix of one odometry edge under the drift model.
Eigen::Matrix3d OdometryInformation(double distance_m, double yaw_change_rad,
                                    double duration_s,
                                    const OdometryOptions& options);

}  // namespace pgloc

#endif  // PGLOC_ODOMETRY_ODOMETRY_H_
