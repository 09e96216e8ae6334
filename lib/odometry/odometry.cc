#include "odometry/odometry.h"

#include <algorithm>
#include <cmath>

#include "common/angles.h"

namespace pgloc {

bool OdometryOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  using R = OdometryRanges;
  if (!CheckRange("node_distance_m", node_distance_m, R::node_distance_m,
                  error) ||
      !CheckRange("node_heading_deg", node_heading_deg, R::node_heading_deg,
                  error) ||
      !CheckRange("drift_fraction", drift_fraction, R::drift_fraction, error) ||
      !CheckRange("drift_correlation_m", drift_correlation_m,
                  R::drift_correlation_m, error) ||
      !CheckRange("yaw_drift_fraction", yaw_drift_fraction,
                  R::yaw_drift_fraction, error) ||
      !CheckRange("yaw_rate_sigma_radps", yaw_rate_sigma_radps,
                  R::yaw_rate_sigma_radps, error) ||
      !CheckRange("yaw_correlation_s", yaw_correlation_s, R::yaw_correlation_s,
                  error) ||
      !CheckRange("standstill_information", standstill_information,
                  R::standstill_information, error)) {
    return false;
  }
  if (!(min_sigma_xy_m > 0) || !(min_sigma_yaw_rad > 0))
    return fail("sigma floors must be > 0");
  if (!(standstill_information > 0))
    return fail("standstill_information must be > 0");
  if (!(max_can_gap_s > 0)) return fail("max_can_gap_s must be > 0");
  if (!(gap_information > 0)) return fail("gap_information must be > 0");
  return true;
}

Eigen::Matrix3d OdometryInformation(double distance_m, double yaw_change_rad,
                                    double duration_s,
                                    const OdometryOptions& o) {
  const double d = std::abs(distance_m);
  const double var_xy = o.drift_fraction * o.drift_fraction * d *
                        std::max(d, o.drift_correlation_m);
  const double dyaw = std::abs(yaw_change_rad);
  const double var_rate = o.yaw_rate_sigma_radps * o.yaw_rate_sigma_radps *
                          duration_s *
                          std::max(duration_s, o.yaw_correlation_s);
  const double var_yaw =
      o.yaw_drift_fraction * o.yaw_drift_fraction * dyaw * dyaw + var_rate;
  const double sxy2 = std::max(var_xy, o.min_sigma_xy_m * o.min_sigma_xy_m);
  const double syaw2 =
      std::max(var_yaw, o.min_sigma_yaw_rad * o.min_sigma_yaw_rad);
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  info(0, 0) = 1.0 / sxy2;
  info(1, 1) = 1.0 / sxy2;
  info(2, 2) = 1.0 / syaw2;
  return info;
}

namespace {

// Integrates constant speed v and yaw rate w over dt, exactly (an arc).
Pose2 Arc(double v, double w, double dt) {
  const double dyaw = w * dt;
  const double d = v * dt;
  if (std::abs(dyaw) < 1e-9) return Pose2(d, 0.0, dyaw);
  const double r = d / dyaw;
  return Pose2(r * std::sin(dyaw), r * (1.0 - std::cos(dyaw)), dyaw);
}

}  // namespace

bool IntegrateCan(const std::vector<CanSample>& can, double t0_s, double t1_s,
                  const OdometryOptions& options, Pose2* motion,
                  double* distance_m) {
  if (can.size() < 2 || !(t1_s >= t0_s) || t0_s < can.front().t_s ||
      t1_s > can.back().t_s) {
    return false;
  }
  // First sample interval that ends after t0.
  auto it =
      std::upper_bound(can.begin(), can.end(), t0_s,
                       [](double t, const CanSample& s) { return t < s.t_s; });
  size_t k = it == can.begin() ? 0 : static_cast<size_t>(it - can.begin()) - 1;
  Pose2 m;
  double dist = 0.0;
  for (; k + 1 < can.size() && can[k].t_s < t1_s; ++k) {
    const CanSample& a = can[k];
    const CanSample& c = can[k + 1];
    const double lo = std::max(a.t_s, t0_s), hi = std::min(c.t_s, t1_s);
    if (hi <= lo) continue;
    if (c.t_s - a.t_s > options.max_can_gap_s) return false;
    const double v = 0.5 * (a.speed_mps + c.speed_mps);
    const double w = std::abs(v) <= options.standstill_speed_mps
                         ? 0.0
                         : 0.5 * (a.yaw_rate_radps + c.yaw_rate_radps);
    m = m * Arc(v, w, hi - lo);
    dist += std::abs(v) * (hi - lo);
  }
  *motion = m;
  if (distance_m != nullptr) *distance_m = dist;
  return true;
}

