#include "solve/hopping_window.h"

#include <glog/logging.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <unordered_map>

#include "common/angles.h"
#include "solve/gauss_newton.h"
#include "solve/marginalization.h"

namespace pgloc {

StatusOr<WindowStart> ParseWindowStart(const std::string& text) {
  if (text == "copy" || text == "copy-and-fix") return WindowStart::kCopyAndFix;
  if (text == "marginalize" || text == "marginalise")
    return WindowStart::kMarginalize;
  return InvalidArgumentError("unknown window start '" + text +
                              "' (expected copy|marginalize)");
}

std::string WindowStartName(WindowStart start) {
  return start == WindowStart::kCopyAndFix ? "copy" : "marginalize";
}

bool HoppingOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  using R = HoppingRanges;
  if (!CheckRange("window (w) window_m", window_m, R::window_m, error) ||
      !CheckRange("batch (b) batch_m", batch_m, R::batch_m, error) ||
      !CheckRange("kept length (l) kept_m", kept_m, R::kept_m, error) ||
      !CheckRange("fix_batch", fix_batch, R::fix_batch, error) ||
      !CheckRange("max_iterations_per_update", max_iterations_per_update,
                  R::max_iterations_per_update, error) ||
      !CheckRange("start_heading_sigma_rad", start_heading_sigma_rad,
                  R::start_heading_sigma_rad, error) ||
      !CheckRange("fix_gate_chi2", fix_gate_chi2, R::fix_gate_chi2, error) ||
      !CheckRange("fix_gate_floor_m", fix_gate_floor_m, R::fix_gate_floor_m,
                  error) ||
      !CheckRange("fix_gate_drift_fraction", fix_gate_drift_fraction,
                  R::fix_gate_drift_fraction, error) ||
      !CheckRange("fix_gate_max_rejections", fix_gate_max_rejections,
                  R::fix_gate_max_rejections, error) ||
      !CheckRange("fix_gate_warmup_fixes", fix_gate_warmup_fixes,
                  R::fix_gate_warmup_fixes, error) ||
      !CheckRange("lost_check_s", lost_check_s, R::lost_check_s, error) ||
      !CheckRange("lost_chi2", lost_chi2, R::lost_chi2, error)) {
    return false;
  }
  if (kept_m >= window_m)
    return fail("kept length (l) must be shorter than the window (w)");
  if (fix_batch < 0) return fail("fix_batch must be >= 0");
  if (max_window_nodes < 10) return fail("max_window_nodes must be >= 10");
  if (max_iterations_per_update < 1)
    return fail("max_iterations_per_update must be >= 1");
  return true;
}

TimingStats Summarise(std::vector<double> s) {
  TimingStats t;
  t.count = static_cast<int>(s.size());
  if (s.empty()) return t;
  std::sort(s.begin(), s.end());
  for (double v : s) t.total_s += v;
  t.mean_s = t.total_s / t.count;
  auto pct = [&](double p) {
    const size_t i = static_cast<size_t>(std::ceil(p * t.count)) - 1;
    return s[std::min(i, s.size() - 1)];
  };
  t.p50_s = pct(0.50);
  t.p99_s = pct(0.99);
  t.max_s = s.back();
  return t;
}

bool FitTrackToFixes(const std::vector<Eigen::Vector2d>& track_m,
                     const std::vector<Eigen::Vector2d>& fixes_m,
                     const std::vector<double>& weights, double min_spread_m,
                     double* rotation_rad, Eigen::Vector2d* translation_m) {
  const size_t n = track_m.size();
  if (n < 2 || fixes_m.size() != n || weights.size() != n) return false;
  double w_sum = 0.0;
  Eigen::Vector2d p_mean = Eigen::Vector2d::Zero();
  Eigen::Vector2d f_mean = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < n; ++i) {
    if (!(weights[i] > 0.0) || !std::isfinite(weights[i])) return false;
    w_sum += weights[i];
    p_mean += weights[i] * track_m[i];
    f_mean += weights[i] * fixes_m[i];
  }
  p_mean /= w_sum;
  f_mean /= w_sum;
  // About the centroids the translation drops out; the rotation maximises
  // sum w (R p')^T f' = cos(a) * dot + sin(a) * cross.
  double dot = 0.0, cross = 0.0, spread2 = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d p = track_m[i] - p_mean;
    const Eigen::Vector2d f = fixes_m[i] - f_mean;
    dot += weights[i] * p.dot(f);
    cross += weights[i] * (p.x() * f.y() - p.y() * f.x());
    spread2 += weights[i] * p.squaredNorm();
  }
  if (!(spread2 / w_sum >= min_spread_m * min_spread_m)) return false;
  const double a = std::atan2(cross, dot);
  const double c = std::cos(a), sn = std::sin(a);
  *rotation_rad = a;
  *translation_m = f_mean - Eigen::Vector2d(c * p_mean.x() - sn * p_mean.y(),
                                            sn * p_mean.x() + c * p_mean.y());
  return true;
}

