#include "solve/sparse_cholesky.h"

#include <cholmod.h>
#include <glog/logging.h>

#include <algorithm>
#include <chrono>

namespace pgloc {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point* t) {
  const auto now = Clock::now();
  const double s = std::chrono::duration<double>(now - *t).count();
  *t = now;
  return s;
}

}  // namespace

bool SparseLdl::Factorize(const UpperCsc& h, bool pattern_changed,
                          const double* rhs, double* analyse_s,
                          double* factorize_s) {
  auto t = Clock::now();
  if (pattern_changed || n_ != h.n) Symbolic(h);
  *analyse_s += SecondsSince(&t);
  const bool ok = Numeric(h, rhs);
  *factorize_s += SecondsSince(&t);
  return ok;
}

// Elimination tree and the column counts of L (strictly below the
// diagonal) from the upper triangle by columns: row k of L reaches, from
// each A(i, k), up the tree to the first node already marked for k.
void SparseLdl::Symbolic(const UpperCsc& h) {
  const int n = n_ = h.n;
  parent_.assign(n, -1);
  flag_.assign(n, -1);
  count_.assign(n, 0);
  for (int k = 0; k < n; ++k) {
    flag_[k] = k;
    for (int p = h.col_ptr[k]; p < h.col_ptr[k + 1]; ++p) {
      for (int i = h.row_index[p]; flag_[i] != k; i = parent_[i]) {
        if (parent_[i] < 0) parent_[i] = k;
        ++count_[i];
        flag_[i] = k;
      }
    }
  }
  lp_.resize(n + 1);
  lp_[0] = 0;
  for (int k = 0; k < n; ++k) lp_[k + 1] = lp_[k] + count_[k];
  li_.resize(lp_[n]);
  lx_.resize(lp_[n]);
  d_.resize(n);
  y_.assign(n, 0.0);
  pattern_.resize(n);
}

// H = L D L^T row by row: row k of L solves L(0:k, 0:k) y = H(0:k, k) over
// the pattern the tree gives. False when a pivot is not positive (H not
// positive definite), as CHOLMOD's LL^T. Fused: row k of L is all that the
// forward substitution L z = rhs needs for z_k, so z is computed here and L
// is streamed through memory once less per solve.
bool SparseLdl::Numeric(const UpperCsc& h, const double* rhs) {
  const int n = n_;
  if (fused_) z_.resize(n);
  double* z = z_.data();
  std::vector<int>& filled = count_;  // entries of each column so far
  for (int k = 0; k < n; ++k) {
    filled[k] = 0;
    int top = n;
    flag_[k] = k;
    for (int p = h.col_ptr[k]; p < h.col_ptr[k + 1]; ++p) {
      int i = h.row_index[p];
      y_[i] += h.values[p];
      int len = 0;
      for (; flag_[i] != k; i = parent_[i]) {
        pattern_[len++] = i;
        flag_[i] = k;
      }
      while (len > 0) pattern_[--top] = pattern_[--len];
    }
    double d = y_[k];
    y_[k] = 0.0;
    double zk = fused_ ? rhs[k] : 0.0;
    for (; top < n; ++top) {
      const int i = pattern_[top];
      const double yi = y_[i];
      y_[i] = 0.0;
      const int end = lp_[i] + filled[i];
      for (int p = lp_[i]; p < end; ++p) y_[li_[p]] -= lx_[p] * yi;
      const double l_ki = yi / d_[i];
      d -= l_ki * yi;
      if (fused_) zk -= l_ki * z[i];
      li_[end] = k;
      lx_[end] = l_ki;
      ++filled[i];
    }
    if (!(d > 0.0)) {
      // Clear the scratch for the next factorisation.
      std::fill(y_.begin(), y_.end(), 0.0);
      return false;
    }
    d_[k] = d;
    if (fused_) z[k] = zk;
  }
  return true;
}

