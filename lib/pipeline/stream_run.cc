#include "pipeline/stream_run.h"

#include <glog/logging.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <tuple>
#include <utility>
#include <vector>

#include "common/angles.h"
#include "eval/running_metrics.h"
#include "frontend/front_end.h"
#include "io/drive/pgloc_reader.h"
#include "io/text/atomic_file.h"
#include "pipeline/outputs.h"
#include "pipeline/run_report.h"

namespace pgloc {
namespace {

// A text file written as it is produced under a temporary name beside the
// target; Commit renames it over the target, and a file never committed
// (a failed run) is removed, so no half-written output is left.
class StreamedFile {
 public:
  StreamedFile() = default;
  StreamedFile(const StreamedFile&) = delete;
  StreamedFile& operator=(const StreamedFile&) = delete;
  ~StreamedFile() {
    if (f_ != nullptr) {
      std::fclose(f_);
      std::remove(tmp_.c_str());
    }
  }

  Status Open(const std::string& path) {
    path_ = path;
    tmp_ = path + ".tmp." + std::to_string(::getpid());
    f_ = std::fopen(tmp_.c_str(), "wb");
    if (f_ == nullptr) {
      return IoError("cannot write " + tmp_ + ": " + std::strerror(errno));
    }
    return Status::Ok();
  }
  void Write(const std::string& s) {
    if (std::fwrite(s.data(), 1, s.size(), f_) != s.size()) failed_ = true;
  }
  Status Commit() {
    const bool flushed = std::fflush(f_) == 0 && ::fsync(::fileno(f_)) == 0;
    const bool closed = std::fclose(f_) == 0;
    f_ = nullptr;
    if (failed_ || !flushed || !closed) {
      std::remove(tmp_.c_str());
      return IoError("cannot write " + tmp_ + ": " + std::strerror(errno));
    }
    if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
      const std::string why = std::strerror(errno);
      std::remove(tmp_.c_str());
      return IoError("cannot rename " + tmp_ + " to " + path_ + ": " + why);
    }
    return Status::Ok();
  }

 private:
  std::string path_, tmp_;
  std::FILE* f_ = nullptr;
  bool failed_ = false;
};

// Rows that cannot be projected in the drive's zone, as LoadDrive's
// RejectUnprojectable reports them: an error under the default policy;
// under skip counted, listed and noted (gnss first, then truth, after the
// reader's own rows, as in the batch run).
class UnprojectableRows {
 public:
  UnprojectableRows(const BadRowPolicy& policy, const UtmZone& zone,
                    bool forced)
      : policy_(policy), zone_(zone), forced_(forced) {}

  struct File {
    SkippedRows skipped;
    int bad = 0, good = 0;
    std::string path;
  };
  File gnss, truth;

  // OK (the row is skipped) or the error that ends the run.
  Status Reject(File* f, const std::string& what, int line, double t_s,
                double lat, double lon, const std::string& why) {
    ++f->bad;
    BadRowSink sink(policy_, &f->skipped);
    return sink.Reject(UnprojectableError(f->path, line, what, t_s, lat, lon,
                                          zone_, forced_, why));
  }

  // RejectUnprojectable's end-of-file checks and notes.
  Status Finish(std::vector<std::string>* notes, SkippedRows* skipped) const {
    for (const auto& [f, what, plural] :
         {std::tuple<const File*, const char*, const char*>{&gnss, "fix",
                                                            "fixes"},
          {&truth, "truth row", "truth rows"}}) {
      if (f->bad == 0) continue;
      if (f->good == 0)
        return NoneProjectableError(f->path, what, f->bad, zone_, forced_);
      notes->push_back(
          SkippedUnprojectableNote(f->path, what, plural, f->bad, zone_));
      skipped->count += f->skipped.count;
      for (const auto& row : f->skipped.listed)
        if (static_cast<int>(skipped->listed.size()) < policy_.max_listed)
          skipped->listed.push_back(row);
    }
    return Status::Ok();
  }

  bool forced() const { return forced_; }

 private:
  BadRowPolicy policy_;
  UtmZone zone_;
  bool forced_;
};

// TruthInterpolator::At over rtk.csv read row by row, for non-decreasing
// query times: only the samples on either side of the last query are held.
class TruthStream {
 public:
  TruthStream(PglocDriveStream* in, const UtmProjector& utm,
              UnprojectableRows* unprojectable, double max_gap_s = 1.5)
      : in_(in),
        utm_(utm),
        unprojectable_(unprojectable),
        max_gap_s_(max_gap_s) {}