namespace {

using Clock = std::chrono::steady_clock;

// lost_check_s: a restart needs the lost period's dead-reckoned track to
// extend at least this far (weighted RMS distance from its centroid, m; a
// straight track of ~35 m), so that its heading can be fitted: with n
// fixes of sigma s the fitted rotation's error is about
// s / (spread sqrt(n)), 0.1 rad for 20 fixes of 10 m. Until then the
// window stays lost and waits: a car standing has one multipath error in
// all its fixes, not lost_check_s of evidence (on ppc-nagoya, restarting
// at a standstill put the window on a 12 m fix: Max 12.50 -> 15.32 m).
constexpr double kLostFitMinSpreadM = 10.0;
// ... and at most this much of it, s: the raw dead reckoning drifts
// (frontend/front_end.h's kCourseWindowS, the GNSS course's span).
constexpr double kLostFitSpanS = 120.0;
double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

struct HoppingWindowStream::Impl {
  // A node of the global graph still held, with what the window knows of
  // it between windows.
  struct NodeRecord {
    Node node;
    Pose2 estimate;
    bool has_estimate = false;
    double bias_estimate = 0.0;  // kBias, rad/s
    std::optional<Edge> prior;   // kBias: its prior edge
  };
  struct VehicleRecord {
    int node_id = -1;
    std::vector<Edge> arrivals;  // edges that complete at this vehicle
    std::vector<int> owned;      // node ids dropped with it
  };

  Impl(const HoppingOptions& o, const SolverOptions& s, PoseCallback online,
       PoseCallback final)
      : o_(o),
        solver_(s),
        online_(std::move(online)),
        final_(std::move(final)),
        out_(&stats_) {
    solver_.max_iterations = o.max_iterations_per_update;  // paper: 1
    solver_.evaluate_final_cost = o.max_iterations_per_update > 1;
    // Iterating online stops at millimetre steps: finer is invisible in a
    // car and costs update latency.
    if (o.max_iterations_per_update > 1)
      solver_.step_tolerance = std::max(solver_.step_tolerance, 1e-3);
  }

  NodeRecord& Rec(int id) {
    auto it = nodes_.find(id);
    CHECK(it != nodes_.end())
        << "hopping window: node " << id << " was dropped or never added";
    return it->second;
  }
  VehicleRecord& Vehicle(int v) {
    CHECK(v >= first_vehicle_ &&
          v < first_vehicle_ + static_cast<int>(vehicles_.size()))
        << "hopping window: vehicle " << v << " not held";
    return vehicles_[static_cast<size_t>(v - first_vehicle_)];
  }
  int VehicleNode(int v) { return Vehicle(v).node_id; }
  double Distance(int v) { return Rec(VehicleNode(v)).node.distance_m; }

  void AddNode(int id, const Node& node) {
    nodes_[id].node = node;
    if (node.kind == NodeKind::kVehicle) {
      CHECK_EQ(node.vehicle,
               first_vehicle_ + static_cast<int>(vehicles_.size()))
          << "hopping window: vehicle nodes must come in order";
      VehicleRecord v;
      v.node_id = id;
      v.owned.push_back(id);
      vehicles_.push_back(std::move(v));
    } else if (node.kind == NodeKind::kGnss && node.vehicle >= 0) {
      Vehicle(node.vehicle).owned.push_back(id);
    }
  }

  void AddEdge(const Edge& e) {
    // Each edge arrives with the latest vehicle node it needs; a bias
    // state's prior arrives with the state itself (see Local).
    if (e.kind == EdgeKind::kBiasPrior) {
      NodeRecord& b = Rec(e.to);
      b.prior = e;
      return;
    }
    const auto from = nodes_.find(e.from), to = nodes_.find(e.to);
    // An end that was dropped left for good: the edge can never enter a
    // window (RunHoppingWindow would skip it as unavailable).
    if (from == nodes_.end() || to == nodes_.end()) return;
    const int v = std::max(from->second.node.vehicle, to->second.node.vehicle);
    if (v < 0) return;
    VehicleRecord& rec = Vehicle(v);
    rec.arrivals.push_back(e);
    // No edge completing after the new state's first vehicle refers to the
    // state before it.
    if (e.kind == EdgeKind::kBiasWalk) rec.owned.push_back(e.from);
  }

  // Vehicles leave in order: the oldest held one.
  void DropVehicle(int v) {
    CHECK_EQ(v, first_vehicle_) << "hopping window: vehicles leave in order";
    for (int id : vehicles_.front().owned) nodes_.erase(id);
    vehicles_.pop_front();
    ++first_vehicle_;
  }

  void AddReferenceFix(const ReferenceFix& f) {
    // A vehicle already handed over (or before the first held) is past; a
    // fix without a positive sigma gives no ellipse.
    if (f.vehicle <= handed_ || f.vehicle < first_vehicle_) return;
    if (!(f.sigma_m.x() > 0.0) || !(f.sigma_m.y() > 0.0)) return;
    reference_fixes_[f.vehicle] = f;
  }

