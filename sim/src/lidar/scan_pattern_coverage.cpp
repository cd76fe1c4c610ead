// Field of view and coverage of a scan pattern (scan_pattern.hpp): what the datasheet promises,
// measured from the pattern itself, and how quickly a non-repetitive pattern fills it.
#include <algorithm>
#include <cmath>
#include <vector>

#include "mfcalib/core/error.hpp"
#include "mfcalib/sim/scan_pattern.hpp"

namespace mfcalib::sim {

FovResult measureFov(const ScanPattern& pattern, double seconds) {
  FovResult r;
  r.pulses = pattern.pulseCount(seconds);
  double az_min = 1e9, az_max = -1e9, el_min = 1e9, el_max = -1e9;
  std::uint64_t in_time = 0;
  for (std::uint64_t i = 0; i < r.pulses; ++i) {
    const PulseDirection p = pattern.pulse(i);
    if (p.time_s < seconds) ++in_time;
    if (!p.valid) {
      ++r.invalid_pulses;
      continue;
    }
    const Eigen::Vector2d ae = azimuthElevationDeg(p.direction);
    az_min = std::min(az_min, ae.x());
    az_max = std::max(az_max, ae.x());
    el_min = std::min(el_min, ae.y());
    el_max = std::max(el_max, ae.y());
    r.max_off_axis_deg = std::max(r.max_off_axis_deg, std::acos(std::clamp(p.direction.x(), -1.0, 1.0)) * 180.0 / M_PI);
  }
  if (r.pulses > r.invalid_pulses) {
    r.horizontal_deg = az_max - az_min;
    r.vertical_deg = el_max - el_min;
  }
  r.measured_rate = seconds > 0.0 ? static_cast<double>(in_time) / seconds : 0.0;
  return r;
}

void CoverageOptions::check() const {
  if (!(cell_deg > 0.0)) throw Error("coverage: cell_deg must be positive");
  if (times_s.empty()) throw Error("coverage: no integration times");
  for (double t : times_s)
    if (!(t > 0.0)) throw Error("coverage: integration times must be positive");
  if (fov_horizontal_deg < 0.0 || fov_vertical_deg < 0.0) throw Error("coverage: negative FOV");
}

CoverageResult measureCoverage(const ScanPattern& pattern, const CoverageOptions& options) {
  options.check();
  std::vector<double> times = options.times_s;
  std::sort(times.begin(), times.end());
  double fov_h = options.fov_horizontal_deg, fov_v = options.fov_vertical_deg;
  if (fov_h == 0.0 || fov_v == 0.0) {
    const FovResult f = measureFov(pattern, times.back());
    if (fov_h == 0.0) fov_h = f.horizontal_deg;
    if (fov_v == 0.0) fov_v = f.vertical_deg;
  }
  const double c = options.cell_deg;
  const int nx = static_cast<int>(std::ceil(fov_h / c)), ny = static_cast<int>(std::ceil(fov_v / c));
  // Cells whose centre lies inside the region count; hits outside it are ignored.
  std::vector<char> inside(static_cast<std::size_t>(nx) * ny, 0), hit(inside.size(), 0);
  CoverageResult result;
  result.cell_deg = c;
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const double u = (-0.5 * fov_h + (x + 0.5) * c) / (0.5 * fov_h);
      const double v = (-0.5 * fov_v + (y + 0.5) * c) / (0.5 * fov_v);
      const bool in = options.rectangular ? (std::abs(u) <= 1.0 && std::abs(v) <= 1.0) : (u * u + v * v <= 1.0);
      inside[static_cast<std::size_t>(y) * nx + x] = in;
      result.cells_in_fov += in;
    }
  std::size_t covered = 0;
  std::uint64_t i = 0;
  for (double t : times) {
    const std::uint64_t end = pattern.pulseCount(t);
    for (; i < end; ++i) {
      const PulseDirection p = pattern.pulse(i);
      if (!p.valid) continue;
      const Eigen::Vector2d ae = azimuthElevationDeg(p.direction);
      const int x = static_cast<int>(std::floor((ae.x() + 0.5 * fov_h) / c));
      const int y = static_cast<int>(std::floor((ae.y() + 0.5 * fov_v) / c));
      if (x < 0 || y < 0 || x >= nx || y >= ny) continue;
      const std::size_t k = static_cast<std::size_t>(y) * nx + x;
      if (inside[k] && !hit[k]) {
        hit[k] = 1;
        ++covered;
      }
    }
    result.curve.push_back({t, result.cells_in_fov ? static_cast<double>(covered) / result.cells_in_fov : 0.0, end});
  }
  return result;
}

}  // namespace mfcalib::sim
