// Incremental hopping-window optimisation (paper section 6, Algorithm 2).
// The graph's elements arrive in time order, one vehicle node at a time with
// the edges (and GNSS nodes) that complete at it, as they would in the car.
//   - Window manager (6.1): a new window every window_m of travel (new
//     measurements only), seeded with the optimised nodes of the last
//     kept_m of the previous window; the first node of every window is fixed
//     (or, with WindowStart::kMarginalize, the nodes leaving the window are
//     marginalised into a prior on the new window's first node).
//   - Batch manager (6.2): every batch_m of travel, exactly one Gauss-Newton
//     iteration on the current window.
// Online pose of a node = its estimate right after its arrival was
// processed: the last optimised state plus odometry since (plus the
// iteration that node triggered, if it closed a batch). No look-ahead.
#ifndef PGLOC_SOLVE_HOPPING_WINDOW_H_
#define PGLOC_SOLVE_HOPPING_WINDOW_H_

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/pose2.h"
#include "common/range.h"
#include "common/status.h"
#include "graph/pose_graph.h"
#include "solve/solver.h"

namespace pgloc {

// How a new window starts from the previous one (issue 11).
enum class WindowStart {
  // The paper (section 6.1): copy the last kept_m of optimised nodes and
  // fix the first of them; what the old window knew about it is lost.
  kCopyAndFix,
  // Copy the same nodes, but leave them all free and marginalise the nodes
  // leaving the window into a dense Gaussian prior on the new window's
  // first node and the bias states it shares with them (Merfels &
  // Stachniss, the paper's ref. [21]; lib/solve/marginalization.h).
  kMarginalize,
};
StatusOr<WindowStart> ParseWindowStart(
    const std::string& text);  // copy|marginalize
std::string WindowStartName(WindowStart start);

struct HoppingOptions {
  double window_m = 1500.0;  // w: travel per window, m (paper's choice)
  double batch_m = 40.0;     // b: travel per Gauss-Newton iteration, m
  double kept_m = 500.0;     // l: travel copied into the next window, m
  // Beyond the paper (issue 11): also update when a GNSS measurement
  // arrives (every fix_batch-th accepted fix; 0 = distance batches only,
  // the paper), and iterate up to max_iterations_per_update times per
  // update, stopping early on the solver tolerances (1 = the paper).
  // Measured default 1: an update at every accepted fix (paper: 0).
  int fix_batch = 1;
  // Windows are measured in travel, so a parked car would grow one without
  // bound (a node per fix): a window also closes at this many vehicle
  // nodes, and keeps at most a third of them.
  int max_window_nodes = 2000;
  // Fix the first window's start node (the paper) or leave it free.
  bool fix_start_node = true;
  // With fix_start_node: true = position and heading fixed (the paper);
  // false = only the heading is held, by a prior of start_heading_sigma_rad,
  // and the position is left to the fixes (issue 18, the measured default,
  // with the fix gate below). The start position is one raw fix (on smartLoc
  // ~10 m off; on the sim-canyon drive canyon-02 a reflected one, ~15 m off)
  // and a fixed node keeps that offset for the whole first window (on
  // smartLoc the whole drive); a node left entirely free (fix_start_node =
  // false) lets the heading swing with the first reflected fixes. Free in
  // position only, the window has no anchor against a later group of
  // consistently reflected fixes but its fixes: without the gate canyon-01
  // gets worse (RMSE 16.8 -> 20.9 m); with it both canyon drives, smartLoc
  // and ppc-nagoya are better (README, "Online mode: the hopping window").
  bool fix_start_position = false;
  // Heading prior of the start node when only its heading is held, 1 sigma
  // [rad], [1e-6, 3.2]. The README's sweep: smartLoc flat within 0.1 m over
  // 0.0003-0.1 rad; looser helps the canyon drives and costs the paper-car
  // suite (0.01: short-02 lo1 Max +3.5 %), so the largest value at which
  // no gate row gets worse.
  double start_heading_sigma_rad = 0.003;
  int max_iterations_per_update = 1;
  WindowStart window_start = WindowStart::kCopyAndFix;  // the paper
  // Beyond the paper (issue 18): the odometry gate of section 5.5 applied
  // to the position, not only to fix-to-fix motion. Each fix that arrives
  // is compared with the position the window predicts for its vehicle (the
  // last estimate plus odometry, what the car knows then) before it enters:
  // innovation r = fix - prediction, covariance C = C_fix (its edge
  // information) + s^2 I with s = fix_gate_floor_m + fix_gate_drift_fraction
  // * distance since the last fix that entered; the fix is dropped when
  // r^T C^-1 r > fix_gate_chi2. A group of consistently reflected fixes
  // that moves with the car passes the fix-to-fix gate but not this one.
  // 0 = off (the paper). Measured default 9.21 (99 %, 2 dof, as the EKF's
  // gate); the README's sweep: 9.21-13.82 keep canyon-01's reflected
  // groups out, 20 lets one 64 m fix in (RMSE 38.9 m), 5.99 rejects good
  // fixes after a bad start (canyon-02 23.6 m; 52.0 m at 10 rejections).
  double fix_gate_chi2 = 9.21;  // -, [0, 1e6]
  // Position uncertainty of the window's estimate right after an update,
  // 1 sigma per axis [m], [0, 1000].
  double fix_gate_floor_m = 3.0;
  // Growth of the prediction's uncertainty with travel since the last fix
  // that entered (dead reckoning: heading error times distance) [-], [0, 1].
  double fix_gate_drift_fraction = 0.02;
  // After this many fixes in a row are dropped, the next one enters
  // anyway, so a window that drifted off can recover (as the EKF does) [-],
  // [1, 100000]. Measured default 3 (the README's sweep): after a highway
  // underpass (sim paper suite, sim-03) the window comes out 27 m off and,
  // at 10, drops the good fixes for 15 s (Max 29 -> 56 m); at 2 a forced
  // fix lets canyon-01's reflected group in (RMSE 5.1 -> 14.6 m).
  int fix_gate_max_rejections = 3;
  // The prediction is only as good as the window behind it: right after
  // the start (a heading from 20 m of fixes) this many fixes enter
  // ungated, so that the window converges on them before it judges the
  // next [-], [0, 100000]. Without it canyon-02, whose start fix is
  // reflected and followed by a 33 s outage, drops the good fixes after
  // the outage (RMSE 31.1 m, 19.1 m with it); 2-10 measure the same, 20
  // lets canyon-01's first reflected group in. Not after a forced fix too:
  // that measured the same on the canyon and paper-suite drives, cost
  // ppc-nagoya (RMSE 3.73 -> 3.95 m) and would let the rest of a long
  // reflected group in.
  int fix_gate_warmup_fixes = 5;
  // Restart when lost (issue 18; the tightly-coupled window's rule,
  // TightOptions::lost_check_s, with the same meaning and defaults). The
  // window can settle far off and stay there: started on a reflected fix
  // with its heading 50 deg off, the yaw-rate bias states bend the heading
  // further, and the fix gate above then rejects the good fixes, judged
  // against the lost prediction (lock-in). The check is against the
  // receiver's own memoryless fixes (every fix with odometry, with its
  // sigma, not the gate's choice; RunHoppingWindow's `fixes`): if, at
  // every such fix for lost_check_s, the window's newest pose lies outside
  // the fix's lost_chi2 ellipse (2 dof), the window restarts at that fix
  // as at the start (no node before it constrains the new window; the
  // start's hold), with a new heading fitted to the lost period (the
  // weighted rotation + translation that aligns the raw dead-reckoned track
  // with its fixes, FitTrackToFixes; the restart waits until that track
  // extends ~35 m, so not at a standstill), the yaw-rate bias estimates
  // back at 0 and the fix gate back at its warm-up. lost_check_s is longer
  // than a reflection episode (10-20 s), so an episode that pulls the fixes
  // does not restart a window that holds; lost_chi2 is the fix gate's and
  // the EKF's 99 % bound. Measured (`pgloc compare --sim_canyon 40 --seed
  // 7`): 4 of the 40 drives restart, the online mean RMSE goes from 20.35
  // to 18.09 m and the worst Max from 278.5 to 189.3 m, no drive worse
  // (keeping the lost heading instead of fitting one: 18.37 m); smartLoc
  // (both variants), ppc-nagoya and the regression gate never restart.
  // 0 = off.
  double lost_check_s = 20.0;  // [s], [0, 3600]
  double lost_chi2 = 9.21;     // [-], [1, 1e4]: chi-square 2 dof, 99 %
  bool IsValid(std::string* error) const;
};

// Valid ranges of HoppingOptions' fields (IsValid, the command line,
// --help). A batch below 1 m means several updates per node (1e-9 m ran past
// 60 s); windows are capped by max_window_nodes as well.
struct HoppingRanges {
  static constexpr ValueRange window_m{10.0, 1e6, "m"};
  static constexpr ValueRange batch_m{1.0, 1e6, "m"};
  static constexpr ValueRange kept_m{0.0, 1e6, "m"};  // and < window_m
  static constexpr ValueRange fix_batch{0.0, 1000.0, ""};
  static constexpr ValueRange max_iterations_per_update{1.0, 100.0, ""};
  static constexpr ValueRange start_heading_sigma_rad{1e-6, 3.2, "rad"};
  static constexpr ValueRange fix_gate_chi2{0.0, 1e6, ""};
  static constexpr ValueRange fix_gate_floor_m{0.0, 1000.0, "m"};
  static constexpr ValueRange fix_gate_drift_fraction{0.0, 1.0, ""};
  static constexpr ValueRange fix_gate_max_rejections{1.0, 100000.0, ""};
  static constexpr ValueRange fix_gate_warmup_fixes{0.0, 100000.0, ""};
  static constexpr ValueRange lost_check_s{0.0, 3600.0, "s"};
  static constexpr ValueRange lost_chi2{1.0, 1e4, ""};
};

// A receiver fix an online window checks itself against (restart when
// lost: HoppingOptions::lost_check_s, TightOptions::lost_check_s): its
// vehicle node, position in the drive's UTM zone and 1-sigma east / north
// errors.
struct ReferenceFix {
  int vehicle = -1;
  Eigen::Vector2d utm_m = Eigen::Vector2d::Zero();    // [m]
  Eigen::Vector2d sigma_m = Eigen::Vector2d::Ones();  // [m], > 0
};

// The rigid motion (rotation, then translation) that best carries the
// dead-reckoned positions `track_m` onto the fixes `fixes_m`, weighted by
// `weights` (> 0; 1 / sigma^2): the closed-form weighted least-squares fit
// (the weighted Procrustes problem in 2D). False, with nothing written,
// when the sizes differ, there are fewer than 2 points, or the weighted RMS
// distance of the track from its centroid is below min_spread_m (the
// rotation is then not determined: a car standing still).
bool FitTrackToFixes(const std::vector<Eigen::Vector2d>& track_m,
                     const std::vector<Eigen::Vector2d>& fixes_m,
                     const std::vector<double>& weights, double min_spread_m,
                     double* rotation_rad, Eigen::Vector2d* translation_m);

struct TimingStats {
  int count = 0;
  double mean_s = 0.0, p50_s = 0.0, p99_s = 0.0, max_s = 0.0, total_s = 0.0;
};
TimingStats Summarise(std::vector<double> samples_s);

struct WindowInfo {
  int first_vehicle = -1;   // the fixed node (kMarginalize: the prior's)
  int prior_dimension = 0;  // kMarginalize: size of the carried prior
  int seeded_vehicles = 0;  // vehicle nodes copied from the previous window
  double start_distance_m = 0.0;  // travel where its new measurements begin
  int iterations = 0;
};

struct HoppingResult {
  std::vector<WindowInfo> window_info;
  // Per vehicle index: the online pose, and the window-final pose (the
  // estimate when the node last left a window, or at the end).
  std::vector<Pose2> online;
  std::vector<Pose2> window_final;
  std::vector<bool> in_graph;  // false: before the back end started
  int windows = 0;
  int iterations = 0;           // Gauss-Newton iterations in all
  int updates = 0;              // optimiser calls (paper: one iteration each)
  int unusable_iterations = 0;  // updates whose step was not applied
  // kMarginalize: windows whose marginalisation failed (singular dropped
  // block); they fall back to fixing the first node.
  int marginalization_failures = 0;
  // fix_gate_chi2 > 0: fixes dropped by the window's position gate, and
  // fixes taken after fix_gate_max_rejections in a row.
  int fixes_gated = 0;
  int fixes_forced = 0;
  // lost_check_s: restarts at a fix after the window was lost.
  int restarts = 0;
  std::vector<double> iteration_s;   // compute time of each update
  std::vector<double> recreation_s;  // compute time of each window creation
  double total_s = 0.0;
};

// The hopping window fed as the front end assembles the graph (the
// streamed back end, lib/pipeline/stream_run.h): nodes and edges with their
// stable ids (PoseGraphBuilder's), then each vehicle handed over once every
// edge that completes at it is in: Skip (before the start, never in the
// graph), Start (the first, fixed at a pose), Arrive (every later one), and
// Finish. RunHoppingWindow is this class fed a whole graph; the results are
// bit-identical.
//
// An edge "completes at" the latest vehicle it needs (a bias node's vehicle
// is the first of its segment, a GNSS node's the vehicle of its fix): a
// bias random walk completes at the first vehicle of the new segment, so a
// vehicle is complete only once the odometry edge leaving it is in (it
// decides whether a new bias state starts there).
//
// Memory: a vehicle that leaves a window without being kept for the next
// can no longer change; its window-final pose is reported then, and its
// node, its GNSS nodes, the edges completing at it (and a bias state whose
// successor started at it) are dropped. What is held is bounded by the
// window (w, max_window_nodes), not by the drive.
class HoppingWindowStream {
 public:
  using PoseCallback = std::function<void(int vehicle, const Pose2& pose)>;
  // `online` is called once per vehicle from Start on, in vehicle order,
  // with its online pose; `window_final` once per such vehicle, in vehicle
  // order, when its estimate can no longer change.
  HoppingWindowStream(const HoppingOptions& options,
                      const SolverOptions& solver, PoseCallback online,
                      PoseCallback window_final);
  ~HoppingWindowStream();
  HoppingWindowStream(const HoppingWindowStream&) = delete;
  HoppingWindowStream& operator=(const HoppingWindowStream&) = delete;

