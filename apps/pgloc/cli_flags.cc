#include "cli_flags.h"

#include <gflags/gflags.h>

#include <cmath>
#include <cstdlib>
#include <optional>
#include <sstream>

#include "commands/cli.h"
#include "filter/ekf.h"
#include "gnss/gate.h"
#include "graph/pose_graph.h"
#include "odometry/odometry.h"
#include "odometry/source_selector.h"
#include "pipeline/pipeline.h"
#include "solve/hopping_window.h"
#include "solve/solver.h"
#include "solve/tight_coupling.h"

#ifndef PGLOC_VERSION
#define PGLOC_VERSION "unknown"
#endif
#ifndef PGLOC_GIT_DESCRIBE
#define PGLOC_GIT_DESCRIBE "unknown"
#endif

namespace pgloc::cli {
namespace {

// Topics in the order help shows them.
const char* const kInput = "Input";
const char* const kOutput = "Output";
const char* const kBackEnd = "Back end and solver";
const char* const kGraph = "Graph model";
const char* const kOdometry = "Odometry and VO selection";
const char* const kGate = "Gate";
const char* const kHopping = "Hopping window (--mode hopping)";
const char* const kTight = "Tightly coupled (--gnss pseudorange)";
const char* const kEval = "Evaluation";
const char* const kSweep = "Sweep";
const char* const kRegress = "Regression gate";
const char* const kSimulate = "Simulation and benchmarks";
const char* const kVo = "Stereo VO";
const char* const kRender = "Render";
const char* const kOther = "Other";

// Commands that take the run options (RunOptions, LoadOptions).
#define RUNLIKE "run eval sweep compare regress bench "

struct FlagDoc {
  const char* name;
  const char* topic;
  const char* commands;  // space-separated; "*" = every command
  std::optional<ValueRange> range;
};

ValueRange Int(double min, double max) { return ValueRange{min, max, ""}; }

const std::vector<FlagDoc>& Docs() {
  using O = OdometryRanges;
  using S = SelectorRanges;
  using T = TightRanges;
  using H = HoppingRanges;
  static const std::vector<FlagDoc> docs = {
      {"data", kInput, "run eval sweep compare vo", std::nullopt},
      {"can", kInput, RUNLIKE, std::nullopt},
      {"can_columns", kInput, RUNLIKE, std::nullopt},
      {"gnss", kInput, RUNLIKE, std::nullopt},
      {"gnss_columns", kInput, RUNLIKE, std::nullopt},
      {"truth", kInput, RUNLIKE, std::nullopt},
      {"truth_columns", kInput, RUNLIKE, std::nullopt},
      {"vo", kInput, RUNLIKE, std::nullopt},
      {"smartloc_variant", kInput, RUNLIKE, std::nullopt},
      {"default_epx_m", kInput, RUNLIKE, RunRanges::default_epx_m},
      {"bad_rows", kInput, RUNLIKE, std::nullopt},
      {"gnss_input", kInput, RUNLIKE, std::nullopt},
      {"out", kOutput, "run eval sweep compare merge simulate render vo",
       std::nullopt},
      {"overwrite", kOutput, "run eval vo", std::nullopt},
      {"stream", kOutput, "run", std::nullopt},
      {"mode", kBackEnd, RUNLIKE, std::nullopt},
      {"solver", kBackEnd, RUNLIKE, std::nullopt},
      {"max_iterations", kBackEnd, RUNLIKE, SolverRanges::max_iterations},
      {"init", kBackEnd, RUNLIKE, std::nullopt},
      {"init_heading", kBackEnd, RUNLIKE, std::nullopt},
      {"ekf_gate_chi2", kBackEnd, RUNLIKE, EkfRanges::gate_chi2},
      {"model", kGraph, RUNLIKE, std::nullopt},
      {"gnss_loss", kGraph, RUNLIKE, std::nullopt},
      {"gnss_loss_scale", kGraph, RUNLIKE, GraphRanges::gnss_loss_scale},
      {"estimate_bias", kGraph, RUNLIKE, std::nullopt},
      {"bias_segment_s", kGraph, RUNLIKE, GraphRanges::bias_segment_s},
      {"identity_information", kGraph, RUNLIKE,
       GraphRanges::identity_information},
      {"gnss_node_start", kGraph, RUNLIKE, std::nullopt},
      {"gnss_heading_information", kGraph, RUNLIKE,
       GraphRanges::gnss_heading_information},
      {"node_distance_m", kOdometry, RUNLIKE, O::node_distance_m},
      {"node_heading_deg", kOdometry, RUNLIKE, O::node_heading_deg},
      {"drift_fraction", kOdometry, RUNLIKE, O::drift_fraction},
      {"drift_correlation_m", kOdometry, RUNLIKE, O::drift_correlation_m},
      {"yaw_drift_fraction", kOdometry, RUNLIKE, O::yaw_drift_fraction},
      {"yaw_rate_sigma_radps", kOdometry, RUNLIKE, O::yaw_rate_sigma_radps},
      {"yaw_correlation_s", kOdometry, RUNLIKE, O::yaw_correlation_s},
      {"standstill_information", kOdometry, RUNLIKE, O::standstill_information},
      {"odometry", kOdometry, RUNLIKE, std::nullopt},
      {"vo_max_translation_diff_m", kOdometry, RUNLIKE,
       S::max_translation_diff_m},
      {"vo_max_translation_diff_fraction", kOdometry, RUNLIKE,
       S::max_translation_diff_fraction},
      {"vo_max_yaw_diff_deg", kOdometry, RUNLIKE, S::max_yaw_diff_deg},
      {"vo_hold_s", kOdometry, RUNLIKE, S::hold_s},
      {"vo_min_inliers", kOdometry, RUNLIKE, S::min_inliers},
      {"vo_drift_fraction", kOdometry, RUNLIKE, S::vo_drift_fraction},
      {"vo_yaw_sigma_deg_per_m", kOdometry, RUNLIKE, S::vo_yaw_sigma_deg_per_m},
      {"gate", kGate, RUNLIKE, std::nullopt},
      {"gate_translation_m", kGate, RUNLIKE,
       GateRanges::translation_threshold_m},
      {"gate_heading_deg", kGate, RUNLIKE, GateRanges::heading_threshold_deg},
      {"gate_max_dt_s", kGate, RUNLIKE, GateRanges::max_dt_s},
      {"window_m", kHopping, RUNLIKE, H::window_m},
      {"batch_m", kHopping, RUNLIKE, H::batch_m},
      {"kept_m", kHopping, RUNLIKE, H::kept_m},
      {"hop_fix_start", kHopping, RUNLIKE, std::nullopt},
      {"hop_fix_batch", kHopping, RUNLIKE, H::fix_batch},
      {"hop_window_start", kHopping, RUNLIKE, std::nullopt},
      {"hop_iterations", kHopping, RUNLIKE, H::max_iterations_per_update},
      {"hop_fix_start_position", kHopping, RUNLIKE, std::nullopt},
      {"hop_start_heading_sigma_rad", kHopping, RUNLIKE,
       H::start_heading_sigma_rad},
      {"hop_fix_gate_chi2", kHopping, RUNLIKE, H::fix_gate_chi2},
      {"hop_fix_gate_floor_m", kHopping, RUNLIKE, H::fix_gate_floor_m},
      {"hop_fix_gate_drift_fraction", kHopping, RUNLIKE,
       H::fix_gate_drift_fraction},
      {"hop_fix_gate_max_rejections", kHopping, RUNLIKE,
       H::fix_gate_max_rejections},
      {"hop_fix_gate_warmup_fixes", kHopping, RUNLIKE,
       H::fix_gate_warmup_fixes},
      {"hop_lost_check_s", kHopping, RUNLIKE, H::lost_check_s},
      {"hop_lost_chi2", kHopping, RUNLIKE, H::lost_chi2},
      {"pr_error", kTight, RUNLIKE, std::nullopt},
      {"pr_self_tune", kTight, RUNLIKE, std::nullopt},
      {"pr_loss_scale", kTight, RUNLIKE, T::loss_scale},
      {"pr_dcs_phi", kTight, RUNLIKE, T::dcs_phi},
      {"pr_sigma_scale", kTight, RUNLIKE, RunRanges::pseudorange_sigma_scale},
      {"pr_clock_walk", kTight, RUNLIKE, T::clock_walk_m_per_sqrt_s},
      {"pr_drift_walk", kTight, RUNLIKE, T::drift_walk_mps_per_sqrt_s},
      {"pr_height_walk", kTight, RUNLIKE, T::height_walk_m_per_sqrt_s},
      {"pr_fde", kTight, RUNLIKE, std::nullopt},
      {"pr_marginalize", kTight, RUNLIKE, std::nullopt},
      {"pr_yaw_rate_bias", kTight, RUNLIKE, std::nullopt},
      {"pr_window_s", kTight, RUNLIKE, T::window_s},
      {"pr_iterations", kTight, RUNLIKE, T::max_iterations_online},
      {"pr_update_every", kTight, RUNLIKE, T::update_every_epochs},
      {"pr_gate", kTight, RUNLIKE, std::nullopt},
      {"pr_gate_chi2", kTight, RUNLIKE, RangeGateRanges::chi2},
      {"pr_gate_sigma", kTight, RUNLIKE, RangeGateRanges::position_sigma_m},
      {"pr_gate_hold_s", kTight, RUNLIKE, RangeGateRanges::hold_s},
      {"pr_gate_predict_clock", kTight, RUNLIKE, std::nullopt},
      {"pr_gate_differenced", kTight, RUNLIKE, std::nullopt},
      {"pr_outlier_weight", kTight, RUNLIKE, T::outlier_weight},
      {"pr_outlier_sigma", kTight, RUNLIKE, T::outlier_sigma_m},
      {"pr_online_rounds", kTight, RUNLIKE, T::online_self_tune_rounds},
      {"pr_lock_los_share", kTight, RUNLIKE, T::lock_los_share_min},
      {"pr_lock_check_s", kTight, RUNLIKE, T::lock_check_s},
      {"pr_lost_check_s", kTight, RUNLIKE, T::lost_check_s},
      {"pr_lost_chi2", kTight, RUNLIKE, T::lost_chi2},
      {"pr_mixture_memory_s", kTight, RUNLIKE, T::mixture_memory_s},
      {"pr_nlos_prior_n", kTight, RUNLIKE, T::online_nlos_prior_ranges},
      {"pr_output_lag_s", kTight, RUNLIKE, T::output_lag_s},
      {"pr_persist_odds", kTight, RUNLIKE, T::persist_odds},
      {"pr_clock_model", kTight, RUNLIKE, std::nullopt},
      {"pr_isb_sigma_m", kTight, RUNLIKE, T::isb_sigma_m},
      {"pr_isb_sat_tie_sigma_m", kTight, RUNLIKE, T::isb_sat_tie_sigma_m},
      {"pr_clock_step_sigma_m", kTight, RUNLIKE, T::clock_step_sigma_m},
      {"pr_drift_step_sigma_mps", kTight, RUNLIKE, T::drift_step_sigma_mps},
      {"pr_mixture_tuning", kTight, RUNLIKE, std::nullopt},
      {"pr_mixture_components", kTight, RUNLIKE, T::mixture_components},
      {"pr_mixture_incremental", kTight, RUNLIKE, std::nullopt},
      {"pr_vbi_init_sigma", kTight, RUNLIKE, T::vbi_init_sigma_m},
      {"pr_vbi_iterations", kTight, RUNLIKE, VbiMixtureRanges::max_iterations},
      {"pr_vbi_min_change", kTight, RUNLIKE,
       VbiMixtureRanges::min_likelihood_change},
      {"pr_vbi_max_components", kTight, RUNLIKE,
       VbiMixtureRanges::max_components},
      {"pr_vbi_in_sigmas", kTight, RUNLIKE, std::nullopt},
      {"pr_fold", kTight, RUNLIKE, std::nullopt},
      {"pr_fold_chi2", kTight, RUNLIKE, T::fold_chi2},
      {"pr_fold_weight", kTight, RUNLIKE, T::fold_untrusted_weight},
      {"pr_fold_scale", kTight, RUNLIKE, T::fold_information_scale},
      {"pr_fold_out", kTight, RUNLIKE, std::nullopt},
      {"pr_fold_isb_walk", kTight, RUNLIKE, T::fold_isb_walk_m_per_sqrt_s},
      {"models", kEval, "eval", std::nullopt},
      {"table4", kEval, "eval", std::nullopt},
      {"w", kSweep, "sweep", H::window_m},
      {"b", kSweep, "sweep", H::batch_m},
      {"l", kSweep, "sweep", H::kept_m},
      {"jobs", kSweep, "sweep", Int(0, 1024)},
      {"shard", kSweep, "sweep eval", std::nullopt},
      {"drive_shard", kSweep, "sweep", std::nullopt},
      {"manifest", kEval, "eval sweep", std::nullopt},
      {"reference", kRegress, "regress", std::nullopt},
      {"datasets", kRegress, "regress eval sweep", std::nullopt},
      {"update", kRegress, "regress", std::nullopt},
      {"tolerance_rel", kRegress, "regress", ValueRange{0.0, 1.0, ""}},
      {"tolerance_abs_m", kRegress, "regress", ValueRange{0.0, 1000.0, "m"}},
      {"suite", kSimulate, "simulate", std::nullopt},
      {"seed", kSimulate, "simulate regress render bench compare",
       std::nullopt},
      {"sim_canyon", kSimulate, "compare", Int(0, 1000)},
      {"km", kSimulate, "simulate bench", ValueRange{0.01, 10000.0, "km"}},
      {"bench", kSimulate, "bench", std::nullopt},
      {"vo_threads", kVo, "vo", Int(1, 2)},
      {"vo_nms_px", kVo, "vo", ValueRange{1, 20, "px"}},
      {"vo_feature_threshold", kVo, "vo", Int(1, 1e6)},
      {"vo_bucket_px", kVo, "vo", ValueRange{0, 4000, "px"}},
      {"vo_bucket_max", kVo, "vo", Int(0, 1e5)},
      {"max_frames", kVo, "vo", Int(0, 1e9)},
      {"render_duration_s", kRender, "render", ValueRange{1, 1800, "s"}},
      {"render_truck", kRender, "render", std::nullopt},
      {"render_environment", kRender, "render", std::nullopt},
  };
  return docs;
}

const FlagDoc* FindDoc(const std::string& name) {
  for (const FlagDoc& d : Docs())
    if (name == d.name) return &d;
  return nullptr;
}

bool ForCommand(const FlagDoc& d, const std::string& command) {
  if (std::string(d.commands) == "*") return true;
  std::istringstream in(d.commands);
  std::string c;
  while (in >> c)
    if (c == command) return true;
  return false;
}

// pgloc's own flags (not glog's or gflags' built-ins), in definition order
// within main.cc as gflags lists them (alphabetical).
std::vector<gflags::CommandLineFlagInfo> PglocFlags() {
  std::vector<gflags::CommandLineFlagInfo> all, own;
  gflags::GetAllFlags(&all);
  for (const auto& f : all)
    if (f.filename.find("pgloc/main.cc") != std::string::npos) own.push_back(f);
  return own;
}

struct CommandInfo {
  const char* name;
  const char* usage;
  const char* purpose;
};

const std::vector<CommandInfo>& CommandInfos() {
  static const std::vector<CommandInfo> infos = {
      {"run", "run --data DRIVE [--out DIR] [flags]",
       "one drive through the graph (offline, or online with --mode "
       "hopping), into a run folder"},
      {"eval",
       "eval --data D1 [D2 ...] | --manifest F [--shard K/N] --out DIR "
       "[--models g1,g2,g3]",
       "several drives (and models), one table"},
      {"simulate", "simulate --suite paper|short|km [--seed N] --out DIR",
       "simulated drives in the pgloc v1 format"},
      {"regress", "regress [--reference results/reference] [--update]",
       "the regression gate: every metric against the reference"},
      {"sweep",
       "sweep --w 500,1000 --b 5,40 [--l 500] [--shard K/N] --out "
       "DIR D1 [D2 ...] | --manifest F",
       "the hopping window's (w, b, l) grid over drives"},
      {"merge", "merge --out DIR SHARD_DIR1 SHARD_DIR2 ...",
       "sweep or eval shards into one table"},
      {"render", "render --out DIR [--seed N] [--render_duration_s 75]",
       "a rendered stereo drive"},
      {"vo", "vo --data DRIVE --out DIR",
       "stereo VO -> DIR/vo.csv (pgloc stereo/, EuRoC, KITTI raw)"},
      {"bench", "bench [--km 1,10,100] [--bench all|global|hopping|vo]",
       "timing on simulated drives"},
      {"compare", "compare --out DIR D1 [D2 ...] [--sim_canyon N]",
       "online variants, the EKF and the global optimum"},
  };
  return infos;
}

}  // namespace

const std::vector<std::string>& Commands() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& c : CommandInfos()) n.push_back(c.name);
    return n;
  }();
  return names;
}

