// populationLens: focal length and distortion coefficients for a drawn field of view. The radial
// terms are written relative to the image corner, k_i = a_i / r_ref^(2i), so a draw means the same
// image-edge distortion whatever the field of view (a k1 that is mild at 40 degrees folds a 120
// degree image over). The focal length then makes the image's horizontal edges the drawn field.
#include <cmath>

#include "mfcalib/core/error.hpp"
#include "mfcalib/sim/scene_population.hpp"

namespace mfcalib::sim {
namespace {

/// Coefficients of `model` from the draws at strength `scale` (1 = as drawn), for reference radius
/// r_ref (pinhole models: normalised radius of the corner; equidistant: its incidence angle).
std::vector<double> coefficientsFor(DistortionModel model, const std::array<double, 6>& d, double r_ref,
                                    double scale) {
  const double r2 = r_ref * r_ref, r4 = r2 * r2;
  // Barrel (negative) distortion is the common case, so the ranges lean that way.
  const double a1 = scale * (-0.30 + 0.40 * d[0]), a2 = scale * (-0.05 + 0.13 * d[1]);
  const double p1 = scale * 2e-3 * (d[2] - 0.5), p2 = scale * 2e-3 * (d[3] - 0.5);
  switch (model) {
    case DistortionModel::kNone: return {};
    case DistortionModel::kPlumbBob: return {a1 / r2, a2 / r4, p1, p2, 0.0};
    case DistortionModel::kRationalPolynomial:
      return {a1 / r2, a2 / r4, p1, p2, 0.0, scale * 0.3 * d[4] / r2, scale * 0.05 * d[5] / r4, 0.0};
    case DistortionModel::kEquidistant: {
      const double c1 = scale * (-0.10 + 0.20 * d[0]), c2 = scale * (-0.03 + 0.06 * d[1]);
      return {c1 / r2, c2 / r4, 0.0, 0.0};
    }
  }
  return {};
}

/// Distorted normalised radius (pinhole models) or theta_d (equidistant) of the ray at `angle`
/// off axis, radial terms only: what the half-width of the image must map to.
double edgeRadius(const CameraModel& c, double angle) {
  if (c.model == DistortionModel::kEquidistant) {
    const double* k = c.distortion.data();
    const double t2 = angle * angle;
    return angle * (1.0 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
  }
  CameraModel radial = c;
  if (c.model != DistortionModel::kNone) radial.distortion[2] = radial.distortion[3] = 0.0;
  double xd = 0.0, yd = 0.0;
  radial.distortNormalized(std::tan(angle), 0.0, &xd, &yd);
  return xd;
}

/// The lens is usable: every pixel corner on the image border unprojects, and the model stays
/// monotonic 10 % beyond the farthest one (so points just outside the image still project sanely).
bool usable(const CameraModel& c) {
  double farthest = 0.0;
  const int steps = 16;
  for (int i = 0; i <= steps; ++i) {
    const double u = -0.5 + c.width * static_cast<double>(i) / steps, v = -0.5 + c.height * static_cast<double>(i) / steps;
    for (const Eigen::Vector2d& px : {Eigen::Vector2d(u, -0.5), Eigen::Vector2d(u, c.height - 0.5),
                                      Eigen::Vector2d(-0.5, v), Eigen::Vector2d(c.width - 0.5, v)}) {
      Eigen::Vector3d ray;
      if (!c.unproject(px, &ray) || !(ray.z() > 0.0)) return false;
      const double r = c.model == DistortionModel::kEquidistant ? std::atan2(ray.head<2>().norm(), ray.z())
                                                                 : ray.head<2>().norm() / ray.z();
      farthest = std::max(farthest, r);
    }
  }
  return c.max_valid_radius >= 1.1 * farthest;
}

}  // namespace

CameraModel populationLens(const std::string& model_name, int width, int height, double hfov_deg,
                           const std::array<double, 6>& draws) {
  if (width < 16 || height < 16) throw Error("population: lens image size must be at least 16 x 16");
  if (!(hfov_deg > 1.0 && hfov_deg < 170.0)) throw Error("population: lens field of view must be in (1, 170) degrees");
  CameraModel c;
  c.width = width;
  c.height = height;
  c.cx = 0.5 * (width - 1);
  c.cy = 0.5 * (height - 1);
  c.model = parseDistortionModel(model_name);
  const double half = 0.5 * hfov_deg * M_PI / 180.0;
  const double diagonal = std::hypot(1.0, static_cast<double>(height) / width);
  const double r_ref = c.model == DistortionModel::kEquidistant ? half * diagonal : std::tan(half) * diagonal;
  // Halve the strength until the lens is usable; no distortion at all is always usable.
  for (int attempt = 0; attempt <= 8; ++attempt) {
    const double scale = attempt < 8 ? std::pow(0.5, attempt) : 0.0;
    c.distortion = coefficientsFor(c.model, draws, r_ref, scale);
    c.fx = c.fy = 0.5 * width / edgeRadius(c, half);
    c.check();
    if (usable(c)) return c;
  }
  throw Error("population: no usable " + model_name + " lens for a " + std::to_string(hfov_deg) + " degree field");
}

}  // namespace mfcalib::sim
