#include "gnss/spp.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "geo/ecef.h"

namespace pgloc {
namespace {

// Reciprocal condition number of H^T W H below which the geometry counts as
// singular (the position columns are unit vectors and the clock columns 0/1,
// so the normal matrix is well scaled and no further normalisation is needed).
constexpr double kMinRcond = 1e-12;

struct UsedRange {
  Eigen::Vector3d sat_m;
  double range_m;
  double weight;  // 1 / variance [1/m^2]
  int column;     // clock column in the state vector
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

}  // namespace

bool SppOptions::IsValid(std::string* error) const {
  auto bad = [error](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (min_redundancy < 0) return bad("min_redundancy must be >= 0");
  if (max_iterations < 1) return bad("max_iterations must be >= 1");
  if (max_iterations_cold < 1) return bad("max_iterations_cold must be >= 1");
  if (!(convergence_m > 0.0)) return bad("convergence_m must be > 0");
  if (!(elevation_mask_deg >= 0.0 && elevation_mask_deg < 90.0)) {
    return bad("elevation_mask_deg must be in [0, 90)");
  }
  if (!(min_cn0_dbhz >= 0.0 && std::isfinite(min_cn0_dbhz))) {
    return bad("min_cn0_dbhz must be >= 0");
  }
  if ((system_mask & 0x3F) == 0) {
    return bad("system_mask selects no system (1|2|4|8|16|32)");
  }
  if (!(default_sigma_m > 0.0 && std::isfinite(default_sigma_m))) {
    return bad("default_sigma_m must be > 0");
  }
  if (!(min_variance_factor >= 0.0 && std::isfinite(min_variance_factor))) {
    return bad("min_variance_factor must be >= 0");
  }
  if (!(max_abs_altitude_m > 0.0)) return bad("max_abs_altitude_m must be > 0");
  return true;
}

std::optional<SppSolution> SolveSpp(const PseudorangeEpoch& epoch,
                                    const SppOptions& options,
                                    const Eigen::Vector3d* initial_ecef_m,
                                    std::string* why_not) {
  std::string error;
  if (!options.IsValid(&error)) {
    Fail(why_not, "invalid options", error);
    return std::nullopt;
  }

  // Select the satellites and give each used system a clock column.
  std::map<int, int> column_of_system;
  std::vector<UsedRange> used;
  used.reserve(epoch.ranges.size());
  const double default_weight =
      1.0 / (options.default_sigma_m * options.default_sigma_m);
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
    UsedRange u;
    u.sat_m = sat;
    u.range_m = pr.range_m;
    u.weight = (options.use_file_variance && pr.variance_m2 > 0.0 &&
                std::isfinite(pr.variance_m2))
                   ? 1.0 / pr.variance_m2
                   : default_weight;
    u.column = pr.system;  // replaced by the column index below
    column_of_system.emplace(pr.system, 0);
    used.push_back(u);
  }
  int next_column = 3;
  for (auto& [system, column] : column_of_system) column = next_column++;
  for (UsedRange& u : used) u.column = column_of_system.at(u.column);

  const int m = static_cast<int>(used.size());
  const int n = next_column;
  const int needed = n + options.min_redundancy;
  if (m < needed) {
    Fail(why_not, "too few satellites",
         std::to_string(m) + " usable, need " + std::to_string(needed) + " (" +
             std::to_string(n - 3) + " system clocks, redundancy " +
             std::to_string(options.min_redundancy) + ")");
    return std::nullopt;
  }

  Eigen::VectorXd state = Eigen::VectorXd::Zero(n);
  if (initial_ecef_m != nullptr) state.head<3>() = *initial_ecef_m;
  const int max_iterations = initial_ecef_m != nullptr
                                 ? options.max_iterations
                                 : options.max_iterations_cold;
  Eigen::VectorXd w(m);
  for (int i = 0; i < m; ++i) w(i) = used[i].weight;

  Eigen::MatrixXd h;
  Eigen::VectorXd r;
  Eigen::LLT<Eigen::MatrixXd> llt;
  bool converged = false;
  int iterations = 0;
  double last_step = 0.0;
  while (iterations < max_iterations) {
    Linearize(used, state, &h, &r);
    const Eigen::MatrixXd hw = h.transpose() * w.asDiagonal();
    llt.compute(hw * h);
    if (llt.info() != Eigen::Success || !(llt.rcond() > kMinRcond)) {
      Fail(why_not, "singular geometry",
           "normal matrix reciprocal condition " + Fmt("%.3g", llt.rcond()) +
               " at iteration " + std::to_string(iterations + 1));
      return std::nullopt;
    }
    const Eigen::VectorXd dx = llt.solve(hw * r);
    ++iterations;
    if (!dx.allFinite()) {
      Fail(why_not, "not converged", "non-finite update");
      return std::nullopt;
    }
    state += dx;
    last_step = dx.norm();
    if (last_step < options.convergence_m) {
      converged = true;
      break;
    }
  }
  if (!converged) {
    Fail(why_not, "not converged",
         "last update " + Fmt("%.3g", last_step) + " m after " +
             std::to_string(iterations) + " iterations");
    return std::nullopt;
  }

  // Covariance and residuals at the final state.
  Linearize(used, state, &h, &r);
  llt.compute(h.transpose() * w.asDiagonal() * h);
  if (llt.info() != Eigen::Success || !(llt.rcond() > kMinRcond)) {
    Fail(why_not, "singular geometry",
         "normal matrix reciprocal condition " + Fmt("%.3g", llt.rcond()) +
             " at the solution");
    return std::nullopt;
  }
  const Eigen::MatrixXd cov = llt.solve(Eigen::MatrixXd::Identity(n, n));

  SppSolution sol;
  sol.ecef_m = state.head<3>();
  EcefToGeodetic(sol.ecef_m, &sol.lat_deg, &sol.lon_deg, &sol.alt_m);
  if (!std::isfinite(sol.alt_m) ||
      std::fabs(sol.alt_m) > options.max_abs_altitude_m) {
    Fail(why_not, "implausible solution",
         "altitude " + Fmt("%.0f", sol.alt_m) + " m (limit " +
             Fmt("%.0f", options.max_abs_altitude_m) + " m)");
    return std::nullopt;
  }
  const double weighted_sq = r.dot(w.asDiagonal() * r);
  sol.variance_factor = m > n ? weighted_sq / (m - n) : 1.0;
  const double factor =
      options.scale_by_variance_factor
          ? std::max(sol.variance_factor, options.min_variance_factor)
          : 1.0;
  const Eigen::Matrix3d rot = EnuFromEcefRotation(sol.lat_deg, sol.lon_deg);
  sol.enu_cov_m2 = factor * rot * cov.topLeftCorner<3, 3>() * rot.transpose();
  sol.epx_m = 2.0 * std::sqrt(sol.enu_cov_m2(0, 0));
  sol.epy_m = 2.0 * std::sqrt(sol.enu_cov_m2(1, 1));
  sol.epv_m = 2.0 * std::sqrt(sol.enu_cov_m2(2, 2));
  sol.num_used = m;
  for (const auto& [system, column] : column_of_system) {
    sol.clock_m[system] = state(column);
  }
  sol.residual_rms_m = std::sqrt(r.squaredNorm() / m);
  sol.iterations = iterations;
  return sol;
}

std::vector<GnssFix> ComputeFixes(const std::vector<PseudorangeEpoch>& epochs,
                                  const SppOptions& options, SppStats* stats) {
  SppStats local;
  SppStats& st = stats != nullptr ? *stats : local;
  st = SppStats();
  std::vector<GnssFix> fixes;
  fixes.reserve(epochs.size());
  std::optional<Eigen::Vector3d> previous;
  for (const PseudorangeEpoch& epoch : epochs) {
    ++st.epochs;
    std::string why_not;
    std::optional<SppSolution> sol;
    if (previous.has_value()) {
      sol = SolveSpp(epoch, options, &*previous, &why_not);
      // Too few satellites or bad options do not depend on the start.
      if (!sol.has_value() && why_not.rfind("too few satellites", 0) != 0 &&
          why_not.rfind("invalid options", 0) != 0) {
        ++st.cold_restarts;
        sol = SolveSpp(epoch, options, nullptr, &why_not);
      }
    } else {
      sol = SolveSpp(epoch, options, nullptr, &why_not);
    }
    if (!sol.has_value()) {
      ++st.failed;
      ++st.failures[why_not.substr(0, why_not.find(':'))];
      continue;
    }
    ++st.solved;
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

}  // namespace pgloc
