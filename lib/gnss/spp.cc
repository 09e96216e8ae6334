#include "gnss/spp.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include "common/angles.h"
#include "geo/ecef.h"
#include "gnss/raim.h"

namespace pgloc {
namespace {

// Reciprocal condition number of H^T W H below which the geometry counts as
// singular (the position columns are unit vectors and the clock columns 0/1,
// so the normal matrix is well scaled and no further normalisation is needed).
constexpr double kMinRcond = 1e-12;
// A satellite whose residual variance Q_rr,ii is below this share of its
// a-priori variance is (almost) alone in determining some unknown (e.g. the
// only satellite of its system): its residual is ~0 whatever its error, so
// it cannot be tested and is never the one excluded [-].
constexpr double kMinResidualVarianceShare = 1e-6;

// ChiSquareQuantile(p, dof) of one false-alarm probability, each dof computed
// once (a bisection of ~40 incomplete-gamma evaluations that every epoch's
// tests would otherwise repeat): the same values, looked up.
class QuantileCache {
 public:
  explicit QuantileCache(double p) : p_(p) {}
  double operator()(int dof) {
    if (dof < 1) return ChiSquareQuantile(p_, dof);
    if (static_cast<size_t>(dof) >= by_dof_.size())
      by_dof_.resize(dof + 1, -1.0);
    double& q = by_dof_[dof];
    if (q < 0.0) q = ChiSquareQuantile(p_, dof);
    return q;
  }

 private:
  double p_;
  std::vector<double> by_dof_;  // -1: not computed yet
};

// A satellite that passed the masks.
struct Candidate {
  Eigen::Vector3d sat_m;
  double range_m = 0.0;
  double variance_m2 = 1.0;
  int system = 1;
  SatelliteId id;
};

struct UsedRange {
  Eigen::Vector3d sat_m;
  double range_m;
  double weight;  // 1 / variance [1/m^2]
  int column;     // clock column in the state vector
};

// One weighted least-squares solution on a fixed satellite set.
struct Fit {
  Eigen::VectorXd state;  // [x, y, z, clock columns...]
  Eigen::MatrixXd h;      // design matrix at the solution
  Eigen::VectorXd r;      // residuals (observed - computed)
  Eigen::VectorXd w;      // weights
  Eigen::MatrixXd cov;    // (H^T W H)^-1
  std::map<int, int> column_of_system;
  std::vector<int> candidate;  // candidate index of each used range
  int iterations = 0;
};

bool Fail(std::string* why_not, const std::string& reason,
          const std::string& details) {
  if (why_not != nullptr) *why_not = reason + ": " + details;
  return false;
}

std::string Fmt(const char* format, double a) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, a);
  return buf;
}

// Satellite position rotated by the Earth's rotation during the signal's
// travel time, from the transmission-time ECEF frame into the reception-time
// frame.
Eigen::Vector3d SagnacRotated(const Eigen::Vector3d& sat_m,
                              const Eigen::Vector3d& rx_m) {
  const double theta =
      kWgs84EarthRotationRadps * (sat_m - rx_m).norm() / kSpeedOfLightMps;
  const double c = std::cos(theta), s = std::sin(theta);
  return Eigen::Vector3d(c * sat_m.x() + s * sat_m.y(),
                         -s * sat_m.x() + c * sat_m.y(), sat_m.z());
}

// Design matrix and residuals (observed - computed) at `state`.
void Linearize(const std::vector<UsedRange>& used, const Eigen::VectorXd& state,
               Eigen::MatrixXd* h, Eigen::VectorXd* r) {
  const Eigen::Vector3d x = state.head<3>();
  const int m = static_cast<int>(used.size());
  h->setZero(m, state.size());
  r->resize(m);
  for (int i = 0; i < m; ++i) {
    const Eigen::Vector3d los = SagnacRotated(used[i].sat_m, x) - x;
    const double rho = los.norm();
    h->row(i).head<3>() = -los.transpose() / rho;
    (*h)(i, used[i].column) = 1.0;
    (*r)(i) = used[i].range_m - (rho + state(used[i].column));
  }
}

