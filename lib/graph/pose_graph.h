// Solver-agnostic pose graph: SE(2) nodes and relative-pose edges
// e = log(Z^-1 X_i^-1 X_j) with information Ω (paper eqs. 1-2). The graph
// models G1/G2/G3 (section 4) differ only in how they assemble these.
#ifndef PGLOC_GRAPH_POSE_GRAPH_H_
#define PGLOC_GRAPH_POSE_GRAPH_H_

#include <Eigen/Core>
#include <cmath>
#include <deque>
#include <string>
#include <vector>

#include "common/pose2.h"
#include "common/range.h"
#include "common/status.h"

namespace pgloc {

enum class GraphModel { kG1, kG2, kG3 };
StatusOr<GraphModel> ParseGraphModel(const std::string& text);
std::string GraphModelName(GraphModel model);

// kBias: a scalar yaw-rate bias state (rad/s) in Node::value, one per
// time segment (beyond the paper, issue 11).
enum class NodeKind { kOrigin, kVehicle, kGnss, kBias };

// Robust kernel on the edges that carry GNSS information (beyond the paper).
enum class LossKind { kNone, kHuber, kCauchy };
StatusOr<LossKind> ParseLossKind(const std::string& text);
std::string LossKindName(LossKind kind);
// kBiasPrior: from the origin to a bias node, mean in from_T_to.x_m;
// kBiasWalk: between consecutive bias nodes (random walk). Their information
// is information(0, 0), 1/(rad/s)^2.
enum class EdgeKind { kOdometry, kGnss, kIdentity, kBiasPrior, kBiasWalk };

struct Node {
  NodeKind kind = NodeKind::kVehicle;
  Pose2 world_T_node;  // estimate; initial guess before solving
  bool fixed = false;
  double t_s = 0.0;
  double distance_m = 0.0;  // odometry distance travelled at this node
  int vehicle = -1;         // vehicle index this node belongs to (GNSS nodes:
                            // the vehicle node of their fix; bias nodes: the
                            // first vehicle of their segment), -1 = origin
  double value = 0.0;       // kBias: the yaw-rate bias, rad/s
};

struct Edge {
  EdgeKind kind = EdgeKind::kOdometry;
  int from = 0;  // node ids (indices into PoseGraph::nodes)
  int to = 0;
  Pose2 from_T_to;               // measurement Z
  Eigen::Matrix3d information;   // Ω over (x, y, yaw) in the frame of `from`
  LossKind loss = LossKind::kNone;
  double loss_scale = 1.0;       // in units of the whitened residual (sigmas)
  // Odometry edges with bias estimation: the bias node and the edge's
  // duration; the measurement is corrected by CorrectForYawRateBias.
  int bias = -1;
  double duration_s = 0.0;
};

// The odometry motion `z` integrated from yaw rates that were `bias` rad/s
// too high, corrected to first order: heading change - bias * dt, and the
// chord rotated by half of that (an arc's chord turns with half its angle).
template <typename T>
void CorrectForYawRateBias(const Pose2& z, double duration_s, const T& bias,
                           T out[3]) {
  using std::cos;
  using std::sin;
  const T a = -bias * T(0.5 * duration_s);
  const T c = cos(a), s = sin(a);
  out[0] = c * T(z.x_m) - s * T(z.y_m);
  out[1] = s * T(z.x_m) + c * T(z.y_m);
  out[2] = T(z.yaw_rad) - bias * T(duration_s);
}

struct PoseGraph {
  std::vector<Node> nodes;  // id = index; node 0 is the UTM origin (fixed)
  std::vector<Edge> edges;
  std::vector<int> vehicle_nodes;  // ids of vehicle nodes in time order
  int AddNode(const Node& node);
  void AddEdge(const Edge& edge);
};

// The front end's output, in UTM metres: what every model assembles.
struct GraphInputs {
  std::vector<double> vehicle_t_s;
  std::vector<double> vehicle_distance_m;   // odometry distance at each node
  std::vector<Pose2> vehicle_initial;       // world_T_vehicle initial guess
  struct Odometry {
    int from = 0, to = 0;                   // vehicle indices
    Pose2 from_T_to;
    Eigen::Matrix3d information;
    double duration_s = 0.0;
    bool bias_free = false;                 // standstill or gap: no bias term
  };
  std::vector<Odometry> odometry;
  struct Gnss {
    int vehicle = 0;                        // vehicle index at the fix time
    Eigen::Vector2d utm_m;
    Eigen::Matrix2d information;            // (east, north), from epx/epy
  };
  std::vector<Gnss> gnss;                   // accepted fixes only
};

struct GraphOptions {
  GraphModel model = GraphModel::kG2;  // the paper's best (Table 2)
  // G2's (virtual) identity edges "act as very strong soft constraints"
  // (section 4.2): information on x, y (1/m^2) and yaw (1/rad^2).
  double identity_information = 1e6;
  // Where G2's optimisable GNSS node starts; the paper does not say (issue
  // 19's G1-vs-G2 experiment). kVehicle: on its vehicle node's initial
  // pose, so the identity edge starts at zero error and G2's Gauss-Newton
  // steps are G1's up to a relative 1e-6 (Omega / identity_information,
  // docs/graph-models.md). kReading: at the fix (east, north) with the
  // vehicle node's initial heading, where the paper's Figure 3b draws the
  // GNSS nodes; the identity edge then starts as far off as odometry is.
  // Global solves only: the hopping window starts a GNSS node on its
  // vehicle's estimate either way.
  enum class GnssNodeStart { kVehicle, kReading };
  GnssNodeStart gnss_node_start = GnssNodeStart::kVehicle;
  // Information on the heading of every GNSS-carrying edge, 1/rad^2,
  // [0, 1e6]. 0 (default): a fix says nothing about heading (section 5.4
  // gives information for x and y only). > 0: the edge also measures the
  // course over ground from the previous accepted fix, when that one is at
  // most 1.5 s earlier and 2 m away (else 0 for this fix): one reading of a
  // g2o SE(2) GNSS edge with a heading row (issue 19's experiment).
  double gnss_heading_information = 0.0;
  // Robust loss on GNSS-carrying edges (G1/G2: GNSS edges, G3: identity
  // edges) with its scale in sigmas of the whitened residual.
  LossKind gnss_loss = LossKind::kNone;
  double gnss_loss_scale = 3.0;
  // Beyond the paper: estimate a yaw-rate bias, one state per segment.
  // Measured default on: neutral offline (ppc-nagoya Prec 2.52 either way,
  // simulated suite 0.45), and online it is what keeps dead reckoning
  // between updates honest (README, "Online mode"). Recovers ppc-nagoya's
  // planted 0.002 rad/s as 0.0021.
  bool estimate_yaw_rate_bias = true;
  double bias_segment_s = 60.0;             // s, length of one bias state
  double bias_prior_sigma_radps = 0.01;     // rad/s, prior around 0
  // Random walk of the bias between segments, rad/s per sqrt(s).
  double bias_walk_radps_per_sqrt_s = 2e-5;
  bool IsValid(std::string* error) const;
};

// Valid ranges of GraphOptions' fields (IsValid, the command line, --help).
// A bias state per second or less would add a state per few nodes.
struct GraphRanges {
  static constexpr ValueRange identity_information{1e-3, 1e12, ""};
  static constexpr ValueRange bias_segment_s{1.0, 1e5, "s"};
  static constexpr ValueRange gnss_loss_scale{0.1, 100.0, "sigma"};
  static constexpr ValueRange gnss_heading_information{0.0, 1e6, "1/rad^2"};
};

// The model assembly of BuildPoseGraph, one front-end item at a time (the
// streamed front end): BuildPoseGraph is this builder fed all vehicles,
// then all odometry, then all GNSS items. Node ids are stable: the k-th
// node assembled has id k, whether or not earlier ones were taken out.
// Items may be interleaved (vehicle v, odometry v-1 -> v, GNSS of v, ...):
// a vehicle must be added before any item referring to it.
class PoseGraphBuilder {
 public:
  // Assembles the origin (id 0).
  explicit PoseGraphBuilder(const GraphOptions& options);

