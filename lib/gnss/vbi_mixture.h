// A K-component 1-D Gaussian mixture of the pseudorange error e [m], every
// weight, mean and sigma free, fitted by variational Bayesian inference
// (Bishop, Pattern Recognition and Machine Learning, section 10.2): a
// Dirichlet prior on the weights (concentration alpha0) and a Normal-Wishart
// (1-D: Normal-Gamma) prior on each component's mean and precision (mean m0
// = 0, information scaling beta0, dof nu0, scatter W0^-1 = nu0 times the
// sample variance of the data, so the prior scales with the residuals). The
// fit returns the posterior expectations: weight (alpha0 + N_k) / (K alpha0 +
// N), mean m_k, precision nu_k W_k. This is the error model libRSF self-tunes
// for GNSS (TUC-ProAut/libRSF `msm_vbi_full_inc`, config/Default_GNSS.yaml:
// 3 components of sigma 5, 50, 500 m, alpha0 1, nu0 1, beta0 1e-4),
// re-implemented here from the method, not from its code.
//
// Incremental (libRSF's "incremental" tuning, applications/
// AppPool_Adaptive.cpp): the mixture is kept from one fit to the next and
// warm-starts it; each fit first adds one component born from the data's
// sample mean and sigma (the oldest mixture's lowest-weight component leaves
// when max_components are reached), and components whose expected weight
// falls under min_samples_per_component / N are removed during the fit, so
// the number of components follows the data. Batch: every fit starts from
// `components` components of mean 0 and sigmas init_sigma_m * 10^j.
//
// After each fit the offset is removed (remove_offset): of the components of
// weight >= 0.8 / K, the one with the lowest mean is taken as the
// line-of-sight one and every mean is shifted so it sits at 0 (the clocks
// absorb a common offset; libRSF's GaussianMixture<1>::removeOffset); it is
// then component 0 of the result (the LOS component of the classification).
#ifndef PGLOC_GNSS_VBI_MIXTURE_H_
#define PGLOC_GNSS_VBI_MIXTURE_H_

#include <string>
#include <vector>

#include "common/range.h"

namespace pgloc {

struct MixtureComponent {
  double weight = 1.0;   // [-], (0, 1], the weights sum to 1
  double mean_m = 0.0;   // [m]
  double sigma_m = 5.0;  // [m], > 0
};

// -log of component c's weighted density at e, without 0.5 log(2 pi):
// 0.5 u^2 - log(w / sigma), u = (e - mean) / sigma.
double ComponentNll(const MixtureComponent& c, double error_m);
// Index of the component of the largest weighted density at e; -1 if the
// mixture is empty.
int BestComponent(const std::vector<MixtureComponent>& mixture, double error_m);

struct VbiMixtureOptions {
  int components = 3;                    // K of the batch start [-], [1, 10]
  double init_sigma_m = 5.0;             // sigma of the first [m], > 0
  double dirichlet_concentration = 1.0;  // alpha0 [-], [1e-6, 1e6]
  double normal_info_scaling = 1e-4;     // beta0 [-], [1e-9, 1e6]
  double wishart_dof = 1.0;              // nu0 [-], [1e-3, 1e6]
  // VB iterations per fit [-], [1, 1000]. Incremental: the next fit starts
  // from where this one stopped, so a cap spreads the fit over updates.
  int max_iterations = 100;
  // The fit stops when sum_i sum_k rho_ik changes by less than this,
  // relative [-], [0, 1].
  double min_likelihood_change = 1e-5;
  int min_samples = 15;      // fewer residuals: no fit [-]
  bool incremental = false;  // see the header comment
  // Incremental: the most components [-], [1, 32]. Each fit adds one; at
  // the cap the lightest leaves for it (so 2 keeps one old component).
  int max_components = 10;
  double min_samples_per_component = 2;  // incremental pruning [-], >= 0
  bool remove_offset = true;
  // The unoptimised transcription of the iteration (two exps per
  // responsibility and iteration) instead of the fast kernel (vbi_mixture.cc:
  // the same sums, one exp per non-negligible responsibility); kept as the
  // tests' reference, 1.7x slower.
  bool reference_kernel = false;
  bool IsValid(std::string* error) const;
};

// Valid ranges of the options the command line sets (IsValid, docs/flags.md).
struct VbiMixtureRanges {
  static constexpr ValueRange max_iterations{1.0, 1000.0, ""};
  static constexpr ValueRange min_likelihood_change{0.0, 1.0, ""};
  static constexpr ValueRange max_components{1.0, 32.0, ""};
};

// The K components of the batch start: mean 0, sigma init_sigma_m 10^j,
// weight 1 / K.
std::vector<MixtureComponent> SpreadMixture(int components,
                                            double init_sigma_m);

// Digamma psi(x) for x > 0, NaN otherwise (recurrence to x >= 6, then the
// asymptotic series); exposed for the tests.
double Digamma(double x);

class VbiMixtureFitter {
 public:
  explicit VbiMixtureFitter(const VbiMixtureOptions& options);

  // Fits the mixture to residuals e [m]. Returns false (mixture unchanged)
  // with fewer than min_samples residuals or a non-finite one.
  bool Fit(const std::vector<double>& error_m);

  const std::vector<MixtureComponent>& mixture() const { return mixture_; }
  // VB iterations of the last fit [-].
  int last_iterations() const { return last_iterations_; }

 private:
  VbiMixtureOptions o_;
  std::vector<MixtureComponent> mixture_;
  int last_iterations_ = 0;
};

}  // namespace pgloc

#endif  // PGLOC_GNSS_VBI_MIXTURE_H_