  // False if t is outside the truth or inside a gap (or on a read error,
  // then *status is set).
  bool At(double t_s, Eigen::Vector2d* utm_m, Status* status) {
    *status = Status::Ok();
    while (!(next_ && next_->t_s >= t_s)) {
      if (eof_) return false;  // after the last sample
      if (next_) prev_ = next_;
      TruthSample s;
      Eigen::Vector2d e;
      if (!NextProjected(&s, &e, status)) {
        eof_ = true;
        next_.reset();
        return false;
      }
      next_ = Sample{s.t_s, e};
    }
    if (next_->t_s == t_s) {
      *utm_m = next_->utm_m;
      return true;
    }
    if (!prev_) return false;  // before the first sample
    const double dt = next_->t_s - prev_->t_s;
    if (dt > max_gap_s_ || dt <= 0.0) return false;
    const double f = (t_s - prev_->t_s) / dt;
    *utm_m = prev_->utm_m + f * (next_->utm_m - prev_->utm_m);
    return true;
  }

  // Time range of the truth rows read (all of them after Drain); false if
  // none.
  bool Range(double* first_t_s, double* last_t_s) const {
    if (!first_t_s_) return false;
    *first_t_s = *first_t_s_;
    *last_t_s = last_t_s_;
    return true;
  }

  // Reads (and so checks) the rest of rtk.csv, as the batch reader does.
  Status Drain() {
    Status status;
    TruthSample s;
    Eigen::Vector2d e;
    while (!eof_ && NextProjected(&s, &e, &status)) {
    }
    eof_ = true;
    return status;
  }

 private:
  // The next truth row that projects in the zone; the others are bad rows.
  bool NextProjected(TruthSample* s, Eigen::Vector2d* utm_m, Status* status) {
    while (in_->NextTruth(s, status)) {
      std::string why;
      if (utm_.Forward(s->lat_deg, s->lon_deg, utm_m, &why)) {
        ++unprojectable_->truth.good;
        if (!first_t_s_) first_t_s_ = s->t_s;
        last_t_s_ = s->t_s;
        return true;
      }
      *status =
          unprojectable_->Reject(&unprojectable_->truth, "truth row", s->line,
                                 s->t_s, s->lat_deg, s->lon_deg, why);
      if (!status->ok()) return false;
    }
    return false;
  }

  struct Sample {
    double t_s;
    Eigen::Vector2d utm_m;
  };
  PglocDriveStream* in_;
  UtmProjector utm_;
  UnprojectableRows* unprojectable_;
  double max_gap_s_;
  std::optional<Sample> prev_, next_;
  bool eof_ = false;
  std::optional<double> first_t_s_;  // of the rows read so far
  double last_t_s_ = 0.0;
};

// One PPS epoch (a fix with odometry) waiting for its vehicle's online or
// window-final pose.
struct Epoch {
  int vehicle;
  Eigen::Vector2d fix_utm_m;
  bool has_truth;
  Eigen::Vector2d truth_utm_m;
};

class StreamRun : public FrontEndSink {
 public:
  StreamRun(const RunOptions& o, PglocDriveStream* in, const UtmZone& zone,
            bool forced_zone, const BadRowPolicy& bad_rows, DriveResult* result)
      : o_(o),
        in_(in),
        utm_(zone),
        unprojectable_(bad_rows, zone, forced_zone),
        result_(result),
        front_(o, this),
        builder_(o.graph),
        window_(
            o.hopping, o.solver,
            [this](int v, const Pose2& p) { OnOnline(v, p); },
            [this](int v, const Pose2& p) { OnFinal(v, p); }),
        truth_(in, utm_, &unprojectable_) {
    unprojectable_.gnss.path = in->gnss_path();
    unprojectable_.truth.path = in->truth_path();
  }

