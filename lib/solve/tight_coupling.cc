#include "solve/tight_coupling.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "graph/pose_graph.h"
#include "solve/ceres_problem.h"
#include "solve/factors/clock_drift_factor.h"
#include "solve/factors/dcs_loss.h"
#include "solve/factors/max_mixture_pseudorange_factor.h"
#include "solve/factors/max_sum_mixture_pseudorange_factor.h"
#include "solve/factors/odometry_bias_factor.h"
#include "solve/factors/pose_prior_factor.h"
#include "solve/factors/pseudorange_factor.h"
#include "solve/factors/relative_pose_factor.h"
#include "solve/factors/scalar_difference_factor.h"
#include "solve/factors/scalar_prior_factor.h"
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
      !CheckRange("output_lag_s", output_lag_s, R::output_lag_s,
                  &range_error) ||
      !CheckRange("persist_odds", persist_odds, R::persist_odds, &range_error))
    return bad(range_error);
  return true;
}

namespace {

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

// Parameter blocks of the epoch states and the residual set-up shared by the
// global and the online back ends. Poses live in a CeresProblemState over
// the whole graph; epoch states in vectors sized once (stable addresses).
class TightProblem {
 public:
  TightProblem(const PoseGraph& graph, const PseudorangeInputs& inputs,
               const TightOptions& options)
      : graph_(graph), in_(inputs), o_(options) {
    mixture_.mixture = options.mixture;
    mixture_.robust_scale = options.loss_scale;
    InitCeresBlocks(graph, &poses_);
    const size_t n = inputs.epochs.size();
    height_.resize(n);
    drift_.assign(n, 0.0);
    clock_.resize(n);
    geometry_.resize(n);
    rejected_.resize(n);
    los_odds_.resize(n);
    for (size_t k = 0; k < n; ++k) {
      const PseudorangeEpochInputs& ep = inputs.epochs[k];
      height_[k] = ep.height_guess_m;
      for (const auto& m : ep.ranges) {
        geometry_[k].push_back(PseudorangeGeometry::Make(ep, m, poses_.shift));
        rejected_[k].push_back(false);
        los_odds_[k].push_back(1.0);
        bool known = false;
        for (const auto& [s, c] : clock_[k]) known = known || s == m.system;
        if (!known) clock_[k].push_back({m.system, 0.0});
      }
    }
  }

  double* Pose(int vehicle) {
    return poses_.blocks[graph_.vehicle_nodes[vehicle]].data();
  }
  CeresProblemState* poses() { return &poses_; }
  MixtureState* mixture() { return &mixture_; }

  double* Clock(size_t k, int system) {
    for (auto& [s, c] : clock_[k])
      if (s == system) return &c;
    LOG(FATAL) << "no clock state for system " << system;
    return nullptr;
  }

  // Range error e at the current state [m]; with gain, |de/d(east, north)|.
  double Error(size_t k, size_t i, double* gain = nullptr) {
    const PseudorangeMeasurement& m = in_.epochs[k].ranges[i];
    double de_dl[3];
    const double e =
        geometry_[k][i].Error(Pose(in_.epochs[k].vehicle), &height_[k],
                              Clock(k, m.system), gain ? de_dl : nullptr);
    if (gain) *gain = std::hypot(de_dl[0], de_dl[1]);
    return e;
  }

  // The clock of `system` at epoch k, or null if k has no range of it.
  const double* FindClock(size_t k, int system) const {
    for (const auto& [s, c] : clock_[k])
      if (s == system) return &c;
    return nullptr;
  }
  // Range i of epoch k stays out of the window (the online range gate).
  void Reject(size_t k, size_t i, bool rejected) { rejected_[k][i] = rejected; }
  // msm: range i of epoch k's LOS prior odds factor (persist_odds).
  void SetLosOdds(size_t k, size_t i, double odds) { los_odds_[k][i] = odds; }
  // Whether range i of epoch k is best explained by the LOS component now.
  bool IsLos(size_t k, size_t i) {
    return BestComponent(mixture_.mixture, Error(k, i),
                         in_.epochs[k].ranges[i].sigma_m) == 0;
  }
  bool Rejected(size_t k, size_t i) const { return rejected_[k][i]; }