double ModelVariance(const Pseudorange& pr, const SppOptions& o) {
  const double el_deg =
      std::isfinite(pr.elevation_deg)
          ? std::max(pr.elevation_deg, o.model_min_elevation_deg)
          : o.model_min_elevation_deg;
  const double sin_el = std::sin(DegToRad(el_deg));
  double var =
      o.model_a_m * o.model_a_m + o.model_b_m * o.model_b_m / (sin_el * sin_el);
  if (o.model_cn0_m2hz > 0.0) {
    var += std::isfinite(pr.cn0_dbhz)
               ? o.model_cn0_m2hz * std::pow(10.0, -0.1 * pr.cn0_dbhz)
               : o.default_sigma_m * o.default_sigma_m;
  }
  if (pr.system == 4) var *= o.glonass_sigma_factor * o.glonass_sigma_factor;
  return var;
}

double RangeVariance(const Pseudorange& pr, const SppOptions& o) {
  const double fallback = o.default_sigma_m * o.default_sigma_m;
  const double file = pr.variance_m2 > 0.0 && std::isfinite(pr.variance_m2)
                          ? pr.variance_m2
                          : fallback;
  switch (o.weighting) {
    case SppWeighting::kFile:
      return file;
    case SppWeighting::kConstant:
      return fallback;
    case SppWeighting::kModel:
      return ModelVariance(pr, o);
    case SppWeighting::kFilePlusModel:
      return file + ModelVariance(pr, o);
  }
  return fallback;
}

// llt.rcond() > kMinRcond, usually without Eigen's estimate (a quarter of
// the SPP time): the true reciprocal condition number in the 1-norm is at
// least 1 / (||L||_1 ||L||_inf ||L^-1||_1 ||L^-1||_inf) for A = L L^T, and
// Eigen's estimate is at least the true value (its ||A^-1||_1 estimate is a
// lower bound, Higham 1988), so when that bound clears kMinRcond with a
// margin of 100 the estimate does too; otherwise the estimate decides, as
// before. The decision is the same either way.
bool WellConditioned(const Eigen::LLT<Eigen::MatrixXd>& llt) {
  const Eigen::MatrixXd& f = llt.matrixLLT();  // L in the lower triangle
  const int n = static_cast<int>(f.rows());
  constexpr int kMax = 16;  // 3 + one clock per system: at most 9
  if (n < 1 || n > kMax) return llt.rcond() > kMinRcond;
  // L^-1 by forward substitution, column by column (lower triangular).
  double inv[kMax][kMax] = {};
  for (int c = 0; c < n; ++c) {
    for (int r = c; r < n; ++r) {
      double sum = r == c ? 1.0 : 0.0;
      for (int k = c; k < r; ++k) sum -= f(r, k) * inv[k][c];
      inv[r][c] = sum / f(r, r);
    }
  }
  double l_1 = 0.0, l_inf = 0.0, inv_1 = 0.0, inv_inf = 0.0;
  for (int a = 0; a < n; ++a) {
    double col_l = 0.0, row_l = 0.0, col_inv = 0.0, row_inv = 0.0;
    for (int b = 0; b < n; ++b) {
      if (b >= a) col_l += std::fabs(f(b, a)), col_inv += std::fabs(inv[b][a]);
      if (b <= a) row_l += std::fabs(f(a, b)), row_inv += std::fabs(inv[a][b]);
    }
    l_1 = std::max(l_1, col_l);
    l_inf = std::max(l_inf, row_l);
    inv_1 = std::max(inv_1, col_inv);
    inv_inf = std::max(inv_inf, row_inv);
  }
  const double bound = l_1 * l_inf * inv_1 * inv_inf;
  if (std::isfinite(bound) && bound > 0.0 && 1.0 / bound > 100.0 * kMinRcond)
    return true;
  return llt.rcond() > kMinRcond;
}