Prescan ScanArgs(int n, char** args, const std::string& command) {
  Prescan p;
  std::vector<std::string> candidates;
  for (const auto& f : PglocFlags()) candidates.push_back(f.name);
  candidates.push_back("flagfile");
  candidates.push_back("version");
  candidates.push_back("help");
  for (int i = 1; i < n; ++i) {
    const std::string arg = args[i];
    if (arg == "--") break;  // operands only from here
    if (arg.size() < 2 || arg[0] != '-') continue;
    std::string name = arg.substr(arg[1] == '-' ? 2 : 1);
    const size_t eq = name.find('=');
    const bool has_value = eq != std::string::npos;
    if (has_value) name = name.substr(0, eq);
    if (name == "help" || name == "h" || name == "helpfull" ||
        name == "helpshort" || name == "?") {
      p.help = true;
      continue;
    }
    if (name == "version") {
      p.version = true;
      continue;
    }
    gflags::CommandLineFlagInfo info;
    if (gflags::GetCommandLineFlagInfo(name.c_str(), &info)) {
      // A non-bool flag without "=" takes the next argument as its value.
      if (!has_value && info.type != "bool") ++i;
      continue;
    }
    if (name.size() > 2 && name.compare(0, 2, "no") == 0 &&
        gflags::GetCommandLineFlagInfo(name.substr(2).c_str(), &info) &&
        info.type == "bool") {
      continue;
    }
    if (p.error.empty()) {
      p.error = "unknown flag --" + name;
      const std::string near = SuggestName(name, candidates);
      if (!near.empty()) p.error += "; did you mean --" + near + "?";
      p.error += " ('pgloc " + command + " --help' lists the flags of " +
                 command + ")";
    }
  }
  return p;
}

