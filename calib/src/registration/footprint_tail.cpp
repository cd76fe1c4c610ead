// Energy of a clipped Gaussian footprint beyond an edge (footprint_tail.hpp).
#include "mfcalib/calib/registration/footprint_tail.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "mfcalib/core/error.hpp"

namespace mfcalib::calib {
namespace {

constexpr int kCells = 8192;  // table cells over [-R, R]: 0.0007 sigma apart at R = 3

/// P_R at the kCells + 1 nodes x_i = -R + i 2R / kCells, built once per R (per thread: the inflation
/// model is evaluated per edge point, all with the same beam).
const std::vector<double>& table(double R) {
  thread_local double cached_r = -1.0;
  thread_local std::vector<double> p;
  if (cached_r == R) return p;
  if (!(R >= 1.0 && R <= 6.0)) throw Error("footprint tail: tail_sigmas must be in [1, 6]");
  // Cumulative integral of the chord-weighted density from R down to -R: Simpson per cell, so the
  // square-root fall of the chord at the rim (erf(sqrt(R^2 - s^2) / sqrt2)) is integrated to 1e-7.
  const double h = 2.0 * R / kCells;
  const auto g = [R](double s) {
    const double c = std::max(0.0, R * R - s * s);
    return std::exp(-0.5 * s * s) * std::erf(std::sqrt(c / 2.0));
  };
  p.assign(kCells + 1, 0.0);
  for (int i = kCells - 1; i >= 0; --i) {
    const double a = -R + i * h, b = a + h;
    p[static_cast<std::size_t>(i)] = p[static_cast<std::size_t>(i) + 1] + h / 6.0 * (g(a) + 4.0 * g(0.5 * (a + b)) + g(b));
  }
  const double total = p[0];  // = sqrt(2 pi) F(R), up to the quadrature
  for (double& v : p) v /= total;
  cached_r = R;
  return p;
}

}  // namespace

double footprintTailFraction(double x, double R) {
  const std::vector<double>& p = table(R);
  if (!(x > -R)) return 1.0;
  if (!(x < R)) return 0.0;
  const double u = (x + R) / (2.0 * R) * kCells;
  const int i = std::min(kCells - 1, static_cast<int>(u));
  const double t = u - i;
  return (1.0 - t) * p[static_cast<std::size_t>(i)] + t * p[static_cast<std::size_t>(i) + 1];
}

double footprintTailInverse(double f, double R) {
  if (!(f > 0.0 && f < 1.0)) throw Error("footprint tail: the energy fraction must be in (0, 1)");
  const std::vector<double>& p = table(R);
  if (f == 0.5) return 0.0;  // exactly: equal echoes, bleeding (beam_correction.cpp) do not move the edge
  // p falls from 1 at node 0 to 0 at node kCells: the first node at or below f, then linear.
  const auto it = std::lower_bound(p.begin(), p.end(), f, [](double a, double b) { return a > b; });
  const auto i = static_cast<int>(it - p.begin());
  if (i <= 0) return -R;
  const double hi = p[static_cast<std::size_t>(i) - 1], lo = p[static_cast<std::size_t>(i)];
  const double t = hi > lo ? (hi - f) / (hi - lo) : 0.0;
  return -R + (i - 1 + t) * 2.0 * R / kCells;
}

}  // namespace mfcalib::calib