  Status Run(const std::string& out_dir) {
    PGLOC_RETURN_IF_ERROR(trajectory_.Open(out_dir + "/trajectory.csv"));
    PGLOC_RETURN_IF_ERROR(
        final_file_.Open(out_dir + "/trajectory_window_final.csv"));
    PGLOC_RETURN_IF_ERROR(fixes_file_.Open(out_dir + "/fixes.csv"));
    trajectory_.Write(PosesCsvHeader(
        utm_.zone(), "online trajectory (pose known at each node's time)"));
    final_file_.Write(
        PosesCsvHeader(utm_.zone(),
                       "window-final trajectory (each node's last window "
                       "estimate)"));
    fixes_file_.Write(FixesCsvHeader());

    // The time-ordered merge (MergeInTimeOrder): every fix at or before a
    // CAN sample goes to the odometry before that sample.
    std::optional<GnssFix> next_fix;
    bool fixes_done = false;
    auto feed_until = [&](double t_s) -> Status {
      while (true) {
        if (!next_fix && !fixes_done) {
          GnssFix f;
          Status st;
          if (in_->NextFix(&f, &st)) {
            next_fix = f;
          } else {
            fixes_done = true;
          }
          PGLOC_RETURN_IF_ERROR(st);
        }
        if (!next_fix || next_fix->t_s > t_s) return Status::Ok();
        PGLOC_RETURN_IF_ERROR(AddFix(*next_fix));
        next_fix.reset();
      }
    };
    auto next_can = [&](CanSample* sample, Status* st) {
      if (!in_->NextCan(sample, st)) return false;
      if (!can_first_t_s_) can_first_t_s_ = sample->t_s;
      can_last_t_s_ = sample->t_s;
      return true;
    };
    PGLOC_RETURN_IF_ERROR(MergeInTimeOrder(next_can, feed_until, &front_));
    if (newest_ >= 0) {
      // The last vehicle has no edge leaving it: complete now.
      AddPendingGnss();
      FeedWindow();
      CompleteVehicle(newest_);
    }
    window_.Finish();
    if (has_truth_) PGLOC_RETURN_IF_ERROR(truth_.Drain());
    PGLOC_RETURN_IF_ERROR(Summarise());
    PGLOC_RETURN_IF_ERROR(trajectory_.Commit());
    PGLOC_RETURN_IF_ERROR(final_file_.Commit());
    return fixes_file_.Commit();
  }

  void set_has_truth(bool v) { has_truth_ = v; }

 private:
  // RunDrive's FixRecord of a fix, as a request to the odometry; a fix
  // that cannot be projected in the zone is a bad row (LoadDrive's
  // RejectUnprojectable).
  Status AddFix(const GnssFix& g) {
    Eigen::Vector2d e;
    std::string why;
    if (!utm_.Forward(g.lat_deg, g.lon_deg, &e, &why)) {
      return unprojectable_.Reject(&unprojectable_.gnss, "fix", g.line, g.t_s,
                                   g.lat_deg, g.lon_deg, why);
    }
    ++unprojectable_.gnss.good;
    fix_min_t_s_ = std::min(fix_min_t_s_, g.t_s);
    fix_max_t_s_ = std::max(fix_max_t_s_, g.t_s);
    FixRecord f;
    Status error;
    CHECK(MakeFixRecord(g, utm_, o_, in_->gnss_path(), &defaulted_, &f, &error,
                        unprojectable_.forced()))
        << error.message();
    front_.AddFixWithRequest(f);
    return Status::Ok();
  }

  // The front end's vehicle node v (with the odometry edge from v - 1).
  Status OnVehicle(int v, const OdometryNode& node,
                   const OdometryEdge* edge) override {
    CHECK_EQ(
        builder_.AddVehicle(node.t_s, node.distance_m, node.world_T_vehicle),
        v);
    if (edge != nullptr) {
      items_.clear();
      AppendOdometryItems(*edge, newest_t_s_, node.t_s, &items_);
      for (const GraphInputs::Odometry& item : items_)
        builder_.AddOdometry(item);
      // The vehicle before is complete: its GNSS items go after the edge
      // leaving it, as in BuildPoseGraph.
      AddPendingGnss();
    }
    FeedWindow();
    vehicle_t_s_.push_back(node.t_s);
    if (v > 0) CompleteVehicle(v - 1);
    newest_ = v;
    newest_t_s_ = node.t_s;
    return Status::Ok();
  }

