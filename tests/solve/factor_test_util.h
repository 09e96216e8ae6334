// Checks shared by the factor tests (tests/solve/*_factor_test.cc): a cost
// function's residuals and Jacobians against a reference cost function (an
// autodiff functor the test writes from the header comment's math) and
// against central differences.
#ifndef PGLOC_TESTS_SOLVE_FACTOR_TEST_UTIL_H_
#define PGLOC_TESTS_SOLVE_FACTOR_TEST_UTIL_H_

#include <ceres/cost_function.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace pgloc {
namespace testing_util {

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

// Jacobians against central differences with step h.
inline void ExpectJacobiansMatchNumeric(const ceres::CostFunction& cost,
                                        std::vector<std::vector<double>> params,
                                        double tol, double h = 1e-6) {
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
        EXPECT_NEAR(a.jacobians[k][r * n + c],
                    (plus.residuals[r] - minus.residuals[r]) / (2 * h), tol)
            << "block " << k << " row " << r << " col " << c;
      }
    }
  }
}

}  // namespace testing_util
}  // namespace pgloc

#endif  // PGLOC_TESTS_SOLVE_FACTOR_TEST_UTIL_H_
