// pgloc: vehicle positioning by pose-graph optimisation.
// Only flag parsing lives here; the work is in lib/pipeline.
// Exit codes: 0 ok, 1 usage or invalid option, 2 data or I/O error,
// 3 the solver did not converge to a usable solution on some drive,
// 4 regress found metrics worse than the reference.
#include <gflags/gflags.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "cli_flags.h"
#include "commands/bench.h"
#include "commands/cli.h"
#include "commands/commands.h"
#include "commands/compare.h"
#include "commands/regress_command.h"
#include "commands/sweep.h"
#include "commands/vo_command.h"
#include "io/text/atomic_file.h"
#include "pipeline/stream_run.h"
#include "sim/simulator.h"
#include "sim/stereo_renderer.h"

DEFINE_string(data, "",
              "drive: a pgloc v1 folder, a smartLoc folder or "
              "*_Input.txt; for eval, further drives may follow as arguments "
              "or be comma-separated");
DEFINE_string(out, "", "output folder");
DEFINE_string(manifest, "",
              "eval, sweep: a drive manifest (YAML, e.g. data/real.yaml; "
              "docs/scale.md) instead of --data: a failing entry is reported "
              "by name, the rest still run, exit 2");
DEFINE_bool(overwrite, false,
            "run, eval: write into a folder that holds a previous run");
DEFINE_string(model, "g2", "graph model: g1|g2|g3 (paper section 4)");
DEFINE_string(models, "",
              "eval: comma-separated models to compare, e.g. g1,g2,g3");
DEFINE_bool(table4, false,
            "eval: the paper's Table 4 variants GO1, LO1, GO2, LO2 "
            "(global/online x CAN/SVO+CAN; needs vo.csv)");
DEFINE_string(gnss_loss, "none",
              "robust loss on GNSS edges: none|huber|cauchy");
DEFINE_double(gnss_loss_scale, pgloc::GraphOptions().gnss_loss_scale,
              "robust loss scale, sigmas of the whitened residual");
DEFINE_bool(
    estimate_bias, pgloc::GraphOptions().estimate_yaw_rate_bias,
    "estimate a yaw-rate bias state per --bias_segment_s (beyond the paper)");
DEFINE_double(bias_segment_s, pgloc::GraphOptions().bias_segment_s,
              "length of one yaw-rate bias state, s");
DEFINE_string(init_heading, "gnss_course",
              "start heading: gnss_course | odometry "
              "(the odometry frame's, i.e. east: a poor guess)");
DEFINE_bool(stream, false,
            "run --mode hopping: stream the drive (memory bounded by the "
            "window; pgloc v1 folders; docs/memory.md)");
DEFINE_string(mode, "global",
              "back end: global (offline) | hopping (online, Algorithm 2) | "
              "ekf (filter baseline, chi-square gate)");
DEFINE_string(gnss_input, "fixes",
              "GNSS input: fixes (loosely coupled) | pseudorange (tightly "
              "coupled: every pseudorange a residual; smartLoc drives); "
              "--gnss pseudorange and --gnss fixes say the same");
DEFINE_string(pr_error, "mixture",
              "range error model gaussian | huber | "
              "cauchy | dcs | mixture (LOS/NLOS max-mixture) | msm");
DEFINE_bool(pr_self_tune, pgloc::TightOptions().self_tune,
            "refit the mixture by EM on the residuals");
DEFINE_double(pr_loss_scale, pgloc::TightOptions().loss_scale,
              "Huber/Cauchy scale, sigmas");
DEFINE_double(pr_dcs_phi, pgloc::TightOptions().dcs_phi,
              "DCS phi (squared whitened residual)");
DEFINE_double(pr_sigma_scale, pgloc::RunOptions().pseudorange_sigma_scale,
              "factor on each range's sigma");
DEFINE_double(pr_clock_walk, pgloc::TightOptions().clock_walk_m_per_sqrt_s,
              "receiver clock random walk, m/sqrt(s)");
DEFINE_double(pr_drift_walk, pgloc::TightOptions().drift_walk_mps_per_sqrt_s,
              "clock drift random walk, m/s/sqrt(s)");
DEFINE_double(pr_height_walk, pgloc::TightOptions().height_walk_m_per_sqrt_s,
              "height random walk, m/sqrt(s)");
DEFINE_bool(pr_fde, pgloc::RunOptions().pseudorange_fde,
            "drop the ranges the SPP's fault detection "
            "and exclusion excludes at their epoch");
DEFINE_bool(pr_marginalize, pgloc::TightOptions().marginalize,
            "hopping: marginalise the states leaving the "
            "window into a prior instead of fixing its oldest node");
DEFINE_bool(pr_yaw_rate_bias, pgloc::TightOptions().yaw_rate_bias,
            "yaw-rate bias states (with --estimate_bias)");
DEFINE_double(pr_window_s, pgloc::TightOptions().window_s,
              "hopping: sliding window, s");
DEFINE_int32(pr_iterations, pgloc::TightOptions().max_iterations_online,
             "hopping: LM iterations per update");
DEFINE_int32(pr_update_every, pgloc::TightOptions().update_every_epochs,
             "hopping: update at every N-th epoch");
DEFINE_bool(pr_gate, pgloc::RangeGateOptions().enabled,
            "hopping: odometry gate on each range before "
            "it enters the window");
DEFINE_double(pr_gate_chi2, pgloc::RangeGateOptions().chi2,
              "hopping: gate bound, chi-square 1 dof");
DEFINE_double(pr_gate_sigma, pgloc::RangeGateOptions().position_sigma_m,
              "hopping: gate's sigma of the last "
              "estimate's horizontal position, m");
DEFINE_double(pr_gate_hold_s, pgloc::RangeGateOptions().hold_s,
              "hopping: a gated satellite re-enters "
              "after this long consistent, s");
DEFINE_double(pr_outlier_weight, pgloc::TightOptions().outlier_weight,
              "hopping, mixture: weight of a fixed broad "
              "third component (0: two components)");
DEFINE_double(pr_outlier_sigma, pgloc::TightOptions().outlier_sigma_m,
              "hopping, mixture: its sigma, m");
DEFINE_int32(pr_online_rounds, pgloc::TightOptions().online_self_tune_rounds,
             "hopping: mixture refits per update");
DEFINE_double(pr_lock_los_share, pgloc::TightOptions().lock_los_share_min,
              "hopping: re-acquire under this LOS share");
DEFINE_double(pr_lock_check_s, pgloc::TightOptions().lock_check_s,
              "hopping: span of that LOS share, s");