  // Clocks at epoch k from its ranges at the current pose and height (the
  // median of range - distance per system: robust to reflections), and the
  // drift from the previous epoch's state where there is one.
  void InitEpochClocks(size_t k, long previous) {
    for (auto& [s, c] : clock_[k]) {
      std::vector<double> v;
      c = 0.0;
      for (size_t i = 0; i < in_.epochs[k].ranges.size(); ++i)
        if (in_.epochs[k].ranges[i].system == s) v.push_back(Error(k, i));
      c = Median(v);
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
  // [k0, k1] (no link leaves the range).
  void AddEpochs(size_t k0, size_t k1, ceres::Problem* problem) {
    for (size_t k = k0; k <= k1; ++k) {
      const PseudorangeEpochInputs& ep = in_.epochs[k];
      double* pose = Pose(ep.vehicle);
      for (size_t i = 0; i < ep.ranges.size(); ++i) {
        if (rejected_[k][i]) continue;
        const PseudorangeMeasurement& m = ep.ranges[i];
        double* clock = Clock(k, m.system);
        const PseudorangeGeometry& g = geometry_[k][i];
        switch (o_.error_model) {
          case PseudorangeErrorModel::kMaxMixture:
            problem->AddResidualBlock(
                MaxMixturePseudorangeCost::Create(g, m.sigma_m, &mixture_),
                nullptr, pose, &height_[k], clock);
            break;
          case PseudorangeErrorModel::kMaxSumMixture:
            problem->AddResidualBlock(
                MaxSumMixturePseudorangeCost::Create(g, m.sigma_m, &mixture_,
                                                     &los_odds_[k][i]),
                nullptr, pose, &height_[k], clock);
            break;
          case PseudorangeErrorModel::kGaussian:
            problem->AddResidualBlock(PseudorangeCost::Create(g, m.sigma_m),
                                      nullptr, pose, &height_[k], clock);
            break;
          case PseudorangeErrorModel::kHuber:
            problem->AddResidualBlock(PseudorangeCost::Create(g, m.sigma_m),
                                      new ceres::HuberLoss(o_.loss_scale), pose,
                                      &height_[k], clock);
            break;
          case PseudorangeErrorModel::kCauchy:
            problem->AddResidualBlock(PseudorangeCost::Create(g, m.sigma_m),
                                      new ceres::CauchyLoss(o_.loss_scale),
                                      pose, &height_[k], clock);
            break;
          case PseudorangeErrorModel::kDcs:
            problem->AddResidualBlock(PseudorangeCost::Create(g, m.sigma_m),
                                      new DcsLoss(o_.dcs_phi), pose,
                                      &height_[k], clock);
            break;
        }
      }
      if (k == k0) continue;
      AddWalks(k, problem);
      AddClockLinks(k, k0, k, problem);
    }
  }

  void AddHeightPrior(size_t k, ceres::Problem* problem) {
    problem->AddResidualBlock(
        ScalarPriorCost::Create(
            in_.epochs[k].height_guess_m,
            1.0 / (o_.height_prior_sigma_m * o_.height_prior_sigma_m)),
        nullptr, &height_[k]);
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
  std::vector<double*> Clocks(size_t k) {
    std::vector<double*> out;
    for (auto& [s, c] : clock_[k]) out.push_back(&c);
    return out;
  }

  // The links that cross from epochs [a, b) to epochs [b, k_cur] (AddEpochs
  // adds only links inside its range): drift and height b-1 -> b, and each
  // clock from its latest earlier epoch with the system, where that is in
  // [a, b).
  void AddCrossingLinks(size_t a, size_t b, size_t k_cur,
                        ceres::Problem* problem) {
    if (b > k_cur || b == 0 || b <= a) return;
    AddWalks(b, problem);
    for (size_t k = b; k <= k_cur; ++k) AddClockLinks(k, a, b, problem);
  }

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

  void Refit(size_t k0, size_t k1) {
    if (!o_.self_tune || !IsMixtureModel(o_.error_model)) return;
    std::vector<double> e, sigma;
    // The mixture models what the window holds: the gated ranges are out.
    Residuals(k0, k1, &e, &sigma, true);
    FitNlosMixture(e, sigma, o_.fit, &mixture_.mixture);
  }

  // Share of the (not gated) ranges of epochs [k0, k1] whose best mixture
  // component is LOS at the current state; 1 without ranges.
  double LosShare(size_t k0, size_t k1) {
    std::vector<double> e, sigma;
    Residuals(k0, k1, &e, &sigma, true);
    int los = 0;
    for (size_t i = 0; i < e.size(); ++i)
      los += BestComponent(mixture_.mixture, e[i], sigma[i]) == 0;
    return e.empty() ? 1.0 : double(los) / e.size();
  }

  void Report(TightReport* report) {
    report->epochs = static_cast<int>(in_.epochs.size());
    report->mixture = mixture_.mixture;
    std::vector<double> sigma;
    if (!in_.epochs.empty())
      Residuals(0, in_.epochs.size() - 1, &report->residual_m, &sigma);
    report->ranges = static_cast<int>(report->residual_m.size());
    int nlos = 0;
    for (size_t i = 0; i < sigma.size(); ++i)
      nlos += BestComponent(mixture_.mixture, report->residual_m[i], sigma[i]);
    report->nlos_share = sigma.empty() ? 0.0 : double(nlos) / sigma.size();
    report->states.resize(in_.epochs.size());
    for (size_t k = 0; k < in_.epochs.size(); ++k) {
      report->states[k].height_m = height_[k];
      report->states[k].drift_mps = drift_[k];
      report->states[k].clock_m = clock_[k];
    }
  }

 private:
  // Drift and height random walks from epoch k - 1 to k.
  void AddWalks(size_t k, ceres::Problem* problem) {
    const double dt = in_.epochs[k].t_s - in_.epochs[k - 1].t_s;
    if (!(dt > 0.0)) return;
    problem->AddResidualBlock(
        ScalarDifferenceCost::Create(0.0,
                                     1.0 / (o_.drift_walk_mps_per_sqrt_s *
                                            o_.drift_walk_mps_per_sqrt_s * dt)),
        nullptr, &drift_[k - 1], &drift_[k]);
    problem->AddResidualBlock(
        ScalarDifferenceCost::Create(0.0,
                                     1.0 / (o_.height_walk_m_per_sqrt_s *
                                            o_.height_walk_m_per_sqrt_s * dt)),
        nullptr, &height_[k - 1], &height_[k]);
  }

  // Each clock of epoch k linked to its system's latest earlier epoch j >=
  // j_min, if that j is below j_end.
  void AddClockLinks(size_t k, size_t j_min, size_t j_end,
                     ceres::Problem* problem) {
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
                  dt, o_.clock_walk_m_per_sqrt_s * std::sqrt(dt)),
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
  bool first_rate_pending_ = true;  // the first epoch's drift is unknown
  CeresProblemState poses_;
  std::vector<double> height_, drift_;
  std::vector<std::vector<std::pair<int, double>>> clock_;
  std::vector<std::vector<PseudorangeGeometry>> geometry_;
  std::vector<std::vector<bool>> rejected_;
  std::vector<std::vector<double>> los_odds_;  // msm's per-range prior odds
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

// What the online window carries of the states that left it: a dense
// Gaussian prior on raw parameter blocks (poses, 3 values stored relative
// to the solver's shift; epoch and bias states, 1 value), the
// marginalisation's MarginalPrior (solve/marginal_prior.h) with its cost
// MakeMarginalPriorCost at a zero shift (x0 holds the raw block values).
struct BlockPrior {
  std::vector<double*> blocks;
  MarginalPrior prior;  // nodes unused; sizes, x0, S, r0 per block
  bool empty() const {
    return blocks.empty() || prior.sqrt_information.rows() == 0;
  }
  ceres::CostFunction* MakeCost() const {
    return MakeMarginalPriorCost(prior, Eigen::Vector2d::Zero());
  }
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
                             const PseudorangeInputs& inputs, int start_vehicle,
                             const Pose2& start_pose,
                             const TightOptions& options, TightReport* report) {
  CHECK(options.IsValid(nullptr));
  const auto t_all = std::chrono::steady_clock::now();
  const int nv = static_cast<int>(graph.vehicle_nodes.size());
  CHECK(start_vehicle >= 0 && start_vehicle < nv);
  HoppingResult out;
  out.online.assign(nv, Pose2());
  out.window_final.assign(nv, Pose2());
  out.in_graph.assign(nv, false);
  out.windows = 1;

  TightProblem tp(graph, inputs, options);
  tp.mixture()->outlier_weight = options.outlier_weight;
  tp.mixture()->outlier_sigma_m = options.outlier_sigma_m;
  CeresProblemState* st = tp.poses();
  std::vector<int> vehicle_of(graph.nodes.size(), -1);
  for (int v = 0; v < nv; ++v) vehicle_of[graph.vehicle_nodes[v]] = v;
  // Edges by the vehicle they arrive at, and each bias node's prior / walk.
  std::vector<std::vector<int>> arrivals(nv);
  std::vector<int> bias_prior(graph.nodes.size(), -1);
  std::vector<std::vector<int>> bias_walks(graph.nodes.size());
  for (size_t e = 0; e < graph.edges.size(); ++e) {
    const Edge& edge = graph.edges[e];
    if (edge.kind == EdgeKind::kOdometry && vehicle_of[edge.to] >= 0)
      arrivals[vehicle_of[edge.to]].push_back(static_cast<int>(e));
    if (edge.kind == EdgeKind::kBiasPrior) bias_prior[edge.to] = e;
    if (edge.kind == EdgeKind::kBiasWalk) bias_walks[edge.to].push_back(e);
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
  const double start_prior[3] = {start_pose.x_m - st->shift.x(),
                                 start_pose.y_m - st->shift.y(),
                                 start_pose.yaw_rad};
  // Marginalisation (options.marginalize): the prior carried, which factors
  // it has absorbed, and the previous window's start.
  BlockPrior prior;
  std::vector<bool> bias_prior_folded(graph.nodes.size(), false);
  std::vector<bool> bias_walk_folded(graph.edges.size(), false);
  std::vector<std::vector<int>> bias_walks_from(graph.nodes.size());
  for (size_t e = 0; e < graph.edges.size(); ++e)
    if (graph.edges[e].kind == EdgeKind::kBiasWalk)
      bias_walks_from[graph.edges[e].from].push_back(static_cast<int>(e));
  bool start_folded = false;
  long prev_k_lo = -1;
  int prev_v_lo = -1;
  const double* block_base = st->blocks.front().data();
  auto node_of_block = [&](const double* p) -> long {
    const long i = (p - block_base) / 3;
    if (p < block_base || i >= static_cast<long>(st->blocks.size()) ||
        st->blocks[i].data() != p)
      return -1;
    return i;
  };
  // Folds the factors of the states leaving (epochs [a, b), vehicles
  // [va, vb)) and the old prior into a new prior on what they touch
  // (lib/solve/marginalization.h's Schur complement). False if the
  // linearisation fails; the caller then holds the window's first node.
  auto marginalize = [&](long a, long b, int va, int vb, int v, long k) {
    ceres::Problem m(CeresProblemOptions());
    if (!prior.empty())
      m.AddResidualBlock(prior.MakeCost(), nullptr, prior.blocks);
    tp.AddEpochs(a, b - 1, &m);
    tp.AddCrossingLinks(a, b, k, &m);
    std::vector<int> m_bias;
    for (int u = va + 1; u <= vb; ++u) {
      for (int e : arrivals[u]) {
        const Edge& edge = graph.edges[e];
        const int f = vehicle_of[edge.from];
        if (f < va || f >= vb) continue;
        AddEdgeResidual(graph, edge, st, &m);
        if (edge.bias >= 0 &&
            std::find(m_bias.begin(), m_bias.end(), edge.bias) == m_bias.end())
          m_bias.push_back(edge.bias);
      }
    }
    // Bias states still used by the window stay; the others leave.
    std::vector<int> window_bias;
    for (int u = vb + 1; u <= v; ++u)
      for (int e : arrivals[u])
        if (graph.edges[e].bias >= 0 && vehicle_of[graph.edges[e].from] >= vb)
          window_bias.push_back(graph.edges[e].bias);
    std::vector<int> leaving_bias;
    for (int bn : m_bias) {
      if (!bias_prior_folded[bn] && bias_prior[bn] >= 0) {
        AddEdgeResidual(graph, graph.edges[bias_prior[bn]], st, &m);
        bias_prior_folded[bn] = true;
      }
      const bool used = std::find(window_bias.begin(), window_bias.end(), bn) !=
                        window_bias.end();
      const bool later = std::any_of(window_bias.begin(), window_bias.end(),
                                     [&](int w) { return w > bn; });
      if (!used && later) leaving_bias.push_back(bn);
    }
    for (int bn : leaving_bias) {
      for (int e : bias_walks_from[bn]) {
        if (bias_walk_folded[e]) continue;
        AddEdgeResidual(graph, graph.edges[e], st, &m);
        bias_walk_folded[e] = true;
      }
    }
    if (!start_folded && start_vehicle >= va && start_vehicle < vb) {
      m.AddResidualBlock(
          PosePriorCost::Create(
              start_prior,
              Eigen::Vector3d(1e3, 1e3, options.start_heading_sigma_rad)),
          nullptr, tp.Pose(start_vehicle));
      tp.AddHeightPrior(first_epoch, &m);
      start_folded = true;
    }
    std::vector<double*> blocks;
    m.GetParameterBlocks(&blocks);
    std::vector<double*> drop, keep;
    for (double* p : blocks) {
      const long id = node_of_block(p);
      bool leaving = false;
      if (id >= 0 && vehicle_of[id] >= 0) {
        leaving = vehicle_of[id] < vb;
        m.SetManifold(p, new Pose2Manifold);
      } else if (id >= 0) {
        leaving = std::find(leaving_bias.begin(), leaving_bias.end(), id) !=
                  leaving_bias.end();
      } else {
        const long j = tp.EpochOfState(p, 0, k);
        CHECK_GE(j, 0) << "unknown parameter block";
        leaving = j < b;
      }
      (leaving ? drop : keep).push_back(p);
    }
    // The one linearise-and-eliminate (solve/marginalization.h).
    const StatusOr<LinearSystem> schur = LinearizeAndEliminate(&m, drop, keep);
    if (!schur.ok()) return false;
    BlockPrior next;
    next.blocks = keep;
    int dimension = 0;
    for (double* p : keep) dimension += m.ParameterBlockSize(p);
    next.prior.x0.resize(dimension);
    int c = 0;
    for (double* p : keep) {
      const int size = m.ParameterBlockSize(p);
      next.prior.sizes.push_back(size);
      for (int i = 0; i < size; ++i) next.prior.x0[c++] = p[i];
    }
    FactorInformation(*schur, MarginalizationOptions(),
                      &next.prior.sqrt_information, &next.prior.offset);
    prior = std::move(next);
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
          const double* c = tp.FindClock(last_epoch, m.system);
          if (c == nullptr) continue;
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
      bool have_prior = false;
      if (options.marginalize) {
        if (prev_k_lo >= 0 && k_lo > prev_k_lo) {
          if (!marginalize(prev_k_lo, k_lo, prev_v_lo, v_lo, v, k)) {
            prior = BlockPrior();
            ++out.marginalization_failures;
          }
        }
        have_prior = !prior.empty();
        prev_k_lo = k_lo;
        prev_v_lo = v_lo;
      }
      ceres::Problem problem(CeresProblemOptions());
      std::vector<int> bias_nodes;
      for (int u = v_lo + 1; u <= v; ++u) {
        for (int e : arrivals[u]) {
          const Edge& edge = graph.edges[e];
          if (vehicle_of[edge.from] < v_lo) continue;
          AddEdgeResidual(graph, edge, st, &problem);
          if (edge.bias >= 0 && std::find(bias_nodes.begin(), bias_nodes.end(),
                                          edge.bias) == bias_nodes.end())
            bias_nodes.push_back(edge.bias);
        }
      }
      for (int b : bias_nodes) {
        if (bias_prior[b] >= 0 && !bias_prior_folded[b])
          AddEdgeResidual(graph, graph.edges[bias_prior[b]], st, &problem);
        for (int e : bias_walks[b]) {
          if (!bias_walk_folded[e] &&
              std::find(bias_nodes.begin(), bias_nodes.end(),
                        graph.edges[e].from) != bias_nodes.end())
            AddEdgeResidual(graph, graph.edges[e], st, &problem);
        }
      }
      if (have_prior)
        problem.AddResidualBlock(prior.MakeCost(), nullptr, prior.blocks);
      tp.AddEpochs(k_lo, k, &problem);
      if (v_lo == start_vehicle) {
        // Start: the ranges place the node; a weak heading prior gives a
        // standing car a heading. Its height is free with a weak prior.
        problem.AddResidualBlock(
            PosePriorCost::Create(
                start_prior,
                Eigen::Vector3d(1e3, 1e3, options.start_heading_sigma_rad)),
            nullptr, tp.Pose(start_vehicle));
        tp.AddHeightPrior(k_lo, &problem);
      } else if (!have_prior) {
        problem.SetParameterBlockConstant(tp.Pose(v_lo));
        problem.SetParameterBlockConstant(tp.Height(k_lo));
      }
      for (int u = v_lo; u <= v; ++u) {
        double* b = tp.Pose(u);
        if (problem.HasParameterBlock(b))
          problem.SetManifold(b, new Pose2Manifold);
      }
      SolverOptions s;
      ceres::Solver::Summary summary;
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
        ceres::Solve(LmOptions(options.max_iterations_online, s), &problem,
                     &summary);
        out.iterations += static_cast<int>(summary.iterations.size());
        usable = usable && summary.IsSolutionUsable();
        tp.mixture()->robust_stage = false;
        if (rounds > 1) tp.Refit(k_lo, k);
      };
      auto mixture_round = [&]() {
        ceres::Solve(LmOptions(options.max_iterations_online, s), &problem,
                     &summary);
        out.iterations += static_cast<int>(summary.iterations.size());
        usable = usable && summary.IsSolutionUsable();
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
  }
  out.total_s = Since(t_all);
  return out;
}

}  // namespace pgloc