  // A fix resolved to its vehicle and gated by the front end.
  Status OnFix(const FixRecord& f) override {
    if (f.gate.accepted) {
      ++result_->accepted;
    } else {
      ++result_->rejected;
    }
    fixes_file_.Write(FixCsvRow(f));
    ReferenceFix reference;  // HoppingOptions::lost_check_s, as the batch run
    if (ReferenceFixOf(f, &reference)) window_.AddReferenceFix(reference);
    if (f.vehicle >= 0 && !first_covered_) first_covered_ = true;
    if (f.gate.accepted) {
      pending_gnss_.push_back(
          {f.vehicle, f.utm_m, GnssInformation(f.epx_m, f.epy_m)});
    }
    if (!has_truth_) return Status::Ok();
    if (f.vehicle < 0) {
      ++no_odometry_;
      return Status::Ok();
    }
    if (!first_epoch_t_s_) first_epoch_t_s_ = f.t_s;
    last_epoch_t_s_ = f.t_s;
    Epoch ep{f.vehicle, f.utm_m, false, Eigen::Vector2d::Zero()};
    Status st;
    ep.has_truth = truth_.At(f.t_s, &ep.truth_utm_m, &st);
    PGLOC_RETURN_IF_ERROR(st);
    if (ep.has_truth) {
      gnss_.Add(f.utm_m - ep.truth_utm_m);
    } else {
      ++skipped_no_truth_;
    }
    online_epochs_.push_back(ep);
    final_epochs_.push_back(ep);
    return Status::Ok();
  }

  void AddPendingGnss() {
    for (const GraphInputs::Gnss& g : pending_gnss_) builder_.AddGnss(g);
    pending_gnss_.clear();
  }

  void FeedWindow() {
    int first_id = 0;
    const PoseGraph g = builder_.TakeNew(&first_id);
    for (size_t k = 0; k < g.nodes.size(); ++k)
      window_.AddNode(first_id + static_cast<int>(k), g.nodes[k]);
    for (const Edge& e : g.edges) window_.AddEdge(e);
  }

  // Hands vehicle v (complete: the edge leaving it, its fixes) to the
  // window.
  void CompleteVehicle(int v) {
    if (window_.started()) {
      window_.Arrive(v);
    } else if (v == front_.online_start().vehicle()) {
      window_.Start(v, front_.online_start().pose());
    } else {
      // Before the online start the car has only the fix.
      window_.Skip(v);
      ScoreEpochs(v, nullptr, &online_epochs_, &fused_, true);
      ScoreEpochs(v, nullptr, &final_epochs_, &window_final_, false);
      PopVehicleTime(v);
    }
    builder_.ForgetVehiclesBefore(v + 1);
  }

  double VehicleTime(int v) const {
    return vehicle_t_s_.at(static_cast<size_t>(v - first_time_vehicle_));
  }
  void PopVehicleTime(int v) {
    CHECK_EQ(v, first_time_vehicle_);
    vehicle_t_s_.pop_front();
    ++first_time_vehicle_;
  }

  std::string PoseRow(int v, const Pose2& p) const {
    return PoseCsvRow(VehicleTime(v), p, utm_);
  }

  // ScoreAtFixEpochs for the epochs of vehicle v (pose null: not valid, the
  // raw fix is used).
  void ScoreEpochs(int v, const Pose2* pose, std::deque<Epoch>* epochs,
                   RunningMetrics* track, bool count_uninitialised) {
    while (!epochs->empty() && epochs->front().vehicle <= v) {
      const Epoch& ep = epochs->front();
      CHECK_EQ(ep.vehicle, v);
      if (pose == nullptr && count_uninitialised)
        ++result_->uninitialised_epochs;
      if (ep.has_truth) {
        const Eigen::Vector2d p =
            pose != nullptr ? pose->Translation() : ep.fix_utm_m;
        track->Add(p - ep.truth_utm_m);
      }
      epochs->pop_front();
    }
  }

  void OnOnline(int v, const Pose2& p) {
    trajectory_.Write(PoseRow(v, p));
    ScoreEpochs(v, &p, &online_epochs_, &fused_, true);
  }

  void OnFinal(int v, const Pose2& p) {
    final_file_.Write(PoseRow(v, p));
    ScoreEpochs(v, &p, &final_epochs_, &window_final_, false);
    PopVehicleTime(v);
  }

