// The elliptical-beam inflation model (see beam_correction.hpp; paper Sec. III-C, Eq. 9's E_i).
#include "mfcalib/calib/registration/beam_correction.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "mfcalib/calib/registration/footprint_tail.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib::calib {

std::string beamBiasModelName(BeamBiasModel m) {
  switch (m) {
    case BeamBiasModel::kFootprintRadius: return "footprint_radius";
    case BeamBiasModel::kThreshold: return "threshold";
    case BeamBiasModel::kEcho: return "echo";
  }
  return "echo";
}

BeamBiasModel parseBeamBiasModel(const std::string& name) {
  if (name == "footprint_radius") return BeamBiasModel::kFootprintRadius;
  if (name == "threshold") return BeamBiasModel::kThreshold;
  if (name == "echo") return BeamBiasModel::kEcho;
  throw Error("beam correction: unknown model '" + name + "' (known: echo, threshold, footprint_radius)");
}


void BeamCorrectionOptions::check() const {
  if (!(detection_fraction > 0.0 && detection_fraction < 0.5))
    throw Error("beam correction: detection_fraction must be in (0, 0.5)");
  if (!(detection_range_10pct_m > 0.0) || !std::isfinite(detection_range_10pct_m))
    throw Error("beam correction: detection_range_10pct_m must be positive");
  if (!(pulse_resolution_m >= 0.0) || !std::isfinite(pulse_resolution_m))
    throw Error("beam correction: pulse_resolution_m must be >= 0");
  if (!(retro_max_reflectivity >= 1.0) || !std::isfinite(retro_max_reflectivity))
    throw Error("beam correction: retro_max_reflectivity must be >= 1");
  if (beam && (!(beam->divergence_vertical_deg >= 0.0) || !(beam->divergence_horizontal_deg >= 0.0) ||
               beam->divergence_vertical_deg > 10.0 || beam->divergence_horizontal_deg > 10.0))
    throw Error("beam correction: beam divergences must be in [0, 10] degrees");
  if (beam && !(beam->tail_sigmas >= 1.0 && beam->tail_sigmas <= 6.0))
    throw Error("beam correction: beam.tail_sigmas must be in [1, 6] footprint sigmas");
}

double beamSigmaAcross(const Eigen::Vector3d& ray_in, const Eigen::Vector3d& outward, const BeamModel& beam) {
  const Eigen::Vector3d ray = ray_in.normalized();
  // Vertical footprint axis: the LiDAR z axis made perpendicular to the ray (in their common plane).
  Eigen::Vector3d v = Eigen::Vector3d::UnitZ() - ray.z() * ray;
  if (v.norm() < 1e-9) v = Eigen::Vector3d::UnitX() - ray.x() * ray;  // ray along z: any axis
  v.normalize();
  if (beam.orientation_deg != 0.0) {
    // Turned toward v x ray, as the simulator turns its footprint (sim/src/lidar/beam.cpp, axes).
    const double o = beam.orientation_deg * M_PI / 180.0;
    v = std::cos(o) * v + std::sin(o) * v.cross(ray);
  }
  const Eigen::Vector3d h = ray.cross(v);
  Eigen::Vector3d u = outward - outward.dot(ray) * ray;
  if (u.norm() < 1e-12) return beam.sigmaVerticalRad();  // no direction: be conservative (the wide axis)
  u.normalize();
  return beam.sigmaAlongRad(std::atan2(std::abs(u.dot(h)), std::abs(u.dot(v))));
}

double reflectivityFromByte(double byte, const BeamCorrectionOptions& options) {
  if (!(byte > 0.0)) return 0.0;
  if (byte <= 150.0) return byte / 150.0;
  // Retroreflective: 151..255 log-linear over 1..retro_max (the inverse of the simulator's encoding).
  const double t = (std::min(byte, 255.0) - 151.0) / 104.0;
  return std::exp(t * std::log(options.retro_max_reflectivity));
}

EdgeSurfaces edgeSurfaces(const LidarEdgePoint& p, const BeamCorrectionOptions& options) {
  EdgeSurfaces s;
  if (p.type != EdgeType::kDepthDiscontinuous) return s;
  s.fg_reflectivity = reflectivityFromByte(p.fg_intensity, options);
  s.bg_absent = p.bg_absent;
  if (p.bg_range > 0.0) {
    s.bg_range = p.bg_range;
    s.bg_reflectivity = reflectivityFromByte(p.bg_intensity, options);
  }
  return s;
}

