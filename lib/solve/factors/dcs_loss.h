#ifndef PGLOC_SOLVE_FACTORS_DCS_LOSS_H_
#define PGLOC_SOLVE_FACTORS_DCS_LOSS_H_

#include <ceres/loss_function.h>

namespace pgloc {

// Dynamic covariance scaling (Agarwal et al. 2013) as a Ceres loss on the
// squared whitened residual s: the residual is scaled by
// min(1, 2 phi / (phi + s)), i.e.
//   rho(s) = s                              for s <= phi
//   rho(s) = phi (3 s - phi) / (s + phi)    for s >  phi
// with rho'(s) = (2 phi / (phi + s))^2, continuous with value and slope.
class DcsLoss : public ceres::LossFunction {
 public:
  explicit DcsLoss(double phi) : phi_(phi) {}
  void Evaluate(double s, double rho[3]) const override {
    if (s <= phi_) {
      rho[0] = s;
      rho[1] = 1.0;
      rho[2] = 0.0;
      return;
    }
    const double q = s + phi_;
    rho[0] = phi_ * (3.0 * s - phi_) / q;
    rho[1] = 4.0 * phi_ * phi_ / (q * q);
    rho[2] = -8.0 * phi_ * phi_ / (q * q * q);
  }

 private:
  const double phi_;
};

}  // namespace pgloc

#endif  // PGLOC_SOLVE_FACTORS_DCS_LOSS_H_
