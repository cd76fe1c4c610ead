// Probe starts along the weakest direction of the best fine-stage pose (probe.hpp).
#include "mfcalib/calib/search/probe.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "mfcalib/core/se3.hpp"

namespace mfcalib::calib {

std::vector<Isometry3d> probeStarts(const FineOutcome& best, const std::vector<CameraModel>& cameras,
                                    const CalibratorOptions& o) {
  if (!(o.probe_translation_cm > 0.0) || !(o.probe_rotation_deg > 0.0) || best.residuals.size() < 6) return {};
  // Tangent (rad, m) to bound units: one unit is max_sigma_rotation_deg or max_sigma_translation_cm.
  Vector6d to_units;
  to_units << Eigen::Vector3d::Constant(180.0 / M_PI / o.max_sigma_rotation_deg),
      Eigen::Vector3d::Constant(100.0 / o.max_sigma_translation_cm);
  const Matrix6d H = tangentHessian(best.residuals, cameras, best.T, o.solver);
  // In bound units the information is D^-1 H D^-1; its smallest eigenvalue is the weakest direction.
  const Matrix6d Hs = to_units.cwiseInverse().asDiagonal() * H * to_units.cwiseInverse().asDiagonal();
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(0.5 * (Hs + Hs.transpose()));
  if (es.info() != Eigen::Success) return {};
  Vector6d d = es.eigenvectors().col(0).cwiseQuotient(to_units);  // back to rad, m
  const double rot_deg = d.head<3>().norm() * 180.0 / M_PI, trans_cm = d.tail<3>().norm() * 100.0;
  const double scale = 1.0 / std::max(rot_deg / o.probe_rotation_deg, trans_cm / o.probe_translation_cm);
  if (!std::isfinite(scale)) return {};
  d *= scale;
  return {boxplus(best.T, d), boxplus(best.T, -d)};
}

std::vector<Isometry3d> rotationHypotheses(const Isometry3d& best, const CalibratorOptions& o) {
  std::vector<Isometry3d> out;
  if (!(o.global_rotation_deg > 0.0)) return out;
  for (double angle : {o.global_rotation_deg / 3.0, o.global_rotation_deg})
    for (int axis = 0; axis < 3; ++axis)
      for (int sign : {-1, +1}) {
        Vector6d d = Vector6d::Zero();
        d[axis] = sign * angle * M_PI / 180.0;
        out.push_back(boxplus(best, d));
      }
  return out;
}

}  // namespace mfcalib::calib
