// The max-sum-mixture pseudorange factor (`--pr_error msm`; Pfeifer, Lange
// and Protzel, "Advancing mixture models for least squares optimization",
// RA-L 2021): the exact negative log-likelihood of the LOS / NLOS (/ fixed
// broad outlier) mixture of gnss/nlos_mixture.h written as a sum of squares,
// so that, unlike the max-mixture, a range between two components is pulled
// by both and the cost is smooth where the dominant component switches.
// With e the pseudorange error of pseudorange_factor.h and components j
// (mean mu_j, sigma s_j, weight w_j):
//
//   u_j = (e - mu_j) / s_j,   c_j = -log(w_j / s_j),
//   L_j = -0.5 u_j^2 - c_j,   k = argmax_j L_j  (the max-mixture's choice),
//   S   = sum_j exp(L_j - L_k)  in [1, n]   (n components),
//   r_0 = u_k,
//   r_1 = sqrt(2 (c_k - c_min + log n - log S))   (>= 0 by construction)
//
// so 0.5 |r|^2 = -log sum_j exp(L_j) + const: the mixture's exact -log p(e).
// Jacobians: dr_0/de = 1 / s_k and, from r_1 dr_1/de = -dlog S/de,
//
//   dr_1/de = (1 / (S r_1)) sum_j exp(L_j - L_k) (u_j / s_j - u_k / s_k),
//
// taken as 0 where r_1 < 1e-9 (there S = n: all components coincide, a
// measure-zero set); de/d(blocks) as the pseudorange factor.
// MixtureState::robust_stage: the max-mixture factor's Cauchy stage.
#ifndef PGLOC_SOLVE_FACTORS_MAX_SUM_MIXTURE_PSEUDORANGE_FACTOR_H_
#define PGLOC_SOLVE_FACTORS_MAX_SUM_MIXTURE_PSEUDORANGE_FACTOR_H_

#include <ceres/sized_cost_function.h>

#include <algorithm>
#include <cmath>

#include "gnss/nlos_mixture.h"
#include "solve/factors/max_mixture_pseudorange_factor.h"
#include "solve/factors/pseudorange_factor.h"

namespace pgloc {

// r (2 values) and dr/de (2 values) of the max-sum-mixture at error e for
// a range of sigma sigma_i (LOS sigma = los_scale sigma_i), the components
// of `state` (GetMixtureComponents: LOS, NLOS, or the K fitted components of
// MixtureState::components, and the outlier one if its weight is > 0).
// Exposed for the tests.
// los_odds multiplies this range's LOS : NLOS prior odds (a per-range
// temporal prior, TightOptions::persist_odds; 1 = the mixture's weight).
inline void MaxSumMixtureResidual(const MixtureState& state, double e,
                                  double sigma_i_m, double r[2],
                                  double dr_de[2], double los_odds = 1.0) {
  MixtureComponentSet set;
  GetMixtureComponents(state, sigma_i_m, &los_odds, &set);
  const int n = set.n;
  const double* mean = set.mean;
  const double* sigma = set.sigma;
  const double* weight = set.weight;
  double u[kMaxMixtureComponents], c[kMaxMixtureComponents],
      l[kMaxMixtureComponents];
  int k = 0;
  double c_min = 1e300;
  for (int j = 0; j < n; ++j) {
    u[j] = (e - mean[j]) / sigma[j];
    c[j] = -std::log(weight[j] / sigma[j]);
    l[j] = -0.5 * u[j] * u[j] - c[j];
    c_min = std::min(c_min, c[j]);
    if (l[j] > l[k]) k = j;
  }
  double s = 0.0, ds = 0.0;  // S and sum_j exp(L_j - L_k) (u_j/s_j - u_k/s_k)
  for (int j = 0; j < n; ++j) {
    const double x = std::exp(l[j] - l[k]);
    s += x;
    ds += x * (u[j] / sigma[j] - u[k] / sigma[k]);
  }
  const double half_r1_sq = std::max(
      0.0, c[k] - c_min + std::log(static_cast<double>(n)) - std::log(s));
  r[0] = u[k];
  r[1] = std::sqrt(2.0 * half_r1_sq);
  dr_de[0] = 1.0 / sigma[k];
  dr_de[1] = r[1] > 1e-9 ? ds / (s * r[1]) : 0.0;
}

// Blocks: pose (3), height (1), clock (1). Residuals: 2.
class MaxSumMixturePseudorangeCost
    : public ceres::SizedCostFunction<2, 3, 1, 1> {
 public:
  // los_odds: if not null, read at every evaluation (see
  // MaxSumMixtureResidual); it must outlive the cost function.
  MaxSumMixturePseudorangeCost(const PseudorangeGeometry& geometry,
                               double sigma_m, const MixtureState* state,
                               const double* los_odds = nullptr)
      : geometry_(geometry),
        sigma_m_(sigma_m),
        state_(state),
        los_odds_(los_odds),
        robust_(geometry, sigma_m, state) {}

  static MaxSumMixturePseudorangeCost* Create(
      const PseudorangeGeometry& geometry, double sigma_m,
      const MixtureState* state, const double* los_odds = nullptr) {
    return new MaxSumMixturePseudorangeCost(geometry, sigma_m, state, los_odds);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (state_->robust_stage)
      return robust_.Evaluate(parameters, residuals, jacobians);
    double de[5];
    double* de_blocks[3] = {de, de + 3, de + 4};
    const double e = geometry_.ErrorAndJacobians(
        parameters, jacobians != nullptr ? de_blocks : nullptr, 1.0);
    double dr_de[2];
    MaxSumMixtureResidual(*state_, e, sigma_m_, residuals, dr_de,
                          los_odds_ != nullptr ? *los_odds_ : 1.0);
    if (jacobians != nullptr) {
      const int sizes[3] = {3, 1, 1};
      for (int b = 0; b < 3; ++b) {
        if (jacobians[b] == nullptr) continue;
        for (int c = 0; c < sizes[b]; ++c) {
          jacobians[b][c] = dr_de[0] * de_blocks[b][c];
          jacobians[b][sizes[b] + c] = dr_de[1] * de_blocks[b][c];
        }
      }
    }
    return true;
  }

 private:
  const PseudorangeGeometry geometry_;
  const double sigma_m_;
  const MixtureState* state_;
  const double* los_odds_;
  // The Cauchy stage (MixtureState::robust_stage) is the max-mixture's.
  const MaxMixturePseudorangeCost robust_;
};

}  // namespace pgloc

#endif  // PGLOC_SOLVE_FACTORS_MAX_SUM_MIXTURE_PSEUDORANGE_FACTOR_H_