DEFINE_double(pr_lost_check_s, pgloc::TightOptions().lost_check_s,
              "hopping: restart if lost this long");
DEFINE_double(pr_lost_chi2, pgloc::TightOptions().lost_chi2,
              "hopping: lost = outside fix chi2");
DEFINE_double(pr_mixture_memory_s, pgloc::TightOptions().mixture_memory_s,
              "hopping: mixture refit memory, s");
DEFINE_double(pr_nlos_prior_n, pgloc::TightOptions().online_nlos_prior_ranges,
              "hopping: NLOS prior, ranges (MAP-EM)");
DEFINE_double(pr_output_lag_s, pgloc::TightOptions().output_lag_s,
              "hopping: output lag (+ odometry), s");
DEFINE_double(pr_persist_odds, pgloc::TightOptions().persist_odds,
              "msm: per-satellite LOS odds");
// Issue 18, third attempt: libRSF's clock model (lib/solve/tight_coupling.h,
// ClockModel).
DEFINE_string(pr_clock_model,
              pgloc::ClockModelName(pgloc::TightOptions().clock_model),
              "per_system | isb (one clock, constant ISBs) | isb_sat");
DEFINE_double(pr_isb_sigma_m, pgloc::TightOptions().isb_sigma_m,
              "isb: ISB prior, m");
DEFINE_double(pr_isb_sat_tie_sigma_m, pgloc::TightOptions().isb_sat_tie_sigma_m,
              "isb_sat: GLONASS satellite offsets from one system bias, "
              "prior sigma, m (0 = independent biases)");
DEFINE_double(pr_clock_step_sigma_m, pgloc::TightOptions().clock_step_sigma_m,
              "isb: clock step, m");
DEFINE_double(pr_drift_step_sigma_mps,
              pgloc::TightOptions().drift_step_sigma_mps,
              "isb: drift step, m/s");
// Issue 18, third attempt: libRSF's self-tuned mixture (gnss/vbi_mixture.h).
DEFINE_string(pr_mixture_tuning, "em", "mixture tuning: em | vbi");
DEFINE_int32(pr_mixture_components, pgloc::VbiMixtureOptions().components,
             "vbi: components");
DEFINE_bool(pr_mixture_incremental, pgloc::VbiMixtureOptions().incremental,
            "vbi: incremental");
DEFINE_double(pr_vbi_init_sigma, pgloc::VbiMixtureOptions().init_sigma_m,
              "vbi: start sigma, m");
// Issue 18, sixth attempt: the cost of the VB fit (gnss/vbi_mixture.h).
DEFINE_int32(pr_vbi_iterations, pgloc::VbiMixtureOptions().max_iterations,
             "vbi: VB iterations per fit (cap)");
DEFINE_double(pr_vbi_min_change,
              pgloc::VbiMixtureOptions().min_likelihood_change,
              "vbi: relative likelihood change that ends a fit");
DEFINE_int32(pr_vbi_max_components, pgloc::VbiMixtureOptions().max_components,
             "vbi incremental: most components");
DEFINE_bool(pr_vbi_in_sigmas, pgloc::TightOptions().vbi_in_sigmas,
            "vbi: components in units of each range's sigma");
// Issue 18, fifth attempt: marginalise only what is trusted
// (lib/solve/tight_coupling.h, TightOptions::fold_rule).
DEFINE_string(pr_fold, pgloc::FoldRuleName(pgloc::TightOptions().fold_rule),
              "ranges folded: all | los | chi2");
DEFINE_double(pr_fold_chi2, pgloc::TightOptions().fold_chi2,
              "chi2: (e/LOS sigma)^2 bound");
DEFINE_double(pr_fold_weight, pgloc::TightOptions().fold_untrusted_weight,
              "untrusted range weight");
DEFINE_double(pr_fold_scale, pgloc::TightOptions().fold_information_scale,
              "prior information factor");
DEFINE_string(pr_fold_out, "",
              "integrate out of the prior: clock,drift,isb,pose,height");
DEFINE_double(pr_fold_isb_walk,
              pgloc::TightOptions().fold_isb_walk_m_per_sqrt_s,
              "random walk of the prior's ISB");
DEFINE_bool(pr_gate_differenced, pgloc::TightOptions().gate_time_differenced,
            "hopping: gate the range change since the "
            "last epoch against the odometry's motion");
DEFINE_bool(pr_gate_predict_clock, pgloc::TightOptions().gate_predict_clock,
            "hopping: gate with the drift model's clock "
            "(else each system's median offset)");
DEFINE_double(ekf_gate_chi2, 9.21,
              "ekf: chi-square gate on fix innovations (2 dof; 9.21 = 99 %, "
              "0 = off)");
DEFINE_double(window_m, pgloc::HoppingOptions().window_m,
              "hopping: window w, m");
DEFINE_double(batch_m, pgloc::HoppingOptions().batch_m, "hopping: batch b, m");
DEFINE_double(kept_m, pgloc::HoppingOptions().kept_m,
              "hopping: kept length l, m");
DEFINE_bool(hop_fix_start, pgloc::HoppingOptions().fix_start_node,
            "hopping: fix the first window's start node (the paper)");
DEFINE_int32(hop_fix_batch, pgloc::HoppingOptions().fix_batch,
             "hopping: also update at every k-th accepted fix (0 = paper: "
             "distance only)");
DEFINE_string(hop_window_start, "copy",
              "hopping: window start copy (paper) | marginalize");
DEFINE_int32(
    hop_iterations, pgloc::HoppingOptions().max_iterations_per_update,
    "hopping: Gauss-Newton iterations per update, at most (1 = paper)");
DEFINE_bool(hop_fix_start_position, pgloc::HoppingOptions().fix_start_position,
            "hopping, with --hop_fix_start: also fix the start node's "
            "position (the paper); false = hold only its heading, by a prior "
            "of --hop_start_heading_sigma_rad");
DEFINE_double(hop_start_heading_sigma_rad,
              pgloc::HoppingOptions().start_heading_sigma_rad,
              "hopping: heading prior of the start node when its position is "
              "free, 1 sigma, rad");
DEFINE_double(hop_fix_gate_chi2, pgloc::HoppingOptions().fix_gate_chi2,
              "hopping: chi-square gate of each fix against the window's "
              "odometry-predicted position (2 dof; 0 = off)");
DEFINE_double(hop_fix_gate_floor_m, pgloc::HoppingOptions().fix_gate_floor_m,
              "hopping: the prediction's 1-sigma position uncertainty after "
              "an update, m");
