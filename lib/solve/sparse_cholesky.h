// The linear-algebra back ends of the own Gauss-Newton (gauss_newton.h):
// H x = rhs for a symmetric positive definite H given as its upper triangle
// by columns (CSC, rows sorted, each column ending on its diagonal entry),
// the layout the Gauss-Newton's sparsity layout assembles in place.
//
//   SparseLdl        up-looking LDL^T in H's own column order (no
//                    permutation): on the time-ordered pose graphs, stored
//                    newest variable first, a chain elimination with linear
//                    fill; its symbolic step (elimination tree, column
//                    counts) is linear in nnz(L).
//   CholmodCholesky  CHOLMOD's simplicial LL^T with its AMD ordering (what
//                    one-off solves used before; kept to compare, `pgloc
//                    bench`).
#ifndef PGLOC_SOLVE_SPARSE_CHOLESKY_H_
#define PGLOC_SOLVE_SPARSE_CHOLESKY_H_

#include <memory>
#include <vector>

#include "solve/huge_page_allocator.h"
#include "solve/solver.h"

namespace pgloc {

// A view of H's upper triangle (not owned).
struct UpperCsc {
  int n = 0;
  const int* col_ptr = nullptr;    // n + 1
  const int* row_index = nullptr;  // col_ptr[n]
  const double* values = nullptr;  // col_ptr[n]
};

class SparseCholesky {
 public:
  virtual ~SparseCholesky() = default;
  // Factorises `h`; the symbolic analysis is redone when `pattern_changed`
  // (or on the first call). `rhs` is the right-hand side Solve will get (a
  // back end may start on it here: SparseLdl's fused forward substitution).
  // False when H is not positive definite (a pivot <= 0); the analysis and
  // the numeric factorisation add their times to *analyse_s, *factorize_s.
  virtual bool Factorize(const UpperCsc& h, bool pattern_changed,
                         const double* rhs, double* analyse_s,
                         double* factorize_s) = 0;
  // x = H^-1 rhs after a successful Factorize with the same rhs (x has n
  // entries; it may alias nothing).
  virtual void Solve(const double* rhs, double* x) = 0;
};

class SparseLdl : public SparseCholesky {
 public:
  // fuse_forward_substitution: the forward substitution L z = rhs runs
  // inside the factorisation (row k of L is all that z_k needs), one pass
  // over L fewer per solve. Its sums run in another order, so solutions
  // differ from the unfused ones in the last bits.
  explicit SparseLdl(bool fuse_forward_substitution)
      : fused_(fuse_forward_substitution) {}
  bool Factorize(const UpperCsc& h, bool pattern_changed, const double* rhs,
                 double* analyse_s, double* factorize_s) override;
  void Solve(const double* rhs, double* x) override;

  // For tests: L (unit lower, strictly below the diagonal, by columns) and D.
  const std::vector<int>& l_col_ptr() const { return lp_; }
  const HugeVector<int>& l_row_index() const { return li_; }
  const HugeVector<double>& l_values() const { return lx_; }
  const std::vector<double>& d() const { return d_; }

 private:
  void Symbolic(const UpperCsc& h);
  bool Numeric(const UpperCsc& h, const double* rhs);

  const bool fused_;
  int n_ = -1;
  std::vector<int> parent_, count_, lp_, flag_, pattern_;
  HugeVector<int> li_;
  HugeVector<double> lx_;
  std::vector<double> d_, y_;
  std::vector<double> z_;  // fused: L z = rhs
};

class CholmodCholesky : public SparseCholesky {
 public:
  CholmodCholesky();
  ~CholmodCholesky() override;
  CholmodCholesky(const CholmodCholesky&) = delete;
  CholmodCholesky& operator=(const CholmodCholesky&) = delete;
  bool Factorize(const UpperCsc& h, bool pattern_changed, const double* rhs,
                 double* analyse_s, double* factorize_s) override;
  void Solve(const double* rhs, double* x) override;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// The back end for `ordering` (kTime: SparseLdl, kAmd: CholmodCholesky).
std::unique_ptr<SparseCholesky> MakeSparseCholesky(
    SolverOptions::Ordering ordering, bool fuse_forward_substitution);

}  // namespace pgloc

#endif  // PGLOC_SOLVE_SPARSE_CHOLESKY_H_
