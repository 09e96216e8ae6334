#include "solve/hopping_window.h"

#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <memory>
#include <unordered_map>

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
  if (!(window_m > 0)) return fail("window (w) must be > 0 m");
  if (!(batch_m > 0)) return fail("batch (b) must be > 0 m");
  if (!(kept_m >= 0)) return fail("kept length (l) must be >= 0 m");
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

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

class HoppingWindow {
 public:
  HoppingWindow(const PoseGraph& g, const HoppingOptions& o,
                const SolverOptions& s, HoppingResult* out)
      : g_(g), o_(o), solver_(s), out_(out) {
    solver_.max_iterations = o.max_iterations_per_update;  // paper: 1
    solver_.evaluate_final_cost = o.max_iterations_per_update > 1;
    // Iterating online stops at millimetre steps: finer is invisible in a
    // car and costs update latency.
    if (o.max_iterations_per_update > 1)
      solver_.step_tolerance = std::max(solver_.step_tolerance, 1e-3);
    const int nv = static_cast<int>(g.vehicle_nodes.size());
    arrivals_.resize(nv);
    // Each edge arrives with the latest vehicle node it needs; a bias
    // state's prior arrives with the state itself (see Local).
    prior_of_.assign(g.nodes.size(), -1);
    for (size_t e = 0; e < g.edges.size(); ++e) {
      if (g.edges[e].kind == EdgeKind::kBiasPrior) {
        prior_of_[g.edges[e].to] = static_cast<int>(e);
        continue;
      }
      const int a = g.nodes[g.edges[e].from].vehicle;
      const int b = g.nodes[g.edges[e].to].vehicle;
      const int v = std::max(a, b);
      if (v >= 0) arrivals_[v].push_back(static_cast<int>(e));
    }
    estimate_.assign(g.nodes.size(), Pose2());
    has_estimate_.assign(g.nodes.size(), false);
    bias_estimate_.assign(g.nodes.size(), 0.0);
    out_->online.assign(nv, Pose2());
    out_->window_final.assign(nv, Pose2());
    out_->in_graph.assign(nv, false);
  }

  void Start(int v, const Pose2& pose) {
    const auto t0 = Clock::now();
    estimate_[g_.vehicle_nodes[v]] = pose;
    NewWindow({v}, o_.fix_start_node);
    window_start_distance_ = g_.nodes[g_.vehicle_nodes[v]].distance_m;
    out_->window_info.back().start_distance_m = window_start_distance_;
    Record(v);
    out_->recreation_s.push_back(Since(t0));
  }

