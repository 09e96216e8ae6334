#include "gnss/nlos_mixture.h"

#include <algorithm>
#include <cmath>

namespace pgloc {

bool NlosMixture::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(los_weight > 0.0 && los_weight < 1.0))
    return bad("los_weight must lie in (0, 1)");
  if (!(los_scale > 0.0 && std::isfinite(los_scale)))
    return bad("los_scale must be > 0");
  if (!(nlos_mean_m >= 0.0 && std::isfinite(nlos_mean_m)))
    return bad("nlos_mean_m must be >= 0");
  if (!(nlos_sigma_m > 0.0 && std::isfinite(nlos_sigma_m)))
    return bad("nlos_sigma_m must be > 0");
  return true;
}

double ComponentNegLogLikelihood(const NlosMixture& m, int component,
                                 double error_m, double sigma_i_m) {
  const double w = component == 0 ? m.los_weight : 1.0 - m.los_weight;
  const double sigma =
      component == 0 ? m.los_scale * sigma_i_m : m.nlos_sigma_m;
  const double mean = component == 0 ? 0.0 : m.nlos_mean_m;
  const double u = (error_m - mean) / sigma;
  return 0.5 * u * u - std::log(w / sigma);
}

int BestComponent(const NlosMixture& m, double error_m, double sigma_i_m) {
  return ComponentNegLogLikelihood(m, 1, error_m, sigma_i_m) <
                 ComponentNegLogLikelihood(m, 0, error_m, sigma_i_m)
             ? 1
             : 0;
}

bool FitNlosMixture(const std::vector<double>& error_m,
                    const std::vector<double>& sigma_m, const NlosFitOptions& o,
                    NlosMixture* mixture) {
  const size_t n = error_m.size();
  if (static_cast<int>(n) < o.min_ranges || sigma_m.size() != n) return false;
  NlosMixture m = *mixture;
  std::vector<double> g(n);  // responsibility of the NLOS component
  for (int it = 0; it < o.iterations; ++it) {
    for (size_t i = 0; i < n; ++i) {
      const double l0 = ComponentNegLogLikelihood(m, 0, error_m[i], sigma_m[i]);
      const double l1 = ComponentNegLogLikelihood(m, 1, error_m[i], sigma_m[i]);
      // p1 / (p0 + p1) with p = exp(-l), computed stably.
      g[i] = 1.0 / (1.0 + std::exp(l1 - l0));
    }
    double sum_g = 0.0, sum_ge = 0.0, sum_l = 0.0, sum_lu2 = 0.0;
    for (size_t i = 0; i < n; ++i) {
      sum_g += g[i];
      sum_ge += g[i] * error_m[i];
      const double u = error_m[i] / sigma_m[i];
      sum_l += 1.0 - g[i];
      sum_lu2 += (1.0 - g[i]) * u * u;
    }
    m.los_weight = std::clamp(sum_l / static_cast<double>(n), o.min_weight,
                              1.0 - o.min_weight);
    if (sum_l > 0.0) {
      m.los_scale = std::clamp(std::sqrt(sum_lu2 / sum_l), o.min_los_scale,
                               o.max_los_scale);
    }
    // nlos_prior_ranges: n0 pseudo-ranges at the prior's mean and sigma.
    const double n0 = o.nlos_prior_ranges;
    if (sum_g + n0 > 1e-9) {
      m.nlos_mean_m =
          std::max(0.0, (sum_ge + n0 * o.nlos_prior_mean_m) / (sum_g + n0));
      double sum_gd2 = n0 * o.nlos_prior_sigma_m * o.nlos_prior_sigma_m;
      for (size_t i = 0; i < n; ++i) {
        const double d = error_m[i] - m.nlos_mean_m;
        sum_gd2 += g[i] * d * d;
      }
      m.nlos_sigma_m =
          std::max(o.min_nlos_sigma_m, std::sqrt(sum_gd2 / (sum_g + n0)));
    }
  }
  *mixture = m;
  return true;
}

}  // namespace pgloc
