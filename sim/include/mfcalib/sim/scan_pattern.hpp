#pragma once
// Scan patterns: where pulse number i points, and when it fires. Deterministic in i (t = i / rate),
// so any pulse can be computed independently on any thread. Directions are unit vectors in the
// LiDAR frame (x forward, y left, z up).
//
//   RisleyPattern   Livox sensors: each channel's incident beam refracted through rotating wedge
//                   prisms with exact vector Snell refraction at both faces of every prism.
//   SpinningPattern rotating multi-ring LiDARs: all rings fire per azimuth step.
//   ListPattern     explicit directions (tests, custom sweeps).
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "mfcalib/core/lidar_model.hpp"

namespace mfcalib::sim {

struct PulseDirection {
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  ///< unit, LiDAR frame
  double time_s = 0.0;                                   ///< firing time since the start
  int channel = 0;                                       ///< laser channel (incident beam or ring)
  bool valid = true;  ///< false when no light leaves the optics (total internal reflection)
};

class ScanPattern {
 public:
  virtual ~ScanPattern() = default;
  /// Pulse number `index` (0-based from the start of the capture).
  virtual PulseDirection pulse(std::uint64_t index) const = 0;
  /// Pulses per second (all channels together).
  virtual double pulseRate() const = 0;
  /// Number of pulses fired in `seconds` (at least 0).
  virtual std::uint64_t pulseCount(double seconds) const;

  /// The pattern of a table model (Risley or spinning). Throws mfcalib::Error for a bad model.
  static std::unique_ptr<ScanPattern> create(const LidarModel& model);
};

/// Exact vector form of Snell's law. `d` unit incident direction, `normal` a unit normal of the
/// interface (either orientation), eta = n_incident / n_transmitted. Returns false on total internal
/// reflection; otherwise *out is the unit refracted direction.
bool refract(const Eigen::Vector3d& d, const Eigen::Vector3d& normal, double eta, Eigen::Vector3d* out);

class RisleyPattern : public ScanPattern {
 public:
  explicit RisleyPattern(const LidarModel& model);
  PulseDirection pulse(std::uint64_t index) const override;
  double pulseRate() const override { return rate_; }
  /// The direction leaving the prisms for incident beam `channel` at time t (no pulse indexing).
  bool deflect(int channel, double t, Eigen::Vector3d* out) const;

 private:
  std::vector<RisleyPrism> prisms_;
  std::vector<Eigen::Vector3d> beams_;  // unit incident directions
  double rate_ = 0.0;
};

class SpinningPattern : public ScanPattern {
 public:
  explicit SpinningPattern(const LidarModel& model);
  PulseDirection pulse(std::uint64_t index) const override;
  double pulseRate() const override { return rate_; }

 private:
  std::vector<double> elevations_rad_;
  double rotation_hz_ = 10.0;
  double rate_ = 0.0;
};

/// Explicit directions fired at `rate` pulses per second; the list repeats after its end.
class ListPattern : public ScanPattern {
 public:
  ListPattern(std::vector<Eigen::Vector3d> directions, double rate);
  PulseDirection pulse(std::uint64_t index) const override;
  double pulseRate() const override { return rate_; }
  std::uint64_t pulseCount(double seconds) const override;
  std::size_t size() const { return directions_.size(); }

 private:
  std::vector<Eigen::Vector3d> directions_;
  double rate_ = 0.0;
};

/// Azimuth atan2(y, x) and elevation atan2(z, hypot(x, y)) of a LiDAR-frame direction, degrees.
Eigen::Vector2d azimuthElevationDeg(const Eigen::Vector3d& direction);

struct FovResult {
  double horizontal_deg = 0.0;  ///< azimuth extent (max - min)
  double vertical_deg = 0.0;    ///< elevation extent
  double max_off_axis_deg = 0.0;
  std::uint64_t pulses = 0, invalid_pulses = 0;
  double measured_rate = 0.0;   ///< pulses with time < duration, per second
};
/// The extent of every pulse fired within `seconds`.
FovResult measureFov(const ScanPattern& pattern, double seconds);

struct CoverageOptions {
  double cell_deg = 0.2;  ///< angular cell size (azimuth x elevation), degrees
  std::vector<double> times_s = {0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 30.0};
  /// The region counted: centred on the axis, these full widths (degrees; 0 = the pattern's own
  /// extent measured over the longest time), an ellipse (Risley rosettes) or a rectangle (line scans).
  double fov_horizontal_deg = 0.0;
  double fov_vertical_deg = 0.0;
  bool rectangular = false;
  void check() const;
};
struct CoveragePoint {
  double time_s = 0.0;
  double fraction = 0.0;       ///< cells inside the FOV region hit at least once / all such cells
  std::uint64_t pulses = 0;
};
struct CoverageResult {
  std::vector<CoveragePoint> curve;
  std::size_t cells_in_fov = 0;
  double cell_deg = 0.0;
};
/// Fraction of the field of view (cells of an azimuth/elevation grid inside the FOV region)
/// hit after each integration time. One pass over the pulses up to the longest time.
CoverageResult measureCoverage(const ScanPattern& pattern, const CoverageOptions& options);

}  // namespace mfcalib::sim
