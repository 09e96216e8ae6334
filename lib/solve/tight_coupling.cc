#include "solve/tight_coupling.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <memory>
#include <optional>
#include <type_traits>
#include <unordered_map>

#include "graph/pose_graph.h"
#include "solve/ceres_problem.h"
#include "solve/factors/clock_drift_factor.h"
#include "solve/factors/dcs_loss.h"
#include "solve/factors/edge_factor.h"
#include "solve/factors/inter_system_bias_factor.h"
#include "solve/factors/max_mixture_pseudorange_factor.h"
#include "solve/factors/max_sum_mixture_pseudorange_factor.h"
#include "solve/factors/odometry_bias_factor.h"
#include "solve/factors/pose_prior_factor.h"
#include "solve/factors/pseudorange_factor.h"
#include "solve/factors/relative_pose_factor.h"
#include "solve/factors/scalar_difference_factor.h"
#include "solve/factors/scalar_prior_factor.h"
#include "solve/gauss_newton.h"
#include "solve/marginalization.h"
#include "solve/pose2_manifold.h"

namespace pgloc {

StatusOr<PseudorangeErrorModel> ParsePseudorangeErrorModel(
    const std::string& text) {
  if (text == "gaussian") return PseudorangeErrorModel::kGaussian;
  if (text == "huber") return PseudorangeErrorModel::kHuber;
  if (text == "cauchy") return PseudorangeErrorModel::kCauchy;
  if (text == "dcs") return PseudorangeErrorModel::kDcs;
  if (text == "mixture") return PseudorangeErrorModel::kMaxMixture;
  if (text == "msm") return PseudorangeErrorModel::kMaxSumMixture;
  return InvalidArgumentError("unknown pseudorange error model '" + text +
                              "' (gaussian|huber|cauchy|dcs|mixture|msm)");
}

std::string PseudorangeErrorModelName(PseudorangeErrorModel model) {
  switch (model) {
    case PseudorangeErrorModel::kGaussian:
      return "gaussian";
    case PseudorangeErrorModel::kHuber:
      return "huber";
    case PseudorangeErrorModel::kCauchy:
      return "cauchy";
    case PseudorangeErrorModel::kDcs:
      return "dcs";
    case PseudorangeErrorModel::kMaxMixture:
      return "mixture";
    case PseudorangeErrorModel::kMaxSumMixture:
      return "msm";
  }
  return "?";
}

StatusOr<ClockModel> ParseClockModel(const std::string& text) {
  if (text == "per_system") return ClockModel::kPerSystem;
  if (text == "isb") return ClockModel::kIsb;
  if (text == "isb_sat") return ClockModel::kIsbPerSatellite;
  return InvalidArgumentError("unknown clock model '" + text +
                              "' (per_system|isb|isb_sat)");
}

std::string ClockModelName(ClockModel model) {
  switch (model) {
    case ClockModel::kPerSystem:
      return "per_system";
    case ClockModel::kIsb:
      return "isb";
    case ClockModel::kIsbPerSatellite:
      return "isb_sat";
  }
  return "?";
}

StatusOr<MixtureTuning> ParseMixtureTuning(const std::string& text) {
  if (text == "em") return MixtureTuning::kEm;
  if (text == "vbi") return MixtureTuning::kVbi;
  return InvalidArgumentError("unknown mixture tuning '" + text + "' (em|vbi)");
}

std::string MixtureTuningName(MixtureTuning tuning) {
  return tuning == MixtureTuning::kVbi ? "vbi" : "em";
}

StatusOr<FoldRule> ParseFoldRule(const std::string& text) {
  if (text == "all") return FoldRule::kAll;
  if (text == "los") return FoldRule::kLos;
  if (text == "chi2") return FoldRule::kChi2;
  return InvalidArgumentError("unknown fold rule '" + text +
                              "' (all|los|chi2)");
}

std::string FoldRuleName(FoldRule rule) {
  switch (rule) {
    case FoldRule::kAll:
      return "all";
    case FoldRule::kLos:
      return "los";
    case FoldRule::kChi2:
      return "chi2";
  }
  return "?";
}

bool TrustedForFold(FoldRule rule, double chi2, double error_m,
                    double los_sigma_m, bool best_is_los) {
  switch (rule) {
    case FoldRule::kAll:
      return true;
    case FoldRule::kLos:
      return best_is_los;
    case FoldRule::kChi2: {
      const double u = error_m / los_sigma_m;
      return u * u <= chi2;
    }
  }
  return true;
}

bool TightOptions::IsValid(std::string* error) const {
  auto bad = [&](const std::string& what) {
    if (error) *error = "pseudorange options: " + what;
    return false;
  };
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  using R = TightRanges;
  std::string range_error;
  if (!CheckRange("loss_scale", loss_scale, R::loss_scale, &range_error) ||
      !CheckRange("dcs_phi", dcs_phi, R::dcs_phi, &range_error) ||
      !CheckRange("clock_walk_m_per_sqrt_s", clock_walk_m_per_sqrt_s,
                  R::clock_walk_m_per_sqrt_s, &range_error) ||
      !CheckRange("drift_walk_mps_per_sqrt_s", drift_walk_mps_per_sqrt_s,
                  R::drift_walk_mps_per_sqrt_s, &range_error) ||
      !CheckRange("height_walk_m_per_sqrt_s", height_walk_m_per_sqrt_s,
                  R::height_walk_m_per_sqrt_s, &range_error) ||
      !CheckRange("window_s", window_s, R::window_s, &range_error) ||
      !CheckRange("max_iterations_online", max_iterations_online,
                  R::max_iterations_online, &range_error) ||
      !CheckRange("update_every_epochs", update_every_epochs,
                  R::update_every_epochs, &range_error)) {
    return bad(range_error);
  }
  std::string why;
  if (!mixture.IsValid(&why)) return bad(why);
  if (!vbi.IsValid(&why)) return bad(why);
  if (self_tune_rounds < 1) return bad("self_tune_rounds must be >= 1");
  if (!positive(clock_walk_m_per_sqrt_s))
    return bad("clock_walk_m_per_sqrt_s must be > 0");
  if (!positive(drift_walk_mps_per_sqrt_s))
    return bad("drift_walk_mps_per_sqrt_s must be > 0");
  if (!positive(height_walk_m_per_sqrt_s))
    return bad("height_walk_m_per_sqrt_s must be > 0");
  if (!positive(height_prior_sigma_m))
    return bad("height_prior_sigma_m must be > 0");
  if (!positive(window_s)) return bad("window_s must be > 0");
  if (max_iterations_online < 1)
    return bad("max_iterations_online must be >= 1");
  if (update_every_epochs < 1) return bad("update_every_epochs must be >= 1");
  if (!positive(reacquire_gap_s)) return bad("reacquire_gap_s must be > 0");
  if (!positive(start_heading_sigma_rad))
    return bad("start_heading_sigma_rad must be > 0");
  if (!gate.IsValid(&why)) return bad(why);
  if (!(gate_settle_s >= 0.0 && gate_settle_s <= 3600.0))
    return bad("gate_settle_s must be in [0, 3600] s");
  if (!CheckRange("outlier_weight", outlier_weight, R::outlier_weight,
                  &range_error) ||
      !CheckRange("outlier_sigma_m", outlier_sigma_m, R::outlier_sigma_m,
                  &range_error) ||
      !CheckRange("online_self_tune_rounds", online_self_tune_rounds,
                  R::online_self_tune_rounds, &range_error) ||
      !CheckRange("lock_los_share_min", lock_los_share_min,
                  R::lock_los_share_min, &range_error) ||
      !CheckRange("lock_check_s", lock_check_s, R::lock_check_s,
                  &range_error) ||
      !CheckRange("lost_check_s", lost_check_s, R::lost_check_s,
                  &range_error) ||
      !CheckRange("lost_chi2", lost_chi2, R::lost_chi2, &range_error) ||
      !CheckRange("mixture_memory_s", mixture_memory_s, R::mixture_memory_s,
                  &range_error) ||
      !CheckRange("online_nlos_prior_ranges", online_nlos_prior_ranges,
                  R::online_nlos_prior_ranges, &range_error) ||
      !CheckRange("output_lag_s", output_lag_s, R::output_lag_s,
                  &range_error) ||
      !CheckRange("persist_odds", persist_odds, R::persist_odds,
                  &range_error) ||
      !CheckRange("isb_sigma_m", isb_sigma_m, R::isb_sigma_m, &range_error) ||
      !CheckRange("isb_sat_tie_sigma_m", isb_sat_tie_sigma_m,
                  R::isb_sat_tie_sigma_m, &range_error) ||
      !CheckRange("clock_step_sigma_m", clock_step_sigma_m,
                  R::clock_step_sigma_m, &range_error) ||
      !CheckRange("drift_step_sigma_mps", drift_step_sigma_mps,
                  R::drift_step_sigma_mps, &range_error) ||
      !CheckRange("fold_chi2", fold_chi2, R::fold_chi2, &range_error) ||
      !CheckRange("fold_untrusted_weight", fold_untrusted_weight,
                  R::fold_untrusted_weight, &range_error) ||
      !CheckRange("fold_information_scale", fold_information_scale,
                  R::fold_information_scale, &range_error) ||
      !CheckRange("fold_isb_walk_m_per_sqrt_s", fold_isb_walk_m_per_sqrt_s,
                  R::fold_isb_walk_m_per_sqrt_s, &range_error))
    return bad(range_error);
  if (isb_sat_tie_sigma_m > 0.0 && clock_model != ClockModel::kIsbPerSatellite)
    return bad("isb_sat_tie_sigma_m > 0 needs clock_model isb_sat");
  return true;
}

namespace {

// TightOptions::mixture_memory_s: a range that left the online window, its
// time, and its error and sigma as it left.
struct LeftRange {
  double t_s = 0.0;
  double error_m = 0.0;
  double sigma_m = 0.0;
};

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
      .count();
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

class TightWindow;  // the online window (below)

// Parameter blocks of the epoch states and the residual set-up shared by the
// global and the online back ends. Poses live in a CeresProblemState over
// the whole graph; epoch states in vectors sized once (stable addresses).
class TightProblem {
 public:
  TightProblem(const PoseGraph& graph, const PseudorangeInputs& inputs,
               const TightOptions& options)
      : graph_(graph), in_(inputs), o_(options), vbi_(options.vbi) {
    mixture_.mixture = options.mixture;
    mixture_.robust_scale = options.loss_scale;
    mixture_.components_in_sigmas = options.vbi_in_sigmas;
    if (UseVbi()) mixture_.components = vbi_.mixture();
    InitCeresBlocks(graph, &poses_);
    const size_t n = inputs.epochs.size();
    height_.resize(n);
    drift_.assign(n, 0.0);
    clock_.resize(n);
    geometry_.resize(n);
    rejected_.resize(n);
    los_odds_.resize(n);
    isb_mode_ = options.clock_model == ClockModel::kIsb ||
                options.clock_model == ClockModel::kIsbPerSatellite;
    isb_per_satellite_ = options.clock_model == ClockModel::kIsbPerSatellite;
    isb_tied_ = isb_per_satellite_ && options.isb_sat_tie_sigma_m > 0.0;
    if (isb_mode_) {
      // The reference system: GPS if present, else the lowest id; one ISB
      // state for each other system (sized once: stable addresses).
      std::vector<int> systems;
      for (const auto& ep : inputs.epochs)
        for (const auto& m : ep.ranges)
          if (std::find(systems.begin(), systems.end(), m.system) ==
              systems.end())
            systems.push_back(m.system);
      std::sort(systems.begin(), systems.end());
      if (!systems.empty()) {
        reference_system_ = std::find(systems.begin(), systems.end(),
                                      kGpsSystem) != systems.end()
                                ? kGpsSystem
                                : systems.front();
      }
      std::vector<int> keys;
      for (const auto& ep : inputs.epochs)
        for (const auto& m : ep.ranges)
          if (m.system != reference_system_) {
            keys.push_back(IsbKey(m));
            // isb_sat_tie_sigma_m: the system bias b as well.
            if (isb_tied_) keys.push_back(m.system);
          }
      std::sort(keys.begin(), keys.end());
      keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
      for (int key : keys) isb_.push_back({key, 0.0});
      isb_initialised_.assign(isb_.size(), false);
    }
    for (size_t k = 0; k < n; ++k) {
      const PseudorangeEpochInputs& ep = inputs.epochs[k];
      height_[k] = ep.height_guess_m;
      for (const auto& m : ep.ranges) {
        geometry_[k].push_back(PseudorangeGeometry::Make(ep, m, poses_.shift));
        rejected_[k].push_back(false);
        los_odds_[k].push_back(1.0);
        // kIsb: the one receiver clock, keyed by the reference system.
        const int key = isb_mode_ ? reference_system_ : m.system;
        bool known = false;
        for (const auto& [s, c] : clock_[k]) known = known || s == key;
        if (!known) clock_[k].push_back({key, 0.0});
      }
    }
  }

