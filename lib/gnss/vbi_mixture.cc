#include "gnss/vbi_mixture.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pgloc {

double ComponentNll(const MixtureComponent& c, double error_m) {
  const double u = (error_m - c.mean_m) / c.sigma_m;
  return 0.5 * u * u - std::log(c.weight / c.sigma_m);
}

int BestComponent(const std::vector<MixtureComponent>& mixture,
                  double error_m) {
  if (mixture.empty()) return -1;
  int best = 0;
  double best_nll = ComponentNll(mixture[0], error_m);
  for (size_t j = 1; j < mixture.size(); ++j) {
    const double nll = ComponentNll(mixture[j], error_m);
    if (nll < best_nll) {
      best_nll = nll;
      best = static_cast<int>(j);
    }
  }
  return best;
}

bool VbiMixtureOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  auto in = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
  if (!(components >= 1 && components <= 10))
    return bad("vbi components must be in [1, 10]");
  if (!(init_sigma_m > 0.0 && std::isfinite(init_sigma_m)))
    return bad("vbi init_sigma_m must be > 0");
  if (!in(dirichlet_concentration, 1e-6, 1e6))
    return bad("vbi dirichlet_concentration must be in [1e-6, 1e6]");
  if (!in(normal_info_scaling, 1e-9, 1e6))
    return bad("vbi normal_info_scaling must be in [1e-9, 1e6]");
  if (!in(wishart_dof, 1e-3, 1e6))
    return bad("vbi wishart_dof must be in [1e-3, 1e6]");
  using R = VbiMixtureRanges;
  if (!R::max_iterations.Contains(max_iterations))
    return bad("vbi max_iterations must be in [1, 1000]");
  if (!R::min_likelihood_change.Contains(min_likelihood_change))
    return bad("vbi min_likelihood_change must be in [0, 1]");
  if (min_samples < 2) return bad("vbi min_samples must be >= 2");
  if (!R::max_components.Contains(max_components))
    return bad("vbi max_components must be in [1, 32]");
  if (!(min_samples_per_component >= 0.0))
    return bad("vbi min_samples_per_component must be >= 0");
  return true;
}

std::vector<MixtureComponent> SpreadMixture(int components,
                                            double init_sigma_m) {
  std::vector<MixtureComponent> m(components);
  for (int j = 0; j < components; ++j) {
    m[j].weight = 1.0 / components;
    m[j].mean_m = 0.0;
    m[j].sigma_m = init_sigma_m * std::pow(10.0, j);
  }
  return m;
}

