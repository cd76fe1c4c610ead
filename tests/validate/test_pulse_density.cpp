// The scan pattern's pulse density (validate/pulse_density.hpp) against patterns of known density:
// a regular grid, a grid twice as dense on one side of a line, a sparse one (the window grows), and
// one across the azimuth seam of a spinning sensor.
#include <gtest/gtest.h>

#include <cmath>

#include "mfcalib/core/error.hpp"
#include "validate/pulse_density.hpp"

using namespace mfcalib;

namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Vector3d azEl(double az_deg, double el_deg) {
  const double a = az_deg * kDeg, e = el_deg * kDeg;
  return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
}

/// Directions on a grid of `az_step` x `el_step` degrees over [az0, az1) x [el0, el1).
void grid(std::vector<Eigen::Vector3d>* d, double az0, double az1, double az_step, double el0, double el1,
          double el_step) {
  for (double e = el0 + 0.5 * el_step; e < el1; e += el_step)
    for (double a = az0 + 0.5 * az_step; a < az1; a += az_step) d->push_back(azEl(a, e));
}

double perDeg2(const validate::PulseDensity& p, const Eigen::Vector3d& u, const Eigen::Vector3d& across) {
  return p.density(u, across) * kDeg * kDeg;
}

}  // namespace

TEST(PulseDensity, CountsARegularGrid) {
  std::vector<Eigen::Vector3d> d;
  grid(&d, -3.0, 3.0, 0.01, -3.0, 3.0, 0.01);  // 10,000 pulses per square degree
  const sim::ListPattern pattern(d, 1e5);
  const validate::PulseDensity density(pattern, 0, d.size());
  EXPECT_EQ(density.pulses(), d.size());
  for (const double el : {-1.0, 0.0, 0.5})
    EXPECT_NEAR(perDeg2(density, azEl(0.3, el), Eigen::Vector3d::UnitZ()), 1e4, 0.06e4) << el;
  // Any orientation of the window. Turned 45 deg, a strip 0.02 deg wide holds 2 or 3 of the
  // lattice's diagonal rows depending on where it lies; 0.2 deg wide it holds 28 +- 1.
  validate::PulseDensityOptions wide;
  wide.half_across_deg = 0.1;
  const validate::PulseDensity diagonal(pattern, 0, d.size(), wide);
  EXPECT_NEAR(perDeg2(diagonal, azEl(0.0, 0.0), Eigen::Vector3d(0.0, 1.0, 1.0).normalized()), 1e4, 0.06e4);
}

TEST(PulseDensity, SeesADensityStepAcrossTheWindowsNarrowSide) {
  // Elevation rows every 0.005 deg above 0 and every 0.01 deg below: the density doubles across a
  // horizontal line. The window, 0.02 deg across, reads each side's own density right next to it.
  std::vector<Eigen::Vector3d> d;
  grid(&d, -2.0, 2.0, 0.01, -1.0, 0.0, 0.01);
  grid(&d, -2.0, 2.0, 0.01, 0.0, 1.0, 0.005);
  const sim::ListPattern pattern(d, 1e5);
  const validate::PulseDensity density(pattern, 0, d.size());
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(perDeg2(density, azEl(0.0, 0.03), up), 2e4, 0.12e4);
  EXPECT_NEAR(perDeg2(density, azEl(0.0, -0.03), up), 1e4, 0.06e4);
  // Turned along the line, the window straddles it and reads the average.
  EXPECT_NEAR(perDeg2(density, azEl(0.0, 0.0), Eigen::Vector3d::UnitY()), 1.5e4, 0.15e4);
}

TEST(PulseDensity, GrowsTheWindowWhereThePatternIsSparse) {
  // Pulses every 0.1 deg in azimuth and elevation, seen from a point on one row between two
  // columns. The default window, 0.02 deg across, holds that row only: 1 pulse per 0.1 deg along
  // it, so it grows along the row to +-1.6 deg (32 pulses, min_count) and reads the row as a strip:
  // 32 / (0.02 x 3.2) = 500 per square degree. Between rows and columns, a window 0.4 deg across holds four rows and reaches 32
  // pulses at +-0.4 deg: the grid's own 100.
  std::vector<Eigen::Vector3d> d;
  grid(&d, -5.0, 5.0, 0.1, -5.0, 5.0, 0.1);
  const sim::ListPattern pattern(d, 1e5);
  const validate::PulseDensity narrow(pattern, 0, d.size());
  EXPECT_NEAR(perDeg2(narrow, azEl(0.0, 0.05), Eigen::Vector3d::UnitZ()), 500.0, 1.0);
  validate::PulseDensityOptions wide;
  wide.half_across_deg = 0.2;
  const validate::PulseDensity dense(pattern, 0, d.size(), wide);
  EXPECT_NEAR(perDeg2(dense, azEl(0.0, 0.0), Eigen::Vector3d::UnitZ()), 100.0, 2.0);
  // Between rows the narrow window finds nothing, however long: unknown (0), not a small density.
  EXPECT_EQ(narrow.density(azEl(0.0, 0.0), Eigen::Vector3d::UnitZ()), 0.0);
  // Under min_count even at the longest window: unknown too.
  validate::PulseDensityOptions strict;
  strict.min_count = 40;
  EXPECT_EQ(validate::PulseDensity(pattern, 0, d.size(), strict).density(azEl(0.0, 0.05), Eigen::Vector3d::UnitZ()), 0.0);
}

TEST(PulseDensity, CountsAcrossTheAzimuthSeam) {
  // A spinning sensor's pulses around azimuth +-180 deg.
  std::vector<Eigen::Vector3d> d;
  grid(&d, 178.0, 180.0, 0.01, -1.0, 1.0, 0.01);
  grid(&d, -180.0, -178.0, 0.01, -1.0, 1.0, 0.01);
  const sim::ListPattern pattern(d, 1e5);
  const validate::PulseDensity density(pattern, 0, d.size());
  EXPECT_NEAR(perDeg2(density, azEl(180.0, 0.0), Eigen::Vector3d::UnitZ()), 1e4, 0.06e4);
  EXPECT_NEAR(perDeg2(density, azEl(180.0, 0.0), Eigen::Vector3d::UnitY()), 1e4, 0.06e4);
}

TEST(PulseDensity, RefusesBadOptions) {
  validate::PulseDensityOptions o;
  o.cell_deg = 0.0;
  EXPECT_THROW(o.check(), Error);
  o = {};
  o.max_half_along_deg = 0.05;  // below half_along_deg
  EXPECT_THROW(o.check(), Error);
  o = {};
  o.min_count = 0;
  EXPECT_THROW(o.check(), Error);
}