  double* Pose(int vehicle) {
    return poses_.blocks[graph_.vehicle_nodes[vehicle]].data();
  }
  CeresProblemState* poses() { return &poses_; }
  MixtureState* mixture() { return &mixture_; }

  // The clock state a range of `system` at epoch k sits on (kIsb: the
  // receiver clock, its ISB added by the factor).
  double* Clock(size_t k, int system) {
    const int key = isb_mode_ ? reference_system_ : system;
    for (auto& [s, c] : clock_[k])
      if (s == key) return &c;
    LOG(FATAL) << "no clock state for system " << system;
    return nullptr;
  }
  // kIsb: the ISB state key of a range: its system, or (kIsbPerSatellite,
  // GLONASS) 10000 * system + sat_id.
  int IsbKey(const PseudorangeMeasurement& m) const {
    return isb_per_satellite_ && m.system == kGlonassSystem
               ? 10000 * m.system + m.sat_id
               : m.system;
  }
  // kIsb: the ISB state of a range; null for the reference system or in
  // the per-system model.
  double* Isb(const PseudorangeMeasurement& m) {
    const int key = IsbKey(m);
    for (auto& [s, b] : isb_)
      if (s == key) return &b;
    return nullptr;
  }
  // isb_sat_tie_sigma_m: the system bias b a GLONASS range adds to its
  // satellite's offset (Isb(m)); null otherwise.
  double* IsbSystem(const PseudorangeMeasurement& m) {
    if (!isb_tied_ || IsbKey(m) == m.system) return nullptr;
    for (auto& [s, b] : isb_)
      if (s == m.system) return &b;
    return nullptr;
  }
  // What a range adds to the receiver clock: its ISB (and system bias).
  double RangeBias(const PseudorangeMeasurement& m) {
    const double* isb = Isb(m);
    const double* sys = IsbSystem(m);
    return (isb ? *isb : 0.0) + (sys ? *sys : 0.0);
  }
  bool IsIsbState(const double* p) const {
    return !isb_.empty() && p >= &isb_.front().second &&
           p <= &isb_.back().second;
  }

  // Range error e at the current state [m]; with gain, |de/d(east, north)|.
  double Error(size_t k, size_t i, double* gain = nullptr) {
    const PseudorangeMeasurement& m = in_.epochs[k].ranges[i];
    double de_dl[3];
    const double clock = *Clock(k, m.system) + RangeBias(m);
    const double e =
        geometry_[k][i].Error(Pose(in_.epochs[k].vehicle), &height_[k], &clock,
                              gain ? de_dl : nullptr);
    if (gain) *gain = std::hypot(de_dl[0], de_dl[1]);
    return e;
  }

  // The clock of `system` at epoch k (kIsb: receiver clock + ISB), or none
  // if k has no range of it.
  std::optional<double> FindClock(size_t k, int system) const {
    if (isb_mode_) {
      // kIsbPerSatellite: the mean bias of the system's ranges at k.
      int n = 0;
      double b = 0.0;
      for (const auto& m : in_.epochs[k].ranges) {
        if (m.system != system) continue;
        ++n;
        const int key = IsbKey(m);
        for (const auto& [s, v] : isb_)
          if (s == key) b += v;
        if (isb_tied_ && key != m.system)
          for (const auto& [s, v] : isb_)
            if (s == m.system) b += v;
      }
      if (n == 0 || clock_[k].empty()) return std::nullopt;
      return clock_[k].front().second + b / n;
    }
    for (const auto& [s, c] : clock_[k])
      if (s == system) return c;
    return std::nullopt;
  }
  // Range i of epoch k stays out of the window (the online range gate).
  void Reject(size_t k, size_t i, bool rejected) { rejected_[k][i] = rejected; }
  // msm: range i of epoch k's LOS prior odds factor (persist_odds).
  void SetLosOdds(size_t k, size_t i, double odds) { los_odds_[k][i] = odds; }
  // Whether range i of epoch k is best explained by the LOS component now.
  bool IsLos(size_t k, size_t i) {
    return Best(Error(k, i), in_.epochs[k].ranges[i].sigma_m) == 0;
  }
  // The mixture's best component for error e of a range of sigma sigma_i,
  // 0 = LOS.
  int Best(double e, double sigma_i) const {
    return mixture_.components.empty()
               ? BestComponent(mixture_.mixture, e, sigma_i)
               : BestComponent(mixture_.components,
                               mixture_.components_in_sigmas ? e / sigma_i : e);
  }
  bool Rejected(size_t k, size_t i) const { return rejected_[k][i]; }

  // Clocks at epoch k from its ranges at the current pose and height (the
  // median of range - distance per system: robust to reflections), and the
  // drift from the previous epoch's state where there is one.
  void InitEpochClocks(size_t k, long previous) {
    if (isb_mode_) {
      InitEpochClockIsb(k);
    } else {
      InitEpochClocksPerSystem(k);
    }
    if (previous < 0) return;
    height_[k] = height_[previous];
    // Drift: the clock rate since the previous epoch (median over the
    // systems both share), else the previous drift.
    const double dt = in_.epochs[k].t_s - in_.epochs[previous].t_s;
    std::vector<double> rates;
    for (const auto& [s, c] : clock_[k])
      for (const auto& [sp, cp] : clock_[previous])
        if (sp == s && dt > 0.0) rates.push_back((c - cp) / dt);
    drift_[k] = rates.empty() ? drift_[previous] : Median(rates);
    if (first_rate_pending_ && !rates.empty()) drift_[previous] = drift_[k];
    first_rate_pending_ = false;
  }

