// The max-mixture pseudorange factor (tightly-coupled mode, gnss/
// nlos_mixture.h): with e the pseudorange error of pseudorange_factor.h,
//
//   k   = argmin_j  0.5 ((e - mu_j) / sigma_j)^2 - log(w_j / sigma_j)
//   r_0 = (e - mu_k) / sigma_k
//   r_1 = sqrt(2 (-log(w_k / sigma_k) - min_j -log(w_j / sigma_j)))
//
// over the components j of MixtureComponentSet (the LOS / NLOS pair of
// gnss/nlos_mixture.h, or the K free components of gnss/vbi_mixture.h, and
// the optional broad outlier one), so 0.5 |r|^2 is the chosen component's
// negative log-likelihood up to a constant (r_1 >= 0 keeps the cost a sum of
// squares). The component is chosen at every evaluation (it is constant between
// switches), so dr_0/de = 1 / sigma_k and dr_1/de = 0.
//
// MixtureState::robust_stage: a Cauchy M-estimator on e / (c sigma_los)
// instead (a max-mixture only converges from within a few LOS sigmas), with
// u = e / (c sigma_los), q = u^2, ρ(q) = log(1 + q) / q (1 - q/2 near 0):
//
//   r_0 = c u sqrt(ρ),   r_1 = 0   (0.5 r_0^2 = Cauchy's rho)
//   dr_0/du = c (sqrt(ρ) + u ρ'(q) u / sqrt(ρ)),  ρ'(q) = (1/(1+q) - ρ) / q
//
// and dr_0/de = dr_0/du / (c sigma_los); de/d(blocks) as the pseudorange
// factor.
#ifndef PGLOC_SOLVE_FACTORS_MAX_MIXTURE_PSEUDORANGE_FACTOR_H_
#define PGLOC_SOLVE_FACTORS_MAX_MIXTURE_PSEUDORANGE_FACTOR_H_

#include <ceres/sized_cost_function.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "gnss/nlos_mixture.h"
#include "gnss/vbi_mixture.h"
#include "solve/factors/pseudorange_factor.h"

namespace pgloc {

// What the max-mixture residual reads at every evaluation, so self-tuning
// and the two solve stages can change it between solves; it must outlive the
// cost functions.
//   robust_stage: the Cauchy stage of the header comment; robust_scale its c.
struct MixtureState {
  NlosMixture mixture;
  bool robust_stage = false;
  double robust_scale = 3.0;  // Cauchy scale c, in LOS sigmas [-]
  // A third, fixed and broad component N(e; 0, outlier_sigma_m^2) of weight
  // outlier_weight (the other two scaled by 1 - outlier_weight), so that a
  // range far outside both fitted components stops pulling: the EM-fitted
  // NLOS component can be narrow (smartLoc's last window: mean 5.7 m, sigma
  // 3.4 m), which makes a +60 m reflection dominate the cost. 0: off.
  double outlier_weight = 0.0;     // [-], [0, 0.5]
  double outlier_sigma_m = 100.0;  // [m], > 0
  // If not empty: the K free components of a variational fit (gnss/
  // vbi_mixture.h, TightOptions::mixture_tuning vbi), in metres and the same
  // for every range (the range's own sigma is not used), component 0 the
  // LOS one; they replace `mixture`'s LOS / NLOS pair (the Cauchy stage
  // still reads `mixture`).
  std::vector<MixtureComponent> components;
  // `components` in units of the range's sigma (fitted on e / sigma_i): a
  // range's component j is N(mean_j sigma_i, (sigma_j sigma_i)^2), so the
  // C/N0 weighting of the LOS sigma survives the variational fit
  // (TightOptions::vbi_in_sigmas). false: in metres, the same for every
  // range, as libRSF's.
  bool components_in_sigmas = false;
};

// The components a mixture factor evaluates for a range of sigma sigma_i:
// mean, sigma, weight. los_odds, if not null, multiplies the LOS : rest
// prior odds of component 0 (TightOptions::persist_odds; the max-sum-mixture
// passes it, 1 = the mixture's weights).
constexpr int kMaxMixtureComponents = 40;
struct MixtureComponentSet {
  int n = 0;
  double mean[kMaxMixtureComponents];
  double sigma[kMaxMixtureComponents];
  double weight[kMaxMixtureComponents];
};
inline void GetMixtureComponents(const MixtureState& state, double sigma_i_m,
                                 const double* los_odds,
                                 MixtureComponentSet* set) {
  const double wo = state.outlier_weight;
  set->n = 0;
  auto add = [&](double mean, double sigma, double weight) {
    set->mean[set->n] = mean;
    set->sigma[set->n] = sigma;
    set->weight[set->n] = weight;
    ++set->n;
  };
  if (state.components.empty()) {
    const NlosMixture& m = state.mixture;
    const double w = los_odds == nullptr
                         ? m.los_weight
                         : *los_odds * m.los_weight /
                               (*los_odds * m.los_weight + 1.0 - m.los_weight);
    add(0.0, m.los_scale * sigma_i_m, (1.0 - wo) * w);
    add(m.nlos_mean_m, m.nlos_sigma_m, (1.0 - wo) * (1.0 - w));
  } else {
    const double w0 = state.components[0].weight;
    const double w = los_odds == nullptr || *los_odds == 1.0
                         ? w0
                         : *los_odds * w0 / (*los_odds * w0 + 1.0 - w0);
    const double rest = w0 < 1.0 ? (1.0 - w) / (1.0 - w0) : 0.0;
    const int k_max = kMaxMixtureComponents - 1;
    const double s = state.components_in_sigmas ? sigma_i_m : 1.0;
    for (int j = 0; j < static_cast<int>(state.components.size()) && j < k_max;
         ++j) {
      const MixtureComponent& c = state.components[j];
      add(c.mean_m * s, c.sigma_m * s,
          (1.0 - wo) * (j == 0 ? w : c.weight * rest));
    }
  }
  if (wo > 0.0) add(0.0, state.outlier_sigma_m, wo);
}

// Blocks: pose (3), height (1), clock (1). Residuals: 2.
class MaxMixturePseudorangeCost : public ceres::SizedCostFunction<2, 3, 1, 1> {
 public:
  MaxMixturePseudorangeCost(const PseudorangeGeometry& geometry, double sigma_m,
                            const MixtureState* state)
      : geometry_(geometry), sigma_m_(sigma_m), state_(state) {}