  void Skip(int v) {
    handed_ = v;
    reference_fixes_.erase(v);
    DropVehicle(v);
  }

  void Start(int v, const Pose2& pose) {
    const auto t0 = Clock::now();
    started_ = true;
    handed_ = v;
    reference_fixes_.erase(v);  // the start is at a fix
    dead_reckoned_ = Pose2();
    Rec(VehicleNode(v)).estimate = pose;
    NewWindow({v}, o_.fix_start_node);
    if (o_.fix_start_node && !o_.fix_start_position) HoldStartHeading(v, pose);
    window_start_distance_ = Distance(v);
    last_fix_distance_ = window_start_distance_;
    gate_warmup_left_ = o_.fix_gate_warmup_fixes;
    out_->window_info.back().start_distance_m = window_start_distance_;
    Record(v);
    out_->recreation_s.push_back(Since(t0));
  }

  void Arrive(int v) {
    handed_ = v;
    AdvanceDeadReckoning(v);
    const double d = Distance(v);
    if (d - window_start_distance_ > o_.window_m ||
        static_cast<int>(window_vehicles_.size()) >= o_.max_window_nodes) {
      // Window manager: a new window from the kept nodes (Algorithm 2,
      // lines 15-17); the arriving node is the first new measurement.
      const auto t0 = Clock::now();
      std::vector<int> kept(kept_.begin(), kept_.end());
      Retire(/*finish=*/false);
      if (o_.window_start == WindowStart::kMarginalize) {
        const PoseGraph old = std::move(win_);
        const std::vector<int> old_global(
            global_of_.begin(), global_of_.begin() + old.nodes.size());
        std::vector<MarginalPrior> old_priors = std::move(priors_);
        priors_.clear();
        NewWindow(kept, /*fix_first=*/false);
        if (!CarryPrior(old, old_global, old_priors)) {
          ++out_->marginalization_failures;
          priors_.clear();
          win_.nodes[local_[VehicleNode(kept.front())]].fixed = true;
        }
      } else {
        NewWindow(kept, /*fix_first=*/true);
      }
      window_start_distance_ = Distance(kept.back());
      out_->window_info.back().start_distance_m = window_start_distance_;
      next_batch_ = 1;
      out_->recreation_s.push_back(Since(t0));
    }
    const int gnss_before = gnss_edges_;
    AddVehicle(v, /*seeded=*/false);
    kept_.push_back(v);
    while (kept_.size() > 1 &&
           (d - Distance(kept_.front()) > o_.kept_m ||
            static_cast<int>(kept_.size()) > o_.max_window_nodes / 3)) {
      kept_.pop_front();
    }
    // Batch manager: one Gauss-Newton iteration every batch_m (lines 11-13).
    bool update = false;
    if (d - window_start_distance_ >= next_batch_ * o_.batch_m) {
      update = true;
      while (d - window_start_distance_ >= next_batch_ * o_.batch_m)
        ++next_batch_;
    }
    if (o_.fix_batch > 0 && gnss_edges_ > gnss_before &&
        ++fixes_since_update_ >= o_.fix_batch) {
      update = true;
    }
    if (update) {
      fixes_since_update_ = 0;
      Iterate();
    }
    CheckLost(v);
    Record(v);
  }

  // The raw dead-reckoned pose (odometry only, no bias correction: the
  // bias estimates may be what went wrong) carried to vehicle v, in a frame
  // of its own that starts at the start node; lost_check_s fits it to the
  // fixes.
  void AdvanceDeadReckoning(int v) {
    if (v - 1 < first_vehicle_) return;
    const int from = VehicleNode(v - 1), to = VehicleNode(v);
    for (const Edge& e : Vehicle(v).arrivals) {
      if (e.kind == EdgeKind::kOdometry && e.from == from && e.to == to) {
        dead_reckoned_ = dead_reckoned_ * e.from_T_to;
        return;
      }
    }
  }

  void ClearLost() {
    lost_since_s_ = -1.0;
    lost_t_s_.clear();
    lost_track_.clear();
    lost_fixes_.clear();
    lost_weights_.clear();
  }