  // kIsb: an ISB still at its start value is set from this epoch's ranges
  // (median of range - distance of its system minus the reference's), so a
  // large bias (the simulator's GLONASS up to 30 m) does not start the
  // mixture in its NLOS component; then the receiver clock is the median of
  // range - distance - ISB over all the epoch's ranges.
  void InitEpochClockIsb(size_t k) {
    if (clock_[k].empty()) return;
    double& c = clock_[k].front().second;
    c = 0.0;
    const auto& ranges = in_.epochs[k].ranges;
    std::vector<double> ref;
    for (size_t i = 0; i < ranges.size(); ++i)
      if (ranges[i].system == reference_system_) ref.push_back(Error(k, i));
    if (!ref.empty()) {
      const double ref_median = Median(ref);
      for (size_t j = 0; j < isb_.size(); ++j) {
        if (isb_initialised_[j]) continue;
        const int key = isb_[j].first;
        // isb_sat_tie_sigma_m: b from all the system's ranges (keys sort
        // it before its satellites), each offset o_s at its prior's mean, 0.
        const bool system_key = isb_tied_ && key < 10000;
        std::vector<double> v;
        for (size_t i = 0; i < ranges.size(); ++i)
          if (system_key ? ranges[i].system == key : IsbKey(ranges[i]) == key)
            v.push_back(Error(k, i));
        if (v.empty()) continue;
        // (Error includes the state's current value: 0 until set here.)
        isb_[j].second = isb_tied_ && !system_key
                             ? 0.0
                             : isb_[j].second + Median(v) - ref_median;
        isb_initialised_[j] = true;
      }
    }
    std::vector<double> all;
    for (size_t i = 0; i < ranges.size(); ++i) all.push_back(Error(k, i));
    c = Median(all);
  }

  void InitEpochClocksPerSystem(size_t k) {
    for (auto& [s, c] : clock_[k]) {
      std::vector<double> v;
      c = 0.0;
      for (size_t i = 0; i < in_.epochs[k].ranges.size(); ++i)
        if (in_.epochs[k].ranges[i].system == s) v.push_back(Error(k, i));
      c = Median(v);
    }
  }

  // Robust drift guess over epochs [k0, k1]: median clock rate of the first
  // system.
  void InitDrift(size_t k0, size_t k1) {
    std::vector<double> rates;
    for (size_t k = k0 + 1; k <= k1; ++k) {
      const double dt = in_.epochs[k].t_s - in_.epochs[k - 1].t_s;
      if (dt <= 0.0 || clock_[k].empty() || clock_[k - 1].empty()) continue;
      if (clock_[k][0].first != clock_[k - 1][0].first) continue;
      rates.push_back((clock_[k][0].second - clock_[k - 1][0].second) / dt);
    }
    const double d = Median(rates);
    for (size_t k = k0; k <= k1; ++k) drift_[k] = d;
  }

  // Pseudorange residuals and the clock / drift / height links of epochs
  // [k0, k1], the links reaching back to epochs >= link_from (default k0:
  // no link leaves the range). Problem: a ceres::Problem or the online
  // window (TightWindow), both taking AddResidualBlock(cost, loss, blocks).
  template <typename Problem>
  void AddEpochs(size_t k0, size_t k1, Problem* problem, long link_from = -1) {
    const size_t first_link = link_from < 0 ? k0 : link_from;
    for (size_t k = k0; k <= k1; ++k) {
      const PseudorangeEpochInputs& ep = in_.epochs[k];
      double* pose = Pose(ep.vehicle);
      for (size_t i = 0; i < ep.ranges.size(); ++i) {
        if (rejected_[k][i]) continue;
        const PseudorangeMeasurement& m = ep.ranges[i];
        double* clock = Clock(k, m.system);
        double* isb = Isb(m);
        double* isb_system = IsbSystem(m);
        // On (pose, height, clock), or with kIsb on a non-reference system
        // (pose, height, clock, ISB) through InterSystemBiasCost, or with
        // isb_sat_tie_sigma_m (pose, height, clock, b, o_s).
        auto add = [&](ceres::CostFunction* cost, ceres::LossFunction* loss) {
          if (isb == nullptr) {
            problem->AddResidualBlock(cost, loss, pose, &height_[k], clock);
          } else if (isb_system != nullptr) {
            problem->AddResidualBlock(InterSystemBiasCost::Create(cost, 2),
                                      loss, pose, &height_[k], clock,
                                      isb_system, isb);
          } else {
            problem->AddResidualBlock(InterSystemBiasCost::Create(cost), loss,
                                      pose, &height_[k], clock, isb);
          }
        };
        const PseudorangeGeometry& g = geometry_[k][i];
        // The online window keeps which range each factor is: its slide
        // classifies the leaving ones (TightOptions::fold_rule).
        if constexpr (std::is_same_v<Problem, TightWindow>)
          problem->SetNextRange(static_cast<long>(k), static_cast<int>(i));
        switch (o_.error_model) {
          case PseudorangeErrorModel::kMaxMixture:
            add(MaxMixturePseudorangeCost::Create(g, m.sigma_m, &mixture_),
                nullptr);
            break;
          case PseudorangeErrorModel::kMaxSumMixture:
            add(MaxSumMixturePseudorangeCost::Create(g, m.sigma_m, &mixture_,
                                                     &los_odds_[k][i]),
                nullptr);
            break;
          case PseudorangeErrorModel::kGaussian:
            add(PseudorangeCost::Create(g, m.sigma_m), nullptr);
            break;
          case PseudorangeErrorModel::kHuber:
            add(PseudorangeCost::Create(g, m.sigma_m),
                new ceres::HuberLoss(o_.loss_scale));
            break;
          case PseudorangeErrorModel::kCauchy:
            add(PseudorangeCost::Create(g, m.sigma_m),
                new ceres::CauchyLoss(o_.loss_scale));
            break;
          case PseudorangeErrorModel::kDcs:
            add(PseudorangeCost::Create(g, m.sigma_m), new DcsLoss(o_.dcs_phi));
            break;
        }
      }
      if (k <= first_link) continue;
      AddWalks(k, problem);
      AddClockLinks(k, first_link, k, problem);
    }
  }

  template <typename Problem>
  void AddHeightPrior(size_t k, Problem* problem) {
    problem->AddResidualBlock(
        ScalarPriorCost::Create(
            in_.epochs[k].height_guess_m,
            1.0 / (o_.height_prior_sigma_m * o_.height_prior_sigma_m)),
        nullptr, &height_[k]);
  }

  // kIsb: the zero-mean prior on every ISB state (once per problem: the
  // states are constant over the drive and never leave the window).
  // isb_sat_tie_sigma_m: on each system bias b, and the tie's prior on
  // each satellite's offset o_s.
  template <typename Problem>
  void AddIsbPriors(Problem* problem) {
    const double tie = o_.isb_sat_tie_sigma_m;
    for (auto& [s, b] : isb_) {
      if (!isb_tied_ || s < 10000) {
        problem->AddResidualBlock(
            ScalarPriorCost::Create(0.0,
                                    1.0 / (o_.isb_sigma_m * o_.isb_sigma_m)),
            nullptr, &b);
        continue;
      }
      problem->AddResidualBlock(ScalarPriorCost::Create(0.0, 1.0 / (tie * tie)),
                                nullptr, &b);
    }
  }

  double* Height(size_t k) { return &height_[k]; }
  // The epoch whose height, drift or clock block p is, searching clocks of
  // epochs [k0, k1]; -1 if none.
  long EpochOfState(const double* p, size_t k0, size_t k1) const {
    if (!height_.empty() && p >= &height_.front() && p <= &height_.back())
      return p - &height_.front();
    if (!drift_.empty() && p >= &drift_.front() && p <= &drift_.back())
      return p - &drift_.front();
    for (size_t k = k0; k <= k1 && k < clock_.size(); ++k)
      for (const auto& sc : clock_[k])
        if (&sc.second == p) return static_cast<long>(k);
    return -1;
  }
  double* Drift(size_t k) { return &drift_[k]; }
  // Errors, sigmas and the NLOS share over epochs [k0, k1].
  void Residuals(size_t k0, size_t k1, std::vector<double>* e,
                 std::vector<double>* sigma, bool skip_rejected = false) {
    e->clear();
    sigma->clear();
    for (size_t k = k0; k <= k1; ++k) {
      for (size_t i = 0; i < in_.epochs[k].ranges.size(); ++i) {
        if (skip_rejected && rejected_[k][i]) continue;
        e->push_back(Error(k, i));
        sigma->push_back(in_.epochs[k].ranges[i].sigma_m);
      }
    }
  }

  // The errors and sigmas of ranges that left the online window, as they
  // were when they left (TightOptions::mixture_memory_s), refitted with the
  // window's own.
  void SetRefitMemory(const std::deque<LeftRange>* memory) { memory_ = memory; }

  void Refit(size_t k0, size_t k1) {
    if (!o_.self_tune || !IsMixtureModel(o_.error_model)) return;
    std::vector<double> e, sigma;
    // The mixture models what the window holds: the gated ranges are out.
    Residuals(k0, k1, &e, &sigma, true);
    if (memory_ != nullptr) {
      for (const LeftRange& r : *memory_) {
        e.push_back(r.error_m);
        sigma.push_back(r.sigma_m);
      }
    }
    if (UseVbi()) {
      if (mixture_.components_in_sigmas)
        for (size_t i = 0; i < e.size(); ++i) e[i] /= sigma[i];
      if (vbi_.Fit(e)) mixture_.components = vbi_.mixture();
      return;
    }
    FitNlosMixture(e, sigma, o_.fit, &mixture_.mixture);
  }