StatusOr<OdometryChain> BuildOdometryChain(
    const std::vector<CanSample>& can,
    const std::vector<double>& request_times_s,
    const OdometryOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgumentError("odometry: " + why);
  if (can.size() < 2) {
    return DataError("odometry: need at least 2 CAN samples, have " +
                     std::to_string(can.size()));
  }
  // The batch chain is the stream fed everything: one copy of the node
  // rules (OdometryStream).
  OdometryStream stream(options);
  for (double t : request_times_s) stream.AddRequest(t);
  for (const CanSample& c : can) PGLOC_RETURN_IF_ERROR(stream.AddSample(c));
  PGLOC_RETURN_IF_ERROR(stream.Finish());
  std::vector<OdometryStream::Event> events;
  stream.TakeEvents(&events);
  OdometryChain chain;
  chain.node_of_request.assign(request_times_s.size(), -1);
  chain.nodes.reserve(stream.nodes());
  chain.edges.reserve(stream.nodes() > 0 ? stream.nodes() - 1 : 0);
  for (OdometryStream::Event& e : events) {
    if (e.kind == OdometryStream::Event::Kind::kRequest) {
      chain.node_of_request[e.request] = e.node;
      continue;
    }
    if (e.node > 0) chain.edges.push_back(e.edge);
    chain.nodes.push_back(e.value);
  }
  chain.standstill_edges = stream.standstill_edges();
  chain.gap_edges = stream.gap_edges();
  chain.distance_m = stream.distance_m();
  return chain;
}

OdometryStream::OdometryStream(const OdometryOptions& options) : o_(options) {
  std::string why;
  if (!o_.IsValid(&why)) status_ = InvalidArgumentError("odometry: " + why);
}

int OdometryStream::AddRequest(double t_s) {
  pending_.push_back({t_s, next_request_});
  return next_request_++;
}

void OdometryStream::TakeEvents(std::vector<Event>* events) {
  events->clear();
  events->swap(events_);
}

void OdometryStream::Resolve(int node) {
  Event e;
  e.edge.information.setZero();
  e.kind = Event::Kind::kRequest;
  e.request = pending_.front().index;
  e.node = node;
  pending_.pop_front();
  events_.push_back(e);
}

void OdometryStream::Advance(double v, double w, double dt, bool gap) {
  const Pose2 step = Arc(v, w, dt);
  since_node_ = since_node_ * step;
  dist_since_node_ += std::abs(v) * dt;
  yaw_since_node_ += w * dt;
  if (std::abs(v) > o_.standstill_speed_mps || gap) moving_ = true;
  if (gap) gap_ = true;
  pose_ = pose_ * step;
  distance_ += std::abs(v) * dt;
}