  // lost_check_s: vehicle v's reference fix against the window's newest
  // pose (v's, after its update); a restart once every fix for
  // lost_check_s lay outside its lost_chi2 ellipse.
  void CheckLost(int v) {
    const auto it = reference_fixes_.find(v);
    if (it == reference_fixes_.end()) return;
    const ReferenceFix f = it->second;
    reference_fixes_.erase(it);
    if (o_.lost_check_s <= 0.0) return;
    const Pose2& p = win_.nodes[local_[VehicleNode(v)]].world_T_node;
    const Eigen::Vector2d q =
        (Eigen::Vector2d(p.x_m, p.y_m) - f.utm_m).cwiseQuotient(f.sigma_m);
    const double t = Rec(VehicleNode(v)).node.t_s;
    VLOG(2) << "hopping t " << t << " fix q " << q.squaredNorm() << " sigma "
            << f.sigma_m.transpose();
    if (q.squaredNorm() <= o_.lost_chi2) {
      ClearLost();
      return;
    }
    if (lost_since_s_ < 0.0) lost_since_s_ = t;
    lost_t_s_.push_back(t);
    lost_track_.push_back(dead_reckoned_.Translation());
    lost_fixes_.push_back(f.utm_m);
    lost_weights_.push_back(2.0 / f.sigma_m.squaredNorm());
    // The fit uses the newest kLostFitSpanS of the lost period (a car that
    // stands lost for long holds no more).
    size_t old = 0;
    while (old < lost_t_s_.size() && t - lost_t_s_[old] > kLostFitSpanS) ++old;
    if (old > 0) {
      lost_t_s_.erase(lost_t_s_.begin(), lost_t_s_.begin() + old);
      lost_track_.erase(lost_track_.begin(), lost_track_.begin() + old);
      lost_fixes_.erase(lost_fixes_.begin(), lost_fixes_.begin() + old);
      lost_weights_.erase(lost_weights_.begin(), lost_weights_.begin() + old);
    }
    if (t - lost_since_s_ < o_.lost_check_s) return;
    double rotation = 0.0;
    Eigen::Vector2d translation;
    if (!FitTrackToFixes(lost_track_, lost_fixes_, lost_weights_,
                         kLostFitMinSpreadM, &rotation, &translation)) {
      return;  // still lost; the track is too short to give a heading
    }
    Restart(v, f, WrapAngle(dead_reckoned_.yaw_rad + rotation), p.yaw_rad, t);
  }

  // Starts the window afresh at vehicle v, at its fix, with heading `yaw`
  // (fitted to the lost period): every vehicle before it leaves (its
  // window-final pose reported), v is the new start node, held as at the
  // start.
  void Restart(int v, const ReferenceFix& f, double yaw, double window_yaw_rad,
               double t_s) {
    const auto t0 = Clock::now();
    VLOG(1) << "hopping t " << t_s << ": lost " << (t_s - lost_since_s_)
            << " s (" << lost_track_.size() << " fixes), restart at the fix,"
            << " heading " << window_yaw_rad << " -> " << yaw << " rad";
    ++out_->restarts;
    ClearLost();
    kept_.clear();
    kept_.push_back(v);
    Retire(/*finish=*/false);
    // What carried the lock-in goes: the bias states back at their prior's
    // mean (0), the G2 GNSS nodes at their vehicle's new estimate.
    last_bias_ = 0.0;
    for (auto& [id, r] : nodes_) {
      if (r.node.kind == NodeKind::kBias ||
          (r.node.kind == NodeKind::kGnss && !r.node.fixed)) {
        r.has_estimate = false;
        r.bias_estimate = 0.0;
      }
    }
    const Pose2 start(f.utm_m.x(), f.utm_m.y(), yaw);
    Rec(VehicleNode(v)).estimate = start;
    priors_.clear();
    NewWindow({v}, o_.fix_start_node);
    if (o_.fix_start_node && !o_.fix_start_position) HoldStartHeading(v, start);
    window_start_distance_ = Distance(v);
    last_fix_distance_ = window_start_distance_;
    gate_warmup_left_ = o_.fix_gate_warmup_fixes;
    gated_in_a_row_ = 0;
    next_batch_ = 1;
    fixes_since_update_ = 0;
    out_->window_info.back().start_distance_m = window_start_distance_;
    out_->recreation_s.push_back(Since(t0));
  }

  void Finish() {
    if (started_) Retire(/*finish=*/true);
  }

  // Builds a window holding `vehicles` (their current estimates), the first
  // one fixed if `fix_first`, with every edge among them.
  void NewWindow(const std::vector<int>& vehicles, bool fix_first) {
    win_ = PoseGraph();
    gn_.reset();
    local_.clear();
    window_vehicles_.clear();
    for (size_t k = 0; k < vehicles.size(); ++k) {
      AddVehicle(vehicles[k], /*seeded=*/true);
      // The first node of every window is fixed (section 6.1); for the very
      // first window that is a raw fix and a heading from 20 m of noisy
      // fixes, so optionally it stays free (its GNSS edge anchors it).
      // kMarginalize leaves later windows free: a prior anchors them.
      if (k == 0 && fix_first) {
        win_.nodes[local_[VehicleNode(vehicles[k])]].fixed = true;
      }
    }
    ++out_->windows;
    WindowInfo info;
    info.first_vehicle = vehicles.front();
    info.seeded_vehicles = static_cast<int>(vehicles.size());
    out_->window_info.push_back(info);
  }

