// One drive end to end: readers -> the front end (frontend/: odometry,
// GNSS gate, online start; fed from memory, as the streamed run feeds it
// from the files) -> graph model -> global, hopping or tightly-coupled back
// end -> PPS poses scored against truth.
#ifndef PGLOC_PIPELINE_PIPELINE_H_
#define PGLOC_PIPELINE_PIPELINE_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "common/pose2.h"
#include "common/range.h"
#include "common/status.h"
#include "core/drive.h"
#include "eval/metrics.h"
#include "filter/ekf.h"
#include "frontend/fix_record.h"
#include "frontend/front_end_options.h"
#include "frontend/initial_guess.h"
#include "geo/utm.h"
#include "gnss/gate.h"
#include "gnss/spp.h"
#include "graph/pose_graph.h"
#include "io/text/bad_rows.h"
#include "odometry/odometry.h"
#include "odometry/source_selector.h"
#include "solve/hopping_window.h"
#include "solve/solver.h"
#include "solve/tight_coupling.h"

namespace pgloc {

struct LoadOptions {
  // Used where a source gives no epx/epy, 95 % metres.
  double default_epx_m = 5.0;
  // smartLoc only: "" = *_Input.txt, "RTK" = *_RTK_Input.txt.
  std::string smartloc_variant;
  SppOptions spp;
  // Foreign logs (issue 7): override or supply the drive's files. can_file
  // is a CSV read through can_columns (e.g. "t=timestamp,speed=v:km/h");
  // gnss_file is picked by extension: .pos (RTKLIB), .nmea/.log (NMEA 0183),
  // .json/.chk (gpsd), .csv (through gnss_columns); truth_file is a CSV
  // with t, lat, lon (through truth_columns).
  std::string can_file, can_columns;
  std::string gnss_file, gnss_columns;
  std::string truth_file, truth_columns;
  // A vo.csv to use instead of (or where there is no) the drive's own, e.g.
  // the output of `pgloc vo`.
  std::string vo_file;
  // Bad rows: stop at the first (default) or skip, count and list them.
  BadRowPolicy bad_rows;
};

// Which reader LoadDrive picks for `path`: a folder with can.csv is a pgloc
// v1 drive, one with oxts/ KITTI raw, one with a *_Input.txt file smartLoc; a
// *_Input.txt file is one smartLoc drive. kUnknown carries a message that
// lists the layouts tried and what each lacks.
struct DriveLayout {
  enum Kind { kUnknown, kPglocV1, kSmartLocFolder, kSmartLocFile, kKittiRaw };
  Kind kind = kUnknown;
  std::string why;  // kUnknown: the message
};
DriveLayout SniffDriveLayout(const std::string& path,
                             const LoadOptions& options);

// Reads a drive: a pgloc v1 folder (can.csv ...), a smartLoc folder or
// *_Input.txt file (fixes computed by single-point positioning). Then
// checks that every fix and truth row projects in the drive's UTM zone
// (DriveZone) with RejectUnprojectable.
// spp_s (optional) gets the wall time of the single-point positioning done
// while loading (a smartLoc drive's fixes), s.
StatusOr<Drive> LoadDrive(const std::string& path, const LoadOptions& options,
                          double* spp_s = nullptr);

// The one UTM zone of a drive: dataset.yaml's utm_zone if given, else the
// zone most of its fixes (mode >= 2) fall in (ZoneVote), else most of its
// truth. DataError if there is neither; InvalidArgumentError for a bad
// utm_zone.
StatusOr<UtmZone> DriveZone(const Drive& drive);

// The bad-row error of a point that cannot be projected in `zone`:
// "gnss.csv:12: column 'lat/lon': fix at t = 1010 s, (0, 0), cannot be
// projected in the drive's UTM zone 53N (...): <GeographicLib's reason>".
// `forced`: the zone came from dataset.yaml's utm_zone (the message then
// says to check it).
Status UnprojectableError(const std::string& path, int line,
                          const std::string& what, double t_s, double lat_deg,
                          double lon_deg, const UtmZone& zone, bool forced,
                          const std::string& why);

// Every fix and truth row of `drive` that cannot be projected in `zone`
// (a receiver glitch at (0, 0), a fix 600 km away, a utm_zone that does not
// fit the data) is a bad row: the first one is returned as a DataError
// under the default policy; with policy.skip they are dropped, counted and
// listed in drive->skipped, with a note. A file left without any fix (or
// truth) this way is a DataError under either policy.
Status RejectUnprojectable(const UtmZone& zone, bool forced,
                           const BadRowPolicy& policy, Drive* drive);

// RejectUnprojectable's messages (the streamed run's too): the DataError
// when none of the `bad` rows of `path` (fixes, truth rows: `what`) can be
// projected, and the note of `bad` rows skipped (`one` / `many`: the
// singular and the plural).
Status NoneProjectableError(const std::string& path, const std::string& what,
                            int bad, const UtmZone& zone, bool forced);
std::string SkippedUnprojectableNote(const std::string& path,
                                     const std::string& one,
                                     const std::string& many, int bad,
                                     const UtmZone& zone);

// DataError naming both time ranges when no fix (or pseudorange epoch) time
// lies inside the CAN coverage: the drive cannot be placed (a different
// clock, the wrong files). Ok if either list is empty.
Status CheckCanOverlap(const std::string& can_what,
                       const std::vector<CanSample>& can,
                       const std::string& gnss_what,
                       const std::vector<double>& gnss_t_s);

enum class BackEnd {
  kGlobal,   // all measurements, Gauss-Newton to convergence (offline)
  kHopping,  // Algorithm 2, online: window w, batch b, kept length l
  kEkf,      // the filter baseline (lib/filter): CAN prediction, fixes with
             // a chi-square gate; what robot_localization users run
};
StatusOr<BackEnd> ParseBackEnd(const std::string& text);
std::string BackEndName(BackEnd mode);

// How GNSS enters the graph (issue 10).
enum class GnssInput {
  kFixes,        // loosely coupled: the receiver's (or our SPP's) fixes
  kPseudorange,  // tightly coupled: every pseudorange a residual
};
StatusOr<GnssInput> ParseGnssInput(
    const std::string& text);  // fixes|pseudorange
std::string GnssInputName(GnssInput input);

// The front end's fields (odometry, gate, init_heading_*, anchor_*) are
// FrontEndOptions' (frontend/front_end_options.h).
struct RunOptions : FrontEndOptions {
  BackEnd mode = BackEnd::kGlobal;
  GnssInput gnss_input = GnssInput::kFixes;
  // --gnss pseudorange: error model, clock model, online window.
  TightOptions tight;
  // --gnss pseudorange: range selection and line-of-sight sigma (the SPP's
  // weighting; LoadOptions::spp computes the fixes, this the residuals).
  SppOptions pseudorange_weighting;
  double pseudorange_sigma_scale = 1.0;  // multiplies each sigma [-]
  // Drop the ranges the single-point solver's fault detection and exclusion
  // (gnss/spp.h, pseudorange_weighting) excludes at their epoch, before the
  // error model sees the rest. Measured default on: smartLoc global RMSE
  // 7.45 vs 10.40 m (RTKLIB variant 5.84 vs 6.76), online 11.8 vs 13.7 m.
  bool pseudorange_fde = true;
  HoppingOptions hopping;
  // --mode ekf. Gate on by default there (99 % of chi-square, 2 dof);
  // `pgloc compare` also runs it without the gate.
  EkfOptions ekf = [] {
    EkfOptions e;
    e.gate_chi2 = 9.21;
    return e;
  }();
  // Odometry edges from CAN only (the paper's GO1/LO1) or from stereo VO
  // where it agrees with CAN (GO2/LO2, section 5.2; needs vo.csv).
  OdometrySource odometry_source = OdometrySource::kCan;
  SelectorOptions selector;
  GraphOptions graph;
  SolverOptions solver;
  // Measured default: GNSS-anchored. From the paper's odometry initial
  // guess, Gauss-Newton does not converge within 100 iterations on 2 of the
  // 8 simulated 30-50 min drives (yaw-rate bias makes the dead reckoning
  // hundreds of metres off), LM on 4 of 8; anchored, both converge on all 8
  // in 4-10 iterations (README, "Measured defaults").
  InitMode init = InitMode::kGnssAnchored;
  // Global mode: solve again from the other InitMode's guess and keep the
  // lowest final cost (SolveFromStarts, pipeline/multi_start.h): Gauss-Newton
  // ends in the minimum nearest its start, and a start anchored at bad fixes
  // can end in a local one that meets every tolerance. Measured: ppc-nagoya
  // with
  // --gate off, Max 46.5 -> 9.9 m (README, "Measured defaults"). Costs one
  // more solve. Not for --mode hopping (its window is warm-started from the
  // previous solution) nor --gnss pseudorange.
  bool multi_start = true;
  double default_epx_m = 5.0;  // where a fix has no epx/epy nor HDOP, 95 % m
  double min_epx_m = 0.1;      // floor so information stays finite, m
  // User equivalent range error, 1 sigma, m; valid (0, 100]. A fix without
  // epx/epy but with an HDOP gets the horizontal error sigma_h = uere_m x
  // HDOP (drms), split equally on east and north: epx = epy = 2 sigma_h /
  // sqrt(2) (95 %, pgloc's convention). Default 7.5 m: gpsd's own error
  // model for a fix without DGPS (H_UERE_NO_DGPS = 15 m at 95 % in
  // libgpsd_core.c gpsd_error_model), which also matches the GPS SPS C/A
  // code range error budget (15.7 m total system UERE at 95 %, i.e. ~7.9 m 1
  // sigma); so an NMEA log without GST and the same receiver read through
  // gpsd JSON get the same weight. Textbook budgets for modern receivers
  // without Selective Availability are ~5-6 m 1 sigma (set --uere_m 5.5).
  double uere_m = 7.5;
  bool IsValid(std::string* error) const;
};

// The graph options a run builds its graph with: `graph`, except that with
// --gnss pseudorange the yaw-rate bias states also need
// TightOptions::yaw_rate_bias (off by default: issue 18's fourth attempt).
GraphOptions EffectiveGraphOptions(const RunOptions& o);

// The fix an online window checks itself against when lost
// (HoppingOptions / TightOptions::lost_check_s): every fix with odometry,
// as the receiver gave it (not the gate's choice), sigma = epx / 2, epy / 2
// (95 % -> 1 sigma). False for a fix without a vehicle or epx / epy.
bool ReferenceFixOf(const FixRecord& fix, ReferenceFix* reference);

// Valid ranges of RunOptions' own fields (IsValid, the command line, --help).
struct RunRanges {
  static constexpr ValueRange default_epx_m{0.01, 1000.0, "m"};
  static constexpr ValueRange pseudorange_sigma_scale{0.01, 100.0, ""};
};

// A receiver fix as the back ends use it: UTM, epx/epy defaulted where the
// fix has none (*defaulted set) and floored at min_epx_m. vehicle and gate
// are filled later. False (UnprojectableError in *error, naming `path` and
// the fix's line) if the fix cannot be projected in utm's zone; the message
// says where the zone came from: dataset.yaml's utm_zone (forced_zone) or
// the vote of the drive's fixes. LoadDrive and the streamed run reject such
// fixes first, so only a drive built in code gets this error from RunDrive.
bool MakeFixRecord(const GnssFix& fix, const UtmProjector& utm,
                   const RunOptions& options, const std::string& path,
                   bool* defaulted, FixRecord* record, Status* error,
                   bool forced_zone = false);

// The fixes every back end of a drive sees (RunDrive's graph and EKF back
// ends): each fix with mode >= 2 through MakeFixRecord in utm's zone, in
// file order; the warnings about errors defaulted or taken from HDOP are
// appended to *warnings. The first unprojectable fix is the error.
StatusOr<std::vector<FixRecord>> DriveFixRecords(
    const Drive& drive, const UtmProjector& utm, const RunOptions& options,
    std::vector<std::string>* warnings);

// The rows a drive's readers left out, for a run's warnings: a first line
// with the count and the policy that dropped them, then one line per kind
// (file, column and reason without its values) with its count, its first
// few line numbers and its first message in full, so 101 bad checksums of
// UBX frames make 2 lines, not 101. Rows of column 'checksum' (NMEA
// sentences failing their checksum) are dropped under either --bad_rows
// policy; any other listed row was skipped under --bad_rows=skip.
std::vector<std::string> SkippedRowsWarnings(const SkippedRows& skipped);

// A run's warnings as written to metrics.json: identical lines once, with
// " (N times)", and at most kMaxWarnings lines (then "... and N more").
constexpr int kMaxWarnings = 40;
std::vector<std::string> CondenseWarnings(
    const std::vector<std::string>& warnings);

// The 95 % errors of one fix (before the min_epx_m floor) and where they come
// from, by the rule of RunOptions::uere_m: the fix's own epx/epy, else
// uere_m x HDOP, else default_epx_m. Returns the FixRecord::sigma_source.
std::string FixExpectedErrors(const GnssFix& fix, const RunOptions& options,
                              double* epx_m, double* epy_m);

// One start of the global solve (SolveFromStarts, pipeline/multi_start.h).
struct SolverStart {
  std::string init;  // InitModeName of its initial guess
  double initial_cost = 0.0, final_cost = 0.0;
  int iterations = 0;
  bool converged = false, usable = false;
  double time_s = 0.0;
};

// Where a run's wall time went (steady clock), s; metrics.json "timing".
// RunDrive fills spp_s (its FDE), graph_s, solve_s and eval_s; the command
// adds load_s and the loader's spp_s (LoadDrive), WriteRunOutputs outputs_s.
struct RunTiming {
  bool measured = false;  // false: not timed (a streamed run), no "timing"
  double load_s = 0.0;    // reading the drive's files, without its SPP
  double spp_s = 0.0;     // single-point positioning: load's fixes, the FDE
  // Front end (odometry, gate), initial guess, graph and pseudorange inputs.
  double graph_s = 0.0;
  double solve_s = 0.0;    // the back end (window, global solve or EKF)
  double eval_s = 0.0;     // scoring against the truth
  double outputs_s = 0.0;  // the files written before metrics.json
};

struct DriveResult {
  std::string name;
  UtmZone zone;
  std::vector<double> t_s;             // vehicle node times
  std::vector<Pose2> world_T_vehicle;  // optimised, UTM
  std::vector<FixRecord> fixes;
  int accepted = 0, rejected = 0;
  ScoredTrack gnss;   // raw fixes at the PPS epochs
  ScoredTrack fused;  // PPS poses (hopping: the online poses, the headline)
  BackEnd mode = BackEnd::kGlobal;
  // Hopping only: PPS poses of each node's window-final state.
  ScoredTrack window_final;
  std::vector<Pose2> window_final_T_vehicle;
  std::vector<bool> pose_valid;  // false: node before the online start
  int uninitialised_epochs = 0;  // PPS epochs scored with the raw fix
  HoppingResult hopping;
  GnssInput gnss_input = GnssInput::kFixes;
  TightReport tight;  // gnss_input == kPseudorange
  bool has_truth = false;
  SolverReport solver;
  // Global mode: every start tried, in order, and the InitModeName of the
  // one kept (the lowest final cost); empty otherwise.
  std::vector<SolverStart> starts;
  std::string start;
  // Global mode: accepted fixes the initial guess is anchored at, and those
  // left out as inconsistent with their neighbours (ConsistentAnchors).
  int anchors = 0, anchors_dropped = 0;
  int vehicle_nodes = 0, graph_nodes = 0, graph_edges = 0;
  int standstill_edges = 0, gap_edges = 0;
  OdometrySource odometry_source = OdometrySource::kCan;
  SelectionReport selection;                // odometry_source == kSvoCan only
  std::vector<double> yaw_rate_bias_radps;  // global + bias estimation
  PoseGraph graph;                 // as optimised (hopping: window-final)
  std::vector<TruthSample> truth;  // for map outputs
  double distance_m = 0.0;
  double odometry_build_s = 0.0;
  RunTiming timing;
  std::vector<std::string> warnings;
};

StatusOr<DriveResult> RunDrive(const Drive& drive, const RunOptions& options);

}  // namespace pgloc

#endif  // PGLOC_PIPELINE_PIPELINE_H_