// The first node (nodes_ == 0), or a node with the edge from the previous.
int OdometryStream::EmitNode(double t_s) {
  Event ev;
  ev.edge.information.setZero();
  ev.kind = Event::Kind::kNode;
  ev.node = nodes_;
  if (nodes_ > 0) {
    OdometryEdge& e = ev.edge;
    e.from = nodes_ - 1;
    e.to = nodes_;
    const double duration = t_s - last_node_t_;
    if (gap_) {
      e.from_T_to = since_node_;
      e.information = Eigen::Matrix3d::Identity() * o_.gap_information;
      e.across_gap = true;
      ++gap_edges_;
    } else if (!moving_) {
      e.from_T_to = Pose2();
      e.information = Eigen::Matrix3d::Identity() * o_.standstill_information;
      e.standstill = true;
      ++standstill_edges_;
      pose_ = last_node_pose_;
    } else {
      e.from_T_to = since_node_;
      e.information =
          OdometryInformation(dist_since_node_, yaw_since_node_, duration, o_);
    }
  }
  ev.value = {t_s, pose_, nodes_ > 0 ? distance_ : 0.0};
  last_node_pose_ = pose_;
  events_.push_back(ev);
  since_node_ = Pose2();
  dist_since_node_ = 0.0;
  yaw_since_node_ = 0.0;
  moving_ = false;
  gap_ = false;
  last_node_t_ = t_s;
  return nodes_++;
}

Status OdometryStream::AddSample(const CanSample& c) {
  PGLOC_RETURN_IF_ERROR(status_);
  if (samples_++ == 0) {
    previous_ = c;
    EmitNode(c.t_s);
    // Requests before the first sample have no odometry; one exactly at it
    // gets the first node.
    while (!pending_.empty() && pending_.front().t_s < c.t_s) Resolve(-1);
    while (!pending_.empty() && pending_.front().t_s == c.t_s) Resolve(0);
    return Status::Ok();
  }
  const CanSample a = previous_;
  previous_ = c;
  // The loop body of BuildOdometryChain, request r = pending_.front().
  const double dt_total = c.t_s - a.t_s;
  if (dt_total < 0) {
    status_ = DataError("odometry: CAN time goes backwards at t=" +
                        std::to_string(c.t_s));
    return status_;
  }
  const bool gap = dt_total > o_.max_can_gap_s;
  const double v = gap ? 0.0 : 0.5 * (a.speed_mps + c.speed_mps);
  const double w = gap || std::abs(v) <= o_.standstill_speed_mps
                       ? 0.0
                       : 0.5 * (a.yaw_rate_radps + c.yaw_rate_radps);
  double t = a.t_s;
  while (true) {
    double t_next = c.t_s;
    bool threshold = false;
    if (!gap) {
      if (std::abs(v) > 0.0) {
        const double t_d =
            t + (o_.node_distance_m - dist_since_node_) / std::abs(v);
        if (t_d < t_next) {
          t_next = std::max(t_d, t);
          threshold = true;
        }
      }
      if (std::abs(w) > 0.0) {
        const double t_a =
            t + (DegToRad(o_.node_heading_deg) - std::abs(yaw_since_node_)) /
                    std::abs(w);
        if (t_a < t_next) {
          t_next = std::max(t_a, t);
          threshold = true;
        }
      }
    }
    if (!pending_.empty() && pending_.front().t_s <= t_next) {
      const double tr = pending_.front().t_s;
      if (gap) {
        Resolve(-1);  // inside a gap: no node, no pose
        continue;
      }
      if (tr > t) Advance(v, w, tr - t, false);
      t = std::max(t, tr);
      Resolve((tr == last_node_t_ && nodes_ > 1) ? nodes_ - 1 : EmitNode(tr));
      continue;
    }
    if (t_next > t) Advance(v, w, t_next - t, gap);
    t = t_next;
    if (threshold) {
      EmitNode(t);
      continue;
    }
    if (gap) EmitNode(t);
    break;
  }
  return Status::Ok();
}

Status OdometryStream::Finish() {
  PGLOC_RETURN_IF_ERROR(status_);
  if (samples_ < 2) {
    status_ = DataError("odometry: need at least 2 CAN samples, have " +
                        std::to_string(samples_));
    return status_;
  }
  if (previous_.t_s > last_node_t_) EmitNode(previous_.t_s);
  while (!pending_.empty()) Resolve(-1);
  return Status::Ok();
}

}  // namespace pgloc