  int Local(int global_id) {
    auto it = local_.find(global_id);
    if (it != local_.end()) return it->second;
    const NodeRecord& r = Rec(global_id);
    Node n = r.node;
    if (n.kind == NodeKind::kGnss && !n.fixed) {
      // G2: an optimised GNSS node keeps its estimate from the previous
      // window, or starts at its vehicle node's estimate.
      n.world_T_node =
          r.has_estimate ? r.estimate : Rec(VehicleNode(n.vehicle)).estimate;
    } else if (n.kind == NodeKind::kVehicle) {
      n.world_T_node = r.estimate;
      n.fixed = false;
    } else if (n.kind == NodeKind::kBias) {
      n.value = r.has_estimate ? r.bias_estimate : last_bias_;
    }
    const std::optional<Edge> prior_edge = r.prior;
    const int id = win_.AddNode(n);
    local_[global_id] = id;
    global_of_.resize(std::max<size_t>(global_of_.size(), id + 1));
    global_of_[id] = global_id;
    if (n.kind == NodeKind::kBias && prior_edge) {
      Edge prior = *prior_edge;
      prior.from = Local(prior.from);  // the origin
      prior.to = id;
      win_.AddEdge(prior);
    }
    return id;
  }

  // fix_start_position = false: the start node stays free, and a prior
  // edge from the origin holds its heading at the start pose's
  // (start_heading_sigma_rad); its position is left to its fixes (the x, y
  // information of the prior is negligible, 1e-12 / m^2, so that the edge's
  // information matrix stays positive definite).
  void HoldStartHeading(int v, const Pose2& pose) {
    int origin = -1;
    for (const auto& [id, r] : nodes_)
      if (r.node.kind == NodeKind::kOrigin) origin = id;
    CHECK_GE(origin, 0) << "hopping window: no origin node before the start";
    win_.nodes[local_[VehicleNode(v)]].fixed = false;
    Edge prior;
    prior.kind = EdgeKind::kGnss;
    prior.from = Local(origin);
    prior.to = local_[VehicleNode(v)];
    prior.from_T_to = pose;
    const double sy = o_.start_heading_sigma_rad;
    prior.information =
        Eigen::Vector3d(1e-12, 1e-12, 1.0 / (sy * sy)).asDiagonal();
    win_.AddEdge(prior);
  }

  // The fix that an arrival edge brings (G1/G2: a GNSS edge from the
  // origin; G3: an identity edge from a fixed GNSS node), in world
  // coordinates, with its covariance; false for any other edge.
  bool FixOf(const Edge& e, Eigen::Vector2d* fix, Eigen::Matrix2d* cov) {
    const bool gnss = e.kind == EdgeKind::kGnss;
    const bool g3 = e.kind == EdgeKind::kIdentity && nodes_.count(e.from) &&
                    Rec(e.from).node.kind == NodeKind::kGnss &&
                    Rec(e.from).node.fixed;
    if (!gnss && !g3) return false;
    const Pose2 from = Rec(e.from).node.world_T_node;
    const Pose2 at = gnss ? from * e.from_T_to : from;
    *fix = Eigen::Vector2d(at.x_m, at.y_m);
    const Eigen::Matrix2d info = e.information.topLeftCorner<2, 2>();
    if (!(info.determinant() > 0)) return false;
    const double c = std::cos(from.yaw_rad), s = std::sin(from.yaw_rad);
    Eigen::Matrix2d R;
    R << c, -s, s, c;
    *cov = R * info.inverse() * R.transpose();
    return true;
  }

  // fix_gate_chi2: drops the fixes arriving with vehicle v (just predicted)
  // that disagree with the prediction, with every edge of a dropped G2
  // GNSS node (its identity edge), from the vehicle's arrivals for good.
  void GateFixes(int v) {
    VehicleRecord& rec = Vehicle(v);
    const Pose2& pred = Rec(rec.node_id).estimate;
    const double travel = Distance(v) - last_fix_distance_;
    const double sigma = o_.fix_gate_floor_m +
                         o_.fix_gate_drift_fraction * std::max(0.0, travel);
    std::vector<int> dropped_nodes;
    std::vector<bool> drop(rec.arrivals.size(), false);
    for (size_t k = 0; k < rec.arrivals.size(); ++k) {
      Eigen::Vector2d fix;
      Eigen::Matrix2d cov;
      if (!FixOf(rec.arrivals[k], &fix, &cov)) continue;
      const Eigen::Vector2d r = fix - Eigen::Vector2d(pred.x_m, pred.y_m);
      const Eigen::Matrix2d C =
          cov + sigma * sigma * Eigen::Matrix2d::Identity();
      const double d2 = r.dot(C.ldlt().solve(r));
      // fix_gate_warmup_fixes: the first fixes after the start enter
      // ungated (the start heading comes from 20 m of fixes).
      const bool warming = gate_warmup_left_ > 0;
      if (warming) --gate_warmup_left_;
      if (warming || d2 <= o_.fix_gate_chi2 ||
          gated_in_a_row_ >= o_.fix_gate_max_rejections) {
        if (!warming && d2 > o_.fix_gate_chi2) ++out_->fixes_forced;
        gated_in_a_row_ = 0;
        last_fix_distance_ = Distance(v);
        continue;
      }
      ++gated_in_a_row_;
      ++out_->fixes_gated;
      drop[k] = true;
      const Edge& e = rec.arrivals[k];
      if (e.kind == EdgeKind::kGnss && nodes_.count(e.to) &&
          Rec(e.to).node.kind == NodeKind::kGnss) {
        dropped_nodes.push_back(e.to);  // G2: its identity edge goes too
      }
    }
    std::vector<Edge> kept;
    for (size_t k = 0; k < rec.arrivals.size(); ++k) {
      const Edge& e = rec.arrivals[k];
      bool gone = drop[k];
      for (int id : dropped_nodes) gone = gone || e.from == id || e.to == id;
      if (!gone) kept.push_back(e);
    }
    rec.arrivals = std::move(kept);
  }