  // The scalars of RunDrive's result, its warnings in its order.
  Status Summarise() {
    DriveResult& r = *result_;
    std::vector<std::string> notes;
    SkippedRows skipped;
    in_->Finish(&notes, &skipped);
    PGLOC_RETURN_IF_ERROR(unprojectable_.Finish(&notes, &skipped));
    if (!first_covered_ && can_first_t_s_ && fix_min_t_s_ <= fix_max_t_s_) {
      // RunDrive's CheckCanOverlap, from the ranges seen.
      PGLOC_RETURN_IF_ERROR(CheckCanOverlap(
          in_->source() + ": CAN",
          {CanSample{*can_first_t_s_, 0.0, 0.0},
           CanSample{can_last_t_s_, 0.0, 0.0}},
          "the GNSS (" + in_->gnss_path() + ")", {fix_min_t_s_, fix_max_t_s_}));
    }
    for (const auto& n : notes) r.warnings.push_back(n);
    for (const auto& w : SkippedRowsWarnings(skipped)) r.warnings.push_back(w);
    if (defaulted_) r.warnings.push_back(DefaultedFixesWarning(o_));
    if (r.accepted == 0) r.warnings.push_back(kNoFixAcceptedWarning);
    // InitialGuess's warnings (its poses are not used by the window).
    const bool anchored = r.accepted > 0 || first_covered_;
    if (!anchored) {
      r.warnings.push_back(
          "no GNSS fix overlaps the odometry: poses are in the "
          "odometry frame, not UTM");
    } else if (o_.init_heading_from_gnss &&
               !front_.online_start().course_found()) {
      r.warnings.push_back(
          "start heading could not be taken from the GNSS "
          "course; initialised with heading 0 (east)");
    }
    const OdometryStream& odometry = front_.odometry();
    r.vehicle_nodes = odometry.nodes();
    r.graph_nodes = builder_.num_nodes();
    r.graph_edges = builder_.num_edges();
    r.standstill_edges = odometry.standstill_edges();
    r.gap_edges = odometry.gap_edges();
    r.distance_m = odometry.distance_m();
    r.mode = BackEnd::kHopping;
    r.odometry_source = o_.odometry_source;
    if (window_.started()) r.hopping = window_.stats();
    ReportHopping(window_.started() ? &r.hopping : nullptr, o_, &r);
    if (has_truth_) {
      r.has_truth = true;
      r.gnss.metrics = gnss_.Get();
      r.fused.metrics = fused_.Get();
      r.window_final.metrics = window_final_.Get();
      r.gnss.skipped_no_truth = r.fused.skipped_no_truth =
          r.window_final.skipped_no_truth = skipped_no_truth_;
      TimeRange truth_range, epoch_range;
      if (truth_.Range(&truth_range.first_s, &truth_range.last_s))
        truth_range.empty = false;
      if (first_epoch_t_s_)
        epoch_range = {false, *first_epoch_t_s_, last_epoch_t_s_};
      AddScoringWarnings(truth_range, epoch_range, r.gnss.metrics,
                         r.fused.metrics, no_odometry_, &r.warnings);
    }
    return Status::Ok();
  }

  const RunOptions& o_;
  PglocDriveStream* in_;
  UtmProjector utm_;
  UnprojectableRows unprojectable_;
  DriveResult* result_;
  FrontEnd front_;
  PoseGraphBuilder builder_;
  HoppingWindowStream window_;
  TruthStream truth_;
  StreamedFile trajectory_, final_file_, fixes_file_;
  bool has_truth_ = false;
  bool defaulted_ = false;
  std::vector<GraphInputs::Odometry> items_;
  std::vector<GraphInputs::Gnss> pending_gnss_;  // accepted, newest vehicle
  int newest_ = -1;                              // newest vehicle node
  double newest_t_s_ = 0.0;
  std::deque<double> vehicle_t_s_;  // vehicles not yet window-final
  int first_time_vehicle_ = 0;
  bool first_covered_ = false;  // some fix has odometry
  // CheckCanOverlap's ranges.
  std::optional<double> can_first_t_s_;
  double can_last_t_s_ = 0.0;
  double fix_min_t_s_ = std::numeric_limits<double>::infinity();
  double fix_max_t_s_ = -std::numeric_limits<double>::infinity();
  // Scoring.
  std::deque<Epoch> online_epochs_, final_epochs_;
  RunningMetrics gnss_, fused_, window_final_;
  int skipped_no_truth_ = 0;
  int no_odometry_ = 0;
  // Times of the first and last fix epoch with odometry (scored or not).
  std::optional<double> first_epoch_t_s_;
  double last_epoch_t_s_ = 0.0;
};

}  // namespace

