#include "graph/pose_graph.h"

#include <cmath>

namespace pgloc {

StatusOr<GraphModel> ParseGraphModel(const std::string& text) {
  if (text == "g1" || text == "G1") return GraphModel::kG1;
  if (text == "g2" || text == "G2") return GraphModel::kG2;
  if (text == "g3" || text == "G3") return GraphModel::kG3;
  return InvalidArgumentError("unknown graph model '" + text +
                              "' (expected g1|g2|g3)");
}

std::string GraphModelName(GraphModel model) {
  switch (model) {
    case GraphModel::kG1: return "g1";
    case GraphModel::kG2: return "g2";
    case GraphModel::kG3: return "g3";
  }
  return "?";
}

StatusOr<LossKind> ParseLossKind(const std::string& text) {
  if (text == "none") return LossKind::kNone;
  if (text == "huber") return LossKind::kHuber;
  if (text == "cauchy") return LossKind::kCauchy;
  return InvalidArgumentError("unknown loss '" + text +
                              "' (expected none|huber|cauchy)");
}

std::string LossKindName(LossKind kind) {
  switch (kind) {
    case LossKind::kNone: return "none";
    case LossKind::kHuber: return "huber";
    case LossKind::kCauchy: return "cauchy";
  }
  return "?";
}

StatusOr<GraphOptions::GnssNodeStart> ParseGnssNodeStart(
    const std::string& text) {
  if (text == "vehicle") return GraphOptions::GnssNodeStart::kVehicle;
  if (text == "reading") return GraphOptions::GnssNodeStart::kReading;
  return InvalidArgumentError("unknown GNSS node start '" + text +
                              "' (expected vehicle|reading)");
}

std::string GnssNodeStartName(GraphOptions::GnssNodeStart start) {
  switch (start) {
    case GraphOptions::GnssNodeStart::kVehicle:
      return "vehicle";
    case GraphOptions::GnssNodeStart::kReading:
      return "reading";
  }
  return "?";
}

bool GraphOptions::IsValid(std::string* error) const {
  if (!CheckRange("identity_information", identity_information,
                  GraphRanges::identity_information, error) ||
      !CheckRange("gnss_heading_information", gnss_heading_information,
                  GraphRanges::gnss_heading_information, error) ||
      !CheckRange("bias_segment_s", bias_segment_s, GraphRanges::bias_segment_s,
                  error) ||
      !CheckRange("gnss_loss_scale", gnss_loss_scale,
                  GraphRanges::gnss_loss_scale, error)) {
    return false;
  }
  if (!(bias_segment_s > 0) || !(bias_prior_sigma_radps > 0) ||
      !(bias_walk_radps_per_sqrt_s > 0)) {
    if (error) *error = "bias options must be > 0";
    return false;
  }
  if (!(gnss_loss_scale > 0)) {
    if (error) *error = "gnss_loss_scale must be > 0";
    return false;
  }
  return true;
}

int PoseGraph::AddNode(const Node& node) {
  nodes.push_back(node);
  return static_cast<int>(nodes.size()) - 1;
}

void PoseGraph::AddEdge(const Edge& edge) { edges.push_back(edge); }

Eigen::Matrix2d GnssInformation(double epx_m, double epy_m) {
  Eigen::Matrix2d info = Eigen::Matrix2d::Zero();
  info(0, 0) = 1.0 / ((epx_m / 2.0) * (epx_m / 2.0));
  info(1, 1) = 1.0 / ((epy_m / 2.0) * (epy_m / 2.0));
  return info;
}

PoseGraphBuilder::PoseGraphBuilder(const GraphOptions& options)
    : options_(options) {
  Node origin;
  origin.kind = NodeKind::kOrigin;
  origin.fixed = true;
  AddNode(origin);
}

int PoseGraphBuilder::AddNode(const Node& node) {
  return first_id_ + new_.AddNode(node);
}

const PoseGraphBuilder::Vehicle& PoseGraphBuilder::VehicleAt(
    int vehicle) const {
  return vehicles_.at(static_cast<size_t>(vehicle - first_vehicle_));
}

int PoseGraphBuilder::AddVehicle(double t_s, double distance_m,
                                 const Pose2& initial) {
  Node n;
  n.kind = NodeKind::kVehicle;
  n.world_T_node = initial;
  n.t_s = t_s;
  n.vehicle = num_vehicles_;
  n.distance_m = distance_m;
  const int id = AddNode(n);
  new_.vehicle_nodes.push_back(id);
  if (num_vehicles_ == 0) t0_s_ = t_s;
  vehicles_.push_back({id, t_s, distance_m, initial});
  return num_vehicles_++;
}

void PoseGraphBuilder::ForgetVehiclesBefore(int vehicle) {
  while (!vehicles_.empty() && first_vehicle_ < vehicle) {
    vehicles_.pop_front();
    ++first_vehicle_;
  }
}

PoseGraph PoseGraphBuilder::TakeNew(int* first_id) {
  *first_id = first_id_;
  first_id_ += static_cast<int>(new_.nodes.size());
  edges_taken_ += static_cast<int>(new_.edges.size());
  PoseGraph out = std::move(new_);
  new_ = PoseGraph();
  return out;
}

// Yaw-rate bias states: one per bias_segment_s, created when the first
// odometry edge of the segment arrives.
int PoseGraphBuilder::BiasNode(int vehicle) {
  const GraphOptions& options = options_;
  const double t = VehicleAt(vehicle).t_s;
  const int seg =
      static_cast<int>(std::floor((t - t0_s_) / options.bias_segment_s));
  while (static_cast<int>(bias_of_segment_.size()) <= seg) {
    Node b;
    b.kind = NodeKind::kBias;
    b.vehicle = vehicle;
    b.t_s = t;
    const int id = AddNode(b);
    // Every state gets the weak prior (sensor spec, around 0), so a window
    // that holds a few states without their predecessors, or a standstill
    // where odometry says nothing about the bias, is never singular; the
    // random walk links consecutive states.
    Eigen::Matrix3d prior = Eigen::Matrix3d::Zero();
    prior(0, 0) =
        1.0 / (options.bias_prior_sigma_radps * options.bias_prior_sigma_radps);
    new_.AddEdge({EdgeKind::kBiasPrior, 0, id, Pose2(), prior});
    if (!bias_of_segment_.empty()) {
      Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
      info(0, 0) =
          1.0 / (options.bias_walk_radps_per_sqrt_s *
                 options.bias_walk_radps_per_sqrt_s * options.bias_segment_s);
      new_.AddEdge(
          {EdgeKind::kBiasWalk, bias_of_segment_.back(), id, Pose2(), info});
    }
    bias_of_segment_.push_back(id);
  }
  return bias_of_segment_[seg];
}

void PoseGraphBuilder::AddOdometry(const GraphInputs::Odometry& o) {
  Edge e{EdgeKind::kOdometry, VehicleAt(o.from).id, VehicleAt(o.to).id,
         o.from_T_to, o.information};
  if (options_.estimate_yaw_rate_bias && !o.bias_free) {
    e.bias = BiasNode(o.from);
    e.duration_s = o.duration_s;
  }
  new_.AddEdge(e);
}

void PoseGraphBuilder::AddGnss(const GraphInputs::Gnss& f) {
  const GraphOptions& options = options_;
  // A GNSS reading is a position in the world (UTM) frame; its heading
  // component carries no information, so the measured heading is 0 and its
  // information row is zero. With a yaw-0 reference the residual's
  // translation is then plain east/north, as epx/epy are.
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  info.topLeftCorner<2, 2>() = f.information;
  Pose2 z(f.utm_m.x(), f.utm_m.y(), 0.0);
  const Vehicle& v = VehicleAt(f.vehicle);
  const int vehicle = v.id;
  // Optional heading row: the course from the previous accepted fix. The
  // residual's translation is then R(course)^T (t - z), so the east/north
  // information is turned into that frame (R^T Omega R) to mean the same.
  const Eigen::Vector2d step = f.utm_m - last_fix_utm_m_;
  if (options.gnss_heading_information > 0 && have_last_fix_ &&
      v.t_s - last_fix_t_s_ <= 1.5 && step.norm() >= 2.0) {
    const double course = std::atan2(step.y(), step.x());
    z = Pose2(f.utm_m.x(), f.utm_m.y(), course);
    Eigen::Matrix2d r;
    r << std::cos(course), -std::sin(course), std::sin(course),
        std::cos(course);
    info.topLeftCorner<2, 2>() = r.transpose() * f.information * r;
    info(2, 2) = options.gnss_heading_information;
  }
  have_last_fix_ = true;
  last_fix_t_s_ = v.t_s;
  last_fix_utm_m_ = f.utm_m;
  switch (options.model) {
    case GraphModel::kG1:
      // Section 4.1: edge from the fixed origin straight to the vehicle.
      new_.AddEdge({EdgeKind::kGnss, 0, vehicle, z, info, options.gnss_loss,
                    options.gnss_loss_scale});
      break;
    case GraphModel::kG2: {
      // Section 4.2: optimisable GNSS node, strong identity edge.
      Node n;
      n.kind = NodeKind::kGnss;
      n.world_T_node = v.initial;
      if (options.gnss_node_start == GraphOptions::GnssNodeStart::kReading) {
        n.world_T_node = Pose2(f.utm_m.x(), f.utm_m.y(), v.initial.yaw_rad);
      }
      n.t_s = v.t_s;
      n.vehicle = f.vehicle;
      n.distance_m = v.distance_m;
      const int gnss = AddNode(n);
      new_.AddEdge({EdgeKind::kGnss, 0, gnss, z, info, options.gnss_loss,
                    options.gnss_loss_scale});
      new_.AddEdge(
          {EdgeKind::kIdentity, gnss, vehicle, Pose2(),
           Eigen::Matrix3d::Identity() * options.identity_information});
      break;
    }
    case GraphModel::kG3: {
      // Section 4.3: GNSS node fixed at the reading; the identity edge
      // carries the GNSS uncertainty.
      Node n;
      n.kind = NodeKind::kGnss;
      n.world_T_node = z;
      n.fixed = true;
      n.t_s = v.t_s;
      n.vehicle = f.vehicle;
      n.distance_m = v.distance_m;
      const int gnss = AddNode(n);
      new_.AddEdge({EdgeKind::kIdentity, gnss, vehicle, Pose2(), info,
                    options.gnss_loss, options.gnss_loss_scale});
      break;
    }
  }
}

PoseGraph BuildPoseGraph(const GraphInputs& in, const GraphOptions& options) {
  PoseGraphBuilder b(options);
  for (size_t i = 0; i < in.vehicle_initial.size(); ++i) {
    b.AddVehicle(
        in.vehicle_t_s[i],
        i < in.vehicle_distance_m.size() ? in.vehicle_distance_m[i] : 0.0,
        in.vehicle_initial[i]);
  }
  for (const auto& o : in.odometry) b.AddOdometry(o);
  for (const auto& f : in.gnss) b.AddGnss(f);
  int first_id = 0;
  return b.TakeNew(&first_id);
}

}  // namespace pgloc