void PrintUsage(std::ostream& out) {
  out << "pgloc: vehicle positioning by pose-graph optimisation ("
      << VersionText() << ")\n\nusage: pgloc <command> [flags]\n\n";
  for (const CommandInfo& c : CommandInfos()) {
    std::string line = std::string("  ") + c.name;
    line.resize(12, ' ');
    out << line << c.purpose << "\n";
  }
  out << "\n'pgloc <command> --help' lists a command's flags by topic; "
         "--flagfile=configs/paper.flags loads a preset; pgloc --version.\n";
}

void PrintCommandHelp(const std::string& command, std::ostream& out) {
  for (const CommandInfo& c : CommandInfos()) {
    if (command != c.name) continue;
    out << "pgloc " << c.name << ": " << c.purpose << "\nusage: pgloc "
        << c.usage << "\n\n";
  }
  std::vector<FlagHelp> flags;
  for (const auto& f : PglocFlags()) {
    const FlagDoc* d = FindDoc(f.name);
    if (d != nullptr && !ForCommand(*d, command)) continue;
    FlagHelp h;
    h.name = f.name;
    h.type = f.type;
    h.default_value = f.default_value;
    h.description = f.description;
    h.topic = d != nullptr ? d->topic : kOther;
    if (d != nullptr) h.range = d->range;
    flags.push_back(h);
  }
  // Table order within a topic (gflags lists alphabetically); unlisted
  // flags ("Other") stay alphabetical after them.
  std::vector<FlagHelp> ordered;
  for (const FlagDoc& d : Docs())
    for (const FlagHelp& h : flags)
      if (h.name == d.name) ordered.push_back(h);
  for (const FlagHelp& h : flags)
    if (FindDoc(h.name) == nullptr) ordered.push_back(h);
  out << FormatFlagHelp(ordered, {kInput, kOutput, kBackEnd, kGraph, kOdometry,
                                  kGate, kHopping, kTight, kEval, kSweep,
                                  kRegress, kSimulate, kVo, kRender, kOther});
  out << "\nAlso: --flagfile=FILE (a preset, e.g. configs/paper.flags), "
         "--version, --help.\n";
}

std::string VersionText() {
  return std::string("pgloc ") + PGLOC_VERSION + " (git " + PGLOC_GIT_DESCRIBE +
         ")";
}

std::string CheckFlagRanges() {
  for (const FlagDoc& d : Docs()) {
    if (!d.range) continue;
    gflags::CommandLineFlagInfo info;
    if (!gflags::GetCommandLineFlagInfo(d.name, &info)) continue;
    if (info.type == "string") continue;  // lists: CheckListRange
    char* end = nullptr;
    const double v = std::strtod(info.current_value.c_str(), &end);
    const std::string e = FlagRangeError(d.name, v, *d.range);
    if (!e.empty()) return e;
  }
  return "";
}

std::string CheckListRange(const std::string& flag,
                           const std::vector<double>& values,
                           const std::string& range_of) {
  const FlagDoc* d = FindDoc(range_of);
  if (d == nullptr || !d->range) return "";
  for (double v : values) {
    const std::string e = FlagRangeError(flag, v, *d->range);
    if (!e.empty()) return e;
  }
  return "";
}

}  // namespace pgloc::cli