// Gauss-Newton on the candidates with active[i]; the clocks restart at 0
// each time (they enter linearly, so the first step sets them).
bool SolveSubset(const std::vector<Candidate>& candidates,
                 const std::vector<bool>& active, const Eigen::Vector3d& start,
                 int max_iterations, const SppOptions& options, Fit* fit,
                 std::string* why_not) {
  fit->column_of_system.clear();
  fit->candidate.clear();
  std::vector<UsedRange> used;
  for (int i = 0; i < static_cast<int>(candidates.size()); ++i) {
    if (!active[i]) continue;
    const Candidate& c = candidates[i];
    used.push_back({c.sat_m, c.range_m, 1.0 / c.variance_m2, c.system});
    fit->column_of_system.emplace(c.system, 0);
    fit->candidate.push_back(i);
  }
  int next_column = 3;
  for (auto& [system, column] : fit->column_of_system) column = next_column++;
  for (UsedRange& u : used) u.column = fit->column_of_system.at(u.column);

  const int m = static_cast<int>(used.size());
  const int n = next_column;
  const int needed = n + options.min_redundancy;
  if (m < needed) {
    return Fail(why_not, "too few satellites",
                std::to_string(m) + " usable, need " + std::to_string(needed) +
                    " (" + std::to_string(n - 3) +
                    " system clocks, redundancy " +
                    std::to_string(options.min_redundancy) + ")");
  }

  fit->state = Eigen::VectorXd::Zero(n);
  fit->state.head<3>() = start;
  fit->w.resize(m);
  for (int i = 0; i < m; ++i) fit->w(i) = used[i].weight;

  Eigen::LLT<Eigen::MatrixXd> llt;
  bool converged = false;
  int iterations = 0;
  double last_step = 0.0;
  while (iterations < max_iterations) {
    Linearize(used, fit->state, &fit->h, &fit->r);
    const Eigen::MatrixXd hw = fit->h.transpose() * fit->w.asDiagonal();
    llt.compute(hw * fit->h);
    if (llt.info() != Eigen::Success || !WellConditioned(llt)) {
      return Fail(why_not, "singular geometry",
                  "normal matrix reciprocal condition " +
                      Fmt("%.3g", llt.rcond()) + " at iteration " +
                      std::to_string(iterations + 1));
    }
    const Eigen::VectorXd dx = llt.solve(hw * fit->r);
    ++iterations;
    if (!dx.allFinite()) {
      return Fail(why_not, "not converged", "non-finite update");
    }
    fit->state += dx;
    last_step = dx.norm();
    if (last_step < options.convergence_m) {
      converged = true;
      break;
    }
  }
  fit->iterations = iterations;
  if (!converged) {
    return Fail(why_not, "not converged",
                "last update " + Fmt("%.3g", last_step) + " m after " +
                    std::to_string(iterations) + " iterations");
  }

  // Covariance and residuals at the final state.
  Linearize(used, fit->state, &fit->h, &fit->r);
  llt.compute(fit->h.transpose() * fit->w.asDiagonal() * fit->h);
  if (llt.info() != Eigen::Success || !WellConditioned(llt)) {
    return Fail(why_not, "singular geometry",
                "normal matrix reciprocal condition " +
                    Fmt("%.3g", llt.rcond()) + " at the solution");
  }
  fit->cov = llt.solve(Eigen::MatrixXd::Identity(n, n));
  return true;
}

