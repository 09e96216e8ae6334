// Statistics for receiver autonomous integrity monitoring (RAIM) of a
// least-squares fix: the chi-square distribution of the weighted residual
// sum r^T W r, which under the null hypothesis (ranges unbiased, variances
// right) has m - n degrees of freedom.
#ifndef PGLOC_GNSS_RAIM_H_
#define PGLOC_GNSS_RAIM_H_

namespace pgloc {

// Regularised lower incomplete gamma function P(a, x) for a > 0, x >= 0
// (series below a + 1, Lentz continued fraction above; relative accuracy
// ~1e-12). NaN for invalid arguments.
double RegularizedGammaP(double a, double x);

// P(X <= x) for X chi-square with `dof` >= 1 degrees of freedom.
double ChiSquareCdf(double x, int dof);

// The x with ChiSquareCdf(x, dof) = p, for p in (0, 1): the global test's
// threshold at false-alarm probability 1 - p (e.g. p = 0.999: 10.83 for 1
// degree of freedom, 20.52 for 5). Accurate to ~1e-9 relative. NaN for
// invalid arguments.
double ChiSquareQuantile(double p, int dof);

}  // namespace pgloc

#endif  // PGLOC_GNSS_RAIM_H_