DEFINE_double(hop_fix_gate_drift_fraction,
              pgloc::HoppingOptions().fix_gate_drift_fraction,
              "hopping: the prediction's uncertainty growth per metre since "
              "the last fix that entered");
DEFINE_int32(hop_fix_gate_max_rejections,
             pgloc::HoppingOptions().fix_gate_max_rejections,
             "hopping: after this many gated fixes in a row the next enters");
DEFINE_int32(hop_fix_gate_warmup_fixes,
             pgloc::HoppingOptions().fix_gate_warmup_fixes,
             "hopping: fixes that enter the position gate ungated after the "
             "start");
DEFINE_double(hop_lost_check_s, pgloc::HoppingOptions().lost_check_s,
              "hopping: restart if lost this long");
DEFINE_double(hop_lost_chi2, pgloc::HoppingOptions().lost_chi2,
              "hopping: lost = outside fix chi2");
DEFINE_string(solver, "gn",
              "gn (Gauss-Newton, the paper) | lm (Levenberg-Marquardt)");
DEFINE_string(
    init, pgloc::InitModeName(pgloc::RunOptions().init),
    "initial guess: odometry (paper) | gnss_anchored (measured default)");
DEFINE_bool(multi_start, pgloc::RunOptions().multi_start,
            "global mode: solve again from the other --init guess and keep "
            "the lowest final cost (metrics.json solver.starts)");
DEFINE_bool(gn_damping, pgloc::SolverOptions().damping,
            "Gauss-Newton: undo a step that raises the cost and retry it "
            "damped (Levenberg-Marquardt); false = plain g2o-style steps");
DEFINE_string(gate, pgloc::GateModeName(pgloc::GateOptions().mode),
              "GNSS outlier gate: and (section 5.5 text) | or (Algorithm 1) "
              "| translation (measured default) | off");
DEFINE_double(gate_translation_m, pgloc::GateOptions().translation_threshold_m,
              "gate translation threshold, m");
DEFINE_double(gate_heading_deg, pgloc::GateOptions().heading_threshold_deg,
              "gate heading threshold, deg");
DEFINE_double(gate_max_dt_s, pgloc::GateOptions().max_dt_s,
              "longest spacing to the previous fix, s");
DEFINE_double(node_distance_m, pgloc::OdometryOptions().node_distance_m,
              "node distance threshold, m");
DEFINE_double(node_heading_deg, pgloc::OdometryOptions().node_heading_deg,
              "node heading threshold, deg");
DEFINE_double(drift_fraction, pgloc::OdometryOptions().drift_fraction,
              "odometry drift, 1 sigma, fraction of distance");
DEFINE_double(drift_correlation_m, pgloc::OdometryOptions().drift_correlation_m,
              "length over which drift is correlated, m (0 = paper)");
DEFINE_double(yaw_drift_fraction, pgloc::OdometryOptions().yaw_drift_fraction,
              "heading drift, fraction of heading change");
DEFINE_double(yaw_rate_sigma_radps,
              pgloc::OdometryOptions().yaw_rate_sigma_radps,
              "yaw-rate error, 1 sigma, rad/s");
DEFINE_double(yaw_correlation_s, pgloc::OdometryOptions().yaw_correlation_s,
              "yaw-rate error correlation time, s (0 = paper)");
DEFINE_string(odometry, "can",
              "odometry source: can (GO1/LO1) | svo+can "
              "(stereo VO where it agrees with CAN: GO2/LO2; needs vo.csv)");
DEFINE_double(vo_max_translation_diff_m,
              pgloc::SelectorOptions().max_translation_diff_m,
              "selector: VO-CAN translation disagreement allowed per frame, m "
              "(plus --vo_max_translation_diff_fraction of the distance)");
DEFINE_double(vo_max_translation_diff_fraction,
              pgloc::SelectorOptions().max_translation_diff_fraction,
              "selector: VO-CAN translation disagreement allowed, fraction of "
              "the CAN distance");
DEFINE_double(vo_max_yaw_diff_deg,
              pgloc::SelectorOptions().max_yaw_diff_rad * 180.0 / M_PI,
              "selector: VO-CAN heading disagreement allowed per frame, deg");
DEFINE_double(vo_hold_s, pgloc::SelectorOptions().hold_s,
              "selector: CAN only for this long after a disagreement, s");
DEFINE_int32(vo_min_inliers, pgloc::SelectorOptions().min_inliers,
             "selector: VO intervals with fewer inliers are not used");
DEFINE_double(vo_drift_fraction, pgloc::SelectorOptions().vo_drift_fraction,
              "VO drift, 1 sigma, fraction of distance");
DEFINE_double(vo_yaw_sigma_deg_per_m,
              pgloc::SelectorOptions().vo_yaw_sigma_rad_per_m * 180.0 / M_PI,
              "VO heading drift, 1 sigma, deg per metre");
DEFINE_double(standstill_information,
              pgloc::OdometryOptions().standstill_information,
              "information of standstill edges");
DEFINE_double(identity_information, pgloc::GraphOptions().identity_information,
              "information of G2 identity edges");
DEFINE_string(gnss_node_start, "vehicle",
              "where G2's GNSS nodes start: vehicle (on their vehicle "
              "node's initial pose) | reading (at the fix)");
DEFINE_double(gnss_heading_information,
              pgloc::GraphOptions().gnss_heading_information,
              "heading information of GNSS edges, 1/rad^2 (0 = none); "
              "> 0: they measure the course from the previous fix");
DEFINE_double(default_epx_m, pgloc::RunOptions().default_epx_m,
              "epx/epy where a source gives none, 95 %, m");
DEFINE_double(uere_m, pgloc::RunOptions().uere_m,
              "user equivalent range error, 1 sigma, m, (0, 100]: a fix "
              "without epx/epy but with HDOP gets sigma = UERE x HDOP");
DEFINE_int32(max_iterations, pgloc::SolverOptions().max_iterations,
             "solver iteration limit");
DEFINE_string(smartloc_variant, "", "smartLoc input variant: '' or RTK");
DEFINE_string(can, "", "CAN log CSV to use instead of the drive's can.csv");
DEFINE_string(
    can_columns, "",
    "column map for --can, e.g. t=time,speed=v:km/h,yaw_rate=gz:deg/s");
DEFINE_string(
    gnss, "",
    "GNSS log to use instead of the drive's: .pos (RTKLIB), "
    ".nmea/.log (NMEA 0183), .json/.chk (gpsd), .csv (with --gnss_columns); "
    "or the keyword pseudorange | fixes (= --gnss_input)");
