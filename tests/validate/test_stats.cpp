// The population statistics: exact rate intervals against published values, the gate's pass
// threshold against a brute-force binomial sum, and quantile intervals that cover the true
// quantile at their stated rate.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "validate/stats.hpp"

using namespace mfcalib::validate;

TEST(Stats, ClopperPearsonMatchesPublishedValues) {
  // 0 of 10: [0, 0.3085]; 10 of 10: [0.6915, 1]; 5 of 10: [0.1871, 0.8129] (95 %).
  Interval a = rateInterval(0, 10);
  EXPECT_DOUBLE_EQ(a.lo, 0.0);
  EXPECT_NEAR(a.hi, 0.3085, 1e-4);
  Interval b = rateInterval(10, 10);
  EXPECT_NEAR(b.lo, 0.6915, 1e-4);
  EXPECT_DOUBLE_EQ(b.hi, 1.0);
  Interval c = rateInterval(5, 10);
  EXPECT_NEAR(c.lo, 0.1871, 1e-4);
  EXPECT_NEAR(c.hi, 0.8129, 1e-4);
  Interval d = rateInterval(97, 100);
  EXPECT_NEAR(d.lo, 0.9148, 1e-3);
  EXPECT_NEAR(d.hi, 0.9938, 1e-3);
  EXPECT_DOUBLE_EQ(rateInterval(0, 0).hi, 1.0);
}

TEST(Stats, BinomialCdfAndGateThreshold) {
  EXPECT_NEAR(binomialCdf(0, 10, 0.5), 1.0 / 1024.0, 1e-12);
  EXPECT_NEAR(binomialCdf(5, 10, 0.5), 638.0 / 1024.0, 1e-12);
  for (int n : {5, 10, 20, 50}) {
    for (double claimed : {0.8, 0.9, 0.97}) {
      const int k = minimumPasses(n, claimed, 0.01);
      // Fewer than k passes is rare under the claim; k - 1 passes would not be.
      EXPECT_LT(binomialCdf(k - 1, n, claimed), 0.01) << n << " " << claimed;
      if (k < n) {
        EXPECT_GE(binomialCdf(k, n, claimed), 0.01) << n << " " << claimed;
      }
    }
  }
  EXPECT_EQ(minimumPasses(10, 0.97, 0.01), 8);  // 7 of 10 at 97 % has P = 0.0028; 8 of 10, 0.0345
}

TEST(Stats, QuantileIntervalsCoverTheTrueQuantile) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  int covered = 0, trials = 400;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> x(60);
    for (auto& v : x) v = g(rng);
    const QuantileEstimate m = quantile(x, 0.5);
    ASSERT_TRUE(m.bounded);
    covered += m.lo <= 0.0 && 0.0 <= m.hi;
  }
  // The interval is conservative (order statistics): at least 95 % minus the sampling error.
  EXPECT_GT(covered, 0.92 * trials);
  const QuantileEstimate small = quantile({1.0, 2.0, 3.0}, 0.95);
  EXPECT_FALSE(small.bounded);  // three samples cannot bracket a 95 % quantile
  EXPECT_DOUBLE_EQ(small.value, 3.0);
}
