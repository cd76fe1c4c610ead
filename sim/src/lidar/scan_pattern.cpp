// Risley-prism and explicit-list scan patterns (scan_pattern.hpp). The Risley model refracts each
// channel's incident beam exactly (vector Snell) at the two faces of every wedge prism; the
// inclined face's normal turns with the prism. The thin-prism approximation is far off for the
// Livox wedges (sensor-facts.md), so it is not used anywhere.
#include "mfcalib/sim/scan_pattern.hpp"

#include <cmath>

#include "mfcalib/core/error.hpp"

namespace mfcalib::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

std::uint64_t ScanPattern::pulseCount(double seconds) const {
  if (!(seconds > 0.0)) return 0;
  return static_cast<std::uint64_t>(std::floor(seconds * pulseRate() + 1e-9));
}

std::unique_ptr<ScanPattern> ScanPattern::create(const LidarModel& model) {
  model.check();
  if (model.kind == LidarModel::Kind::kRisley) return std::make_unique<RisleyPattern>(model);
  return std::make_unique<SpinningPattern>(model);
}

bool refract(const Eigen::Vector3d& d, const Eigen::Vector3d& normal, double eta, Eigen::Vector3d* out) {
  // Orient the normal against the incident ray: cos_i = -n.d > 0.
  const Eigen::Vector3d n = normal.dot(d) > 0.0 ? Eigen::Vector3d(-normal) : normal;
  const double cos_i = -n.dot(d);
  const double k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
  if (k < 0.0) return false;  // total internal reflection
  *out = (eta * d + (eta * cos_i - std::sqrt(k)) * n).normalized();
  return true;
}

RisleyPattern::RisleyPattern(const LidarModel& model)
    : prisms_(model.prisms), rate_(model.points_per_second) {
  for (const Eigen::Vector3d& b : model.incident_beams) beams_.push_back(b.normalized());
}

bool RisleyPattern::deflect(int channel, double t, Eigen::Vector3d* out) const {
  Eigen::Vector3d d = beams_[static_cast<std::size_t>(channel)];
  const Eigen::Vector3d flat = Eigen::Vector3d::UnitX();
  for (const RisleyPrism& p : prisms_) {
    // Fractional revolutions keep the angle accurate over long captures.
    const double rev = p.rate_hz * t;
    const double theta = 2.0 * kPi * (rev - std::floor(rev)) + p.phase_deg * kPi / 180.0;
    const double a = p.wedge_deg * kPi / 180.0;
    const Eigen::Vector3d inclined(std::cos(a), std::sin(a) * std::cos(theta), std::sin(a) * std::sin(theta));
    const Eigen::Vector3d& first = p.inclined_face_first ? inclined : flat;
    const Eigen::Vector3d& second = p.inclined_face_first ? flat : inclined;
    if (!refract(d, first, 1.0 / p.refractive_index, &d)) return false;  // air -> glass
    if (!refract(d, second, p.refractive_index, &d)) return false;      // glass -> air
  }
  *out = d;
  return true;
}

PulseDirection RisleyPattern::pulse(std::uint64_t index) const {
  PulseDirection p;
  p.time_s = static_cast<double>(index) / rate_;
  p.channel = static_cast<int>(index % beams_.size());  // channels fire in turn
  p.valid = deflect(p.channel, p.time_s, &p.direction);
  return p;
}

ListPattern::ListPattern(std::vector<Eigen::Vector3d> directions, double rate)
    : directions_(std::move(directions)), rate_(rate) {
  if (directions_.empty()) throw Error("ListPattern: no directions");
  if (!(rate_ > 0.0)) throw Error("ListPattern: rate must be positive");
  for (Eigen::Vector3d& d : directions_) {
    if (!(d.norm() > 0.0) || !d.allFinite()) throw Error("ListPattern: zero or non-finite direction");
    d.normalize();
  }
}

PulseDirection ListPattern::pulse(std::uint64_t index) const {
  PulseDirection p;
  p.direction = directions_[index % directions_.size()];
  p.time_s = static_cast<double>(index) / rate_;
  return p;
}

std::uint64_t ListPattern::pulseCount(double seconds) const {
  // A non-positive duration means "each direction once".
  if (!(seconds > 0.0)) return directions_.size();
  return ScanPattern::pulseCount(seconds);
}

Eigen::Vector2d azimuthElevationDeg(const Eigen::Vector3d& d) {
  return {std::atan2(d.y(), d.x()) * 180.0 / kPi, std::atan2(d.z(), std::hypot(d.x(), d.y())) * 180.0 / kPi};
}

}  // namespace mfcalib::sim