DEFINE_string(gnss_columns, "",
              "column map for a --gnss CSV, e.g. t=time,lat=la,lon=lo");
DEFINE_string(truth, "", "truth CSV (t, lat, lon) to use instead of rtk.csv");
DEFINE_string(truth_columns, "", "column map for --truth");
DEFINE_string(
    vo, "", "vo.csv to use instead of the drive's own (e.g. from `pgloc vo`)");
DEFINE_int32(vo_threads, 2, "vo: threads of the stereo VO (1 or 2)");
DEFINE_int32(vo_nms_px, pgloc::FeatureOptions().nms_n_px,
             "vo: non-maximum suppression block, px");
DEFINE_int32(vo_feature_threshold, pgloc::FeatureOptions().response_threshold,
             "vo: feature response threshold, grey levels");
DEFINE_int32(vo_bucket_px, pgloc::CircleMatcherOptions().bucket_size_px,
             "vo: match bucket size, px (0 = no bucketing)");
DEFINE_int32(vo_bucket_max,
             pgloc::CircleMatcherOptions().max_matches_per_bucket,
             "vo: matches kept per bucket");
DEFINE_double(render_duration_s, pgloc::StereoRenderOptions().drive_duration_s,
              "render: driving time of the rendered drive, s");
DEFINE_bool(render_truck, true,
            "render: a lorry drives ahead during the middle of the drive");
DEFINE_string(render_environment, "urban", "render: urban | rural | highway");
DEFINE_int32(max_frames, 0, "vo: only the first N stereo frames (0 = all)");
DEFINE_string(
    bad_rows, "stop",
    "a bad input row: stop (error naming file, line, "
    "column; exit 2) | skip (count and list it in the run's warnings)");
DEFINE_string(suite, "short",
              "simulate: paper (8 drives, ~180 km) | short | km (one drive "
              "per --km length)");
DEFINE_string(car, "harsh",
              "simulate: the car's odometry: harsh (uncompensated MEMS "
              "yaw-rate bias) | paper (stand-in of the paper's car, 1.1 % "
              "drift)");
DEFINE_uint64(seed, 1, "simulate, regress, compare: suite seed");
DEFINE_int32(sim_canyon, 0,
             "compare: also this many simulated canyon drives (issue 18)");
DEFINE_string(w, "500,1000,1500,2000,2500", "sweep: window sizes w, m");
DEFINE_string(b, "5,10,20,25,40,50,66,100,111,125,142,166,200,250,333,500",
              "sweep: batch sizes b, m");
DEFINE_string(l, "500", "sweep: kept lengths l, m");
DEFINE_int32(jobs, 0, "sweep: worker threads (0 = all cores)");
DEFINE_string(shard, "1/1",
              "sweep: run every N-th configuration from the K-th; eval: the "
              "K-th of N groups of drives; K/N (`pgloc merge` joins them)");
DEFINE_string(drive_shard, "1/1",
              "sweep: only the K-th of N contiguous groups of the drives, "
              "K/N (with --shard: a task of drive group x configuration "
              "slice; docs/scale.md)");
DEFINE_string(km, "1,10,100",
              "bench, simulate --suite km: simulated drive lengths, km");
DEFINE_string(bench, "all", "bench: all | global | hopping | vo");
DEFINE_string(reference, "results/reference", "regress: reference folder");
DEFINE_string(datasets, "../shared/datasets",
              "regress: folder of the real drives; --manifest: what its "
              "relative paths resolve against unless it has root:");
DEFINE_bool(update, false, "regress: rewrite the reference and print the diff");
DEFINE_double(tolerance_rel, 0.01,
              "regress: relative tolerance on metres metrics");
DEFINE_double(tolerance_abs_m, 0.02,
              "regress: absolute tolerance on metres metrics, m");

namespace {

// Set by SIGINT/SIGTERM during a sweep: stop, keep what is finished, exit
// 128 + the signal (130, 143) as a shell expects of an interrupted command.
std::atomic<bool> g_cancel{false};
volatile std::sig_atomic_t g_signal = 0;
extern "C" void OnSignal(int sig) {
  g_signal = sig;
  g_cancel = true;
}

// run, eval, compare, vo, ...: outputs are written to a temporary name and
// renamed, so an interrupted command leaves every earlier result intact and
// no half-written file; say so and stop (async-signal-safe: write + _exit).
extern "C" void OnInterrupt(int sig) {
  static const char kMsg[] =
      "\npgloc: interrupted: stopped before finishing; files already in "
      "place are complete (earlier results untouched), nothing half-written "
      "was left under an output name\n";
  // The staged run folder (<out>.tmp.<pid>) goes: the previous run stays.
  pgloc::RemoveStagedOutputsForSignal();
  ssize_t ignored = ::write(STDERR_FILENO, kMsg, sizeof(kMsg) - 1);
  (void)ignored;
  ::_exit(128 + sig);
}

std::vector<std::string> SplitCommas(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ',') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

bool ParseDoubles(const std::string& flag, const std::string& text,
                  std::vector<double>* out, pgloc::Status* error) {
  out->clear();
  for (const std::string& item : SplitCommas(text)) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0') {
      *error = pgloc::InvalidArgumentError("--" + flag + ": not a number: '" +
                                           item + "'");
      return false;
    }
    out->push_back(v);
  }
  return true;
}

int Fail(const pgloc::Status& s) {
  std::cerr << "pgloc: error: " << s.message() << "\n";
  return s.code() == pgloc::StatusCode::kInvalidArgument ? 1 : 2;
}

