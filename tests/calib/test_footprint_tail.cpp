// The clipped footprint's energy beyond an edge (footprint_tail.hpp) against direct integration over
// the disc, the unclipped limit (erfc), its symmetry, the clip itself and the inverse.
#include <gtest/gtest.h>

#include <cmath>

#include "mfcalib/calib/registration/footprint_tail.hpp"
#include "mfcalib/core/error.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;

namespace {

// The fraction of a unit-variance 2-D Gaussian inside radius R with first coordinate above x: a
// midpoint grid of 0.004 sigma, turned by an odd angle so that no row lies along the edge.
double gridFraction(double x, double R) {
  const double c = std::cos(0.41), s = std::sin(0.41), h = 0.004;
  double on = 0.0, all = 0.0;
  for (double i = -R + h / 2; i < R; i += h)
    for (double j = -R + h / 2; j < R; j += h) {
      if (i * i + j * j > R * R) continue;
      const double w = std::exp(-0.5 * (i * i + j * j));
      all += w;
      if (c * i - s * j > x) on += w;
    }
  return on / all;
}

}  // namespace

TEST(FootprintTail, MatchesTheClippedDiscIntegratedDirectly) {
  for (double x : {-2.5, -1.0, 0.3, 1.5, 2.0, 2.5, 2.8}) {
    const double grid = gridFraction(x, 3.0);
    EXPECT_NEAR(footprintTailFraction(x, 3.0), grid, 2e-4 + 2e-3 * grid) << x;
  }
}

TEST(FootprintTail, IsErfcWithoutTheClipAndEndsAtIt) {
  for (double x : {-3.0, -1.0, 0.0, 0.7, 2.0, 3.5})
    EXPECT_NEAR(footprintTailFraction(x, 6.0), 0.5 * std::erfc(x / std::sqrt(2.0)), 1e-6) << x;
  for (double R : {1.0, 2.5, 3.0, 4.0}) {
    EXPECT_NEAR(footprintTailFraction(0.0, R), 0.5, 1e-9) << R;
    EXPECT_NEAR(footprintTailFraction(0.8, R) + footprintTailFraction(-0.8, R), 1.0, 1e-9) << R;
    EXPECT_EQ(footprintTailFraction(R, R), 0.0);
    EXPECT_EQ(footprintTailFraction(-R - 1.0, R), 1.0);
    // The clip takes energy from the tail: less beyond x than the Gaussian without it.
    EXPECT_LT(footprintTailFraction(0.9 * R, R), 0.5 * std::erfc(0.9 * R / std::sqrt(2.0)));
  }
  // At 2 sigma the default clip of 3 already matters: it removes the ends of the chord there.
  EXPECT_LT(footprintTailFraction(2.0, 3.0), 0.5 * std::erfc(2.0 / std::sqrt(2.0)));
}

TEST(FootprintTail, InverseRoundTripsAndRejectsBadInput) {
  for (double R : {1.5, 3.0, 6.0})
    for (double f : {1e-9, 1e-4, 0.0156, 0.3, 0.5, 0.9, 1.0 - 1e-6}) {
      const double x = footprintTailInverse(f, R);
      EXPECT_GE(x, -R);
      EXPECT_LE(x, R);
      EXPECT_NEAR(footprintTailFraction(x, R), f, 1e-6 + 1e-3 * f) << R << " " << f;
    }
  EXPECT_NEAR(footprintTailInverse(0.5, 3.0), 0.0, 1e-6);
  EXPECT_THROW(footprintTailInverse(0.0, 3.0), Error);
  EXPECT_THROW(footprintTailInverse(1.0, 3.0), Error);
  EXPECT_THROW(footprintTailFraction(0.0, 0.5), Error);
  EXPECT_THROW(footprintTailFraction(0.0, 7.0), Error);
}
