// A robust loss applied to one residual block as Ceres applies it
// (internal/ceres/corrector.{h,cc}: Triggs et al., "Bundle adjustment - a
// modern synthesis", 1999, eq. 10), for the own Gauss-Newton: Ceres'
// Corrector is internal (libceres-dev installs no corrector.h and exports
// none of its symbols), so this is its one re-statement here, and
// tests/solve/gauss_newton_test.cc (NormalEquationsMatchCeres) holds it
// equal to Ceres' Problem::Evaluate for Huber and Cauchy.
//
// With s = |r|^2 and ρ = (ρ, ρ', ρ'') at s: cost 0.5 ρ; if s > 0 and ρ'' > 0,
// α = 1 - sqrt(1 + 2 s ρ'' / ρ'), else α = 0;
//
//   r~ = sqrt(ρ') / (1 - α) r
//   J~ = sqrt(ρ') (I - α r r^T / s) J
//
// so that J~^T J~ and J~^T r~ are the Gauss-Newton model of 0.5 ρ(|r|^2).
#ifndef PGLOC_SOLVE_FACTORS_ROBUST_CORRECTION_H_
#define PGLOC_SOLVE_FACTORS_ROBUST_CORRECTION_H_

#include <ceres/loss_function.h>

#include <cmath>

namespace pgloc {

class RobustCorrection {
 public:
  RobustCorrection(double sq_norm, const ceres::LossFunction& loss) {
    double rho[3];
    loss.Evaluate(sq_norm, rho);
    cost_ = 0.5 * rho[0];
    sqrt_rho1_ = std::sqrt(rho[1]);
    residual_scaling_ = sqrt_rho1_;
    if (sq_norm != 0.0 && rho[2] > 0.0) {
      const double d = 1.0 + 2.0 * sq_norm * rho[2] / rho[1];
      const double alpha = 1.0 - std::sqrt(d);
      residual_scaling_ = sqrt_rho1_ / (1 - alpha);
      alpha_sq_norm_ = alpha / sq_norm;
    }
  }

  double cost() const { return cost_; }

  // J (row-major m x cols) in place; `r` the uncorrected residuals.
  void CorrectJacobian(int m, int cols, const double* r, double* j) const {
    for (int c = 0; c < cols; ++c) {
      double rj = 0.0;
      for (int i = 0; i < m; ++i) rj += r[i] * j[i * cols + c];
      for (int i = 0; i < m; ++i)
        j[i * cols + c] =
            sqrt_rho1_ * (j[i * cols + c] - alpha_sq_norm_ * r[i] * rj);
    }
  }

  // After the Jacobians (they need the uncorrected r).
  void CorrectResiduals(int m, double* r) const {
    for (int i = 0; i < m; ++i) r[i] *= residual_scaling_;
  }

 private:
  double cost_ = 0.0;
  double sqrt_rho1_ = 1.0;
  double residual_scaling_ = 1.0;
  double alpha_sq_norm_ = 0.0;
};

}  // namespace pgloc

#endif  // PGLOC_SOLVE_FACTORS_ROBUST_CORRECTION_H_