bool FillOptions(int argc, char** argv, pgloc::CommandOptions* o,
                 pgloc::Status* error) {
  o->data = SplitCommas(FLAGS_data);
  for (int i = 1; i < argc; ++i) o->data.push_back(argv[i]);
  o->out_dir = FLAGS_out;
  o->overwrite = FLAGS_overwrite;
  o->config_used =
      "# pgloc: the effective flags of this run (use with --flagfile)\n";
  std::vector<gflags::CommandLineFlagInfo> flags;
  gflags::GetAllFlags(&flags);
  for (const auto& f : flags) {
    // Only pgloc's own flags (not glog's or gflags' built-ins).
    if (f.filename.find("pgloc/main.cc") == std::string::npos) continue;
    o->config_used += "--" + f.name + "=" + f.current_value + "\n";
  }
  o->load.default_epx_m = FLAGS_default_epx_m;
  o->load.smartloc_variant = FLAGS_smartloc_variant;
  o->load.can_file = FLAGS_can;
  o->load.can_columns = FLAGS_can_columns;
  // `--gnss pseudorange` (issue 10's spelling) selects the GNSS input mode;
  // any other value is a GNSS log.
  const bool gnss_is_mode =
      FLAGS_gnss == "pseudorange" || FLAGS_gnss == "fixes";
  o->load.gnss_file = gnss_is_mode ? "" : FLAGS_gnss;
  o->load.gnss_columns = FLAGS_gnss_columns;
  o->load.truth_file = FLAGS_truth;
  o->load.truth_columns = FLAGS_truth_columns;
  o->load.vo_file = FLAGS_vo;
  if (FLAGS_bad_rows != "stop" && FLAGS_bad_rows != "skip") {
    *error = pgloc::InvalidArgumentError("--bad_rows must be stop or skip");
    return false;
  }
  o->load.bad_rows.skip = FLAGS_bad_rows == "skip";
  if (!FLAGS_manifest.empty()) {
    auto m = pgloc::ReadManifest(FLAGS_manifest, FLAGS_datasets);
    if (!m.ok()) {
      *error = m.status();
      return false;
    }
    o->manifest = *m;
  }
  if (o->data.empty() && !FLAGS_can.empty() && !o->load.gnss_file.empty()) {
    o->data.push_back("");  // a drive made only of --can/--gnss/--truth
  }
  pgloc::RunOptions& r = o->run;
  auto model = pgloc::ParseGraphModel(FLAGS_model);
  auto solver = pgloc::ParseSolverMethod(FLAGS_solver);
  auto init = pgloc::ParseInitMode(FLAGS_init);
  auto gate = pgloc::ParseGateMode(FLAGS_gate);
  for (const pgloc::Status* s :
       {&model.status(), &solver.status(), &init.status(), &gate.status()}) {
    if (!s->ok()) {
      *error = *s;
      return false;
    }
  }
  auto mode = pgloc::ParseBackEnd(FLAGS_mode);
  if (!mode.ok()) {
    *error = mode.status();
    return false;
  }
  r.mode = *mode;
  r.hopping.window_m = FLAGS_window_m;
  r.hopping.batch_m = FLAGS_batch_m;
  r.hopping.kept_m = FLAGS_kept_m;
  r.hopping.fix_batch = FLAGS_hop_fix_batch;
  r.hopping.fix_start_node = FLAGS_hop_fix_start;
  r.hopping.max_iterations_per_update = FLAGS_hop_iterations;
  r.hopping.fix_start_position = FLAGS_hop_fix_start_position;
  r.hopping.start_heading_sigma_rad = FLAGS_hop_start_heading_sigma_rad;
  r.hopping.fix_gate_chi2 = FLAGS_hop_fix_gate_chi2;
  r.hopping.fix_gate_floor_m = FLAGS_hop_fix_gate_floor_m;
  r.hopping.fix_gate_drift_fraction = FLAGS_hop_fix_gate_drift_fraction;
  r.hopping.fix_gate_max_rejections = FLAGS_hop_fix_gate_max_rejections;
  r.hopping.fix_gate_warmup_fixes = FLAGS_hop_fix_gate_warmup_fixes;
  r.hopping.lost_check_s = FLAGS_hop_lost_check_s;
  r.hopping.lost_chi2 = FLAGS_hop_lost_chi2;
  r.ekf.gate_chi2 = FLAGS_ekf_gate_chi2;
  auto gnss_input = pgloc::ParseGnssInput(
      FLAGS_gnss == "pseudorange" || FLAGS_gnss == "fixes" ? FLAGS_gnss
                                                           : FLAGS_gnss_input);
  auto pr_error = pgloc::ParsePseudorangeErrorModel(FLAGS_pr_error);
  for (const pgloc::Status* s : {&gnss_input.status(), &pr_error.status()}) {
    if (!s->ok()) {
      *error = *s;
      return false;
    }
  }
  r.gnss_input = *gnss_input;
  r.tight.error_model = *pr_error;
  r.tight.self_tune = FLAGS_pr_self_tune;
  r.tight.loss_scale = FLAGS_pr_loss_scale;
  r.tight.dcs_phi = FLAGS_pr_dcs_phi;
  r.tight.window_s = FLAGS_pr_window_s;
  r.tight.clock_walk_m_per_sqrt_s = FLAGS_pr_clock_walk;
  r.tight.drift_walk_mps_per_sqrt_s = FLAGS_pr_drift_walk;
  r.tight.height_walk_m_per_sqrt_s = FLAGS_pr_height_walk;
  r.tight.max_iterations_online = FLAGS_pr_iterations;
  r.tight.update_every_epochs = FLAGS_pr_update_every;
  r.pseudorange_sigma_scale = FLAGS_pr_sigma_scale;
  r.pseudorange_fde = FLAGS_pr_fde;
  r.tight.marginalize = FLAGS_pr_marginalize;
  r.tight.yaw_rate_bias = FLAGS_pr_yaw_rate_bias;
  r.tight.gate.enabled = FLAGS_pr_gate;
  r.tight.gate.chi2 = FLAGS_pr_gate_chi2;
  r.tight.gate.position_sigma_m = FLAGS_pr_gate_sigma;
  r.tight.gate.hold_s = FLAGS_pr_gate_hold_s;
  r.tight.gate_predict_clock = FLAGS_pr_gate_predict_clock;
  r.tight.gate_time_differenced = FLAGS_pr_gate_differenced;
  r.tight.outlier_weight = FLAGS_pr_outlier_weight;
  r.tight.outlier_sigma_m = FLAGS_pr_outlier_sigma;
  r.tight.online_self_tune_rounds = FLAGS_pr_online_rounds;
  r.tight.lock_los_share_min = FLAGS_pr_lock_los_share;
  r.tight.lock_check_s = FLAGS_pr_lock_check_s;
  r.tight.lost_check_s = FLAGS_pr_lost_check_s;
  r.tight.lost_chi2 = FLAGS_pr_lost_chi2;
  r.tight.mixture_memory_s = FLAGS_pr_mixture_memory_s;
  r.tight.online_nlos_prior_ranges = FLAGS_pr_nlos_prior_n;
  r.tight.output_lag_s = FLAGS_pr_output_lag_s;
  r.tight.persist_odds = FLAGS_pr_persist_odds;
  auto clock_model = pgloc::ParseClockModel(FLAGS_pr_clock_model);
  if (!clock_model.ok()) {
    *error = clock_model.status();
    return false;
  }
  r.tight.clock_model = *clock_model;
  r.tight.isb_sigma_m = FLAGS_pr_isb_sigma_m;
  r.tight.isb_sat_tie_sigma_m = FLAGS_pr_isb_sat_tie_sigma_m;
  r.tight.clock_step_sigma_m = FLAGS_pr_clock_step_sigma_m;
  r.tight.drift_step_sigma_mps = FLAGS_pr_drift_step_sigma_mps;
  auto mixture_tuning = pgloc::ParseMixtureTuning(FLAGS_pr_mixture_tuning);
  if (!mixture_tuning.ok()) {
    *error = mixture_tuning.status();
    return false;
  }
  r.tight.mixture_tuning = *mixture_tuning;
  r.tight.vbi.components = FLAGS_pr_mixture_components;
  r.tight.vbi.incremental = FLAGS_pr_mixture_incremental;
  r.tight.vbi.init_sigma_m = FLAGS_pr_vbi_init_sigma;
  r.tight.vbi.max_iterations = FLAGS_pr_vbi_iterations;
  r.tight.vbi.min_likelihood_change = FLAGS_pr_vbi_min_change;
  r.tight.vbi.max_components = FLAGS_pr_vbi_max_components;
  r.tight.vbi_in_sigmas = FLAGS_pr_vbi_in_sigmas;
  auto fold_rule = pgloc::ParseFoldRule(FLAGS_pr_fold);
  if (!fold_rule.ok()) {
    *error = fold_rule.status();
    return false;
  }
  r.tight.fold_rule = *fold_rule;
  r.tight.fold_chi2 = FLAGS_pr_fold_chi2;
  r.tight.fold_untrusted_weight = FLAGS_pr_fold_weight;
  r.tight.fold_information_scale = FLAGS_pr_fold_scale;
  for (const std::string& what : SplitCommas(FLAGS_pr_fold_out)) {
    bool* flag = what == "clock"    ? &r.tight.fold_out_clock
                 : what == "drift"  ? &r.tight.fold_out_drift
                 : what == "isb"    ? &r.tight.fold_out_isb
                 : what == "pose"   ? &r.tight.fold_out_pose
                 : what == "height" ? &r.tight.fold_out_height
                                    : nullptr;
    if (flag == nullptr) {
      *error =
          pgloc::InvalidArgumentError("--pr_fold_out: unknown state '" + what +
                                      "' (clock,drift,isb,pose,height)");
      return false;
    }
    *flag = true;
  }
  r.tight.fold_isb_walk_m_per_sqrt_s = FLAGS_pr_fold_isb_walk;
  auto window_start = pgloc::ParseWindowStart(FLAGS_hop_window_start);
  if (!window_start.ok()) {
    *error = window_start.status();
    return false;
  }
  r.hopping.window_start = *window_start;
  r.graph.model = *model;
  o->table4 = FLAGS_table4;
  if (o->table4 && !FLAGS_models.empty()) {
    *error =
        pgloc::InvalidArgumentError("--table4 and --models cannot be combined");
    return false;
  }
  for (const std::string& m : SplitCommas(FLAGS_models)) {
    auto parsed = pgloc::ParseGraphModel(m);
    if (!parsed.ok()) {
      *error = parsed.status();
      return false;
    }
    o->models.push_back(*parsed);
  }
  auto loss = pgloc::ParseLossKind(FLAGS_gnss_loss);
  if (!loss.ok()) {
    *error = loss.status();
    return false;
  }
  r.graph.gnss_loss = *loss;
  r.graph.gnss_loss_scale = FLAGS_gnss_loss_scale;
  r.graph.estimate_yaw_rate_bias = FLAGS_estimate_bias;
  r.graph.bias_segment_s = FLAGS_bias_segment_s;
  if (FLAGS_init_heading != "gnss_course" && FLAGS_init_heading != "odometry") {
    *error = pgloc::InvalidArgumentError(
        "--init_heading must be gnss_course or odometry");
    return false;
  }
  r.init_heading_from_gnss = FLAGS_init_heading == "gnss_course";
  r.graph.identity_information = FLAGS_identity_information;
  const auto node_start = pgloc::ParseGnssNodeStart(FLAGS_gnss_node_start);
  if (!node_start.ok()) {
    *error = node_start.status();
    return false;
  }
  r.graph.gnss_node_start = *node_start;
  r.graph.gnss_heading_information = FLAGS_gnss_heading_information;
  r.solver.method = *solver;
  r.solver.max_iterations = FLAGS_max_iterations;
  r.init = *init;
  r.multi_start = FLAGS_multi_start;
  r.solver.damping = FLAGS_gn_damping;
  r.gate.mode = *gate;
  r.gate.translation_threshold_m = FLAGS_gate_translation_m;
  r.gate.heading_threshold_deg = FLAGS_gate_heading_deg;
  r.gate.max_dt_s = FLAGS_gate_max_dt_s;
  r.odometry.node_distance_m = FLAGS_node_distance_m;
  r.odometry.node_heading_deg = FLAGS_node_heading_deg;
  r.odometry.drift_fraction = FLAGS_drift_fraction;
  r.odometry.drift_correlation_m = FLAGS_drift_correlation_m;
  r.odometry.yaw_drift_fraction = FLAGS_yaw_drift_fraction;
  r.odometry.yaw_rate_sigma_radps = FLAGS_yaw_rate_sigma_radps;
  r.odometry.yaw_correlation_s = FLAGS_yaw_correlation_s;
  r.odometry.standstill_information = FLAGS_standstill_information;
  auto source = pgloc::ParseOdometrySource(FLAGS_odometry);
  if (!source.ok()) {
    *error = source.status();
    return false;
  }
  r.odometry_source = *source;
  r.selector.max_translation_diff_m = FLAGS_vo_max_translation_diff_m;
  r.selector.max_translation_diff_fraction =
      FLAGS_vo_max_translation_diff_fraction;
  r.selector.max_yaw_diff_rad = FLAGS_vo_max_yaw_diff_deg * M_PI / 180.0;
  r.selector.hold_s = FLAGS_vo_hold_s;
  r.selector.min_inliers = FLAGS_vo_min_inliers;
  r.selector.vo_drift_fraction = FLAGS_vo_drift_fraction;
  r.selector.vo_yaw_sigma_rad_per_m =
      FLAGS_vo_yaw_sigma_deg_per_m * M_PI / 180.0;
  r.default_epx_m = FLAGS_default_epx_m;
  r.uere_m = FLAGS_uere_m;
  std::string why;
  if (!r.IsValid(&why)) {
    *error = pgloc::InvalidArgumentError(why);
    return false;
  }
  return true;
}

