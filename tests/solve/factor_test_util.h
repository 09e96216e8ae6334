// Checks shared by the factor tests (tests/solve/*_factor_test.cc, and
// tight_coupling_test's checks of the pseudorange costs): a cost
// function's residuals and Jacobians against a reference cost function (an
// autodiff functor the test writes from the header comment's math) and
// against central differences; and what the pseudorange factor tests
// share: the one satellite geometry they evaluate their costs at, a
// mixture's -log p(e) written from its density as their reference, and the
// check that two mixture states give the same max-sum-mixture residual.
#ifndef PGLOC_TESTS_SOLVE_FACTOR_TEST_UTIL_H_
#define PGLOC_TESTS_SOLVE_FACTOR_TEST_UTIL_H_

#include <ceres/cost_function.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "gnss/vbi_mixture.h"
#include "solve/factors/max_mixture_pseudorange_factor.h"
#include "solve/factors/max_sum_mixture_pseudorange_factor.h"
#include "solve/factors/pseudorange_factor.h"

namespace pgloc {
namespace testing_util {

// A satellite 20,000 km up and to the side of a tilted (orthonormal) local
// frame whose reference is (10, -5, 40) m in the shifted frame: l = 0 at the
// pose (10, -5, any yaw) and height 40 m. The range is the geometric range
// plus `clock_m` [m] (any value), so a clock (plus biases) of clock_m at
// l = 0 explains it exactly.
inline PseudorangeGeometry TiltedSatelliteGeometry(double clock_m) {
  PseudorangeGeometry g;
  g.sat_minus_ref_m = Eigen::Vector3d(3e6, -4e6, 2e7);
  g.ecef_J_local << 0.8, -0.6, 0.0,  //
      0.36, 0.48, 0.8,               //
      -0.48, -0.64, 0.6;
  g.ref_local_shifted_m = Eigen::Vector3d(10.0, -5.0, 40.0);
  g.range_m = g.sat_minus_ref_m.norm() + clock_m;
  return g;
}

// -log p(e) [-] of the mixture's density p(e) = sum_j (w_j / s_j)
// exp(-u_j^2 / 2), u_j = (e - mean_j) / s_j (without log(2 pi) / 2), and its
// derivative d/de [1/m], by log-sum-exp: far out (e = 250 m against a 3 m
// component) the densities underflow.
inline void MixtureNegLogP(const std::vector<MixtureComponent>& m, double e_m,
                           double* nll, double* dnll_per_m) {
  double l_max = -1e300;
  for (const auto& c : m) {
    const double u = (e_m - c.mean_m) / c.sigma_m;
    l_max = std::max(l_max, std::log(c.weight / c.sigma_m) - 0.5 * u * u);
  }
  double p = 0.0, dp = 0.0;
  for (const auto& c : m) {
    const double u = (e_m - c.mean_m) / c.sigma_m;
    const double x =
        std::exp(std::log(c.weight / c.sigma_m) - 0.5 * u * u - l_max);
    p += x;
    dp += -u / c.sigma_m * x;
  }
  *nll = -std::log(p) - l_max;
  *dnll_per_m = -dp / p;
}

// MaxSumMixtureResidual of `state` with LOS odds `los_odds` [-] equals that
// of `reference` (odds 1) at every error in `errors_m` [m], for a range of
// sigma `sigma_i_m` [m]: both residual rows and dr_1/de, to 1e-12 (dr_0/de
// is 1 / s_k of the component k that r_0 = u_k is read from).
inline void ExpectSameMaxSumResiduals(const MixtureState& state,
                                      double los_odds,
                                      const MixtureState& reference,
                                      const std::vector<double>& errors_m,
                                      double sigma_i_m) {
  for (const double e : errors_m) {
    double r[2], dr[2], r_ref[2], dr_ref[2];
    MaxSumMixtureResidual(state, e, sigma_i_m, r, dr, los_odds);
    MaxSumMixtureResidual(reference, e, sigma_i_m, r_ref, dr_ref);
    EXPECT_NEAR(r[0], r_ref[0], 1e-12) << e;
    EXPECT_NEAR(r[1], r_ref[1], 1e-12) << e;
    EXPECT_NEAR(dr[1], dr_ref[1], 1e-12) << e;
  }
}

struct Evaluation {
  std::vector<double> residuals;
  std::vector<std::vector<double>> jacobians;  // per block, row-major
};

inline Evaluation Evaluate(const ceres::CostFunction& cost,
                           const std::vector<std::vector<double>>& params,
                           bool with_jacobians = true) {
  const std::vector<int32_t>& sizes = cost.parameter_block_sizes();
  EXPECT_EQ(sizes.size(), params.size());
  Evaluation out;
  out.residuals.resize(cost.num_residuals());
  std::vector<const double*> p;
  std::vector<double*> j;
  for (size_t k = 0; k < params.size(); ++k) {
    EXPECT_EQ(static_cast<size_t>(sizes[k]), params[k].size());
    p.push_back(params[k].data());
    out.jacobians.emplace_back(cost.num_residuals() * sizes[k]);
  }
  for (auto& b : out.jacobians) j.push_back(b.data());
  EXPECT_TRUE(cost.Evaluate(p.data(), out.residuals.data(),
                            with_jacobians ? j.data() : nullptr));
  return out;
}

// Residuals equal to `residual_tol`, Jacobians to `jacobian_tol` (relative
// to 1 + |reference|).
inline void ExpectSameAs(const ceres::CostFunction& cost,
                         const ceres::CostFunction& reference,
                         const std::vector<std::vector<double>>& params,
                         double residual_tol, double jacobian_tol) {
  const Evaluation a = Evaluate(cost, params);
  const Evaluation b = Evaluate(reference, params);
  ASSERT_EQ(a.residuals.size(), b.residuals.size());
  for (size_t i = 0; i < a.residuals.size(); ++i)
    EXPECT_NEAR(a.residuals[i], b.residuals[i], residual_tol) << "row " << i;
  for (size_t k = 0; k < a.jacobians.size(); ++k) {
    for (size_t i = 0; i < a.jacobians[k].size(); ++i) {
      EXPECT_NEAR(a.jacobians[k][i], b.jacobians[k][i],
                  jacobian_tol * (1.0 + std::abs(b.jacobians[k][i])))
          << "block " << k << " entry " << i;
    }
  }
}

// Jacobians against central differences with step h, to `tol`; with
// `relative_tol`, to tol * max(1, |difference quotient|) (for costs whose
// Jacobian entries may be large).
inline void ExpectJacobiansMatchNumeric(const ceres::CostFunction& cost,
                                        std::vector<std::vector<double>> params,
                                        double tol, double h = 1e-6,
                                        bool relative_tol = false) {
  const Evaluation a = Evaluate(cost, params);
  const int m = cost.num_residuals();
  for (size_t k = 0; k < params.size(); ++k) {
    const int n = static_cast<int>(params[k].size());
    for (int c = 0; c < n; ++c) {
      const double saved = params[k][c];
      params[k][c] = saved + h;
      const Evaluation plus = Evaluate(cost, params, false);
      params[k][c] = saved - h;
      const Evaluation minus = Evaluate(cost, params, false);
      params[k][c] = saved;
      for (int r = 0; r < m; ++r) {
        const double numeric =
            (plus.residuals[r] - minus.residuals[r]) / (2 * h);
        EXPECT_NEAR(a.jacobians[k][r * n + c], numeric,
                    relative_tol ? tol * std::max(1.0, std::abs(numeric)) : tol)
            << "block " << k << " row " << r << " col " << c;
      }
    }
  }
}

}  // namespace testing_util
}  // namespace pgloc

#endif  // PGLOC_TESTS_SOLVE_FACTOR_TEST_UTIL_H_
