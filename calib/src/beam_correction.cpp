// The elliptical-beam inflation model (see beam_correction.hpp; paper Sec. III-C, Eq. 9's E_i).
#include "mfcalib/calib/beam_correction.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "mfcalib/core/error.hpp"

namespace mfcalib::calib {

std::string beamBiasModelName(BeamBiasModel m) {
  return m == BeamBiasModel::kFootprintRadius ? "footprint_radius" : "threshold";
}

BeamBiasModel parseBeamBiasModel(const std::string& name) {
  if (name == "footprint_radius") return BeamBiasModel::kFootprintRadius;
  if (name == "threshold") return BeamBiasModel::kThreshold;
  throw Error("beam correction: unknown model '" + name + "' (known: footprint_radius, threshold)");
}

void BeamCorrectionOptions::check() const {
  if (!(detection_fraction > 0.0 && detection_fraction < 0.5))
    throw Error("beam correction: detection_fraction must be in (0, 0.5)");
  if (beam && (!(beam->divergence_vertical_deg >= 0.0) || !(beam->divergence_horizontal_deg >= 0.0) ||
               beam->divergence_vertical_deg > 10.0 || beam->divergence_horizontal_deg > 10.0))
    throw Error("beam correction: beam divergences must be in [0, 10] degrees");
}

double erfcInverse(double y) {
  if (!(y > 0.0 && y < 2.0)) throw Error("erfcInverse: argument must be in (0, 2)");
  // Start from a rough guess and refine with Newton: d/dx erfc(x) = -2/sqrt(pi) exp(-x^2).
  double x = 0.0;
  for (int i = 0; i < 100; ++i) {
    const double f = std::erfc(x) - y;
    const double df = -2.0 / std::sqrt(M_PI) * std::exp(-x * x);
    double step = f / df;
    if (step > 1.0) step = 1.0;  // keep the first steps in the tails tame
    if (step < -1.0) step = -1.0;
    x -= step;
    if (std::abs(step) < 1e-14 * (1.0 + std::abs(x))) break;
  }
  return x;
}

double beamSigmaAcross(const Eigen::Vector3d& ray_in, const Eigen::Vector3d& outward, const BeamModel& beam) {
  const Eigen::Vector3d ray = ray_in.normalized();
  // Vertical footprint axis: the LiDAR z axis made perpendicular to the ray (in their common plane).
  Eigen::Vector3d v = Eigen::Vector3d::UnitZ() - ray.z() * ray;
  if (v.norm() < 1e-9) v = Eigen::Vector3d::UnitX() - ray.x() * ray;  // ray along z: any axis
  v.normalize();
  if (beam.orientation_deg != 0.0) {
    const double o = beam.orientation_deg * M_PI / 180.0;
    v = std::cos(o) * v + std::sin(o) * ray.cross(v);
  }
  const Eigen::Vector3d h = ray.cross(v);
  Eigen::Vector3d u = outward - outward.dot(ray) * ray;
  if (u.norm() < 1e-12) return beam.sigmaVerticalRad();  // no direction: be conservative (the wide axis)
  u.normalize();
  return beam.sigmaAlongRad(std::atan2(std::abs(u.dot(h)), std::abs(u.dot(v))));
}

double predictedInflation(double range, const Eigen::Vector3d& outward, const Eigen::Vector3d& ray,
                          const BeamModel& beam, const BeamCorrectionOptions& options) {
  if (!options.enabled || !(range > 0.0)) return 0.0;
  const double sigma = beamSigmaAcross(ray, outward, beam);  // rad
  if (options.model == BeamBiasModel::kFootprintRadius) {
    // The paper's e_i = d tan(theta/2), theta the full divergence in that direction (FWHM or 1/e^2 width).
    const double full = sigma * (beam.divergence_is_fwhm ? 2.0 * std::sqrt(2.0 * std::log(2.0)) : 4.0);
    return range * std::tan(full / 2.0);
  }
  // The central ray lies x beyond the edge when the foreground's energy share erfc(x/(sqrt2 s))/2
  // falls to the detection fraction.
  const double s = range * std::tan(sigma);
  return std::sqrt(2.0) * s * erfcInverse(2.0 * options.detection_fraction);
}

Eigen::Vector3d inflationBias(const LidarEdgePoint& p, const BeamModel& beam, const BeamCorrectionOptions& options) {
  if (!options.enabled || p.type != EdgeType::kDepthDiscontinuous) return Eigen::Vector3d::Zero();
  const double range = p.range > 0.0 ? p.range : p.point.norm();
  if (!(range > 0.0) || p.outward.squaredNorm() < 1e-18) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d ray = p.point.normalized();
  Eigen::Vector3d u = p.outward - p.outward.dot(ray) * ray;
  if (u.norm() < 1e-9) return Eigen::Vector3d::Zero();
  u.normalize();
  return predictedInflation(range, u, ray, beam, options) * u;
}

std::vector<Eigen::Vector3d> inflationBiases(const LidarEdges& edges, const BeamModel& beam,
                                             const BeamCorrectionOptions& options) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(edges.points.size());
  for (const auto& p : edges.points) out.push_back(inflationBias(p, beam, options));
  return out;
}

}  // namespace mfcalib::calib