constexpr char kUsage[] =
    "pgloc <command> [flags]\n"
    "  run       --data DRIVE --out DIR [--model g1|g2|g3] [--solver gn|lm] "
    "...\n"
    "  eval      --data D1 [D2 ...] | --manifest F [--shard K/N] --out DIR\n"
    "  simulate  --suite paper|short --seed N --out DIR\n"
    "  regress   [--reference results/reference] [--update]\n"
    "  sweep     --w 500,1000 --b 5,40 [--l 500] [--shard K/N] --out DIR D1 "
    "[D2 ...]\n"
    "  merge     --out DIR SHARD_DIR1 SHARD_DIR2 ...  (sweep or eval "
    "shards)\n"
    "  render    --out DIR [--seed N] [--render_duration_s 75] "
    "[--render_truck]  (rendered stereo drive)\n"
    "  vo        --data DRIVE --out DIR   (stereo VO -> DIR/vo.csv; pgloc "
    "stereo/, EuRoC, KITTI raw)\n"
    "  bench     [--km 1,10,100] [--bench all|global|hopping|vo]\n"
    "  compare   --out DIR D1 [D2 ...] [--sim_canyon N]   (online variants, "
    "EKF, global "
    "optimum)\n"
    "Run 'pgloc <command> --help' for all flags; "
    "--flagfile=configs/paper.flags "
    "loads a preset.";

}  // namespace

