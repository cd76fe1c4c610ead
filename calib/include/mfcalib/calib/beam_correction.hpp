#pragma once
// The beam-bias model of Sec. III-C: a depth-discontinuous edge point extracted from the cloud lies
// beyond the true foreground edge, because a divergent beam keeps returning the foreground while part
// of its footprint still covers it ("inflation"). The paper's bias is E_i = e_i(d_i, theta) V with V the
// outward direction; we replace its circular beam by the LiDAR model's elliptical footprint, so the
// correction depends on the edge's orientation in the scan (Avia: 0.28 x 0.03 deg, about 10x larger
// across horizontal edges, whose normal is the vertical footprint axis).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "mfcalib/calib/edge_types.hpp"
#include "mfcalib/core/lidar_model.hpp"

namespace mfcalib::calib {

enum class BeamBiasModel {
  kFootprintRadius,  ///< the paper: e = d tan(theta_along / 2), theta_along the full divergence across the edge
  kThreshold,        ///< first-return threshold: e = sqrt(2) s erfcinv(2 f_th), s = d sigma_along (sensor-facts.md)
};
std::string beamBiasModelName(BeamBiasModel m);       ///< "footprint_radius", "threshold"
BeamBiasModel parseBeamBiasModel(const std::string& name);  ///< throws mfcalib::Error on unknown names

struct BeamCorrectionOptions {
  bool enabled = true;                       ///< false: E_i = 0 for every point (ablation)
  BeamBiasModel model = BeamBiasModel::kThreshold;
  /// Fraction of the beam energy that must still fall on the foreground for it to be reported
  /// (kThreshold). Smaller = brighter foreground relative to the detection threshold = wider inflation.
  double detection_fraction = 0.1;
  /// User-given beam (real sensors); when unset the capture's lidar_model supplies it.
  std::optional<BeamModel> beam;
  void check() const;
};

/// Angular 1-sigma of the footprint (radians) across an edge, i.e. along `outward` (a direction
/// perpendicular to the ray; its component along the ray is ignored). `ray` points from the LiDAR
/// origin to the point. The footprint's vertical axis lies in the plane of the ray and the LiDAR z
/// axis, rotated by beam.orientation_deg about the ray (right-handed about `ray`).
double beamSigmaAcross(const Eigen::Vector3d& ray, const Eigen::Vector3d& outward, const BeamModel& beam);

/// Predicted inflation width (metres, >= 0) of a depth-discontinuous edge point at `range` metres:
/// how far the extracted edge lies beyond the true one, perpendicular to the ray, along `outward`.
double predictedInflation(double range, const Eigen::Vector3d& outward, const Eigen::Vector3d& ray,
                          const BeamModel& beam, const BeamCorrectionOptions& options);

/// The bias vector E_i (metres, LiDAR frame) of Eq. (9): predictedInflation along the outward
/// direction made perpendicular to the ray. Zero for other edge types, a zero outward vector, or when
/// the correction is off.
Eigen::Vector3d inflationBias(const LidarEdgePoint& p, const BeamModel& beam, const BeamCorrectionOptions& options);

/// E_i for every point (same order).
std::vector<Eigen::Vector3d> inflationBiases(const LidarEdges& edges, const BeamModel& beam,
                                             const BeamCorrectionOptions& options);

/// erfc^-1(y) for y in (0, 2) (Newton on std::erfc), exposed for tests.
double erfcInverse(double y);

}  // namespace mfcalib::calib
