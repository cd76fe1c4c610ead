#pragma once
// Statistics for populations of trials: confidence intervals of rates and quantiles, and the
// pass thresholds of a gate on a small fresh population. A population of n fresh scenes measures a
// rate only to within its sampling error; a gate that demanded the target rate of every small
// sample would fail on good code, and one that demanded nothing would pass bad code. The gate
// therefore fails when the sample rejects the claimed rate (a one-sided exact binomial test).
#include <cstddef>
#include <vector>

namespace mfcalib::validate {

struct Interval {
  double lo = 0.0, hi = 0.0;
};

/// Exact (Clopper-Pearson) two-sided interval of a rate from k successes in n trials, at confidence
/// `confidence` (e.g. 0.95). n = 0 gives [0, 1].
Interval rateInterval(int k, int n, double confidence = 0.95);

/// P(X <= k) for X ~ Binomial(n, p).
double binomialCdf(int k, int n, double p);

/// The fewest passes in n trials that do not reject "the true pass rate is at least `claimed`" at
/// significance `alpha` (one-sided exact test): a sample with fewer passes has probability under
/// `alpha` if the claim holds.
int minimumPasses(int n, double claimed, double alpha);

struct QuantileEstimate {
  double value = 0.0;  ///< the sample quantile (nearest rank)
  double lo = 0.0, hi = 0.0;  ///< distribution-free interval from order statistics
  bool bounded = false;       ///< false: too few samples for an interval at this confidence
};

/// The q-quantile of `x` (0 <= q <= 1) with a distribution-free confidence interval (the order
/// statistics whose ranks bracket q at `confidence`, from the binomial distribution of the rank).
QuantileEstimate quantile(std::vector<double> x, double q, double confidence = 0.95);

}  // namespace mfcalib::validate
