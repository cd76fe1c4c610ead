#include "mfcalib/core/se3.hpp"

#include <cmath>
#include <sstream>

#include "mfcalib/core/error.hpp"

namespace mfcalib {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

Eigen::Matrix3d so3Exp(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d K = skew(phi);
  if (theta < 1e-8) return Eigen::Matrix3d::Identity() + K + 0.5 * K * K;
  const double a = std::sin(theta) / theta;
  const double b = (1.0 - std::cos(theta)) / (theta * theta);
  return Eigen::Matrix3d::Identity() + a * K + b * K * K;
}

Eigen::Vector3d so3Log(const Eigen::Matrix3d& R) {
  // Eigen's AngleAxis goes through the quaternion, which stays accurate near 0 and near pi,
  // where the trace formula loses precision.
  Eigen::AngleAxisd aa(Eigen::Quaterniond(R).normalized());
  double angle = aa.angle();
  Eigen::Vector3d axis = aa.axis();
  if (angle > M_PI) {  // keep the angle in [0, pi]
    angle = 2.0 * M_PI - angle;
    axis = -axis;
  }
  return axis * angle;
}

Eigen::Matrix3d so3LeftJacobian(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d K = skew(phi);
  if (theta < 1e-6) return Eigen::Matrix3d::Identity() + 0.5 * K + K * K / 6.0;
  const double t2 = theta * theta;
  return Eigen::Matrix3d::Identity() + (1.0 - std::cos(theta)) / t2 * K +
         (theta - std::sin(theta)) / (t2 * theta) * K * K;
}

Eigen::Matrix3d so3LeftJacobianInverse(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d K = skew(phi);
  if (theta < 1e-6) return Eigen::Matrix3d::Identity() - 0.5 * K + K * K / 12.0;
  const double t2 = theta * theta;
  const double c = (1.0 / t2) - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
  return Eigen::Matrix3d::Identity() - 0.5 * K + c * K * K;
}

Isometry3d se3Exp(const Vector6d& xi) {
  const Eigen::Vector3d phi = xi.head<3>();
  const Eigen::Vector3d rho = xi.tail<3>();
  Isometry3d T = Isometry3d::Identity();
  T.linear() = so3Exp(phi);
  T.translation() = so3LeftJacobian(phi) * rho;
  return T;
}

Vector6d se3Log(const Isometry3d& T) {
  Vector6d xi;
  const Eigen::Vector3d phi = so3Log(T.linear());
  xi.head<3>() = phi;
  xi.tail<3>() = so3LeftJacobianInverse(phi) * T.translation();
  return xi;
}

Isometry3d boxplus(const Isometry3d& T_hat, const Vector6d& delta) { return se3Exp(delta) * T_hat; }

Vector6d boxminus(const Isometry3d& T, const Isometry3d& T_hat) { return se3Log(T * T_hat.inverse()); }

Isometry3d makeIsometry(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

Isometry3d isometryFromMatrix(const Eigen::Matrix4d& M, double tolerance) {
  if (!M.allFinite()) throw Error("transform has non-finite entries");
  if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
    std::ostringstream os;
    os << "last row of the 4x4 transform must be 0 0 0 1, got " << M.row(3);
    throw Error(os.str());
  }
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  const double ortho = (R * R.transpose() - Eigen::Matrix3d::Identity()).norm();
  if (ortho > tolerance || R.determinant() < 0) {
    std::ostringstream os;
    os << "upper-left 3x3 is not a rotation (||R R^T - I|| = " << ortho << ", det = " << R.determinant()
       << ")";
    throw Error(os.str());
  }
  return makeIsometry(R, M.topRightCorner<3, 1>());
}

}  // namespace mfcalib
