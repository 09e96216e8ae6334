// Tightly-coupled GNSS back ends (issue 10, `--gnss pseudorange`): every
// pseudorange is a residual on the vehicle node of its epoch
// (solve/pseudorange_cost.h), with per-epoch states for the ellipsoidal
// height and one receiver clock per constellation, linked from epoch to
// epoch by a clock-drift model (a drift state shared by the systems, random
// walks on clocks, drift and height). The pose graph's odometry edges and
// bias states are used as they are; the graph carries no GNSS edges in this
// mode (every model G1/G2/G3 then reduces to the odometry chain, the node at
// each epoch playing the part of G2's GNSS node with a rigid identity edge).
//
//   - Global: every epoch, Levenberg-Marquardt (Ceres) to convergence; with
//     the max-mixture and self_tune, the mixture is refitted by EM on the
//     residuals and the problem solved again (self_tune_rounds times).
//   - Online (sliding window, the way libRSF runs): at each epoch, the
//     epochs of the last window_s seconds and the vehicle nodes between them
//     are optimised for up to max_iterations_online LM iterations, warm
//     started; the window's oldest node is held at its estimate (the
//     paper's copy-and-fix, section 6.1) once the start node has left the
//     window, or (marginalize) the factors of the states that left are
//     folded into a dense prior (solve/marginalization.h). The mixture is
//     refitted on the window's residuals after each update, for the next
//     one: causal. Online pose = estimate right after the node's arrival was
//     processed, as in the hopping window. The window is one persistent own
//     Gauss-Newton (gauss_newton.h's generic states and factors, the hopping
//     window's engine) for the whole drive: states and factors enter as
//     their epoch does and leave with the window's start, no problem is
//     built per update.
#ifndef PGLOC_SOLVE_TIGHT_COUPLING_H_
#define PGLOC_SOLVE_TIGHT_COUPLING_H_

#include <string>
#include <vector>

#include "common/pose2.h"
#include "common/range.h"
#include "common/status.h"
#include "gnss/nlos_mixture.h"
#include "gnss/range_gate.h"
#include "gnss/vbi_mixture.h"
#include "graph/pose_graph.h"
#include "graph/pseudorange_inputs.h"
#include "solve/hopping_window.h"
#include "solve/solver.h"

