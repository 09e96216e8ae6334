// The Gauss-Newton's linear-algebra back ends (solve/sparse_cholesky.h)
// against Eigen's dense LDL^T on small SPD matrices given as upper-triangle
// CSC, including a refactorisation with new values on the same pattern and
// one on a grown pattern (the layout change the hopping window makes at
// every update).
#include "solve/sparse_cholesky.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

namespace pgloc {
namespace {

struct Csc {
  int n = 0;
  std::vector<int> col_ptr, row_index;
  std::vector<double> values;
  UpperCsc View() const {
    return {n, col_ptr.data(), row_index.data(), values.data()};
  }
};

// H's upper triangle by columns, rows sorted (the diagonal last).
Csc ToUpperCsc(const Eigen::MatrixXd& h) {
  Csc c;
  c.n = static_cast<int>(h.rows());
  c.col_ptr.push_back(0);
  for (int j = 0; j < c.n; ++j) {
    for (int i = 0; i <= j; ++i) {
      if (i == j || h(i, j) != 0.0) {
        c.row_index.push_back(i);
        c.values.push_back(h(i, j));
      }
    }
    c.col_ptr.push_back(static_cast<int>(c.row_index.size()));
  }
  return c;
}

// A chain (each variable coupled to the next two) with a few long-range
// couplings, made diagonally dominant: SPD with the fill of a pose graph.
Eigen::MatrixXd ChainSpd(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    for (int d = 1; d <= 2 && i + d < n; ++d)
      h(i, i + d) = h(i + d, i) = u(rng);
  }
  for (int k = 0; k < n / 4; ++k) {
    const int i = static_cast<int>(rng() % n), j = static_cast<int>(rng() % n);
    if (i != j) h(i, j) = h(j, i) = u(rng);
  }
  for (int i = 0; i < n; ++i)
    h(i, i) = h.row(i).cwiseAbs().sum() + 0.5 + std::abs(u(rng));
  return h;
}

std::vector<std::unique_ptr<SparseCholesky>> AllBackEnds() {
  std::vector<std::unique_ptr<SparseCholesky>> out;
  out.push_back(std::make_unique<SparseLdl>(false));
  out.push_back(std::make_unique<SparseLdl>(true));
  out.push_back(std::make_unique<CholmodCholesky>());
  return out;
}

void ExpectSolves(SparseCholesky* back_end, const Eigen::MatrixXd& h,
                  bool pattern_changed, unsigned seed) {
  const Csc c = ToUpperCsc(h);
  const Eigen::VectorXd rhs =
      Eigen::VectorXd::Random(c.n) + 0.1 * seed * Eigen::VectorXd::Ones(c.n);
  double analyse_s = 0, factorize_s = 0;
  ASSERT_TRUE(back_end->Factorize(c.View(), pattern_changed, rhs.data(),
                                  &analyse_s, &factorize_s));
  Eigen::VectorXd x(c.n);
  back_end->Solve(rhs.data(), x.data());
  const Eigen::VectorXd reference = h.ldlt().solve(rhs);
  EXPECT_LT((x - reference).cwiseAbs().maxCoeff(),
            1e-12 * (1.0 + reference.cwiseAbs().maxCoeff()));
  EXPECT_GE(analyse_s, 0.0);
  EXPECT_GE(factorize_s, 0.0);
}

TEST(SparseCholeskyTest, EveryBackEndSolvesAsTheDenseLdlt) {
  for (auto& back_end : AllBackEnds()) {
    const Eigen::MatrixXd h = ChainSpd(40, 1);
    ExpectSolves(back_end.get(), h, true, 1);
    // New values on the same pattern: no new analysis.
    Eigen::MatrixXd h2 = h;
    for (int i = 0; i < h.rows(); ++i)
      for (int j = 0; j < h.cols(); ++j)
        if (h(i, j) != 0.0) h2(i, j) *= i == j ? 1.5 : 0.5;
    ExpectSolves(back_end.get(), h2, false, 2);
    // A grown pattern (new variables and couplings): analysed again.
    ExpectSolves(back_end.get(), ChainSpd(55, 3), true, 3);
  }
}

TEST(SparseCholeskyTest, LdlFactorsReproduceTheMatrix) {
  const Eigen::MatrixXd h = ChainSpd(30, 4);
  const Csc c = ToUpperCsc(h);
  SparseLdl ldl(false);
  const Eigen::VectorXd rhs = Eigen::VectorXd::Ones(c.n);
  double a = 0, f = 0;
  ASSERT_TRUE(ldl.Factorize(c.View(), true, rhs.data(), &a, &f));
  Eigen::MatrixXd l = Eigen::MatrixXd::Identity(c.n, c.n);
  for (int j = 0; j < c.n; ++j)
    for (int p = ldl.l_col_ptr()[j]; p < ldl.l_col_ptr()[j + 1]; ++p)
      l(ldl.l_row_index()[p], j) = ldl.l_values()[p];
  const Eigen::VectorXd d =
      Eigen::Map<const Eigen::VectorXd>(ldl.d().data(), c.n);
  EXPECT_LT((l * d.asDiagonal() * l.transpose() - h).cwiseAbs().maxCoeff(),
            1e-12 * h.cwiseAbs().maxCoeff());
}

// Not positive definite: every back end says so, and then factorises the
// next (positive definite) matrix correctly (its scratch was cleared).
TEST(SparseCholeskyTest, IndefiniteIsRefusedAndTheNextSolveIsClean) {
  for (auto& back_end : AllBackEnds()) {
    Eigen::MatrixXd h = ChainSpd(20, 5);
    Eigen::MatrixXd bad = h;
    bad(10, 10) = -1.0;
    const Csc c = ToUpperCsc(bad);
    const Eigen::VectorXd rhs = Eigen::VectorXd::Ones(c.n);
    double a = 0, f = 0;
    EXPECT_FALSE(back_end->Factorize(c.View(), true, rhs.data(), &a, &f));
    ExpectSolves(back_end.get(), h, false, 6);
  }
}

}  // namespace
}  // namespace pgloc