  void Arrive(int v) {
    const double d = g_.nodes[g_.vehicle_nodes[v]].distance_m;
    if (d - window_start_distance_ > o_.window_m ||
        static_cast<int>(window_vehicles_.size()) >= o_.max_window_nodes) {
      // Window manager: a new window from the kept nodes (Algorithm 2,
      // lines 15-17); the arriving node is the first new measurement.
      const auto t0 = Clock::now();
      Retire();
      std::vector<int> kept(kept_.begin(), kept_.end());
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
          win_.nodes[local_[g_.vehicle_nodes[kept.front()]]].fixed = true;
        }
      } else {
        NewWindow(kept, /*fix_first=*/true);
      }
      window_start_distance_ =
          g_.nodes[g_.vehicle_nodes[kept.back()]].distance_m;
      out_->window_info.back().start_distance_m = window_start_distance_;
      next_batch_ = 1;
      out_->recreation_s.push_back(Since(t0));
    }
    const int gnss_before = gnss_edges_;
    AddVehicle(v, /*seeded=*/false);
    kept_.push_back(v);
    while (
        kept_.size() > 1 &&
        (d - g_.nodes[g_.vehicle_nodes[kept_.front()]].distance_m > o_.kept_m ||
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
    Record(v);
  }

  void Finish() { Retire(); }

 private:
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
        win_.nodes[local_[g_.vehicle_nodes[vehicles[k]]]].fixed = true;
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
    Node n = g_.nodes[global_id];
    if (n.kind == NodeKind::kGnss && !n.fixed) {
      // G2: an optimised GNSS node keeps its estimate from the previous
      // window, or starts at its vehicle node's estimate.
      n.world_T_node = has_estimate_[global_id]
                           ? estimate_[global_id]
                           : estimate_[g_.vehicle_nodes[n.vehicle]];
    } else if (n.kind == NodeKind::kVehicle) {
      n.world_T_node = estimate_[global_id];
      n.fixed = false;
    } else if (n.kind == NodeKind::kBias) {
      n.value =
          has_estimate_[global_id] ? bias_estimate_[global_id] : last_bias_;
    }
    const int id = win_.AddNode(n);
    local_[global_id] = id;
    global_of_.resize(std::max<size_t>(global_of_.size(), id + 1));
    global_of_[id] = global_id;
    if (n.kind == NodeKind::kBias && prior_of_[global_id] >= 0) {
      Edge prior = g_.edges[prior_of_[global_id]];
      prior.from = Local(prior.from);  // the origin
      prior.to = id;
      win_.AddEdge(prior);
    }
    return id;
  }

  void AddVehicle(int v, bool seeded) {
    const int gid = g_.vehicle_nodes[v];
    if (!seeded) {
      // Initial value: previous node's current estimate plus odometry.
      for (int e : arrivals_[v]) {
        const Edge& edge = g_.edges[e];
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
          estimate_[gid] = win_.nodes[local_[edge.from]].world_T_node * z;
          break;
        }
      }
    }
    Local(gid);
    window_vehicles_.push_back(v);
    out_->in_graph[v] = true;
    for (int e : arrivals_[v]) {
      const Edge& edge = g_.edges[e];
      // Both ends must be in this window (or be fixed anchors: the origin,
      // G3's GNSS nodes, or a G2 GNSS node of this vehicle).
      auto available = [&](int id) {
        const Node& n = g_.nodes[id];
        return local_.count(id) || n.kind == NodeKind::kOrigin ||
               n.kind == NodeKind::kGnss || n.kind == NodeKind::kBias;
      };
      if (!available(edge.from) || !available(edge.to)) continue;
      if (edge.kind == EdgeKind::kGnss ||
          (edge.kind == EdgeKind::kIdentity && g_.nodes[edge.from].fixed)) {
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
        gn_ =
            std::make_unique<GaussNewtonSolver>(GaussNewtonOrdering::kArrival);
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
    out_->online[v] = win_.nodes[local_[g_.vehicle_nodes[v]]].world_T_node;
  }

  // Copies the window's estimates out (they seed the next window and are
  // each node's window-final pose).
  void Retire() {
    for (size_t id = 0; id < win_.nodes.size(); ++id) {
      const int gid = global_of_[id];
      estimate_[gid] = win_.nodes[id].world_T_node;
      has_estimate_[gid] = true;
      if (win_.nodes[id].kind == NodeKind::kBias) {
        bias_estimate_[gid] = win_.nodes[id].value;
        last_bias_ = win_.nodes[id].value;
      }
      if (win_.nodes[id].kind == NodeKind::kVehicle)
        out_->window_final[win_.nodes[id].vehicle] =
            win_.nodes[id].world_T_node;
    }
  }

  const PoseGraph& g_;
  const HoppingOptions o_;
  SolverOptions solver_;
  HoppingResult* out_;
  std::vector<std::vector<int>> arrivals_;
  std::vector<int> prior_of_;    // bias node id -> its prior edge, -1 none
  std::vector<Pose2> estimate_;  // by global node id
  std::vector<bool> has_estimate_;
  std::vector<double> bias_estimate_;  // kBias nodes, rad/s
  double last_bias_ = 0.0;             // newest retired bias estimate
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
};

}  // namespace

HoppingResult RunHoppingWindow(const PoseGraph& graph, int start_vehicle,
                               const Pose2& start_pose,
                               const HoppingOptions& options,
                               const SolverOptions& solver) {
  HoppingResult out;
  const auto t0 = Clock::now();
  HoppingWindow h(graph, options, solver, &out);
  const int nv = static_cast<int>(graph.vehicle_nodes.size());
  if (start_vehicle < 0 || start_vehicle >= nv) return out;
  h.Start(start_vehicle, start_pose);
  for (int v = start_vehicle + 1; v < nv; ++v) h.Arrive(v);
  h.Finish();
  out.total_s = Since(t0);
  return out;
}

}  // namespace pgloc