int main(int argc, char** argv) {
  gflags::SetUsageMessage(kUsage);
  gflags::SetVersionString(pgloc::cli::VersionText());
  // Help, --version and a mistyped command or flag are answered before
  // gflags parses anything (its own help lists glog's flags too and exits 1).
  if (argc < 2) {
    pgloc::cli::PrintUsage(std::cerr);
    return 1;
  }
  const std::string command = argv[1];
  const auto& commands = pgloc::cli::Commands();
  auto is_command = [&](const std::string& c) {
    return std::find(commands.begin(), commands.end(), c) != commands.end();
  };
  if (command == "help" || command == "--help" || command == "-help" ||
      command == "-h" || command == "--helpfull") {
    if (argc > 2 && is_command(argv[2])) {
      pgloc::cli::PrintCommandHelp(argv[2], std::cout);
    } else {
      pgloc::cli::PrintUsage(std::cout);
    }
    return 0;
  }
  if (command == "version" || command == "--version" || command == "-version") {
    std::cout << pgloc::cli::VersionText() << "\n";
    return 0;
  }
  if (!is_command(command)) {
    std::string message =
        command[0] == '-'
            ? "the command comes first: pgloc <command> " + command + " ..."
            : "unknown command '" + command + "'";
    const std::string near = pgloc::SuggestName(command, commands);
    if (command[0] != '-' && !near.empty())
      message += "; did you mean '" + near + "'?";
    std::cerr << "pgloc: error: " << message << "\n\n";
    pgloc::cli::PrintUsage(std::cerr);
    return 1;
  }
  if (command != "sweep") {
    std::signal(SIGINT, OnInterrupt);
    std::signal(SIGTERM, OnInterrupt);
  }
  // Drop the sub-command so gflags sees only flags and operands.
  std::vector<char*> args(argv, argv + argc);
  args.erase(args.begin() + 1);
  int n = static_cast<int>(args.size());
  char** a = args.data();
  const pgloc::cli::Prescan prescan = pgloc::cli::ScanArgs(n, a, command);
  if (prescan.help) {
    pgloc::cli::PrintCommandHelp(command, std::cout);
    return 0;
  }
  if (prescan.version) {
    std::cout << pgloc::cli::VersionText() << "\n";
    return 0;
  }
  if (!prescan.error.empty()) {
    return Fail(pgloc::InvalidArgumentError(prescan.error));
  }
  gflags::ParseCommandLineFlags(&n, &a, true);
  // Every numeric flag in its documented range (also those a --flagfile
  // set): a value that would hang or exhaust memory stops here, exit 1.
  const std::string range_error = pgloc::cli::CheckFlagRanges();
  if (!range_error.empty()) {
    return Fail(pgloc::InvalidArgumentError(range_error));
  }

  if (command == "render") {
    if (FLAGS_out.empty())
      return Fail(pgloc::InvalidArgumentError("render needs --out DIR"));
    pgloc::StereoRenderOptions ro;
    ro.drive_duration_s = FLAGS_render_duration_s;
    ro.truck = FLAGS_render_truck;
    if (FLAGS_render_environment == "urban") {
      ro.environment = pgloc::Environment::kUrban;
    } else if (FLAGS_render_environment == "rural") {
      ro.environment = pgloc::Environment::kRural;
    } else if (FLAGS_render_environment == "highway") {
      ro.environment = pgloc::Environment::kHighway;
    } else {
      return Fail(pgloc::InvalidArgumentError(
          "--render_environment must be urban, rural or highway"));
    }
    auto frames = pgloc::WriteRenderedDrive(ro, FLAGS_seed, FLAGS_out);
    if (!frames.ok()) return Fail(frames.status());
    int truck = 0;
    for (const auto& f : *frames) truck += f.truck_active;
    std::cout << "rendered " << frames->size() << " stereo pairs (" << truck
              << " with the lorry ahead) into " << FLAGS_out << "/stereo/\n";
    return 0;
  }
  if (command == "vo") {
    pgloc::VoCommandOptions vo;
    vo.data = FLAGS_data;
    if (vo.data.empty() && n > 1) vo.data = a[1];
    vo.out_dir = FLAGS_out;
    vo.overwrite = FLAGS_overwrite;
    vo.max_frames = FLAGS_max_frames;
    vo.vo.num_threads = FLAGS_vo_threads;
    vo.vo.features.nms_n_px = FLAGS_vo_nms_px;
    vo.vo.features.response_threshold = FLAGS_vo_feature_threshold;
    vo.vo.matcher.bucket_size_px = FLAGS_vo_bucket_px;
    vo.vo.matcher.max_matches_per_bucket = FLAGS_vo_bucket_max;
    const pgloc::Status s = pgloc::VoCommand(vo, std::cout);
    if (!s.ok()) return Fail(s);
    return 0;
  }
  if (command == "simulate") {
    if (FLAGS_out.empty())
      return Fail(pgloc::InvalidArgumentError("simulate needs --out DIR"));
    std::vector<pgloc::DriveProfile> suite;
    if (FLAGS_suite == "paper") {
      suite = pgloc::PaperSuite();
    } else if (FLAGS_suite == "short") {
      suite = pgloc::ShortSuite();
    } else if (FLAGS_suite == "km") {  // one drive per --km length
      std::vector<double> km;
      pgloc::Status error;
      if (!ParseDoubles("km", FLAGS_km, &km, &error)) return Fail(error);
      const std::string bad = pgloc::cli::CheckListRange("km", km, "km");
      if (!bad.empty()) return Fail(pgloc::InvalidArgumentError(bad));
      for (double k : km) suite.push_back(pgloc::KmDriveProfile(k));
    } else {
      return Fail(
          pgloc::InvalidArgumentError("unknown --suite " + FLAGS_suite));
    }
    const pgloc::StatusOr<pgloc::SimCar> car = pgloc::ParseSimCar(FLAGS_car);
    if (!car.ok()) return Fail(car.status());
    std::vector<std::string> dirs;
    const pgloc::Status s = pgloc::WriteSuite(
        suite, pgloc::SimOptionsForCar(*car), FLAGS_seed, FLAGS_out, &dirs);
    if (!s.ok()) return Fail(s);
    for (const auto& d : dirs) std::cout << d << "\n";
    return 0;
  }
  pgloc::CommandOptions options;
  pgloc::Status error;
  if (!FillOptions(n, a, &options, &error)) return Fail(error);
  if (!options.manifest.file.empty()) {
    if (command != "eval" && command != "sweep")
      return Fail(pgloc::InvalidArgumentError(
          "--manifest is for eval and sweep (merge joins their shards)"));
    if (!options.data.empty())
      return Fail(pgloc::InvalidArgumentError(
          "--manifest and --data (or drive arguments) cannot be combined: "
          "the manifest names the drives"));
  }
  if (command == "eval" &&
      (std::sscanf(FLAGS_shard.c_str(), "%d/%d", &options.shard_index,
                   &options.shard_count) != 2 ||
       options.shard_count < 1 || options.shard_index < 1 ||
       options.shard_index > options.shard_count)) {
    return Fail(pgloc::InvalidArgumentError(
        "--shard must be K/N with 1 <= K <= N, e.g. 2/8"));
  }
  pgloc::CommandResult result;
  if (command == "run") {
    result = FLAGS_stream ? pgloc::StreamRunCommand(options, std::cout)
                          : pgloc::RunCommand(options, std::cout);
  } else if (command == "regress") {
    pgloc::RegressOptions ro;
    ro.reference_dir = FLAGS_reference;
    ro.datasets_dir = FLAGS_datasets;
    ro.update = FLAGS_update;
    ro.seed = FLAGS_seed;
    ro.run = options.run;
    ro.load = options.load;
    ro.tolerance.relative = FLAGS_tolerance_rel;
    ro.tolerance.absolute_m = FLAGS_tolerance_abs_m;
    bool passed = false;
    result = pgloc::RegressCommand(ro, std::cout, &passed);
    if (!result.status.ok()) return Fail(result.status);
    if (!passed && !ro.update) {
      std::cerr << "pgloc: regress FAILED: positioning got worse or changed "
                   "(table above)\n";
      return 4;
    }
    return 0;
  } else if (command == "sweep") {
    pgloc::SweepOptions sw;
    if (!ParseDoubles("w", FLAGS_w, &sw.window_m, &error) ||
        !ParseDoubles("b", FLAGS_b, &sw.batch_m, &error) ||
        !ParseDoubles("l", FLAGS_l, &sw.kept_m, &error)) {
      return Fail(error);
    }
    for (const auto& [flag, values] :
         {std::pair<const char*, const std::vector<double>*>{"w", &sw.window_m},
          {"b", &sw.batch_m},
          {"l", &sw.kept_m}}) {
      const std::string bad = pgloc::cli::CheckListRange(flag, *values, flag);
      if (!bad.empty()) return Fail(pgloc::InvalidArgumentError(bad));
    }
    sw.jobs = FLAGS_jobs;
    sw.progress = ::isatty(STDERR_FILENO) != 0;
    sw.cancel = &g_cancel;
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    if (std::sscanf(FLAGS_shard.c_str(), "%d/%d", &sw.shard_index,
                    &sw.shard_count) != 2) {
      return Fail(pgloc::InvalidArgumentError("--shard must be K/N, e.g. 2/8"));
    }
    if (std::sscanf(FLAGS_drive_shard.c_str(), "%d/%d", &sw.drive_shard_index,
                    &sw.drive_shard_count) != 2) {
      return Fail(
          pgloc::InvalidArgumentError("--drive_shard must be K/N, e.g. 2/8"));
    }
    result = pgloc::SweepCommand(options, sw, std::cout);
    if (g_signal != 0) {
      std::cerr << "pgloc: interrupted: "
                << (result.status.ok() ? std::string("sweep stopped")
                                       : result.status.message())
                << "\n";
      return 128 + g_signal;
    }
  } else if (command == "bench") {
    pgloc::BenchOptions bo;
    if (!ParseDoubles("km", FLAGS_km, &bo.km, &error)) return Fail(error);
    const std::string bad_km = pgloc::cli::CheckListRange("km", bo.km, "km");
    if (!bad_km.empty()) return Fail(pgloc::InvalidArgumentError(bad_km));
    if (FLAGS_bench != "all" && FLAGS_bench != "global" &&
        FLAGS_bench != "hopping" && FLAGS_bench != "vo") {
      return Fail(pgloc::InvalidArgumentError(
          "--bench must be all, global, hopping or vo"));
    }
    bo.global = FLAGS_bench == "all" || FLAGS_bench == "global";
    bo.hopping = FLAGS_bench == "all" || FLAGS_bench == "hopping";
    bo.vo = FLAGS_bench == "all" || FLAGS_bench == "vo";
    bo.seed = FLAGS_seed;
    result = pgloc::BenchCommand(bo, options.run, std::cout);
  } else if (command == "compare") {
    options.sim_canyon_drives = FLAGS_sim_canyon;
    options.sim_seed = FLAGS_seed;
    result = pgloc::CompareCommand(options, std::cout);
  } else if (command == "merge") {
    result = pgloc::MergeCommand(options.data, options.out_dir, std::cout);
  } else if (command == "eval") {
    result = pgloc::EvalCommand(options, std::cout, nullptr);
  } else {
    std::cerr << "pgloc: unknown command '" << command << "'\n"
              << kUsage << "\n";
    return 1;
  }
  if (!result.status.ok()) return Fail(result.status);
  if (!result.all_converged) {
    std::cerr << "pgloc: warning: the solver did not converge on every drive "
                 "(see metrics.json)\n";
    return 3;
  }
  return 0;
}