double Digamma(double x) {
  if (!(x > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  double result = 0.0;
  while (x < 6.0) {
    result -= 1.0 / x;
    x += 1.0;
  }
  const double f = 1.0 / (x * x);
  // psi(x) ~ ln x - 1/(2x) - sum B_2n / (2n x^2n)
  result += std::log(x) - 0.5 / x -
            f * (1.0 / 12 -
                 f * (1.0 / 120 - f * (1.0 / 252 - f * (1.0 / 240 - f / 132))));
  return result;
}

VbiMixtureFitter::VbiMixtureFitter(const VbiMixtureOptions& options)
    : o_(options) {
  if (!o_.incremental)
    mixture_ = SpreadMixture(o_.components, o_.init_sigma_m);
  else
    mixture_ = {MixtureComponent{1.0, 0.0, o_.init_sigma_m}};
}

namespace {

// Normalises one column of log values in place to probabilities.
void NormaliseLog(std::vector<double>* log_p) {
  double mx = -std::numeric_limits<double>::infinity();
  for (double v : *log_p) mx = std::max(mx, v);
  double s = 0.0;
  for (double& v : *log_p) {
    v = std::exp(v - mx);
    s += v;
  }
  for (double& v : *log_p) v /= s;
}

// The posterior of one fit: per component the expected weight, the mean m_k,
// the scatter W_k^-1 and the dof nu_k.
struct Posterior {
  std::vector<double> weight, mean, w_inv, nu;
};

// The hyper-parameters of the prior (the header comment).
struct Prior {
  double alpha0, beta0, nu0, m0, w0_inv;
};

// The unoptimised transcription of Bishop 10.2 (responsibilities r[k][i],
// the convergence measure sum_i sum_k exp(log rho_ik)): the reference the
// fast kernel is tested against (VbiMixtureOptions::reference_kernel).
int IterateReference(const VbiMixtureOptions& o, const Prior& p,
                     const std::vector<double>& e,
                     const std::vector<MixtureComponent>& m, Posterior* post) {
  const size_t n = e.size();
  size_t k_count = m.size();
  std::vector<std::vector<double>> r(k_count, std::vector<double>(n));
  {
    std::vector<double> col(k_count);
    for (size_t i = 0; i < n; ++i) {
      for (size_t k = 0; k < k_count; ++k) col[k] = -ComponentNll(m[k], e[i]);
      NormaliseLog(&col);
      for (size_t k = 0; k < k_count; ++k) r[k][i] = col[k];
    }
  }
  std::vector<double> alpha, beta, mk, w_inv, nu, weight;
  double likelihood_old = 0.0;
  const double min_weight = o.min_samples_per_component / n;
  int iterations = 0;
  for (int it = 1; it <= o.max_iterations; ++it) {
    iterations = it;
    k_count = r.size();
    alpha.assign(k_count, 0.0);
    beta = mk = w_inv = nu = weight = alpha;
    double alpha_sum = 0.0;
    for (size_t k = 0; k < k_count; ++k) {
      double nk = 0.0, sx = 0.0;
      for (size_t i = 0; i < n; ++i) {
        nk += r[k][i];
        sx += r[k][i] * e[i];
      }
      const double xbar = nk > 1e-12 ? sx / nk : 0.0;
      double ns = 0.0;  // N_k S_k
      for (size_t i = 0; i < n; ++i)
        ns += r[k][i] * (e[i] - xbar) * (e[i] - xbar);
      alpha[k] = p.alpha0 + nk;
      alpha_sum += alpha[k];
      beta[k] = p.beta0 + nk;
      mk[k] = (p.beta0 * p.m0 + nk * xbar) / beta[k];
      w_inv[k] = p.w0_inv + ns +
                 p.beta0 * nk / (p.beta0 + nk) * (xbar - p.m0) * (xbar - p.m0);
      nu[k] = p.nu0 + nk;
      weight[k] = (p.alpha0 + nk) / (k_count * p.alpha0 + n);
    }
    // Responsibilities from the expectations under the posterior.
    const double psi_sum = Digamma(alpha_sum);
    std::vector<double> base(k_count);
    for (size_t k = 0; k < k_count; ++k) {
      const double e_ln_pi = Digamma(alpha[k]) - psi_sum;
      const double e_ln_lambda =
          Digamma(0.5 * nu[k]) + std::log(2.0) - std::log(w_inv[k]);
      base[k] = e_ln_pi + 0.5 * e_ln_lambda - 0.5 / beta[k];
    }
    double likelihood = 0.0;
    std::vector<double> col(k_count);
    for (size_t i = 0; i < n; ++i) {
      for (size_t k = 0; k < k_count; ++k) {
        const double d = e[i] - mk[k];
        col[k] = base[k] - 0.5 * nu[k] / w_inv[k] * d * d;
        likelihood += std::exp(col[k]);
      }
      NormaliseLog(&col);
      for (size_t k = 0; k < k_count; ++k) r[k][i] = col[k];
    }
    // Incremental: components that too few samples support leave.
    bool pruned = false;
    if (o.incremental) {
      for (long k = static_cast<long>(k_count) - 1; k >= 0; --k) {
        if (r.size() > 1 && weight[k] < min_weight) {
          r.erase(r.begin() + k);
          alpha.erase(alpha.begin() + k);
          beta.erase(beta.begin() + k);
          mk.erase(mk.begin() + k);
          w_inv.erase(w_inv.begin() + k);
          nu.erase(nu.begin() + k);
          weight.erase(weight.begin() + k);
          pruned = true;
        }
      }
      if (pruned) {
        for (size_t i = 0; i < n; ++i) {
          double s = 0.0;
          for (size_t k = 0; k < r.size(); ++k) s += r[k][i];
          for (size_t k = 0; k < r.size(); ++k)
            r[k][i] = s > 0.0 ? r[k][i] / s : 1.0 / r.size();
        }
      }
    }
    const bool converged = !pruned && it > 1 && likelihood > 0.0 &&
                           std::abs(likelihood - likelihood_old) / likelihood <
                               o.min_likelihood_change;
    likelihood_old = likelihood;
    if (converged) break;
  }
  post->weight = weight;
  post->mean = mk;
  post->w_inv = w_inv;
  post->nu = nu;
  return iterations;
}

// exp(x) < 2^-57 for x < -40: against the column's largest term, exp(0) =
// 1, such a term moves the column's sum (>= 1) by at most an ulp (up to 26
// of them, not at all: their sum is under half an ulp of 1), so the fast
// kernel takes it as 0 and skips the exp.
constexpr double kNegligibleLog = -40.0;

// Normalises one column of K log values, col[k], to probabilities in place
// (terms under kNegligibleLog of the largest are 0) and returns
// sum_k exp(col[k]) (the column's likelihood) as exp(max) x the sum.
double NormaliseLogFast(double* col, size_t k_count) {
  double mx = col[0];
  for (size_t k = 1; k < k_count; ++k) mx = std::max(mx, col[k]);
  double s = 0.0;
  for (size_t k = 0; k < k_count; ++k) {
    const double d = col[k] - mx;
    const double x = d > kNegligibleLog ? std::exp(d) : 0.0;
    col[k] = x;
    s += x;
  }
  for (size_t k = 0; k < k_count; ++k) col[k] /= s;
  return std::exp(mx) * s;
}

// The same iteration, computed cheaply: one exp per non-negligible
// responsibility (the reference takes two per responsibility: one for the
// convergence measure, one to normalise), the logs, digammas and precision
// factors once per component and iteration, the responsibilities in one
// contiguous K x n array. It computes the same sums in the same order; what
// differs is rounding in the convergence measure and responsibilities under
// exp(-40) taken as 0 (tests/gnss/vbi_mixture_test.cc bounds the difference).
int IterateFast(const VbiMixtureOptions& o, const Prior& p,
                const std::vector<double>& e,
                const std::vector<MixtureComponent>& m, Posterior* post) {
  const size_t n = e.size();
  size_t k_count = m.size();
  std::vector<double> r(k_count * n);  // r[k n + i]
  std::vector<double> col(k_count), base(k_count), half_prec(k_count);
  for (size_t k = 0; k < k_count; ++k) {
    base[k] = std::log(m[k].weight / m[k].sigma_m);
  }
  for (size_t i = 0; i < n; ++i) {
    for (size_t k = 0; k < k_count; ++k) {
      const double u = (e[i] - m[k].mean_m) / m[k].sigma_m;
      col[k] = base[k] - 0.5 * u * u;  // -ComponentNll, the same rounding
    }
    NormaliseLogFast(col.data(), k_count);
    for (size_t k = 0; k < k_count; ++k) r[k * n + i] = col[k];
  }
  std::vector<double> alpha, beta, mk, w_inv, nu, weight;
  double likelihood_old = 0.0;
  const double min_weight = o.min_samples_per_component / n;
  const double log2 = std::log(2.0);
  int iterations = 0;
  for (int it = 1; it <= o.max_iterations; ++it) {
    iterations = it;
    alpha.assign(k_count, 0.0);
    beta = mk = w_inv = nu = weight = alpha;
    double alpha_sum = 0.0;
    for (size_t k = 0; k < k_count; ++k) {
      const double* rk = &r[k * n];
      double nk = 0.0, sx = 0.0;
      for (size_t i = 0; i < n; ++i) {
        nk += rk[i];
        sx += rk[i] * e[i];
      }
      const double xbar = nk > 1e-12 ? sx / nk : 0.0;
      double ns = 0.0;  // N_k S_k
      for (size_t i = 0; i < n; ++i)
        ns += rk[i] * (e[i] - xbar) * (e[i] - xbar);
      alpha[k] = p.alpha0 + nk;
      alpha_sum += alpha[k];
      beta[k] = p.beta0 + nk;
      mk[k] = (p.beta0 * p.m0 + nk * xbar) / beta[k];
      w_inv[k] = p.w0_inv + ns +
                 p.beta0 * nk / (p.beta0 + nk) * (xbar - p.m0) * (xbar - p.m0);
      nu[k] = p.nu0 + nk;
      weight[k] = (p.alpha0 + nk) / (k_count * p.alpha0 + n);
    }
    const double psi_sum = Digamma(alpha_sum);
    for (size_t k = 0; k < k_count; ++k) {
      const double e_ln_pi = Digamma(alpha[k]) - psi_sum;
      const double e_ln_lambda =
          Digamma(0.5 * nu[k]) + log2 - std::log(w_inv[k]);
      base[k] = e_ln_pi + 0.5 * e_ln_lambda - 0.5 / beta[k];
      half_prec[k] = 0.5 * nu[k] / w_inv[k];
    }
    double likelihood = 0.0;
    for (size_t i = 0; i < n; ++i) {
      for (size_t k = 0; k < k_count; ++k) {
        const double d = e[i] - mk[k];
        col[k] = base[k] - half_prec[k] * d * d;
      }
      likelihood += NormaliseLogFast(col.data(), k_count);
      for (size_t k = 0; k < k_count; ++k) r[k * n + i] = col[k];
    }
    bool pruned = false;
    if (o.incremental) {
      // As the reference: the weak components leave, and if all are weak,
      // component 0 stays.
      bool any_strong = false;
      for (size_t k = 0; k < k_count; ++k)
        any_strong = any_strong || !(weight[k] < min_weight);
      size_t kept = 0;
      for (size_t k = 0; k < k_count; ++k) {
        const bool stays = any_strong ? !(weight[k] < min_weight) : k == 0;
        if (!stays) {
          pruned = true;
          continue;
        }
        if (kept != k) {
          std::copy(r.begin() + k * n, r.begin() + (k + 1) * n,
                    r.begin() + kept * n);
          alpha[kept] = alpha[k];
          beta[kept] = beta[k];
          mk[kept] = mk[k];
          w_inv[kept] = w_inv[k];
          nu[kept] = nu[k];
          weight[kept] = weight[k];
        }
        ++kept;
      }
      if (pruned) {
        k_count = kept;
        r.resize(k_count * n);
        for (auto* v : {&alpha, &beta, &mk, &w_inv, &nu, &weight})
          v->resize(k_count);
        for (size_t i = 0; i < n; ++i) {
          double s = 0.0;
          for (size_t k = 0; k < k_count; ++k) s += r[k * n + i];
          for (size_t k = 0; k < k_count; ++k)
            r[k * n + i] = s > 0.0 ? r[k * n + i] / s : 1.0 / k_count;
        }
      }
    }
    const bool converged = !pruned && it > 1 && likelihood > 0.0 &&
                           std::abs(likelihood - likelihood_old) / likelihood <
                               o.min_likelihood_change;
    likelihood_old = likelihood;
    if (converged) break;
  }
  post->weight = weight;
  post->mean = mk;
  post->w_inv = w_inv;
  post->nu = nu;
  return iterations;
}

}  // namespace

bool VbiMixtureFitter::Fit(const std::vector<double>& e) {
  const size_t n = e.size();
  last_iterations_ = 0;
  if (static_cast<int>(n) < o_.min_samples) return false;
  double mean = 0.0;
  for (double x : e) {
    if (!std::isfinite(x)) return false;
    mean += x;
  }
  mean /= n;
  double var = 0.0;
  for (double x : e) var += (x - mean) * (x - mean);
  var = std::max(var / (n - 1), 1e-6);

  std::vector<MixtureComponent> m;
  if (o_.incremental) {
    m = mixture_;
    if (static_cast<int>(m.size()) >= o_.max_components) {
      auto lowest = std::min_element(
          m.begin(), m.end(),
          [](const auto& a, const auto& b) { return a.weight < b.weight; });
      m.erase(lowest);
    }
    m.push_back({1.0 / (m.size() + 1), mean, std::sqrt(var)});
    double sw = 0.0;
    for (const auto& c : m) sw += c.weight;
    for (auto& c : m) c.weight /= sw;
  } else {
    m = SpreadMixture(o_.components, o_.init_sigma_m);
  }

  // m0 = 0; the scatter of the prior W0^-1 = nu0 x the sample variance.
  const Prior prior{o_.dirichlet_concentration, o_.normal_info_scaling,
                    o_.wishart_dof, 0.0, o_.wishart_dof * var};
  Posterior post;
  last_iterations_ = o_.reference_kernel
                         ? IterateReference(o_, prior, e, m, &post)
                         : IterateFast(o_, prior, e, m, &post);
  const std::vector<double>& weight = post.weight;
  const std::vector<double>& mk = post.mean;
  const std::vector<double>& w_inv = post.w_inv;
  const std::vector<double>& nu = post.nu;

  // Posterior expectations.
  m.assign(weight.size(), MixtureComponent{});
  double sw = 0.0;
  for (size_t k = 0; k < m.size(); ++k) {
    m[k].weight = weight[k];
    m[k].mean_m = mk[k];
    m[k].sigma_m = std::sqrt(w_inv[k] / nu[k]);
    sw += weight[k];
  }
  for (auto& c : m) c.weight /= sw;

  std::sort(m.begin(), m.end(),
            [](const auto& a, const auto& b) { return a.mean_m < b.mean_m; });
  // The LOS component: the lowest mean among the heavy ones, first.
  const double heavy = 0.8 / m.size();
  size_t los = 0;
  while (los + 1 < m.size() && m[los].weight < heavy) ++los;
  std::rotate(m.begin(), m.begin() + los, m.begin() + los + 1);
  if (o_.remove_offset) {
    const double offset = m[0].mean_m;
    for (auto& c : m) c.mean_m -= offset;
  }
  mixture_ = m;
  return true;
}

}  // namespace pgloc