  static MaxMixturePseudorangeCost* Create(const PseudorangeGeometry& geometry,
                                           double sigma_m,
                                           const MixtureState* state) {
    return new MaxMixturePseudorangeCost(geometry, sigma_m, state);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    // de/d(blocks) into a row of 5 (pose 3, height 1, clock 1).
    double de[5];
    double* de_blocks[3] = {de, de + 3, de + 4};
    const double e = geometry_.ErrorAndJacobians(
        parameters, jacobians != nullptr ? de_blocks : nullptr, 1.0);
    const NlosMixture& m = state_->mixture;
    const double sigma_los = m.los_scale * sigma_m_;
    double dr0_de = 0.0;
    if (state_->robust_stage) {
      const double c = state_->robust_scale;
      const double u = e / (c * sigma_los);
      const double q = u * u;
      const bool small = !(q > 1e-12);
      const double ratio = small ? 1.0 - q * 0.5 : std::log(1.0 + q) / q;
      const double dratio_dq = small ? -0.5 : (1.0 / (1.0 + q) - ratio) / q;
      const double sqrt_ratio = std::sqrt(ratio);
      residuals[0] = c * u * sqrt_ratio;
      residuals[1] = 0.0;
      dr0_de =
          c * (sqrt_ratio + u * dratio_dq * u / sqrt_ratio) / (c * sigma_los);
    } else {
      MixtureComponentSet set;
      GetMixtureComponents(*state_, sigma_m_, nullptr, &set);
      // k = argmin_j nll_j (the first on ties), c_min = min_j c_j.
      int k = 0;
      double nll_k = 1e300, c_min = 1e300;
      for (int j = 0; j < set.n; ++j) {
        const double u = (e - set.mean[j]) / set.sigma[j];
        const double c = -std::log(set.weight[j] / set.sigma[j]);
        c_min = std::min(c_min, c);
        if (0.5 * u * u + c < nll_k) {
          nll_k = 0.5 * u * u + c;
          k = j;
        }
      }
      const double c_k = -std::log(set.weight[k] / set.sigma[k]);
      residuals[0] = (e - set.mean[k]) / set.sigma[k];
      residuals[1] = std::sqrt(2.0 * (c_k - c_min));
      dr0_de = 1.0 / set.sigma[k];
    }
    if (jacobians != nullptr) {
      const int sizes[3] = {3, 1, 1};
      for (int b = 0; b < 3; ++b) {
        if (jacobians[b] == nullptr) continue;
        for (int c = 0; c < sizes[b]; ++c) {
          jacobians[b][c] = dr0_de * de_blocks[b][c];
          jacobians[b][sizes[b] + c] = 0.0;
        }
      }
    }
    return true;
  }

 private:
  const PseudorangeGeometry geometry_;
  const double sigma_m_;
  const MixtureState* state_;
};

}  // namespace pgloc

#endif  // PGLOC_SOLVE_FACTORS_MAX_MIXTURE_PSEUDORANGE_FACTOR_H_