  void AddVehicle(int v, bool seeded) {
    const int gid = VehicleNode(v);
    const std::vector<Edge>& arrivals = Vehicle(v).arrivals;
    bool predicted = false;
    if (!seeded) {
      // Initial value: previous node's current estimate plus odometry.
      for (const Edge& edge : arrivals) {
        if (edge.kind == EdgeKind::kOdometry && edge.to == gid &&
            local_.count(edge.from)) {
          Pose2 z = edge.from_T_to;
          if (edge.bias >= 0) {
            // Predict with the current bias estimate.
            const double b = local_.count(edge.bias)
                                 ? win_.nodes[local_[edge.bias]].value
                                 : last_bias_;
            double c[3];
            CorrectForYawRateBias(edge.from_T_to, edge.duration_s, b, c);
            z = Pose2(c[0], c[1], c[2]);
          }
          Rec(gid).estimate = win_.nodes[local_[edge.from]].world_T_node * z;
          predicted = true;
          break;
        }
      }
      if (predicted && o_.fix_gate_chi2 > 0) GateFixes(v);
    }
    Local(gid);
    window_vehicles_.push_back(v);
    for (const Edge& edge : arrivals) {
      // Both ends must be in this window (or be fixed anchors: the origin,
      // G3's GNSS nodes, or a G2 GNSS node of this vehicle). A node no
      // longer held is a vehicle that left for good.
      auto available = [&](int id) {
        if (local_.count(id)) return true;
        const auto r = nodes_.find(id);
        if (r == nodes_.end()) return false;
        const NodeKind k = r->second.node.kind;
        return k == NodeKind::kOrigin || k == NodeKind::kGnss ||
               k == NodeKind::kBias;
      };
      if (!available(edge.from) || !available(edge.to)) continue;
      if (edge.kind == EdgeKind::kGnss ||
          (edge.kind == EdgeKind::kIdentity && Rec(edge.from).node.fixed)) {
        ++gnss_edges_;  // a GNSS measurement entered the window
      }
      Edge copy = edge;
      copy.from = Local(edge.from);
      copy.to = Local(edge.to);
      if (edge.bias >= 0) copy.bias = Local(edge.bias);
      win_.AddEdge(copy);
    }
  }

  // kMarginalize: eliminates the nodes of the retired window `old` that
  // the new one does not hold, with the factors (edges, priors) touching
  // them, into a prior on the new window's nodes they touched.
  bool CarryPrior(const PoseGraph& old, const std::vector<int>& old_global,
                  const std::vector<MarginalPrior>& old_priors) {
    std::vector<int> drop;
    for (size_t id = 0; id < old.nodes.size(); ++id) {
      if (!old.nodes[id].fixed && !local_.count(old_global[id]))
        drop.push_back(static_cast<int>(id));
    }
    auto m = MarginalizeNodes(old, old_priors, drop, MarginalizationOptions());
    if (!m.ok()) return false;
    auto to_new = [&](MarginalPrior p) {
      for (int& id : p.nodes) {
        const auto it = local_.find(old_global[id]);
        CHECK(it != local_.end()) << "prior node left the window";
        id = it->second;
      }
      return p;
    };
    for (int i : m->kept_priors) priors_.push_back(to_new(old_priors[i]));
    if (m->prior.sqrt_information.rows() > 0)
      priors_.push_back(to_new(m->prior));
    int dimension = 0;
    for (const MarginalPrior& p : priors_) dimension += p.dimension();
    out_->window_info.back().prior_dimension = dimension;
    return true;
  }

  void Iterate() {
    const auto t0 = Clock::now();
    SolverReport r;
    if (solver_.method == SolverMethod::kGaussNewton) {
      // One problem per window, extended as nodes arrive: no per-update
      // rebuild, and CHOLMOD re-analyses only when the pattern grew.
      if (gn_ == nullptr) {
        gn_ = std::make_unique<GaussNewtonSolver>(
            SolverOptions::Ordering::kTime,
            /*fuse_forward_substitution=*/false);
        gn_->Extend(win_);
        for (const MarginalPrior& p : priors_) gn_->AddPrior(p);
      }
      r = gn_->Solve(solver_, &win_);
    } else {
      r = SolvePoseGraph(solver_, priors_, &win_);
    }
    out_->iteration_s.push_back(Since(t0));  // one update (>= 1 iteration)
    out_->iterations += std::max(1, r.iterations);
    out_->window_info.back().iterations += std::max(1, r.iterations);
    ++out_->updates;
    if (!r.usable) ++out_->unusable_iterations;
  }

