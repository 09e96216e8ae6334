// The one front end of a run (issue 17, item 3): CAN samples and GNSS fixes
// in time order -> odometry nodes and edges (OdometryStream) -> each fix
// resolved to its vehicle node, gated (GateStream) and, once accepted, fed
// to the online start. The batch run (RunDrive) feeds it from memory, the
// streamed run (StreamHoppingRun) row by row from the files; both hand what
// it emits to their back ends (global, hopping, tightly coupled). So the
// time-ordered merge, the online-start rule, the course rotation, the
// odometry edge -> graph item conversion and the UTM zone choice exist
// once, here.
#ifndef PGLOC_FRONTEND_FRONT_END_H_
#define PGLOC_FRONTEND_FRONT_END_H_

#include <Eigen/Core>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/pose2.h"
#include "common/status.h"
#include "core/drive.h"
#include "frontend/fix_record.h"
#include "frontend/front_end_options.h"
#include "geo/utm.h"
#include "gnss/gate.h"
#include "graph/pose_graph.h"
#include "odometry/odometry.h"

namespace pgloc {

// Two accepted fixes further apart in time than this never give a course
// (the online start, the initial guess's start heading and its segment
// rotations, the EKF's start): over longer spans the dead reckoning's
// heading has drifted too far to be compared with the GNSS course, s.
constexpr double kCourseWindowS = 120.0;

// An accepted fix with the dead-reckoned pose of its vehicle node.
struct CourseFix {
  double t_s = 0.0;
  Eigen::Vector2d utm_m = Eigen::Vector2d::Zero();
  Pose2 dr;
};

// Rotation that turns the dead-reckoned displacement from `a` to `b` into
// the GNSS one; false when either is shorter than distance_m.
bool PairRotation(const CourseFix& a, const CourseFix& b, double distance_m,
                  double* rotation_rad);

// The online start (the hopping window and the tightly-coupled window
// start there): the first accepted fix b that lies
// FrontEndOptions::init_heading_distance_m from an earlier accepted fix a
// within kCourseWindowS (in both GNSS and odometry), so that the start heading
// is known from data up to b only. The start node is b's vehicle, at b's fix
// with that heading (with init_heading_from_gnss false: the odometry's own
// heading). Also the start-heading check of InitialGuess: whether the first
// accepted fix has such a partner (course_found). Holds the accepted fixes
// of the last kCourseWindowS until the start.
class OnlineStart {
 public:
  explicit OnlineStart(const FrontEndOptions& options);
  // Each accepted fix (it has odometry) in time order, with its vehicle.
  void Add(const CourseFix& fix, int vehicle);
  bool found() const { return vehicle_ >= 0; }
  int vehicle() const { return vehicle_; }  // -1 until found
  const Pose2& pose() const { return pose_; }
  // Some accepted fix pairs with the first accepted one (init heading).
  bool course_found() const { return course_ == Course::kFound; }

 private:
  enum class Course { kNone, kSearching, kFound, kFailed };
  double distance_m_;
  bool heading_from_gnss_;
  int vehicle_ = -1;
  Pose2 pose_;
  std::deque<CourseFix> recent_;  // accepted, last kCourseWindowS
  Course course_ = Course::kNone;
  CourseFix first_;
};

// The graph's odometry items of one odometry edge (from_t_s, to_t_s: its
// nodes' times): the edge itself, its yaw-rate bias acting only on the
// CAN-integrated part; and where visual odometry measured part of it, CAN's
// heading change over the whole edge, heading only (with VO on the
// translation this is what observes the yaw-rate bias).
void AppendOdometryItems(const OdometryEdge& edge, double from_t_s,
                         double to_t_s,
                         std::vector<GraphInputs::Odometry>* items);

// The one UTM zone of a drive: `utm_zone` (dataset.yaml) if given, else the
// zone most of its fixes (mode >= 2) fall in, else most of its truth rows.
// DataError naming `source` if there is neither; InvalidArgumentError for a
// bad utm_zone.
StatusOr<UtmZone> ChooseDriveZone(const std::optional<std::string>& utm_zone,
                                  const ZoneVote& fixes, const ZoneVote& truth,
                                  const std::string& source);

// What the front end emits, in time order.
class FrontEndSink {
 public:
  virtual ~FrontEndSink() = default;
  // Vehicle node `vehicle` (0, 1, ...); for vehicle > 0 `edge` is the
  // odometry edge from vehicle - 1 (null for vehicle 0).
  virtual Status OnVehicle(int vehicle, const OdometryNode& node,
                           const OdometryEdge* edge) = 0;
  // A fix resolved to its vehicle (-1: outside the CAN coverage or, with
  // --gnss pseudorange, at no epoch) and gated (unless gate_fixes is off),
  // in the order the fixes were added.
  virtual Status OnFix(const FixRecord& fix) = 0;
  // Request `request` resolved to vehicle `vehicle` (-1: none), in request
  // order (BuildPseudorangeInputs maps the epochs to their nodes so).
  virtual void OnRequest(int request, int vehicle) {
    (void)request;
    (void)vehicle;
  }
  // Each CAN sample, before the odometry sees it (the EKF back end predicts
  // with the samples themselves, not the odometry edges).
  virtual void OnCan(const CanSample& sample) { (void)sample; }
  // After the last sample, request and fix (FrontEnd::Finish).
  virtual Status OnFinish() { return Status::Ok(); }
};

// The streamed front end. Feed: requests and fixes before the first CAN
// sample at or after their time (the time-ordered merge; FeedDrive does it
// for a drive in memory), CAN samples, then Finish.
class FrontEnd {
 public:
  // gate_fixes false: fixes reach the sink with their vehicle but not gated
  // nor seen by online_start(); the caller gates them later with FixGate
  // (the batch run with --odometry svo+can, whose source selection
  // re-integrates the whole chain before the gate may see it).
  FrontEnd(const FrontEndOptions& options, FrontEndSink* sink,
           bool gate_fixes = true);