  // Share of the (not gated) ranges of epochs [k0, k1] whose best mixture
  // component is LOS at the current state; 1 without ranges.
  double LosShare(size_t k0, size_t k1) {
    std::vector<double> e, sigma;
    Residuals(k0, k1, &e, &sigma, true);
    int los = 0;
    for (size_t i = 0; i < e.size(); ++i) los += Best(e[i], sigma[i]) == 0;
    return e.empty() ? 1.0 : double(los) / e.size();
  }

  void Report(TightReport* report) {
    report->epochs = static_cast<int>(in_.epochs.size());
    report->mixture = mixture_.mixture;
    report->components = mixture_.components;
    std::vector<double> sigma;
    if (!in_.epochs.empty())
      Residuals(0, in_.epochs.size() - 1, &report->residual_m, &sigma);
    report->ranges = static_cast<int>(report->residual_m.size());
    int nlos = 0;
    for (size_t i = 0; i < sigma.size(); ++i)
      nlos += Best(report->residual_m[i], sigma[i]) != 0;
    report->nlos_share = sigma.empty() ? 0.0 : double(nlos) / sigma.size();
    report->states.resize(in_.epochs.size());
    for (size_t k = 0; k < in_.epochs.size(); ++k) {
      report->states[k].height_m = height_[k];
      report->states[k].drift_mps = drift_[k];
      report->states[k].clock_m.clear();
      if (!isb_mode_) {
        report->states[k].clock_m = clock_[k];
        continue;
      }
      // kIsb: each system's clock, receiver clock + ISB.
      for (const auto& m : in_.epochs[k].ranges) {
        bool known = false;
        for (const auto& [s, c] : report->states[k].clock_m)
          known = known || s == m.system;
        if (!known)
          report->states[k].clock_m.push_back(
              {m.system, *FindClock(k, m.system)});
      }
    }
    report->isb_m = isb_;
    if (isb_tied_) {
      // Each satellite's bias b_s = b + o_s.
      for (auto& [s, b] : report->isb_m) {
        if (s < 10000) continue;
        for (const auto& [s2, b2] : isb_)
          if (s2 == s / 10000) b += b2;
      }
    }
    report->isb_reference_system = isb_mode_ ? reference_system_ : -1;
  }

 private:
  bool UseVbi() const {
    return o_.mixture_tuning == MixtureTuning::kVbi &&
           IsMixtureModel(o_.error_model);
  }

  // Drift and height random walks from epoch k - 1 to k.
  template <typename Problem>
  void AddWalks(size_t k, Problem* problem) {
    const double dt = in_.epochs[k].t_s - in_.epochs[k - 1].t_s;
    if (!(dt > 0.0)) return;
    // kIsb: libRSF's constant-drift model, a per-step sigma.
    const double drift_var =
        isb_mode_
            ? o_.drift_step_sigma_mps * o_.drift_step_sigma_mps
            : o_.drift_walk_mps_per_sqrt_s * o_.drift_walk_mps_per_sqrt_s * dt;
    problem->AddResidualBlock(
        ScalarDifferenceCost::Create(0.0, 1.0 / drift_var), nullptr,
        &drift_[k - 1], &drift_[k]);
    problem->AddResidualBlock(
        ScalarDifferenceCost::Create(0.0,
                                     1.0 / (o_.height_walk_m_per_sqrt_s *
                                            o_.height_walk_m_per_sqrt_s * dt)),
        nullptr, &height_[k - 1], &height_[k]);
  }

  // Each clock of epoch k linked to its system's latest earlier epoch j >=
  // j_min, if that j is below j_end.
  template <typename Problem>
  void AddClockLinks(size_t k, size_t j_min, size_t j_end, Problem* problem) {
    for (auto& [s, c] : clock_[k]) {
      for (long j = static_cast<long>(k) - 1; j >= static_cast<long>(j_min);
           --j) {
        double* cj = nullptr;
        for (auto& [sj, v] : clock_[j])
          if (sj == s) cj = &v;
        if (cj == nullptr) continue;
        const double dt = in_.epochs[k].t_s - in_.epochs[j].t_s;
        if (j < static_cast<long>(j_end) && dt > 0.0) {
          problem->AddResidualBlock(
              ClockDriftCost::Create(
                  dt, isb_mode_ ? o_.clock_step_sigma_m
                                : o_.clock_walk_m_per_sqrt_s * std::sqrt(dt)),
              nullptr, cj, &c, &drift_[j]);
        }
        break;
      }
    }
  }

  const PoseGraph& graph_;
  const PseudorangeInputs& in_;
  const TightOptions& o_;
  MixtureState mixture_;
  bool first_rate_pending_ = true;      // the first epoch's drift is unknown
  static constexpr int kGpsSystem = 1;  // PseudorangeMeasurement::system
  static constexpr int kGlonassSystem = 4;
  bool isb_mode_ = false;           // ClockModel::kIsb or kIsbPerSatellite
  bool isb_per_satellite_ = false;  // ClockModel::kIsbPerSatellite
  bool isb_tied_ = false;           // ... with isb_sat_tie_sigma_m > 0
  int reference_system_ = -1;       // kIsb: the system without an ISB
  std::vector<std::pair<int, double>> isb_;  // kIsb: (system, ISB [m])
  std::vector<bool> isb_initialised_;
  VbiMixtureFitter vbi_;  // kVbi: the fit (incremental: its state)
  CeresProblemState poses_;
  std::vector<double> height_, drift_;
  std::vector<std::vector<std::pair<int, double>>> clock_;
  std::vector<std::vector<PseudorangeGeometry>> geometry_;
  std::vector<std::vector<bool>> rejected_;
  std::vector<std::vector<double>> los_odds_;      // msm's per-range prior odds
  const std::deque<LeftRange>* memory_ = nullptr;  // SetRefitMemory
};

ceres::Solver::Options LmOptions(int max_iterations, const SolverOptions& s) {
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = max_iterations;
  so.function_tolerance = s.function_tolerance;
  so.parameter_tolerance = s.step_tolerance;
  so.num_threads = s.num_threads;
  so.logging_type = ceres::SILENT;
  return so;
}

// The online window's damping: Levenberg-Marquardt from the first step on
// Ceres' schedule (GaussNewtonSolver::SolveStates' monotone), or the own
// GN's StepControl (undamped first). Measured on smartLoc, online fused RMSE
// plain / RTKLIB variant: LM 9.85 / 9.48 m, undamped first 11.23 / 9.97 m
// (the undamped steps jump between the mixture's components).
constexpr bool kMonotone = true;

// The online window's problem on the one engine: the generic states and
// factors of solve/gauss_newton.h, one persistent solver for the whole
// drive. A state is one parameter block of the host's storage (a pose of
// the CeresProblemState, a bias node, an epoch's height, drift or clock),
// taken in when a factor first needs it at the host's value; after each
// solve the window's states are copied back to the host (the gate, the
// mixture refit, dead reckoning and the report read the host). Factors are
// owned here until they leave. Each state knows what it belongs to (a
// vehicle, an epoch or a bias node), so the window's start decides which
// states are out, and every factor touching one of them leaves with them
// (the same factors a window built afresh from its epochs would hold).
class TightWindow {
 public:
  TightWindow(const PoseGraph& graph, TightProblem* tp,
              const std::vector<int>& vehicle_of)
      : graph_(graph), tp_(tp), vehicle_of_(vehicle_of) {
    bias_in_.assign(graph.nodes.size(), false);
  }

  // ceres::Problem's signature: TightProblem::AddEpochs feeds the window as
  // it feeds a Ceres problem.
  template <typename... Blocks>
  void AddResidualBlock(ceres::CostFunction* cost, ceres::LossFunction* loss,
                        double* first, Blocks*... rest) {
    Add(cost, loss, {first, rest...}, kind_);
  }
  // A factor on a list of blocks (the dense prior).
  void AddResidualBlockList(ceres::CostFunction* cost,
                            const std::vector<double*>& blocks) {
    Add(cost, nullptr, blocks, kind_);
  }
  // The kind of the factors added next (start priors are re-placed as the
  // window's first epoch moves; dense priors are the marginalisation's).
  enum Kind { kPlain, kStart, kPrior };
  void set_kind(Kind kind) { kind_ = kind; }
  // The next factor added is range i of epoch k (TightProblem::AddEpochs).
  void SetNextRange(long k, int i) { next_range_ = {k, i}; }

  // A pose-graph edge (MakeEdgeFactor: the factor Ceres gets), its fixed
  // nodes fixed states.
  void AddEdge(const Edge& edge) {
    std::optional<EdgeFactor> f = MakeEdgeFactor(graph_, edge);
    if (!f) return;
    std::vector<double*> blocks;
    for (int k = 0; k < f->num_nodes; ++k) {
      blocks.push_back(tp_->poses()->blocks[f->nodes[k]].data());
      StateOf(blocks.back(),
              graph_.nodes[f->nodes[k]].kind == NodeKind::kBias ? 1 : 3);
      if (graph_.nodes[f->nodes[k]].fixed) SetFixed(state_.at(blocks[k]));
    }
    Add(f->cost.release(), f->loss.release(), blocks, kPlain);
  }

