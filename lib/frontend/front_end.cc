#include "frontend/front_end.h"

#include <glog/logging.h>

#include <cmath>
#include <limits>

#include "common/angles.h"

namespace pgloc {
namespace {
double Heading(const Eigen::Vector2d& v) { return std::atan2(v.y(), v.x()); }
}  // namespace

bool PairRotation(const CourseFix& a, const CourseFix& b, double distance_m,
                  double* rotation_rad) {
  const Eigen::Vector2d dg = b.utm_m - a.utm_m;
  const Eigen::Vector2d dd = b.dr.Translation() - a.dr.Translation();
  if (dg.norm() < distance_m || dd.norm() < distance_m) return false;
  *rotation_rad = WrapAngle(Heading(dg) - Heading(dd));
  return true;
}

OnlineStart::OnlineStart(const FrontEndOptions& options)
    : distance_m_(options.init_heading_distance_m),
      heading_from_gnss_(options.init_heading_from_gnss) {}

void OnlineStart::Add(const CourseFix& fb, int vehicle) {
  if (heading_from_gnss_ && course_ == Course::kSearching) {
    double r;
    if (fb.t_s - first_.t_s > kCourseWindowS) {
      course_ = Course::kFailed;
    } else if (PairRotation(first_, fb, distance_m_, &r)) {
      course_ = Course::kFound;
    }
  }
  if (course_ == Course::kNone) {
    first_ = fb;
    course_ = Course::kSearching;
  }
  if (found()) return;
  for (const CourseFix& fa : recent_) {
    if (fb.t_s - fa.t_s > kCourseWindowS) continue;
    double rotation;
    if (!PairRotation(fa, fb, distance_m_, &rotation)) continue;
    if (!heading_from_gnss_) rotation = 0.0;
    vehicle_ = vehicle;
    pose_ =
        Pose2(fb.utm_m.x(), fb.utm_m.y(), WrapAngle(fb.dr.yaw_rad + rotation));
    recent_.clear();
    return;
  }
  recent_.push_back(fb);
  // Later fixes are later still: older ones can never pair again.
  while (fb.t_s - recent_.front().t_s > kCourseWindowS) recent_.pop_front();
}

void AppendOdometryItems(const OdometryEdge& e, double from_t_s, double to_t_s,
                         std::vector<GraphInputs::Odometry>* items) {
  // A yaw-rate bias acts only on the CAN-integrated part of an edge.
  const double duration =
      e.can_duration_s >= 0.0 ? e.can_duration_s : to_t_s - from_t_s;
  items->push_back({e.from, e.to, e.from_T_to, e.information, duration,
                    e.standstill || e.across_gap || duration <= 0.0});
  if (e.vo_fraction > 0.0) {
    Eigen::Matrix3d yaw_only = Eigen::Matrix3d::Zero();
    yaw_only(0, 0) = yaw_only(1, 1) = 1e-9;
    yaw_only(2, 2) = e.can_information(2, 2);
    items->push_back(
        {e.from, e.to, e.can_from_T_to, yaw_only, to_t_s - from_t_s, false});
  }
}

StatusOr<UtmZone> ChooseDriveZone(const std::optional<std::string>& utm_zone,
                                  const ZoneVote& fixes, const ZoneVote& truth,
                                  const std::string& source) {
  if (utm_zone) return ParseUtmZone(*utm_zone);
  if (!fixes.empty()) return fixes.Winner();
  if (!truth.empty()) return truth.Winner();
  return DataError(source +
                   ": no GNSS fix and no truth: cannot place the drive");
}

void FrontEnd::Gate::Next(const Pose2* dr, FixRecord* f) {
  GateInput in;
  in.t_s = f->t_s;
  in.utm_m = f->utm_m;
  if (dr != nullptr) in.odometry = *dr;
  f->gate = gate_.Next(in);
  // Accepted implies odometry (the gate rejects a fix without it).
  if (f->gate.accepted && dr != nullptr)
    start_.Add({f->t_s, f->utm_m, *dr}, f->vehicle);
}

FrontEnd::FrontEnd(const FrontEndOptions& options, FrontEndSink* sink,
                   bool gate_fixes)
    : sink_(sink),
      gate_fixes_(gate_fixes),
      odometry_(options.odometry),
      gate_(options) {}

void FrontEnd::AddFix(const FixRecord& fix, int request) {
  pending_.push_back({fix, request});
}

Status FrontEnd::AddCan(const CanSample& sample) {
  sink_->OnCan(sample);
  PGLOC_RETURN_IF_ERROR(odometry_.AddSample(sample));
  return HandleEvents();
}

Status FrontEnd::Finish() {
  PGLOC_RETURN_IF_ERROR(odometry_.Finish());
  PGLOC_RETURN_IF_ERROR(HandleEvents());
  PGLOC_RETURN_IF_ERROR(DrainFixes());
  CHECK(pending_.empty()) << "a fix refers to a request never added";
  return sink_->OnFinish();
}

Status FrontEnd::HandleEvents() {
  odometry_.TakeEvents(&events_);
  for (const OdometryStream::Event& e : events_) {
    if (e.kind == OdometryStream::Event::Kind::kNode) {
      newest_ = e.node;
      newest_dr_ = e.value.world_T_vehicle;
      PGLOC_RETURN_IF_ERROR(
          sink_->OnVehicle(e.node, e.value, e.node > 0 ? &e.edge : nullptr));
      continue;
    }
    // Requests resolve in order, to the newest node (or -1).
    CHECK_EQ(e.request, first_request_ + static_cast<int>(resolved_.size()));
    resolved_.push_back({e.node, e.node >= 0 ? newest_dr_ : Pose2()});
    sink_->OnRequest(e.request, e.node);
    PGLOC_RETURN_IF_ERROR(DrainFixes());
  }
  return Status::Ok();
}

Status FrontEnd::DrainFixes() {
  while (!pending_.empty()) {
    PendingFix& p = pending_.front();
    const Pose2* dr = nullptr;
    p.fix.vehicle = -1;
    if (p.request >= 0) {
      const int k = p.request - first_request_;
      CHECK_GE(k, 0) << "fixes must refer to requests in order";
      if (k >= static_cast<int>(resolved_.size())) break;
      p.fix.vehicle = resolved_[k].node;
      if (p.fix.vehicle >= 0) dr = &resolved_[k].dr;
    }
    if (gate_fixes_) gate_.Next(dr, &p.fix);
    const FixRecord fix = p.fix;
    // Requests before this one are never needed again.
    if (p.request >= 0) {
      while (first_request_ < p.request) {
        resolved_.pop_front();
        ++first_request_;
      }
    }
    pending_.pop_front();
    PGLOC_RETURN_IF_ERROR(sink_->OnFix(fix));
  }
  return Status::Ok();
}

Status FeedDrive(const std::vector<CanSample>& can,
                 const std::vector<double>& requests,
                 const std::vector<FixRecord>& fixes,
                 const std::vector<int>& request_of_fix, FrontEnd* front_end) {
  CHECK_EQ(fixes.size(), request_of_fix.size());
  size_t r = 0, f = 0;
  // Requests up to time t, then the fixes whose request is in (or that have
  // none and lie at or before t).
  auto feed_until = [&](double t) {
    for (; r < requests.size() && requests[r] <= t; ++r)
      front_end->AddRequest(requests[r]);
    for (; f < fixes.size(); ++f) {
      const int q = request_of_fix[f];
      if (q >= 0 ? q >= static_cast<int>(r) : fixes[f].t_s > t) break;
      front_end->AddFix(fixes[f], q);
    }
    return Status::Ok();
  };
  size_t k = 0;
  auto next_can = [&](CanSample* sample, Status*) {
    if (k == can.size()) return false;
    *sample = can[k++];
    return true;
  };
  return MergeInTimeOrder(next_can, feed_until, front_end);
}

Status MergeInTimeOrder(
    const std::function<bool(CanSample* sample, Status* status)>& next_can,
    const std::function<Status(double t_s)>& feed_until, FrontEnd* front_end) {
  CanSample sample;
  Status status;
  while (next_can(&sample, &status)) {
    PGLOC_RETURN_IF_ERROR(feed_until(sample.t_s));
    PGLOC_RETURN_IF_ERROR(front_end->AddCan(sample));
  }
  PGLOC_RETURN_IF_ERROR(status);
  PGLOC_RETURN_IF_ERROR(feed_until(std::numeric_limits<double>::infinity()));
  return front_end->Finish();
}

}  // namespace pgloc