void SparseLdl::Solve(const double* rhs, double* x) {
  const int n = n_;
  if (fused_) {
    std::copy_n(z_.data(), n, x);  // L z = rhs: done
  } else {
    std::copy_n(rhs, n, x);
    for (int j = 0; j < n; ++j) {  // L z = rhs
      const double xj = x[j];
      for (int p = lp_[j]; p < lp_[j + 1]; ++p) x[li_[p]] -= lx_[p] * xj;
    }
  }
  // D w = z and L^T x = w in one sweep: x[j] is final once the rows
  // below it are (the same operations in the same order as two sweeps).
  for (int j = n - 1; j >= 0; --j) {
    double xj = x[j] / d_[j];
    for (int p = lp_[j]; p < lp_[j + 1]; ++p) xj -= lx_[p] * x[li_[p]];
    x[j] = xj;
  }
}

struct CholmodCholesky::State {
  cholmod_common common;
  cholmod_factor* factor = nullptr;
  cholmod_dense *x_dense = nullptr, *y_dense = nullptr, *e_dense = nullptr;
  int n = 0;
};

CholmodCholesky::CholmodCholesky() : state_(std::make_unique<State>()) {
  cholmod_start(&state_->common);
  // As Eigen's CholmodSimplicialLLT: on these chain-like graphs the
  // simplicial factorisation beats the supernodal one (README).
  state_->common.final_asis = 0;
  state_->common.final_ll = 1;
  state_->common.supernodal = CHOLMOD_SIMPLICIAL;
}

CholmodCholesky::~CholmodCholesky() {
  State& s = *state_;
  if (s.factor != nullptr) cholmod_free_factor(&s.factor, &s.common);
  if (s.x_dense != nullptr) cholmod_free_dense(&s.x_dense, &s.common);
  if (s.y_dense != nullptr) cholmod_free_dense(&s.y_dense, &s.common);
  if (s.e_dense != nullptr) cholmod_free_dense(&s.e_dense, &s.common);
  cholmod_finish(&s.common);
}

bool CholmodCholesky::Factorize(const UpperCsc& h, bool pattern_changed,
                                const double*, double* analyse_s,
                                double* factorize_s) {
  State& s = *state_;
  auto t = Clock::now();
  cholmod_sparse a;
  a.nrow = a.ncol = h.n;
  a.nzmax = h.col_ptr[h.n];
  // CHOLMOD does not write A (cholmod_analyze, cholmod_factorize).
  a.p = const_cast<int*>(h.col_ptr);
  a.i = const_cast<int*>(h.row_index);
  a.nz = nullptr;
  a.x = const_cast<double*>(h.values);
  a.z = nullptr;
  a.stype = 1;  // upper triangle
  a.itype = CHOLMOD_INT;
  a.xtype = CHOLMOD_REAL;
  a.dtype = CHOLMOD_DOUBLE;
  a.sorted = 1;
  a.packed = 1;
  if (pattern_changed || s.factor == nullptr || s.n != h.n) {
    if (s.factor != nullptr) cholmod_free_factor(&s.factor, &s.common);
    s.factor = cholmod_analyze(&a, &s.common);
    CHECK(s.factor != nullptr)
        << "CHOLMOD analysis failed: " << s.common.status;
    s.n = h.n;
  }
  *analyse_s += SecondsSince(&t);
  cholmod_factorize(&a, s.factor, &s.common);
  *factorize_s += SecondsSince(&t);
  return s.factor->minor == s.factor->n;
}

void CholmodCholesky::Solve(const double* rhs, double* x) {
  State& s = *state_;
  cholmod_dense b;
  b.nrow = s.n;
  b.ncol = 1;
  b.nzmax = b.d = s.n;
  b.x = const_cast<double*>(rhs);  // read only
  b.z = nullptr;
  b.xtype = CHOLMOD_REAL;
  b.dtype = CHOLMOD_DOUBLE;
  cholmod_solve2(CHOLMOD_A, s.factor, &b, nullptr, &s.x_dense, nullptr,
                 &s.y_dense, &s.e_dense, &s.common);
  CHECK(s.x_dense != nullptr) << "CHOLMOD solve failed: " << s.common.status;
  std::copy_n(static_cast<const double*>(s.x_dense->x), s.n, x);
}

std::unique_ptr<SparseCholesky> MakeSparseCholesky(
    SolverOptions::Ordering ordering, bool fuse_forward_substitution) {
  if (ordering == SolverOptions::Ordering::kAmd)
    return std::make_unique<CholmodCholesky>();
  return std::make_unique<SparseLdl>(fuse_forward_substitution);
}

}  // namespace pgloc