  // A bias node enters the window (an odometry edge of the window uses it).
  bool BiasIn(int node) const { return bias_in_[node]; }
  void SetBiasIn(int node, bool in) {
    if (bias_in_[node] == in) return;
    bias_in_[node] = in;
    if (in) {
      biases_.push_back(node);
    } else {
      biases_.erase(std::find(biases_.begin(), biases_.end(), node));
    }
  }
  // The bias nodes in the window (a few: one per bias segment).
  const std::vector<int>& biases() const { return biases_; }

  // The window starts at epoch k_lo and vehicle v_lo (bias nodes in it as
  // set): the factors that touch a state out of it leave, returned (owned
  // by the caller, their states still valid for a marginalisation).
  struct Leaving {
    std::vector<std::unique_ptr<ceres::CostFunction>> costs;
    std::vector<std::unique_ptr<ceres::LossFunction>> losses;
    std::vector<std::vector<int>> states;
    std::vector<Kind> kinds;
    // (epoch, index) of a range factor, (-1, -1) for the others.
    std::vector<std::pair<long, int>> ranges;
  };
  Leaving Slide(long k_lo, int v_lo, bool start_factors_too) {
    Leaving out;
    std::vector<int> handles;
    size_t kept = 0;
    for (size_t i = 0; i < live_.size(); ++i) {
      LiveFactor& f = live_[i];
      bool out_state = false;
      for (int s : f.states) out_state = out_state || Out(s, k_lo, v_lo);
      if (!out_state && !(start_factors_too && f.kind == kStart)) {
        if (kept != i) live_[kept] = std::move(f);
        ++kept;
        continue;
      }
      handles.push_back(f.handle);
      if (!out_state) continue;  // a start prior placed again: not folded
      out.costs.push_back(std::move(f.cost));
      out.losses.push_back(std::move(f.loss));
      out.states.push_back(f.states);
      out.kinds.push_back(f.kind);
      out.ranges.push_back(f.range);
    }
    live_.resize(kept);
    gn_.RemoveFactors(handles);
    return out;
  }
  // Drops the dense priors (a marginalisation failed: the window falls back
  // to copy-and-fix, as with no prior).
  void DropPriors() {
    std::vector<int> handles;
    size_t kept = 0;
    for (size_t i = 0; i < live_.size(); ++i) {
      if (live_[i].kind == kPrior) {
        handles.push_back(live_[i].handle);
        continue;
      }
      if (kept != i) live_[kept] = std::move(live_[i]);
      ++kept;
    }
    live_.resize(kept);
    gn_.RemoveFactors(handles);
  }
  bool HasPrior() const {
    for (const LiveFactor& f : live_)
      if (f.kind == kPrior) return true;
    return false;
  }
  bool Out(int s, long k_lo, int v_lo) const {
    const StateInfo& i = info_[s];
    return (i.vehicle >= 0 && i.vehicle < v_lo) ||
           (i.epoch >= 0 && i.epoch < k_lo) ||
           (i.bias_node >= 0 && !bias_in_[i.bias_node]);
  }

  // Copy-and-fix: the state held at its current value.
  void Fix(double* block, int size) { SetFixed(StateOf(block, size)); }
  bool Fixed(int s) const { return fixed_[s]; }
  // Epoch states are looked up among epochs [k0, k1] (the window's).
  void set_epochs(long k0, long k1) {
    k0_ = k0;
    k1_ = k1;
  }
  double* Host(int s) const { return host_[s]; }
  int Size(int s) const { return info_[s].size; }

  SolverReport Solve(const SolverOptions& o, bool monotone) {
    const SolverReport r = gn_.SolveStates(o, monotone);
    // Back to the host, usable or not (the solver reset itself if not).
    for (const LiveFactor& f : live_)
      for (int s : f.states) std::copy_n(gn_.state(s), info_[s].size, host_[s]);
    return r;
  }

 private:
  struct StateInfo {
    int size = 3;
    int vehicle = -1, bias_node = -1;
    long epoch = -1;
  };
  struct LiveFactor {
    int handle = -1;
    Kind kind = kPlain;
    std::unique_ptr<ceres::CostFunction> cost;
    std::unique_ptr<ceres::LossFunction> loss;
    std::vector<int> states;
    std::pair<long, int> range{-1, -1};  // a range's (epoch, index)
  };

  void SetFixed(int s) {
    gn_.SetFixed(s, true);
    fixed_[s] = true;
  }

  int StateOf(double* block, int size) {
    const auto it = state_.find(block);
    if (it != state_.end()) return it->second;
    StateInfo info;
    info.size = size;
    const double* base = tp_->poses()->blocks.front().data();
    const long node = (block - base) / 3;
    if (block >= base &&
        node < static_cast<long>(tp_->poses()->blocks.size()) &&
        tp_->poses()->blocks[node].data() == block) {
      if (vehicle_of_[node] >= 0) {
        info.vehicle = vehicle_of_[node];
      } else {
        info.bias_node = static_cast<int>(node);
      }
    } else if (!tp_->IsIsbState(block)) {
      // (An ISB state belongs to no epoch: it never leaves the window.)
      info.epoch = tp_->EpochOfState(block, k0_, k1_);
      CHECK_GE(info.epoch, 0) << "unknown parameter block";
    }
    const int id = gn_.AddState(size, block);
    state_.emplace(block, id);
    host_.push_back(block);
    info_.push_back(info);
    fixed_.push_back(false);
    return id;
  }

  void Add(ceres::CostFunction* cost, ceres::LossFunction* loss,
           const std::vector<double*>& blocks, Kind kind) {
    LiveFactor f;
    f.kind = kind;
    f.cost.reset(cost);
    f.loss.reset(loss);
    const std::vector<int32_t>& sizes = cost->parameter_block_sizes();
    for (size_t k = 0; k < blocks.size(); ++k)
      f.states.push_back(StateOf(blocks[k], sizes[k]));
    f.handle = gn_.AddFactor(f.cost.get(), f.loss.get(), f.states);
    f.range = next_range_;
    next_range_ = {-1, -1};
    live_.push_back(std::move(f));
  }

