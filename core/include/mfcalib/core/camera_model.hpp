#pragma once
// Camera models, templated on the scalar so Ceres can differentiate the projection (after colmap).
//
// Conventions: camera frame x right, y down, z forward (optical axis); pixel (0,0) is the centre of
// the top-left pixel, as in OpenCV. Distortion coefficients follow OpenCV's order:
//   plumb_bob            k1 k2 p1 p2 k3                (ROS "plumb_bob", OpenCV 5 terms)
//   rational_polynomial  k1 k2 p1 p2 k3 k4 k5 k6       (ROS "rational_polynomial", OpenCV 8 terms)
//   equidistant          k1 k2 k3 k4                   (Kannala-Brandt, OpenCV fisheye)
#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

namespace mfcalib {

enum class DistortionModel { kNone, kPlumbBob, kRationalPolynomial, kEquidistant };

/// "none", "plumb_bob", "rational_polynomial", "equidistant"; parse throws mfcalib::Error on unknown names.
std::string distortionModelName(DistortionModel m);
DistortionModel parseDistortionModel(const std::string& name);
/// Number of distortion coefficients the model takes (0, 5, 8, 4).
int distortionSize(DistortionModel m);

struct CameraModel {
  int width = 0;   ///< image width, pixels
  int height = 0;  ///< image height, pixels
  double fx = 0, fy = 0, cx = 0, cy = 0;  ///< pixels
  DistortionModel model = DistortionModel::kNone;
  std::vector<double> distortion;  ///< distortionSize(model) coefficients, OpenCV order

  /// Throws mfcalib::Error naming the problem (non-positive size or focal length, wrong number of
  /// coefficients, non-finite values). Also computes the valid-region bound, so call it once after
  /// filling the fields; the readers do.
  void check();

  /// Project a point in the camera frame to pixels. Returns false when the point is behind the
  /// camera (pinhole models: z <= 0) — the pixel is then not written. Does not test the image bounds.
  template <typename T>
  bool project(const T* P_camera, T* uv) const;
  Eigen::Vector2d project(const Eigen::Vector3d& P_camera, bool* ok = nullptr) const;

  /// Unit ray (camera frame) through pixel uv. Iterative undistortion with a convergence check:
  /// returns false when it does not converge to 1e-9 px within the iteration budget or leaves the
  /// model's valid region.
  bool unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* ray) const;

  /// True when the point projects through the monotonic part of the distortion (where the model is
  /// invertible) and lands inside the image, `margin_px` away from the border.
  bool inValidRegion(const Eigen::Vector3d& P_camera, double margin_px = 0.0) const;
  bool inImage(const Eigen::Vector2d& uv, double margin_px = 0.0) const;

  /// Largest normalised radius r = |(x/z, y/z)| (pinhole models) or incidence angle theta
  /// (equidistant) up to which the distortion is monotonic. Set by check().
  double max_valid_radius = 0.0;

  /// Distort normalised coordinates (pinhole models) — exposed for tests and the renderer.
  template <typename T>
  void distortNormalized(const T& x, const T& y, T* xd, T* yd) const;
};

// ---------------------------------------------------------------------------------------------
// Templated implementation (header, for Ceres Jets). std:: functions are found for double and
// ceres:: functions for ceres::Jet through argument-dependent lookup.

template <typename T>
void CameraModel::distortNormalized(const T& x, const T& y, T* xd, T* yd) const {
  const double* k = distortion.data();
  switch (model) {
    case DistortionModel::kNone:
    case DistortionModel::kEquidistant:  // not a normalised-plane model; see project()
      *xd = x;
      *yd = y;
      return;
    case DistortionModel::kPlumbBob: {
      const T r2 = x * x + y * y;
      const T radial = T(1.0) + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
      *xd = x * radial + T(2.0 * k[2]) * x * y + T(k[3]) * (r2 + T(2.0) * x * x);
      *yd = y * radial + T(k[2]) * (r2 + T(2.0) * y * y) + T(2.0 * k[3]) * x * y;
      return;
    }
    case DistortionModel::kRationalPolynomial: {
      const T r2 = x * x + y * y;
      const T num = T(1.0) + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
      const T den = T(1.0) + r2 * (k[5] + r2 * (k[6] + r2 * k[7]));
      const T radial = num / den;
      *xd = x * radial + T(2.0 * k[2]) * x * y + T(k[3]) * (r2 + T(2.0) * x * x);
      *yd = y * radial + T(k[2]) * (r2 + T(2.0) * y * y) + T(2.0 * k[3]) * x * y;
      return;
    }
  }
  *xd = x;  // unreachable; keeps the compiler's flow analysis quiet
  *yd = y;
}

template <typename T>
bool CameraModel::project(const T* P, T* uv) const {
  using std::atan2;
  using std::sqrt;
  T xd = T(0.0), yd = T(0.0);
  if (model == DistortionModel::kEquidistant) {
    // Kannala-Brandt as in OpenCV's fisheye: theta = atan2(r, z), theta_d = theta (1 + k1 theta^2 + ...),
    // so points at or beyond 90 degrees still map (the valid region limits them).
    const T r2 = P[0] * P[0] + P[1] * P[1];
    if (r2 < T(1e-24)) {
      if (!(P[2] > T(0.0))) return false;
      xd = P[0] / P[2];  // limit theta_d / r -> 1 / z on the axis
      yd = P[1] / P[2];
    } else {
      const T r = sqrt(r2);
      const T theta = atan2(r, P[2]);
      const T t2 = theta * theta;
      const double* k = distortion.data();
      const T theta_d = theta * (T(1.0) + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
      xd = theta_d * P[0] / r;
      yd = theta_d * P[1] / r;
    }
  } else {
    if (!(P[2] > T(0.0))) return false;
    const T x = P[0] / P[2];
    const T y = P[1] / P[2];
    distortNormalized(x, y, &xd, &yd);
  }
  uv[0] = T(fx) * xd + T(cx);
  uv[1] = T(fy) * yd + T(cy);
  return true;
}

}  // namespace mfcalib
