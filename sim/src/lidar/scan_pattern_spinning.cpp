// Spinning multi-ring pattern (scan_pattern.hpp): every azimuth step fires all rings, top to
// bottom; the head turns clockwise seen from above (as Velodyne and Hesai heads do), starting
// forward (+x) at t = 0.
#include <cmath>

#include "mfcalib/sim/scan_pattern.hpp"

namespace mfcalib::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

SpinningPattern::SpinningPattern(const LidarModel& model)
    : rotation_hz_(model.rotation_hz), rate_(model.points_per_second) {
  for (double e : model.ring_elevations_deg) elevations_rad_.push_back(e * kPi / 180.0);
}

PulseDirection SpinningPattern::pulse(std::uint64_t index) const {
  const std::uint64_t rings = elevations_rad_.size();
  const std::uint64_t column = index / rings;
  PulseDirection p;
  p.channel = static_cast<int>(index % rings);
  p.time_s = static_cast<double>(index) / rate_;
  // All rings of a column share the column's azimuth (fired together within the column time).
  const double column_time = static_cast<double>(column * rings) / rate_;
  const double rev = rotation_hz_ * column_time;
  const double azimuth = -2.0 * kPi * (rev - std::floor(rev));
  const double e = elevations_rad_[static_cast<std::size_t>(p.channel)];
  p.direction = Eigen::Vector3d(std::cos(e) * std::cos(azimuth), std::cos(e) * std::sin(azimuth), std::sin(e));
  return p;
}

}  // namespace mfcalib::sim