double foregroundEndFraction(double range, const EdgeSurfaces& surfaces, const BeamCorrectionOptions& options) {
  if (options.model != BeamBiasModel::kEcho || !(surfaces.fg_reflectivity > 0.0) || !(range > 0.0))
    return options.detection_fraction;
  const double threshold = 0.1 / (options.detection_range_10pct_m * options.detection_range_10pct_m);
  const double a_fg = surfaces.fg_reflectivity / (range * range);
  const double f_detect = threshold / a_fg;  // the foreground's echo f A_fg falls below the threshold
  // Bleeding: a background closer behind the edge than the pulse resolution merges with the
  // foreground into one echo whose range slides from one surface to the other as f falls. The
  // extractor cuts that slide by range, among the mixed points, not where an echo stops winning:
  // f* does not apply, and the cut lies near the middle of the transition, so no correction (f = 1/2).
  // Measured at the true extrinsic (bench_edge_bias, 30 s captures, jumps under 0.6 m), before any
  // correction: office -0.03 px, lab +0.08 px, facade -1.8 px; f* would add +0.03, +0.35, +0.34 px.
  const double gap = surfaces.bg_range - range;
  if (surfaces.bg_range > 0.0 && !surfaces.bg_absent && gap > 0.0 && gap < options.pulse_resolution_m) return 0.5;
  double f = f_detect;
  if (options.return_mode == ReturnMode::kStrongest && !surfaces.bg_absent) {
    if (!(surfaces.bg_range > 0.0)) return options.detection_fraction;  // unknown background
    const double a_bg = surfaces.bg_reflectivity / (surfaces.bg_range * surfaces.bg_range);
    // The background takes over once its echo (1 - f) A_bg is the larger one, unless it is itself
    // below the threshold (a dark, far background: then only the detection threshold matters).
    const double f_strongest = a_bg > 0.0 ? a_bg / (a_fg + a_bg) : 0.0;
    const double f_bg_undetected = a_bg > threshold ? 1.0 - threshold / a_bg : 0.0;
    f = std::max(f_detect, std::min(f_strongest, f_bg_undetected));
  }
  // f_detect can be tiny (a bright, near foreground) or above 1 (one too dark to be seen at all):
  // the footprint's clipped tail bounds the first (footprint_tail.hpp), the second is an erosion of
  // the whole footprint. Keep f inside (0, 1) for the inversion.
  return std::clamp(f, 1e-12, 1.0 - 1e-12);
}

double predictedInflation(double range, const Eigen::Vector3d& outward, const Eigen::Vector3d& ray,
                          const BeamModel& beam, const BeamCorrectionOptions& options, const EdgeSurfaces& surfaces) {
  if (!options.enabled || !(range > 0.0)) return 0.0;
  const double sigma = beamSigmaAcross(ray, outward, beam);  // rad
  if (options.model == BeamBiasModel::kFootprintRadius) {
    // The paper's e_i = d tan(theta/2), theta the full divergence in that direction (FWHM or 1/e^2 width).
    const double full = sigma * (beam.divergence_is_fwhm ? 2.0 * std::sqrt(2.0 * std::log(2.0)) : 4.0);
    return range * std::tan(full / 2.0);
  }
  // The central ray lies x beyond the edge when the foreground's energy share P_R(x / s) (the
  // clipped footprint's erfc(x / (sqrt2 s)) / 2) falls to the fraction at which it stops being reported.
  const double s = range * std::tan(sigma);
  const double f = options.model == BeamBiasModel::kThreshold ? options.detection_fraction
                                                              : foregroundEndFraction(range, surfaces, options);
  return s * footprintTailInverse(f, beam.tail_sigmas);
}

Eigen::Vector3d inflationBias(const LidarEdgePoint& p, const BeamModel& beam, const BeamCorrectionOptions& options) {
  if (!options.enabled || p.type != EdgeType::kDepthDiscontinuous) return Eigen::Vector3d::Zero();
  const double range = p.range > 0.0 ? p.range : p.point.norm();
  if (!(range > 0.0) || p.outward.squaredNorm() < 1e-18) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d ray = p.point.normalized();
  Eigen::Vector3d u = p.outward - p.outward.dot(ray) * ray;
  if (u.norm() < 1e-9) return Eigen::Vector3d::Zero();
  u.normalize();
  return predictedInflation(range, u, ray, beam, options, edgeSurfaces(p, options)) * u;
}

std::vector<Eigen::Vector3d> inflationBiases(const LidarEdges& edges, const BeamModel& beam,
                                             const BeamCorrectionOptions& options) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(edges.points.size());
  for (const auto& p : edges.points) out.push_back(inflationBias(p, beam, options));
  return out;
}

}  // namespace mfcalib::calib
