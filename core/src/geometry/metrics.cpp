#include "mfcalib/core/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace mfcalib {

double rotationErrorDeg(const Isometry3d& T, const Isometry3d& T_gt) {
  const Eigen::Matrix3d dR = T.linear() * T_gt.linear().transpose();
  const double c = std::clamp((dR.trace() - 1.0) / 2.0, -1.0, 1.0);
  // acos loses precision near 1; for small angles use the skew part (same value, better conditioned).
  if (c > 0.99) {
    const Eigen::Vector3d w(dR(2, 1) - dR(1, 2), dR(0, 2) - dR(2, 0), dR(1, 0) - dR(0, 1));
    return std::atan2(0.5 * w.norm(), c) * 180.0 / M_PI;
  }
  return std::acos(c) * 180.0 / M_PI;
}

double translationErrorCm(const Isometry3d& T, const Isometry3d& T_gt) {
  return (T.translation() - T_gt.translation()).norm() * 100.0;
}

PoseError poseError(const Isometry3d& T, const Isometry3d& T_gt) {
  return {rotationErrorDeg(T, T_gt), translationErrorCm(T, T_gt)};
}

PoseDelta poseDelta(const Isometry3d& T, const Isometry3d& T_ref) {
  return {so3Log(T.linear() * T_ref.linear().transpose()) * 180.0 / M_PI, (T.translation() - T_ref.translation()) * 100.0};
}

namespace {
// Uniform direction on S^2 from two uniform numbers (Archimedes: z uniform in [-1, 1]).
Eigen::Vector3d uniformDirection(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double z = 2.0 * u(rng) - 1.0;
  const double phi = 2.0 * M_PI * u(rng);
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}
}  // namespace

Perturbation makePerturbation(double angle_deg, double distance_m, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Perturbation p;
  p.axis = uniformDirection(rng);
  p.angle_rad = angle_deg * M_PI / 180.0;
  p.direction = uniformDirection(rng);
  p.distance_m = distance_m;
  return p;
}

Isometry3d applyPerturbation(const Isometry3d& T, const Perturbation& p) {
  Isometry3d out = T;
  out.linear() = Eigen::AngleAxisd(p.angle_rad, p.axis).toRotationMatrix() * T.linear();
  out.translation() = T.translation() + p.distance_m * p.direction;
  return out;
}

}  // namespace mfcalib