  void Record(int v) {
    online_pending_.emplace_back(
        v, win_.nodes[local_[VehicleNode(v)]].world_T_node);
  }

  // Copies the window's estimates out (they seed the next window and are
  // each node's window-final pose). The vehicles before the kept ones (all,
  // at the finish) will not be in another window: their window-final
  // poses are reported and they are dropped.
  void Retire(bool finish) {
    const int kept_front = finish || kept_.empty()
                               ? std::numeric_limits<int>::max()
                               : kept_.front();
    for (size_t id = 0; id < win_.nodes.size(); ++id) {
      NodeRecord& r = Rec(global_of_[id]);
      r.estimate = win_.nodes[id].world_T_node;
      r.has_estimate = true;
      if (win_.nodes[id].kind == NodeKind::kBias) {
        r.bias_estimate = win_.nodes[id].value;
        last_bias_ = win_.nodes[id].value;
      }
      if (win_.nodes[id].kind == NodeKind::kVehicle &&
          win_.nodes[id].vehicle < kept_front) {
        finals_.emplace_back(win_.nodes[id].vehicle,
                             win_.nodes[id].world_T_node);
      }
    }
    for (int v : window_vehicles_)
      if (v < kept_front) DropVehicle(v);
  }

  const HoppingOptions o_;
  SolverOptions solver_;
  PoseCallback online_, final_;
  // Poses of the last call, reported after its timing (the caller's work,
  // e.g. writing them out, is not the window's).
  std::vector<std::pair<int, Pose2>> finals_, online_pending_;

