// Probe starts along the weakest direction of the best fine-stage pose (probe.hpp).
#include "mfcalib/calib/search/probe.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/se3.hpp"

namespace mfcalib::calib {

void ProbeOptions::check() const {
  if (!(translation_cm >= 0.0 && translation_cm <= 100.0) || !(rotation_deg >= 0.0 && rotation_deg <= 15.0))
    throw Error("probe: translation_cm must be in [0, 100] and rotation_deg in [0, 15]");
}

std::vector<Isometry3d> probeStarts(const FineOutcome& best, const std::vector<CameraModel>& cameras,
                                    const ProbeOptions& o, const SigmaBounds& units, const SolverOptions& solver) {
  if (!(o.translation_cm > 0.0) || !(o.rotation_deg > 0.0) || best.residuals.size() < 6) return {};
  // Tangent (rad, m) to bound units: one unit is units.rotation_deg or units.translation_cm.
  Vector6d to_units;
  to_units << Eigen::Vector3d::Constant(180.0 / M_PI / units.rotation_deg),
      Eigen::Vector3d::Constant(100.0 / units.translation_cm);
  const Matrix6d H = tangentHessian(best.residuals, cameras, best.T, solver);
  // In bound units the information is D^-1 H D^-1; its smallest eigenvalue is the weakest direction.
  const Matrix6d Hs = to_units.cwiseInverse().asDiagonal() * H * to_units.cwiseInverse().asDiagonal();
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(0.5 * (Hs + Hs.transpose()));
  if (es.info() != Eigen::Success) return {};
  Vector6d d = es.eigenvectors().col(0).cwiseQuotient(to_units);  // back to rad, m
  const double rot_deg = d.head<3>().norm() * 180.0 / M_PI, trans_cm = d.tail<3>().norm() * 100.0;
  const double scale = 1.0 / std::max(rot_deg / o.rotation_deg, trans_cm / o.translation_cm);
  if (!std::isfinite(scale)) return {};
  d *= scale;
  return {boxplus(best.T, d), boxplus(best.T, -d)};
}

}  // namespace mfcalib::calib