namespace {
StatusOr<DriveResult> StreamHoppingRunOnce(const std::string& folder,
                                           const LoadOptions& load,
                                           const RunOptions& options,
                                           const std::string& out_dir);
}  // namespace

StatusOr<DriveResult> StreamHoppingRun(const std::string& folder,
                                       const LoadOptions& load,
                                       const RunOptions& options,
                                       const std::string& out_dir) {
  StatusOr<DriveResult> result =
      StreamHoppingRunOnce(folder, load, options, out_dir);
  if (result.ok() || load.bad_rows.skip ||
      result.status().code() != StatusCode::kDataError) {
    return result;
  }
  // Every stop ends with the flag that lets the run go on (issue 16 #10),
  // as LoadDrive's: only when the stop is a bad row that skipping mends
  // (the drive fails to load under the default policy and loads under
  // skip), not for faults of the drive as a whole (CAN that does not
  // overlap the GNSS). Only a failed run reads the drive again (in memory;
  // the failure path only).
  if (LoadDrive(folder, load).ok()) return result;
  LoadOptions skip = load;
  skip.bad_rows.skip = true;
  if (!LoadDrive(folder, skip).ok()) return result;
  return Status(
      result.status().code(),
      result.status().message() + " (use --bad_rows=skip to skip such rows)");
}

namespace {
StatusOr<DriveResult> StreamHoppingRunOnce(const std::string& folder,
                                           const LoadOptions& load,
                                           const RunOptions& options,
                                           const std::string& out_dir) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgumentError(why);
  if (options.mode != BackEnd::kHopping) {
    return InvalidArgumentError("--stream runs --mode hopping only");
  }
  if (options.odometry_source != OdometrySource::kCan) {
    return InvalidArgumentError(
        "--stream runs CAN odometry only (not svo+can)");
  }
  if (!load.can_file.empty() || !load.gnss_file.empty() ||
      !load.truth_file.empty() || !load.vo_file.empty()) {
    return InvalidArgumentError(
        "--stream reads a pgloc v1 folder's own files (no --can, --gnss, "
        "--truth or --vo)");
  }
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::path(folder) / "can.csv", ec)) {
    return InvalidArgumentError(folder +
                                ": --stream needs a pgloc v1 drive folder "
                                "(can.csv, gnss.csv)");
  }
  PglocReadOptions ro;
  ro.default_epx_m = load.default_epx_m;
  ro.bad_rows = load.bad_rows;
  PGLOC_ASSIGN_OR_RETURN(auto in, PglocDriveStream::Open(folder, ro));
  DriveResult result;
  result.name = in->name();
  // One UTM zone for the whole drive (ChooseDriveZone, as the batch run):
  // the fix vote comes from a first pass over gnss.csv, one row in memory
  // at a time; the stream then re-reads it from its start. The truth
  // fallback never applies: the reader refuses a gnss.csv without a fix.
  const bool forced = in->utm_zone().has_value();
  ZoneVote fix_vote, truth_vote;
  if (!forced) {
    PGLOC_ASSIGN_OR_RETURN(auto probe, PglocDriveStream::Open(folder, ro));
    GnssFix fix;
    Status st;
    while (probe->NextFix(&fix, &st))
      if (fix.mode >= 2) fix_vote.Add(fix.lat_deg, fix.lon_deg);
    PGLOC_RETURN_IF_ERROR(st);
  }
  PGLOC_ASSIGN_OR_RETURN(auto zone, ChooseDriveZone(in->utm_zone(), fix_vote,
                                                    truth_vote, in->source()));
  result.zone = zone;
  PGLOC_RETURN_IF_ERROR(MakeDirectories(out_dir));
  StreamRun run(options, in.get(), result.zone, forced, load.bad_rows, &result);
  run.set_has_truth(in->has_truth());
  PGLOC_RETURN_IF_ERROR(run.Run(out_dir));
  return result;
}
}  // namespace

}  // namespace pgloc
