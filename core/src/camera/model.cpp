#include "mfcalib/core/camera_model.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

#include "mfcalib/core/error.hpp"

namespace mfcalib {

std::string distortionModelName(DistortionModel m) {
  switch (m) {
    case DistortionModel::kNone: return "none";
    case DistortionModel::kPlumbBob: return "plumb_bob";
    case DistortionModel::kRationalPolynomial: return "rational_polynomial";
    case DistortionModel::kEquidistant: return "equidistant";
  }
  return "unknown";
}

DistortionModel parseDistortionModel(const std::string& name) {
  if (name == "none" || name == "pinhole") return DistortionModel::kNone;
  if (name == "plumb_bob" || name == "radtan" || name == "radial-tangential") return DistortionModel::kPlumbBob;
  if (name == "rational_polynomial") return DistortionModel::kRationalPolynomial;
  if (name == "equidistant" || name == "fisheye" || name == "kannala_brandt") return DistortionModel::kEquidistant;
  throw Error("unknown distortion model '" + name +
              "' (expected none, plumb_bob, rational_polynomial or equidistant)");
}

int distortionSize(DistortionModel m) {
  switch (m) {
    case DistortionModel::kNone: return 0;
    case DistortionModel::kPlumbBob: return 5;
    case DistortionModel::kRationalPolynomial: return 8;
    case DistortionModel::kEquidistant: return 4;
  }
  return 0;
}

namespace {

// Radial mapping along the x axis (y = 0): r -> distorted radius. Tangential terms vanish at y = 0
// only partly (p2 remains), so the monotonicity bound below uses the radial part, which is what
// folds over in practice.
double radialMap(const CameraModel& c, double r) {
  if (c.model == DistortionModel::kEquidistant) {
    const double* k = c.distortion.data();
    const double t2 = r * r;
    return r * (1.0 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
  }
  CameraModel radial_only = c;
  if (c.model != DistortionModel::kNone) {
    radial_only.distortion[2] = 0.0;
    radial_only.distortion[3] = 0.0;
  }
  double xd = 0, yd = 0;
  radial_only.distortNormalized(r, 0.0, &xd, &yd);
  return xd;
}

}  // namespace

void CameraModel::check() {
  std::ostringstream err;
  if (width <= 0 || height <= 0) err << "image size must be positive (got " << width << "x" << height << ")";
  else if (!(fx > 0) || !(fy > 0)) err << "focal lengths must be positive (fx=" << fx << ", fy=" << fy << ")";
  else if (!std::isfinite(cx) || !std::isfinite(cy)) err << "principal point is not finite";
  else if (static_cast<int>(distortion.size()) != distortionSize(model))
    err << distortionModelName(model) << " needs " << distortionSize(model) << " distortion coefficients, got "
        << distortion.size();
  else
    for (double d : distortion)
      if (!std::isfinite(d)) err << "distortion coefficient is not finite";
  if (!err.str().empty()) throw Error("camera model: " + err.str());

  // Valid region: the first radius where the radial map stops increasing. Scanned finely, then
  // capped (a pinhole's normalised radius of 10 is 84 degrees off axis; a fisheye's theta of pi).
  const double cap = model == DistortionModel::kEquidistant ? M_PI : 10.0;
  const double step = 1e-4;
  double prev = radialMap(*this, 0.0);
  max_valid_radius = cap;
  for (double r = step; r <= cap; r += step) {
    const double cur = radialMap(*this, r);
    if (!(cur > prev)) {
      max_valid_radius = r - step;
      break;
    }
    prev = cur;
  }
}

Eigen::Vector2d CameraModel::project(const Eigen::Vector3d& P, bool* ok) const {
  Eigen::Vector2d uv(std::nan(""), std::nan(""));
  const bool good = project(P.data(), uv.data());
  if (ok) *ok = good;
  return uv;
}

bool CameraModel::inImage(const Eigen::Vector2d& uv, double margin) const {
  // Pixel centres run from 0 to width-1; the image covers [-0.5, width-0.5).
  return uv.x() >= -0.5 + margin && uv.y() >= -0.5 + margin && uv.x() < width - 0.5 - margin &&
         uv.y() < height - 0.5 - margin;
}

bool CameraModel::inValidRegion(const Eigen::Vector3d& P, double margin) const {
  double radius;
  if (model == DistortionModel::kEquidistant) {
    radius = std::atan2(P.head<2>().norm(), P.z());
  } else {
    if (!(P.z() > 0)) return false;
    radius = P.head<2>().norm() / P.z();
  }
  if (radius > max_valid_radius) return false;
  bool ok = false;
  const Eigen::Vector2d uv = project(P, &ok);
  return ok && inImage(uv, margin);
}

bool CameraModel::unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* ray) const {
  const Eigen::Vector2d target((uv.x() - cx) / fx, (uv.y() - cy) / fy);
  if (model == DistortionModel::kEquidistant) {
    // Solve theta_d(theta) = |target| by Newton on the monotonic branch.
    const double rd = target.norm();
    if (rd < 1e-15) {
      *ray = Eigen::Vector3d::UnitZ();
      return true;
    }
    const double* k = distortion.data();
    double theta = std::min(rd, max_valid_radius);
    for (int it = 0; it < 50; ++it) {
      const double t2 = theta * theta;
      const double f = theta * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3])))) - rd;
      const double df = 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
      if (std::abs(df) < 1e-12) return false;
      const double step = f / df;
      theta -= step;
      if (std::abs(step) < 1e-14) break;
    }
    if (!(theta >= 0) || theta > max_valid_radius) return false;
    const double s = std::sin(theta);
    *ray = Eigen::Vector3d(s * target.x() / rd, s * target.y() / rd, std::cos(theta));
    Eigen::Vector2d back;
    if (!project(ray->data(), back.data()) || (back - uv).norm() > 1e-6) return false;
    return true;
  }

  // Pinhole models: Gauss-Newton on the 2x2 distortion map with a finite-difference Jacobian,
  // started at the distorted point itself.
  Eigen::Vector2d x = target;
  for (int it = 0; it < 100; ++it) {
    Eigen::Vector2d d;
    distortNormalized(x.x(), x.y(), &d.x(), &d.y());
    const Eigen::Vector2d r = d - target;
    if (std::max(std::abs(r.x() * fx), std::abs(r.y() * fy)) < 1e-9) break;
    Eigen::Matrix2d J;
    const double h = 1e-7;
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d xp = x, xm = x, dp, dm;
      xp[j] += h;
      xm[j] -= h;
      distortNormalized(xp.x(), xp.y(), &dp.x(), &dp.y());
      distortNormalized(xm.x(), xm.y(), &dm.x(), &dm.y());
      J.col(j) = (dp - dm) / (2 * h);
    }
    if (std::abs(J.determinant()) < 1e-12) return false;
    x -= J.inverse() * r;
    if (!x.allFinite()) return false;
  }
  Eigen::Vector2d d;
  distortNormalized(x.x(), x.y(), &d.x(), &d.y());
  if (std::max(std::abs((d.x() - target.x()) * fx), std::abs((d.y() - target.y()) * fy)) > 1e-6) return false;
  if (x.norm() > max_valid_radius) return false;
  *ray = Eigen::Vector3d(x.x(), x.y(), 1.0).normalized();
  return true;
}

}  // namespace mfcalib
