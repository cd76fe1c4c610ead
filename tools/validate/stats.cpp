// Confidence intervals and gate thresholds for trial populations (see stats.hpp).
#include "validate/stats.hpp"

#include <algorithm>
#include <cmath>

namespace mfcalib::validate {

namespace {

// log of the binomial coefficient, exact enough for n up to millions.
double logChoose(int n, int k) { return std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0); }

double binomialPmf(int k, int n, double p) {
  if (p <= 0.0) return k == 0 ? 1.0 : 0.0;
  if (p >= 1.0) return k == n ? 1.0 : 0.0;
  return std::exp(logChoose(n, k) + k * std::log(p) + (n - k) * std::log1p(-p));
}

// The p at which f(p) (monotone decreasing in p) crosses `target`, by bisection on [0, 1].
template <class F>
double solveDecreasing(F f, double target) {
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (f(mid) > target) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

double binomialCdf(int k, int n, double p) {
  if (k < 0) return 0.0;
  if (k >= n) return 1.0;
  double sum = 0.0;
  for (int i = 0; i <= k; ++i) sum += binomialPmf(i, n, p);
  return std::min(1.0, sum);
}

Interval rateInterval(int k, int n, double confidence) {
  if (n <= 0) return {0.0, 1.0};
  const double a = (1.0 - confidence) / 2.0;
  Interval iv;
  // lo: P(X >= k | p) = a, i.e. 1 - cdf(k - 1) = a; cdf(k - 1) decreases with p.
  iv.lo = k == 0 ? 0.0 : solveDecreasing([&](double p) { return binomialCdf(k - 1, n, p); }, 1.0 - a);
  // hi: P(X <= k | p) = a.
  iv.hi = k == n ? 1.0 : solveDecreasing([&](double p) { return binomialCdf(k, n, p); }, a);
  return iv;
}

int minimumPasses(int n, double claimed, double alpha) {
  // The largest k with P(X <= k - 1 | claimed) < alpha rejects for fewer than k passes.
  int k = 0;
  while (k < n && binomialCdf(k, n, claimed) < alpha) ++k;
  return k;
}

QuantileEstimate quantile(std::vector<double> x, double q, double confidence) {
  QuantileEstimate e;
  if (x.empty()) return e;
  std::sort(x.begin(), x.end());
  const int n = static_cast<int>(x.size());
  const int rank = std::clamp(static_cast<int>(std::ceil(q * n)) - 1, 0, n - 1);  // nearest rank
  e.value = x[static_cast<std::size_t>(rank)];
  // The rank of the true quantile among the order statistics is Binomial(n, q): take the widest
  // symmetric tail that keeps at least `confidence` inside [x_(l), x_(u)].
  const double a = (1.0 - confidence) / 2.0;
  int l = -1, u = n;
  for (int i = 0; i < n; ++i)
    if (binomialCdf(i, n, q) <= a) l = i;  // P(rank <= l) <= a: x_(l+1) is a lower bound
  for (int i = n - 1; i >= 0; --i)
    if (1.0 - binomialCdf(i - 1, n, q) <= a) u = i;  // P(rank >= u) <= a
  if (l >= 0 && l < n && u < n && u >= 0) {
    e.lo = x[static_cast<std::size_t>(l)];
    e.hi = x[static_cast<std::size_t>(u)];
    e.bounded = true;
  }
  return e;
}

}  // namespace mfcalib::validate