namespace pgloc {

enum class PseudorangeErrorModel {
  kGaussian,    // r = e / sigma
  kHuber,       // Huber kernel, width loss_scale sigmas
  kCauchy,      // Cauchy kernel, scale loss_scale sigmas
  kDcs,         // dynamic covariance scaling, phi = dcs_phi
  kMaxMixture,  // LOS / NLOS max-mixture (gnss/nlos_mixture.h)
  // The same mixture as a max-sum-mixture: its exact -log p as a sum of
  // squares (solve/factors/max_sum_mixture_pseudorange_factor.h).
  kMaxSumMixture,
};
// The two mixture models (self-tuned by EM, a Cauchy stage first).
inline bool IsMixtureModel(PseudorangeErrorModel model) {
  return model == PseudorangeErrorModel::kMaxMixture ||
         model == PseudorangeErrorModel::kMaxSumMixture;
}
StatusOr<PseudorangeErrorModel> ParsePseudorangeErrorModel(
    const std::string& text);  // gaussian|huber|cauchy|dcs|mixture|msm
std::string PseudorangeErrorModelName(PseudorangeErrorModel model);

// Receiver clock states (TightOptions::clock_model).
enum class ClockModel {
  // One clock per constellation per epoch, linked from epoch to epoch
  // through a drift shared by the systems (random walks per sqrt(s)).
  kPerSystem,
  // libRSF's model (issue 18, third attempt): one receiver clock per epoch
  // shared by all systems, one constant inter-system bias per non-reference
  // system for the whole drive (zero-mean prior, never marginalised or
  // fixed: solve/factors/inter_system_bias_factor.h), and a constant-drift
  // link per epoch step with per-step sigmas (not scaled by dt).
  kIsb,
  // kIsb, but each GLONASS satellite has its own constant bias state (the
  // same 50 m prior), not one for the system: GLONASS transmits on one
  // frequency per satellite (FDMA), and a receiver's code delay differs by
  // frequency (inter-frequency bias, metres), so one system bias leaves a
  // per-satellite constant error that the window's prior carries (README,
  // issue 18 fifth attempt: the carried ISB cost RTKLIB its episodes).
  // TightReport::isb_m keys such a state 10000 * system + sat_id.
  kIsbPerSatellite,
};
StatusOr<ClockModel> ParseClockModel(
    const std::string& text);  // per_system|isb|isb_sat
std::string ClockModelName(ClockModel model);
// How the mixture models are self-tuned (issue 18, third attempt).
enum class MixtureTuning {
  kEm,   // the LOS / NLOS pair by EM (gnss/nlos_mixture.h)
  kVbi,  // K free components by variational Bayes (gnss/vbi_mixture.h)
};
StatusOr<MixtureTuning> ParseMixtureTuning(const std::string& text);  // em|vbi
std::string MixtureTuningName(MixtureTuning tuning);

// Which ranges leaving the online window the slide folds into its prior
// (TightOptions::fold_rule; issue 18, fifth attempt, "marginalise only what
// is trusted").
enum class FoldRule {
  kAll,   // every one (the fold before the fifth attempt)
  kLos,   // those the mixture's best component at the estimate calls LOS
  kChi2,  // those whose squared whitened LOS residual is <= fold_chi2
};
StatusOr<FoldRule> ParseFoldRule(const std::string& text);  // all|los|chi2
std::string FoldRuleName(FoldRule rule);
// Whether a leaving range is trusted under `rule`: its error e = observed -
// predicted at the window's estimate [m], its LOS sigma [m], the bound on
// (e / sigma)^2 [-], and whether the mixture's best component for it is the
// LOS one.
bool TrustedForFold(FoldRule rule, double chi2, double error_m,
                    double los_sigma_m, bool best_is_los);

struct TightOptions {
  PseudorangeErrorModel error_model = PseudorangeErrorModel::kMaxMixture;
  double loss_scale = 3.0;  // Huber / Cauchy scale, sigmas of e [-]
  double dcs_phi = 1.0;     // DCS phi on the squared whitened residual [-]
  // Start of the mixture's parameters; with self_tune refitted by EM.
  NlosMixture mixture;
  bool self_tune = true;
  NlosFitOptions fit;
  // kVbi: the mixture is `vbi`'s K components in metres, refitted where EM
  // would be (libRSF's msm_vbi_full(_inc), gnss/vbi_mixture.h); the Cauchy
  // stage and the range gate keep `mixture`'s LOS sigma.
  MixtureTuning mixture_tuning = MixtureTuning::kEm;
  VbiMixtureOptions vbi;
  // kVbi: fit the components to e / sigma_i and scale them by each range's
  // sigma (MixtureState::components_in_sigmas), keeping the C/N0 weighting
  // that the EM mixture's LOS sigma has; false: libRSF's, in metres.
  bool vbi_in_sigmas = false;
  int self_tune_rounds = 3;  // global: refit-and-solve rounds [-]
  // Receiver clock model (a temperature-compensated crystal, typical of
  // automotive receivers): white frequency noise on each system's clock and
  // a random walk of the shared drift.
  double clock_walk_m_per_sqrt_s = 0.5;    // sigma_c [m / sqrt(s)]
  double drift_walk_mps_per_sqrt_s = 0.3;  // [m/s / sqrt(s)]
  // Height: libRSF's odometry holds the vertical speed to 0 +- 0.03 m/s per
  // ~0.2 s epoch, i.e. a height walk of ~0.013 m/sqrt(s) (a road changes
  // height slowly). Measured (README, issue 18 fourth attempt): with 0.3
  // the window's free height takes up the reflected groups' error.
  double height_walk_m_per_sqrt_s = 0.013;  // vertical motion [m / sqrt(s)]
  double height_prior_sigma_m = 30.0;       // first epoch around its guess [m]
  // The clock model; with kIsb the walks above apply to the height only and
  // the clock / drift links use the per-step sigmas below. The reference
  // system (no ISB state) is GPS if the drive has GPS ranges, else the
  // lowest system id present.
  // kIsb since issue 18's fourth attempt (measured there, README).
  ClockModel clock_model = ClockModel::kIsb;
  // libRSF's ISB prior is N(0, 0.5 m); measured (README, issue 18 third
  // attempt) 50 m: a receiver's GLONASS - GPS bias is tens of metres
  // (smartLoc's estimate -4 / -8 m, the simulator's up to +-30 m), and a
  // tight zero prior pulls a short copy-and-fix window's ISB towards 0
  // (sim canyon-01 online RMSE 10.73 m with 0.5 m, 3.21 m with 50 m).
  double isb_sigma_m = 50.0;  // zero-mean ISB prior [m], [1e-3, 1e4]
  // kIsbPerSatellite, hierarchical (issue 18, eighth attempt): > 0 gives
  // GLONASS one system bias b (the isb_sigma_m prior) and each satellite s
  // an offset from it, b_s = b + o_s, with a zero-mean prior of this sigma
  // on o_s: 0 = off (independent b_s, each with the isb_sigma_m prior);
  // small = kIsb. The offsets are separate states (not b_s tied to b by a
  // stiff prior on b_s - b): with such a tie the window's damped
  // Gauss-Newton, whose damping is lambda x diag(H), barely moves b and
  // all b_s together (their diagonal is ~1/sigma^2, the curvature of that
  // common move only the ranges'), so within --pr_iterations the bias
  // stays near its start (README). [m], [0, 1e3]
  double isb_sat_tie_sigma_m = 0.0;
  double clock_step_sigma_m = 0.1;     // c_k+1 - c_k - d_k dt [m], [1e-6, 1e4]
  double drift_step_sigma_mps = 0.01;  // d_k+1 - d_k [m/s], [1e-6, 1e3]
  // Online: window length, LM iterations per update, and an update at every
  // update_every-th epoch (nodes in between are dead-reckoned).
  // Measured on smartLoc Berlin (the only pseudorange drive here), online
  // RMSE: 10 s 9.9 m, 20 s 13.6 m, 30 s 12.6 m (RTKLIB variant 9.1, 11.3,
  // 10.6 m).
  double window_s = 10.0;         // [s]
  int max_iterations_online = 3;  // [iterations]
  int update_every_epochs = 1;    // [epochs]
  // Online start: heading prior on the start node (the pose is free: the
  // ranges place it) [rad].
  double start_heading_sigma_rad = 0.2;
  // Online, max-mixture: the Cauchy first stage (solve/pseudorange_cost.h,
  // MixtureState) runs while the start is in the window and after this long
  // without an update [s].
  double reacquire_gap_s = 5.0;
  // Online: fold the factors of the states leaving the window into a dense
  // Gaussian prior on what they touch (Schur complement) instead of holding
  // the window's oldest node fixed (copy-and-fix). On since issue 18's
  // fourth attempt: with the isb clock, the stiff height and no yaw-rate bias
  // states it is what libRSF does (its ablation: +15 m RMSE without).
  bool marginalize = true;
  // Yaw-rate bias states in the graph of a tightly-coupled run. Off since
  // issue 18's fourth attempt: a per-segment bias in the tight window lets
  // a reflected group bend the heading (measured, README); libRSF has none.
  // With true, --estimate_bias decides, as for fixes.
  bool yaw_rate_bias = false;
  // Online: the range-level odometry gate (gnss/range_gate.h) on each
  // epoch's ranges before they enter the window, once the window has
  // settled (gate_settle_s after the first epoch) and while updates come
  // without a reacquire gap. The clock is the drift model's prediction
  // (gate_predict_clock) or each system's median offset.
  RangeGateOptions gate;
  double gate_settle_s = 10.0;     // [s], [0, 3600]
  bool gate_predict_clock = true;  // else the per-system median offset
  // Gate the range change since the last epoch instead (the drift removed
  // by each system's median), against the odometry's predicted motion.
  bool gate_time_differenced = false;
  // Online, max-mixture: weight and sigma of a fixed broad third component
  // (solve/factors/max_mixture_pseudorange_factor.h, MixtureState); weight
  // 0 = the two-component mixture. The global solve keeps two.
  double outlier_weight = 0.0;     // [-], [0, 0.5]
  double outlier_sigma_m = 100.0;  // [m], [1, 1e4]
  // Online, mixtures: refit-and-solve rounds per update (1: one solve, then
  // the refit for the next update). With rounds > 1 the mixture is also
  // refitted right after the Cauchy stage, as the global solve does; with
  // window_s covering the drive this is the global solve on the epochs up to
  // t, i.e. the causal bound of issue 18.
  int online_self_tune_rounds = 1;  // [-], [1, 20]
  // Online, mixtures: lock-loss detection. After an update, if the share of
  // the newest lock_check_s of ranges whose best component is LOS falls
  // below lock_los_share_min, the Cauchy stage and the mixture's rounds run
  // again from the update's solution (re-acquisition). 0 = off.
  double lock_los_share_min = 0.0;  // [-], [0, 1]
  double lock_check_s = 2.0;        // [s], [0, 3600]
  // Online: restart when lost (the window's lock-in). The window can settle
  // tens of metres off (started on a reflected fix, or pulled by a reflected
  // group) and stay there: its marginalised prior holds the wrong place, and
  // the self-tuned mixture explains the good ranges as reflected. The check
  // is against the receiver's own memoryless fixes (the robust SPP, with
  // their sigma): if, at every fix for lost_check_s, the window's newest
  // pose lies outside the fix's lost_chi2 ellipse (2 dof), the window is
  // restarted at that fix, as at the start (prior dropped, mixture back at
  // its start, Cauchy stage, the heading kept with the start heading
  // prior). lost_check_s is longer than a reflection episode (10-20 s, the
  // issue's and the simulator's), so an episode that pulls the fixes does
  // not restart a window that holds; lost_chi2 is the 99 % bound of the
  // loose window's fix gate and the EKF's gate. Measured (README, issue 18
  // eighth attempt): on 40 simulated canyon drives it restarts 2-3 and
  // takes the online mean RMSE from 18.2 to 13.8 m, no drive worse; on
  // smartLoc and the gate it never fires. 0 = off.
  double lost_check_s = 20.0;  // [s], [0, 3600]
  double lost_chi2 = 9.21;     // [-], [1, 1e4]: chi-square 2 dof, 99 %
  // Online, mixtures: the window's refit (EM or VB) also takes the ranges
  // that left the window in the last mixture_memory_s seconds, with their
  // errors as they left (the window's estimate then), so the mixture is
  // fitted on more than 10 s of ranges and is slower to lock onto what the
  // window's own error makes of a handful of them. Measured (README, issue
  // 18 ninth attempt), 30 s: the 40 canyon drives' online mean / median RMSE
  // 13.78 / 12.85 -> 12.85 / 12.11 m, smartLoc RTKLIB 5.49 -> 4.67 m but
  // plain 6.36 -> 7.35 m: off. 0 = the window only. [s], [0, 3600]
  double mixture_memory_s = 0.0;
  // Online, EM mixture: the window's refit is MAP-EM with a conjugate
  // prior on the NLOS component worth this many ranges at the start
  // mixture's NLOS mean and sigma (`mixture`, to which a restart returns;
  // NlosFitOptions::nlos_prior_ranges). The ML fit on a 10 s window
  // collapses the NLOS component onto LOS noise when few ranges are
  // reflected (measured on the 40 canyon drives: sigma at the 2 m floor in
  // 82 % of updates, 28 % of LOS ranges called NLOS, 43 % of reflected ones
  // found; the global fit has mean 31, sigma 11 m); the prior holds it
  // broad then and fades when a group of reflected ranges gives it
  // members: with 1, 93 % of the reflected ranges found and 5 % of the LOS
  // ones called NLOS while the window is within 10 m. Measured, 1 (0.5):
  // canyon online mean / median RMSE 13.78 / 12.85 -> 12.41 / 8.65 m
  // (12.44 / 8.73), smartLoc plain 6.36 -> 6.12 (6.06), RTKLIB 5.49 -> 5.61
  // (5.53), but the gate's canyon-02 online 4.67 -> 5.65 (5.41): off.
  // 0 = ML (the fit before). [-], [0, 1e3]
  double online_nlos_prior_ranges = 0.0;
  // Online: the pose saved after an update is the window's estimate of the
  // latest node at least output_lag_s old, carried to the newest node by the
  // raw odometry (causal: both are known at t). The newest ranges then
  // correct the lagged node (a smoother's estimate) but do not pull the
  // window's free end, where the mixture's classification is weakest (issue
  // 18's causal bound). 0 = the newest node's estimate.
  double output_lag_s = 0.0;  // [s], [0, 3600]
  // Online, msm: per-satellite persistence. NLOS is time-correlated, so a
  // range whose satellite was classified LOS at the previous epoch enters
  // with its LOS : NLOS prior odds multiplied by persist_odds, one classified
  // NLOS divided by it. 1 = off (the mixture's weight for every range).
  double persist_odds = 1.0;  // [-], [1, 1e6]
  // Online, marginalize (issue 18, fifth attempt): a slide folds the ranges
  // that leave the window at its current estimate, and a reflected range
  // the mixture has not yet recognised makes the prior confidently wrong.
  // So each leaving range is classified first (FoldRule, TrustedForFold):
  // trusted ones are folded as they are, the others with their cost times
  // fold_untrusted_weight (0: left out of the fold, their information lost
  // rather than made wrong). Odometry, clock, drift and height links are
  // always folded. kAll = the fold of the fourth attempt.
  FoldRule fold_rule = FoldRule::kAll;
  double fold_chi2 = 9.0;  // kChi2: bound on (e / sigma)^2 [-], [0.1, 1e4]
  double fold_untrusted_weight = 0.0;  // [-], [0, 1]
  // Diagnostic: every factor folded (not the previous prior, which is folded
  // again) enters with its cost times this, so in the linear limit the
  // prior's information is scaled by it; 1 = the plain fold.
  double fold_information_scale = 1.0;  // [-], [1e-3, 1e3]
  // Diagnostic: the receiver clock, the drift and / or the ISB states
  // integrated out of each new prior, so it carries only the rest (poses,
  // heights, bias nodes) from the past; all three: as copy-and-fix carries
  // only the oldest pose and height.
  bool fold_out_clock = false;
  bool fold_out_drift = false;
  bool fold_out_isb = false;
  // The poses and / or heights too (issue 18, eighth attempt: a prior that
  // keeps only the ISB's memory).
  bool fold_out_pose = false;
  bool fold_out_height = false;
  // A random walk on the inter-system biases of the prior (kIsb): at each
  // slide, the ISB's part of the prior gets the variance walk^2 x the time
  // the window's start moved, so what the past ranges say about it fades
  // (an ISB is constant in the window; a GLONASS inter-frequency bias per
  // satellite makes one drive-long ISB only approximately constant).
  // 0 = the constant ISB of the fourth attempt [m / sqrt(s)], [0, 100].
  double fold_isb_walk_m_per_sqrt_s = 0.0;
  bool IsValid(std::string* error) const;
};

// Valid ranges of TightOptions' fields (IsValid, the command line, --help).
struct TightRanges {
  static constexpr ValueRange loss_scale{0.1, 100.0, "sigma"};
  static constexpr ValueRange dcs_phi{0.01, 1e4, ""};
  static constexpr ValueRange clock_walk_m_per_sqrt_s{1e-6, 1e4, "m/sqrt(s)"};
  static constexpr ValueRange drift_walk_mps_per_sqrt_s{1e-6, 1e3,
                                                        "m/s/sqrt(s)"};
  static constexpr ValueRange height_walk_m_per_sqrt_s{1e-6, 1e3, "m/sqrt(s)"};
  static constexpr ValueRange window_s{1.0, 3600.0, "s"};
  static constexpr ValueRange max_iterations_online{1.0, 100.0, ""};
  static constexpr ValueRange update_every_epochs{1.0, 3600.0, ""};
  static constexpr ValueRange outlier_weight{0.0, 0.5, ""};
  static constexpr ValueRange outlier_sigma_m{1.0, 1e4, "m"};
  static constexpr ValueRange online_self_tune_rounds{1.0, 20.0, ""};
  static constexpr ValueRange lock_los_share_min{0.0, 1.0, ""};
  static constexpr ValueRange lock_check_s{0.0, 3600.0, "s"};
  static constexpr ValueRange lost_check_s{0.0, 3600.0, "s"};
  static constexpr ValueRange lost_chi2{1.0, 1e4, ""};
  static constexpr ValueRange mixture_memory_s{0.0, 3600.0, "s"};
  static constexpr ValueRange online_nlos_prior_ranges{0.0, 1e3, ""};
  static constexpr ValueRange output_lag_s{0.0, 3600.0, "s"};
  static constexpr ValueRange persist_odds{1.0, 1e6, ""};
  static constexpr ValueRange isb_sigma_m{1e-3, 1e4, "m"};
  static constexpr ValueRange isb_sat_tie_sigma_m{0.0, 1e3, "m"};
  static constexpr ValueRange clock_step_sigma_m{1e-6, 1e4, "m"};
  static constexpr ValueRange drift_step_sigma_mps{1e-6, 1e3, "m/s"};
  static constexpr ValueRange mixture_components{1.0, 10.0, ""};
  static constexpr ValueRange vbi_init_sigma_m{0.01, 1e4, "m"};
  static constexpr ValueRange fold_chi2{0.1, 1e4, ""};
  static constexpr ValueRange fold_untrusted_weight{0.0, 1.0, ""};
  static constexpr ValueRange fold_information_scale{1e-3, 1e3, ""};
  static constexpr ValueRange fold_isb_walk_m_per_sqrt_s{0.0, 100.0,
                                                         "m/sqrt(s)"};
};

// Per-epoch estimates besides the pose.
struct TightEpochState {
  double height_m = 0.0;
  double drift_mps = 0.0;
  // (system, c dt [m]); with ClockModel::kIsb each system's clock is the
  // receiver clock plus its ISB.
  std::vector<std::pair<int, double>> clock_m;
};

struct TightReport {
  int epochs = 0;
  int ranges = 0;
  // Max-mixture: share of ranges whose best component is NLOS at the final
  // (global) / last-update (online) state [-].
  double nlos_share = 0.0;
  NlosMixture mixture;  // as fitted (or as given without self_tune)
  // kVbi: the fitted components (component 0 the LOS one) [m].
  std::vector<MixtureComponent> components;
  std::vector<TightEpochState> states;
  // ClockModel::kIsb: (system, inter-system bias [m]) of each non-reference
  // system present, and the reference system; empty / -1 otherwise
  // (kIsbPerSatellite: GLONASS keyed 10000 * system + sat_id; with
  // isb_sat_tie_sigma_m also the system's b under its own key, and each
  // satellite's b_s = b + o_s).
  std::vector<std::pair<int, double>> isb_m;
  int isb_reference_system = -1;
  // Final e = observed - predicted of every range, epoch order [m].
  std::vector<double> residual_m;
  RangeGateCounts gate;  // online: what the range gate did
  int lock_losses = 0;   // online: re-acquisitions (lock_los_share_min)
  int restarts = 0;      // online: restarts at a fix (lost_check_s)
  // Online, marginalize: ranges folded into the prior as trusted, and the
  // untrusted ones left out or down-weighted (TightOptions::fold_rule).
  int fold_trusted = 0;
  int fold_untrusted = 0;
};

// Global: optimises every free node of `graph` and the epoch states.
SolverReport SolveTightGlobal(const PseudorangeInputs& inputs,
                              const TightOptions& options,
                              const SolverOptions& solver, PoseGraph* graph,
                              TightReport* report);

// ReferenceFix (solve/hopping_window.h): a receiver fix the online window
// checks itself against (TightOptions::lost_check_s).

// Online sliding window from vehicle `start_vehicle`, started at
// `start_pose` (position free, heading prior). Fills the HoppingResult's
// online / window_final / in_graph, update timings (iteration_s), updates
// and iterations. `fixes` (time ordered; may be empty) are what
// lost_check_s checks the window against.
HoppingResult RunTightOnline(const PoseGraph& graph,
                             const PseudorangeInputs& inputs, int start_vehicle,
                             const Pose2& start_pose,
                             const TightOptions& options, TightReport* report,
                             const std::vector<ReferenceFix>& fixes = {});

}  // namespace pgloc

#endif  // PGLOC_SOLVE_TIGHT_COUPLING_H_
