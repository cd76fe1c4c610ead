#pragma once
// Private: principal axes of a few 3D points (the planarity and tangent tests of the edge extractors).
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <vector>

namespace mfcalib::calib {

struct Pca {
  Eigen::Vector3d mean, axis0, axis2;  // axis0: smallest eigenvalue (normal), axis2: largest
  Eigen::Vector3d ev;                  // ascending
  int n = 0;
};

/// False (and out.n set) for fewer than 3 points.
inline bool pca(const std::vector<Eigen::Vector3d>& pts, Pca& out) {
  out.n = static_cast<int>(pts.size());
  if (pts.size() < 3) return false;
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const auto& p : pts) m += p;
  m /= double(pts.size());
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) c.noalias() += (p - m) * (p - m).transpose();
  c /= double(pts.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(c);
  out.mean = m;
  out.ev = es.eigenvalues().cwiseMax(0.0);
  out.axis0 = es.eigenvectors().col(0).normalized();
  out.axis2 = es.eigenvectors().col(2).normalized();
  return true;
}

}  // namespace mfcalib::calib
