// Error model of a pseudorange in an urban canyon: a two-component Gaussian
// mixture of the line-of-sight (LOS) error, zero mean with the range's own
// sigma times a common scale, and the reflected (NLOS) error, positively
// biased because a reflection only ever lengthens the path:
//
//   p(e_i) = w_los  N(e_i; 0, (s * sigma_i)^2)
//          + w_nlos N(e_i; mu_nlos, sigma_nlos^2),   w_los + w_nlos = 1,
//
// with e_i = measured - predicted range [m]. The solver uses it as a
// max-mixture (Olson & Agarwal 2013; libRSF's self-tuning mixtures,
// Pfeifer & Protzel): each range takes the component that explains it best.
// FitNlosMixture self-tunes the parameters by expectation maximisation on
// the residuals of the current solution, so nothing is fixed to one drive.
#ifndef PGLOC_GNSS_NLOS_MIXTURE_H_
#define PGLOC_GNSS_NLOS_MIXTURE_H_

#include <string>
#include <vector>

namespace pgloc {

struct NlosMixture {
  double los_weight = 0.6;     // w_los [-]; w_nlos = 1 - w_los
  double los_scale = 1.0;      // s: LOS sigma = s * sigma_i [-]
  double nlos_mean_m = 20.0;   // mu_nlos [m], >= 0
  double nlos_sigma_m = 30.0;  // sigma_nlos [m]
  bool IsValid(std::string* error) const;
};

// -log of one component's weighted density at e, without the 0.5 log(2 pi)
// common to both: 0.5 u^2 - log(w / sigma) with u = (e - mean) / sigma.
// Component 0 is LOS (sigma = los_scale * sigma_i), 1 is NLOS.
double ComponentNegLogLikelihood(const NlosMixture& m, int component,
                                 double error_m, double sigma_i_m);

// The component with the larger weighted density (0 LOS, 1 NLOS).
int BestComponent(const NlosMixture& m, double error_m, double sigma_i_m);

struct NlosFitOptions {
  int iterations = 20;         // EM iterations [-]
  double min_los_scale = 0.5;  // bounds on s [-]
  double max_los_scale = 10.0;
  double min_nlos_sigma_m = 2.0;  // floor on sigma_nlos [m]
  double min_weight = 0.02;       // bounds on w_los: [min, 1 - min] [-]
  int min_ranges = 30;            // fewer residuals: keep the model [-]
  // MAP-EM: a conjugate prior on the NLOS component worth this many ranges
  // at (nlos_prior_mean_m, nlos_prior_sigma_m); it rules where few ranges
  // are NLOS and fades where many are. 0 = maximum likelihood. [-], >= 0
  double nlos_prior_ranges = 0.0;
  double nlos_prior_mean_m = 20.0;   // [m], >= 0
  double nlos_prior_sigma_m = 30.0;  // [m], > 0
};

// EM on residuals e_i with sigmas sigma_i, starting from *mixture and
// updating it in place: responsibilities, then w, s (weighted RMS of the
// normalised LOS residuals), mu_nlos (clamped at >= 0) and sigma_nlos
// (with nlos_prior_ranges, their MAP estimates).
// Returns false (mixture unchanged) with too few residuals.
bool FitNlosMixture(const std::vector<double>& error_m,
                    const std::vector<double>& sigma_m,
                    const NlosFitOptions& options, NlosMixture* mixture);

}  // namespace pgloc

#endif  // PGLOC_GNSS_NLOS_MIXTURE_H_