  void Report() {
    if (final_)
      for (const auto& [v, p] : finals_) final_(v, p);
    finals_.clear();
    if (online_)
      for (const auto& [v, p] : online_pending_) online_(v, p);
    online_pending_.clear();
  }
  HoppingResult stats_;
  HoppingResult* out_;
  bool started_ = false;
  std::unordered_map<int, NodeRecord> nodes_;  // by global (stable) id
  std::deque<VehicleRecord> vehicles_;
  int first_vehicle_ = 0;   // vehicle index of vehicles_.front()
  double last_bias_ = 0.0;  // newest retired bias estimate
  PoseGraph win_;
  // Gauss-Newton on win_, created at the window's first update.
  std::unique_ptr<GaussNewtonSolver> gn_;
  std::vector<MarginalPrior> priors_;   // kMarginalize: on win_'s node ids
  std::unordered_map<int, int> local_;  // global id -> window id
  std::vector<int> global_of_;          // window id -> global id
  std::vector<int> window_vehicles_;
  std::deque<int> kept_;  // s: vehicles of the last kept_m
  double window_start_distance_ = 0.0;
  int next_batch_ = 1;
  int gnss_edges_ = 0;
  int fixes_since_update_ = 0;
  // fix_gate_chi2: travel at the last fix that entered, and how many in a
  // row were dropped since.
  double last_fix_distance_ = 0.0;
  int gated_in_a_row_ = 0;
  int gate_warmup_left_ = 0;  // fixes still to enter ungated
  // lost_check_s: the reference fixes of vehicles not yet handed over, the
  // last vehicle handed over, the raw dead reckoning at it, and, since the
  // first of the fixes that have all disagreed (-1: the last agreed), the
  // times, dead-reckoned positions, fixes and weights (1 / sigma^2) of the
  // fixes (the newest kLostFitSpanS).
  std::unordered_map<int, ReferenceFix> reference_fixes_;
  int handed_ = -1;
  Pose2 dead_reckoned_;
  double lost_since_s_ = -1.0;
  std::vector<double> lost_t_s_;
  std::vector<Eigen::Vector2d> lost_track_, lost_fixes_;
  std::vector<double> lost_weights_;
};

HoppingWindowStream::HoppingWindowStream(const HoppingOptions& options,
                                         const SolverOptions& solver,
                                         PoseCallback online,
                                         PoseCallback window_final)
    : impl_(std::make_unique<Impl>(options, solver, std::move(online),
                                   std::move(window_final))) {}
HoppingWindowStream::~HoppingWindowStream() = default;

void HoppingWindowStream::AddNode(int id, const Node& node) {
  impl_->AddNode(id, node);
}
void HoppingWindowStream::AddEdge(const Edge& edge) { impl_->AddEdge(edge); }
void HoppingWindowStream::AddReferenceFix(const ReferenceFix& fix) {
  impl_->AddReferenceFix(fix);
}
void HoppingWindowStream::Skip(int vehicle) { impl_->Skip(vehicle); }
void HoppingWindowStream::Start(int vehicle, const Pose2& pose) {
  const auto t0 = Clock::now();
  impl_->Start(vehicle, pose);
  impl_->stats_.total_s += Since(t0);
  impl_->Report();
}
void HoppingWindowStream::Arrive(int vehicle) {
  const auto t0 = Clock::now();
  impl_->Arrive(vehicle);
  impl_->stats_.total_s += Since(t0);
  impl_->Report();
}
void HoppingWindowStream::Finish() {
  const auto t0 = Clock::now();
  impl_->Finish();
  impl_->stats_.total_s += Since(t0);
  impl_->Report();
}
bool HoppingWindowStream::started() const { return impl_->started_; }
const HoppingResult& HoppingWindowStream::stats() const {
  return impl_->stats_;
}
int HoppingWindowStream::held_nodes() const {
  return static_cast<int>(impl_->nodes_.size());
}
int HoppingWindowStream::held_vehicles() const {
  return static_cast<int>(impl_->vehicles_.size());
}

HoppingResult RunHoppingWindow(const PoseGraph& graph, int start_vehicle,
                               const Pose2& start_pose,
                               const HoppingOptions& options,
                               const SolverOptions& solver,
                               const std::vector<ReferenceFix>& fixes) {
  HoppingResult out;
  const auto t0 = Clock::now();
  const int nv = static_cast<int>(graph.vehicle_nodes.size());
  out.online.assign(nv, Pose2());
  out.window_final.assign(nv, Pose2());
  out.in_graph.assign(nv, false);
  if (start_vehicle < 0 || start_vehicle >= nv) return out;
  HoppingWindowStream h(
      options, solver,
      [&out](int v, const Pose2& p) {
        out.online[v] = p;
        out.in_graph[v] = true;
      },
      [&out](int v, const Pose2& p) { out.window_final[v] = p; });
  // Fed as the streamed front end feeds it, so the window holds a window's
  // worth, not a second copy of the graph: each vehicle's nodes and the
  // edges completing at it (in graph order, as arrivals), then the vehicle
  // before it handed over.
  std::vector<std::vector<int>> arrivals(nv);
  std::vector<std::vector<int>> owned_nodes(nv);  // GNSS nodes by vehicle
  std::vector<int> prior_of(graph.nodes.size(), -1);
  for (size_t e = 0; e < graph.edges.size(); ++e) {
    const Edge& edge = graph.edges[e];
    if (edge.kind == EdgeKind::kBiasPrior) {
      prior_of[edge.to] = static_cast<int>(e);
      continue;
    }
    const int v =
        std::max(graph.nodes[edge.from].vehicle, graph.nodes[edge.to].vehicle);
    if (v >= 0) arrivals[v].push_back(static_cast<int>(e));
  }
  for (size_t id = 0; id < graph.nodes.size(); ++id) {
    const Node& n = graph.nodes[id];
    if (n.kind == NodeKind::kGnss && n.vehicle >= 0)
      owned_nodes[n.vehicle].push_back(static_cast<int>(id));
  }
  std::vector<std::vector<int>> fixes_of(nv);  // in the given order
  for (size_t i = 0; i < fixes.size(); ++i)
    if (fixes[i].vehicle >= 0 && fixes[i].vehicle < nv)
      fixes_of[fixes[i].vehicle].push_back(static_cast<int>(i));
  std::vector<bool> added(graph.nodes.size(), false);
  auto add_node = [&](int id) {
    if (id < 0 || added[id]) return;
    added[id] = true;
    h.AddNode(id, graph.nodes[id]);
    if (prior_of[id] >= 0) h.AddEdge(graph.edges[prior_of[id]]);
  };
  auto hand_over = [&](int v) {
    if (v < start_vehicle) {
      h.Skip(v);
    } else if (v == start_vehicle) {
      h.Start(v, start_pose);
    } else {
      h.Arrive(v);
    }
  };
  for (size_t id = 0; id < graph.nodes.size(); ++id)
    if (graph.nodes[id].kind == NodeKind::kOrigin)
      add_node(static_cast<int>(id));
  for (int v = 0; v < nv; ++v) {
    add_node(graph.vehicle_nodes[v]);
    for (int id : owned_nodes[v]) add_node(id);
    for (int i : fixes_of[v]) h.AddReferenceFix(fixes[i]);
    for (int e : arrivals[v]) {
      const Edge& edge = graph.edges[e];
      add_node(edge.from);
      add_node(edge.to);
      add_node(edge.bias);
      h.AddEdge(edge);
    }
    if (v > 0) hand_over(v - 1);
  }
  hand_over(nv - 1);
  h.Finish();
  std::vector<Pose2> online = std::move(out.online);
  std::vector<Pose2> window_final = std::move(out.window_final);
  std::vector<bool> in_graph = std::move(out.in_graph);
  out = h.stats();
  out.online = std::move(online);
  out.window_final = std::move(window_final);
  out.in_graph = std::move(in_graph);
  out.total_s = Since(t0);
  return out;
}

}  // namespace pgloc
