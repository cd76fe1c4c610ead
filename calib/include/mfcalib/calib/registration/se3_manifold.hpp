#pragma once
// Private: SE(3) as a Ceres 2.1 manifold with the paper's left boxplus, T = Exp(dT) * T_hat (Eq. 7).
// Ambient parameters x = [qx qy qz qw tx ty tz] (Eigen quaternion coefficient order, then translation);
// tangent dT = (phi, rho) in the project's (rotation, translation) order.
#include <ceres/manifold.h>

#include <Eigen/Geometry>

#include "mfcalib/core/se3.hpp"

namespace mfcalib::calib {

inline void poseToParams(const Isometry3d& T, double* x) {
  const Eigen::Quaterniond q(T.linear());
  x[0] = q.x(); x[1] = q.y(); x[2] = q.z(); x[3] = q.w();
  x[4] = T.translation().x(); x[5] = T.translation().y(); x[6] = T.translation().z();
}

inline Isometry3d paramsToPose(const double* x) {
  const Eigen::Quaterniond q(x[3], x[0], x[1], x[2]);
  return makeIsometry(q.normalized().toRotationMatrix(), Eigen::Vector3d(x[4], x[5], x[6]));
}

class Se3LeftManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 7; }
  int TangentSize() const override { return 6; }

  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    const Vector6d d = Eigen::Map<const Vector6d>(delta);
    poseToParams(boxplus(paramsToPose(x), d), x_plus_delta);
    return true;
  }

  // d Plus / d delta at delta = 0. Rotation: q' = dq (x) q with dq ~ (1, phi/2), so
  // dq'/dphi = 1/2 M(q), M = [q_w I - [q_v]x ; -q_v^T]. Translation: t' = Exp(phi) t + rho.
  bool PlusJacobian(const double* x, double* jacobian) const override {
    Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> J(jacobian);
    J.setZero();
    const Eigen::Matrix<double, 4, 3> M = quatLeftBlock(x);
    J.block<4, 3>(0, 0) = 0.5 * M;
    J.block<3, 3>(4, 0) = -skew(Eigen::Vector3d(x[4], x[5], x[6]));
    J.block<3, 3>(4, 3) = Eigen::Matrix3d::Identity();
    return true;
  }

  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    Eigen::Map<Vector6d> out(y_minus_x);
    out = boxminus(paramsToPose(y), paramsToPose(x));
    return true;
  }

  // A left inverse of PlusJacobian (M^T M = I for a unit quaternion).
  bool MinusJacobian(const double* x, double* jacobian) const override {
    Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> J(jacobian);
    J.setZero();
    const Eigen::Matrix<double, 3, 4> Mt = 2.0 * quatLeftBlock(x).transpose();
    J.block<3, 4>(0, 0) = Mt;
    J.block<3, 4>(3, 0) = skew(Eigen::Vector3d(x[4], x[5], x[6])) * Mt;
    J.block<3, 3>(3, 4) = Eigen::Matrix3d::Identity();
    return true;
  }

 private:
  static Eigen::Matrix<double, 4, 3> quatLeftBlock(const double* x) {
    const Eigen::Vector3d qv(x[0], x[1], x[2]);
    Eigen::Matrix<double, 4, 3> M;
    M.block<3, 3>(0, 0) = x[3] * Eigen::Matrix3d::Identity() - skew(qv);
    M.row(3) = -qv.transpose();
    return M;
  }
};

}  // namespace mfcalib::calib