  // Vehicle nodes in vehicle order (node.vehicle = 0, 1, ...); a node
  // before any edge that refers to it.
  void AddNode(int id, const Node& node);
  void AddEdge(const Edge& edge);
  // A receiver fix of vehicle fix.vehicle (lost_check_s), before that
  // vehicle is handed over; a later one of the same vehicle replaces it.
  // Ignored for a vehicle already handed over or a sigma that is not > 0.
  void AddReferenceFix(const ReferenceFix& fix);
  // Vehicles in order, each once: Skip*, Start, Arrive*, then Finish.
  void Skip(int vehicle);
  void Start(int vehicle, const Pose2& pose);
  void Arrive(int vehicle);
  void Finish();

  bool started() const;
  // Counters and timings; online, window_final and in_graph stay empty.
  const HoppingResult& stats() const;
  // Nodes and vehicles held (tests: bounded by the window).
  int held_nodes() const;
  int held_vehicles() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Replays `graph` (assembled by BuildPoseGraph for any model; its initial
// vehicle poses are not used except through `start_pose`) from vehicle index
// `start_vehicle`, whose node is fixed at `start_pose`. New nodes are
// initialised by chaining their odometry edge from the previous node's
// current estimate. `solver.method` should be Gauss-Newton (the paper).
// `fixes` (any order; may be empty, then the window never restarts) are
// what lost_check_s checks the window against.
HoppingResult RunHoppingWindow(const PoseGraph& graph, int start_vehicle,
                               const Pose2& start_pose,
                               const HoppingOptions& options,
                               const SolverOptions& solver,
                               const std::vector<ReferenceFix>& fixes = {});

}  // namespace pgloc

#endif  // PGLOC_SOLVE_HOPPING_WINDOW_H_
