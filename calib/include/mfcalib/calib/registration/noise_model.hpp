#pragma once
// Measurement noise of Sec. III-C-2 (after Yuan et al.): a LiDAR point P = d w (range d, bearing w)
// has covariance  Sigma_L = A diag(sigma_d^2, sigma_w^2 I2) A^T  with A = [w, d B], B an orthonormal
// basis of the bearing's tangent plane, i.e.  sigma_d^2 w w^T + d^2 sigma_w^2 (I - w w^T).  Propagated
// through the projection into the residual direction n_i (Eq. 8's H_w w term) and added to the image
// edge's pixel noise, it gives the residual's standard deviation sigma_i, and the residual weight 1/sigma_i.
#include <Eigen/Core>

#include "mfcalib/core/camera_model.hpp"
#include "mfcalib/calib/common/options.hpp"
#include "mfcalib/core/se3.hpp"

namespace mfcalib::calib {

struct NoiseModelOptions {
  bool enabled = true;
  double range_sigma_m = -1.0;
  double bearing_sigma_deg = 0.05;
  double pixel_sigma_px = 0.5;
  void check() const;
  template <class V>
  void visit(V& v) {
    v.option("enabled", enabled, "", "weight each residual by its propagated sigma_i (false: every sigma is pixel_sigma_px)");
    v.option("range_sigma_m", range_sigma_m, "m", "1-sigma range noise of a LiDAR point; < 0: the LiDAR model's");
    v.option("bearing_sigma_deg", bearing_sigma_deg, "deg", "1-sigma bearing noise of a LiDAR edge point");
    v.option("pixel_sigma_px", pixel_sigma_px, "px", "1-sigma of an image edge's position along its normal");
  }
};

/// The 3x3 covariance (m^2, LiDAR frame) of a point at P_lidar.
Eigen::Matrix3d lidarPointCovariance(const Eigen::Vector3d& P_lidar, double range_sigma_m, double bearing_sigma_rad);

/// 2x3 Jacobian of the camera projection at P_camera (autodiff through CameraModel::project<T>),
/// and with `uv` the projection itself. Returns false when the point does not project.
bool projectionJacobian(const CameraModel& camera, const Eigen::Vector3d& P_camera, Eigen::Matrix<double, 2, 3>* J,
                        Eigen::Vector2d* uv = nullptr);

/// sigma_i (pixels) of the residual n^T (pi(T P) - q): sqrt(n^T J R Sigma_L R^T J^T n + pixel_sigma^2).
/// `range_sigma_m` is the resolved value (not the option's -1 sentinel).
double residualSigma(const CameraModel& camera, const Isometry3d& T_camera_lidar, const Eigen::Vector3d& P_lidar,
                     const Eigen::Vector2d& n, double range_sigma_m, const NoiseModelOptions& options);

}  // namespace mfcalib::calib
