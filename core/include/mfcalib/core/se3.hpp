#pragma once
// Rigid transforms on Eigen. Naming: T_a_b maps points from frame b into frame a,
// p_a = T_a_b * p_b; so T_camera_lidar maps LiDAR points into the camera frame.
//
// Tangent vectors are ordered (rotation, translation): xi = [phi_x phi_y phi_z rho_x rho_y rho_z],
// phi in radians, rho in metres. The same order is used by covariances everywhere in the project.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mfcalib {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Isometry3d = Eigen::Isometry3d;

/// Skew-symmetric matrix [v]x with [v]x w = v x w.
Eigen::Matrix3d skew(const Eigen::Vector3d& v);

/// SO(3) exponential (Rodrigues), exact for small angles.
Eigen::Matrix3d so3Exp(const Eigen::Vector3d& phi);
/// SO(3) logarithm, angle in [0, pi]; robust near 0 and near pi.
Eigen::Vector3d so3Log(const Eigen::Matrix3d& R);
/// Left Jacobian of SO(3), used by the SE(3) exponential.
Eigen::Matrix3d so3LeftJacobian(const Eigen::Vector3d& phi);
Eigen::Matrix3d so3LeftJacobianInverse(const Eigen::Vector3d& phi);

/// SE(3) exponential of xi = (phi, rho): R = Exp(phi), t = J_l(phi) rho.
Isometry3d se3Exp(const Vector6d& xi);
/// SE(3) logarithm, inverse of se3Exp.
Vector6d se3Log(const Isometry3d& T);

/// The paper's Eq. (7): T = T_hat [+] dT = Exp(dT) * T_hat (perturbation on the left).
Isometry3d boxplus(const Isometry3d& T_hat, const Vector6d& delta);
/// Inverse of boxplus: the delta with boxplus(T_hat, delta) == T.
Vector6d boxminus(const Isometry3d& T, const Isometry3d& T_hat);

/// Build a transform from rotation and translation; the rotation is re-orthonormalised.
Isometry3d makeIsometry(const Eigen::Matrix3d& R, const Eigen::Vector3d& t);
/// Build from a 4x4 matrix; throws mfcalib::Error if the last row is not (0 0 0 1) or R is not a
/// rotation within `tolerance` (||R R^T - I||_F).
Isometry3d isometryFromMatrix(const Eigen::Matrix4d& M, double tolerance = 1e-3);

}  // namespace mfcalib
