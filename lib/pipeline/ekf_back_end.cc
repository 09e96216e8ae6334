#include "pipeline/ekf_back_end.h"

#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

namespace pgloc {
namespace {
using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}
}  // namespace

EkfBackEnd::EkfBackEnd(const RunOptions& run, const EkfOptions& ekf,
                       EkfTrack* track)
    : distance_m_(run.init_heading_distance_m),
      max_can_gap_s_(run.odometry.max_can_gap_s),
      ekf_(ekf),
      track_(track) {}

Status EkfBackEnd::OnVehicle(int, const OdometryNode&, const OdometryEdge*) {
  return Status::Ok();  // the filter predicts with the CAN samples
}

Status EkfBackEnd::OnFix(const FixRecord& fix) {
  pending_.push_back(fix);
  Drain();
  return Status::Ok();
}

void EkfBackEnd::OnCan(const CanSample& sample) {
  can_.push_back(sample);
  Drain();
}

Status EkfBackEnd::OnFinish() {
  can_done_ = true;
  Drain();
  return Status::Ok();
}

void EkfBackEnd::Drain() {
  // A fix is processed once the CAN interval containing it is complete: a
  // sample after it has arrived (or there is none).
  while (!pending_.empty() &&
         (can_done_ ||
          (can_.size() >= 2 && can_.back().t_s > pending_.front().t_s))) {
    Process(pending_.front());
    pending_.pop_front();
  }
}

void EkfBackEnd::Process(const FixRecord& f) {
  const auto t0 = Clock::now();
  EkfTrack& tr = *track_;
  tr.fixes.push_back(f);
  if (!filter_) {
    for (const FixRecord& a : recent_) {
      if (f.t_s - a.t_s > kCourseWindowS) continue;
      const Eigen::Vector2d d = f.utm_m - a.utm_m;
      if (d.norm() < distance_m_) continue;
      filter_.emplace(
          ekf_, Pose2(f.utm_m.x(), f.utm_m.y(), std::atan2(d.y(), d.x())));
      recent_.clear();
      // The filter state is at the fix: the interval containing it next.
      while (can_.size() >= 2 && can_[1].t_s <= f.t_s) can_.pop_front();
      now_s_ = f.t_s;
      tr.world_T_vehicle.push_back(filter_->pose());
      tr.started.push_back(true);
      tr.accepted.push_back(true);
      tr.chi2.push_back(-1.0);
      tr.compute_s += Seconds(t0, Clock::now());
      return;
    }
    recent_.push_back(f);
    // Later fixes are later still: older ones can never pair again.
    while (f.t_s - recent_.front().t_s > kCourseWindowS) recent_.pop_front();
    tr.world_T_vehicle.push_back(Pose2());
    tr.started.push_back(false);
    tr.accepted.push_back(false);
    tr.chi2.push_back(-1.0);
    tr.compute_s += Seconds(t0, Clock::now());
    return;
  }
  // Predict through the CAN samples up to the fix time.
  while (now_s_ < f.t_s && can_.size() >= 2) {
    const CanSample& a = can_[0];
    const CanSample& b = can_[1];
    const double end = std::min(b.t_s, f.t_s);
    const bool gap = b.t_s - a.t_s > max_can_gap_s_;
    const double v = gap ? 0.0 : 0.5 * (a.speed_mps + b.speed_mps);
    const double w = gap ? 0.0 : 0.5 * (a.yaw_rate_radps + b.yaw_rate_radps);
    if (end > now_s_) filter_->Predict(v, w, end - now_s_);
    now_s_ = end;
    if (now_s_ >= b.t_s) can_.pop_front();
  }
  Eigen::Matrix2d r = Eigen::Matrix2d::Zero();
  r(0, 0) = f.epx_m * f.epx_m / 4.0;
  r(1, 1) = f.epy_m * f.epy_m / 4.0;
  double chi2 = -1.0;
  const bool used = filter_->Update(f.utm_m, r, &chi2);
  tr.world_T_vehicle.push_back(filter_->pose());
  tr.started.push_back(true);
  tr.accepted.push_back(used);
  tr.chi2.push_back(chi2);
  const double s = Seconds(t0, Clock::now());
  tr.update_s.push_back(s);
  tr.compute_s += s;
}

StatusOr<EkfTrack> RunEkf(const std::vector<CanSample>& can,
                          const std::vector<FixRecord>& fixes,
                          const UtmZone& zone, const RunOptions& run,
                          const EkfOptions& ekf, const std::string& source) {
  std::string why;
  if (!ekf.IsValid(&why)) return InvalidArgumentError(why);
  if (!run.IsValid(&why)) return InvalidArgumentError(why);
  if (can.size() < 2)
    return DataError(source + ": EKF needs at least 2 CAN samples");
  EkfTrack track;
  track.zone = zone;
  EkfBackEnd back_end(run, ekf, &track);
  // The fixes are their own requests; the front end's gate is the
  // filter's own.
  FrontEnd front(run, &back_end, /*gate_fixes=*/false);
  std::vector<double> times;
  times.reserve(fixes.size());
  for (const FixRecord& f : fixes) times.push_back(f.t_s);
  std::vector<int> request_of_fix(fixes.size());
  std::iota(request_of_fix.begin(), request_of_fix.end(), 0);
  PGLOC_RETURN_IF_ERROR(FeedDrive(can, times, fixes, request_of_fix, &front));
  CHECK_EQ(track.fixes.size(), fixes.size());
  return track;
}

StatusOr<EkfTrack> RunEkfOnDrive(const Drive& drive, const RunOptions& run,
                                 const EkfOptions& ekf,
                                 std::vector<std::string>* warnings) {
  if (drive.gnss.empty()) return DataError(drive.source + ": EKF: no GNSS fix");
  PGLOC_ASSIGN_OR_RETURN(const UtmZone zone, DriveZone(drive));
  std::vector<std::string> ignored;
  PGLOC_ASSIGN_OR_RETURN(
      std::vector<FixRecord> fixes,
      DriveFixRecords(drive, UtmProjector(zone), run,
                      warnings != nullptr ? warnings : &ignored));
  return RunEkf(drive.can, fixes, zone, run, ekf, drive.source);
}

}  // namespace pgloc
