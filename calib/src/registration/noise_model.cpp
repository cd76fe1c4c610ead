// LiDAR and pixel noise propagated to the point-to-line residual (see noise_model.hpp).
#include "mfcalib/calib/registration/noise_model.hpp"

#include <ceres/jet.h>

#include <cmath>

#include "mfcalib/core/error.hpp"

namespace mfcalib::calib {

void NoiseModelOptions::check() const {
  if (!(bearing_sigma_deg >= 0.0) || bearing_sigma_deg > 5.0) throw Error("noise model: bearing_sigma_deg must be in [0, 5]");
  if (!(pixel_sigma_px > 0.0) || pixel_sigma_px > 50.0) throw Error("noise model: pixel_sigma_px must be in (0, 50]");
  if (range_sigma_m > 1.0 || std::isnan(range_sigma_m)) throw Error("noise model: range_sigma_m must be <= 1 m (or < 0 for the LiDAR model's)");
}

Eigen::Matrix3d lidarPointCovariance(const Eigen::Vector3d& P, double range_sigma_m, double bearing_sigma_rad) {
  const double d = P.norm();
  if (!(d > 0.0)) return Eigen::Matrix3d::Zero();
  const Eigen::Vector3d w = P / d;
  // A diag(sd^2, sw^2, sw^2) A^T with A = [w, d B] and B B^T = I - w w^T.
  const Eigen::Matrix3d ww = w * w.transpose();
  return range_sigma_m * range_sigma_m * ww +
         d * d * bearing_sigma_rad * bearing_sigma_rad * (Eigen::Matrix3d::Identity() - ww);
}

bool projectionJacobian(const CameraModel& camera, const Eigen::Vector3d& P, Eigen::Matrix<double, 2, 3>* J,
                        Eigen::Vector2d* uv_out) {
  using Jet = ceres::Jet<double, 3>;
  Jet Pj[3], uv[2];
  for (int k = 0; k < 3; ++k) Pj[k] = Jet(P[k], k);
  if (!camera.project(Pj, uv)) return false;
  for (int r = 0; r < 2; ++r) (*J).row(r) = uv[r].v.transpose();
  if (uv_out) *uv_out = Eigen::Vector2d(uv[0].a, uv[1].a);  // the same values as project<double>'s
  return true;
}

double residualSigma(const CameraModel& camera, const Isometry3d& T, const Eigen::Vector3d& P_lidar,
                     const Eigen::Vector2d& n, double range_sigma_m, const NoiseModelOptions& options) {
  const double pixel_var = options.pixel_sigma_px * options.pixel_sigma_px;
  if (!options.enabled) return options.pixel_sigma_px;
  Eigen::Matrix<double, 2, 3> J;
  if (!projectionJacobian(camera, T * P_lidar, &J)) return options.pixel_sigma_px;
  const Eigen::Matrix3d S = lidarPointCovariance(P_lidar, std::max(0.0, range_sigma_m),
                                                 options.bearing_sigma_deg * M_PI / 180.0);
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Matrix<double, 1, 3> g = n.transpose() * J * R;
  return std::sqrt(std::max(0.0, (g * S * g.transpose())(0, 0)) + pixel_var);
}

}  // namespace mfcalib::calib