  // A node request at t_s (a fix's or a pseudorange epoch's time); returns
  // its index.
  int AddRequest(double t_s) { return odometry_.AddRequest(t_s); }
  // A fix (vehicle and gate unset) resolved through request `request` (-1:
  // no node, vehicle -1).
  void AddFix(const FixRecord& fix, int request);
  // A fix that is its own request (--gnss fixes).
  void AddFixWithRequest(const FixRecord& fix) {
    AddFix(fix, AddRequest(fix.t_s));
  }
  Status AddCan(const CanSample& sample);
  Status Finish();

  const OdometryStream& odometry() const { return odometry_; }
  const OnlineStart& online_start() const { return gate_.start(); }

 private:
  Status HandleEvents();
  Status DrainFixes();

  // The gate and the online start, fed fixes in order.
  class Gate {
   public:
    explicit Gate(const FrontEndOptions& options)
        : gate_(options.gate), start_(options) {}
    void Next(const Pose2* dr, FixRecord* fix);
    const OnlineStart& start() const { return start_; }

   private:
    GateStream gate_;
    OnlineStart start_;
  };
  friend class FixGate;

  FrontEndSink* sink_;
  bool gate_fixes_;
  OdometryStream odometry_;
  Gate gate_;
  std::vector<OdometryStream::Event> events_;
  struct PendingFix {
    FixRecord fix;
    int request;
  };
  std::deque<PendingFix> pending_;  // waiting for their request's node
  // Requests resolved and still referred to: node (-1: none) and its dead
  // reckoning; resolved_[0] is request first_request_.
  struct Resolved {
    int node;
    Pose2 dr;
  };
  std::deque<Resolved> resolved_;
  int first_request_ = 0;
  int newest_ = -1;  // newest vehicle node
  Pose2 newest_dr_;
};

// The front end's gate and online start on their own, for fixes whose
// vehicles' dead reckoning is final only after the whole chain (see
// FrontEnd's gate_fixes): the same decisions in the same order.
class FixGate {
 public:
  explicit FixGate(const FrontEndOptions& options) : gate_(options) {}
  // `dr`: the fix's vehicle's dead reckoning (null: no vehicle).
  void Next(const Pose2* dr, FixRecord* fix) { gate_.Next(dr, fix); }
  const OnlineStart& online_start() const { return gate_.start(); }

 private:
  FrontEnd::Gate gate_;
};

// The time-ordered merge, the front end's input contract, written once for
// a drive in memory (FeedDrive) and one read row by row (the streamed run):
// for each CAN sample next_can gives, feed_until(t) first adds to the front
// end every GNSS item (request, fix) at or before the sample's time t, then
// the sample goes in; after the last sample (next_can false; a read error
// in its *status ends the merge), feed_until(+infinity) adds the items
// after the CAN coverage, then Finish.
Status MergeInTimeOrder(
    const std::function<bool(CanSample* sample, Status* status)>& next_can,
    const std::function<Status(double t_s)>& feed_until, FrontEnd* front_end);

// Feeds a drive in memory through `front_end` in the streamed order: each
// fix (and request) before the first CAN sample at or after its time.
// `fixes` with their request indices (-1: none) and `requests` (times,
// non-decreasing; the requests are added in order, merged with the fixes
// by time), then Finish.
Status FeedDrive(const std::vector<CanSample>& can,
                 const std::vector<double>& requests,
                 const std::vector<FixRecord>& fixes,
                 const std::vector<int>& request_of_fix, FrontEnd* front_end);

}  // namespace pgloc

#endif  // PGLOC_FRONTEND_FRONT_END_H_