  // Returns the vehicle index (0, 1, ...).
  int AddVehicle(double t_s, double distance_m, const Pose2& initial);
  void AddOdometry(const GraphInputs::Odometry& odometry);
  void AddGnss(const GraphInputs::Gnss& gnss);

  // The nodes and edges assembled since the last call (vehicle_nodes: the
  // new vehicles' ids); the first node's id in *first_id.
  PoseGraph TakeNew(int* first_id);
  // Vehicles below `vehicle` will not be referred to again: their records
  // are dropped (bounded memory).
  void ForgetVehiclesBefore(int vehicle);

  int num_nodes() const {
    return first_id_ + static_cast<int>(new_.nodes.size());
  }
  int num_edges() const {
    return edges_taken_ + static_cast<int>(new_.edges.size());
  }

 private:
  struct Vehicle {
    int id;
    double t_s;
    double distance_m;
    Pose2 initial;
  };
  const Vehicle& VehicleAt(int vehicle) const;
  int AddNode(const Node& node);
  int BiasNode(int vehicle);

  GraphOptions options_;
  PoseGraph new_;     // assembled, not yet taken
  int first_id_ = 0;  // id of new_.nodes[0]
  int edges_taken_ = 0;
  std::deque<Vehicle> vehicles_;
  int first_vehicle_ = 0;  // index of vehicles_.front()
  int num_vehicles_ = 0;
  double t0_s_ = 0.0;  // first vehicle's time
  std::vector<int> bias_of_segment_;
  // The previous accepted fix, for the course of gnss_heading_information.
  bool have_last_fix_ = false;
  double last_fix_t_s_ = 0.0;
  Eigen::Vector2d last_fix_utm_m_ = Eigen::Vector2d::Zero();
};

// Assembles the chosen model. Node 0 is the fixed UTM tile origin; vehicle
// node ids are 1..N in the order of inputs.vehicle_initial.
PoseGraph BuildPoseGraph(const GraphInputs& inputs, const GraphOptions& options);

// "vehicle" | "reading" (GraphOptions::gnss_node_start).
StatusOr<GraphOptions::GnssNodeStart> ParseGnssNodeStart(
    const std::string& text);
std::string GnssNodeStartName(GraphOptions::GnssNodeStart start);

// Information for a GNSS fix (section 5.4): diag((epx/2)^-2, (epy/2)^-2).
Eigen::Matrix2d GnssInformation(double epx_m, double epy_m);

}  // namespace pgloc

#endif  // PGLOC_GRAPH_POSE_GRAPH_H_