// The used ranges (indices into fit) FDE may exclude next, largest
// normalised residual |r_i| / sqrt(Q_rr,ii) first: those whose removal keeps
// min_redundancy, that can be tested (Q_rr,ii > 0), and, with
// fde_positive_only, whose residual is positive.
std::vector<int> ExclusionCandidates(const Fit& fit,
                                     const std::vector<Candidate>& candidates,
                                     const SppOptions& options) {
  const int m = static_cast<int>(fit.r.size());
  const int n = static_cast<int>(fit.state.size());
  std::map<int, int> per_system;
  for (int k : fit.candidate) ++per_system[candidates[k].system];
  std::vector<std::pair<double, int>> scored;
  for (int i = 0; i < m; ++i) {
    const int system = candidates[fit.candidate[i]].system;
    // Removing the last satellite of a system also removes its clock.
    const int n_after = n - (per_system[system] == 1 ? 1 : 0);
    if ((m - 1) - n_after < options.min_redundancy) continue;
    const double var = 1.0 / fit.w(i);
    const double q = var - fit.h.row(i) * fit.cov * fit.h.row(i).transpose();
    if (!(q > kMinResidualVarianceShare * var)) continue;
    if (options.fde_positive_only && !(fit.r(i) > 0.0)) continue;
    scored.emplace_back(std::fabs(fit.r(i)) / std::sqrt(q), i);
  }
  std::sort(scored.begin(), scored.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<int> order;
  order.reserve(scored.size());
  for (const auto& [w_test, i] : scored) order.push_back(i);
  return order;
}

// The robust start (RobustStart): IRLS from `fit`, then every range whose
// normalised residual at the robust solution exceeds the w-test critical
// value sqrt(chi2_1(1 - fde_false_alarm)) (3.29 at 1e-3) is excluded, the
// largest first, as long as fde_max_exclusions, fde_min_satellites and
// min_redundancy allow; `fit` becomes the least-squares solution of the
// satellites kept. False (why_not set) only if that solution fails.
bool RobustStartScreen(const std::vector<Candidate>& candidates,
                       const SppOptions& options, QuantileCache* quantile,
                       std::vector<bool>* active, Fit* fit,
                       std::vector<SatelliteId>* excluded, int* iterations,
                       std::string* why_not) {
  const bool one_sided =
      options.fde_robust_start == RobustStart::kOneSidedCauchy;
  auto normalised = [&](const Fit& f, int i) {
    return f.r(i) / std::sqrt(candidates[f.candidate[i]].variance_m2);
  };
  std::vector<Candidate> reweighted = candidates;
  const double s = options.fde_robust_scale;
  for (int it = 0; it < options.fde_robust_iterations; ++it) {
    for (int i = 0; i < static_cast<int>(fit->r.size()); ++i) {
      const double u = normalised(*fit, i);
      const double weight =
          one_sided && u <= 0.0 ? 1.0 : 1.0 / (1.0 + (u / s) * (u / s));
      const int k = fit->candidate[i];
      reweighted[k].variance_m2 = candidates[k].variance_m2 / weight;
    }
    Fit next;
    std::string ignored;
    if (!SolveSubset(reweighted, *active, fit->state.head<3>(),
                     options.max_iterations, options, &next, &ignored)) {
      break;  // keep the last robust solution
    }
    *iterations += next.iterations;
    const double moved = (next.state.head<3>() - fit->state.head<3>()).norm();
    *fit = std::move(next);
    if (moved < 0.01) break;
  }

  std::vector<std::pair<double, int>> order;  // (score, candidate), largest
  for (int i = 0; i < static_cast<int>(fit->r.size()); ++i) {
    const double u = normalised(*fit, i);
    order.emplace_back(one_sided ? u : std::fabs(u), fit->candidate[i]);
  }
  std::sort(order.begin(), order.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  const double critical = std::sqrt((*quantile)(1));
  int kept = static_cast<int>(fit->r.size());
  // The probes all start where *fit is (it does not move in this loop), so
  // the last one that succeeded is already the least-squares solution of
  // the satellites kept: the refit below would repeat it bit for bit.
  std::optional<Fit> last_probe;
  for (const auto& [score, k] : order) {
    if (score <= critical) break;
    if (static_cast<int>(excluded->size()) >= options.fde_max_exclusions ||
        kept - 1 < options.fde_min_satellites) {
      break;
    }
    std::vector<bool> trial = *active;
    trial[k] = false;
    Fit probe;
    std::string ignored;
    if (!SolveSubset(candidates, trial, fit->state.head<3>(),
                     options.max_iterations, options, &probe, &ignored)) {
      continue;  // e.g. the redundancy would run out: keep this one
    }
    *active = std::move(trial);
    excluded->push_back(candidates[k].id);
    --kept;
    last_probe = std::move(probe);
  }
  Fit refit;
  if (last_probe.has_value()) {
    refit = std::move(*last_probe);
  } else if (!SolveSubset(candidates, *active, fit->state.head<3>(),
                          options.max_iterations, options, &refit, why_not)) {
    return false;
  }
  *iterations += refit.iterations;
  *fit = std::move(refit);
  return true;
}

}  // namespace

StatusOr<SppWeighting> ParseSppWeighting(const std::string& text) {
  if (text == "file") return SppWeighting::kFile;
  if (text == "constant") return SppWeighting::kConstant;
  if (text == "model") return SppWeighting::kModel;
  if (text == "file+model") return SppWeighting::kFilePlusModel;
  return InvalidArgumentError("unknown SPP weighting '" + text +
                              "' (expected file|constant|model|file+model)");
}

std::string SppWeightingName(SppWeighting weighting) {
  switch (weighting) {
    case SppWeighting::kFile:
      return "file";
    case SppWeighting::kConstant:
      return "constant";
    case SppWeighting::kModel:
      return "model";
    case SppWeighting::kFilePlusModel:
      return "file+model";
  }
  return "?";
}

StatusOr<RobustStart> ParseRobustStart(const std::string& text) {
  if (text == "none") return RobustStart::kNone;
  if (text == "cauchy") return RobustStart::kCauchy;
  if (text == "one_sided_cauchy") return RobustStart::kOneSidedCauchy;
  return InvalidArgumentError("unknown robust start '" + text +
                              "' (expected none|cauchy|one_sided_cauchy)");
}

std::string RobustStartName(RobustStart start) {
  switch (start) {
    case RobustStart::kNone:
      return "none";
    case RobustStart::kCauchy:
      return "cauchy";
    case RobustStart::kOneSidedCauchy:
      return "one_sided_cauchy";
  }
  return "?";
}

SppOptions SppOptions::Naive() {
  SppOptions o;
  o.weighting = SppWeighting::kFile;
  o.default_sigma_m = 5.0;
  o.glonass_sigma_factor = 1.0;
  o.fde = false;
  o.fde_positive_only = false;
  o.fde_drop_unresolved = false;
  o.scale_by_variance_factor = true;
  o.min_variance_factor = 1.0;
  o.covariance_inflation = 1.0;
  o.ep_floor_m = 0.0;
  o.elevation_mask_deg = 0.0;
  o.min_cn0_dbhz = 0.0;
  return o;
}

bool SppOptions::IsValid(std::string* error) const {
  auto bad = [error](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  auto finite_nonneg = [](double v) { return v >= 0.0 && std::isfinite(v); };
  if (min_redundancy < 0) return bad("min_redundancy must be >= 0");
  if (max_iterations < 1) return bad("max_iterations must be >= 1");
  if (max_iterations_cold < 1) return bad("max_iterations_cold must be >= 1");
  if (!(convergence_m > 0.0)) return bad("convergence_m must be > 0");
  if (!(elevation_mask_deg >= 0.0 && elevation_mask_deg < 90.0)) {
    return bad("elevation_mask_deg must be in [0, 90)");
  }
  if (!finite_nonneg(min_cn0_dbhz)) return bad("min_cn0_dbhz must be >= 0");
  if ((system_mask & 0x3F) == 0) {
    return bad("system_mask selects no system (1|2|4|8|16|32)");
  }
  if (!(default_sigma_m > 0.0 && std::isfinite(default_sigma_m))) {
    return bad("default_sigma_m must be > 0");
  }
  if (!finite_nonneg(model_a_m)) return bad("model_a_m must be >= 0");
  if (!finite_nonneg(model_b_m)) return bad("model_b_m must be >= 0");
  if (!finite_nonneg(model_cn0_m2hz)) {
    return bad("model_cn0_m2hz must be >= 0");
  }
  if ((weighting == SppWeighting::kModel) && model_a_m == 0.0 &&
      model_b_m == 0.0 && model_cn0_m2hz == 0.0) {
    return bad("model_a_m, model_b_m, model_cn0_m2hz: all 0 give no variance");
  }
  if (!(model_min_elevation_deg > 0.0 && model_min_elevation_deg <= 90.0)) {
    return bad("model_min_elevation_deg must be in (0, 90]");
  }
  if (!(glonass_sigma_factor > 0.0 && std::isfinite(glonass_sigma_factor))) {
    return bad("glonass_sigma_factor must be > 0");
  }
  if (!(fde_false_alarm > 0.0 && fde_false_alarm < 1.0)) {
    return bad("fde_false_alarm must be in (0, 1)");
  }
  if (!(fde_robust_scale > 0.0 && std::isfinite(fde_robust_scale))) {
    return bad("fde_robust_scale must be > 0");
  }
  if (fde_robust_iterations < 1) {
    return bad("fde_robust_iterations must be >= 1");
  }
  if (fde_max_exclusions < 0) return bad("fde_max_exclusions must be >= 0");
  if (fde_min_satellites < 0) return bad("fde_min_satellites must be >= 0");
  if (!finite_nonneg(min_variance_factor)) {
    return bad("min_variance_factor must be >= 0");
  }
  if (!finite_nonneg(ep_floor_m)) return bad("ep_floor_m must be >= 0");
  if (!(covariance_inflation > 0.0 && std::isfinite(covariance_inflation))) {
    return bad("covariance_inflation must be > 0");
  }
  if (!(max_abs_altitude_m > 0.0)) return bad("max_abs_altitude_m must be > 0");
  return true;
}

double PseudorangeVariance(const Pseudorange& pr, const SppOptions& options) {
  return RangeVariance(pr, options);
}

Eigen::Vector3d SagnacCorrectedSatellite(const Eigen::Vector3d& sat_ecef_m,
                                         const Eigen::Vector3d& rx_ecef_m) {
  return SagnacRotated(sat_ecef_m, rx_ecef_m);
}

namespace {
std::optional<SppSolution> SolveSppWith(const PseudorangeEpoch& epoch,
                                        const SppOptions& options,
                                        const Eigen::Vector3d* initial_ecef_m,
                                        QuantileCache* quantile,
                                        std::string* why_not) {
  std::string error;
  if (!options.IsValid(&error)) {
    Fail(why_not, "invalid options", error);
    return std::nullopt;
  }

  // Satellites that pass the masks, with their variances.
  std::vector<Candidate> candidates;
  candidates.reserve(epoch.ranges.size());
  for (const Pseudorange& pr : epoch.ranges) {
    if ((pr.system & options.system_mask) == 0) continue;
    if (!(std::isfinite(pr.range_m) && pr.range_m > 0.0)) continue;
    const Eigen::Vector3d sat(pr.sat_ecef_m[0], pr.sat_ecef_m[1],
                              pr.sat_ecef_m[2]);
    if (!sat.allFinite() || sat.norm() < 1e6) continue;
    if (options.elevation_mask_deg > 0.0 && std::isfinite(pr.elevation_deg) &&
        pr.elevation_deg < options.elevation_mask_deg) {
      continue;
    }
    if (options.min_cn0_dbhz > 0.0 && std::isfinite(pr.cn0_dbhz) &&
        pr.cn0_dbhz < options.min_cn0_dbhz) {
      continue;
    }
    Candidate c;
    c.sat_m = sat;
    c.range_m = pr.range_m;
    c.variance_m2 = RangeVariance(pr, options);
    c.system = pr.system;
    c.id = {pr.system, pr.sat_id};
    candidates.push_back(c);
  }

  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  if (initial_ecef_m != nullptr) start = *initial_ecef_m;
  int max_iterations = initial_ecef_m != nullptr ? options.max_iterations
                                                 : options.max_iterations_cold;
  std::vector<bool> active(candidates.size(), true);
  Fit fit;
  if (!SolveSubset(candidates, active, start, max_iterations, options, &fit,
                   why_not)) {
    return std::nullopt;
  }
  int iterations = fit.iterations;
  std::vector<SatelliteId> excluded;

  // Global test; when it fails, the robust start (if chosen), then
  // exclusion while it fails.
  auto test = [quantile](const Fit& f, double* statistic, double* threshold) {
    const int dof = static_cast<int>(f.r.size() - f.state.size());
    *statistic = f.r.dot(f.w.asDiagonal() * f.r);
    *threshold = dof > 0 ? (*quantile)(dof) : 0.0;
    return dof <= 0 || *statistic <= *threshold;
  };
  double statistic = 0.0, threshold = 0.0;
  bool passed = test(fit, &statistic, &threshold);
  if (options.fde && !passed &&
      options.fde_robust_start != RobustStart::kNone) {
    if (!RobustStartScreen(candidates, options, quantile, &active, &fit,
                           &excluded, &iterations, why_not)) {
      return std::nullopt;
    }
    passed = test(fit, &statistic, &threshold);
  }
  while (options.fde && !passed &&
         static_cast<int>(excluded.size()) < options.fde_max_exclusions &&
         static_cast<int>(fit.r.size()) - 1 >= options.fde_min_satellites &&
         // With redundancy 1 every normalised residual is the same: a fault
         // is detectable but not identifiable.
         fit.r.size() - fit.state.size() >= 2) {
    const std::vector<int> order =
        ExclusionCandidates(fit, candidates, options);
    if (order.empty()) break;
    // Excluding range i lowers T by exactly its squared normalised residual
    // (while its system keeps a clock), so the largest one is also the
    // exclusion leaving the smallest T: a greedy subset search would choose
    // the same.
    const int k = fit.candidate[order.front()];
    std::vector<bool> trial = active;
    trial[k] = false;
    Fit next;
    std::string ignored;
    if (!SolveSubset(candidates, trial, fit.state.head<3>(),
                     options.max_iterations, options, &next, &ignored)) {
      break;  // keep the last solvable set
    }
    iterations += next.iterations;
    active = std::move(trial);
    excluded.push_back(candidates[k].id);
    fit = std::move(next);
    passed = test(fit, &statistic, &threshold);
  }
  if (options.fde && options.fde_drop_unresolved && !passed) {
    Fail(why_not, "fault not excluded",
         "test statistic " + Fmt("%.1f", statistic) + " > threshold " +
             Fmt("%.1f", threshold) + " after " +
             std::to_string(excluded.size()) + " exclusions");
    return std::nullopt;
  }

  const int m = static_cast<int>(fit.r.size());
  const int n = static_cast<int>(fit.state.size());
  SppSolution sol;
  sol.ecef_m = fit.state.head<3>();
  EcefToGeodetic(sol.ecef_m, &sol.lat_deg, &sol.lon_deg, &sol.alt_m);
  if (!std::isfinite(sol.alt_m) ||
      std::fabs(sol.alt_m) > options.max_abs_altitude_m) {
    Fail(why_not, "implausible solution",
         "altitude " + Fmt("%.0f", sol.alt_m) + " m (limit " +
             Fmt("%.0f", options.max_abs_altitude_m) + " m)");
    return std::nullopt;
  }
  sol.variance_factor = m > n ? statistic / (m - n) : 1.0;
  const double factor =
      options.covariance_inflation *
      (options.scale_by_variance_factor
           ? std::max(sol.variance_factor, options.min_variance_factor)
           : 1.0);
  const Eigen::Matrix3d rot = EnuFromEcefRotation(sol.lat_deg, sol.lon_deg);
  sol.enu_cov_m2 =
      factor * rot * fit.cov.topLeftCorner<3, 3>() * rot.transpose();
  sol.enu_cov_m2.diagonal().array() += options.ep_floor_m * options.ep_floor_m;
  sol.epx_m = 2.0 * std::sqrt(sol.enu_cov_m2(0, 0));
  sol.epy_m = 2.0 * std::sqrt(sol.enu_cov_m2(1, 1));
  sol.epv_m = 2.0 * std::sqrt(sol.enu_cov_m2(2, 2));
  sol.num_used = m;
  for (const auto& [system, column] : fit.column_of_system) {
    sol.clock_m[system] = fit.state(column);
  }
  sol.residual_rms_m = std::sqrt(fit.r.squaredNorm() / m);
  sol.iterations = iterations;
  sol.excluded = std::move(excluded);
  sol.redundancy = m - n;
  sol.test_statistic = statistic;
  sol.test_threshold = threshold;
  sol.test_passed = passed;
  return sol;
}
}  // namespace

std::optional<SppSolution> SolveSpp(const PseudorangeEpoch& epoch,
                                    const SppOptions& options,
                                    const Eigen::Vector3d* initial_ecef_m,
                                    std::string* why_not) {
  QuantileCache quantile(1.0 - options.fde_false_alarm);
  return SolveSppWith(epoch, options, initial_ecef_m, &quantile, why_not);
}

std::vector<GnssFix> ComputeFixes(const std::vector<PseudorangeEpoch>& epochs,
                                  const SppOptions& options, SppStats* stats,
                                  std::vector<SppEpochReport>* reports) {
  SppStats local;
  SppStats& st = stats != nullptr ? *stats : local;
  st = SppStats();
  if (reports != nullptr) {
    reports->clear();
    reports->reserve(epochs.size());
  }
  std::vector<GnssFix> fixes;
  fixes.reserve(epochs.size());
  std::optional<Eigen::Vector3d> previous;
  QuantileCache quantile(1.0 - options.fde_false_alarm);
  auto starts_with = [](const std::string& s, const char* prefix) {
    return s.rfind(prefix, 0) == 0;
  };
  for (const PseudorangeEpoch& epoch : epochs) {
    ++st.epochs;
    std::string why_not;
    std::optional<SppSolution> sol;
    if (previous.has_value()) {
      sol = SolveSppWith(epoch, options, &*previous, &quantile, &why_not);
      // Too few satellites, bad options or an unresolved fault do not
      // depend on the start.
      if (!sol.has_value() && !starts_with(why_not, "too few satellites") &&
          !starts_with(why_not, "invalid options") &&
          !starts_with(why_not, "fault not excluded")) {
        ++st.cold_restarts;
        sol = SolveSppWith(epoch, options, nullptr, &quantile, &why_not);
      }
    } else {
      sol = SolveSppWith(epoch, options, nullptr, &quantile, &why_not);
    }
    if (reports != nullptr) {
      reports->push_back({epoch.t_s, sol, sol.has_value() ? "" : why_not});
    }
    if (!sol.has_value()) {
      ++st.failed;
      ++st.failures[why_not.substr(0, why_not.find(':'))];
      continue;
    }
    ++st.solved;
    const int num_excluded = static_cast<int>(sol->excluded.size());
    st.excluded_satellites += num_excluded;
    st.epochs_with_exclusion += num_excluded > 0;
    ++st.exclusions_per_epoch[num_excluded];
    st.test_failed += !sol->test_passed;
    previous = sol->ecef_m;
    GnssFix fix;
    fix.t_s = epoch.t_s;
    fix.lat_deg = sol->lat_deg;
    fix.lon_deg = sol->lon_deg;
    fix.alt_m = sol->alt_m;
    fix.epx_m = sol->epx_m;
    fix.epy_m = sol->epy_m;
    fix.epv_m = sol->epv_m;
    fix.mode = 3;
    fix.num_satellites = sol->num_used;
    fixes.push_back(fix);
  }
  return fixes;
}

bool SameSppOptions(const SppOptions& a, const SppOptions& b) {
  // A field added to SppOptions must be compared here too: this size check
  // stops the build until it is (then update the size).
  static_assert(sizeof(void*) != 8 || sizeof(SppOptions) == 176,
                "SppOptions changed: compare the new field in SameSppOptions");
  return a.min_redundancy == b.min_redundancy &&
         a.max_iterations == b.max_iterations &&
         a.max_iterations_cold == b.max_iterations_cold &&
         a.convergence_m == b.convergence_m &&
         a.elevation_mask_deg == b.elevation_mask_deg &&
         a.min_cn0_dbhz == b.min_cn0_dbhz && a.system_mask == b.system_mask &&
         a.weighting == b.weighting && a.default_sigma_m == b.default_sigma_m &&
         a.model_a_m == b.model_a_m && a.model_b_m == b.model_b_m &&
         a.model_cn0_m2hz == b.model_cn0_m2hz &&
         a.model_min_elevation_deg == b.model_min_elevation_deg &&
         a.glonass_sigma_factor == b.glonass_sigma_factor && a.fde == b.fde &&
         a.fde_false_alarm == b.fde_false_alarm &&
         a.fde_robust_start == b.fde_robust_start &&
         a.fde_robust_scale == b.fde_robust_scale &&
         a.fde_robust_iterations == b.fde_robust_iterations &&
         a.fde_max_exclusions == b.fde_max_exclusions &&
         a.fde_min_satellites == b.fde_min_satellites &&
         a.fde_positive_only == b.fde_positive_only &&
         a.fde_drop_unresolved == b.fde_drop_unresolved &&
         a.scale_by_variance_factor == b.scale_by_variance_factor &&
         a.min_variance_factor == b.min_variance_factor &&
         a.covariance_inflation == b.covariance_inflation &&
         a.ep_floor_m == b.ep_floor_m &&
         a.max_abs_altitude_m == b.max_abs_altitude_m;
}

uint64_t EpochsFingerprint(const std::vector<PseudorangeEpoch>& epochs) {
  uint64_t h = 14695981039346656037ull;  // FNV-1a 64-bit offset basis
  auto add_bits = [&h](uint64_t v) {
    for (int i = 0; i < 8; ++i) {
      h ^= (v >> (8 * i)) & 0xff;
      h *= 1099511628211ull;  // FNV prime
    }
  };
  auto add = [&add_bits](double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof(bits));
    add_bits(bits);
  };
  add_bits(epochs.size());
  for (const PseudorangeEpoch& e : epochs) {
    add(e.t_s);
    add_bits(e.ranges.size());
    for (const Pseudorange& pr : e.ranges) {
      add(pr.range_m);
      add(pr.variance_m2);
      for (double x : pr.sat_ecef_m) add(x);
      add_bits(static_cast<uint64_t>(static_cast<int64_t>(pr.sat_id)));
      add_bits(static_cast<uint64_t>(static_cast<int64_t>(pr.system)));
      add(pr.elevation_deg);
      add(pr.cn0_dbhz);
    }
  }
  return h;
}

bool SppRun::Matches(const std::vector<PseudorangeEpoch>& epochs,
                     const SppOptions& o) const {
  return reports.size() == epochs.size() && SameSppOptions(options, o) &&
         epochs_fingerprint == EpochsFingerprint(epochs);
}

}  // namespace pgloc
