#pragma once
// Error metrics of the paper (Section IV-A) and the seeded perturbation used by every accuracy test.
#include <cstdint>

#include "mfcalib/core/se3.hpp"

namespace mfcalib {

/// Rotation error arccos((tr(R R_gt^T) - 1) / 2), in degrees.
double rotationErrorDeg(const Isometry3d& T, const Isometry3d& T_gt);
/// Translation error ||t - t_gt||, in centimetres.
double translationErrorCm(const Isometry3d& T, const Isometry3d& T_gt);

struct PoseError {
  double rotation_deg = 0.0;
  double translation_cm = 0.0;
};
PoseError poseError(const Isometry3d& T, const Isometry3d& T_gt);

/// T minus T_ref per axis of the frame the transforms map into (for T_camera_lidar, the camera's):
/// rotation so3Log(R R_ref^T) in degrees (small-angle tangent), translation t - t_ref in centimetres.
struct PoseDelta {
  Eigen::Vector3d rotation_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d translation_cm = Eigen::Vector3d::Zero();
};
PoseDelta poseDelta(const Isometry3d& T, const Isometry3d& T_ref);

/// A perturbation of exactly `angle_deg` about a uniformly random axis and exactly `distance_m` in a
/// uniformly random direction, drawn from `seed` (std::mt19937_64; same seed, same draw everywhere).
struct Perturbation {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();       ///< unit rotation axis
  double angle_rad = 0.0;
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  ///< unit translation direction
  double distance_m = 0.0;
};
Perturbation makePerturbation(double angle_deg, double distance_m, std::uint64_t seed);

/// Applies the perturbation so that poseError(result, T) == (angle, distance) exactly:
/// R' = R_delta R, t' = t + distance * direction.
Isometry3d applyPerturbation(const Isometry3d& T, const Perturbation& p);

}  // namespace mfcalib