  // The time order's LDL^T (the hopping window's): a chain elimination.
  GaussNewtonSolver gn_{SolverOptions::Ordering::kTime,
                        /*fuse_forward_substitution=*/false};
  const PoseGraph& graph_;
  TightProblem* tp_;
  const std::vector<int>& vehicle_of_;
  Kind kind_ = kPlain;
  std::pair<long, int> next_range_{-1, -1};
  long k0_ = 0, k1_ = 0;
  std::unordered_map<const double*, int> state_;
  std::vector<double*> host_;
  std::vector<StateInfo> info_;
  std::vector<bool> fixed_;
  std::vector<bool> bias_in_;
  std::vector<int> biases_;
  std::vector<LiveFactor> live_;
};
}  // namespace

SolverReport SolveTightGlobal(const PseudorangeInputs& inputs,
                              const TightOptions& options,
                              const SolverOptions& solver, PoseGraph* graph,
                              TightReport* report) {
  CHECK(options.IsValid(nullptr));
  const auto t0 = std::chrono::steady_clock::now();
  SolverReport out;
  out.method = "lm-pseudorange";
  TightProblem tp(*graph, inputs, options);
  ceres::Problem problem(CeresProblemOptions());
  for (const Edge& e : graph->edges)
    AddEdgeResidual(*graph, e, tp.poses(), &problem);
  const size_t n = inputs.epochs.size();
  if (n > 0) {
    for (size_t k = 0; k < n; ++k) tp.InitEpochClocks(k, -1);
    tp.InitDrift(0, n - 1);
    tp.AddEpochs(0, n - 1, &problem);
    tp.AddHeightPrior(0, &problem);
    tp.AddIsbPriors(&problem);
  }
  FinishCeresProblem(*graph, tp.poses(), &problem);
  const int rounds = options.self_tune && IsMixtureModel(options.error_model)
                         ? options.self_tune_rounds
                         : 1;
  bool usable = true, converged = true;
  const bool mixture = IsMixtureModel(options.error_model);
  if (mixture) {
    // Get within the mixture's basin first (MixtureState).
    tp.mixture()->robust_stage = true;
    ceres::Solver::Summary summary;
    ceres::Solve(LmOptions(solver.max_iterations, solver), &problem, &summary);
    out.initial_cost = summary.initial_cost;
    out.iterations += static_cast<int>(summary.iterations.size());
    usable = summary.IsSolutionUsable();
    tp.mixture()->robust_stage = false;
    if (options.self_tune) tp.Refit(0, n - 1);
  }
  for (int r = 0; r < rounds; ++r) {
    ceres::Solver::Summary summary;
    ceres::Solve(LmOptions(solver.max_iterations, solver), &problem, &summary);
    if (r == 0 && !mixture) out.initial_cost = summary.initial_cost;
    out.final_cost = summary.final_cost;
    out.iterations += static_cast<int>(summary.iterations.size());
    usable = usable && summary.IsSolutionUsable();
    converged = summary.termination_type == ceres::CONVERGENCE;
    out.message = summary.message;
    out.num_parameters = summary.num_parameters;
    out.num_residuals = summary.num_residuals;
    if (r + 1 < rounds && n > 0) tp.Refit(0, n - 1);
  }
  out.usable = usable;
  out.converged = converged && usable;
  CopyCeresStateToGraph(*tp.poses(), graph);
  if (report) tp.Report(report);
  out.time_s = Since(t0);
  return out;
}

HoppingResult RunTightOnline(const PoseGraph& graph,
                             const PseudorangeInputs& inputs,
                             const int first_vehicle, const Pose2& start_pose,
                             const TightOptions& options, TightReport* report,
                             const std::vector<ReferenceFix>& fixes) {
  // The start moves to a fix when the window restarts (lost_check_s).
  int start_vehicle = first_vehicle;
  CHECK(options.IsValid(nullptr));
  const auto t_all = std::chrono::steady_clock::now();
  const int nv = static_cast<int>(graph.vehicle_nodes.size());
  CHECK(start_vehicle >= 0 && start_vehicle < nv);
  HoppingResult out;
  out.online.assign(nv, Pose2());
  out.window_final.assign(nv, Pose2());
  out.in_graph.assign(nv, false);
  out.windows = 1;

  // The window's refit with its MAP prior on the NLOS component, at the
  // start mixture's (TightOptions::online_nlos_prior_ranges).
  TightOptions window_options = options;
  window_options.fit.nlos_prior_ranges = options.online_nlos_prior_ranges;
  window_options.fit.nlos_prior_mean_m = options.mixture.nlos_mean_m;
  window_options.fit.nlos_prior_sigma_m = options.mixture.nlos_sigma_m;
  TightProblem tp(graph, inputs, window_options);
  tp.mixture()->outlier_weight = options.outlier_weight;
  tp.mixture()->outlier_sigma_m = options.outlier_sigma_m;
  CeresProblemState* st = tp.poses();
  std::vector<int> vehicle_of(graph.nodes.size(), -1);
  for (int v = 0; v < nv; ++v) vehicle_of[graph.vehicle_nodes[v]] = v;
  // Edges by the vehicle they arrive at, and each bias node's prior / walks
  // (into it and out of it).
  std::vector<std::vector<int>> arrivals(nv);
  std::vector<int> bias_prior(graph.nodes.size(), -1);
  std::vector<std::vector<int>> bias_walks(graph.nodes.size());
  for (size_t e = 0; e < graph.edges.size(); ++e) {
    const Edge& edge = graph.edges[e];
    if (edge.kind == EdgeKind::kOdometry && vehicle_of[edge.to] >= 0)
      arrivals[vehicle_of[edge.to]].push_back(static_cast<int>(e));
    if (edge.kind == EdgeKind::kBiasPrior) bias_prior[edge.to] = e;
    if (edge.kind == EdgeKind::kBiasWalk) {
      bias_walks[edge.to].push_back(e);
      bias_walks[edge.from].push_back(e);
    }
  }
  // Epochs by vehicle.
  std::vector<std::vector<int>> epochs_at(nv);
  for (size_t k = 0; k < inputs.epochs.size(); ++k) {
    const int v = inputs.epochs[k].vehicle;
    if (v >= start_vehicle && v < nv)
      epochs_at[v].push_back(static_cast<int>(k));
  }
  auto set_pose = [&](int v, const Pose2& p) {
    double* b = tp.Pose(v);
    b[0] = p.x_m - st->shift.x();
    b[1] = p.y_m - st->shift.y();
    b[2] = p.yaw_rad;
  };
  auto get_pose = [&](int v) {
    const double* b = tp.Pose(v);
    return Pose2(b[0] + st->shift.x(), b[1] + st->shift.y(), b[2]);
  };

  long first_epoch = -1, last_epoch = -1;
  double last_update_t_s = -1e300;
  double start_prior[3] = {start_pose.x_m - st->shift.x(),
                           start_pose.y_m - st->shift.y(), start_pose.yaw_rad};
  // lost_check_s: the fix of each vehicle, the first fix since which every
  // fix has disagreed (-1: the last agreed), restarts, and a restart's
  // slide, which folds nothing.
  std::vector<int> fix_at(nv, -1);
  for (size_t i = 0; i < fixes.size(); ++i)
    if (fixes[i].vehicle >= 0 && fixes[i].vehicle < nv)
      fix_at[fixes[i].vehicle] = static_cast<int>(i);
  double lost_since_s = -1.0;
  int restarts = 0;
  bool restart_slide = false;
  // mixture_memory_s: the ranges that left the window, newest last.
  std::deque<LeftRange> memory;
  if (options.mixture_memory_s > 0.0) tp.SetRefitMemory(&memory);
  // The window on the one engine; what it holds runs from (win_k_lo,
  // win_v_lo) to the last epoch and vehicle taken in.
  TightWindow window(graph, &tp, vehicle_of);
  long win_k_lo = -1, epochs_taken = -1;  // epochs [.., epochs_taken] in
  int vehicles_taken = start_vehicle;     // edges arriving up to it in
  bool start_priors_on = false;
  int fold_trusted = 0, fold_untrusted = 0;  // ranges folded (fold_rule)
  // Takes in the odometry edges arriving at vehicles (vehicles_taken, v]
  // from the window (vehicles >= v_lo), their bias nodes with their priors
  // and the walks between bias nodes in the window.
  auto take_vehicles = [&](int v, int v_lo) {
    for (int u = vehicles_taken + 1; u <= v; ++u) {
      for (int e : arrivals[u]) {
        const Edge& edge = graph.edges[e];
        if (vehicle_of[edge.from] < v_lo) continue;
        window.AddEdge(edge);
        const int b = edge.bias;
        if (b < 0 || window.BiasIn(b)) continue;
        window.SetBiasIn(b, true);
        if (bias_prior[b] >= 0) window.AddEdge(graph.edges[bias_prior[b]]);
        for (int w : bias_walks[b]) {
          const Edge& walk = graph.edges[w];
          const int other = walk.to == b ? walk.from : walk.to;
          if (window.BiasIn(other)) window.AddEdge(walk);
        }
      }
    }
    vehicles_taken = std::max(vehicles_taken, v);
  };
  // The window's first epoch moved to k_lo (vehicle v_lo): the bias nodes
  // no window odometry edge uses leave, then every factor touching a state
  // that left; with `marginalize` folded into a dense prior on the states
  // they touch that stay (lib/solve/marginalization.h, the one linearise +
  // Schur). False if that fails (singular dropped block).
  auto slide = [&](long k_lo, int v_lo, int v) {
    std::vector<int> used;
    for (int u = v_lo + 1; u <= vehicles_taken && u <= v; ++u)
      for (int e : arrivals[u])
        if (graph.edges[e].bias >= 0 && vehicle_of[graph.edges[e].from] >= v_lo)
          used.push_back(graph.edges[e].bias);
    const std::vector<int> in_window = window.biases();
    for (int b : in_window)
      window.SetBiasIn(b, std::find(used.begin(), used.end(), b) != used.end());
    // Start priors are placed again below while the start is in the window.
    TightWindow::Leaving leaving =
        window.Slide(k_lo, v_lo, /*start_factors_too=*/v_lo == start_vehicle);
    start_priors_on = false;  // removed (or out of the window)
    if (restart_slide) {
      // A restart: nothing of the lost window is kept.
      window.DropPriors();
      restart_slide = false;
      memory.clear();
      return true;
    }
    if (options.mixture_memory_s > 0.0) {
      // The leaving ranges' errors at the window's estimate, into the
      // refit's memory; those older than mixture_memory_s out of it.
      for (const auto& [k, r] : leaving.ranges)
        if (k >= 0)
          memory.push_back({inputs.epochs[k].t_s, tp.Error(k, r),
                            inputs.epochs[k].ranges[r].sigma_m});
      const double t_lo = inputs.epochs[k_lo].t_s - options.mixture_memory_s;
      while (!memory.empty() && memory.front().t_s < t_lo) memory.pop_front();
    }
    if (!options.marginalize || leaving.costs.empty()) return true;
    // The factors that left, on the host's blocks (the window's current
    // estimate): drop the states out of the window, keep the free others.
    // Each leaving range is classified there first (fold_rule): a trusted
    // one is folded as it is, the others with fold_untrusted_weight (0: left
    // out, and the states only they touched with them); every factor but
    // the previous prior with fold_information_scale (a diagnostic).
    const MixtureState& mix = *tp.mixture();
    std::vector<FoldTerm> terms;
    std::vector<int> drop, keep;
    for (size_t i = 0; i < leaving.costs.size(); ++i) {
      double weight = leaving.kinds[i] == TightWindow::kPrior
                          ? 1.0
                          : options.fold_information_scale;
      const auto [k, r] = leaving.ranges[i];
      if (k >= 0) {
        bool trusted = true;
        if (options.fold_rule != FoldRule::kAll) {
          const double sigma_m = inputs.epochs[k].ranges[r].sigma_m;
          const double e = tp.Error(k, r);
          const double los_sigma_m =
              mix.components.empty()
                  ? mix.mixture.los_scale * sigma_m
                  : mix.components.front().sigma_m *
                        (mix.components_in_sigmas ? sigma_m : 1.0);
          trusted = TrustedForFold(options.fold_rule, options.fold_chi2, e,
                                   los_sigma_m, tp.Best(e, sigma_m) == 0);
        }
        ++(trusted ? fold_trusted : fold_untrusted);
        if (!trusted) weight *= options.fold_untrusted_weight;
      }
      if (weight == 0.0) continue;
      FoldTerm t;
      t.cost = leaving.costs[i].get();
      t.loss = leaving.losses[i].get();
      t.weight = weight;
      for (int s : leaving.states[i]) {
        t.blocks.push_back(window.Host(s));
        if (window.Fixed(s)) continue;
        std::vector<int>& to = window.Out(s, k_lo, v_lo) ? drop : keep;
        if (std::find(to.begin(), to.end(), s) == to.end()) to.push_back(s);
      }
      terms.push_back(std::move(t));
    }
    if (keep.empty() || drop.empty()) return true;
    std::vector<double*> drop_blocks, keep_blocks, pose_blocks;
    for (int s : drop) drop_blocks.push_back(window.Host(s));
    for (int s : keep) keep_blocks.push_back(window.Host(s));
    for (const std::vector<int>* states : {&drop, &keep})
      for (int s : *states)
        if (window.Size(s) == 3) pose_blocks.push_back(window.Host(s));
    const StatusOr<LinearSystem> schur =
        FoldTerms(terms, drop_blocks, keep_blocks, pose_blocks);
    if (!schur.ok()) return false;
    LinearSystem system = *schur;
    if (options.fold_out_clock || options.fold_out_drift ||
        options.fold_out_isb || options.fold_out_pose ||
        options.fold_out_height) {
      // The chosen clock, drift and ISB states integrated out of the prior.
      auto out_of_prior = [&](int s) {
        double* h = window.Host(s);
        if (window.Size(s) == 3) return options.fold_out_pose;
        if (window.Size(s) != 1) return false;
        if (tp.IsIsbState(h)) return options.fold_out_isb;
        const long e = tp.EpochOfState(h, k_lo, epochs_taken);
        if (e < 0) return false;
        if (h == tp.Height(e)) return options.fold_out_height;
        return h == tp.Drift(e) ? options.fold_out_drift
                                : options.fold_out_clock;
      };
      std::vector<int> kept_states, kept_index;
      int at = 0;
      for (int s : keep) {
        if (!out_of_prior(s)) {
          kept_states.push_back(s);
          for (int i = 0; i < window.Size(s); ++i) kept_index.push_back(at + i);
        }
        at += window.Size(s);
      }
      if (kept_states.empty()) return true;
      system = IntegrateOut(system, kept_index);
      keep = kept_states;
      keep_blocks.clear();
      for (int s : keep) keep_blocks.push_back(window.Host(s));
    }
    if (options.fold_isb_walk_m_per_sqrt_s > 0.0 && win_k_lo >= 0) {
      // A random walk on each ISB in the prior over the time the window's
      // start moved (AddRandomWalk: x_isb + n, n ~ N(0, q)).
      const double dt = inputs.epochs[k_lo].t_s - inputs.epochs[win_k_lo].t_s;
      const double q = options.fold_isb_walk_m_per_sqrt_s *
                       options.fold_isb_walk_m_per_sqrt_s * std::max(dt, 0.0);
      int at = 0;
      for (int s : keep) {
        if (window.Size(s) == 1 && tp.IsIsbState(window.Host(s)))
          AddRandomWalk(at, q, &system);
        at += window.Size(s);
      }
    }
    MarginalPrior prior;  // on raw blocks: x0 as stored, no shift
    for (int s : keep) {
      prior.sizes.push_back(window.Size(s));
      prior.nodes.push_back(s);
    }
    prior.x0.resize(prior.dimension());
    int c = 0;
    for (int s : keep)
      for (int i = 0; i < window.Size(s); ++i)
        prior.x0[c++] = window.Host(s)[i];
    FactorInformation(system, MarginalizationOptions(), &prior.sqrt_information,
                      &prior.offset);
    if (prior.sqrt_information.rows() == 0) return true;
    window.set_kind(TightWindow::kPrior);
    window.AddResidualBlockList(
        MakeMarginalPriorCost(prior, Eigen::Vector2d::Zero()), keep_blocks);
    window.set_kind(TightWindow::kPlain);
    return true;
  };
  // Lagged output (options.output_lag_s): the odometry step into vehicle u
  // (identity if u has none), bias-corrected at the bias' current estimate.
  auto raw_odometry = [&](int u) {
    for (int e : arrivals[u]) {
      const Edge& edge = graph.edges[e];
      if (vehicle_of[edge.from] != u - 1) continue;
      if (edge.bias < 0) return edge.from_T_to;
      double c[3];
      CorrectForYawRateBias(edge.from_T_to, edge.duration_s,
                            st->blocks[edge.bias][0], c);
      return Pose2(c[0], c[1], c[2]);
    }
    return Pose2();
  };
  int lag_anchor = -1;  // the last update's anchor vehicle, -1 before one
  Pose2 lag_pose;       // its estimate carried to the current vehicle
  int updates_due = 0;
  int lock_losses = 0;             // re-acquisitions after a lock-loss check
  int final_done = start_vehicle;  // window_final written below this
  RangeGate gate(options.gate);
  // Per-axis horizontal variance the odometry added since the last update
  // (the gate's prediction grows by it) [m^2].
  double odometry_var_m2 = 0.0;
  for (int v = start_vehicle; v < nv; ++v) {
    if (v == start_vehicle) {
      set_pose(v, start_pose);
    } else {
      for (int e : arrivals[v]) {
        const Edge& edge = graph.edges[e];
        const int from = vehicle_of[edge.from];
        if (from != v - 1) continue;
        Pose2 z = edge.from_T_to;
        if (edge.bias >= 0) {
          double c[3];
          CorrectForYawRateBias(edge.from_T_to, edge.duration_s,
                                st->blocks[edge.bias][0], c);
          z = Pose2(c[0], c[1], c[2]);
        }
        set_pose(v, get_pose(v - 1) * z);
        const Eigen::Matrix3d cov = edge.information.inverse();
        const double var = 0.5 * (cov(0, 0) + cov(1, 1));
        if (std::isfinite(var) && var > 0.0) odometry_var_m2 += var;
        break;
      }
    }
    out.in_graph[v] = true;
    out.online[v] = get_pose(v);
    if (options.output_lag_s > 0.0 && lag_anchor >= 0) {
      // Lagged output (TightOptions::output_lag_s): the anchor's estimate
      // carried forward by the raw odometry.
      if (v > lag_anchor) lag_pose = lag_pose * raw_odometry(v);
      out.online[v] = lag_pose;
    }
    for (int k : epochs_at[v]) {
      const PseudorangeEpochInputs& ep = inputs.epochs[k];
      // The clocks the drift model predicts from the last epoch's state.
      std::vector<std::pair<int, double>> clock_predicted;
      double dt_last = 0.0;
      if (last_epoch >= 0) {
        dt_last = ep.t_s - inputs.epochs[last_epoch].t_s;
        for (const auto& m : ep.ranges) {
          const std::optional<double> c = tp.FindClock(last_epoch, m.system);
          if (!c) continue;
          bool known = false;
          for (const auto& [s, unused] : clock_predicted)
            known = known || s == m.system;
          if (!known)
            clock_predicted.push_back(
                {m.system, *c + *tp.Drift(last_epoch) * dt_last});
        }
      }
      tp.InitEpochClocks(k, last_epoch);
      if (options.persist_odds > 1.0 && last_epoch >= 0) {
        // Per-satellite persistence (TightOptions::persist_odds): a range
        // inherits its satellite's class at the last epoch as prior odds.
        const PseudorangeEpochInputs& lp = inputs.epochs[last_epoch];
        for (size_t i = 0; i < ep.ranges.size(); ++i) {
          for (size_t j = 0; j < lp.ranges.size(); ++j) {
            if (lp.ranges[j].system != ep.ranges[i].system ||
                lp.ranges[j].sat_id != ep.ranges[i].sat_id)
              continue;
            tp.SetLosOdds(k, i,
                          tp.IsLos(last_epoch, j) ? options.persist_odds
                                                  : 1.0 / options.persist_odds);
            break;
          }
        }
      }
      // The range gate, once the window has settled and while the last
      // update is recent (after a gap the robust first stage reacquires).
      if (options.gate.enabled && first_epoch >= 0 &&
          ep.t_s - inputs.epochs[first_epoch].t_s >= options.gate_settle_s &&
          ep.t_s - last_update_t_s <= options.reacquire_gap_s) {
        const double sp2 =
            options.gate.position_sigma_m * options.gate.position_sigma_m +
            odometry_var_m2;
        // The clock estimate's error is of the order of the position's
        // (both come from the same ranges), grown by the clock model.
        const double clock_sigma =
            std::sqrt(sp2 +
                      options.clock_walk_m_per_sqrt_s *
                          options.clock_walk_m_per_sqrt_s * dt_last +
                      options.drift_walk_mps_per_sqrt_s *
                          options.drift_walk_mps_per_sqrt_s * dt_last *
                          dt_last * dt_last / 3.0);
        std::vector<RangeGateInput> in(ep.ranges.size());
        std::vector<size_t> gated;  // indices into ep.ranges
        if (options.gate_time_differenced) {
          // The range change since the last epoch against the change the
          // odometry predicts: the estimate's own error cancels.
          const PseudorangeEpochInputs& lp = inputs.epochs[last_epoch];
          in.clear();
          for (size_t i = 0; i < ep.ranges.size(); ++i) {
            const PseudorangeMeasurement& m = ep.ranges[i];
            for (size_t j = 0; j < lp.ranges.size(); ++j) {
              if (lp.ranges[j].system != m.system ||
                  lp.ranges[j].sat_id != m.sat_id)
                continue;
              RangeGateInput g;
              g.system = m.system;
              g.sat_id = m.sat_id;
              g.los_sigma_m =
                  std::sqrt(2.0) * m.sigma_m * tp.mixture()->mixture.los_scale;
              g.innovation_m = (tp.Error(k, i, &g.horizontal_gain) +
                                *tp.FindClock(k, m.system)) -
                               (tp.Error(last_epoch, j) +
                                *tp.FindClock(last_epoch, m.system));
              in.push_back(g);
              gated.push_back(i);
              break;
            }
          }
          const std::vector<bool> accept =
              gate.Decide(ep.t_s, in, std::sqrt(odometry_var_m2) + 0.05);
          for (size_t g = 0; g < accept.size(); ++g)
            tp.Reject(k, gated[g], !accept[g]);
          in.clear();
        }
        for (size_t i = 0; i < in.size(); ++i) {
          const PseudorangeMeasurement& m = ep.ranges[i];
          RangeGateInput& g = in[i];
          g.system = m.system;
          g.sat_id = m.sat_id;
          g.los_sigma_m = m.sigma_m * tp.mixture()->mixture.los_scale;
          g.innovation_m = tp.Error(k, i, &g.horizontal_gain);
          if (!options.gate_predict_clock) continue;
          for (const auto& [s, c] : clock_predicted) {
            if (s != m.system) continue;
            g.innovation_m += *tp.FindClock(k, s) - c;
            g.clock_predicted = true;
            g.clock_sigma_m = clock_sigma;
          }
        }
        const std::vector<bool> accept =
            in.empty() ? std::vector<bool>()
                       : gate.Decide(ep.t_s, in, std::sqrt(sp2));
        for (size_t i = 0; i < accept.size(); ++i) tp.Reject(k, i, !accept[i]);
      }
      if (first_epoch < 0) first_epoch = k;
      last_epoch = k;
      if (++updates_due < options.update_every_epochs) continue;
      updates_due = 0;
      const auto t0 = std::chrono::steady_clock::now();
      // The window: epochs of the last window_s seconds.
      long k_lo = k;
      while (k_lo > first_epoch &&
             inputs.epochs[k].t_s - inputs.epochs[k_lo - 1].t_s <
                 options.window_s)
        --k_lo;
      const int v_lo = inputs.epochs[k_lo].vehicle;
      for (; final_done < v_lo; ++final_done)
        out.window_final[final_done] = get_pose(final_done);
      window.set_epochs(k_lo, k);
      if (k_lo != win_k_lo) {
        if (!slide(k_lo, v_lo, v)) {
          window.DropPriors();
          ++out.marginalization_failures;
        }
        win_k_lo = k_lo;
      }
      // The new epochs and vehicles.
      tp.AddEpochs(std::max(epochs_taken + 1, k_lo), k, &window, k_lo);
      if (epochs_taken < 0) tp.AddIsbPriors(&window);  // kept for the drive
      epochs_taken = k;
      take_vehicles(v, v_lo);
      const bool have_prior = options.marginalize && window.HasPrior();
      if (v_lo == start_vehicle) {
        // Start: the ranges place the node; a weak heading prior gives a
        // standing car a heading. Its height is free with a weak prior.
        if (!start_priors_on) {
          window.set_kind(TightWindow::kStart);
          window.AddResidualBlock(
              PosePriorCost::Create(
                  start_prior,
                  Eigen::Vector3d(1e3, 1e3, options.start_heading_sigma_rad)),
              nullptr, tp.Pose(start_vehicle));
          tp.AddHeightPrior(k_lo, &window);
          window.set_kind(TightWindow::kPlain);
          start_priors_on = true;
        }
      } else if (!have_prior) {
        // Copy-and-fix (the paper's section 6.1): the window's oldest
        // node and its height held at their estimates.
        window.Fix(tp.Pose(v_lo), 3);
        window.Fix(tp.Height(k_lo), 1);
      }
      SolverOptions s;
      s.max_iterations = options.max_iterations_online;
      bool usable = true;
      // The Cauchy stage only where the state may lie outside the mixture's
      // basin: while the start is in the window, and after a gap in the
      // updates (dead reckoning). Elsewhere the warm start is inside it, and
      // a Cauchy stage every update would pull the mixture's solution away
      // (smartLoc online RMSE 11.8 m with it at every update, 9.9 without).
      const bool reacquire =
          v_lo == start_vehicle ||
          inputs.epochs[k].t_s - last_update_t_s > options.reacquire_gap_s;
      last_update_t_s = inputs.epochs[k].t_s;
      const bool mixture = IsMixtureModel(options.error_model);
      const int rounds = options.online_self_tune_rounds;
      // The Cauchy stage; with several rounds the mixture is refitted on
      // its solution before the mixture's solve, as globally.
      auto robust_stage = [&]() {
        tp.mixture()->robust_stage = true;
        const SolverReport r = window.Solve(s, kMonotone);
        out.iterations += r.iterations;
        usable = usable && r.usable;
        tp.mixture()->robust_stage = false;
        if (rounds > 1) tp.Refit(k_lo, k);
      };
      auto mixture_round = [&]() {
        const SolverReport r = window.Solve(s, kMonotone);
        out.iterations += r.iterations;
        usable = usable && r.usable;
        tp.Refit(k_lo, k);
      };
      if (mixture && reacquire) robust_stage();
      mixture_round();
      for (int r = 1; r < rounds; ++r) mixture_round();
      if (mixture && !reacquire && options.lock_los_share_min > 0.0) {
        // Lock-loss check on the newest ranges (TightOptions).
        long k_check = k;
        while (k_check > k_lo &&
               inputs.epochs[k].t_s - inputs.epochs[k_check - 1].t_s <=
                   options.lock_check_s)
          --k_check;
        const double share = tp.LosShare(k_check, k);
        VLOG(2) << "tight online t " << inputs.epochs[k].t_s << " LOS share "
                << share;
        if (share < options.lock_los_share_min) {
          ++lock_losses;
          robust_stage();
          for (int r = 0; r < rounds; ++r) mixture_round();
        }
      }
      if (options.lost_check_s > 0.0 && fix_at[v] >= 0) {
        // Lost (TightOptions::lost_check_s): every fix for lost_check_s
        // outside its lost_chi2 ellipse around the window's newest pose.
        const ReferenceFix& f = fixes[fix_at[v]];
        const Pose2 p = get_pose(v);
        const Eigen::Vector2d d =
            (Eigen::Vector2d(p.x_m, p.y_m) - f.utm_m).cwiseQuotient(f.sigma_m);
        const double t = inputs.epochs[k].t_s;
        VLOG(2) << "tight online t " << t << " fix q " << d.squaredNorm()
                << " sigma " << f.sigma_m.transpose();
        if (d.squaredNorm() <= options.lost_chi2) {
          lost_since_s = -1.0;
        } else if (lost_since_s < 0.0) {
          lost_since_s = t;
        } else if (t - lost_since_s >= options.lost_check_s) {
          // Restart at the fix, with the window's heading, as at the start:
          // from the next update the window begins at this epoch.
          VLOG(1) << "tight online t " << t << ": lost " << (t - lost_since_s)
                  << " s, restart at the fix";
          ++restarts;
          lost_since_s = -1.0;
          start_vehicle = v;
          start_prior[0] = f.utm_m.x() - st->shift.x();
          start_prior[1] = f.utm_m.y() - st->shift.y();
          start_prior[2] = p.yaw_rad;
          set_pose(v, Pose2(f.utm_m.x(), f.utm_m.y(), p.yaw_rad));
          first_epoch = k;
          restart_slide = true;
          tp.mixture()->mixture = options.mixture;
        }
      }
      ++out.updates;
      odometry_var_m2 = 0.0;
      if (!usable) ++out.unusable_iterations;
      out.iteration_s.push_back(Since(t0));
      out.online[v] = get_pose(v);
      if (options.output_lag_s > 0.0) {
        // The latest node at least output_lag_s old (within the window),
        // then the raw odometry from it to v.
        long k_lag = k;
        while (k_lag > k_lo && inputs.epochs[k].t_s - inputs.epochs[k_lag].t_s <
                                   options.output_lag_s)
          --k_lag;
        lag_anchor = inputs.epochs[k_lag].vehicle;
        lag_pose = get_pose(lag_anchor);
        for (int u = lag_anchor + 1; u <= v; ++u)
          lag_pose = lag_pose * raw_odometry(u);
        out.online[v] = lag_pose;
      }
    }
  }
  for (; final_done < nv; ++final_done)
    out.window_final[final_done] = get_pose(final_done);
  if (report) {
    tp.Report(report);
    report->gate = gate.counts();
    report->lock_losses = lock_losses;
    report->restarts = restarts;
    report->fold_trusted = fold_trusted;
    report->fold_untrusted = fold_untrusted;
  }
  out.total_s = Since(t_all);
  return out;
}

}  // namespace pgloc
